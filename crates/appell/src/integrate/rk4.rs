//! Classical fixed-step Runge–Kutta method of order 4.
#![allow(clippy::needless_range_loop)]

use super::common::{EvalFail, Tols, check_bound, check_settings, check_state, eval};
use super::{IntegrateError, NonFiniteKind, OdeSystem, Settings, Stats, Stepper};
use std::convert::Infallible;

/// Classical Runge–Kutta method ("RK4") with a fixed step $h$:
/// $$y_{n+1} = y_n + \frac h6 (k_1 + 2k_2 + 2k_3 + k_4),$$
/// $k_1 = f(t_n, y_n)$, $k_2 = f(t_n + \tfrac h2, y_n + \tfrac h2 k_1)$,
/// $k_3 = f(t_n + \tfrac h2, y_n + \tfrac h2 k_2)$, $k_4 = f(t_n + h, y_n + h k_3)$.
///
/// The step is [`Settings::initial_step`] (required); the last step before a bound is
/// shortened to land on it. Dense output is the cubic Hermite interpolant through
/// $(t_n, y_n, f_n)$ and $(t_{n+1}, y_{n+1}, f_{n+1})$ (order 3); $f_{n+1}$ is reused
/// as $k_1$ of the next step, so a step costs four evaluations.
#[derive(Debug, Clone)]
pub struct Rk4 {
    n: usize,
    h: f64,
    max_steps: usize,
    initialized: bool,
    t: f64,
    t_prev: f64,
    attempts: usize,
    stats: Stats,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    f: Vec<f64>,
    f_prev: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    ytmp: Vec<f64>,
}

impl Rk4 {
    /// Builds a stepper; `settings.initial_step` is the fixed step size.
    ///
    /// # Errors
    /// [`IntegrateError::MissingSetting`] without `settings.initial_step`;
    /// [`IntegrateError::InvalidSetting`] for any setting out of range, the tolerances
    /// included: they are validated as for the adaptive methods, though a fixed step does
    /// not use them, so that a setting refused by one method is refused by all.
    pub fn new(dim: usize, settings: Settings) -> Result<Self, IntegrateError<Infallible>> {
        check_settings(&settings)?;
        Tols::new(&settings, dim)?;
        let h = settings
            .initial_step
            .ok_or(IntegrateError::MissingSetting {
                name: "initial_step",
            })?
            .min(settings.max_step);
        let z = || vec![0.0; dim];
        Ok(Rk4 {
            n: dim,
            h,
            max_steps: settings.max_steps,
            initialized: false,
            t: 0.0,
            t_prev: 0.0,
            attempts: 0,
            stats: Stats::default(),
            y: z(),
            y_prev: z(),
            f: z(),
            f_prev: z(),
            k2: z(),
            k3: z(),
            k4: z(),
            ytmp: z(),
        })
    }

    /// Shorthand for a stepper of fixed step `h` with default settings.
    pub fn with_step(dim: usize, h: f64) -> Result<Self, IntegrateError<Infallible>> {
        Rk4::new(dim, Settings::default().initial_step(h))
    }

    fn start<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        check_state(t0, y0, self.n)?;
        self.y.copy_from_slice(y0);
        self.y_prev.copy_from_slice(y0);
        self.t = t0;
        self.t_prev = t0;
        eval(sys, t0, &self.y, &mut self.f, &mut self.stats.rhs_evals)
            .map_err(|e| e.into_error(t0, y0))?;
        self.f_prev.copy_from_slice(&self.f);
        self.initialized = true;
        Ok(())
    }
}

impl Stepper for Rk4 {
    fn dim(&self) -> usize {
        self.n
    }

    fn name(&self) -> &'static str {
        "RK4"
    }

    fn init<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        self.stats = Stats::default();
        self.attempts = 0;
        self.start(sys, t0, y0)
    }

    fn reset<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        self.start(sys, t, y)
    }

    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_bound: f64,
    ) -> Result<(), IntegrateError<S::Error>> {
        if !self.initialized {
            return Err(IntegrateError::NotInitialized);
        }
        check_bound(t_bound)?;
        if t_bound == self.t {
            return Ok(());
        }
        if self.attempts >= self.max_steps {
            return Err(IntegrateError::TooManySteps {
                max_steps: self.max_steps,
                t: self.t,
                y: self.y.clone(),
            });
        }
        self.attempts += 1;
        let n = self.n;
        let dir = (t_bound - self.t).signum();
        let rest = (t_bound - self.t).abs();
        // Land on the bound when within a relative 1e-9 of a full step.
        let last = self.h * (1.0 + 1e-9) >= rest;
        let h = if last { t_bound - self.t } else { dir * self.h };
        let t = self.t;
        let cnt = &mut self.stats.rhs_evals;
        let res: Result<(), EvalFail<S::Error>> = (|| {
            for i in 0..n {
                self.ytmp[i] = self.y[i] + 0.5 * h * self.f[i];
            }
            eval(sys, t + 0.5 * h, &self.ytmp, &mut self.k2, cnt)?;
            for i in 0..n {
                self.ytmp[i] = self.y[i] + 0.5 * h * self.k2[i];
            }
            eval(sys, t + 0.5 * h, &self.ytmp, &mut self.k3, cnt)?;
            for i in 0..n {
                self.ytmp[i] = self.y[i] + h * self.k3[i];
            }
            eval(sys, t + h, &self.ytmp, &mut self.k4, cnt)?;
            for i in 0..n {
                self.ytmp[i] = self.y[i]
                    + h / 6.0 * (self.f[i] + 2.0 * (self.k2[i] + self.k3[i]) + self.k4[i]);
            }
            Ok(())
        })();
        if let Err(e) = res {
            return Err(e.into_error(self.t, &self.y));
        }
        if let Some(component) = self.ytmp.iter().position(|v| !v.is_finite()) {
            return Err(IntegrateError::NonFinite {
                kind: NonFiniteKind::State,
                component,
                t_eval: t + h,
                t: self.t,
                y: self.y.clone(),
            });
        }
        let t_new = if last { t_bound } else { t + h };
        // f at the new point: next k1 and the Hermite slope.
        if let Err(e) = eval(sys, t_new, &self.ytmp, &mut self.k2, cnt) {
            return Err(e.into_error(self.t, &self.y));
        }
        std::mem::swap(&mut self.y_prev, &mut self.y);
        std::mem::swap(&mut self.y, &mut self.ytmp);
        std::mem::swap(&mut self.f_prev, &mut self.f);
        std::mem::swap(&mut self.f, &mut self.k2);
        self.t_prev = t;
        self.t = t_new;
        self.stats.accepted += 1;
        Ok(())
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn t_prev(&self) -> f64 {
        self.t_prev
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn h(&self) -> f64 {
        self.h
    }

    fn dense(&self, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_prev;
        if h == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t_prev) / h;
        // Cubic Hermite basis.
        let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        let h10 = s * (1.0 - s) * (1.0 - s);
        let h01 = s * s * (3.0 - 2.0 * s);
        let h11 = s * s * (s - 1.0);
        for i in 0..self.n {
            out[i] = h00 * self.y_prev[i]
                + h * h10 * self.f_prev[i]
                + h01 * self.y[i]
                + h * h11 * self.f[i];
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}
