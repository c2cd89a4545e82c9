//! Simulating a model: the multibody system as an ODE, the choice of method, observers of the
//! motion, and partition switching during the run.
//!
//! The state is $y = (q, v)$ with the pseudo-velocities $v$ of the current partition
//! ([`reduced`](crate::reduced)); its derivative is
//! $$\dot q = H(q)\\,(G v + g), \qquad \dot v = \tilde M^{-1} \tilde F .$$
//! After every accepted step the driver checks the conditioning of the dependent block and,
//! when it has degraded, re-chooses the partition, maps $v$ and restarts the integrator.
//! Samples are taken at exactly $t_k = t_0 + k/\text{rate}$ through the integrator's dense
//! output; at each sample the model is evaluated once more so that an [`Observer`] sees
//! consistent positions, velocities and accelerations.

use std::cell::RefCell;
use std::ops::ControlFlow;
use std::rc::Rc;

use crate::error::DynamicsError;
use crate::integrate::{
    Dop853, Dopri5, Fallback, HookAction, IntegrateError, OdeSystem, Radau5, Recorder, Rk4,
    RunSummary, Settings, Simulation, Stepper,
};
use crate::model::Model;
use crate::reduced::{
    partition_needs_switch, reduced_dynamics, reduced_unprobed, switch_partition,
};
use crate::state::State;
use crate::workspace::Workspace;

/// Integration methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[non_exhaustive]
pub enum Method {
    /// Dormand–Prince 5(4), adaptive.
    Dopri5,
    /// Dormand–Prince 8(5,3), adaptive (default).
    #[default]
    Dop853,
    /// Classical fixed-step Runge–Kutta (step = `initial_step`).
    Rk4,
    /// Radau IIA order 5, for stiff problems.
    Radau5,
    /// DOPRI5 with stiffness detection, continuing with Radau IIA from the last accepted
    /// point once the problem is found stiff ([`Fallback`]); the switch is reported in
    /// [`RunSummary::switch`]. With [`Settings::stiff_detection`] off it is DOPRI5.
    Auto,
}

impl Method {
    /// Parses `dopri5`, `dop853`, `rk4`, `radau5`, `auto` (case-insensitive).
    pub fn from_name(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "dopri5" => Some(Self::Dopri5),
            "dop853" => Some(Self::Dop853),
            "rk4" => Some(Self::Rk4),
            "radau5" | "radau" => Some(Self::Radau5),
            "auto" => Some(Self::Auto),
            _ => None,
        }
    }
    /// The lowercase name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Dopri5 => "dopri5",
            Self::Dop853 => "dop853",
            Self::Rk4 => "rk4",
            Self::Radau5 => "radau5",
            Self::Auto => "auto",
        }
    }
}

/// Settings of a run.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Integration method.
    pub method: Method,
    /// Integrator settings (tolerances, steps).
    pub settings: Settings,
    /// Output samples per second (`None`: every accepted step, the last of which ends at
    /// `t_end`).
    ///
    /// With a rate the samples are the grid points $t_k = t_0 + k/\text{rate}$ from $t_0$
    /// up to the last one not after `t_end` (a grid point that rounding puts a few ulps past
    /// `t_end` still counts, so $t_0 = 0$, `t_end` = 2 at 100 Hz gives 201 samples). When
    /// `t_end` is not on the grid the observer never sees `t_end` itself: the run still
    /// integrates to `t_end`, and the state there is only in the returned
    /// [`RunSummary`] (`t` = `t_end`, `y` = $(q, v)$), with no evaluation of the workspace.
    pub sample_rate: Option<f64>,
    /// Check the partition's conditioning after each accepted step and switch when needed.
    pub switch_partitions: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            method: Method::Dop853,
            settings: Settings::default(),
            sample_rate: Some(100.0),
            switch_partitions: true,
        }
    }
}

