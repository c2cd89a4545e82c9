//! Pseudo-velocities and the reduced (Maggi / Gibbs–Appell) equations of a constrained tree.
//!
//! The constraints of the model stack into $A(q,t)\\,u = b(q,t)$ ($m$ rows). A partition of
//! the joint velocities into $n_v = n_u - m$ independent ones $v$ (the pseudo-velocities) and
//! $m$ dependent ones $u_d$ with an invertible block $A_d$ gives
//! $$u = G v + g,\qquad G = \begin{bmatrix} I \cr -A_d^{-1} A_i \end{bmatrix},\qquad
//!   g = \begin{bmatrix} 0 \cr A_d^{-1} b \end{bmatrix},$$
//! (rows in the partition's order), $A G = 0$, $A g = b$, and from $A \dot u = \gamma$,
//! $\dot u = G \dot v + w$ with $w = [0;\ A_d^{-1}\gamma]$: no derivative of $G$ is formed.
//! Projecting the tree's equations $M \dot u + h = \tau$ on $G$ gives the reduced equations
//! $$\tilde M \dot v = \tilde F,\qquad \tilde M = G^T M G,\qquad \tilde F = G^T(\tau - h - M w),$$
//! the paper's eqs. (16)-(17) with the structural matrices $\tilde W = W G$ of (11)-(12).
//!
//! The partition is chosen by complete pivoting on $A$ ([`choose_partition`]) or named by the
//! user ([`set_partition`]); [`reduced_dynamics`] reports through
//! [`Workspace::partition_quality`] when the dependent block becomes ill-conditioned, and
//! [`switch_partition`] re-chooses it and carries the state over.

mod bodies;
mod elimination;
mod projection;

use nalgebra::{DMatrix, DVector};

pub use bodies::MassProjection;
pub(crate) use elimination::Reduced;

use crate::dynamics::{
    bias_fitted, cholesky_factor, cholesky_solve_packed, crba_fitted, inverse_dynamics_current,
    not_positive_definite,
};
use crate::error::{DynamicsError, all_finite, check_input, check_result, non_finite_result};
use crate::kinematics::{positions_fitted, velocities_fitted};
use crate::model::Model;
use crate::timing::{Clock, Phase};
use crate::workspace::Workspace;

/// Below this ratio of the current partition's smallest pivot to the best available one,
/// [`partition_needs_switch`] is true.
pub const SWITCH_RATIO: f64 = 0.2;

/// Relative pivot size below which rows count as linearly dependent.
pub const RANK_TOL: f64 = 1e-10;

/// Stacks the constraint rows $A$, $b$ on the current positions.
fn fill_constraints(model: &Model, ws: &mut Workspace, t: f64) {
    // Moved out for the constraints' shared borrow of the workspace (no allocation).
    let mut a = std::mem::replace(&mut ws.red.a, DMatrix::zeros(0, 0));
    let mut b = std::mem::replace(&mut ws.red.b, DVector::zeros(0));
    // Slice fills: nalgebra's element iterator costs a branch per entry.
    a.as_mut_slice().fill(0.0);
    let mut row = 0;
    for c in model.constraints() {
        let d = c.dim();
        c.rows(
            model,
            ws,
            t,
            a.rows_mut(row, d),
            &mut b.as_mut_slice()[row..row + d],
        );
        row += d;
    }
    ws.red.a = a;
    ws.red.b = b;
}

/// The first non-finite entry of the joint forces or the external forces, if any. The common
/// case (all finite) is one branch-free pass: `0 x` is zero for finite `x`, NaN otherwise.
fn first_non_finite(tau: &[f64], ext: &[crate::spatial::Force]) -> Option<f64> {
    let mut probe = tau.iter().fold(0.0, |s, &x| s + 0.0 * x);
    for f in ext {
        probe += 0.0 * (f.angular.sum() + f.linear.sum());
    }
    if probe == 0.0 {
        return None;
    }
    tau.iter()
        .copied()
        .chain(
            ext.iter()
                .flat_map(|f| f.angular.iter().chain(f.linear.iter()))
                .copied(),
        )
        .find(|x| !x.is_finite())
}

