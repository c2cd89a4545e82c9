//! The skid polynomial of the paper's eq. (6) and its inverse.
//!
//! The paper (from its ref. \[18\]) gives the skid (slip) of a driven wheel as a polynomial of
//! the tangential traction force,
//! $$\delta(P) = a_4 P^4 + a_3 P^3 + a_2 P^2 + a_1 P,$$
//! but its printed coefficients are garbled ("0.5^-17", "0.25^-12", a missing $a_2$,
//! "0.5^-4") and, read literally with any power of ten, give a negative or non-monotone
//! skid on the working range. We read the exponents as powers of ten with the force in
//! newtons per wheel, keep $a_4 = 0.5\cdot10^{-17}$ and $a_3 = 0.25\cdot10^{-12}$ with a
//! positive sign, take $a_2 = 0$ and $a_1 = 1.0\cdot 10^{-5}$ (the printed "0.5^-4" would give
//! 20 % skid at the tractor's working thrust of about 4 kN per wheel, against the "few %"
//! implied by the paper's wheel speeds). Then $\delta(4\\,\mathrm{kN}) = 5.7\\,\\%$ and
//! $\delta = 15\\,\\%$ at $P = 6.6$ kN. All four are parameters; [`SkidPolynomial::check`]
//! verifies monotonicity on the working range and [`SkidPolynomial::force`] inverts it.

/// Skid as a polynomial of the traction force, $\delta(P) = \sum_{k=1}^4 a_k P^k$ (P in N).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkidPolynomial {
    /// $a_1$, 1/N.
    pub a1: f64,
    /// $a_2$, 1/N².
    pub a2: f64,
    /// $a_3$, 1/N³.
    pub a3: f64,
    /// $a_4$, 1/N⁴.
    pub a4: f64,
    /// Upper end of the working range of skid (0.15: the paper's 0-15 %).
    pub max_skid: f64,
    /// Wheel load at which the polynomial holds, N; the force scales with the actual load.
    pub reference_load: f64,
}

impl Default for SkidPolynomial {
    fn default() -> Self {
        Self {
            a1: 1.0e-5,
            a2: 0.0,
            a3: 0.25e-12,
            a4: 0.5e-17,
            max_skid: 0.15,
            reference_load: 21_000.0,
        }
    }
}

/// Why a skid polynomial is unusable.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SkidError {
    /// A coefficient is not finite, or the range or load is not positive.
    #[error("skid polynomial: non-finite coefficient or non-positive range/load")]
    Invalid,
    /// $d\delta/dP \le 0$ somewhere before the skid reaches `max_skid`.
    #[error("skid polynomial is not increasing at P = {force} N (skid {skid})")]
    NotMonotone {
        /// Force where the slope is not positive.
        force: f64,
        /// Skid there.
        skid: f64,
    },
}

impl SkidPolynomial {
    /// Skid $\delta(P)$, in Estrin's form $P\\,[(a_1 + a_2 P) + P^2 (a_3 + a_4 P)]$ (two
    /// independent halves: a shorter chain than Horner's on the tyre's path to its force).
    #[inline]
    pub fn skid(&self, p: f64) -> f64 {
        let p2 = p * p;
        p * ((self.a1 + p * self.a2) + p2 * (self.a3 + p * self.a4))
    }
    /// Slope $d\delta/dP = (a_1 + 2 a_2 P) + P^2 (3 a_3 + 4 a_4 P)$.
    #[inline]
    pub fn slope(&self, p: f64) -> f64 {
        let p2 = p * p;
        (self.a1 + p * (2.0 * self.a2)) + p2 * (3.0 * self.a3 + p * (4.0 * self.a4))
    }
    /// Second derivative $\mathrm d^2\delta/\mathrm dP^2$.
    #[inline]
    pub fn curvature(&self, p: f64) -> f64 {
        2.0 * self.a2 + p * (6.0 * self.a3 + p * 12.0 * self.a4)
    }
    /// The force at which the skid reaches `max_skid` (after [`check`](Self::check)).
    pub fn max_force(&self) -> f64 {
        self.invert(self.max_skid)
    }
    /// Checks that the polynomial increases from $\delta(0) = 0$ to `max_skid` (scanning the
    /// slope on a fine grid up to the force where $\delta$ = `max_skid`).
    pub fn check(&self) -> Result<(), SkidError> {
        let ok = [self.a1, self.a2, self.a3, self.a4]
            .iter()
            .all(|a| a.is_finite())
            && self.max_skid > 0.0
            && self.max_skid.is_finite()
            && self.reference_load > 0.0
            && self.reference_load.is_finite();
        if !ok {
            return Err(SkidError::Invalid);
        }
        let mut p = 0.0;
        let dp = 1.0;
        while self.skid(p) < self.max_skid {
            if self.slope(p) <= 0.0 {
                return Err(SkidError::NotMonotone {
                    force: p,
                    skid: self.skid(p),
                });
            }
            p += dp;
            if p > 1e8 {
                return Err(SkidError::Invalid);
            }
        }
        Ok(())
    }
    /// Inverse $P(\delta)$ for $0 \le \delta \le$ `max_skid` by safeguarded Newton iteration
    /// (monotone polynomial: bracketed in $[0, P_{max}]$), to 1e-12 relative.
    pub fn invert(&self, delta: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        while self.skid(hi) < delta && hi < 1e9 {
            hi *= 2.0;
        }
        let mut p = (delta / self.a1.max(1e-30)).clamp(lo, hi);
        for _ in 0..60 {
            let f = self.skid(p) - delta;
            if f > 0.0 {
                hi = p;
            } else {
                lo = p;
            }
            let s = self.slope(p);
            let mut next = p - f / s;
            let inside = next > lo && next < hi && next.is_finite();
            if !inside {
                next = 0.5 * (lo + hi);
            }
            if (next - p).abs() <= 1e-12 * p.abs().max(1.0) {
                return next;
            }
            p = next;
        }
        p
    }
    /// Traction force for a skid (slip ratio) $\kappa$ and wheel load $F_z$: the inverse at the
    /// reference load scaled by $F_z / F_{z0}$, odd in $\kappa$, held at its value at
    /// `max_skid` beyond the working range.
    pub fn force(&self, kappa: f64, load: f64) -> f64 {
        let d = kappa.abs().min(self.max_skid);
        kappa.signum() * self.invert(d) * load / self.reference_load
    }
}

