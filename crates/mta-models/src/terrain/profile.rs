//! Longitudinal (single-track) profiles $h(s)$.

use std::sync::Arc;

use super::segment::{POINT_INTERVAL, gauss_legendre_mean};

/// A height profile along one wheel track, as a function of the distance
/// $s$ (metres) travelled along X.
///
/// The building block of [`TwoTrack`](super::TwoTrack): tracks may be
/// harmonic ([`HarmonicProfile`](super::HarmonicProfile)), measured
/// ([`SampledProfile`](super::SampledProfile)) or random
/// ([`PeriodicSampledProfile`](super::PeriodicSampledProfile) from
/// [`iso8608`](super::iso8608)). Evaluation is allocation-free and total
/// (finite for every finite $s$).
pub trait LongitudinalProfile: Send + Sync + std::fmt::Debug {
    /// Height $h(s)$ in metres.
    fn h(&self, s: f64) -> f64;

    /// Slope $\mathrm dh/\mathrm ds$ (dimensionless).
    fn slope(&self, s: f64) -> f64;

    /// Height and slope together; implementations override it when the two share work
    /// (one `sin_cos` per harmonic, one table lookup), since every wheel needs both.
    #[inline]
    fn h_and_slope(&self, s: f64) -> (f64, f64) {
        (self.h(s), self.slope(s))
    }

    /// Mean height and mean slope over $[a, b]$ ($a \le b$):
    /// $\big(\frac{1}{b-a}\int_a^b h,\ \frac{h(b) - h(a)}{b - a}\big)$, the values at the
    /// midpoint for an interval shorter than [`POINT_INTERVAL`](super::segment::POINT_INTERVAL).
    ///
    /// The default integrates the height by composite 3-point Gauss–Legendre on panels of at
    /// most [`MAX_PANEL`](super::segment::MAX_PANEL) (error stated there); the slope's mean is
    /// exact for any continuous profile. Profiles with structure override it exactly.
    fn interval_mean(&self, a: f64, b: f64) -> (f64, f64) {
        if (b - a).is_nan() || b - a < POINT_INTERVAL {
            return self.h_and_slope(0.5 * (a + b));
        }
        let (h, _, _) = gauss_legendre_mean(a, b, |s| (self.h(s), 0.0, 0.0));
        (h, (self.h(b) - self.h(a)) / (b - a))
    }
}

impl<T: LongitudinalProfile + ?Sized> LongitudinalProfile for Box<T> {
    fn h(&self, s: f64) -> f64 {
        (**self).h(s)
    }
    fn slope(&self, s: f64) -> f64 {
        (**self).slope(s)
    }
    fn h_and_slope(&self, s: f64) -> (f64, f64) {
        (**self).h_and_slope(s)
    }
    fn interval_mean(&self, a: f64, b: f64) -> (f64, f64) {
        (**self).interval_mean(a, b)
    }
}

impl<T: LongitudinalProfile + ?Sized> LongitudinalProfile for Arc<T> {
    fn h(&self, s: f64) -> f64 {
        (**self).h(s)
    }
    fn slope(&self, s: f64) -> f64 {
        (**self).slope(s)
    }
    fn h_and_slope(&self, s: f64) -> (f64, f64) {
        (**self).h_and_slope(s)
    }
    fn interval_mean(&self, a: f64, b: f64) -> (f64, f64) {
        (**self).interval_mean(a, b)
    }
}

impl<T: LongitudinalProfile + ?Sized> LongitudinalProfile for &T {
    fn h(&self, s: f64) -> f64 {
        (**self).h(s)
    }
    fn slope(&self, s: f64) -> f64 {
        (**self).slope(s)
    }
    fn h_and_slope(&self, s: f64) -> (f64, f64) {
        (**self).h_and_slope(s)
    }
    fn interval_mean(&self, a: f64, b: f64) -> (f64, f64) {
        (**self).interval_mean(a, b)
    }
}

/// A constant single-track profile $h(s) = c$.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConstantProfile {
    /// The constant height in metres.
    pub height: f64,
}

impl LongitudinalProfile for ConstantProfile {
    fn h(&self, _s: f64) -> f64 {
        self.height
    }
    fn slope(&self, _s: f64) -> f64 {
        0.0
    }
    fn interval_mean(&self, _a: f64, _b: f64) -> (f64, f64) {
        (self.height, 0.0)
    }
}