/// $\max_i |x_i|$ (0 when empty), four lanes at a time.
fn max_abs(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for (a, v) in acc.iter_mut().zip(c) {
            *a = a.max(v.abs());
        }
    }
    let tail = chunks
        .remainder()
        .iter()
        .fold(0.0f64, |s, v| s.max(v.abs()));
    acc.iter().fold(tail, |s, &a| s.max(a))
}

/// `x[i] += c_0 v_0[i] + c_1 v_1[i] + ...` for the `n` terms `term(t)` = $(v_t, c_t)$, added
/// in turn: eight entries of `x` at a time stay in registers while the terms stream by (one
/// pass over `x` instead of one per term, and no chain of stores and reloads through memory).
/// Terms with $c_t = 0$ are skipped ($G$ and the factors of $A_d$ are sparse), which changes
/// at most the sign of a zero.
#[inline]
fn add_combination<'a>(x: &mut [f64], n: usize, term: impl Fn(usize) -> (&'a [f64], f64)) {
    const W: usize = 8;
    let mut blocks = x.chunks_exact_mut(W);
    let mut i0 = 0;
    for blk in &mut blocks {
        let mut acc = [0.0; W];
        acc.copy_from_slice(blk);
        for t in 0..n {
            let (v, c) = term(t);
            if c == 0.0 {
                continue;
            }
            for (a, vi) in acc.iter_mut().zip(&v[i0..i0 + W]) {
                *a += vi * c;
            }
        }
        blk.copy_from_slice(&acc);
        i0 += W;
    }
    for (l, xi) in blocks.into_remainder().iter_mut().enumerate() {
        let mut s = *xi;
        for t in 0..n {
            let (v, c) = term(t);
            if c != 0.0 {
                s += v[i0 + l] * c;
            }
        }
        *xi = s;
    }
}

/// Chooses the independent velocities by complete pivoting on $A(q, t)$ (largest pivots
/// become dependent). Errors name redundant or conflicting constraints; a workspace that
/// does not fit the model gives [`DynamicsError::WorkspaceMismatch`] (as do the other
/// functions of this module that take the model).
pub fn choose_partition(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
) -> Result<(), DynamicsError> {
    ws.check_sizes(model)?;
    positions_fitted(model, ws, q)?;
    fill_constraints(model, ws, t);
    let red = &mut ws.red;
    for (j, c) in red.cols.iter_mut().enumerate() {
        *c = j;
    }
    (red.best_quality, red.pivot0) = red.pivot(model, model.nu())?;
    red.adopt_pivots()?;
    red.quality = red.factor().ok_or(DynamicsError::SingularPartition)?;
    red.chosen = true;
    Ok(())
}

/// Names the independent velocities (by [`Model::u_names`]); the others become dependent.
/// Errors when the names are unknown, their number is not $n_v$, or $A_d$ is singular at `q`.
pub fn set_partition(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    independent: &[&str],
) -> Result<(), DynamicsError> {
    ws.check_sizes(model)?;
    let mut idx = Vec::with_capacity(independent.len());
    for name in independent {
        idx.push(
            model
                .u_index(name)
                .ok_or_else(|| DynamicsError::UnknownVelocity {
                    name: name.to_string(),
                })?,
        );
    }
    idx.sort_unstable();
    idx.dedup();
    if idx.len() != model.nv() {
        return Err(DynamicsError::Dimension {
            what: "independent velocities",
            expected: model.nv(),
            got: idx.len(),
        });
    }
    positions_fitted(model, ws, q)?;
    fill_constraints(model, ws, t);
    // The named dependent velocities first: pivoting over them alone checks that they can be
    // solved for, the constant rows first.
    let red = &mut ws.red;
    let dep = (0..model.nu()).filter(|c| idx.binary_search(c).is_err());
    for (slot, c) in red.cols.iter_mut().zip(dep.chain(idx.iter().copied())) {
        *slot = c;
    }
    let m = red.m;
    (_, red.pivot0) = red
        .pivot(model, m)
        .map_err(|_| DynamicsError::SingularPartition)?;
    red.adopt_pivots()?;
    red.quality = red.factor().ok_or(DynamicsError::SingularPartition)?;
    red.best_quality = red.quality;
    red.chosen = true;
    Ok(())
}

