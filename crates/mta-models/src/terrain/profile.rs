//! Longitudinal (single-track) profiles $h(s)$.

use std::sync::Arc;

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
}
