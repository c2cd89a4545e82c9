//! Oscillation measures of a time series: amplitude, dominant period, decay.
//!
//! These reduce a simulated response (a frame angle, a velocity, …) to the
//! numbers quoted in ride studies: "harmonic, amplitude 0.07 rad, period
//! 0.63 s" or "damped, amplitude 0.03 rad". All functions take equally spaced
//! samples and the sample rate $f_s$ in Hz; periods are returned in seconds.

use std::f64::consts::PI;

use super::error::{Result, RideError, check_positive, check_signal};
use super::peaks::{PeakSettings, highest_peaks_with, parabolic_vertex};
use super::psd::{Overlap, Psd, WelchSettings, welch};
use super::stats::{mean, sorted_quantile, std_dev};
use super::window::Window;

/// The part of `x` after dropping the first `transient_fraction` of its
/// samples (e.g. 0.3 drops the first 30 %), for measuring a steady state.
pub fn steady_part(x: &[f64], transient_fraction: f64) -> Result<&[f64]> {
    if !(0.0..1.0).contains(&transient_fraction) {
        return Err(RideError::BadSetting {
            name: "transient_fraction",
            value: transient_fraction,
            reason: "must lie in [0, 1)",
        });
    }
    check_signal(x)?;
    let skip = (transient_fraction * x.len() as f64).floor() as usize;
    Ok(&x[skip.min(x.len() - 1)..])
}

/// Half the peak-to-peak range, $(\max x - \min x)/2$.
///
/// Pass the steady part of the signal (see [`steady_part`]).
pub fn amplitude(x: &[f64]) -> Result<f64> {
    check_signal(x)?;
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    Ok(0.5 * (hi - lo))
}

/// Robust amplitude: half the distance between the quantiles `1 - tail` and
/// `tail` ($0 \le$ `tail` $< 0.5$), insensitive to a few spikes.
///
/// For a sine of amplitude $A$ this is $A\cos(\pi\thinspace \text{tail})$, e.g.
/// $0.9995A$ for `tail = 0.01`; `tail = 0` is [`amplitude`].
pub fn robust_amplitude(x: &[f64], tail: f64) -> Result<f64> {
    if !(0.0..0.5).contains(&tail) {
        return Err(RideError::BadSetting {
            name: "tail",
            value: tail,
            reason: "must lie in [0, 0.5)",
        });
    }
    check_signal(x)?;
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    Ok(0.5 * (sorted_quantile(&s, 1.0 - tail) - sorted_quantile(&s, tail)))
}

/// Sine-equivalent amplitude $\sqrt2\thinspace \sigma_x$: the amplitude of the sine
/// with the same standard deviation (exact for a sine, uses every sample).
pub fn sine_equivalent_amplitude(x: &[f64]) -> Result<f64> {
    Ok(std::f64::consts::SQRT_2 * std_dev(x)?)
}

/// Times (in samples, linearly interpolated) where the mean-removed signal
/// crosses zero upwards. With `hysteresis` $h > 0$ a crossing counts only if
/// the signal has been below $-h$ since the previous counted crossing.
pub fn upward_crossings(x: &[f64], hysteresis: f64) -> Result<Vec<f64>> {
    if !(hysteresis.is_finite() && hysteresis >= 0.0) {
        return Err(RideError::BadSetting {
            name: "hysteresis",
            value: hysteresis,
            reason: "must be finite and >= 0",
        });
    }
    let m = mean(x)?;
    let mut out = Vec::new();
    let mut armed = false;
    for (i, w) in x.windows(2).enumerate() {
        let (a, b) = (w[0] - m, w[1] - m);
        if a < -hysteresis {
            armed = true;
        }
        if armed && a < 0.0 && b >= 0.0 {
            out.push(i as f64 + a / (a - b));
            armed = false;
        }
    }
    Ok(out)
}

/// Dominant period (s) from the upward zero crossings of the mean-removed
/// signal: $T = (t_\mathrm{last} - t_\mathrm{first})/(n_\mathrm{crossings}-1)$.
///
/// Crossing times are interpolated linearly between samples, so for a sine
/// with $p$ samples per period the error is of order $p^{-2}$ of a period per
/// crossing, averaged over the record. Needs at least two crossings.
pub fn zero_crossing_period(x: &[f64], sample_rate: f64) -> Result<f64> {
    zero_crossing_period_with_hysteresis(x, sample_rate, 0.0)
}