/// Number of intervals of the [`SkidInverse`] table.
const INVERSE_INTERVALS: usize = 128;

/// Relative step at which the Newton iteration of [`SkidInverse::invert`] stops.
const INVERSE_TOLERANCE: f64 = 1e-12;

/// The inverse $P(\delta)$ of a [`SkidPolynomial`] prepared once for many evaluations (a
/// tyre's every right-hand side): the exact inverse at 129 equally spaced skids on
/// $[0, \delta_{max}]$ with its slope $\mathrm dP/\mathrm d\delta = 1/\delta^\prime(P)$, a cubic
/// Hermite interpolant of them as the start, and Newton steps on $\delta(P) - \delta$ to
/// $10^{-12}$ relative. A step $s$ leaves an error of at most $C s^2$ with
/// $C = \max|\delta^{\prime\prime}| / (2 \min \delta^\prime)$ on the working range (the
/// quadratic convergence of Newton's method), so the iteration stops as soon as
/// $4 C s^2$ (a safety factor of 4 over $C$ sampled at the nodes) is below the tolerance:
/// one step from this start on the default polynomial. It returns what
/// [`SkidPolynomial::invert`] returns (same tolerance), without that method's bracket search
/// and iteration from scratch; if Newton does not settle in four steps (not seen for a
/// monotone polynomial), it falls back to that method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkidInverse {
    poly: SkidPolynomial,
    /// $\delta_{max}/N$ and its inverse.
    step: f64,
    inv_step: f64,
    /// $1/F_{z0}$.
    inv_load: f64,
    /// $4 C$: four times the bound on $|\delta^{\prime\prime}|/(2\delta^\prime)$ at the nodes.
    newton_factor: f64,
    /// $(P_j, \Delta\delta\\,\mathrm dP/\mathrm d\delta)$ at $\delta_j = j\\,\Delta\delta$.
    nodes: [[f64; 2]; INVERSE_INTERVALS + 1],
}

impl SkidInverse {
    /// Prepares the inverse of `poly` (which should pass [`SkidPolynomial::check`]).
    pub fn new(poly: SkidPolynomial) -> Self {
        let step = poly.max_skid / INVERSE_INTERVALS as f64;
        let mut nodes = [[0.0; 2]; INVERSE_INTERVALS + 1];
        let (mut min_slope, mut max_curvature) = (f64::INFINITY, 0.0f64);
        for (j, node) in nodes.iter_mut().enumerate() {
            let p = poly.invert(j as f64 * step);
            let slope = poly.slope(p);
            *node = [p, step / slope];
            min_slope = min_slope.min(slope);
            max_curvature = max_curvature.max(poly.curvature(p).abs());
        }
        // A non-positive slope (a polynomial failing `check`) makes the factor infinite or
        // NaN: every Newton step is then rejected and the reference iteration answers.
        let newton_factor = 4.0 * max_curvature / (2.0 * min_slope);
        let newton_factor = if newton_factor >= 0.0 {
            newton_factor
        } else {
            f64::INFINITY
        };
        Self {
            poly,
            step,
            inv_step: 1.0 / step,
            inv_load: 1.0 / poly.reference_load,
            newton_factor,
            nodes,
        }
    }

    /// The polynomial.
    pub fn polynomial(&self) -> &SkidPolynomial {
        &self.poly
    }

