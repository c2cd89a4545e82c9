//! Stiffness detection of the explicit Runge–Kutta methods.
//!
//! Hairer & Wanner, *Solving Ordinary Differential Equations II*, 2nd ed., Springer 1996,
//! section IV.2 ("Automatic Stiffness Detection"), as used in their codes DOPRI5 and DOP853
//! (HNW I, section II.10): two stages evaluated at the same time $t + h$, at arguments
//! $\hat y$ and $y_1$, give an estimate of the dominant eigenvalue of the Jacobian,
//! $$h\lambda \approx |h|\\,\frac{\\|f(t+h, y_1) - f(t+h, \hat y)\\|}{\\|y_1 - \hat y\\|}.$$
//! A step is *stiff* when this exceeds the method's stability boundary on the negative
//! real axis (3.25 for DOPRI5, 6.1 for DOP853): the step size is then limited by stability,
//! not accuracy. The problem is declared stiff after a given number of stiff accepted steps
//! (HNW: 15), a run of 6 consecutive non-stiff steps clearing the count.
//!
//! The counts and thresholds are HNW's. Two deliberate differences from their codes:
//! * the norm is the error-control norm, weighted by
//!   $1/\mathrm{sc}_i = 1/(\mathrm{atol}\_i + \mathrm{rtol}\_i \max(|y\_{0,i}|, |y\_{1,i}|))$,
//!   instead of the plain Euclidean one. The ratio then does not depend on the units of
//!   the components: with the Euclidean norm, $\ddot x = -2500 x$ (eigenvalues $\pm 50i$,
//!   not stiff) at tolerance $10^{-3}$ gave $h\lambda \approx 18$ with DOP853 because
//!   $\\|J d\\| / \\|d\\|$ reaches $2500$ along $x$; the weighted estimate is $h \cdot 50$;
//! * the test runs on every 10th accepted step and, once a stiff step has been seen, on
//!   every step until 6 non-stiff ones clear the count (their codes: every
//!   $\mathrm{NSTIFF}$-th step, default 1000), so that a stiff run stops after a few dozen
//!   steps while a non-stiff one pays a tenth of the test's $\approx 10n$ flops per step.

use super::common::Tols;

/// Consecutive non-stiff steps that clear the stiff count (HNW's codes).
const NONSTIFF_RESET: usize = 6;

/// While no stiff step is counted, the test runs on every `TEST_EVERY`-th accepted step
/// (HNW's `NSTIFF`).
pub(crate) const TEST_EVERY: usize = 10;

/// Default number of stiff steps before the problem is declared stiff (HNW's codes).
pub(crate) const DEFAULT_STIFF_STEPS: usize = 15;

/// Counts stiff accepted steps of an explicit method.
#[derive(Debug, Clone)]
pub(crate) struct Detector {
    /// Stiff steps that declare the problem stiff; `None`: detection off.
    limit: Option<usize>,
    /// Stability boundary of the method on the negative real axis.
    boundary: f64,
    stiff: usize,
    nonstiff: usize,
    /// Accepted steps seen.
    accepted: usize,
}

/// What the detector concluded after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Verdict {
    /// The estimate $h\lambda$ of the step.
    pub h_lambda: f64,
    /// The stability boundary it was compared with.
    pub boundary: f64,
    /// Stiff steps counted so far (at least the limit).
    pub steps: usize,
}

impl Detector {
    pub fn new(limit: Option<usize>, boundary: f64) -> Self {
        Detector {
            limit,
            boundary,
            stiff: 0,
            nonstiff: 0,
            accepted: 0,
        }
    }

    /// Forgets the counts (a new integration).
    pub fn clear(&mut self) {
        self.stiff = 0;
        self.nonstiff = 0;
        self.accepted = 0;
    }

    /// Feeds an accepted step of size `h` from `y` to `y_new` whose stages
    /// `f_hat = f(t+h, y_hat)` and `f_new = f(t+h, y_new)` share the time $t+h$. Returns
    /// `Some` when the problem is declared stiff.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn accepted(
        &mut self,
        h: f64,
        tols: &Tols,
        y: &[f64],
        y_new: &[f64],
        f_new: &[f64],
        y_hat: &[f64],
        f_hat: &[f64],
    ) -> Option<Verdict> {
        let limit = self.limit?;
        self.accepted += 1;
        if self.stiff == 0 && !self.accepted.is_multiple_of(TEST_EVERY) {
            return None;
        }
        let mut num = 0.0;
        let mut den = 0.0;
        for i in 0..y_new.len() {
            let w = 1.0 / tols.sc(i, y[i], y_new[i]);
            let df = w * (f_new[i] - f_hat[i]);
            let dy = w * (y_new[i] - y_hat[i]);
            num += df * df;
            den += dy * dy;
        }
        // Equal arguments carry no information: count the step as non-stiff.
        let h_lambda = if den > 0.0 {
            h.abs() * (num / den).sqrt()
        } else {
            0.0
        };
        if h_lambda > self.boundary {
            self.nonstiff = 0;
            self.stiff += 1;
            if self.stiff >= limit {
                return Some(Verdict {
                    h_lambda,
                    boundary: self.boundary,
                    steps: self.stiff,
                });
            }
        } else {
            self.nonstiff += 1;
            if self.nonstiff >= NONSTIFF_RESET {
                self.stiff = 0;
            }
        }
        None
    }
}

impl Verdict {
    /// The error of `method` with the last good point `(t, y)` and the step `h`.
    pub fn into_error<E: std::error::Error + 'static>(
        self,
        method: &'static str,
        t: f64,
        h: f64,
        y: &[f64],
    ) -> super::IntegrateError<E> {
        super::IntegrateError::Stiff {
            method,
            t,
            h: h.abs(),
            h_lambda: self.h_lambda,
            boundary: self.boundary,
            steps: self.steps,
            y: y.to_vec(),
        }
    }
}
