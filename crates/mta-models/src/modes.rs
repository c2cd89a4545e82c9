//! Small-oscillation modes of a model about its static equilibrium at rest.
//!
//! # Method
//!
//! 1. **Equilibrium.** With every pseudo-velocity zero, $v = 0$, the coordinates that have
//!    stiffness ($s$, named by the caller: for the assembly the front half-frame's
//!    $z$, roll and pitch, the oscillation pin and the hitch's roll and pitch) are found by a damped
//!    Gauss–Newton solve of $r(s) = \dot v(q(s), 0) = 0$: the Jacobian $\partial r/\partial s$
//!    by central differences, the step from its least-squares solution (SVD, singular values
//!    below $10^{-8}$ of the largest dropped, so a coordinate without stiffness stays put),
//!    halved until $\lVert r\rVert$ decreases. The other coordinates keep their given values
//!    (for the assembly: $x = y = \text{yaw} = 0$, the spin angles 0, ψ the driven value,
//!    the hitch yaw 0): on flat ground nothing depends on $x$, $y$, yaw or a spin angle, and
//!    the hitch yaw has no stiffness at rest (it is kept in the reduced system, where it
//!    gives an eigenvalue 0 or couples into the sower's modes).
//! 2. **Linearisation.** The first-order system of the simulation,
//!    $f(y) = (\dot q, \dot v)$ with $y = (q, v)$ ([`appell::simulation`]), is differentiated
//!    at $y^\* = (q^\*, 0)$ by central differences,
//!    $$J_{:,i} = \frac{f(y^\* + h_i e_i) - f(y^\* - h_i e_i)}{2 h_i},\qquad
//!    h_i = \epsilon\\,\max(1, |y^\*\_i|),\ \epsilon = 10^{-6},$$
//!    with the partition of the pseudo-velocities chosen once at $q^\*$ and kept. The
//!    truncation error is $O(h^2 f^{\prime\prime\prime}) \approx 10^{-12}$ and the rounding error
//!    $O(\varepsilon\_{mach} |f| / h) \approx 10^{-10}$ relative: the entries are good to
//!    about $10^{-8}$ relative (a rigid body on springs reproduces its analytic frequencies
//!    to $10^{-11}$). For the tractor a tenfold step changes the entries of the wheel-slip
//!    columns by $3\cdot10^{-6}$ (the tyre inverts its skid polynomial iteratively) and the
//!    oscillatory eigenvalues by $6\cdot10^{-9}$.
//! 3. **Reduction.** A coordinate whose column of $J$ is zero (nothing depends on it:
//!    $x$, $y$, yaw, the spin angles) or whose row is zero (it cannot move: the driven ψ)
//!    contributes an eigenvalue 0 and is removed exactly (the characteristic polynomial
//!    factors). "Zero" is below $10^{-7}$ of the largest position column. Every
//!    pseudo-velocity is kept: the wheels spin freely and the frame can surge, which is what
//!    lets the pitch mode roll the wheels instead of skidding them.
//! 4. **Eigenvalues** of the reduced real matrix $A$ by nalgebra's real Schur form
//!    ([`nalgebra::DMatrix::complex_eigenvalues`]); each pair
//!    $\lambda = -\zeta\omega_n \pm i\\,\omega_n\sqrt{1-\zeta^2}$ is a mode with natural
//!    frequency $f = |\lambda|/2\pi$ and damping ratio $\zeta = -\operatorname{Re}\lambda /
//!    |\lambda|$. Real eigenvalues (the surge and spin motions, damped by the tyres' slip and
//!    the governor) are overdamped motions, listed apart.
//! 5. **Shapes.** The eigenvector $x$ of $\lambda$ is the right singular vector of the
//!    smallest singular value of $A - \lambda I$ (complex SVD): no extra dependency, and exact
//!    to rounding for the simple eigenvalues of a damped structure (faer's general
//!    eigensolver would do the same job with one more dependency). The position amplitude of
//!    every coordinate follows, the removed ones included, from
//!    $\lambda\\, \hat q = J_{q v}\\, \hat v$ (so a wheel's entry is its spin *angle*
//!    amplitude, rate$/\lambda$); the shape is $\operatorname{Re}(\hat q_i/\hat q_k)$ with
//!    $k$ the largest component, which therefore reads 1. Units are mixed (m for
//!    translations, rad for angles).
//!
//! [`assembly_modes`] applies this to the machine-tractor assembly on flat ground at zero
//! speed, [`modes`] to any model.