/// The joint velocities $u = G(q,t) v + g(q,t)$ of pseudo-velocities `v` (readable as
/// [`Workspace::u_full`]); leaves $A$, $b$, $G$, $g$ and the positions current. Chooses a
/// partition first if none was chosen.
pub fn velocities_from_pseudo(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    v: &[f64],
) -> Result<(), DynamicsError> {
    ws.check_sizes(model)?;
    pseudo_to_joint(model, ws, t, q, v)
}

/// [`velocities_from_pseudo`] on a workspace known to fit the model.
fn pseudo_to_joint(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    v: &[f64],
) -> Result<(), DynamicsError> {
    check_input("v", v, model.nv())?;
    let mut clock = Clock::start();
    if ws.red.chosen {
        positions_fitted(model, ws, q)?;
        clock.lap(Phase::Positions);
        if ws.red.m > 0 {
            fill_constraints(model, ws, t);
        }
        clock.lap(Phase::ConstraintRows);
    } else {
        choose_partition(model, ws, t, q)?;
    }
    let red = &mut ws.red;
    if red.m == 0 {
        red.u.copy_from_slice(v);
        return Ok(());
    }
    red.quality = red.factor().ok_or(DynamicsError::SingularPartition)?;
    clock.lap(Phase::Factor);
    red.form_g();
    // u = g + G v by columns of G; the independent entries are v exactly.
    combine_columns(red.u.as_mut_slice(), red.gvec.as_slice(), &red.gmat, v);
    for (&col, &vj) in red.indep.iter().zip(v) {
        red.u[col] = vj;
    }
    clock.lap(Phase::PseudoVelocities);
    Ok(())
}

/// The reduced equations' right-hand side: pseudo-accelerations $\dot v = \tilde M^{-1}\tilde F$
/// at time `t`, coordinates `q`, pseudo-velocities `v` and joint forces `tau` (`None`: zero),
/// with every force element of the model applied.
///
/// The applied loads are the model's force elements and `tau` alone: the evaluation first
/// clears the workspace's external forces ([`Workspace::clear_external_forces`]), so that it
/// is a function of $(t, q, v)$ only and never of an earlier call's loads. A load for the
/// reduced equations (and so for [`simulate`](crate::simulation::simulate)) belongs in a
/// [`ForceElement`](crate::ForceElement); forces from [`Workspace::apply_force`] before the
/// call are dropped.
///
/// Pipeline: positions → $A, b$ → $G, g$ → $u = G v + g$ → $\tilde M$ (as
/// [`Workspace::mass_projection`] says: from composite inertias and the pseudo-velocity
/// Jacobians, or CRBA's $M$ projected) and its Cholesky factor → velocities → $\gamma$, $w$
/// → force elements → $h + M w$ (RNEA at $\dot u = w$, into [`Workspace::tau`]) →
/// $\tilde F$ → solve. (The mass side needs the positions alone; done first, its
/// factorisation overlaps the passes after it.) Also leaves $\dot u = G\dot v + w$
/// ([`Workspace::udot_full`]); [`Workspace::mass_matrix`] is current only after
/// [`MassProjection::JointSpace`] (or [`crba`](crate::dynamics::crba)). Without constraints $G = I$ and this is
/// forward dynamics by CRBA. Allocation-free.
///
/// # Errors
///
/// Bad inputs ([`DynamicsError::Dimension`], [`NonFinite`](DynamicsError::NonFinite)), a
/// workspace of other sizes ([`WorkspaceMismatch`](DynamicsError::WorkspaceMismatch)), the
/// partition's and the mass matrices' failures, a failing or non-finite force element
/// ([`ForceElement`](DynamicsError::ForceElement)), and
/// [`NonFiniteResult`](DynamicsError::NonFiniteResult) when a mass matrix, $\dot v$ or
/// $\dot u$ overflows (inputs of extreme magnitude).
pub fn reduced_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    t: f64,
    q: &[f64],
    v: &[f64],
    tau: Option<&[f64]>,
) -> Result<&'w DVector<f64>, DynamicsError> {
    reduced_unprobed(model, ws, t, q, v, tau)?;
    check_result(model, ws, "vdot", ws.red.vdot.as_slice(), false)?;
    if ws.red.m > 0 {
        check_result(model, ws, "udot", ws.red.udot.as_slice(), false)?;
    }
    Ok(&ws.red.vdot)
}

