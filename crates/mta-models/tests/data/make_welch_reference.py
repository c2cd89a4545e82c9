#!/usr/bin/env python3
"""Generate the scipy.signal.welch reference data for tests/ride_welch.rs.

Run from this directory:  python3 make_welch_reference.py
Writes welch_reference.json next to this script. The input signals are
stored in the file (rounded to 10 decimals first, so the stored decimal
values are exactly the doubles scipy saw), together with the scipy and
numpy versions used.
"""
import json
import os

import numpy as np
import scipy
from scipy import signal


def make_signals():
    rng = np.random.default_rng(20240617)
    out = {}
    # Tractor-like record: the four peak frequencies of the paper's Fig. 11,
    # an offset, a slow drift and broadband noise.
    fs = 500.0
    t = np.arange(3000) / fs
    x = (
        1.5 * np.sin(2 * np.pi * 15.9 * t)
        + 0.6 * np.sin(2 * np.pi * 23.44 * t + 0.3)
        + 0.4 * np.sin(2 * np.pi * 35.3 * t + 1.1)
        + 0.5 * np.sin(2 * np.pi * 42.87 * t + 2.0)
        + 0.8
        + 0.2 * t
        + 0.3 * rng.standard_normal(t.size)
    )
    out["tractor"] = (fs, x)
    # Shorter than the default segment: nperseg falls back to the length.
    fs = 50.0
    t = np.arange(200) / fs
    out["short"] = (fs, np.sin(2 * np.pi * 3.3 * t) + 0.1 * rng.standard_normal(t.size))
    # Odd length, coloured noise (first-order recursive filter of white noise).
    fs = 100.0
    w = rng.standard_normal(1001)
    y = signal.lfilter([1.0], [1.0, -0.9], w) + 2.0 * np.cos(2 * np.pi * 7.0 * np.arange(1001) / fs)
    out["odd"] = (fs, y)
    return {k: (fs, np.round(x, 10)) for k, (fs, x) in out.items()}


# (signal, window, nperseg, noverlap, nfft, detrend); None = scipy default.
CASES = [
    ("tractor", "hann", None, None, None, "constant"),
    ("tractor", "hamming", 512, 128, None, "linear"),
    ("tractor", "blackman", 300, 200, None, "none"),
    ("tractor", "boxcar", 257, 0, None, "constant"),
    ("tractor", "hann", 200, 150, 512, "linear"),
    ("tractor", "hann", 3000, None, None, "constant"),
    ("short", "hann", None, None, None, "constant"),
    ("short", "blackman", 64, 48, 100, "none"),
    ("odd", "hann", 101, 50, None, "linear"),
    ("odd", "hamming", None, None, None, "constant"),
    ("odd", "boxcar", 333, 111, 333, "none"),
]


def main():
    signals = make_signals()
    cases = []
    for name, win, nperseg, noverlap, nfft, detrend in CASES:
        fs, x = signals[name]
        f, p = signal.welch(
            x,
            fs=fs,
            window=win,
            nperseg=nperseg,
            noverlap=noverlap,
            nfft=nfft,
            detrend=False if detrend == "none" else detrend,
            scaling="density",
            average="mean",
        )
        cases.append(
            {
                "signal": name,
                "window": win,
                "nperseg": nperseg,
                "noverlap": noverlap,
                "nfft": nfft,
                "detrend": detrend,
                "frequencies": f.tolist(),
                "density": p.tolist(),
            }
        )
    data = {
        "generator": "make_welch_reference.py",
        "scipy_version": scipy.__version__,
        "numpy_version": np.__version__,
        "signals": {k: {"fs": fs, "x": x.tolist()} for k, (fs, x) in signals.items()},
        "cases": cases,
    }
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "welch_reference.json")
    with open(path, "w") as fh:
        json.dump(data, fh, separators=(",", ":"))
    print(f"wrote {path}: {os.path.getsize(path)} bytes, scipy {scipy.__version__}")


if __name__ == "__main__":
    main()