use std::sync::Arc;

use appell::reduced::{choose_partition, reduced_dynamics};
use appell::{DynamicsError, Model, ModelError, Workspace};
use nalgebra::{Complex, DMatrix, DVector};

use crate::assembly::{Assembly, AssemblyConfig};
use crate::terrain::Flat;
use crate::tyre::RollingResistance;

/// Relative finite-difference step $\epsilon$ of the linearisation.
pub const STEP: f64 = 1e-6;

/// Largest change of a coordinate in one iteration of [`equilibrium`], m or rad.
pub const MAX_MOVE: f64 = 0.01;

/// Why a modal analysis failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModesError {
    /// The model could not be built.
    #[error("cannot build the model: {0}")]
    Model(#[from] ModelError),
    /// The dynamics failed at a state of the analysis.
    #[error("dynamics failed: {0}")]
    Dynamics(#[from] DynamicsError),
    /// A coordinate named for the equilibrium does not exist.
    #[error("unknown coordinate `{0}`")]
    UnknownCoordinate(String),
    /// The equilibrium solve did not converge.
    #[error("no static equilibrium found: residual {residual:e} after {iterations} iterations")]
    NoEquilibrium {
        /// Largest remaining pseudo-acceleration.
        residual: f64,
        /// Iterations done.
        iterations: usize,
    },
}

/// One oscillatory mode.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Natural frequency $|\lambda|/2\pi$, Hz.
    pub frequency_hz: f64,
    /// Damping ratio $-\operatorname{Re}\lambda/|\lambda|$.
    pub damping_ratio: f64,
    /// The eigenvalue (real part, positive imaginary part), 1/s.
    pub eigenvalue: [f64; 2],
    /// Shape by coordinate name, largest component 1 (in the model's coordinate order).
    pub shape: Vec<(String, f64)>,
}

impl Mode {
    /// The shape's entries with $|value| \ge$ `threshold`, largest first.
    pub fn dominant(&self, threshold: f64) -> Vec<(&str, f64)> {
        let mut v: Vec<(&str, f64)> = self
            .shape
            .iter()
            .filter(|(_, x)| x.abs() >= threshold)
            .map(|(n, x)| (n.as_str(), *x))
            .collect();
        v.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        v
    }
}

/// The result of a modal analysis.
#[derive(Clone, Debug)]
pub struct ModalAnalysis {
    /// Oscillatory modes, by increasing frequency.
    pub modes: Vec<Mode>,
    /// Real eigenvalues (overdamped motions), 1/s, the zeros of neutral motions left out.
    pub real_eigenvalues: Vec<f64>,
    /// The equilibrium coordinates $q^\*$.
    pub equilibrium: Vec<f64>,
    /// The model's coordinate names, in the order of `equilibrium`.
    pub coordinates: Vec<String>,
    /// Largest pseudo-acceleration left at the equilibrium.
    pub residual: f64,
    /// The coordinates kept in the reduced system (with every pseudo-velocity).
    pub kept: Vec<String>,
    /// The reduced system matrix $A$ (kept coordinates, then pseudo-velocities).
    pub matrix: DMatrix<f64>,
}

