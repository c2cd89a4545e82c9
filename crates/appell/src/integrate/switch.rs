//! A stepper that starts explicit and continues implicit when the problem turns stiff.

use super::{IntegrateError, OdeSystem, Stats, Stepper};

/// A change of method during a run: the primary method found the problem stiff at `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodSwitch {
    /// Time of the switch (the last point accepted by the first method).
    pub t: f64,
    /// The method the run started with ([`Stepper::name`], e.g. `"DOPRI5"`).
    pub from: &'static str,
    /// The method it continued with (e.g. `"RADAU5"`).
    pub to: &'static str,
}

impl std::fmt::Display for MethodSwitch {
    /// `stiff at t = 0.125: switched from dopri5 to radau5` (the names in lowercase, as
    /// the method names of a scenario).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use std::fmt::Write;
        let lower = |f: &mut std::fmt::Formatter<'_>, s: &str| {
            s.chars()
                .try_for_each(|c| f.write_char(c.to_ascii_lowercase()))
        };
        write!(f, "stiff at t = {}: switched from ", self.t)?;
        lower(f, self.from)?;
        f.write_str(" to ")?;
        lower(f, self.to)
    }
}

/// Runs `primary` until it reports [`IntegrateError::Stiff`], then continues from its last
/// accepted point with `fallback` (once; there is no switch back).
///
/// The primary stops *before* the step that completed its stiffness count, so the switch
/// point is a point the driver has already sampled up to: the fallback's first step starts
/// there, and samples and events continue on the same grid with nothing repeated or left
/// out. Until the switch every call is passed straight to `primary`, so a run that never
/// turns stiff is bit for bit the primary's run. [`Stepper::stats`] adds the work of both;
/// [`Settings::max_steps`](super::Settings::max_steps) applies to each method separately.
/// The switch is reported by [`Stepper::switch`] and in
/// [`RunSummary::switch`](super::RunSummary::switch).
#[derive(Debug, Clone)]
pub struct Fallback<A, B> {
    primary: A,
    fallback: B,
    switched: Option<MethodSwitch>,
    /// Work of the primary up to the switch.
    before: Stats,
}

impl<A: Stepper, B: Stepper> Fallback<A, B> {
    /// Combines two steppers of the same dimension.
    pub fn new(primary: A, fallback: B) -> Result<Self, IntegrateError<std::convert::Infallible>> {
        if fallback.dim() != primary.dim() {
            return Err(IntegrateError::DimensionMismatch {
                what: "fallback stepper",
                expected: primary.dim(),
                found: fallback.dim(),
            });
        }
        Ok(Fallback {
            primary,
            fallback,
            switched: None,
            before: Stats::default(),
        })
    }

    /// Whether the fallback method is the one running.
    fn on_fallback(&self) -> bool {
        self.switched.is_some()
    }
}

/// Calls `$body` with the active stepper bound to `$s`.
macro_rules! active {
    ($self:ident, $s:ident => $body:expr) => {
        if $self.on_fallback() {
            let $s = &$self.fallback;
            $body
        } else {
            let $s = &$self.primary;
            $body
        }
    };
}

impl<A: Stepper, B: Stepper> Stepper for Fallback<A, B> {
    fn dim(&self) -> usize {
        self.primary.dim()
    }

    fn name(&self) -> &'static str {
        active!(self, s => s.name())
    }

    fn init<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        self.switched = None;
        self.before = Stats::default();
        self.primary.init(sys, t0, y0)
    }

    fn reset<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        if self.on_fallback() {
            self.fallback.reset(sys, t, y)
        } else {
            self.primary.reset(sys, t, y)
        }
    }

    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_bound: f64,
    ) -> Result<(), IntegrateError<S::Error>> {
        if self.on_fallback() {
            return self.fallback.step(sys, t_bound);
        }
        match self.primary.step(sys, t_bound) {
            Err(IntegrateError::Stiff { t, y, .. }) => {
                self.before = self.primary.stats();
                self.switched = Some(MethodSwitch {
                    t,
                    from: self.primary.name(),
                    to: self.fallback.name(),
                });
                self.fallback.init(sys, t, &y)?;
                self.fallback.step(sys, t_bound)
            }
            other => other,
        }
    }

    fn t(&self) -> f64 {
        active!(self, s => s.t())
    }

    fn t_prev(&self) -> f64 {
        active!(self, s => s.t_prev())
    }

    fn y(&self) -> &[f64] {
        active!(self, s => s.y())
    }

    fn h(&self) -> f64 {
        active!(self, s => s.h())
    }

    fn dense(&self, t: f64, out: &mut [f64]) {
        active!(self, s => s.dense(t, out))
    }

    fn stats(&self) -> Stats {
        if self.on_fallback() {
            self.before + self.fallback.stats()
        } else {
            self.primary.stats()
        }
    }

    fn switch(&self) -> Option<MethodSwitch> {
        self.switched
    }
}
