#!/usr/bin/env python3
"""report.py -- table of our criterion results against Pinocchio's JSON (ratios ours / Pinocchio).

usage: report.py CRITERION_DIR... PINOCCHIO_JSON... [--markdown] [--save OURS.json]

CRITERION_DIR : e.g. target/native/criterion (after `cargo bench --bench core`); several
                directories (alternating runs) are pooled
PINOCCHIO_JSON: written by /work/shared/bench/pinocchio_bench.sh --json; several are pooled
Our per-call time of a sample is time / iters; min and median are over criterion's samples
(flat sampling: every sample has the same number of back-to-back calls), Pinocchio's over
its `samples`, pooled over the runs given. --save writes our statistics to a JSON file.
"""
import json
import math
import os
import statistics
import sys

PAIRS = [  # (our group, Pinocchio's algorithm)
    ("mass_matrix", "crba"),
    ("forward_dynamics", "aba"),
    ("bias", "nonLinearEffects"),
    ("inverse_dynamics", "rnea"),
    ("kinematics", "computeJointJacobians"),
    ("structural", None),
]


def ours(crits, group, model):
    t = []
    for crit in crits:
        p = os.path.join(crit, group, model, "new", "sample.json")
        if os.path.exists(p):
            d = json.load(open(p))
            t += [ti / it for ti, it in zip(d["times"], d["iters"])]
    if not t:
        return None
    return {"min": min(t), "median": statistics.median(t), "max": max(t), "n": len(t)}


def pin_stats(runs, name, algo):
    t = []
    for run in runs:
        m = run.get(name)
        if m and algo in m["timings_ns"]:
            t += m["timings_ns"][algo]["samples"]
    if not t:
        return None
    return {"min": min(t), "median": statistics.median(t)}


def fmt(x):
    return "—" if x is None else ("%.0f" % x if x >= 100 else "%.1f" % x)


def fit(points):
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    md = "--markdown" in sys.argv
    save = None
    if "--save" in sys.argv:
        save = sys.argv[sys.argv.index("--save") + 1]
        args.remove(save)
    crits = [a for a in args if not a.endswith(".json")]
    runs = [{m["name"]: m for m in json.load(open(a))} for a in args if a.endswith(".json")]
    pin = runs[0]
    models = [m for m in pin]
    saved = {}
    for group, algo in PAIRS:
        if md:
            print("\n### `%s` vs Pinocchio `%s`\n" % (group, algo or "—"))
            print("| model | nv | ours min | ours median | Pinocchio min | Pinocchio median | ratio (min) | ratio (median) |")
            print("|---|---:|---:|---:|---:|---:|---:|---:|")
        else:
            print("\n%s vs %s" % (group, algo))
        pts = {"ours": [], "pin": []}
        for name in models:
            o = ours(crits, group, name)
            if o is None:
                continue
            saved.setdefault(group, {})[name] = o
            p = pin_stats(runs, name, algo) if algo else None
            pm, pmed = (p["min"], p["median"]) if p else (None, None)
            rmin = o["min"] / pm if p else None
            rmed = o["median"] / pmed if p else None
            nv = pin[name]["nv"]
            if name.startswith("chain_rev_") and nv >= 8:
                pts["ours"].append((nv, o["median"]))
                if p:
                    pts["pin"].append((nv, pmed))
            r = lambda x: "—" if x is None else "%.2f" % x
            if md:
                print("| %s | %d | %s | %s | %s | %s | %s | %s |" % (
                    name, nv, fmt(o["min"]), fmt(o["median"]), fmt(pm), fmt(pmed), r(rmin), r(rmed)))
            else:
                print("  %-14s nv=%3d ours %9s %9s  pin %9s %9s  ratio %5s %5s" % (
                    name, nv, fmt(o["min"]), fmt(o["median"]), fmt(pm), fmt(pmed), r(rmin), r(rmed)))
        if len(pts["ours"]) >= 2:
            s = "growth exponent (chain_rev n = 8..64, median): ours %.2f" % fit(pts["ours"])
            if len(pts["pin"]) >= 2:
                s += ", Pinocchio %.2f" % fit(pts["pin"])
            print(("\n" if md else "  ") + s)
    if save:
        json.dump(saved, open(save, "w"), indent=1)


if __name__ == "__main__":
    main()