/// The first-order system $f(y) = (\dot q, \dot v)$ at $t = 0$.
fn rhs(model: &Model, ws: &mut Workspace, y: &[f64], out: &mut [f64]) -> Result<(), DynamicsError> {
    let nq = model.nq();
    let (q, v) = y.split_at(nq);
    let vdot = reduced_dynamics(model, ws, 0.0, q, v, None)?;
    out[nq..].copy_from_slice(vdot.as_slice());
    let u = ws.u_full().clone();
    model.q_dot(q, u.as_slice(), &mut out[..nq])?;
    Ok(())
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// The static equilibrium at $v = 0$ over the coordinates `free` (names), starting from `q0`;
/// returns $q^\*$ and the largest pseudo-acceleration left (see the module documentation).
pub fn equilibrium(
    model: &Model,
    q0: &[f64],
    free: &[&str],
) -> Result<(Vec<f64>, f64), ModesError> {
    let idx: Vec<usize> = free
        .iter()
        .map(|n| {
            model
                .q_index(n)
                .ok_or_else(|| ModesError::UnknownCoordinate(n.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let mut ws = Workspace::new(model);
    choose_partition(model, &mut ws, 0.0, q0)?;
    let nv = model.nv();
    let v0 = vec![0.0; nv];
    let mut q = q0.to_vec();
    let res = |ws: &mut Workspace, q: &[f64]| -> Result<DVector<f64>, DynamicsError> {
        Ok(reduced_dynamics(model, ws, 0.0, q, &v0, None)?.clone())
    };
    let mut r = res(&mut ws, &q)?;
    let tol = 1e-10;
    let max_iter = 100;
    for iter in 0..max_iter {
        let norm = r.norm();
        if max_abs(r.as_slice()) <= tol {
            return Ok((q, max_abs(r.as_slice())));
        }
        let mut jac = DMatrix::zeros(nv, idx.len());
        for (c, &i) in idx.iter().enumerate() {
            let h = STEP * q[i].abs().max(1.0);
            let mut qp = q.clone();
            qp[i] += h;
            let rp = res(&mut ws, &qp)?;
            qp[i] -= 2.0 * h;
            let rm = res(&mut ws, &qp)?;
            jac.set_column(c, &((rp - rm) / (2.0 * h)));
        }
        let svd = jac.svd(true, true);
        let smax = svd.singular_values.max();
        let step = svd
            .solve(&(-&r), 1e-8 * smax.max(f64::MIN_POSITIVE))
            .expect("U and V computed");
        // Trust region: at most MAX_MOVE (m or rad) per coordinate and iteration. A full
        // Gauss-Newton step from far off (stiff tyres pressed in) can jump into the air, where
        // the residual is g whatever the coordinates and the solve is stuck.
        let largest = step.amax();
        let mut alpha = if largest > MAX_MOVE {
            MAX_MOVE / largest
        } else {
            1.0
        };
        let mut accepted = false;
        for _ in 0..30 {
            let mut qt = q.clone();
            for (c, &i) in idx.iter().enumerate() {
                qt[i] += alpha * step[c];
            }
            if let Ok(rt) = res(&mut ws, &qt)
                && rt.norm() < norm
            {
                q = qt;
                r = rt;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            let residual = max_abs(r.as_slice());
            if residual <= 1e-8 {
                return Ok((q, residual));
            }
            return Err(ModesError::NoEquilibrium {
                residual,
                iterations: iter + 1,
            });
        }
    }
    let residual = max_abs(r.as_slice());
    if residual <= 1e-8 {
        Ok((q, residual))
    } else {
        Err(ModesError::NoEquilibrium {
            residual,
            iterations: max_iter,
        })
    }
}

/// The Jacobian $\partial f/\partial y$ of the first-order system at $(q, v = 0)$, by central
/// differences with the step [`STEP`] scaled by $\max(1, |y_i|)$.
pub fn jacobian(model: &Model, q: &[f64]) -> Result<DMatrix<f64>, ModesError> {
    jacobian_with_step(model, q, STEP)
}

/// [`jacobian`] with the relative step `step` instead of [`STEP`] (to check the
/// differences' accuracy).
pub fn jacobian_with_step(model: &Model, q: &[f64], step: f64) -> Result<DMatrix<f64>, ModesError> {
    let (nq, nv) = (model.nq(), model.nv());
    let n = nq + nv;
    let mut ws = Workspace::new(model);
    choose_partition(model, &mut ws, 0.0, q)?;
    let mut y = q.to_vec();
    y.resize(n, 0.0);
    let mut jac = DMatrix::zeros(n, n);
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let h = step * y[i].abs().max(1.0);
        let y0 = y[i];
        y[i] = y0 + h;
        rhs(model, &mut ws, &y, &mut fp)?;
        y[i] = y0 - h;
        rhs(model, &mut ws, &y, &mut fm)?;
        y[i] = y0;
        for r in 0..n {
            jac[(r, i)] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    Ok(jac)
}

/// Modes of `model` about its equilibrium near `q0`, the coordinates `stiff` solved for
/// (module documentation).
pub fn modes(model: &Model, q0: &[f64], stiff: &[&str]) -> Result<ModalAnalysis, ModesError> {
    let (q, residual) = equilibrium(model, q0, stiff)?;
    let nq = model.nq();
    let nv = model.nv();
    let jac = jacobian(model, &q)?;
    // Neutral coordinates: zero column or zero row.
    let col_norm = |i: usize| max_abs(jac.column(i).as_slice());
    let row_norm = |i: usize| (0..nq + nv).fold(0.0f64, |m, c| m.max(jac[(i, c)].abs()));
    let scale = (0..nq).map(col_norm).fold(0.0f64, f64::max);
    let row_scale = (0..nq).map(row_norm).fold(0.0f64, f64::max);
    let moves = |i: usize| row_norm(i) > 1e-10 * row_scale;
    let kept_q: Vec<usize> = (0..nq)
        .filter(|&i| col_norm(i) > 1e-7 * scale && moves(i))
        .collect();
    let keep: Vec<usize> = kept_q.iter().copied().chain(nq..nq + nv).collect();
    let n = keep.len();
    let a = DMatrix::from_fn(n, n, |r, c| jac[(keep[r], keep[c])]);
    let eig = a.complex_eigenvalues();
    let lam_scale = eig.iter().fold(0.0f64, |m, l| m.max(l.norm()));
    let mut modes_out = Vec::new();
    let mut real = Vec::new();
    let ac = a.map(|x| Complex::new(x, 0.0));
    let names = model.q_names();
    for l in eig.iter() {
        let mag = l.norm();
        if mag <= 1e-9 * lam_scale.max(1.0) {
            continue;
        }
        if l.im.abs() <= 1e-9 * mag {
            real.push(l.re);
            continue;
        }
        if l.im < 0.0 {
            continue;
        }
        let mut shifted = ac.clone();
        for k in 0..n {
            shifted[(k, k)] -= l;
        }
        let svd = shifted.svd(false, true);
        let vt = svd.v_t.expect("V computed");
        let kmin = svd.singular_values.imin();
        let x: Vec<Complex<f64>> = (0..n).map(|c| vt[(kmin, c)].conj()).collect();
        // Position amplitudes of every coordinate: lambda q = J_qv v.
        let mut p: Vec<Complex<f64>> = (0..nq)
            .map(|i| {
                let mut s = Complex::new(0.0, 0.0);
                for j in 0..nv {
                    s += x[kept_q.len() + j] * jac[(i, nq + j)];
                }
                s / l
            })
            .collect();
        for (k, &i) in kept_q.iter().enumerate() {
            p[i] = x[k];
        }
        let big = (0..nq)
            .max_by(|&a, &b| p[a].norm().total_cmp(&p[b].norm()))
            .expect("coordinates");
        let pivot = p[big];
        let shape = (0..nq)
            .filter(|&i| moves(i))
            .map(|i| (names[i].clone(), clean((p[i] / pivot).re)))
            .collect();
        modes_out.push(Mode {
            frequency_hz: mag / (2.0 * std::f64::consts::PI),
            damping_ratio: -l.re / mag,
            eigenvalue: [l.re, l.im],
            shape,
        });
    }
    modes_out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    real.sort_by(f64::total_cmp);
    Ok(ModalAnalysis {
        modes: modes_out,
        real_eigenvalues: real,
        equilibrium: q,
        coordinates: names.to_vec(),
        residual,
        kept: kept_q.iter().map(|&i| names[i].clone()).collect(),
        matrix: a,
    })
}

/// Rounds components below $10^{-12}$ to zero (readable shapes).
fn clean(x: f64) -> f64 {
    if x.abs() < 1e-12 { 0.0 } else { x }
}

/// The readable name of an assembly coordinate in a mode shape: `bounce` (front half-frame
/// $z$), `surge`, `sway`, `roll`, `pitch`, `yaw` (the front half-frame), `oscillation_roll`
/// (the rear half's roll relative to the front), `sower_roll`, `sower_pitch`, `sower_yaw`
/// (the hitch angles), and `spin_fl` … `spin_sr` (spin angle amplitudes) as they are.
pub fn coordinate_label(name: &str) -> String {
    match name {
        "front.x" => "surge",
        "front.y" => "sway",
        "front.z" => "bounce",
        "front.roll" => "roll",
        "front.pitch" => "pitch",
        "front.yaw" => "yaw",
        "oscillation" => "oscillation_roll",
        "hitch.roll" => "sower_roll",
        "hitch.pitch" => "sower_pitch",
        "hitch.yaw" => "sower_yaw",
        other => other,
    }
    .to_string()
}

/// The constant rolling resistance as the smooth form it is evaluated in: eq. (2) with the
/// direction $\tanh(v/v_\epsilon)$, $v_\epsilon$ the tyre's slip-regularisation speed
/// ([`crate::tyre::RollingResistance::force`]), is eq. (3) with $\mu_0 = \mu$,
/// $v_{max} = v_\epsilon$; the other forms are kept.
pub fn smooth_rolling(r: RollingResistance, slip_speed: f64) -> RollingResistance {
    match r {
        RollingResistance::Constant { mu } => RollingResistance::Smooth {
            mu0: mu,
            v_max: slip_speed,
        },
        other => other,
    }
}

/// Modes of the assembly `config` standing on flat ground at zero speed (the governor's
/// target 0), shapes by [`coordinate_label`]. A constant (Coulomb-like) rolling resistance
/// is linearised as [`smooth_rolling`], the only force law of the model without a derivative
/// at rest; the returned flag says whether that happened.
pub fn assembly_modes(config: &AssemblyConfig) -> Result<(ModalAnalysis, bool), ModesError> {
    let mut config = config.clone();
    config.speed = 0.0;
    let t = &mut config.tractor.tyre;
    let mut regularised = matches!(t.rolling, RollingResistance::Constant { .. });
    t.rolling = smooth_rolling(t.rolling, t.slip_speed);
    if let Some(s) = &mut config.sower {
        regularised |= matches!(s.tyre.rolling, RollingResistance::Constant { .. });
        s.tyre.rolling = smooth_rolling(s.tyre.rolling, s.tyre.slip_speed);
    }
    let flat = Flat::new(0.0);
    let assembly = Assembly::build(&config, Arc::new(flat))?;
    let state = assembly.design_state(&flat)?;
    let mut analysis = modes(&assembly.model, &state.q, &assembly.stiff_coordinates())?;
    for m in &mut analysis.modes {
        for (n, _) in &mut m.shape {
            *n = coordinate_label(n);
        }
    }
    Ok((analysis, regularised))
}
