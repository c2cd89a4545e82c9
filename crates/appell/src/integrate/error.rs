//! Errors of the integration layer.

/// Which quantity became non-finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonFiniteKind {
    /// A component of the state $y$ (initial value or a computed step).
    State,
    /// A component of the derivative $f(t, y)$ returned by the system.
    Derivative,
}

impl std::fmt::Display for NonFiniteKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            NonFiniteKind::State => "state",
            NonFiniteKind::Derivative => "derivative",
        })
    }
}

/// Failure of an integrator or of the driver.
///
/// The run-time variants carry the time `t` of the last accepted point and the state
/// `y` there (the last good state), so that a caller can inspect or restart from it.
/// These vectors are allocated only when an error is built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IntegrateError<E: std::error::Error + 'static> {
    /// A state or derivative component is NaN or infinite.
    #[error(
        "non-finite {kind} (component {component}) evaluating at t = {t_eval}; last good t = {t}"
    )]
    NonFinite {
        /// What became non-finite.
        kind: NonFiniteKind,
        /// Index of the first offending component.
        component: usize,
        /// Time at which the offending value was produced.
        t_eval: f64,
        /// Time of the last good state.
        t: f64,
        /// Last good state.
        y: Vec<f64>,
    },
    /// The step size became too small relative to $t$ (the problem is singular or
    /// the tolerance cannot be met in floating point).
    #[error("step size underflow at t = {t} (h = {h:e})")]
    StepSizeUnderflow {
        /// Time of the last good state.
        t: f64,
        /// The step size that was too small.
        h: f64,
        /// Last good state.
        y: Vec<f64>,
    },
    /// More than the allowed number of attempted steps.
    #[error("more than {max_steps} steps needed; stopped at t = {t}")]
    TooManySteps {
        /// The limit ([`Settings::max_steps`](super::Settings::max_steps)).
        max_steps: usize,
        /// Time of the last good state.
        t: f64,
        /// Last good state.
        y: Vec<f64>,
    },
    /// An explicit method found the problem stiff: its step size has been limited by
    /// stability, not accuracy, for
    /// [`Settings::stiff_detection`](super::Settings::stiff_detection) steps
    /// (Hairer–Wanner II, section IV.2). An implicit method ([`Radau5`](super::Radau5))
    /// or [`Fallback`](super::Fallback) solves such problems in far fewer steps.
    #[error(
        "the problem is stiff for {method} at t = {t} (h*lambda = {h_lambda:.3} beyond its \
         stability boundary {boundary} on {steps} steps, h = {h:.3e}): use the implicit \
         Radau IIA method (radau5)"
    )]
    Stiff {
        /// Name of the explicit method (`"DOPRI5"`, `"DOP853"`).
        method: &'static str,
        /// Time of the last good state.
        t: f64,
        /// Size of the step that completed the count.
        h: f64,
        /// Its estimate $h\lambda$ of the dominant eigenvalue times the step.
        h_lambda: f64,
        /// The method's stability boundary on the negative real axis.
        boundary: f64,
        /// Stiff steps counted.
        steps: usize,
        /// Last good state.
        y: Vec<f64>,
    },
    /// The system's right-hand side returned an error.
    #[error("right-hand side failed evaluating at t = {t_eval}; last good t = {t}")]
    System {
        /// The system's error.
        #[source]
        source: E,
        /// Time at which the failing evaluation was requested.
        t_eval: f64,
        /// Time of the last good state.
        t: f64,
        /// Last good state.
        y: Vec<f64>,
    },
    /// A vector passed in has the wrong length.
    #[error("dimension mismatch for {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A setting or argument is out of range (a negative tolerance, a relative tolerance
    /// below [`MIN_RTOL`](super::MIN_RTOL), a non-finite time, no step allowed, ...).
    #[error("invalid value for {name}: {value}")]
    InvalidSetting {
        /// Name of the setting or argument.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A setting the method needs was not given (the fixed step of [`Rk4`](super::Rk4),
    /// [`Settings::initial_step`](super::Settings::initial_step)).
    #[error("missing setting {name}")]
    MissingSetting {
        /// Name of the setting.
        name: &'static str,
    },
    /// [`Stepper::step`](super::Stepper::step) was called before
    /// [`Stepper::init`](super::Stepper::init).
    #[error("stepper used before init")]
    NotInitialized,
}

impl<E: std::error::Error + 'static> IntegrateError<E> {
    /// Time of the last good state, for the run-time variants.
    pub fn time(&self) -> Option<f64> {
        match self {
            IntegrateError::NonFinite { t, .. }
            | IntegrateError::StepSizeUnderflow { t, .. }
            | IntegrateError::TooManySteps { t, .. }
            | IntegrateError::Stiff { t, .. }
            | IntegrateError::System { t, .. } => Some(*t),
            _ => None,
        }
    }

    /// Last good state, for the run-time variants.
    pub fn last_state(&self) -> Option<&[f64]> {
        match self {
            IntegrateError::NonFinite { y, .. }
            | IntegrateError::StepSizeUnderflow { y, .. }
            | IntegrateError::TooManySteps { y, .. }
            | IntegrateError::Stiff { y, .. }
            | IntegrateError::System { y, .. } => Some(y),
            _ => None,
        }
    }

    /// Converts an error whose system error type is uninhabited-compatible: maps the
    /// [`System`](IntegrateError::System) payload with `f`.
    pub fn map_system<F, E2: std::error::Error + 'static>(self, f: F) -> IntegrateError<E2>
    where
        F: FnOnce(E) -> E2,
    {
        match self {
            IntegrateError::NonFinite {
                kind,
                component,
                t_eval,
                t,
                y,
            } => IntegrateError::NonFinite {
                kind,
                component,
                t_eval,
                t,
                y,
            },
            IntegrateError::StepSizeUnderflow { t, h, y } => {
                IntegrateError::StepSizeUnderflow { t, h, y }
            }
            IntegrateError::TooManySteps { max_steps, t, y } => {
                IntegrateError::TooManySteps { max_steps, t, y }
            }
            IntegrateError::Stiff {
                method,
                t,
                h,
                h_lambda,
                boundary,
                steps,
                y,
            } => IntegrateError::Stiff {
                method,
                t,
                h,
                h_lambda,
                boundary,
                steps,
                y,
            },
            IntegrateError::System {
                source,
                t_eval,
                t,
                y,
            } => IntegrateError::System {
                source: f(source),
                t_eval,
                t,
                y,
            },
            IntegrateError::DimensionMismatch {
                what,
                expected,
                found,
            } => IntegrateError::DimensionMismatch {
                what,
                expected,
                found,
            },
            IntegrateError::InvalidSetting { name, value } => {
                IntegrateError::InvalidSetting { name, value }
            }
            IntegrateError::MissingSetting { name } => IntegrateError::MissingSetting { name },
            IntegrateError::NotInitialized => IntegrateError::NotInitialized,
        }
    }
}
