//! Radau IIA of order 5 (three stages) for stiff problems.
#![allow(clippy::needless_range_loop)]

use super::common::{
    EvalFail, Tols, UROUND, check_bound, check_settings, check_state, clamp_step, eval, h_min,
};
use super::lu::{lu_complex, lu_real, solve_complex, solve_real};
use super::{IntegrateError, NonFiniteKind, OdeSystem, Settings, Stats, Stepper};
use std::convert::Infallible;

/// Maximum number of Newton iterations per step.
const NIT: usize = 7;
/// Jacobian is reused when the Newton contraction was below this.
const THET: f64 = 0.001;
/// Bounds of $h/h_\text{new}$.
const QMIN: f64 = 0.125;
const QMAX: f64 = 5.0;

/// Method constants derived from the Butcher matrix $A$ of Radau IIA.
#[derive(Debug, Clone)]
pub(crate) struct RadauCoef {
    pub c: [f64; 3],
    pub t: [[f64; 3]; 3],
    pub ti: [[f64; 3]; 3],
    /// Real eigenvalue $\gamma$ of $A^{-1}$.
    pub gamma: f64,
    /// Complex pair $\alpha \pm i\beta$ of $A^{-1}$.
    pub alpha: f64,
    pub beta: f64,
    /// Error-estimate weights $\gamma e_i$.
    pub dd: [f64; 3],
    /// $A^{-1}$, kept for checking the transformation.
    #[cfg_attr(not(test), allow(dead_code))]
    pub ainv: [[f64; 3]; 3],
}

fn inv3(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c =
        |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let cof = [
        [c(1, 2, 1, 2), -c(1, 2, 0, 2), c(1, 2, 0, 1)],
        [-c(0, 2, 1, 2), c(0, 2, 0, 2), -c(0, 2, 0, 1)],
        [c(0, 1, 1, 2), -c(0, 1, 0, 2), c(0, 1, 0, 1)],
    ];
    let det = m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2];
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = cof[j][i] / det;
        }
    }
    r
}

type Cx = (f64, f64);
fn cmul(a: Cx, b: Cx) -> Cx {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}
fn csub(a: Cx, b: Cx) -> Cx {
    (a.0 - b.0, a.1 - b.1)
}

impl RadauCoef {
    pub fn new() -> Self {
        let s6 = 6f64.sqrt();
        let a = [
            [
                (88.0 - 7.0 * s6) / 360.0,
                (296.0 - 169.0 * s6) / 1800.0,
                (-2.0 + 3.0 * s6) / 225.0,
            ],
            [
                (296.0 + 169.0 * s6) / 1800.0,
                (88.0 + 7.0 * s6) / 360.0,
                (-2.0 - 3.0 * s6) / 225.0,
            ],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ];
        let ainv = inv3(&a);
        let (c81, c9) = (81f64.cbrt(), 9f64.cbrt());
        let gamma = 30.0 / (6.0 + c81 - c9);
        let ap = (12.0 - c81 + c9) / 60.0;
        let bp = (c81 + c9) * 3f64.sqrt() / 60.0;
        let cno = ap * ap + bp * bp;
        let (alpha, beta) = (ap / cno, bp / cno);
        // Real eigenvector: null vector of A^{-1} - gamma I (cross product of two rows).
        let r = |i: usize, j: usize| ainv[i][j] - if i == j { gamma } else { 0.0 };
        let e = [
            r(0, 1) * r(1, 2) - r(0, 2) * r(1, 1),
            r(0, 2) * r(1, 0) - r(0, 0) * r(1, 2),
            r(0, 0) * r(1, 1) - r(0, 1) * r(1, 0),
        ];
        // Complex eigenvector for alpha + i beta.
        let rc = |i: usize, j: usize| -> Cx {
            if i == j {
                (ainv[i][j] - alpha, -beta)
            } else {
                (ainv[i][j], 0.0)
            }
        };
        let v = [
            csub(cmul(rc(0, 1), rc(1, 2)), cmul(rc(0, 2), rc(1, 1))),
            csub(cmul(rc(0, 2), rc(1, 0)), cmul(rc(0, 0), rc(1, 2))),
            csub(cmul(rc(0, 0), rc(1, 1)), cmul(rc(0, 1), rc(1, 0))),
        ];
        // T = [e, Re v, -Im v] gives T^{-1} A^{-1} T = [[g,0,0],[0,a,-b],[0,b,a]].
        let mut t = [[0.0; 3]; 3];
        for i in 0..3 {
            t[i] = [e[i], v[i].0, -v[i].1];
        }
        let ti = inv3(&t);
        RadauCoef {
            c: [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0],
            t,
            ti,
            gamma,
            alpha,
            beta,
            dd: [
                -(13.0 + 7.0 * s6) / 3.0,
                (-13.0 + 7.0 * s6) / 3.0,
                -1.0 / 3.0,
            ],
            ainv,
        }
    }
}

