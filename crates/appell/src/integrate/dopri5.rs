//! Dormand–Prince 5(4) with PI step-size control and 4th-order dense output.
#![allow(clippy::needless_range_loop)]

use super::common::{
    EvalFail, Tols, check_bound, check_settings, check_state, clamp_step, eval, h_min, hinit,
};
use super::stiffness::Detector;
use super::{IntegrateError, OdeSystem, Settings, Stats, Stepper};
use std::convert::Infallible;

// Butcher tableau of Dormand & Prince (1980), HNW I, Table II.5.2.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients b - b_hat.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Shampine 1986 / HNW I, II.6).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;
/// Stability boundary of DOPRI5 on the negative real axis used by the stiffness test
/// (Hairer's code DOPRI5).
const STABILITY_BOUNDARY: f64 = 3.25;

/// Adaptive Dormand–Prince 5(4) ("DOPRI5") with dense output.
///
/// Seven stages with the FSAL property (six new evaluations per step), local
/// extrapolation (the 5th-order result is propagated), PI step-size control
/// $$h_\text{new} = h \\,\mathrm{clamp}\\!\left(\frac{1}{\mathrm{safety}}\\,
/// \mathrm{err}\_n^{-\alpha}\\,\mathrm{err}\_{n-1}^{\beta}\right),
/// \quad \alpha = 0.2 - 0.75\beta,\ \beta = 0.04,$$
/// with $h_\text{new}/h \in [0.1, 5]$, and the 4th-order continuous extension
/// $$u(t_0 + \theta h) = r_1 + \theta\big(r_2 + (1-\theta)(r_3 + \theta(r_4 + (1-\theta) r_5))\big)$$
/// (HNW I, section II.6).
///
/// Stiffness detection ([`Settings::stiff_detection`]): stages 6 and 7 are both evaluated
/// at $t + h$, so $h\lambda \approx |h|\\,\\|k_7 - k_6\\| / \\|y_1 - \hat y_6\\|$ with
/// $\hat y_6$ the argument of stage 6 (Hairer–Wanner II, IV.2); a step counts as stiff
/// when this exceeds 3.25. When the problem is declared stiff the step is not taken and
/// [`IntegrateError::Stiff`] reports the last accepted point.
#[derive(Debug, Clone)]
pub struct Dopri5 {
    n: usize,
    tols: Tols,
    settings: Settings,
    beta: f64,
    initialized: bool,
    t: f64,
    t_prev: f64,
    h_abs: f64,
    facold: f64,
    last_rejected: bool,
    attempts: usize,
    stats: Stats,
    y: Vec<f64>,
    y_new: Vec<f64>,
    ytmp: Vec<f64>,
    k: [Vec<f64>; 7],
    cont: Vec<f64>,
    h_dense: f64,
    stiffness: Detector,
}

impl Dopri5 {
    /// Builds a stepper for systems of dimension `dim`, allocating every buffer.
    pub fn new(dim: usize, settings: Settings) -> Result<Self, IntegrateError<Infallible>> {
        check_settings(&settings)?;
        let tols = Tols::new(&settings, dim)?;
        let z = || vec![0.0; dim];
        Ok(Dopri5 {
            n: dim,
            tols,
            beta: 0.04,
            initialized: false,
            t: 0.0,
            t_prev: 0.0,
            h_abs: 0.0,
            facold: 1e-4,
            last_rejected: false,
            attempts: 0,
            stats: Stats::default(),
            y: z(),
            y_new: z(),
            ytmp: z(),
            k: [z(), z(), z(), z(), z(), z(), z()],
            cont: vec![0.0; 5 * dim],
            h_dense: 0.0,
            stiffness: Detector::new(settings.stiff_detection, STABILITY_BOUNDARY),
            settings,
        })
    }

    /// Sets the PI parameter $\beta$ (default 0.04; 0 gives the classical I controller).
    pub fn with_beta(mut self, beta: f64) -> Self {
        self.beta = beta.clamp(0.0, 0.2);
        self
    }

    fn start<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        check_state(t0, y0, self.n)?;
        self.y.copy_from_slice(y0);
        self.t = t0;
        self.t_prev = t0;
        eval(sys, t0, &self.y, &mut self.k[0], &mut self.stats.rhs_evals)
            .map_err(|e| e.into_error(t0, y0))?;
        // Constant dense output until the first step.
        self.cont.fill(0.0);
        self.cont[..self.n].copy_from_slice(y0);
        self.h_dense = 0.0;
        self.last_rejected = false;
        self.initialized = true;
        Ok(())
    }
}

impl Stepper for Dopri5 {
    fn dim(&self) -> usize {
        self.n
    }