    /// The interpolated start for skid `delta` in $[0, \delta_{max}]$.
    #[inline]
    pub fn start(&self, delta: f64) -> f64 {
        let u = (delta * self.inv_step).clamp(0.0, INVERSE_INTERVALS as f64);
        // Through i64, not usize: one conversion instruction without AVX-512, against a
        // dozen for f64 to u64 (the same index: u is in [0, N] or NaN, which both map to 0).
        let i = (u as i64).min(INVERSE_INTERVALS as i64 - 1) as usize;
        let t = u - i as f64;
        let [p0, m0] = self.nodes[i];
        let [p1, m1] = self.nodes[i + 1];
        let d = p1 - p0;
        // Estrin's form, as the polynomial's.
        let (c2, c3) = (3.0 * d - 2.0 * m0 - m1, m0 + m1 - 2.0 * d);
        (p0 + t * m0) + (t * t) * (c2 + t * c3)
    }

    /// Inverse $P(\delta)$ for $0 \le \delta \le \delta_{max}$, to 1e-12 relative (0 for
    /// $\delta \le 0$).
    #[inline]
    pub fn invert(&self, delta: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        match self.newton(delta) {
            Some((p, _)) => p,
            None => self.poly.invert(delta),
        }
    }

    /// Newton from [`start`](Self::start): the inverse and the number of steps taken, `None`
    /// if four steps do not reach the tolerance.
    #[inline]
    fn newton(&self, delta: f64) -> Option<(f64, usize)> {
        let mut p = self.start(delta);
        for n in 1..=4 {
            let step = (self.poly.skid(p) - delta) / self.poly.slope(p);
            p -= step;
            // Error left after this step: at most C step² (quadratic convergence).
            if self.newton_factor * step * step <= INVERSE_TOLERANCE * p.abs().max(1.0) {
                return Some((p, n));
            }
        }
        None
    }

    /// Traction force as [`SkidPolynomial::force`] (inlined into the tyre: a call there spills
    /// a dozen live registers).
    #[inline(always)]
    pub fn force(&self, kappa: f64, load: f64) -> f64 {
        let d = kappa.abs().min(self.poly.max_skid);
        kappa.signum() * self.invert(d) * (load * self.inv_load)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_reading_is_monotone_and_inverts() {
        let s = SkidPolynomial::default();
        s.check().unwrap();
        for &p in &[10.0, 500.0, 4000.0, 6000.0] {
            let d = s.skid(p);
            assert!((s.invert(d) - p).abs() < 1e-7 * p, "p {p}");
        }
        assert!((s.skid(4000.0) - 0.0573).abs() < 1e-3);
        assert!(s.max_force() > 6000.0 && s.max_force() < 7000.0);
    }

    /// The prepared inverse agrees with the reference iteration to its tolerance and its
    /// interpolated start is close enough that one Newton step is enough.
    #[test]
    fn prepared_inverse_matches_the_reference_and_starts_close() {
        let s = SkidPolynomial::default();
        let inv = SkidInverse::new(s);
        let mut worst_start: f64 = 0.0;
        for k in 0..=3000 {
            let d = s.max_skid * k as f64 / 3000.0;
            let reference = s.invert(d);
            let p = inv.invert(d);
            assert!(
                (p - reference).abs() <= 1e-11 * reference.max(1.0),
                "delta {d}: {p} vs {reference}"
            );
            // Residual of the skid itself: the inverse is an inverse.
            assert!((s.skid(p) - d).abs() <= 1e-13, "delta {d}");
            worst_start = worst_start.max((inv.start(d) - reference).abs() / reference.max(1.0));
        }
        // From a start within 1e-6 relative, one Newton step of this smooth, monotone
        // polynomial (|δ''/2δ'| < 5e-4 per newton) leaves < 1e-12: one step is taken.
        assert!(worst_start < 1e-6, "start error {worst_start}");
        // Steps per inversion; a fallback to the reference iteration counts as usize::MAX.
        let steps = (0..=300)
            .map(|k| {
                inv.newton(s.max_skid * k as f64 / 300.0)
                    .map_or(usize::MAX, |(_, n)| n)
            })
            .max();
        assert_eq!(steps, Some(1));
        assert_eq!(inv.force(0.3, 2e4), inv.force(0.15, 2e4));
        assert_eq!(inv.force(-0.05, 2e4), -inv.force(0.05, 2e4));
        assert_eq!(inv.invert(0.0), 0.0);
    }

    #[test]
    fn prepared_inverse_of_a_non_monotone_reading_defers_to_the_reference() {
        // Slope negative beyond ~4.6 kN: the Newton bound is void, the reference answers.
        let s = SkidPolynomial {
            a3: -0.5e-12,
            a4: 0.0,
            ..Default::default()
        };
        let inv = SkidInverse::new(s);
        assert_eq!(inv.newton_factor, f64::INFINITY);
        for d in [0.001, 0.01, 0.02] {
            assert_eq!(inv.invert(d), s.invert(d));
        }
    }

    #[test]
    fn non_monotone_reading_is_rejected() {
        // The literal printed signs: +a4, -a3, a2 = 1 missing scale, -a1.
        let s = SkidPolynomial {
            a1: -0.5e-4,
            a2: 0.0,
            a3: -0.25e-12,
            a4: 0.5e-17,
            ..Default::default()
        };
        assert!(matches!(
            s.check(),
            Err(SkidError::NotMonotone { .. }) | Err(SkidError::Invalid)
        ));
    }
}