/// Radau IIA of order 5 ("RADAU5") for stiff systems.
///
/// The three-stage collocation method with nodes $c = (\tfrac{4-\sqrt6}{10},
/// \tfrac{4+\sqrt6}{10}, 1)$ solves for the stage increments $Z$
/// $$(A^{-1}\otimes I)\\,Z = h\\,F(Z),\qquad F(Z)_i = f(t + c_i h,\ y + Z_i),$$
/// by a simplified Newton iteration. The transformation $T^{-1}A^{-1}T =
/// \mathrm{diag}(\gamma, \begin{smallmatrix}\alpha & -\beta\cr \beta & \alpha\end{smallmatrix})$
/// splits each iteration into one real system with $\gamma/h\\,I - J$ and one complex
/// system with $(\alpha + i\beta)/h\\,I - J$ (HNW II, section IV.8). The Jacobian $J$
/// is approximated by forward differences and reused while the iteration contracts
/// fast; the factorizations are reused while $h$ does not change.
///
/// The local error is estimated by
/// $\mathrm{err} = (\gamma/h\\,I - J)^{-1}\big(f(t, y) + \sum_i \tfrac{\gamma e_i}{h} Z_i\big)$
/// and the step size follows the predictive controller of Gustafsson. Dense output
/// is the collocation polynomial (order 3 uniformly, 5 at the step end).
///
/// Tolerances are transformed internally as in Hairer's code:
/// $\mathrm{rtol}^\prime = 0.1\\,\mathrm{rtol}^{2/3}$, $\mathrm{atol}^\prime = \mathrm{rtol}^\prime\\,
/// \mathrm{atol}/\mathrm{rtol}$.
#[derive(Debug, Clone)]
pub struct Radau5 {
    n: usize,
    k: RadauCoef,
    tols: Tols,
    settings: Settings,
    fnewt: f64,
    initialized: bool,
    t: f64,
    t_prev: f64,
    h_abs: f64,
    h_lu: f64,
    lu_valid: bool,
    jac_valid: bool,
    jac_fresh: bool,
    first: bool,
    last_rejected: bool,
    faccon: f64,
    theta: f64,
    h_acc: f64,
    err_acc: f64,
    attempts: usize,
    stats: Stats,
    y: Vec<f64>,
    f0: Vec<f64>,
    jac: Vec<f64>,
    e1: Vec<f64>,
    e2r: Vec<f64>,
    e2i: Vec<f64>,
    piv1: Vec<usize>,
    piv2: Vec<usize>,
    z: [Vec<f64>; 3],
    w: [Vec<f64>; 3],
    fz: [Vec<f64>; 3],
    dw: [Vec<f64>; 3],
    scal: Vec<f64>,
    ytmp: Vec<f64>,
    ftmp: Vec<f64>,
    /// y_new, d1, d2, d3 of the collocation polynomial.
    cont: Vec<f64>,
    h_dense: f64,
}

