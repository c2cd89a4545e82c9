//! Axis ranges and tick label formatting.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

/// The range of the finite values of `values` (`None` when there are none).
pub(crate) fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// A drawable linear range: finite, of non-zero width, padded by `pad` of its width on each
/// side; `0..1` when there is no data.
pub(crate) fn linear_range(data: Option<(f64, f64)>, pad: f64) -> Range<f64> {
    let Some((lo, hi)) = data else {
        return 0.0..1.0;
    };
    // Keep well inside f64 so that the padding and the tick computation stay finite.
    let lo = lo.clamp(-1e300, 1e300);
    let hi = hi.clamp(-1e300, 1e300);
    let mid = 0.5 * (lo + hi);
    let min_span = 1e-9 * mid.abs().max(1e-300);
    let span = hi - lo;
    if span <= min_span {
        let half = if mid == 0.0 { 1.0 } else { 0.05 * mid.abs() };
        return (mid - half)..(mid + half);
    }
    (lo - pad * span)..(hi + pad * span)
}

/// A drawable logarithmic range over positive data, padded by `pad` of its width in decades
/// on each side; `1..10` when there is no data.
pub(crate) fn log_range(data: Option<(f64, f64)>, pad: f64) -> Range<f64> {
    let Some((lo, hi)) = data else {
        return 1.0..10.0;
    };
    let (lo, hi) = (lo.max(1e-300), hi.min(1e300));
    let ratio = hi / lo;
    if ratio < 1.0 + 1e-9 {
        return (lo / 2.0)..(hi * 2.0);
    }
    let f = ratio.powf(pad);
    (lo / f)..(hi * f)
}

/// The tick positions plotters draws on a linear axis over `range` with at most `n` labels.
pub(crate) fn linear_ticks(range: &Range<f64>, n: usize) -> Vec<f64> {
    RangedCoordf64::from(range.clone()).key_points(n)
}

/// Ticks of a logarithmic axis over `range` (positive), at most `n` of them: at 1, 2, 5 or
/// 1, 3 times the powers of ten, or the powers of ten (every k-th when there are many decades);
/// ticks of a linear axis when the range is too narrow for two of those.
pub(crate) fn log_ticks(range: &Range<f64>, n: usize) -> Vec<f64> {
    let (lo, hi) = (range.start.min(range.end), range.start.max(range.end));
    if n == 0 || lo.is_nan() || lo <= 0.0 || !hi.is_finite() {
        return Vec::new();
    }
    let e0 = lo.log10().floor() as i32;
    let e1 = hi.log10().ceil() as i32;
    let within = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let with_mantissas = |m: &[f64], every: i32| -> Vec<f64> {
        (e0..=e1)
            .filter(|e| (e - e0) % every == 0)
            .flat_map(|e| m.iter().map(move |m| m * 10f64.powi(e)))
            .filter(|v| within(*v))
            .collect()
    };
    for m in [&[1.0, 2.0, 5.0][..], &[1.0, 3.0][..], &[1.0][..]] {
        let ticks = with_mantissas(m, 1);
        if ticks.len() <= n {
            if ticks.len() >= 2 {
                return ticks;
            }
            // Narrow: a linear axis's ticks read better.
            let linear = linear_ticks(&(lo..hi), n);
            return if linear.len() >= ticks.len() {
                linear
            } else {
                ticks
            };
        }
    }
    let decades = (e1 - e0 + 1) as usize;
    let every = decades.div_ceil(n.max(1)).max(1) as i32;
    with_mantissas(&[1.0], every)
}

/// A logarithmic axis over a positive range, with the ticks of [`log_ticks`].
#[derive(Debug, Clone)]
pub(crate) struct LogAxis {
    range: Range<f64>,
    ln: (f64, f64),
}

impl LogAxis {
    /// The axis over `range` (positive, non-empty, as made by [`log_range`]).
    pub(crate) fn new(range: Range<f64>) -> Self {
        let ln = (range.start.ln(), range.end.ln());
        Self { range, ln }
    }
}

impl Ranged for LogAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let span = self.ln.1 - self.ln.0;
        let f = if *value > 0.0 && span > 0.0 {
            ((value.ln() - self.ln.0) / span).clamp(-10.0, 11.0)
        } else {
            0.0
        };
        limit.0 + (f64::from(limit.1 - limit.0) * f + 1e-3).floor() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        log_ticks(&self.range, hint.max_num_points())
    }

    fn range(&self) -> Range<f64> {
        self.range.clone()
    }
}

/// Formats the tick labels of a linear axis with one number of decimals for all of them: the
/// fewest that tell neighbouring ticks apart. Large or tiny magnitudes use `e` notation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinearFormat {
    decimals: usize,
    /// Exponent of the scientific notation, if used.
    exponent: Option<i32>,
}

