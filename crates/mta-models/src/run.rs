//! Running an assembly over a field: the simulation loop and its output rows.

use std::ops::ControlFlow;

use crate::number_text::short;
use appell::integrate::{IntegrateError, RunSummary, Settings};
use appell::simulation::{Method, SimOptions, simulate};
use appell::{BodyId, DynamicsError, Model, State, Workspace};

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
    /// The value given (for the bounds on two options, the step and sample counts: the
    /// count).
    pub value: f64,
    /// For a bound on two options: the other one (`run.duration`), which a caller may name
    /// instead when only it was changed.
    pub with: Option<&'static str>,
}

/// An [`InvalidRunOption`] for `$key` breaking `$reason` with `$value`.
macro_rules! invalid {
    ($key:literal, $reason:literal, $value:expr) => {
        InvalidRunOption {
            key: $key,
            reason: $reason,
            setting: concat!($key, " (", $reason, ")"),
            value: $value,
            with: None,
        }
    };
    ($key:literal, $reason:literal, $value:expr, with $other:literal) => {
        InvalidRunOption {
            with: Some($other),
            ..invalid!($key, $reason, $value)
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
        if !(self.rtol >= appell::integrate::MIN_RTOL && self.rtol < 1.0) {
            return Err(invalid!(
                "run.rtol",
                "must be at least 10 × machine epsilon (2.2e-15) and below 1",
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
                steps,
                with "run.duration"
            ));
        }
        let samples = self.duration * self.sample_rate;
        if samples > MAX_SAMPLES {
            return Err(invalid!(
                "run.sample_rate",
                "run.duration × run.sample_rate (output samples) must be at most 1e8",
                samples,
                with "run.duration"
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

/// Why a run stopped before its end.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The integrator failed (or refused the options, [`IntegrateError::InvalidSetting`]).
    #[error(transparent)]
    Integrate(#[from] IntegrateError<DynamicsError>),
    /// A frame turned over: its z axis points below the horizon. The tyres, the no-side-slip
    /// axles and the soil describe a machine on its wheels, not one on its side or back, so
    /// the run stops at the first sample that shows it (that sample's row is the last one).
    #[error(
        "the {} overturned at t = {t} s ({:.1}° from upright); the model holds only for a \
         machine on its wheels",
        frame_name(body),
        tilt.to_degrees()
    )]
    Overturned {
        /// `front`, `rear` or `sower`.
        body: &'static str,
        /// Time of the sample, s.
        t: f64,
        /// Angle between the frame's z axis and the world's, rad (above π/2).
        tilt: f64,
    },
    /// A wheel's centre went below the ground under it: the tyre was compressed beyond its
    /// free radius (dynamic radius $r_d < 0$), which no tyre survives.
    #[error(
        "the centre of wheel {wheel} went below the ground at t = {t} s (dynamic radius \
         {rd:.3} m); the tyre is compressed beyond its free radius"
    )]
    WheelBelowGround {
        /// `fl`, `fr`, `rl`, `rr`, `sl` or `sr`.
        wheel: &'static str,
        /// Time of the sample, s.
        t: f64,
        /// The dynamic radius there, m (negative).
        rd: f64,
    },
}

/// `front` → `front half-frame`, `sower` → `sower frame`.
fn frame_name(body: &str) -> String {
    match body {
        "front" | "rear" => format!("{body} half-frame"),
        _ => format!("{body} frame"),
    }
}

/// What a sample is checked for ([`RunError::Overturned`], [`RunError::WheelBelowGround`]):
/// the frames and where the rows hold the wheels' dynamic radii, found once per run.
struct Breakdown {
    frames: Vec<(&'static str, BodyId)>,
    /// (wheel, index of its `rd` in a row's values).
    radii: Vec<(&'static str, usize)>,
}

impl Breakdown {
    fn new(assembly: &Assembly) -> Self {
        let mut frames = vec![("front", assembly.front), ("rear", assembly.rear)];
        frames.extend(assembly.sower.map(|s| ("sower", s)));
        let n_body = output::body_names(assembly).len() * output::BODY_QUANTITIES.len();
        let rd_at = output::WHEEL_QUANTITIES
            .iter()
            .position(|&q| q == "rd")
            .expect("rd is a wheel column");
        let radii = output::wheel_names(assembly)
            .into_iter()
            .enumerate()
            .map(|(k, w)| (w, n_body + k * output::WHEEL_QUANTITIES.len() + rd_at))
            .collect();
        Self { frames, radii }
    }

    /// The first physically impossible thing the sample at `t` shows, from the workspace and
    /// the row's values.
    fn check(&self, ws: &Workspace, t: f64, values: &[f64]) -> Option<RunError> {
        for &(body, id) in &self.frames {
            // The z axis's world z component: cos of the tilt from upright.
            let up = ws.pose(id).rotation[(2, 2)];
            if up < 0.0 {
                return Some(RunError::Overturned {
                    body,
                    t,
                    tilt: up.clamp(-1.0, 1.0).acos(),
                });
            }
        }
        self.radii.iter().find_map(|&(wheel, k)| {
            let rd = values[k];
            (rd < 0.0).then_some(RunError::WheelBelowGround { wheel, t, rd })
        })
    }
}

/// Simulates the assembly from `state`, calling `on_row(t, values)` with the values of the
/// [`output::columns`] after `t` at every sample.
///
/// # Errors
/// [`IntegrateError::InvalidSetting`] (named by [`InvalidRunOption::setting`]) for options
/// that fail [`RunOptions::check`], before anything is computed; the integrator's errors;
/// and [`RunError::Overturned`], [`RunError::WheelBelowGround`] after the row of the first
/// sample that shows the machine in a state its model does not describe.
pub fn run(
    assembly: &Assembly,
    state: &State,
    options: &RunOptions,
    mut on_row: impl FnMut(f64, &[f64]) -> ControlFlow<()>,
) -> Result<RunSummary, RunError> {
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
    let checks = Breakdown::new(assembly);
    let mut broken = None;
    let mut observer = |_m: &Model, ws: &Workspace, t: f64, _q: &[f64], u: &[f64], _v: &[f64]| {
        values.clear();
        output::row(assembly, ws, u, &mut values);
        on_row(t, &values)?;
        broken = checks.check(ws, t, &values);
        if broken.is_some() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let summary = simulate(
        &assembly.model,
        state,
        state.t + options.duration,
        &sim,
        &mut observer,
    )?;
    match broken {
        Some(e) => Err(e),
        None => Ok(summary),
    }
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
        for rtol in [1.0, 1e30, 0.0, -1e-6, 1e-20, f64::NAN, f64::INFINITY] {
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
