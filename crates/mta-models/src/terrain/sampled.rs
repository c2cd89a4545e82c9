//! Profiles given by samples: measured (linear interpolation) and periodic
//! uniform grids (cubic interpolation).

use super::error::positive;
use super::segment::{HermiteCell, POINT_INTERVAL, cumulative, hermite_mean, reciprocals};
use super::{LongitudinalProfile, TerrainError};

/// A profile known at strictly increasing distances $s_0 < s_1 < \dots$,
/// linearly interpolated in between.
///
/// Outside $[s_0, s_{N-1}]$ the end heights are **held constant** (slope
/// zero) rather than reported as an error: evaluation happens inside the
/// integrator and must be total. Check [`range`](Self::range) against the
/// distance a simulation will cover before running it.
///
/// The slope is that of the segment containing $s$; at an interior sample
/// the segment to its right is used.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledProfile {
    s: Vec<f64>,
    h: Vec<f64>,
    /// Trapezoid integrals from the first sample to each sample, m² (for the exact
    /// [`interval_mean`](LongitudinalProfile::interval_mean)).
    cumulative: Vec<f64>,
}

impl SampledProfile {
    /// A profile from distances `s` (metres, strictly increasing, finite)
    /// and heights `h` (metres, finite), at least two samples.
    ///
    /// # Errors
    /// [`TerrainError::InvalidSamples`] naming the first bad index.
    pub fn new(s: Vec<f64>, h: Vec<f64>) -> Result<Self, TerrainError> {
        if s.len() != h.len() {
            return Err(TerrainError::InvalidSamples {
                index: s.len().min(h.len()),
                reason: "distance and height vectors differ in length",
            });
        }
        if s.len() < 2 {
            return Err(TerrainError::InvalidSamples {
                index: s.len(),
                reason: "at least two samples are required",
            });
        }
        for i in 0..s.len() {
            if !s[i].is_finite() || !h[i].is_finite() {
                return Err(TerrainError::InvalidSamples {
                    index: i,
                    reason: "distance and height must be finite",
                });
            }
            if i > 0 && s[i] <= s[i - 1] {
                return Err(TerrainError::InvalidSamples {
                    index: i,
                    reason: "distances must increase strictly",
                });
            }
        }
        let mut cumulative = Vec::with_capacity(s.len());
        let mut acc = 0.0;
        cumulative.push(acc);
        for i in 1..s.len() {
            acc += 0.5 * (s[i] - s[i - 1]) * (h[i] + h[i - 1]);
            cumulative.push(acc);
        }
        Ok(Self { s, h, cumulative })
    }

    /// The antiderivative $\int_{s_0}^s h$ (with the constant continuation outside) and
    /// the height at `s`.
    fn antiderivative(&self, s: f64) -> (f64, f64) {
        let h = self.h(s);
        let area = match self.segment(s) {
            Some(i) => self.cumulative[i] + 0.5 * (s - self.s[i]) * (self.h[i] + h),
            None if s < self.s[0] => (s - self.s[0]) * self.h[0],
            None => {
                let n = self.s.len() - 1;
                self.cumulative[n] + (s - self.s[n]) * self.h[n]
            }
        };
        (area, h)
    }

    /// The sample distances, metres.
    pub fn distances(&self) -> &[f64] {
        &self.s
    }

    /// The sample heights, metres.
    pub fn heights(&self) -> &[f64] {
        &self.h
    }

    /// First and last sample distance: the range with data.
    pub fn range(&self) -> (f64, f64) {
        (self.s[0], self.s[self.s.len() - 1])
    }

    /// Index `i` of the segment `[s_i, s_{i+1}]` used at `s`, or `None`
    /// outside the data (or for NaN).
    #[inline]
    fn segment(&self, s: f64) -> Option<usize> {
        let n = self.s.len();
        if !(s >= self.s[0] && s <= self.s[n - 1]) {
            return None;
        }
        // First index with s_i > s, minus one; the last sample maps to the
        // last segment.
        let i = self.s.partition_point(|&si| si <= s);
        Some(i.saturating_sub(1).min(n - 2))
    }
}

impl LongitudinalProfile for SampledProfile {
    fn h(&self, s: f64) -> f64 {
        match self.segment(s) {
            Some(i) => {
                let t = (s - self.s[i]) / (self.s[i + 1] - self.s[i]);
                self.h[i] + t * (self.h[i + 1] - self.h[i])
            }
            None if s < self.s[0] => self.h[0],
            None if s.is_nan() => f64::NAN,
            None => self.h[self.h.len() - 1],
        }
    }

    fn slope(&self, s: f64) -> f64 {
        match self.segment(s) {
            Some(i) => (self.h[i + 1] - self.h[i]) / (self.s[i + 1] - self.s[i]),
            None if s.is_nan() => f64::NAN,
            None => 0.0,
        }
    }

    /// Exact: the piecewise-linear profile's trapezoid antiderivative (cumulative at the
    /// samples) differenced over the length.
    fn interval_mean(&self, a: f64, b: f64) -> (f64, f64) {
        if (b - a).is_nan() || b - a < POINT_INTERVAL {
            return self.h_and_slope(0.5 * (a + b));
        }
        let (fa, ha) = self.antiderivative(a);
        let (fb, hb) = self.antiderivative(b);
        ((fb - fa) / (b - a), (hb - ha) / (b - a))
    }
}

