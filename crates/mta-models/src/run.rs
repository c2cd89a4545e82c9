//! Running an assembly over a field: the simulation loop and its output rows.

use std::ops::ControlFlow;

use crate::number_text::short;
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
    /// Integration method; default [`Method::Auto`]: DOPRI5, continuing with Radau IIA from
    /// the point where the problem turns stiff (as it does at low speeds, where the tyres'
    /// slip stiffness, $\partial P_k/\partial\omega \propto 1/v$, makes a fast spin mode).
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step, s.
    pub max_step: f64,
}

/// Largest number of output samples of a run, `duration × sample_rate`: 10⁸ rows of the
/// assembly's time series are already tens of gigabytes of CSV.
pub const MAX_SAMPLES: f64 = 1e8;

/// The most integrator steps a run may attempt ([`Settings::max_steps`]); a `max_step` that
/// needs more than this over the duration is refused by [`RunOptions::check`].
pub const MAX_STEPS: usize = 50_000_000;

/// A run option outside its range ([`RunOptions::check`]): the scenario key (`run.rtol`),
/// the rule it breaks and the value given.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("{key}: {reason}, got {}", short(*value))]
pub struct InvalidRunOption {
    /// The scenario key, `run.` included.
    pub key: &'static str,
    /// The rule (`must be below 1`, ...).
    pub reason: &'static str,
    /// `key` and `reason` as one phrase, `run.rtol (must be below 1)`: the name of the
    /// [`IntegrateError::InvalidSetting`] that [`run`] returns.
    pub setting: &'static str,
    /// The value given (for the sample count: `duration × sample_rate`).
    pub value: f64,
}

/// An [`InvalidRunOption`] for `$key` breaking `$reason` with `$value`.
macro_rules! invalid {
    ($key:literal, $reason:literal, $value:expr) => {
        InvalidRunOption {
            key: $key,
            reason: $reason,
            setting: concat!($key, " (", $reason, ")"),
            value: $value,
        }
    };
}

impl RunOptions {
    /// Checks the options: `duration`, `sample_rate`, `atol` and `max_step` finite and
    /// $> 0$, `rtol` in $(0, 1)$ (a relative tolerance of 100 % or more accepts any step, and
    /// Radau IIA then returns garbage), at most [`MAX_STEPS`] steps of `max_step` over the
    /// duration, and at most [`MAX_SAMPLES`] output samples
    /// (`duration × sample_rate`). [`run`] checks them before it starts.
    ///
    /// # Errors
    /// The first option out of range, named by its scenario key.
    pub fn check(&self) -> Result<(), InvalidRunOption> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.duration) {
            return Err(invalid!(
                "run.duration",
                "must be finite and positive",
                self.duration
            ));
        }
        if !positive(self.sample_rate) {
            return Err(invalid!(
                "run.sample_rate",
                "must be finite and positive",
                self.sample_rate
            ));
        }
        if !(positive(self.rtol) && self.rtol < 1.0) {
            return Err(invalid!(
                "run.rtol",
                "must be positive and below 1",
                self.rtol
            ));
        }
        if !positive(self.atol) {
            return Err(invalid!(
                "run.atol",
                "must be finite and positive",
                self.atol
            ));
        }
        if !positive(self.max_step) {
            return Err(invalid!(
                "run.max_step",
                "must be finite and positive",
                self.max_step
            ));
        }
        // Steps too small to finish in MAX_STEPS (1e-300 even made no progress on t: the
        // run ran on for the quarter of an hour its step count allowed).
        let steps = self.duration / self.max_step;
        if steps > MAX_STEPS as f64 {
            return Err(invalid!(
                "run.max_step",
                "run.duration / run.max_step (steps) must be at most 5e7",
                self.max_step
            ));
        }
        let samples = self.duration * self.sample_rate;
        if samples > MAX_SAMPLES {
            return Err(invalid!(
                "run.sample_rate",
                "run.duration × run.sample_rate (output samples) must be at most 1e8",
                samples
            ));
        }
        Ok(())
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            duration: 20.0,
            sample_rate: 200.0,
            method: Method::Auto,
            rtol: 1e-6,
            atol: 1e-8,
            max_step: 0.01,
        }
    }
}

/// Simulates the assembly from `state`, calling `on_row(t, values)` with the values of the
/// [`output::columns`] after `t` at every sample.
///
/// # Errors
/// [`IntegrateError::InvalidSetting`] (named by [`InvalidRunOption::setting`]) for options
/// that fail [`RunOptions::check`], before anything is computed; otherwise the
/// integrator's errors.
pub fn run(
    assembly: &Assembly,
    state: &State,
    options: &RunOptions,
    mut on_row: impl FnMut(f64, &[f64]) -> ControlFlow<()>,
) -> Result<RunSummary, IntegrateError<DynamicsError>> {
    options
        .check()
        .map_err(|e| IntegrateError::InvalidSetting {
            name: e.setting,
            value: e.value,
        })?;
    let mut settings = Settings::default()
        .rtol(options.rtol)
        .atol(options.atol)
        .max_step(options.max_step)
        .max_steps(MAX_STEPS);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn with(f: impl FnOnce(&mut RunOptions)) -> Result<(), InvalidRunOption> {
        let mut o = RunOptions::default();
        f(&mut o);
        o.check()
    }

    #[test]
    fn run_options_check_bounds_rtol_and_the_sample_count() {
        assert_eq!(RunOptions::default().check(), Ok(()));
        assert_eq!(with(|o| o.rtol = 0.5), Ok(()));
        for rtol in [1.0, 1e30, 0.0, -1e-6, f64::NAN, f64::INFINITY] {
            let e = with(|o| o.rtol = rtol).unwrap_err();
            assert_eq!(e.key, "run.rtol", "{rtol}");
            assert!(e.to_string().starts_with("run.rtol: "), "{e}");
            assert!(e.setting.contains("below 1"), "{}", e.setting);
        }
        let e = with(|o| o.sample_rate = 1e9).unwrap_err();
        assert_eq!(e.key, "run.sample_rate");
        assert_eq!(e.value, 2e10);
        assert!(e.to_string().contains("1e8"), "{e}");
        // 1e8 samples exactly is allowed (with steps few enough); one more is not.
        assert_eq!(
            with(|o| {
                o.duration = 1e6;
                o.sample_rate = 100.0;
                o.max_step = 1.0;
            }),
            Ok(())
        );
        // At most MAX_STEPS steps of max_step over the duration.
        assert_eq!(with(|o| o.max_step = 20.0 / MAX_STEPS as f64), Ok(()));
        for step in [1e-9, 1e-300] {
            let e = with(|o| o.max_step = step).unwrap_err();
            assert_eq!(e.key, "run.max_step", "{step}");
            assert!(e.to_string().contains("5e7"), "{e}");
        }
        assert!(with(|o| o.duration = 1e300).is_err());
        for (key, f) in [
            (
                "run.duration",
                (|o: &mut RunOptions| o.duration = 0.0) as fn(&mut _),
            ),
            ("run.sample_rate", |o| o.sample_rate = f64::NAN),
            ("run.atol", |o| o.atol = -1.0),
            ("run.max_step", |o| o.max_step = f64::INFINITY),
        ] {
            assert_eq!(with(f).unwrap_err().key, key);
        }
    }
}