/// [`reduced_dynamics`] without the check of its results for finiteness: the system's
/// right-hand side, whose integrator checks the derivative itself (and rejects a trial step
/// that gives a non-finite one).
pub(crate) fn reduced_unprobed(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    v: &[f64],
    tau: Option<&[f64]>,
) -> Result<(), DynamicsError> {
    ws.check_sizes(model)?;
    if let Some(tau) = tau {
        check_input("tau", tau, model.nu())?;
    }
    pseudo_to_joint(model, ws, t, q, v)?;
    let u = std::mem::replace(&mut ws.red.u, DVector::zeros(0));
    let result = reduced_with_u(model, ws, t, q, u.as_slice(), tau);
    ws.red.u = u;
    result
}

fn reduced_with_u(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    u: &[f64],
    tau: Option<&[f64]>,
) -> Result<(), DynamicsError> {
    let mut clock = Clock::start();
    // The mass side first: it needs the positions alone, and its factorisation's chain of
    // square roots and divisions then overlaps the velocity and force passes below.
    let (m, nu) = (ws.red.m, model.nu());
    let nv = if m == 0 {
        crba_fitted(model, ws);
        clock.lap(Phase::MassMatrix);
        ws.chol.copy_from(&ws.mass);
        if cholesky_factor(ws.chol.as_mut_slice(), nu).is_none() {
            return Err(not_positive_definite(model, ws));
        }
        nu
    } else {
        match ws.red.projection {
            MassProjection::PseudoVelocity => bodies::project_mass_by_columns(model, ws),
            MassProjection::JointSpace => {
                crba_fitted(model, ws);
                clock.lap(Phase::MassMatrix);
                ws.red.project_mass(&ws.mass);
            }
        }
        clock.lap(Phase::Projection);
        // The reduced mass matrix factored in the leading nv * nv of `chol` (mred stays
        // readable).
        let nv = ws.red.mred.nrows();
        let fac = &mut ws.chol.as_mut_slice()[..nv * nv];
        fac.copy_from_slice(ws.red.mred.as_slice());
        if cholesky_factor(fac, nv).is_none() {
            let mred = ws.red.mred.as_slice();
            return Err(if all_finite(mred) {
                DynamicsError::ReducedMassNotPositiveDefinite
            } else {
                non_finite_result(model, ws, "reduced mass matrix", mred, false)
            });
        }
        nv
    };
    clock.lap(Phase::Solve);
    velocities_fitted(model, ws, u)?;
    clock.lap(Phase::Velocities);
    if m > 0 {
        let mut gamma = std::mem::replace(&mut ws.red.gamma, DVector::zeros(0));
        let mut row = 0;
        for c in model.constraints() {
            let d = c.dim();
            c.gamma(model, ws, t, u, &mut gamma.as_mut_slice()[row..row + d]);
            row += d;
        }
        let red = &mut ws.red;
        red.gamma = gamma;
        let mut y = std::mem::replace(&mut red.tmp, DVector::zeros(0));
        red.form_w(y.as_mut_slice());
        red.tmp = y;
    }
    clock.lap(Phase::Gamma);
    // Applied loads.
    ws.clear_external_forces();
    let mut tau_all = std::mem::replace(&mut ws.red.tau, DVector::zeros(0));
    match tau {
        Some(x) => tau_all.copy_from_slice(x),
        None => tau_all.as_mut_slice().fill(0.0),
    }
    for f in model.force_elements() {
        if let Err(fault) = f.apply(model, ws, t, q, u, tau_all.as_mut_slice()) {
            ws.red.tau = tau_all;
            return Err(DynamicsError::ForceElement {
                element: f.name().to_string(),
                fault,
            });
        }
    }
    clock.lap(Phase::ForceElements);
    if let Some(value) = first_non_finite(tau_all.as_slice(), &ws.ext) {
        ws.red.tau = tau_all;
        let element = model
            .force_elements()
            .first()
            .map_or_else(String::new, |f| f.name().to_string());
        return Err(DynamicsError::ForceElement {
            element,
            fault: crate::force::ForceFault::NonFinite { value },
        });
    }
    clock.lap(Phase::FiniteCheck);
    // h, and with constraints h + M w by RNEA at u̇ = w (the joint-space M is not needed).
    if m == 0 {
        bias_fitted(model, ws);
    } else {
        let w = std::mem::replace(&mut ws.red.w, DVector::zeros(0));
        inverse_dynamics_current(model, ws, w.as_slice());
        ws.red.w = w;
    }
    clock.lap(Phase::Bias);
    let h = if m == 0 { &ws.h } else { &ws.tau };
    let red = &mut ws.red;
    // tmp = tau - h - M w
    for k in 0..tau_all.len() {
        red.tmp[k] = tau_all[k] - h[k];
    }
    red.tau = tau_all;
    if m == 0 {
        red.vdot.copy_from(&red.tmp);
        cholesky_solve_packed(ws.chol.as_slice(), nu, red.vdot.as_mut_slice());
        red.udot.copy_from(&red.vdot);
        return Ok(());
    }
    clock.lap(Phase::Load);
    red.project_force();
    clock.lap(Phase::Projection);
    red.vdot.copy_from(&red.fred);
    cholesky_solve_packed(&ws.chol.as_slice()[..nv * nv], nv, red.vdot.as_mut_slice());
    clock.lap(Phase::Solve);
    // udot = w + G vdot; w is zero on the independent velocities, their entries are vdot.
    combine_columns(
        red.udot.as_mut_slice(),
        red.w.as_slice(),
        &red.gmat,
        red.vdot.as_slice(),
    );
    for (&col, &x) in red.indep.iter().zip(red.vdot.iter()) {
        red.udot[col] = x;
    }
    clock.lap(Phase::JointAccelerations);
    Ok(())
}