/// A periodic profile sampled on a uniform grid $s_j = j\\,\Delta s$,
/// $j = 0 \dots N-1$, period $N \Delta s$, with C¹ cubic (Catmull–Rom)
/// interpolation, so heights and slopes are continuous everywhere,
/// including across the period boundary.
///
/// Used for random ISO 8608 tracks generated by inverse FFT: evaluation
/// costs the same whatever the number of harmonics.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicSampledProfile {
    spacing: f64,
    h: Vec<f64>,
    /// Integrals of the interpolant from $s = 0$ to each node, in spacings; $N + 1$ entries
    /// (for the exact [`interval_mean`](LongitudinalProfile::interval_mean)).
    cumulative: Vec<f64>,
    /// Mean cell integral (the trend taken off `cumulative`).
    cell_mean: f64,
}

impl PeriodicSampledProfile {
    /// A periodic profile from `h` (at least 4 finite samples) at spacing
    /// `spacing` metres.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] (field `spacing`) or
    /// [`TerrainError::InvalidSamples`].
    pub fn new(spacing: f64, h: Vec<f64>) -> Result<Self, TerrainError> {
        positive("spacing", spacing)?;
        if h.len() < 4 {
            return Err(TerrainError::InvalidSamples {
                index: h.len(),
                reason: "at least four samples are required",
            });
        }
        if let Some(i) = h.iter().position(|v| !v.is_finite()) {
            return Err(TerrainError::InvalidSamples {
                index: i,
                reason: "heights must be finite",
            });
        }
        let (cumulative, cell_mean) = cumulative(h.len(), |i| catmull_rom_cell(&h, i));
        Ok(Self {
            spacing,
            h,
            cumulative,
            cell_mean,
        })
    }

    /// Grid spacing $\Delta s$, metres.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The samples $h_j$.
    pub fn samples(&self) -> &[f64] {
        &self.h
    }

    /// The period $N \Delta s$, metres.
    pub fn period(&self) -> f64 {
        self.spacing * self.h.len() as f64
    }

    /// The four samples around `s` and the local coordinate in $[0, 1)$.
    #[inline]
    fn stencil(&self, s: f64) -> ([f64; 4], f64) {
        let n = self.h.len();
        let u = (s / self.spacing).rem_euclid(n as f64);
        let fl = u.floor();
        let t = u - fl;
        // `u` is in [0, n] (rounding may give exactly n); wrap the index.
        let i = (fl as usize) % n;
        let at = |k: usize| self.h[k % n];
        ([at(i + n - 1), at(i), at(i + 1), at(i + 2)], t)
    }
}

/// Cell `i` of the periodic Catmull–Rom interpolant ($m_i = (h_{i+1} - h_{i-1})/2$).
#[inline(always)]
fn catmull_rom_cell(h: &[f64], i: usize) -> HermiteCell {
    let n = h.len();
    let at = |k: usize| h[k % n];
    HermiteCell {
        h0: at(i),
        m0: 0.5 * (at(i + 1) - at(i + n - 1)),
        h1: at(i + 1),
        m1: 0.5 * (at(i + 2) - at(i)),
    }
}

impl LongitudinalProfile for PeriodicSampledProfile {
    fn h(&self, s: f64) -> f64 {
        if !s.is_finite() {
            return f64::NAN;
        }
        let ([p0, p1, p2, p3], t) = self.stencil(s);
        let m1 = 0.5 * (p2 - p0);
        let m2 = 0.5 * (p3 - p1);
        let t2 = t * t;
        let t3 = t2 * t;
        (2.0 * t3 - 3.0 * t2 + 1.0) * p1
            + (t3 - 2.0 * t2 + t) * m1
            + (-2.0 * t3 + 3.0 * t2) * p2
            + (t3 - t2) * m2
    }

    fn slope(&self, s: f64) -> f64 {
        if !s.is_finite() {
            return f64::NAN;
        }
        let ([p0, p1, p2, p3], t) = self.stencil(s);
        let m1 = 0.5 * (p2 - p0);
        let m2 = 0.5 * (p3 - p1);
        let t2 = t * t;
        ((6.0 * t2 - 6.0 * t) * p1
            + (3.0 * t2 - 4.0 * t + 1.0) * m1
            + (-6.0 * t2 + 6.0 * t) * p2
            + (3.0 * t2 - 2.0 * t) * m2)
            / self.spacing
    }

    /// Exact for the interpolant: cumulative integrals at the nodes plus the Hermite cubic's
    /// antiderivative inside the cell, differenced over the length.
    fn interval_mean(&self, a: f64, b: f64) -> (f64, f64) {
        if (b - a).is_nan() || b - a < POINT_INTERVAL {
            return self.h_and_slope(0.5 * (a + b));
        }
        let inv = 1.0 / self.spacing;
        let ua = (a * inv).rem_euclid(self.h.len() as f64);
        let du = (b - a) * inv;
        let (inv_len, inv_du) = reciprocals(b - a, self.spacing);
        let (h, ha, hb) = hermite_mean(ua, du, inv_du, &self.cumulative, self.cell_mean, |i| {
            catmull_rom_cell(&self.h, i)
        });
        (h, (hb - ha) * inv_len)
    }
}