/// [`zero_crossing_period`] with a hysteresis band (signal units) against
/// noise-induced multiple crossings, see [`upward_crossings`].
pub fn zero_crossing_period_with_hysteresis(
    x: &[f64],
    sample_rate: f64,
    hysteresis: f64,
) -> Result<f64> {
    check_positive("sample_rate", sample_rate)?;
    let c = upward_crossings(x, hysteresis)?;
    if c.len() < 2 {
        return Err(RideError::NotEnoughOscillations {
            what: "upward zero crossings",
            needed: 2,
            found: c.len(),
        });
    }
    Ok((c[c.len() - 1] - c[0]) / (c.len() - 1) as f64 / sample_rate)
}

/// Frequency (Hz) of the highest peak of `psd` at or above `f_min` Hz
/// (log-parabolic interpolation).
pub fn dominant_frequency(psd: &Psd, f_min: f64) -> Result<f64> {
    let settings = PeakSettings::above(f_min);
    highest_peaks_with(&psd.frequencies, &psd.density, 1, &settings)?
        .first()
        .map(|p| p.frequency)
        .ok_or(RideError::NoPeak)
}

/// Dominant period (s) from the spectral peak: the reciprocal of the
/// frequency of the highest peak above `f_min` Hz of a Hann-windowed
/// periodogram of the whole mean-removed record, zero-padded to at least
/// four times its length, with log-parabolic peak interpolation.
///
/// The resolution of the record is $1/T_\mathrm{record}$; the interpolation
/// brings the frequency error well below that for a clean oscillation.
/// Needs at least 8 samples.
pub fn dominant_period_psd(x: &[f64], sample_rate: f64, f_min: f64) -> Result<f64> {
    check_positive("sample_rate", sample_rate)?;
    check_signal(x)?;
    if x.len() < 8 {
        return Err(RideError::TooShort {
            needed: 8,
            found: x.len(),
        });
    }
    let nfft = (4 * x.len()).next_power_of_two();
    let settings = WelchSettings::new(sample_rate)
        .with_window(Window::Hann)
        .with_segment_length(x.len())
        .with_overlap(Overlap::Samples(0))
        .with_fft_length(nfft);
    let psd = welch(x, &settings)?;
    Ok(1.0 / dominant_frequency(&psd, f_min)?)
}

/// Result of [`free_decay`].
#[derive(Debug, Clone, PartialEq)]
pub struct Decay {
    /// Logarithmic decrement $\delta = \ln(h_j / h_{j+2})$ per full cycle.
    pub log_decrement: f64,
    /// Damping ratio $\zeta = \delta/\sqrt{4\pi^2 + \delta^2}$.
    pub damping_ratio: f64,
    /// Damped period $T_d$ in seconds (from the extremum times).
    pub damped_period: f64,
    /// The alternating extrema used, as (time in s, value), interpolated.
    pub extrema: Vec<(f64, f64)>,
}

impl Decay {
    /// Undamped natural frequency $f_n = 1/(T_d\sqrt{1-\zeta^2})$ in Hz.
    pub fn natural_frequency(&self) -> f64 {
        1.0 / (self.damped_period * (1.0 - self.damping_ratio.powi(2)).sqrt())
    }
}

/// Damping ratio from a logarithmic decrement, $\zeta = \delta/\sqrt{4\pi^2+\delta^2}$.
pub fn damping_ratio(log_decrement: f64) -> f64 {
    log_decrement / (4.0 * PI * PI + log_decrement * log_decrement).sqrt()
}

/// Logarithmic decrement from successive positive peak values measured from
/// the equilibrium, $p_0, p_1, \dots$ one cycle apart: the least-squares slope
/// of $\ln p_j$ against $j$, negated (equals $\ln(p_0/p_1)$ for two peaks).
pub fn log_decrement(peaks: &[f64]) -> Result<f64> {
    if peaks.len() < 2 {
        return Err(RideError::NotEnoughOscillations {
            what: "peaks",
            needed: 2,
            found: peaks.len(),
        });
    }
    check_signal(peaks)?;
    if let Some(i) = peaks.iter().position(|&p| p <= 0.0) {
        return Err(RideError::BadSetting {
            name: "peaks",
            value: peaks[i],
            reason: "peak values above the equilibrium must be > 0",
        });
    }
    let logs: Vec<f64> = peaks.iter().map(|p| p.ln()).collect();
    Ok(-slope(&logs))
}

