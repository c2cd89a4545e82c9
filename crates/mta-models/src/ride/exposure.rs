//! Whole-body vibration exposure measures of ISO 2631-1:1997 clause 6.
//!
//! With $a_w(t)$ the frequency-weighted acceleration (m/s², see
//! [`iso2631`](super::iso2631)):
//!
//! - weighted RMS (6.1) $a_w = \bigl[\frac1T\int_0^T a_w^2\thinspace dt\bigr]^{1/2}$;
//! - running RMS by linear integration (6.3.1)
//!   $a_w(t_0) = \bigl[\frac1\tau\int_{t_0-\tau}^{t_0} a_w^2\thinspace dt\bigr]^{1/2}$,
//!   $\tau = 1$ s recommended, and the maximum transient vibration value
//!   $\mathrm{MTVV} = \max_{t_0} a_w(t_0)$;
//! - vibration dose value (6.3.2) $\mathrm{VDV} = \bigl[\int_0^T a_w^4\thinspace dt\bigr]^{1/4}$
//!   in m/s^1.75;
//! - crest factor $\max|a_w| / a_w$.
//!
//! Integrals are evaluated by the rectangle rule over the samples
//! ($dt = 1/f_s$), which is exact to rounding for a record spanning an
//! integer number of periods of a band-limited periodic signal.

use super::error::{Result, RideError, check_positive, check_signal};
use super::iso2631::{Weighting, WeightingFilter};
use super::psd::Psd;
use super::stats::{kahan_sum, rms};

/// Weighted RMS acceleration of the raw acceleration `a` (m/s², sampled at
/// `sample_rate` Hz): filters with [`WeightingFilter`] from rest, drops the
/// first `settle` seconds (start-up transient; 0 keeps everything) and
/// returns the RMS of the rest. The filter needs `sample_rate` above twice the weighting's
/// corners, i.e. above 200 Hz for the ISO 2631-1 weightings; for a record sampled at 200 Hz
/// or less weigh it with [`weight_in_frequency_domain`](super::weight_in_frequency_domain)
/// and take [`stats::rms`](super::stats::rms) of the result.
pub fn weighted_rms(a: &[f64], sample_rate: f64, weighting: Weighting, settle: f64) -> Result<f64> {
    if !(settle.is_finite() && settle >= 0.0) {
        return Err(RideError::BadSetting {
            name: "settle",
            value: settle,
            reason: "must be finite and >= 0",
        });
    }
    let aw = WeightingFilter::for_weighting(weighting, sample_rate)?.filter(a)?;
    let skip = (settle * sample_rate).round() as usize;
    if skip >= aw.len() {
        return Err(RideError::TooShort {
            needed: skip.saturating_add(1),
            found: aw.len(),
        });
    }
    rms(&aw[skip..])
}

/// Weighted RMS from a one-sided acceleration PSD (in (m/s²)²/Hz):
/// $a_w = \bigl[\sum_k |W(f_k)|^2 G(f_k)\thinspace \Delta f\bigr]^{1/2}$.
pub fn weighted_rms_from_psd(psd: &Psd, weighting: Weighting) -> Result<f64> {
    check_signal(&psd.density)?;
    let p = weighting.parameters();
    let df = psd.resolution();
    let sum = kahan_sum(
        psd.frequencies
            .iter()
            .zip(&psd.density)
            .map(|(&f, &g)| p.magnitude(f).powi(2) * g * df),
    );
    Ok(sum.sqrt())
}

/// Running RMS by linear integration over a window of `tau` seconds
/// (rounded to a whole number $W \ge 1$ of samples): element $i$ is the RMS of
/// samples $i, \dots, i + W - 1$, so the output has $N - W + 1$ values, the
/// first belonging to $t_0 = (W-1)/f_s$.
pub fn running_rms(aw: &[f64], sample_rate: f64, tau: f64) -> Result<Vec<f64>> {
    check_positive("sample_rate", sample_rate)?;
    check_positive("tau", tau)?;
    check_signal(aw)?;
    let w = ((tau * sample_rate).round() as usize).max(1);
    if w > aw.len() {
        return Err(RideError::TooShort {
            needed: w,
            found: aw.len(),
        });
    }
    let mut out = Vec::with_capacity(aw.len() - w + 1);
    let mut sum = 0.0;
    for i in 0..aw.len() {
        // Recompute exactly every window length to bound round-off drift.
        if i >= w && (i - w).is_multiple_of(w) {
            sum = kahan_sum(aw[i + 1 - w..i].iter().map(|v| v * v));
        } else if i >= w {
            sum -= aw[i - w] * aw[i - w];
        }
        sum += aw[i] * aw[i];
        if i + 1 >= w {
            out.push((sum.max(0.0) / w as f64).sqrt());
        }
    }
    Ok(out)
}

/// Maximum transient vibration value: the maximum of [`running_rms`]
/// (ISO 2631-1 recommends `tau = 1.0` s).
pub fn mtvv(aw: &[f64], sample_rate: f64, tau: f64) -> Result<f64> {
    Ok(running_rms(aw, sample_rate, tau)?
        .into_iter()
        .fold(0.0, f64::max))
}

/// Vibration dose value $\bigl[\sum_n a_{w,n}^4 / f_s\bigr]^{1/4}$ of the
/// weighted acceleration, in m/s^1.75 for `aw` in m/s².
pub fn vdv(aw: &[f64], sample_rate: f64) -> Result<f64> {
    check_positive("sample_rate", sample_rate)?;
    check_signal(aw)?;
    Ok((kahan_sum(aw.iter().map(|v| v.powi(4))) / sample_rate).powf(0.25))
}

/// Crest factor $\max_n |a_{w,n}| / a_{w,\mathrm{rms}}$ (0 for an all-zero signal).
pub fn crest_factor(aw: &[f64]) -> Result<f64> {
    let r = rms(aw)?;
    let peak = aw.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    Ok(if r > 0.0 { peak / r } else { 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_rms_of_a_step() {
        let x = [0.0, 0.0, 2.0, 2.0, 2.0, 2.0, 2.0];
        let r = running_rms(&x, 1.0, 2.0).unwrap();
        assert_eq!(r.len(), 6);
        assert!((r[0] - 0.0).abs() < 1e-15);
        assert!((r[1] - 2f64.sqrt()).abs() < 1e-15);
        assert!(r[2..].iter().all(|v| (v - 2.0).abs() < 1e-15));
        assert!((mtvv(&x, 1.0, 2.0).unwrap() - 2.0).abs() < 1e-15);
        assert!(running_rms(&x, 1.0, 10.0).is_err());
        assert!((crest_factor(&[1.0, -1.0, 1.0, -1.0]).unwrap() - 1.0).abs() < 1e-15);
        assert!((vdv(&[1.0; 16], 1.0).unwrap() - 2.0).abs() < 1e-15);
    }
}