/// Receives the motion at each output sample, with the workspace evaluated there
/// (positions, velocities, accelerations, $G$, forces all current).
pub trait Observer {
    /// One sample at time `t`: coordinates `q`, joint velocities `u` (full), pseudo-velocities `v`.
    fn observe(
        &mut self,
        model: &Model,
        ws: &Workspace,
        t: f64,
        q: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> ControlFlow<()>;
}

impl<F: FnMut(&Model, &Workspace, f64, &[f64], &[f64], &[f64]) -> ControlFlow<()>> Observer for F {
    fn observe(
        &mut self,
        model: &Model,
        ws: &Workspace,
        t: f64,
        q: &[f64],
        u: &[f64],
        v: &[f64],
    ) -> ControlFlow<()> {
        self(model, ws, t, q, u, v)
    }
}

/// The model as a first-order system $y = (q, v)$.
pub struct MultibodySystem<'m> {
    model: &'m Model,
    ws: Rc<RefCell<Workspace>>,
}

impl<'m> MultibodySystem<'m> {
    /// A system over `model` with its own workspace.
    pub fn new(model: &'m Model) -> Self {
        Self {
            model,
            ws: Rc::new(RefCell::new(Workspace::new(model))),
        }
    }
    /// The shared workspace.
    pub fn workspace(&self) -> Rc<RefCell<Workspace>> {
        Rc::clone(&self.ws)
    }
}

impl OdeSystem for MultibodySystem<'_> {
    type Error = DynamicsError;
    fn dim(&self) -> usize {
        self.model.nq() + self.model.nv()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), DynamicsError> {
        let nq = self.model.nq();
        let (q, v) = y.split_at(nq);
        let mut ws = self.ws.borrow_mut();
        // Without the finiteness check of the results: the integrator checks the derivative
        // (a trial step with a non-finite one is rejected, not fatal).
        reduced_unprobed(self.model, &mut ws, t, q, v, None)?;
        dydt[nq..].copy_from_slice(ws.red.vdot.as_slice());
        // q and the joint velocities are those just evaluated: the angle rates from the
        // positions pass's sines and cosines.
        let (qdot, _) = dydt.split_at_mut(nq);
        self.model
            .q_dot_current(&ws, q, ws.u_full().as_slice(), qdot)?;
        Ok(())
    }
}

struct ObserverRecorder<'a, 'm, O: Observer + ?Sized> {
    model: &'m Model,
    ws: Rc<RefCell<Workspace>>,
    observer: &'a mut O,
    error: Option<IntegrateError<DynamicsError>>,
}

impl<O: Observer + ?Sized> Recorder for ObserverRecorder<'_, '_, O> {
    fn sample(&mut self, t: f64, y: &[f64]) -> ControlFlow<()> {
        let nq = self.model.nq();
        let (q, v) = y.split_at(nq);
        let mut ws = self.ws.borrow_mut();
        if let Err(e) = reduced_dynamics(self.model, &mut ws, t, q, v, None) {
            self.error = Some(IntegrateError::System {
                t,
                t_eval: t,
                y: y.to_vec(),
                source: e,
            });
            return ControlFlow::Break(());
        }
        let u = ws.u_full().clone();
        self.observer
            .observe(self.model, &ws, t, q, u.as_slice(), v)
    }
}