/// Least-squares slope of `y` against its index.
fn slope(y: &[f64]) -> f64 {
    let n = y.len() as f64;
    let c = (n - 1.0) / 2.0;
    let m = y.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in y.iter().enumerate() {
        let t = i as f64 - c;
        sxy += t * (v - m);
        sxx += t * t;
    }
    sxy / sxx
}

/// Decay of a free (unforced) oscillation $x(t) = x_\infty + B e^{-\zeta\omega_n t}
/// \cos(\omega_d t + \varphi)$.
///
/// The signal is split into lobes between crossings of `level` (default:
/// the signal mean); the extremum of every complete lobe is located with a
/// parabola through its three highest (lowest) samples. The peak-to-peak
/// heights $h_j = |e_j - e_{j+1}|$ of successive extrema do not depend on the
/// unknown equilibrium $x_\infty$ and shrink by $e^{-\delta/2}$ per half
/// cycle, so $\delta$ is minus twice the least-squares slope of $\ln h_j$
/// against $j$, and $T_d$ twice the slope of the extremum times.
/// Needs at least three complete lobes. Meant for clean (simulated) decays:
/// noise that re-crosses the level splits lobes.
pub fn free_decay(x: &[f64], sample_rate: f64, level: Option<f64>) -> Result<Decay> {
    check_positive("sample_rate", sample_rate)?;
    check_signal(x)?;
    let level = match level {
        Some(l) if !l.is_finite() => {
            return Err(RideError::BadSetting {
                name: "level",
                value: l,
                reason: "must be finite",
            });
        }
        Some(l) => l,
        None => mean(x)?,
    };
    let above = |v: f64| v >= level;
    // Boundaries: first sample index of each lobe.
    let mut starts = Vec::new();
    for i in 1..x.len() {
        if above(x[i]) != above(x[i - 1]) {
            starts.push(i);
        }
    }
    let mut extrema = Vec::new();
    for w in starts.windows(2) {
        let (s, e) = (w[0], w[1]);
        let sign = if above(x[s]) { 1.0 } else { -1.0 };
        let mut k = s;
        for i in s..e {
            if sign * x[i] > sign * x[k] {
                k = i;
            }
        }
        let (delta, value) = if k > 0 && k + 1 < x.len() {
            let (d, v) = parabolic_vertex(sign * x[k - 1], sign * x[k], sign * x[k + 1]);
            (d, sign * v)
        } else {
            (0.0, x[k])
        };
        extrema.push(((k as f64 + delta) / sample_rate, value));
    }
    if extrema.len() < 3 {
        return Err(RideError::NotEnoughOscillations {
            what: "complete half-cycles",
            needed: 3,
            found: extrema.len(),
        });
    }
    let heights: Vec<f64> = extrema
        .windows(2)
        .map(|w| (w[0].1 - w[1].1).abs().max(f64::MIN_POSITIVE).ln())
        .collect();
    let times: Vec<f64> = extrema.iter().map(|e| e.0).collect();
    let delta = -2.0 * slope(&heights);
    Ok(Decay {
        log_decrement: delta,
        damping_ratio: damping_ratio(delta),
        damped_period: 2.0 * slope(&times),
        extrema,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors() {
        assert!(matches!(
            zero_crossing_period(&[1.0, 2.0, 3.0], 10.0),
            Err(RideError::NotEnoughOscillations { found: 1, .. })
                | Err(RideError::NotEnoughOscillations { found: 0, .. })
        ));
        assert!(matches!(
            steady_part(&[1.0], 1.0),
            Err(RideError::BadSetting { .. })
        ));
        assert!(matches!(
            free_decay(&[0.0, 1.0, 0.0], 0.0, None),
            Err(RideError::BadSetting {
                name: "sample_rate",
                ..
            })
        ));
        assert!(log_decrement(&[1.0]).is_err());
        assert!((log_decrement(&[2.0, 1.0]).unwrap() - 2f64.ln()).abs() < 1e-15);
    }
}