impl LinearFormat {
    /// The format for the given ticks.
    pub(crate) fn for_ticks(ticks: &[f64]) -> Self {
        let max_abs = ticks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let step = ticks
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .filter(|s| *s > 0.0)
            .fold(f64::INFINITY, f64::min);
        let step = if step.is_finite() {
            step
        } else if max_abs > 0.0 {
            max_abs
        } else {
            1.0
        };
        let exponent = if max_abs >= 1e5 || (max_abs > 0.0 && max_abs < 1e-3) {
            Some(max_abs.log10().floor() as i32)
        } else {
            None
        };
        let scaled_step = match exponent {
            Some(e) => step / 10f64.powi(e),
            None => step,
        };
        Self {
            decimals: decimals_for(scaled_step),
            exponent,
        }
    }

    /// The label of the tick at `v`.
    pub(crate) fn format(&self, v: f64) -> String {
        match self.exponent {
            None => clean_zero(format!("{:.*}", self.decimals, v)),
            Some(_) if v == 0.0 => "0".to_string(),
            Some(e) => {
                let m = v / 10f64.powi(e);
                format!("{}e{e}", clean_zero(format!("{:.*}", self.decimals, m)))
            }
        }
    }
}

/// The fewest decimals (at most 10) that write `step` exactly to a part in a thousand.
fn decimals_for(step: f64) -> usize {
    (0..=10)
        .find(|&d| {
            let s = step * 10f64.powi(d as i32);
            (s - s.round()).abs() <= 1e-3 * s.max(1e-300)
        })
        .unwrap_or(10)
}

/// `-0`, `-0.00`, ... as `0`, `0.00`, ...
fn clean_zero(s: String) -> String {
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// A label for a tick of a logarithmic axis: up to 3 significant digits, `e` notation for
/// large or tiny magnitudes.
pub(crate) fn format_log(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let d = (2 - e).max(0) as usize;
        trim_decimals(format!("{v:.d$}"))
    } else {
        let m = v / 10f64.powi(e);
        format!("{}e{e}", trim_decimals(format!("{m:.2}")))
    }
}

fn trim_decimals(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_labels() {
        let f = LinearFormat::for_ticks(&[-0.06, -0.04, -0.02, 0.0, 0.02]);
        assert_eq!(f.format(-0.04), "-0.04");
        assert_eq!(f.format(0.0), "0.00");
        assert_eq!(f.format(-1e-17), "0.00");
        let f = LinearFormat::for_ticks(&[0.0, 2.5, 5.0]);
        assert_eq!(f.format(2.5), "2.5");
        let f = LinearFormat::for_ticks(&[0.0, 100.0, 200.0]);
        assert_eq!(f.format(200.0), "200");
        let f = LinearFormat::for_ticks(&[0.0, 2e5, 4e5]);
        assert_eq!(f.format(4e5), "4e5");
        let f = LinearFormat::for_ticks(&[1e-4, 2e-4]);
        assert_eq!(f.format(2e-4), "2e-4");
        let f = LinearFormat::for_ticks(&[]);
        assert_eq!(f.format(1.0), "1");
    }

    #[test]
    fn log_labels() {
        assert_eq!(format_log(100.0), "100");
        assert_eq!(format_log(0.01), "0.01");
        assert_eq!(format_log(2.5), "2.5");
        assert_eq!(format_log(1e-5), "1e-5");
        assert_eq!(format_log(3e6), "3e6");
    }

    #[test]
    fn log_tick_choice() {
        assert_eq!(log_ticks(&(0.04..1.1), 8), vec![0.05, 0.1, 0.2, 0.5, 1.0]);
        assert_eq!(
            log_ticks(&(1e-3..1e3), 8),
            vec![1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1e3]
        );
        let many = log_ticks(&(1e-12..1e12), 6);
        assert!(many.len() <= 6 && many.len() >= 3, "{many:?}");
        let narrow = log_ticks(&(0.31..0.45), 6);
        assert!(
            narrow.len() >= 2
                && narrow
                    .iter()
                    .all(|v| (0.31 - 1e-12..=0.45 + 1e-12).contains(v)),
            "{narrow:?}"
        );
        assert!(log_ticks(&(0.0..1.0), 6).is_empty());
        let axis = LogAxis::new(1.0..100.0);
        assert_eq!(axis.map(&10.0, (0, 100)), 50);
        assert_eq!(axis.map(&f64::NAN, (0, 100)), 0);
        assert_eq!(axis.map(&-1.0, (0, 100)), 0);
    }

    #[test]
    fn ranges() {
        assert_eq!(linear_range(None, 0.05), 0.0..1.0);
        assert_eq!(linear_range(Some((0.0, 0.0)), 0.05), -1.0..1.0);
        let r = linear_range(Some((2.0, 2.0)), 0.05);
        assert!(r.start < 2.0 && r.end > 2.0);
        let r = linear_range(Some((f64::MIN, f64::MAX)), 0.05);
        assert!(r.start.is_finite() && r.end.is_finite());
        assert_eq!(log_range(None, 0.05), 1.0..10.0);
        let r = log_range(Some((3.0, 3.0)), 0.05);
        assert!(r.start < 3.0 && r.end > 3.0);
        assert_eq!(
            finite_range([f64::NAN, 1.0, f64::INFINITY, -2.0]),
            Some((-2.0, 1.0))
        );
        assert_eq!(finite_range([f64::NAN]), None);
    }
}
