//! Basic statistics of a sampled signal: mean, RMS, standard deviation, quantiles.
//!
//! All functions reject empty signals and non-finite samples with a
//! [`RideError`].

use super::error::{Result, RideError, check_signal};

/// Arithmetic mean $\bar x = \frac1N\sum_{n} x_n$.
///
/// ```
/// use mta_models::ride::stats::mean;
/// assert_eq!(mean(&[1.0, 2.0, 6.0]).unwrap(), 3.0);
/// ```
pub fn mean(x: &[f64]) -> Result<f64> {
    check_signal(x)?;
    Ok(kahan_sum(x.iter().copied()) / x.len() as f64)
}

/// Root mean square about zero, $\sqrt{\frac1N\sum_n x_n^2}$ (same unit as `x`).
pub fn rms(x: &[f64]) -> Result<f64> {
    check_signal(x)?;
    Ok((kahan_sum(x.iter().map(|v| v * v)) / x.len() as f64).sqrt())
}

/// Population standard deviation $\sqrt{\frac1N\sum_n (x_n-\bar x)^2}$,
/// i.e. the RMS of the mean-removed signal.
pub fn std_dev(x: &[f64]) -> Result<f64> {
    let m = mean(x)?;
    Ok((kahan_sum(x.iter().map(|v| (v - m) * (v - m))) / x.len() as f64).sqrt())
}

/// Quantile `q` ($0 \le q \le 1$) with linear interpolation between order
/// statistics (the default "linear" rule of `numpy.quantile`).
///
/// Allocates a sorted copy of `x`.
pub fn quantile(x: &[f64], q: f64) -> Result<f64> {
    check_signal(x)?;
    if !(0.0..=1.0).contains(&q) {
        return Err(RideError::BadSetting {
            name: "q",
            value: q,
            reason: "must lie in [0, 1]",
        });
    }
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    Ok(sorted_quantile(&s, q))
}

/// Quantile of an already sorted, non-empty slice (linear interpolation).
pub(crate) fn sorted_quantile(s: &[f64], q: f64) -> f64 {
    let pos = q * (s.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(s.len() - 1);
    let frac = pos - lo as f64;
    s[lo] + frac * (s[hi] - s[lo])
}

/// Compensated (Kahan–Babuška/Neumaier) summation, to keep long records accurate.
pub(crate) fn kahan_sum(it: impl Iterator<Item = f64>) -> f64 {
    let mut sum = 0.0_f64;
    let mut c = 0.0_f64;
    for v in it {
        let t = sum + v;
        if sum.abs() >= v.abs() {
            c += (sum - t) + v;
        } else {
            c += (v - t) + sum;
        }
        sum = t;
    }
    sum + c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basic_statistics() {
        let x = [1.0, -1.0, 1.0, -1.0];
        assert_eq!(mean(&x).unwrap(), 0.0);
        assert_eq!(rms(&x).unwrap(), 1.0);
        assert_eq!(std_dev(&[2.0, 4.0]).unwrap(), 1.0);
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5).unwrap(), 2.0);
        assert_eq!(quantile(&[0.0, 1.0], 0.25).unwrap(), 0.25);
    }

    #[test]
    fn errors() {
        assert_eq!(mean(&[]), Err(RideError::EmptySignal));
        assert!(matches!(
            rms(&[0.0, f64::NAN]),
            Err(RideError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            quantile(&[1.0], 1.5),
            Err(RideError::BadSetting { name: "q", .. })
        ));
    }
}
