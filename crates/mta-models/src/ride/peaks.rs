//! Peaks of a sampled spectrum (or any sampled curve $y(f)$).
//!
//! A peak is a local maximum $y_{i-1} < y_i \ge \dots \ge y_{i+1}$ (a flat
//! top counts once, at its middle sample). Its *prominence* is defined as in
//! topography and in `scipy.signal.peak_prominences`: walking away from the
//! peak on each side until a strictly higher sample (or the end) is met, take
//! the lowest sample on each side; the prominence is the peak height minus the
//! higher of these two minima.
//!
//! The location between bins is refined by fitting a parabola through the
//! three samples around the maximum. With $a, b, c$ the values at bins
//! $i-1, i, i+1$ the vertex lies at
//!
//! $$ \delta = \frac{1}{2}\thinspace \frac{a - c}{a - 2b + c}, \qquad
//!    \hat y = b - \tfrac14 (a - c)\thinspace \delta, $$
//!
//! in bins from $i$ ($|\delta| \le \tfrac12$). The *log-parabolic* variant
//! applies the same fit to $\ln a, \ln b, \ln c$ (a Gaussian fit), which is
//! markedly more accurate on the main lobe of a windowed power spectrum: for
//! a sine between bins under a Hann window the frequency error is below 2 %
//! of a bin, against up to 12 % for the plain parabola (tests).

use super::error::{Result, RideError};

/// How the peak location and height are refined between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Interpolation {
    /// Report the sample itself.
    None,
    /// Parabola through the three samples around the maximum.
    Parabolic,
    /// Parabola through the logarithms of the three samples (Gaussian fit);
    /// falls back to [`Interpolation::Parabolic`] when a neighbour is below
    /// $10^{-6}$ times the maximum (an isolated line, or non-positive data).
    #[default]
    LogParabolic,
}

/// Selection criteria of [`find_peaks`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PeakSettings {
    /// Keep peaks at frequencies $\ge$ this (Hz).
    pub min_frequency: Option<f64>,
    /// Keep peaks at frequencies $\le$ this (Hz).
    pub max_frequency: Option<f64>,
    /// Keep peaks whose sample height is $\ge$ this.
    pub min_height: Option<f64>,
    /// Keep peaks whose prominence is $\ge$ this (same unit as the heights).
    pub min_prominence: Option<f64>,
    /// For [`highest_peaks_with`]: discard a peak closer than this (Hz) to a
    /// higher peak already kept.
    pub min_separation: Option<f64>,
    /// Refinement between samples.
    pub interpolation: Interpolation,
}

impl PeakSettings {
    /// Only peaks at or above `f_min` Hz.
    pub fn above(f_min: f64) -> Self {
        PeakSettings {
            min_frequency: Some(f_min),
            ..Self::default()
        }
    }
}

/// A peak of a sampled curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Index of the maximum sample.
    pub index: usize,
    /// Interpolated frequency (Hz, or the unit of the abscissa).
    pub frequency: f64,
    /// Interpolated height (unit of the ordinate).
    pub height: f64,
    /// Prominence of the sample maximum.
    pub prominence: f64,
}

fn check_curve(freq: &[f64], y: &[f64]) -> Result<()> {
    if y.is_empty() {
        return Err(RideError::EmptySignal);
    }
    if freq.len() != y.len() {
        return Err(RideError::LengthMismatch {
            what: "frequencies",
            expected: y.len(),
            found: freq.len(),
        });
    }
    for (index, &v) in freq.iter().chain(y).enumerate() {
        if !v.is_finite() {
            return Err(RideError::NonFinite {
                index: index % y.len(),
                value: v,
            });
        }
    }
    if let Some(i) = freq.windows(2).position(|w| w[1] <= w[0]) {
        return Err(RideError::BadSetting {
            name: "frequencies",
            value: freq[i + 1],
            reason: "frequencies must be strictly increasing",
        });
    }
    Ok(())
}

/// Indices of the local maxima of `y` (flat tops reported at their middle).
pub fn local_maxima(y: &[f64]) -> Vec<usize> {
    let mut out = Vec::new();
    let n = y.len();
    let mut i = 1;
    while i + 1 < n {
        if y[i - 1] < y[i] {
            let mut j = i;
            while j + 1 < n && y[j + 1] == y[i] {
                j += 1;
            }
            if j + 1 < n && y[j + 1] < y[i] {
                out.push((i + j) / 2);
            }
            i = j + 1;
        } else {
            i += 1;
        }
    }
    out
}