impl Radau5 {
    /// Builds a stepper for systems of dimension `dim`, allocating every buffer
    /// (including the $n\times n$ Jacobian and three factorization matrices).
    pub fn new(dim: usize, settings: Settings) -> Result<Self, IntegrateError<Infallible>> {
        check_settings(&settings)?;
        let mut tols = Tols::new(&settings, dim)?;
        for i in 0..dim {
            let (r, a) = (tols.rtol[i], tols.atol[i]);
            if r > 0.0 {
                let r2 = 0.1 * r.powf(2.0 / 3.0);
                tols.rtol[i] = r2;
                tols.atol[i] = r2 * (a / r);
            }
        }
        let rmin = tols
            .rtol
            .iter()
            .copied()
            .filter(|r| *r > 0.0)
            .fold(1.0, f64::min);
        let fnewt = (10.0 * UROUND / rmin).max(0.03f64.min(rmin.sqrt()));
        let z = || vec![0.0; dim];
        Ok(Radau5 {
            n: dim,
            k: RadauCoef::new(),
            tols,
            settings,
            fnewt,
            initialized: false,
            t: 0.0,
            t_prev: 0.0,
            h_abs: 0.0,
            h_lu: 0.0,
            lu_valid: false,
            jac_valid: false,
            jac_fresh: false,
            first: true,
            last_rejected: false,
            faccon: 1.0,
            theta: THET,
            h_acc: 0.0,
            err_acc: 1e-2,
            attempts: 0,
            stats: Stats::default(),
            y: z(),
            f0: z(),
            jac: vec![0.0; dim * dim],
            e1: vec![0.0; dim * dim],
            e2r: vec![0.0; dim * dim],
            e2i: vec![0.0; dim * dim],
            piv1: vec![0; dim],
            piv2: vec![0; dim],
            z: [z(), z(), z()],
            w: [z(), z(), z()],
            fz: [z(), z(), z()],
            dw: [z(), z(), z()],
            scal: z(),
            ytmp: z(),
            ftmp: z(),
            cont: vec![0.0; 4 * dim],
            h_dense: 0.0,
        })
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
        eval(sys, t0, &self.y, &mut self.f0, &mut self.stats.rhs_evals)
            .map_err(|e| e.into_error(t0, y0))?;
        self.cont.fill(0.0);
        self.cont[..self.n].copy_from_slice(y0);
        self.h_dense = 0.0;
        self.first = true;
        self.last_rejected = false;
        self.jac_valid = false;
        self.lu_valid = false;
        self.faccon = 1.0;
        self.theta = THET;
        self.initialized = true;
        Ok(())
    }

    fn jacobian<S: OdeSystem>(&mut self, sys: &mut S) -> Result<(), EvalFail<S::Error>> {
        let n = self.n;
        self.ytmp.copy_from_slice(&self.y);
        for j in 0..n {
            let yj = self.y[j];
            let delt = (UROUND * yj.abs().max(1e-5)).sqrt();
            self.ytmp[j] = yj + delt;
            let r = eval(
                sys,
                self.t,
                &self.ytmp,
                &mut self.ftmp,
                &mut self.stats.rhs_evals,
            );
            self.ytmp[j] = yj;
            r?;
            for i in 0..n {
                self.jac[i * n + j] = (self.ftmp[i] - self.f0[i]) / delt;
            }
        }
        self.stats.jacobians += 1;
        Ok(())
    }

    fn decompose(&mut self, h: f64) -> bool {
        let n = self.n;
        let fac1 = self.k.gamma / h;
        let (ar, ai) = (self.k.alpha / h, self.k.beta / h);
        for i in 0..n {
            for j in 0..n {
                let v = -self.jac[i * n + j];
                self.e1[i * n + j] = v;
                self.e2r[i * n + j] = v;
                self.e2i[i * n + j] = 0.0;
            }
            self.e1[i * n + i] += fac1;
            self.e2r[i * n + i] += ar;
            self.e2i[i * n + i] += ai;
        }
        self.stats.decompositions += 1;
        lu_real(&mut self.e1, &mut self.piv1, n).is_ok()
            && lu_complex(&mut self.e2r, &mut self.e2i, &mut self.piv2, n).is_ok()
    }

    /// `z = T w`.
    fn z_from_w(&mut self) {
        let t = &self.k.t;
        for i in 0..self.n {
            let (a, b, c) = (self.w[0][i], self.w[1][i], self.w[2][i]);
            for r in 0..3 {
                self.z[r][i] = t[r][0] * a + t[r][1] * b + t[r][2] * c;
            }
        }
    }

