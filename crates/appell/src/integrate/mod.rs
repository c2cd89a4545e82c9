//! Time integration of ordinary differential equations $\dot y = f(t, y)$.
//!
//! This module is independent of the multibody model: anything that implements
//! [`OdeSystem`] can be integrated. It has two layers.
//!
//! * **Steppers** ([`Stepper`]) advance the solution one step at a time and offer a
//!   continuous extension ("dense output") on the last step:
//!   - [`Dopri5`]: Dormand–Prince 5(4), adaptive, PI step-size control, 4th-order
//!     continuous extension;
//!   - [`Dop853`]: Dormand–Prince 8(5,3), adaptive, 7th-order continuous extension;
//!   - [`Rk4`]: classical fixed-step Runge–Kutta, cubic Hermite dense output;
//!   - [`Radau5`]: Radau IIA of order 5 for stiff problems (3 stages, simplified
//!     Newton iteration, finite-difference Jacobian), collocation dense output;
//!   - [`Fallback`]: one method until it finds the problem stiff, another from there
//!     (DOPRI5 then RADAU5 is `Method::Auto` of the simulation layer).
//! * **The driver** ([`Simulation`]) runs a stepper from $t_0$ to $t_\text{end}$,
//!   samples the solution at $t_k = t_0 + k/\text{rate}$ through dense output, locates
//!   events (zero crossings of $g(t, y)$), reports progress, stops on conditions and
//!   lets the caller modify the state after an accepted step.
//!
//! # Stiffness detection
//!
//! [`Dopri5`] and [`Dop853`] estimate $h\lambda$ on every 10th accepted step (on every
//! step while stiff steps are being counted) from two stages that share the time $t+h$,
//! and stop with [`IntegrateError::Stiff`] once [`Settings::stiff_detection`] (default 15)
//! steps lay beyond the stability boundary (3.25, resp. 6.1), unless 6 non-stiff steps
//! came in between: the test of Hairer's codes (Hairer–Wanner II, section IV.2), in the
//! weighted error norm.
//!
//! Every work buffer is allocated when a stepper is constructed; [`Stepper::step`]
//! does not allocate (an error value allocates its copy of the last good state).
//!
//! # Error control
//!
//! All adaptive methods measure the local error estimate $\mathrm{err}$ in the
//! weighted root-mean-square norm of Hairer–Nørsett–Wanner,
//! $$\mathrm{err} = \sqrt{\frac1n \sum_{i=1}^n \left(\frac{\hat e_i}{\mathrm{sc}_i}\right)^2},
//! \qquad \mathrm{sc}\_i = \mathrm{atol}\_i + \mathrm{rtol}\_i \max(|y\_{0,i}|, |y\_{1,i}|),$$
//! accept a step when $\mathrm{err} \le 1$ and propose
//! $h\_\text{new} = h \cdot \mathrm{fac}\\,\mathrm{err}^{-1/(q+1)}$ (with a PI correction
//! for DOPRI5 and a predictive Gustafsson controller for Radau IIA).
//!
//! References: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., Springer 1993, sections II.4–II.6 and II.9; E. Hairer,
//! G. Wanner, *Solving Ordinary Differential Equations II*, 2nd ed., Springer 1996,
//! section IV.8.
//!
//! # Example
//!
//! ```
//! use appell::integrate::{Dopri5, MemoryRecorder, OdeSystem, Settings, Simulation};
//! use std::convert::Infallible;
//!
//! /// Harmonic oscillator $\ddot x = -x$.
//! struct Oscillator;
//! impl OdeSystem for Oscillator {
//!     type Error = Infallible;
//!     fn dim(&self) -> usize { 2 }
//!     fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Infallible> {
//!         dydt[0] = y[1];
//!         dydt[1] = -y[0];
//!         Ok(())
//!     }
//! }
//!
//! let mut sys = Oscillator;
//! let mut stepper = Dopri5::new(2, Settings::default().rtol(1e-9).atol(1e-12))?;
//! let mut rec = MemoryRecorder::new(2);
//! let summary = Simulation::new()
//!     .sample_rate(10.0)
//!     .run(&mut stepper, &mut sys, 0.0, &[1.0, 0.0], 1.0, &mut rec)?;
//! assert_eq!(rec.len(), 11); // t = 0, 0.1, ..., 1.0
//! let (t, y) = rec.sample(10);
//! assert_eq!(t, 1.0);
//! assert!((y[0] - 1.0f64.cos()).abs() < 1e-8);
//! assert!(summary.stats.accepted > 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod common;
mod dop853;
mod dopri5;
mod driver;
mod error;
mod lu;
mod radau5;
mod rk4;
mod stiffness;
mod switch;

