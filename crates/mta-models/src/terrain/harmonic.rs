//! Sums of harmonics in space: the paper's eq. (20) made spatial.

use super::error::{finite, positive};
use super::segment::sinc;
use super::{LongitudinalProfile, TerrainError};
use std::f64::consts::TAU;

/// One term of a time-domain harmonic series as the paper writes it in
/// eq. (20): $A \sin(2\pi f t + \varphi)$.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimeHarmonic {
    /// Amplitude $A$, metres.
    pub amplitude: f64,
    /// Frequency $f$ in hertz (cycles per second), at the stated speed.
    pub frequency: f64,
    /// Phase $\varphi$ in radians.
    pub phase: f64,
}

/// One term of a spatial harmonic series: $A \sin(2\pi n s + \varphi)$.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpatialHarmonic {
    /// Amplitude $A$, metres.
    pub amplitude: f64,
    /// Spatial frequency $n$ in cycles per metre (wavelength $1/n$).
    pub wavenumber: f64,
    /// Phase $\varphi$ in radians.
    pub phase: f64,
}

/// A longitudinal profile that is a finite sum of spatial harmonics plus a
/// constant offset:
///
/// $$h(s) = h_0 + \sum_k A_k \sin\left(2\pi n_k s + \varphi_k\right).$$
///
/// This is the paper's eq. (20),
/// $h(t) = \sum_k A_k \sin(\omega_k t + \varphi_k)$, moved from time to
/// space: a harmonic measured at frequency $f_k$ while driving at the
/// nominal speed $v_0$ has the spatial frequency $n_k = f_k / v_0$. A wheel
/// crossing the profile at another speed $v$ then sees $f = n_k v$, and an
/// axle $l$ behind sees the same signal $l/v$ later (eq. (7)).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HarmonicProfile {
    offset: f64,
    harmonics: Vec<SpatialHarmonic>,
}

impl HarmonicProfile {
    /// A profile from spatial harmonics and an offset $h_0$ (metres).
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] if the offset or any amplitude,
    /// wavenumber or phase is not finite, or a wavenumber is negative
    /// (fields `offset`, `amplitude`, `wavenumber`, `phase`).
    pub fn new(offset: f64, harmonics: Vec<SpatialHarmonic>) -> Result<Self, TerrainError> {
        finite("offset", offset)?;
        for hk in &harmonics {
            finite("amplitude", hk.amplitude)?;
            finite("phase", hk.phase)?;
            if !(hk.wavenumber.is_finite() && hk.wavenumber >= 0.0) {
                return Err(TerrainError::InvalidParameter {
                    field: "wavenumber",
                    value: hk.wavenumber,
                    reason: "must be finite and >= 0",
                });
            }
        }
        Ok(Self { offset, harmonics })
    }

    /// Converts time-domain harmonics (amplitude, frequency in Hz, phase)
    /// observed at the nominal speed `v_nominal` (m/s) into a spatial
    /// profile with $n_k = f_k / v_0$; the phases are kept, so the profile
    /// crossed from $s = 0$ at $v_0$ reproduces $h(t)$ exactly.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] for a non-positive or non-finite
    /// `v_nominal`, a negative or non-finite `frequency`, or non-finite
    /// values as in [`new`](Self::new).
    pub fn from_time_harmonics(
        offset: f64,
        harmonics: &[TimeHarmonic],
        v_nominal: f64,
    ) -> Result<Self, TerrainError> {
        let v = positive("v_nominal", v_nominal)?;
        let mut spatial = Vec::with_capacity(harmonics.len());
        for th in harmonics {
            if !(th.frequency.is_finite() && th.frequency >= 0.0) {
                return Err(TerrainError::InvalidParameter {
                    field: "frequency",
                    value: th.frequency,
                    reason: "must be finite and >= 0",
                });
            }
            spatial.push(SpatialHarmonic {
                amplitude: th.amplitude,
                wavenumber: th.frequency / v,
                phase: th.phase,
            });
        }
        Self::new(offset, spatial)
    }

    /// The constant offset $h_0$, metres.
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// The spatial harmonics.
    pub fn harmonics(&self) -> &[SpatialHarmonic] {
        &self.harmonics
    }

    /// The harmonics as seen in time by a wheel crossing the profile from
    /// $s = 0$ at speed `v` (m/s): $f_k = n_k v$, same amplitudes and phases.
    pub fn time_harmonics(&self, v: f64) -> Vec<TimeHarmonic> {
        self.harmonics
            .iter()
            .map(|hk| TimeHarmonic {
                amplitude: hk.amplitude,
                frequency: hk.wavenumber * v,
                phase: hk.phase,
            })
            .collect()
    }

    /// The same profile moved by `ds` metres: the result at $s$ equals this
    /// profile at $s + \Delta s$ (phases advanced by $2\pi n_k \Delta s$,
    /// reduced to $[0, 2\pi)$).
    pub fn advanced_by(&self, ds: f64) -> Self {
        Self {
            offset: self.offset,
            harmonics: self
                .harmonics
                .iter()
                .map(|hk| SpatialHarmonic {
                    phase: (hk.phase + TAU * hk.wavenumber * ds).rem_euclid(TAU),
                    ..*hk
                })
                .collect(),
        }
    }

    /// A bound on the $m$-th derivative of the profile,
    /// $\max_s |h^{(m)}(s)| \le \sum_k |A_k| (2\pi n_k)^m$ (for $m \ge 1$; the sum
    /// without the offset for $m = 0$): the constant of the interpolation error bounds of
    /// [`TabulatedProfile`](super::TabulatedProfile).
    pub fn derivative_bound(&self, order: i32) -> f64 {
        self.harmonics
            .iter()
            .map(|hk| hk.amplitude.abs() * (TAU * hk.wavenumber).powi(order))
            .sum()
    }

    /// Variance of the oscillating part over a common period,
    /// $\sum_k A_k^2/2$ (harmonics with $n_k > 0$ and distinct frequencies).
    pub fn variance(&self) -> f64 {
        self.harmonics
            .iter()
            .filter(|hk| hk.wavenumber > 0.0)
            .map(|hk| 0.5 * hk.amplitude * hk.amplitude)
            .sum()
    }
}