/// Simulates `model` from `state` to `t_end`, calling `observer` at every sample.
///
/// The samples are those of [`SimOptions::sample_rate`]: with a rate, the grid points
/// $t_0 + k/\text{rate}$ up to the last one not after `t_end`, so that when `t_end` is off
/// the grid the last sample is before it (`t_end` = 0.995 at 100 Hz: the last sample is at
/// 0.99). The run integrates to `t_end` all the same, and the returned [`RunSummary`] has
/// `t` = `t_end` and the state there in `y` (the observer does not see it).
///
/// # Errors
///
/// Before the run, [`IntegrateError::DimensionMismatch`] for a state whose `q` is not
/// [`Model::nq`] long (`what` = `"state.q"`) or whose `v` is not [`Model::nv`] long
/// (`"state.v"`), and the integrator's [`InvalidSetting`](IntegrateError::InvalidSetting)s.
/// During it the integrator's errors (non-finite state or derivative, step-size underflow,
/// too many steps, a stiff problem for an explicit method) or the model's (e.g. a Cardan
/// singularity, as [`IntegrateError::System`]), each with the time and the last good state;
/// what the observer received before stays with it.
pub fn simulate<O: Observer + ?Sized>(
    model: &Model,
    state: &State,
    t_end: f64,
    options: &SimOptions,
    observer: &mut O,
) -> Result<RunSummary, IntegrateError<DynamicsError>> {
    for (what, expected, found) in [
        ("state.q", model.nq(), state.q.len()),
        ("state.v", model.nv(), state.v.len()),
    ] {
        if found != expected {
            return Err(IntegrateError::DimensionMismatch {
                what,
                expected,
                found,
            });
        }
    }
    let mut sys = MultibodySystem::new(model);
    let mut y0 = state.q.clone();
    y0.extend_from_slice(&state.v);
    let dim = sys.dim();
    let hook_ws = sys.workspace();
    let nq = model.nq();
    let mut rec = ObserverRecorder {
        model,
        ws: sys.workspace(),
        observer,
        error: None,
    };
    // (t, the last accepted state, the error) of a failed partition switch.
    type HookError = Option<(f64, Vec<f64>, DynamicsError)>;
    let hook_error: Rc<RefCell<HookError>> = Rc::new(RefCell::new(None));
    let hook_err = Rc::clone(&hook_error);
    let switch = options.switch_partitions && model.n_constraint_rows() > 0;
    let mut sim = Simulation::new();
    if let Some(rate) = options.sample_rate {
        sim = sim.sample_rate(rate);
    }
    let mut sim = sim.after_step(move |t, y| {
        if !switch {
            return HookAction::Continue;
        }
        let mut ws = hook_ws.borrow_mut();
        match partition_needs_switch(model, &mut ws) {
            Ok(false) => HookAction::Continue,
            Ok(true) => {
                // The state as accepted, for the error (a switch is rare: one copy each).
                let accepted = y.to_vec();
                let (q, v) = y.split_at_mut(nq);
                match switch_partition(model, &mut ws, t, q, v) {
                    Ok(()) => HookAction::Modified,
                    Err(e) => {
                        *hook_err.borrow_mut() = Some((t, accepted, e));
                        HookAction::Stop
                    }
                }
            }
            Err(e) => {
                *hook_err.borrow_mut() = Some((t, y.to_vec(), e));
                HookAction::Stop
            }
        }
    });
    let settings = options.settings.clone();
    // One monomorphised run per method.
    macro_rules! run {
        ($stepper:expr) => {
            run_with($stepper, &mut sim, &mut sys, state.t, &y0, t_end, &mut rec)
        };
    }
    let result = match options.method {
        Method::Dopri5 => run!(Dopri5::new(dim, settings)),
        Method::Dop853 => run!(Dop853::new(dim, settings)),
        Method::Rk4 => run!(Rk4::new(dim, settings)),
        Method::Radau5 => run!(Radau5::new(dim, settings)),
        Method::Auto => run!(
            Dopri5::new(dim, settings.clone())
                .and_then(|d| Fallback::new(d, Radau5::new(dim, settings)?))
        ),
    };
    if let Some(e) = rec.error.take() {
        return Err(e);
    }
    if let Some((t, y, e)) = hook_error.borrow_mut().take() {
        return Err(IntegrateError::System {
            t,
            t_eval: t,
            y,
            source: e,
        });
    }
    result
}

#[allow(clippy::too_many_arguments)]
fn run_with<St: Stepper, R: Recorder>(
    stepper: Result<St, IntegrateError<std::convert::Infallible>>,
    sim: &mut Simulation<'_>,
    sys: &mut MultibodySystem<'_>,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    rec: &mut R,
) -> Result<RunSummary, IntegrateError<DynamicsError>> {
    let mut stepper = stepper.map_err(|e| e.map_system(|never| match never {}))?;
    sim.run(&mut stepper, sys, t0, y0, t_end, rec)
}
