//! Running an assembly over a field: the simulation loop and its output rows.

use std::ops::ControlFlow;

use appell::integrate::{IntegrateError, RunSummary, Settings};
use appell::simulation::{Method, SimOptions, simulate};
use appell::{DynamicsError, Model, State, Workspace};

use crate::assembly::Assembly;
use crate::output;

/// Numerical settings of a run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunOptions {
    /// Simulated time, s.
    pub duration: f64,
    /// Output samples per second, Hz.
    pub sample_rate: f64,
    /// Integration method.
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step, s.
    pub max_step: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            duration: 20.0,
            sample_rate: 200.0,
            method: Method::Dopri5,
            rtol: 1e-6,
            atol: 1e-8,
            max_step: 0.01,
        }
    }
}

/// Simulates the assembly from `state`, calling `on_row(t, values)` with the values of the
/// [`output::columns`] after `t` at every sample.
pub fn run(
    assembly: &Assembly,
    state: &State,
    options: &RunOptions,
    mut on_row: impl FnMut(f64, &[f64]) -> ControlFlow<()>,
) -> Result<RunSummary, IntegrateError<DynamicsError>> {
    let mut settings = Settings::default()
        .rtol(options.rtol)
        .atol(options.atol)
        .max_step(options.max_step)
        .max_steps(50_000_000);
    if options.method == Method::Rk4 {
        // Fixed step: the largest step, at most a tenth of the sample interval.
        settings = settings.initial_step(options.max_step.min(0.1 / options.sample_rate));
    }
    let sim = SimOptions {
        method: options.method,
        settings,
        sample_rate: Some(options.sample_rate),
        switch_partitions: true,
    };
    let mut values = Vec::with_capacity(output::columns(assembly).len());
    let mut observer = |_m: &Model, ws: &Workspace, t: f64, _q: &[f64], u: &[f64], _v: &[f64]| {
        values.clear();
        output::row(assembly, ws, u, &mut values);
        on_row(t, &values)
    };
    simulate(
        &assembly.model,
        state,
        state.t + options.duration,
        &sim,
        &mut observer,
    )
}