    /// Newton iteration for step `h`. Returns `Ok(Some(iterations))` on convergence,
    /// `Ok(None)` on failure (with `h_abs` already reduced).
    fn newton<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        h: f64,
    ) -> Result<Option<usize>, EvalFail<S::Error>> {
        let n = self.n;
        let nf = (3 * n).max(1) as f64;
        // Starting values.
        if self.first || self.h_dense == 0.0 {
            for r in 0..3 {
                self.w[r].fill(0.0);
            }
        } else {
            let c3q = h / self.h_dense;
            let (c1m1, c2m1) = (self.k.c[0] - 1.0, self.k.c[1] - 1.0);
            for r in 0..3 {
                let s = self.k.c[r] * c3q;
                for i in 0..n {
                    let d1 = self.cont[n + i];
                    let d2 = self.cont[2 * n + i];
                    let d3 = self.cont[3 * n + i];
                    self.z[r][i] = s * (d1 + (s - c2m1) * (d2 + (s - c1m1) * d3));
                }
            }
            let ti = &self.k.ti;
            for i in 0..n {
                let (a, b, c) = (self.z[0][i], self.z[1][i], self.z[2][i]);
                for r in 0..3 {
                    self.w[r][i] = ti[r][0] * a + ti[r][1] * b + ti[r][2] * c;
                }
            }
        }
        for i in 0..n {
            self.scal[i] = self.tols.sc(i, self.y[i], self.y[i]);
        }
        self.faccon = self.faccon.max(UROUND).powf(0.8);
        self.theta = THET;
        let (g, al, be) = (self.k.gamma / h, self.k.alpha / h, self.k.beta / h);
        let mut dynold = 0.0;
        let mut thqold = 0.0;
        for newt in 0..NIT {
            self.z_from_w();
            for r in 0..3 {
                for i in 0..n {
                    self.ytmp[i] = self.y[i] + self.z[r][i];
                }
                match eval(
                    sys,
                    self.t + self.k.c[r] * h,
                    &self.ytmp,
                    &mut self.fz[r],
                    &mut self.stats.rhs_evals,
                ) {
                    Ok(()) => {}
                    Err(EvalFail::NonFinite { .. }) => {
                        self.h_abs = 0.5 * h.abs();
                        return Ok(None);
                    }
                    Err(e) => return Err(e),
                }
            }
            let ti = &self.k.ti;
            for i in 0..n {
                let (f1, f2, f3) = (self.fz[0][i], self.fz[1][i], self.fz[2][i]);
                let (w1, w2, w3) = (self.w[0][i], self.w[1][i], self.w[2][i]);
                self.dw[0][i] = ti[0][0] * f1 + ti[0][1] * f2 + ti[0][2] * f3 - g * w1;
                self.dw[1][i] = ti[1][0] * f1 + ti[1][1] * f2 + ti[1][2] * f3 - (al * w2 - be * w3);
                self.dw[2][i] = ti[2][0] * f1 + ti[2][1] * f2 + ti[2][2] * f3 - (be * w2 + al * w3);
            }
            {
                let [d0, d1, d2] = &mut self.dw;
                solve_real(&self.e1, &self.piv1, n, d0);
                solve_complex(&self.e2r, &self.e2i, &self.piv2, n, d1, d2);
            }
            let mut dyno = 0.0;
            for r in 0..3 {
                for i in 0..n {
                    dyno += (self.dw[r][i] / self.scal[i]).powi(2);
                }
            }
            dyno = (dyno / nf).sqrt();
            if !dyno.is_finite() {
                self.h_abs = 0.5 * h.abs();
                return Ok(None);
            }
            if newt >= 1 {
                let thq = dyno / dynold;
                self.theta = if newt == 1 {
                    thq
                } else {
                    (thq * thqold).sqrt()
                };
                thqold = thq;
                if self.theta < 0.99 {
                    self.faccon = self.theta / (1.0 - self.theta);
                    let left = (NIT - 1 - newt) as i32;
                    let dyth = self.faccon * dyno * self.theta.powi(left) / self.fnewt;
                    if dyth >= 1.0 {
                        let qnewt = dyth.clamp(1e-4, 20.0);
                        let hhfac = 0.8 * qnewt.powf(-1.0 / (4.0 + left as f64));
                        self.h_abs = h.abs() * hhfac;
                        return Ok(None);
                    }
                } else {
                    self.h_abs = 0.5 * h.abs();
                    return Ok(None);
                }
            }
            dynold = dyno.max(UROUND);
            for r in 0..3 {
                for i in 0..n {
                    self.w[r][i] += self.dw[r][i];
                }
            }
            if self.faccon * dyno <= self.fnewt {
                self.z_from_w();
                return Ok(Some(newt + 1));
            }
        }
        self.h_abs = 0.5 * h.abs();
        Ok(None)
    }

    /// Error estimate of HNW II (8.19)-(8.20) for the converged stages.
    fn error_estimate<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        h: f64,
    ) -> Result<f64, EvalFail<S::Error>> {
        let n = self.n;
        let dd = self.k.dd;
        let nf = n.max(1) as f64;
        // ytmp holds sum dd_i/h z_i (kept for the optional second pass).
        for i in 0..n {
            self.ytmp[i] = (dd[0] * self.z[0][i] + dd[1] * self.z[1][i] + dd[2] * self.z[2][i]) / h;
            self.ftmp[i] = self.f0[i] + self.ytmp[i];
        }
        solve_real(&self.e1, &self.piv1, n, &mut self.ftmp);
        let norm = |v: &[f64], s: &Self| -> f64 {
            let mut e = 0.0;
            for i in 0..n {
                let sc = s.tols.sc(i, s.y[i], s.y[i] + s.z[2][i]);
                e += (v[i] / sc).powi(2);
            }
            (e / nf).sqrt()
        };
        let mut err = norm(&self.ftmp, self);
        if err >= 1.0 && (self.first || self.last_rejected) {
            // Second pass: filter the estimate through one more evaluation.
            for i in 0..n {
                self.ftmp[i] += self.y[i];
            }
            // ftmp = y + err_vec; evaluate f there into dw[0].
            let r = eval(
                sys,
                self.t,
                &self.ftmp,
                &mut self.dw[0],
                &mut self.stats.rhs_evals,
            );
            match r {
                Ok(()) => {
                    for i in 0..n {
                        self.ftmp[i] = self.dw[0][i] + self.ytmp[i];
                    }
                    solve_real(&self.e1, &self.piv1, n, &mut self.ftmp);
                    err = norm(&self.ftmp, self);
                }
                Err(EvalFail::NonFinite { .. }) => err = f64::INFINITY,
                Err(e) => return Err(e),
            }
        }
        Ok(err.max(1e-10))
    }
}