/// Prominence of the sample at `p` (see the module documentation); `None`
/// if `p` is out of range. (One entry of [`prominences`].)
pub fn prominence(y: &[f64], p: usize) -> Option<f64> {
    prominences(y).get(p).copied()
}

/// The prominence of every sample (see the module documentation): its height above the
/// higher of the lowest points between it and the nearest strictly higher sample on either
/// side (or the curve's end). In one pass from each end with a stack of the samples not yet
/// exceeded, each with the minimum since the one below it, so O(n) for any curve (walking
/// out from every peak took O(n²) on a decaying spectrum, minutes for 10⁶ bins).
pub fn prominences(y: &[f64]) -> Vec<f64> {
    let left = lowest_since_higher(y.iter().copied());
    let mut right = lowest_since_higher(y.iter().rev().copied());
    right.reverse();
    y.iter()
        .zip(left.iter().zip(&right))
        .map(|(&h, (&l, &r))| h - l.max(r))
        .collect()
}

/// For each sample of `y` in turn, the minimum of it and the samples before it back to the
/// nearest strictly higher one (exclusive), or to the start.
fn lowest_since_higher(y: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut stack: Vec<(f64, f64)> = Vec::new();
    y.map(|h| {
        let mut low = h;
        while let Some(&(v, since)) = stack.last() {
            if v > h {
                break;
            }
            low = low.min(since);
            stack.pop();
        }
        stack.push((h, low));
        low
    })
    .collect()
}

/// Vertex offset (in samples, within ±½) and height of the parabola through
/// `(a, b, c)` at abscissae −1, 0, 1.
pub fn parabolic_vertex(a: f64, b: f64, c: f64) -> (f64, f64) {
    let denom = a - 2.0 * b + c;
    if denom >= 0.0 || !denom.is_finite() {
        return (0.0, b);
    }
    let delta = (0.5 * (a - c) / denom).clamp(-0.5, 0.5);
    (delta, b - 0.25 * (a - c) * delta)
}

/// Log-parabolic refinement needs both neighbours above this fraction of the
/// maximum; otherwise the plain parabola is used.
const LOG_FLOOR: f64 = 1e-6;

fn refine(freq: &[f64], y: &[f64], i: usize, how: Interpolation) -> (f64, f64) {
    if i == 0 || i + 1 >= y.len() || how == Interpolation::None {
        return (freq[i], y[i]);
    }
    let (a, b, c) = (y[i - 1], y[i], y[i + 1]);
    let (delta, height) = match how {
        // Near-zero neighbours (an isolated line, e.g. a bin-centred sine
        // with a rectangular window) make the logarithms meaningless.
        Interpolation::LogParabolic if a.min(c) > LOG_FLOOR * b && b > 0.0 => {
            let (d, lh) = parabolic_vertex(a.ln(), b.ln(), c.ln());
            (d, lh.exp())
        }
        _ => parabolic_vertex(a, b, c),
    };
    let step = if delta >= 0.0 {
        freq[i + 1] - freq[i]
    } else {
        freq[i] - freq[i - 1]
    };
    (freq[i] + delta * step, height)
}

/// All peaks of $y(f)$ that satisfy `settings`, in frequency order.
///
/// `freq` must be strictly increasing and as long as `y`; both finite.
pub fn find_peaks(freq: &[f64], y: &[f64], settings: &PeakSettings) -> Result<Vec<Peak>> {
    check_curve(freq, y)?;
    let mut out = Vec::new();
    let proms = prominences(y);
    for i in local_maxima(y) {
        if settings.min_height.is_some_and(|h| y[i] < h) {
            continue;
        }
        let prom = proms[i];
        if settings.min_prominence.is_some_and(|p| prom < p) {
            continue;
        }
        let (frequency, height) = refine(freq, y, i, settings.interpolation);
        if settings.min_frequency.is_some_and(|f| frequency < f)
            || settings.max_frequency.is_some_and(|f| frequency > f)
        {
            continue;
        }
        out.push(Peak {
            index: i,
            frequency,
            height,
            prominence: prom,
        });
    }
    Ok(out)
}