/// `out = base + sum_j x_j G_j` over the columns $G_j$ of `g`, in turn.
#[inline]
fn combine_columns(out: &mut [f64], base: &[f64], g: &DMatrix<f64>, x: &[f64]) {
    out.copy_from_slice(base);
    for (gc, &xj) in g.as_slice().chunks_exact(out.len()).zip(x) {
        for (o, &gi) in out.iter_mut().zip(gc) {
            *o += gi * xj;
        }
    }
}

/// Whether the current partition's dependent block has become ill-conditioned: its smallest
/// pivot is below [`SWITCH_RATIO`] of the best partition's at the current $A$ (from the last
/// [`reduced_dynamics`] or [`velocities_from_pseudo`]). Costs one complete-pivoting
/// elimination; call it once per accepted step, not per evaluation.
pub fn partition_needs_switch(model: &Model, ws: &mut Workspace) -> Result<bool, DynamicsError> {
    ws.check_sizes(model)?;
    let red = &mut ws.red;
    if red.m == 0 {
        return Ok(false);
    }
    for (j, c) in red.cols.iter_mut().enumerate() {
        *c = j;
    }
    let (best, _) = red.pivot(model, model.nu())?;
    red.best_quality = best;
    Ok(red.quality < SWITCH_RATIO * best)
}

/// Re-chooses the partition at $(t, q)$ and maps the pseudo-velocities: `v` (old partition)
/// is replaced by the independent components of $u = G_{old} v + g_{old}$ under the new one.
pub fn switch_partition(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    v: &mut [f64],
) -> Result<(), DynamicsError> {
    velocities_from_pseudo(model, ws, t, q, v)?;
    // Choosing a partition leaves u (the joint velocities just formed) untouched.
    choose_partition(model, ws, t, q)?;
    for (j, &col) in ws.red.indep.iter().enumerate() {
        v[j] = ws.red.u[col];
    }
    Ok(())
}

/// Pseudo-velocities for given joint velocities $u$ under the current partition: the
/// independent components (the dependent ones are implied by the constraints).
///
/// # Panics
/// If `v`'s length is not the number of independent velocities $n_v$ of the workspace's
/// model, or `u`'s not its number of joint velocities $n_u$ (a workspace of another model, or
/// the wrong vectors): the message names the vector and both lengths.
pub fn pseudo_from_velocities(ws: &Workspace, u: &[f64], v: &mut [f64]) {
    let (nu, nv) = (ws.red.u.len(), ws.red.indep.len());
    assert!(
        u.len() == nu && v.len() == nv,
        "pseudo_from_velocities: u has length {} (expected nu = {nu}), v has length {} \
         (expected nv = {nv})",
        u.len(),
        v.len()
    );
    for (j, &col) in ws.red.indep.iter().enumerate() {
        v[j] = u[col];
    }
}