    fn name(&self) -> &'static str {
        "DOPRI5"
    }

    fn init<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        self.stats = Stats::default();
        self.attempts = 0;
        self.h_abs = 0.0;
        self.facold = 1e-4;
        self.stiffness.clear();
        self.start(sys, t0, y0)
    }

    fn reset<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        self.facold = 1e-4;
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
        let n = self.n;
        let dir = (t_bound - self.t).signum();
        let h_max = self.settings.max_step.min((t_bound - self.t).abs());
        if self.h_abs == 0.0 {
            self.h_abs = match self.settings.initial_step {
                Some(h) => h.min(h_max),
                None => {
                    let [k1, k2, k3, ..] = &mut self.k;
                    hinit(
                        sys,
                        self.t,
                        &self.y,
                        k1,
                        dir,
                        5.0,
                        h_max,
                        &self.tols,
                        k2,
                        k3,
                        &mut self.stats.rhs_evals,
                    )
                    .map_err(|e| e.into_error(self.t, &self.y))?
                }
            };
        }
        let safe = self.settings.safety;
        let expo1 = 0.2 - self.beta * 0.75;
        let (facc1, facc2) = (1.0 / 0.2, 1.0 / 10.0);
        let mut nonfinite: Option<(usize, f64)> = None;
        loop {
            if self.attempts >= self.settings.max_steps {
                return Err(IntegrateError::TooManySteps {
                    max_steps: self.settings.max_steps,
                    t: self.t,
                    y: self.y.clone(),
                });
            }
            let h_abs = self.h_abs.min(self.settings.max_step);
            if h_abs < h_min(self.t) {
                return Err(match nonfinite {
                    Some((component, t_eval)) => IntegrateError::NonFinite {
                        kind: super::NonFiniteKind::Derivative,
                        component,
                        t_eval,
                        t: self.t,
                        y: self.y.clone(),
                    },
                    None => IntegrateError::StepSizeUnderflow {
                        t: self.t,
                        h: h_abs,
                        y: self.y.clone(),
                    },
                });
            }
            let (h, last) = clamp_step(self.t, h_abs, dir, t_bound);
            self.attempts += 1;
            match self.stages(sys, h) {
                Ok(()) => {}
                Err(EvalFail::NonFinite { component, t_eval }) => {
                    nonfinite = Some((component, t_eval));
                    self.h_abs = 0.1 * h.abs();
                    self.last_rejected = true;
                    self.stats.rejected += 1;
                    continue;
                }
                Err(e) => return Err(e.into_error(self.t, &self.y)),
            }
            // Error estimate.
            let mut err = 0.0;
            for i in 0..n {
                let k = &self.k;
                let e = h
                    * (E1 * k[0][i]
                        + E3 * k[2][i]
                        + E4 * k[3][i]
                        + E5 * k[4][i]
                        + E6 * k[5][i]
                        + E7 * k[6][i]);
                let sk = self.tols.sc(i, self.y[i], self.y_new[i]);
                err += (e / sk).powi(2);
            }
            err = (err / n.max(1) as f64).sqrt();
            if !err.is_finite() {
                self.h_abs = 0.1 * h.abs();
                self.last_rejected = true;
                self.stats.rejected += 1;
                continue;
            }
            let fac11 = err.powf(expo1);
            if err <= 1.0 {
                // ytmp still holds the argument of stage 6 (see `stages`).
                if let Some(v) = self.stiffness.accepted(
                    h,
                    &self.tols,
                    &self.y,
                    &self.y_new,
                    &self.k[6],
                    &self.ytmp,
                    &self.k[5],
                ) {
                    return Err(v.into_error(self.name(), self.t, h, &self.y));
                }
                // PI controller (Gustafsson), as in HNW's DOPRI5.
                let mut fac = fac11 / self.facold.powf(self.beta);
                fac = (fac / safe).clamp(facc2, facc1);
                let mut h_new = h.abs() / fac;
                self.facold = err.max(1e-4);
                if self.last_rejected {
                    h_new = h_new.min(h.abs());
                }
                self.last_rejected = false;
                self.stats.accepted += 1;
                // Dense output coefficients.
                for i in 0..n {
                    let k = &self.k;
                    let ydiff = self.y_new[i] - self.y[i];
                    let bspl = h * k[0][i] - ydiff;
                    self.cont[i] = self.y[i];
                    self.cont[n + i] = ydiff;
                    self.cont[2 * n + i] = bspl;
                    self.cont[3 * n + i] = ydiff - h * k[6][i] - bspl;
                    self.cont[4 * n + i] = h
                        * (D1 * k[0][i]
                            + D3 * k[2][i]
                            + D4 * k[3][i]
                            + D5 * k[4][i]
                            + D6 * k[5][i]
                            + D7 * k[6][i]);
                }
                self.h_dense = h;
                self.t_prev = self.t;
                self.t = if last { t_bound } else { self.t + h };
                std::mem::swap(&mut self.y, &mut self.y_new);
                self.k.swap(0, 6);
                self.h_abs = h_new;
                return Ok(());
            }
            let h_new = h.abs() / facc1.min(fac11 / safe);
            self.h_abs = h_new;
            self.last_rejected = true;
            self.stats.rejected += 1;
        }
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
        self.h_abs
    }

    fn dense(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        if self.h_dense == 0.0 {
            out.copy_from_slice(&self.cont[..n]);
            return;
        }
        let th = (t - self.t_prev) / self.h_dense;
        let th1 = 1.0 - th;
        let c = &self.cont;
        for i in 0..n {
            out[i] = c[i]
                + th * (c[n + i] + th1 * (c[2 * n + i] + th * (c[3 * n + i] + th1 * c[4 * n + i])));
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

impl Dopri5 {
    /// Stages 2..7 for step `h` from `(t, y)`; writes `y_new` and `k[6] = f(t+h, y_new)`.
    fn stages<S: OdeSystem>(&mut self, sys: &mut S, h: f64) -> Result<(), EvalFail<S::Error>> {
        let n = self.n;
        let t = self.t;
        let y = &self.y;
        let yt = &mut self.ytmp;
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let cnt = &mut self.stats.rhs_evals;
        for i in 0..n {
            yt[i] = y[i] + h * A21 * k1[i];
        }
        eval(sys, t + C2 * h, yt, k2, cnt)?;
        for i in 0..n {
            yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        eval(sys, t + C3 * h, yt, k3, cnt)?;
        for i in 0..n {
            yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        eval(sys, t + C4 * h, yt, k4, cnt)?;
        for i in 0..n {
            yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        eval(sys, t + C5 * h, yt, k5, cnt)?;
        for i in 0..n {
            yt[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        eval(sys, t + h, yt, k6, cnt)?;
        let yn = &mut self.y_new;
        for i in 0..n {
            yn[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        eval(sys, t + h, yn, k7, cnt)?;
        Ok(())
    }
}