/// The `n` highest peaks satisfying `settings` (by interpolated height),
/// returned in frequency order. Fewer than `n` are returned when fewer exist.
pub fn highest_peaks_with(
    freq: &[f64],
    y: &[f64],
    n: usize,
    settings: &PeakSettings,
) -> Result<Vec<Peak>> {
    let mut all = find_peaks(freq, y, settings)?;
    all.sort_by(|a, b| b.height.total_cmp(&a.height));
    let mut kept: Vec<Peak> = Vec::with_capacity(n);
    for p in all {
        if kept.len() == n {
            break;
        }
        let far = settings
            .min_separation
            .is_none_or(|d| kept.iter().all(|k| (k.frequency - p.frequency).abs() >= d));
        if far {
            kept.push(p);
        }
    }
    kept.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    Ok(kept)
}

/// The `n` highest peaks at or above `f_min` Hz, in frequency order, with
/// log-parabolic refinement (e.g. the four highest peaks above 10 Hz).
pub fn highest_peaks(freq: &[f64], y: &[f64], n: usize, f_min: f64) -> Result<Vec<Peak>> {
    highest_peaks_with(freq, y, n, &PeakSettings::above(f_min))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stack pass gives the walk-out definition's prominence at every sample, on curves
    /// with plateaus, ties and long decays.
    #[test]
    fn prominences_equal_the_walk_out_definition() {
        let walk = |y: &[f64], p: usize| {
            let h = y[p];
            let lowest = |it: &mut dyn Iterator<Item = &f64>| {
                let mut m = h;
                for &v in it {
                    if v > h {
                        break;
                    }
                    m = m.min(v);
                }
                m
            };
            h - lowest(&mut y[..p].iter().rev()).max(lowest(&mut y[p + 1..].iter()))
        };
        let mut seed = 12345u64;
        for len in [1, 2, 3, 10, 200] {
            // Three levels without the decay: ties and plateaus; with it: long decays.
            for (levels, decay) in [(3u64, 0.0), (3, 1.0), (1000, 1.0), (1000, 1e4)] {
                let y: Vec<f64> = (0..len)
                    .map(|i| {
                        seed = seed
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407);
                        ((seed >> 33) % levels) as f64 + decay / (1.0 + i as f64)
                    })
                    .collect();
                let all = prominences(&y);
                for (p, &prom) in all.iter().enumerate() {
                    assert_eq!(prom, walk(&y, p), "{y:?} at {p}");
                }
            }
        }
    }

    #[test]
    fn maxima_plateaus_and_prominence() {
        let y = [0.0, 1.0, 0.5, 2.0, 2.0, 2.0, 0.0, 3.0, 3.0];
        assert_eq!(local_maxima(&y), vec![1, 4]);
        assert_eq!(prominence(&y, 1), Some(0.5));
        assert_eq!(prominence(&y, 4), Some(2.0));
        assert_eq!(prominence(&y, 9), None);
    }

    #[test]
    fn parabola_is_exact_on_a_parabola() {
        // y = 5 - (x - 0.3)^2 at x = -1, 0, 1
        let f = |x: f64| 5.0 - (x - 0.3) * (x - 0.3);
        let (d, h) = parabolic_vertex(f(-1.0), f(0.0), f(1.0));
        assert!((d - 0.3).abs() < 1e-14 && (h - 5.0).abs() < 1e-14);
    }

    #[test]
    fn selection() {
        let f: Vec<f64> = (0..9).map(|i| i as f64).collect();
        let y = [0.0, 1.0, 0.0, 5.0, 0.0, 2.0, 0.0, 4.0, 0.0];
        let s = PeakSettings {
            interpolation: Interpolation::None,
            ..PeakSettings::above(2.0)
        };
        let p = highest_peaks_with(&f, &y, 2, &s).unwrap();
        assert_eq!(p.iter().map(|p| p.index).collect::<Vec<_>>(), vec![3, 7]);
        let s = PeakSettings {
            min_separation: Some(5.0),
            ..s
        };
        let p = highest_peaks_with(&f, &y, 2, &s).unwrap();
        assert_eq!(p.iter().map(|p| p.index).collect::<Vec<_>>(), vec![3]);
        assert!(matches!(
            find_peaks(&f[..3], &y, &s),
            Err(RideError::LengthMismatch { .. })
        ));
        let bad = [0.0, 1.0, 1.0];
        assert!(matches!(
            find_peaks(&bad, &[0.0, 1.0, 0.0], &s),
            Err(RideError::BadSetting { .. })
        ));
    }
}