pub use dop853::Dop853;
pub use dopri5::Dopri5;
pub use driver::{
    Direction, EventAction, EventHit, HookAction, MemoryRecorder, Progress, Recorder, RunSummary,
    Simulation, StopReason,
};
pub use error::{IntegrateError, NonFiniteKind};
pub use radau5::Radau5;
pub use rk4::Rk4;
pub use switch::{Fallback, MethodSwitch};

/// A first-order system $\dot y = f(t, y)$ of fixed dimension.
///
/// Implementations should not allocate in [`rhs`](OdeSystem::rhs): it is called on the
/// hot path of every integrator.
pub trait OdeSystem {
    /// Error the right-hand side can report (for example an orientation
    /// singularity). Use [`std::convert::Infallible`] when it cannot fail.
    type Error: std::error::Error + Send + Sync + 'static;

    /// Dimension $n$ of the state vector.
    fn dim(&self) -> usize;

    /// Evaluates $f(t, y)$ into `dydt` (both slices have length [`dim`](OdeSystem::dim)).
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Self::Error>;
}

impl<S: OdeSystem + ?Sized> OdeSystem for &mut S {
    type Error = S::Error;
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Self::Error> {
        (**self).rhs(t, y, dydt)
    }
}

/// An absolute or relative tolerance: one value for all components, or one per component.
#[derive(Debug, Clone, PartialEq)]
pub enum Tolerance {
    /// The same tolerance for every component.
    Scalar(f64),
    /// One tolerance per component (length must equal the system dimension).
    PerComponent(Vec<f64>),
}

impl From<f64> for Tolerance {
    fn from(v: f64) -> Self {
        Tolerance::Scalar(v)
    }
}

impl From<Vec<f64>> for Tolerance {
    fn from(v: Vec<f64>) -> Self {
        Tolerance::PerComponent(v)
    }
}

/// Smallest nonzero relative tolerance a stepper accepts, $10\\,u$ with the unit round-off
/// $u$ = `f64::EPSILON` (about $2.2\cdot10^{-15}$): a tighter one cannot be met in floating
/// point, and the methods would either grind at round-off level or run out of steps.
/// Hairer's codes refuse such tolerances too ("tolerances are too small"); a stepper's
/// constructor returns [`IntegrateError::InvalidSetting`] for `rtol`. A relative tolerance of
/// exactly 0 (pure absolute error control, with a positive `atol`) is allowed.
pub const MIN_RTOL: f64 = 10.0 * f64::EPSILON;

/// Integrator settings. Construct with [`Settings::default`] and the builder methods.
///
/// Every stepper's constructor validates all of them and returns
/// [`IntegrateError::InvalidSetting`] naming the first one out of range: tolerances
/// non-negative and finite, `rtol` 0 or at least [`MIN_RTOL`], `rtol` and `atol` not both
/// zero for a component, per-component vectors of the system's length
/// ([`IntegrateError::DimensionMismatch`]), step sizes positive, `max_steps` at least 1,
/// `safety` in $(0, 1]$, `stiff_detection` not `Some(0)`.
///
/// For the fixed-step [`Rk4`], `initial_step` is the step size (required,
/// [`IntegrateError::MissingSetting`]); its tolerances are validated but not used.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Relative tolerance $\mathrm{rtol}$ (default $10^{-6}$; 0 or at least [`MIN_RTOL`]).
    pub rtol: Tolerance,
    /// Absolute tolerance $\mathrm{atol}$ (default $10^{-9}$).
    pub atol: Tolerance,
    /// Initial step size; `None` selects it automatically (Hairer's `hinit`).
    pub initial_step: Option<f64>,
    /// Largest step size magnitude (default: unbounded).
    pub max_step: f64,
    /// Maximum number of attempted steps (accepted and rejected) per
    /// [`Stepper::init`] (default 100 000; at least 1).
    pub max_steps: usize,
    /// Safety factor of the step-size controller (default 0.9).
    pub safety: f64,
    /// Stiffness detection of [`Dopri5`] and [`Dop853`]: `Some(n)` stops the run with
    /// [`IntegrateError::Stiff`] after `n` accepted steps whose estimate $h\lambda$ lies
    /// beyond the method's stability boundary (a run of 6 non-stiff steps clears the
    /// count; Hairer–Wanner II, IV.2); `None` turns it off. Default `Some(15)`, as in
    /// Hairer's codes. Ignored by [`Rk4`] and [`Radau5`].
    pub stiff_detection: Option<usize>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            rtol: Tolerance::Scalar(1e-6),
            atol: Tolerance::Scalar(1e-9),
            initial_step: None,
            max_step: f64::INFINITY,
            max_steps: 100_000,
            safety: 0.9,
            stiff_detection: Some(stiffness::DEFAULT_STIFF_STEPS),
        }
    }
}