impl Stepper for Radau5 {
    fn dim(&self) -> usize {
        self.n
    }

    fn name(&self) -> &'static str {
        "RADAU5"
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
        let n = self.n;
        let dir = (t_bound - self.t).signum();
        if self.h_abs == 0.0 {
            self.h_abs = self
                .settings
                .initial_step
                .unwrap_or(1e-6)
                .min(self.settings.max_step);
        }
        let safe = self.settings.safety;
        let cfac = safe * (1.0 + 2.0 * NIT as f64);
        let fail = |s: &Self, e: EvalFail<S::Error>| e.into_error(s.t, &s.y);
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
                return Err(IntegrateError::StepSizeUnderflow {
                    t: self.t,
                    h: h_abs,
                    y: self.y.clone(),
                });
            }
            let (h, last) = clamp_step(self.t, h_abs, dir, t_bound);
            if !self.jac_valid {
                if let Err(e) = self.jacobian(sys) {
                    return Err(match e {
                        EvalFail::NonFinite { component, t_eval } => IntegrateError::NonFinite {
                            kind: NonFiniteKind::Derivative,
                            component,
                            t_eval,
                            t: self.t,
                            y: self.y.clone(),
                        },
                        e => fail(self, e),
                    });
                }
                self.jac_valid = true;
                self.jac_fresh = true;
                self.lu_valid = false;
            }
            self.attempts += 1;
            if !self.lu_valid || h != self.h_lu {
                if !self.decompose(h) {
                    self.lu_valid = false;
                    self.h_abs = 0.5 * h.abs();
                    self.stats.rejected += 1;
                    continue;
                }
                self.lu_valid = true;
                self.h_lu = h;
            }
            let iters = match self.newton(sys, h) {
                Ok(Some(k)) => k,
                Ok(None) => {
                    self.stats.rejected += 1;
                    self.last_rejected = true;
                    if !self.jac_fresh {
                        self.jac_valid = false;
                    }
                    continue;
                }
                Err(e) => return Err(fail(self, e)),
            };
            let err = match self.error_estimate(sys, h) {
                Ok(e) => e,
                Err(e) => return Err(fail(self, e)),
            };
            let fac = safe.min(cfac / (iters as f64 + 2.0 * NIT as f64));
            let mut quot = (err.powf(0.25) / fac).clamp(QMIN, QMAX);
            let mut h_new = h.abs() / quot;
            if err < 1.0 {
                if !self.first {
                    let facgus =
                        (self.h_acc / h.abs()) * (err * err / self.err_acc).powf(0.25) / safe;
                    let facgus = facgus.clamp(QMIN, QMAX);
                    quot = quot.max(facgus);
                    h_new = h.abs() / quot;
                }
                self.h_acc = h.abs();
                self.err_acc = err.max(1e-2);
                // New point and collocation polynomial.
                let t_new = if last { t_bound } else { self.t + h };
                for i in 0..n {
                    self.ytmp[i] = self.y[i] + self.z[2][i];
                }
                if let Err(e) = eval(
                    sys,
                    t_new,
                    &self.ytmp,
                    &mut self.ftmp,
                    &mut self.stats.rhs_evals,
                ) {
                    return Err(fail(self, e));
                }
                let (c1, c2) = (self.k.c[0], self.k.c[1]);
                let (c1m1, c2m1, c1mc2) = (c1 - 1.0, c2 - 1.0, c1 - c2);
                for i in 0..n {
                    let (z1, z2, z3) = (self.z[0][i], self.z[1][i], self.z[2][i]);
                    let d1 = (z2 - z3) / c2m1;
                    let ak = (z1 - z2) / c1mc2;
                    let acont3 = (ak - z1 / c1) / c2;
                    let d2 = (ak - d1) / c1m1;
                    self.cont[i] = self.ytmp[i];
                    self.cont[n + i] = d1;
                    self.cont[2 * n + i] = d2;
                    self.cont[3 * n + i] = d2 - acont3;
                }
                std::mem::swap(&mut self.y, &mut self.ytmp);
                std::mem::swap(&mut self.f0, &mut self.ftmp);
                self.h_dense = h;
                self.t_prev = self.t;
                self.t = t_new;
                self.first = false;
                if self.last_rejected {
                    h_new = h_new.min(h.abs());
                }
                self.last_rejected = false;
                self.stats.accepted += 1;
                self.jac_fresh = false;
                let qt = h_new / h.abs();
                if self.theta <= THET && (1.0..=1.2).contains(&qt) {
                    // Keep h, Jacobian and factorizations.
                    self.h_abs = h.abs();
                } else {
                    self.h_abs = h_new;
                    if self.theta > THET {
                        self.jac_valid = false;
                    }
                }
                return Ok(());
            }
            // Rejected by the error test.
            self.h_abs = if self.first { 0.1 * h.abs() } else { h_new };
            self.last_rejected = true;
            self.stats.rejected += 1;
            if !self.jac_fresh {
                self.jac_valid = false;
            }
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
        let s = (t - self.t) / self.h_dense;
        let (c1m1, c2m1) = (self.k.c[0] - 1.0, self.k.c[1] - 1.0);
        let c = &self.cont;
        for i in 0..n {
            out[i] =
                c[i] + s * (c[n + i] + (s - c2m1) * (c[2 * n + i] + (s - c1m1) * c[3 * n + i]));
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

#[cfg(test)]
mod coef_tests {
    use super::RadauCoef;

    #[test]
    fn transformation_block_diagonalizes_ainv() {
        let k = RadauCoef::new();
        // T^{-1} A^{-1} T
        let mut m = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let mut s = 0.0;
                for a in 0..3 {
                    for b in 0..3 {
                        s += k.ti[i][a] * k.ainv[a][b] * k.t[b][j];
                    }
                }
                m[i][j] = s;
            }
        }
        let expect = [
            [k.gamma, 0.0, 0.0],
            [0.0, k.alpha, -k.beta],
            [0.0, k.beta, k.alpha],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (m[i][j] - expect[i][j]).abs() < 1e-12,
                    "{i} {j}: {}",
                    m[i][j]
                );
            }
        }
        assert!((k.gamma - 3.637834252744496).abs() < 1e-12);
    }
}