impl LongitudinalProfile for HarmonicProfile {
    fn h(&self, s: f64) -> f64 {
        self.offset
            + self
                .harmonics
                .iter()
                .map(|hk| hk.amplitude * (TAU * hk.wavenumber * s + hk.phase).sin())
                .sum::<f64>()
    }

    fn slope(&self, s: f64) -> f64 {
        self.harmonics
            .iter()
            .map(|hk| {
                let k = TAU * hk.wavenumber;
                hk.amplitude * k * (k * s + hk.phase).cos()
            })
            .sum()
    }

    /// One `sin_cos` per harmonic instead of a `sin` for the height and a `cos` for the
    /// slope; the same arguments as [`h`](Self::h) and [`slope`](Self::slope), so the results
    /// agree with them to rounding.
    fn h_and_slope(&self, s: f64) -> (f64, f64) {
        let (mut h, mut g) = (0.0, 0.0);
        for hk in &self.harmonics {
            let k = TAU * hk.wavenumber;
            let (sin, cos) = (k * s + hk.phase).sin_cos();
            h += hk.amplitude * sin;
            g += hk.amplitude * k * cos;
        }
        (self.offset + h, g)
    }

    /// Exact: over $[c - \ell, c + \ell]$ each harmonic's mean is its value at the centre
    /// times $\operatorname{sinc}(k\ell) = \sin(k\ell)/(k\ell)$, $k = 2\pi n$, for the
    /// height and for the slope alike.
    fn interval_mean(&self, a: f64, b: f64) -> (f64, f64) {
        let (c, l) = (0.5 * (a + b), 0.5 * (b - a));
        let (mut h, mut g) = (0.0, 0.0);
        for hk in &self.harmonics {
            let k = TAU * hk.wavenumber;
            let (sin, cos) = (k * c + hk.phase).sin_cos();
            let w = hk.amplitude * sinc(k * l);
            h += w * sin;
            g += w * k * cos;
        }
        (self.offset + h, g)
    }
}