impl Settings {
    /// Sets the relative tolerance.
    pub fn rtol(mut self, rtol: impl Into<Tolerance>) -> Self {
        self.rtol = rtol.into();
        self
    }
    /// Sets the absolute tolerance.
    pub fn atol(mut self, atol: impl Into<Tolerance>) -> Self {
        self.atol = atol.into();
        self
    }
    /// Sets the initial step (the step size of [`Rk4`]).
    pub fn initial_step(mut self, h: f64) -> Self {
        self.initial_step = Some(h);
        self
    }
    /// Sets the maximum step size magnitude.
    pub fn max_step(mut self, h: f64) -> Self {
        self.max_step = h;
        self
    }
    /// Sets the maximum number of attempted steps.
    pub fn max_steps(mut self, n: usize) -> Self {
        self.max_steps = n;
        self
    }
    /// Sets the safety factor of the step-size controller.
    pub fn safety(mut self, s: f64) -> Self {
        self.safety = s;
        self
    }
    /// Sets the stiffness detection (`None`: off; `Some(n)`: stiff after `n` steps).
    pub fn stiff_detection(mut self, steps: Option<usize>) -> Self {
        self.stiff_detection = steps;
        self
    }
}

/// Work counters of a stepper since its last [`Stepper::init`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Right-hand side evaluations (including those for Jacobians).
    pub rhs_evals: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (error test or Newton failure).
    pub rejected: usize,
    /// Jacobian evaluations (implicit methods only).
    pub jacobians: usize,
    /// LU decompositions (implicit methods only).
    pub decompositions: usize,
}

impl std::ops::Add for Stats {
    type Output = Stats;
    /// The work of two integrations together (componentwise sum).
    fn add(self, o: Stats) -> Stats {
        Stats {
            rhs_evals: self.rhs_evals + o.rhs_evals,
            accepted: self.accepted + o.accepted,
            rejected: self.rejected + o.rejected,
            jacobians: self.jacobians + o.jacobians,
            decompositions: self.decompositions + o.decompositions,
        }
    }
}

/// A one-step integrator with a continuous extension on its last step.
///
/// Usage: [`init`](Stepper::init) once, then [`step`](Stepper::step) repeatedly; after
/// each step the solution is available at [`t`](Stepper::t) / [`y`](Stepper::y) and, for
/// any $\tau$ between [`t_prev`](Stepper::t_prev) and [`t`](Stepper::t), through
/// [`dense`](Stepper::dense). Integration may go forward or backward in time
/// (the direction is that of `t_bound - t`).
pub trait Stepper {
    /// Dimension the stepper was built for.
    fn dim(&self) -> usize;

    /// Short name of the method (`"DOPRI5"`, ...).
    fn name(&self) -> &'static str;

    /// Starts a new integration at $(t_0, y_0)$, resetting the statistics and the
    /// step-size history.
    fn init<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegrateError<S::Error>>;

    /// Restarts at $(t, y)$ after the caller changed the state (projection, switch of
    /// partition, impact), keeping the statistics and the current step-size proposal.
    fn reset<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrateError<S::Error>>;

    /// Takes one accepted step towards `t_bound`, never stepping past it.
    ///
    /// Rejected attempts are retried internally. Does not allocate.
    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_bound: f64,
    ) -> Result<(), IntegrateError<S::Error>>;

    /// Current time (end of the last accepted step).
    fn t(&self) -> f64;

    /// Start of the last accepted step (equals [`t`](Stepper::t) right after `init`).
    fn t_prev(&self) -> f64;

    /// Current state.
    fn y(&self) -> &[f64];

    /// Step size the next step will try.
    fn h(&self) -> f64;

    /// Evaluates the continuous extension of the last step at `t` (meant for
    /// `t_prev <= t <= t`, extrapolates outside) into `out`.
    fn dense(&self, t: f64, out: &mut [f64]);

    /// Work counters since the last [`init`](Stepper::init).
    fn stats(&self) -> Stats;

    /// The change of method since the last [`init`](Stepper::init), for steppers that
    /// switch ([`Fallback`]); `None` for the others.
    fn switch(&self) -> Option<MethodSwitch> {
        None
    }
}

#[cfg(test)]
mod tests;
