//! Holonomic dynamics of the tree: mass matrix (CRBA), bias and inverse dynamics (RNEA),
//! forward dynamics (ABA, and CRBA + Cholesky), energies.
//!
//! All quantities are in world axes about the workspace's reference point. The equations of
//! motion of the unconstrained tree are
//! $$M(q)\\,\dot u + h(q, u) = \tau,$$
//! where, in the Gibbs–Appell form of the paper's eq. (10),
//! $M = \sum_i W_{C,i}^T m_i W_{C,i} + W_{\omega,i}^T J_i W_{\omega,i}$ and
//! $h = \sum_i W_{C,i}^T m_i (a^0_{C_i} - g) + W_{\omega,i}^T (J_i \varepsilon^0_i + \omega_i \times J_i \omega_i) - \sum_e W_{P,e}^T P_e$.
//! The recursive algorithms below compute the same quantities in $O(n\\,d)$ (CRBA) and $O(n)$
//! (RNEA, ABA) operations ($d$: depth of the tree) instead of forming the sums;
//! [`structural`](crate::structural) forms the sums and the tests check that both agree.

use nalgebra::{Const, DVector, Matrix6, SMatrix, Vector6};

use crate::error::{DynamicsError, all_finite, check_input, check_result, non_finite_result};
use crate::kinematics::{column, kinematics_fitted, update_kinematics, update_positions};
use crate::model::Model;
use crate::plan::Shape;
use crate::spatial::{Force, Motion, SpatialInertia, Vec3};
use crate::workspace::Workspace;

#[inline]
fn m6(m: &Motion) -> Vector6<f64> {
    Vector6::new(
        m.angular.x,
        m.angular.y,
        m.angular.z,
        m.linear.x,
        m.linear.y,
        m.linear.z,
    )
}

#[inline]
fn f6(f: &Force) -> Vector6<f64> {
    Vector6::from(arr6_force(f))
}

#[inline]
fn force_of(v: &Vector6<f64>) -> Force {
    Force::new(Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
}

#[inline]
fn motion_of(v: &Vector6<f64>) -> Motion {
    Motion::new(Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
}

#[inline]
fn jac_col(ws: &Workspace, k: usize) -> Motion {
    column(ws.jac.as_slice(), k)
}

/// Joint-space mass matrix by the composite-rigid-body algorithm on the current positions:
/// $M_{jk} = J_j^T I^c_{i(k)} J_k$ for $j$ an ancestor column of $k$, with the composite
/// inertia $I^c_i$ of the subtree of body $i$ (Featherstone 2008, §6.2).
///
/// Precondition: [`update_positions`] or [`update_kinematics`] at the configuration.
/// Output: [`Workspace::mass_matrix`] (full symmetric). Allocation-free.
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]; [`mass_matrix`] returns the
/// error instead).
#[track_caller]
pub fn crba<'w>(model: &Model, ws: &'w mut Workspace) -> &'w nalgebra::DMatrix<f64> {
    ws.assert_tree(model);
    crba_fitted(model, ws)
}

/// [`crba`] on a workspace known to fit the model (its caller checked).
pub(crate) fn crba_fitted<'w>(model: &Model, ws: &'w mut Workspace) -> &'w nalgebra::DMatrix<f64> {
    composite_inertias(model, ws);
    let nu = ws.mass.nrows();
    let jac = ws.jac.as_slice().as_chunks::<6>().0;
    let mass = ws.mass.as_mut_slice();
    for (k, (s, b)) in jac.iter().zip(&model.u_body).enumerate() {
        let f = arr6_force(&ws.composite[b.0].mul_motion(&motion6(s)));
        // M[l, k] = M[k, l] = J_l . (I^c_i J_k) for the columns l < k that move body i,
        // down column k and along row k; the other entries stay zero.
        let (left, right) = mass.split_at_mut(k * nu);
        let mcol = &mut right[..nu];
        // Grouped by shape, so that each loop takes the dot product its columns need.
        let groups = model.plan.ancestors_of(k);
        for (shape, cols) in [Shape::Linear, Shape::Angular, Shape::Full]
            .into_iter()
            .zip(groups)
        {
            for &l in cols {
                let x = shape.dot(&jac[l], &f);
                mcol[l] = x;
                left[l * nu + k] = x;
            }
        }
        mcol[k] = dot6(s, &f);
    }
    &ws.mass
}

/// The composite inertia $I^c_i$ of every body's subtree (world axes, about the reference
/// point) into `ws.composite`, on the current positions.
pub(crate) fn composite_inertias(model: &Model, ws: &mut Workspace) {
    // Gathered from the children (children after parents in body order): each composite
    // is stored once, whole, and read back whole (a bulk copy and += through memory made
    // the loads wait for failed store forwards).
    for i in (0..model.n_bodies()).rev() {
        let mut c = ws.inertia_w[i];
        for &ch in model.plan.children_of(i) {
            c += ws.composite[ch];
        }
        ws.composite[i] = c;
    }
}

#[inline]
pub(crate) fn motion6(c: &[f64; 6]) -> Motion {
    Motion::new(Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5]))
}

#[inline]
pub(crate) fn arr6_force(f: &Force) -> [f64; 6] {
    [
        f.angular.x,
        f.angular.y,
        f.angular.z,
        f.linear.x,
        f.linear.y,
        f.linear.z,
    ]
}

/// Recursive Newton–Euler pass on the current kinematics: joint forces for accelerations
/// `udot` (`None`: zero), with or without gravity and the velocity terms, including the
/// external forces of the workspace. Writes into `out`.
fn rnea_into(
    model: &Model,
    ws: &mut Workspace,
    udot: Option<&[f64]>,
    gravity: bool,
    velocity: bool,
    out: Out,
) {
    let nb = model.n_bodies();
    let a_world = if gravity {
        Motion::new(Vec3::zeros(), -model.gravity)
    } else {
        Motion::zero()
    };
    let jac = ws.jac.as_slice();
    for (i, b) in model.bodies.iter().enumerate() {
        let j = &b.joint;
        let mut a = match b.parent {
            Some(p) => ws.acc[p.0],
            None => a_world,
        };
        if velocity {
            a += ws.bias_acc[i];
        }
        if let Some(ud) = udot {
            for k in j.u_index..j.u_index + j.nu() {
                a += column(jac, k).scale(ud[k]);
            }
        }
        ws.acc[i] = a;
        // A massless body has no inertial force.
        let mut f = if model.plan.bodies[i].massless {
            Force::zero()
        } else {
            let inertia = &ws.inertia_w[i];
            let mut f = inertia.mul_motion(&a);
            if velocity {
                let v = ws.vel[i];
                f += v.cross_force(&inertia.mul_motion(&v));
            }
            f
        };
        if velocity || udot.is_some() {
            f -= ws.ext_about_origin(i);
        }
        ws.force[i] = f;
    }
    let dst = match out {
        Out::Bias => ws.h.as_mut_slice(),
        Out::Gravity => ws.gravity_tau.as_mut_slice(),
        Out::Tau => ws.tau.as_mut_slice(),
    };
    for i in (0..nb).rev() {
        let b = &model.bodies[i];
        let f = ws.force[i];
        let (k0, k1) = (b.joint.u_index, b.joint.u_index + b.joint.nu());
        for (t, c) in dst[k0..k1]
            .iter_mut()
            .zip(jac[6 * k0..6 * k1].chunks_exact(6))
        {
            *t = (c[0] * f.angular.x + c[1] * f.angular.y + c[2] * f.angular.z)
                + (c[3] * f.linear.x + c[4] * f.linear.y + c[5] * f.linear.z);
        }
        if let Some(p) = b.parent {
            ws.force[p.0] += f;
        }
    }
}

#[derive(Clone, Copy)]
enum Out {
    Bias,
    Gravity,
    Tau,
}

/// Bias forces $h(q, u) = C(q, u)\\,u + g(q) - \sum_e W_{P,e}^T P_e$ (inverse dynamics at
/// $\dot u = 0$, including the workspace's external forces) by RNEA.
///
/// Preconditions: `q`, `u` of the model's sizes, finite; a workspace of the model's sizes.
/// Output: [`Workspace::bias`]. Allocation-free.
///
/// # Errors
///
/// [`DynamicsError::Dimension`], [`NonFinite`](DynamicsError::NonFinite) for bad inputs,
/// [`WorkspaceMismatch`](DynamicsError::WorkspaceMismatch),
/// [`NonFiniteExternalForce`](DynamicsError::NonFiniteExternalForce), and
/// [`NonFiniteResult`](DynamicsError::NonFiniteResult) when $h$ overflows.
pub fn bias<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    u: &[f64],
) -> Result<&'w DVector<f64>, DynamicsError> {
    update_kinematics(model, ws, q, u)?;
    rnea_into(model, ws, None, true, true, Out::Bias);
    check_result(model, ws, "h", ws.h.as_slice(), true)?;
    Ok(&ws.h)
}

/// Bias forces on the current kinematics (no kinematics update). Not checked for
/// finiteness ([`bias`] is).
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]).
#[track_caller]
pub fn bias_current<'w>(model: &Model, ws: &'w mut Workspace) -> &'w DVector<f64> {
    ws.assert_tree(model);
    bias_fitted(model, ws)
}

/// [`bias_current`] on a workspace known to fit the model (its caller checked).
pub(crate) fn bias_fitted<'w>(model: &Model, ws: &'w mut Workspace) -> &'w DVector<f64> {
    rnea_into(model, ws, None, true, true, Out::Bias);
    &ws.h
}

/// Inverse dynamics $M \dot u + h$ on the current kinematics (no kinematics update), external
/// forces included. Output: [`Workspace::tau`].
pub(crate) fn inverse_dynamics_current(model: &Model, ws: &mut Workspace, udot: &[f64]) {
    rnea_into(model, ws, Some(udot), true, true, Out::Tau);
}

/// Generalized gravity $g(q) = -\sum_i W_{C,i}^T m_i\\, \mathbf g$ (inverse dynamics at zero
/// velocity and acceleration, external forces excluded). Output: [`Workspace::gravity_forces`].
///
/// # Errors
///
/// As [`bias`] (without the external forces).
pub fn gravity<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
) -> Result<&'w DVector<f64>, DynamicsError> {
    update_positions(model, ws, q)?;
    rnea_into(model, ws, None, true, false, Out::Gravity);
    check_result(
        model,
        ws,
        "gravity forces",
        ws.gravity_tau.as_slice(),
        false,
    )?;
    Ok(&ws.gravity_tau)
}

/// Inverse dynamics $\tau = M \dot u + h$ by RNEA (Featherstone 2008, §5.3).
/// Output: [`Workspace::tau`]. Allocation-free.
///
/// # Errors
///
/// As [`bias`]; `udot` is checked like `u`.
pub fn inverse_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    u: &[f64],
    udot: &[f64],
) -> Result<&'w DVector<f64>, DynamicsError> {
    ws.check_tree(model)?;
    check_input("udot", udot, model.nu())?;
    kinematics_fitted(model, ws, q, u)?;
    rnea_into(model, ws, Some(udot), true, true, Out::Tau);
    check_result(model, ws, "tau", ws.tau.as_slice(), true)?;
    Ok(&ws.tau)
}

/// Mass matrix at `q` (kinematics + [`crba`]).
///
/// # Errors
///
/// As [`gravity`]; an overflow is reported for `"M"`, at its column-major index.
pub fn mass_matrix<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
) -> Result<&'w nalgebra::DMatrix<f64>, DynamicsError> {
    update_positions(model, ws, q)?;
    crba_fitted(model, ws);
    check_result(model, ws, "M", ws.mass.as_slice(), false)?;
    Ok(&ws.mass)
}

/// Forward dynamics $\dot u = M^{-1}(\tau - h)$ by the articulated-body algorithm
/// (Featherstone 2008, §7.3), in world axes, $O(n)$. Includes the workspace's external forces.
///
/// Preconditions: inputs of the model's sizes, finite; a workspace of the model's sizes;
/// every joint's articulated inertia invertible (no massless leaf bodies). Output:
/// [`Workspace::udot`]. Allocation-free.
///
/// # Errors
///
/// [`DynamicsError::Dimension`], [`NonFinite`](DynamicsError::NonFinite) for bad inputs;
/// [`WorkspaceMismatch`](DynamicsError::WorkspaceMismatch);
/// [`SingularInertia`](DynamicsError::SingularInertia);
/// [`NonFiniteExternalForce`](DynamicsError::NonFiniteExternalForce) for a NaN or infinite
/// force of [`Workspace::apply_force`]; [`NonFiniteResult`](DynamicsError::NonFiniteResult)
/// when $\dot u$ (or an articulated inertia) overflows.
pub fn forward_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    u: &[f64],
    tau: &[f64],
) -> Result<&'w DVector<f64>, DynamicsError> {
    ws.check_tree(model)?;
    check_input("tau", tau, model.nu())?;
    kinematics_fitted(model, ws, q, u)?;
    aba(model, ws, tau)?;
    check_result(model, ws, "udot", ws.udot.as_slice(), true)?;
    Ok(&ws.udot)
}

/// The articulated-body algorithm on the current kinematics (the second half of
/// [`forward_dynamics`]). Output: [`Workspace::udot`].
///
/// # Errors
///
/// As [`forward_dynamics`], for `tau` and the workspace.
pub fn aba_current(model: &Model, ws: &mut Workspace, tau: &[f64]) -> Result<(), DynamicsError> {
    ws.check_tree(model)?;
    check_input("tau", tau, model.nu())?;
    aba(model, ws, tau)?;
    check_result(model, ws, "udot", ws.udot.as_slice(), true)
}

/// The error of an articulated inertia that could not be inverted at body `i`: an
/// overflow if it has non-finite entries, else a singular inertia.
#[cold]
fn singular_at(model: &Model, ws: &Workspace, i: usize) -> DynamicsError {
    let art = ws.art[i].as_slice();
    match art.iter().find(|v| !v.is_finite()) {
        Some(&value) => DynamicsError::NonFiniteResult {
            what: "articulated inertia",
            index: i,
            value,
        },
        None => DynamicsError::SingularInertia {
            joint: model.bodies[i].joint.name.clone(),
        },
    }
}

/// [`aba_current`] without its checks.
fn aba(model: &Model, ws: &mut Workspace, tau: &[f64]) -> Result<(), DynamicsError> {
    let nb = model.n_bodies();
    for i in 0..nb {
        let inertia = ws.inertia_w[i];
        ws.art[i] = inertia.to_matrix();
        let v = ws.vel[i];
        let mut p = v.cross_force(&inertia.mul_motion(&v));
        p -= ws.ext_about_origin(i);
        ws.pa[i] = p;
    }
    for i in (0..nb).rev() {
        let nu = model.bodies[i].joint.nu();
        let ok = match nu {
            1 => aba_backward_1(model, ws, i, tau),
            3 => aba_backward::<3>(model, ws, i, tau),
            6 => aba_backward::<6>(model, ws, i, tau),
            _ => unreachable!("joints have 1, 3 or 6 velocities"),
        };
        if !ok {
            return Err(singular_at(model, ws, i));
        }
    }
    let a_world = Motion::new(Vec3::zeros(), -model.gravity);
    for i in 0..nb {
        let nu = model.bodies[i].joint.nu();
        match nu {
            1 => aba_forward_1(model, ws, i, a_world),
            3 => aba_forward::<3>(model, ws, i, a_world),
            _ => aba_forward::<6>(model, ws, i, a_world),
        }
    }
    Ok(())
}

#[inline]
fn arr6_motion(m: &Motion) -> [f64; 6] {
    [
        m.angular.x,
        m.angular.y,
        m.angular.z,
        m.linear.x,
        m.linear.y,
        m.linear.z,
    ]
}

#[inline]
pub(crate) fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// [`aba_backward`] for a one-dof joint, written out on arrays: $U = I^A s$ and $I^A c$ in
/// one sweep over the columns of $I^A$, and the articulated inertia passed to the parent,
/// $I^A - U U^T / D$, added into the parent's without a temporary.
#[inline]
fn aba_backward_1(model: &Model, ws: &mut Workspace, i: usize, tau: &[f64]) -> bool {
    let b = &model.bodies[i];
    let k = b.joint.u_index;
    let s: [f64; 6] = {
        let c = ws.jac.column(k);
        [c[0], c[1], c[2], c[3], c[4], c[5]]
    };
    let cb = arr6_motion(&ws.bias_acc[i]);
    let (head, tail) = ws.art.split_at_mut(i);
    let ia: &[f64] = tail[0].as_slice();
    let mut u = [0.0; 6];
    let mut ic = [0.0; 6];
    for col in 0..6 {
        let x = &ia[6 * col..6 * col + 6];
        for r in 0..6 {
            u[r] += x[r] * s[col];
            ic[r] += x[r] * cb[col];
        }
    }
    let d = dot6(&s, &u);
    if !(d > 0.0 && d.is_finite()) {
        return false;
    }
    let dinv = 1.0 / d;
    let p = ws.pa[i];
    let pv = [
        p.angular.x,
        p.angular.y,
        p.angular.z,
        p.linear.x,
        p.linear.y,
        p.linear.z,
    ];
    let uu = tau[k] - dot6(&s, &pv);
    ws.aba_uu[k] = uu;
    ws.aba_u.column_mut(k).copy_from_slice(&u);
    ws.aba_dinv[i][(0, 0)] = dinv;
    if let Some(parent) = b.parent {
        let ud = u.map(|x| x * dinv);
        let art_p = head[parent.0].as_mut_slice();
        for col in 0..6 {
            let x = &ia[6 * col..6 * col + 6];
            let y = &mut art_p[6 * col..6 * col + 6];
            for r in 0..6 {
                y[r] += x[r] - ud[r] * u[col];
            }
        }
        // p + (I^A - U U^T / D) c + U u / D
        let coef = uu - dot6(&u, &cb);
        let f: [f64; 6] = std::array::from_fn(|r| pv[r] + ic[r] + ud[r] * coef);
        ws.pa[parent.0] += Force::new(Vec3::new(f[0], f[1], f[2]), Vec3::new(f[3], f[4], f[5]));
    }
    true
}

/// [`aba_forward`] for a one-dof joint.
#[inline]
fn aba_forward_1(model: &Model, ws: &mut Workspace, i: usize, a_world: Motion) {
    let b = &model.bodies[i];
    let k = b.joint.u_index;
    let a_parent = match b.parent {
        Some(p) => ws.acc[p.0],
        None => a_world,
    };
    let a = a_parent + ws.bias_acc[i];
    let av = arr6_motion(&a);
    let u = ws.aba_u.column(k);
    let ua =
        u[0] * av[0] + u[1] * av[1] + u[2] * av[2] + u[3] * av[3] + u[4] * av[4] + u[5] * av[5];
    let qdd = ws.aba_dinv[i][(0, 0)] * (ws.aba_uu[k] - ua);
    ws.udot[k] = qdd;
    let s = jac_col(ws, k);
    ws.acc[i] = a + s.scale(qdd);
}

fn aba_backward<const N: usize>(model: &Model, ws: &mut Workspace, i: usize, tau: &[f64]) -> bool {
    let b = &model.bodies[i];
    let k0 = b.joint.u_index;
    let s: SMatrix<f64, 6, N> = ws.jac.fixed_view::<6, N>(0, k0).into_owned();
    let ia = ws.art[i];
    let u: SMatrix<f64, 6, N> = ia * s;
    let d: SMatrix<f64, N, N> = s.transpose() * u;
    let Some(dinv) = invert_spd::<N>(&d) else {
        return false;
    };
    let p = f6(&ws.pa[i]);
    let mut uu = SMatrix::<f64, N, 1>::zeros();
    for k in 0..N {
        uu[k] = tau[k0 + k] - s.column(k).dot(&p);
        ws.aba_uu[k0 + k] = uu[k];
    }
    ws.aba_u.fixed_view_mut::<6, N>(0, k0).copy_from(&u);
    ws.aba_dinv[i].fixed_view_mut::<N, N>(0, 0).copy_from(&dinv);
    if let Some(parent) = b.parent {
        let ud: SMatrix<f64, 6, N> = u * dinv;
        let ia_a: Matrix6<f64> = ia - ud * u.transpose();
        let c = ws.bias_acc[i];
        let pa = p + ia_a * m6(&c) + ud * uu;
        ws.art[parent.0] += ia_a;
        ws.pa[parent.0] += force_of(&pa);
    }
    true
}

fn aba_forward<const N: usize>(model: &Model, ws: &mut Workspace, i: usize, a_world: Motion) {
    let b = &model.bodies[i];
    let k0 = b.joint.u_index;
    let a_parent = match b.parent {
        Some(p) => ws.acc[p.0],
        None => a_world,
    };
    let a = m6(&(a_parent + ws.bias_acc[i]));
    let u: SMatrix<f64, 6, N> = ws.aba_u.fixed_view::<6, N>(0, k0).into_owned();
    let dinv: SMatrix<f64, N, N> = ws.aba_dinv[i].fixed_view::<N, N>(0, 0).into_owned();
    let uu: SMatrix<f64, N, 1> = ws.aba_uu.fixed_rows::<N>(k0).into_owned();
    let qdd = dinv * (uu - u.transpose() * a);
    ws.udot.fixed_rows_mut::<N>(k0).copy_from(&qdd);
    let s = ws.jac.fixed_view::<6, N>(0, k0);
    ws.acc[i] = motion_of(&(a + s * qdd));
}

fn invert_spd<const N: usize>(d: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    if N == 1 {
        let x = d[(0, 0)];
        return (x > 0.0 && x.is_finite()).then(|| SMatrix::<f64, N, N>::from_element(1.0 / x));
    }
    nalgebra::Cholesky::<f64, Const<N>>::new(*d).map(|c| c.inverse())
}

/// Forward dynamics by CRBA and a Cholesky factorization of $M$, $O(n^3)$: the reference the
/// ABA is checked against, and the route of the reduced (nonholonomic) equations.
/// Output: [`Workspace::udot`]. Allocation-free.
///
/// # Errors
///
/// As [`forward_dynamics`], with
/// [`MassMatrixNotPositiveDefinite`](DynamicsError::MassMatrixNotPositiveDefinite) for
/// a singular $M$ (an overflowed one is [`NonFiniteResult`](DynamicsError::NonFiniteResult)
/// for `"M"`).
pub fn forward_dynamics_crba<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &[f64],
    u: &[f64],
    tau: &[f64],
) -> Result<&'w DVector<f64>, DynamicsError> {
    ws.check_tree(model)?;
    check_input("tau", tau, model.nu())?;
    kinematics_fitted(model, ws, q, u)?;
    crba_fitted(model, ws);
    rnea_into(model, ws, None, true, true, Out::Bias);
    for k in 0..model.nu() {
        ws.udot[k] = tau[k] - ws.h[k];
    }
    let n = model.nu();
    ws.chol.copy_from(&ws.mass);
    if cholesky_factor(ws.chol.as_mut_slice(), n).is_none() {
        return Err(not_positive_definite(model, ws));
    }
    cholesky_solve_packed(ws.chol.as_slice(), n, ws.udot.as_mut_slice());
    check_result(model, ws, "udot", ws.udot.as_slice(), true)?;
    Ok(&ws.udot)
}

/// Evaluates `$body` with `$v` bound to a constant for the small sizes of reduced equations, so that the
/// inlined body gets fixed loop bounds (unrolled, without bounds checks), and with the
/// run-time `n` otherwise.
macro_rules! small_sizes {
    ($n:expr, |$v:ident| $body:expr) => {
        small_sizes!(@arms $n, $v, $body, 1 2 3 4 5 6 7 8 9 10)
    };
    (@arms $n:expr, $v:ident, $body:expr, $($k:literal)*) => {
        match $n {
            $($k => {
                let $v = $k;
                $body
            })*
            $v => $body,
        }
    };
}

/// In-place Cholesky factorization $A = L L^T$ of the column-major $n \times n$ matrix in
/// `a[..n * n]` (lower triangle overwritten by $L$, the upper one left as it was); `None`
/// when $A$ is not positive definite. The same operations, in the same order, as
/// [`cholesky_in_place`], arranged left-looking so that every inner loop runs down a
/// contiguous column. Allocation-free.
pub fn cholesky_factor(a: &mut [f64], n: usize) -> Option<()> {
    small_sizes!(n, |n| factor_n(a, n))
}

#[inline(always)]
fn factor_n(a: &mut [f64], n: usize) -> Option<()> {
    let a = &mut a[..n * n];
    for j in 0..n {
        let (left, right) = a.split_at_mut(j * n);
        let cj = &mut right[j..n];
        // Column j, rows j..n: a_ij -= l_ik l_jk for k = 0..j in turn.
        for ck in left.chunks_exact(n) {
            let ljk = ck[j];
            for (x, l) in cj.iter_mut().zip(&ck[j..]) {
                *x -= l * ljk;
            }
        }
        let d = cj[0];
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let l = d.sqrt();
        cj[0] = l;
        // One division per column, not one per entry (the reciprocal is shared with the
        // solves, which multiply by 1 / l_jj as well).
        let r = 1.0 / l;
        for x in &mut cj[1..] {
            *x *= r;
        }
    }
    Some(())
}

/// Solves $L L^T x = b$ in place with the factor of [`cholesky_factor`] (column-major
/// $n \times n$ in `l[..n * n]`); the same operations as [`cholesky_solve`].
pub fn cholesky_solve_packed(l: &[f64], n: usize, b: &mut [f64]) {
    small_sizes!(n, |n| solve_n(l, n, b))
}

#[inline(always)]
fn solve_n(l: &[f64], n: usize, b: &mut [f64]) {
    let (l, b) = (&l[..n * n], &mut b[..n]);
    // Forward, column by column: b_i -= l_ik b_k for k = 0..i in turn, then b_i *= 1 / l_ii
    // (the reciprocals depend on L alone, so no division waits on b: -12 % of the reduced
    // solve's time on the assembly).
    for k in 0..n {
        let c = &l[k * n..k * n + n];
        let bk = b[k] * (1.0 / c[k]);
        b[k] = bk;
        for (x, lik) in b[k + 1..].iter_mut().zip(&c[k + 1..]) {
            *x -= lik * bk;
        }
    }
    // Backward: b_i = (b_i - sum_{k>i} l_ki b_k) (1 / l_ii), a dot product down column i.
    for i in (0..n).rev() {
        let c = &l[i * n..i * n + n];
        let mut s = b[i];
        for (lki, bk) in c[i + 1..].iter().zip(&b[i + 1..]) {
            s -= lki * bk;
        }
        b[i] = s * (1.0 / c[i]);
    }
}

/// In-place Cholesky factorization $A = L L^T$ (lower triangle of `a` overwritten by $L$);
/// `None` when $A$ is not positive definite. Works on a matrix or a square view of one
/// (the reduced equations factor the leading block of a preallocated buffer). Allocation-free.
pub fn cholesky_in_place<S>(
    a: &mut nalgebra::Matrix<f64, nalgebra::Dyn, nalgebra::Dyn, S>,
) -> Option<()>
where
    S: nalgebra::StorageMut<f64, nalgebra::Dyn, nalgebra::Dyn>,
{
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let l = d.sqrt();
        a[(j, j)] = l;
        let r = 1.0 / l;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s * r;
        }
    }
    Some(())
}

/// Solves $L L^T x = b$ in place with the factor of [`cholesky_in_place`].
pub fn cholesky_solve<S>(l: &nalgebra::Matrix<f64, nalgebra::Dyn, nalgebra::Dyn, S>, b: &mut [f64])
where
    S: nalgebra::Storage<f64, nalgebra::Dyn, nalgebra::Dyn>,
{
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s * (1.0 / l[(i, i)]);
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s * (1.0 / l[(i, i)]);
    }
}

/// The error of a mass matrix $M$ whose Cholesky factorisation failed: an overflow if it
/// has non-finite entries, else not positive definite.
#[cold]
pub(crate) fn not_positive_definite(model: &Model, ws: &Workspace) -> DynamicsError {
    if all_finite(ws.mass.as_slice()) {
        DynamicsError::MassMatrixNotPositiveDefinite
    } else {
        non_finite_result(model, ws, "M", ws.mass.as_slice(), false)
    }
}

/// Kinetic energy $T = \tfrac12 \sum_i v_i^T I_i v_i = \tfrac12 u^T M u$ on the current
/// kinematics.
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]).
#[track_caller]
pub fn kinetic_energy(model: &Model, ws: &Workspace) -> f64 {
    ws.assert_tree(model);
    (0..model.n_bodies())
        .map(|i| 0.5 * ws.vel[i].dot(&ws.inertia_w[i].mul_motion(&ws.vel[i])))
        .sum()
}

/// Potential energy of gravity $V = -\sum_i m_i\\, \mathbf g \cdot c_i$ (zero at the world
/// origin) on the current positions.
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]).
#[track_caller]
pub fn potential_energy(model: &Model, ws: &Workspace) -> f64 {
    ws.assert_tree(model);
    model
        .bodies
        .iter()
        .zip(&ws.com_w)
        .map(|(b, c)| -b.inertia.mass * model.gravity.dot(c))
        .sum()
}

/// Generalized force $W_P^T P$ of a force `force` (world axes) applied at the world point
/// `point` of `body`, added into `out` (length nu). Precondition: current kinematics.
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]), `body` is not one of its
/// bodies or `out` is shorter than nu.
#[track_caller]
pub fn add_point_force(
    model: &Model,
    ws: &Workspace,
    body: crate::BodyId,
    point: &Vec3,
    force: &Vec3,
    out: &mut [f64],
) {
    ws.assert_tree(model);
    let w = Force::at_point(force, &(point - ws.origin));
    add_wrench(model, ws, body, &w, out);
}

/// Generalized force of a torque (world axes) on `body`, added into `out`.
///
/// # Panics
///
/// As [`add_point_force`].
#[track_caller]
pub fn add_torque(
    model: &Model,
    ws: &Workspace,
    body: crate::BodyId,
    torque: &Vec3,
    out: &mut [f64],
) {
    ws.assert_tree(model);
    add_wrench(model, ws, body, &Force::new(*torque, Vec3::zeros()), out);
}

fn add_wrench(model: &Model, ws: &Workspace, body: crate::BodyId, w: &Force, out: &mut [f64]) {
    let mut a = Some(body);
    while let Some(b) = a {
        let j = &model.bodies[b.0].joint;
        for k in j.u_index..j.u_index + j.nu() {
            out[k] += jac_col(ws, k).dot(w);
        }
        a = model.bodies[b.0].parent;
    }
}

/// Spatial inertia of body `i` in world axes about the reference point (current positions).
///
/// # Panics
///
/// If `body` is not one of the workspace's bodies.
pub fn world_inertia(ws: &Workspace, body: crate::BodyId) -> SpatialInertia {
    ws.inertia_w[body.0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// The packed Cholesky does the general one's operations in the same order: equal bit
    /// for bit, and $L L^T x = b$ holds (reference: the product of the factors).
    #[test]
    fn packed_cholesky_matches_general() {
        let n = 7;
        let b = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.4);
        let a = &b * b.transpose() + DMatrix::identity(n, n);
        let mut general = a.clone();
        cholesky_in_place(&mut general).expect("positive definite");
        let mut packed = a.clone();
        cholesky_factor(packed.as_mut_slice(), n).expect("positive definite");
        let rhs: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let (mut x1, mut x2) = (rhs.clone(), rhs.clone());
        cholesky_solve(&general, &mut x1);
        cholesky_solve_packed(packed.as_slice(), n, &mut x2);
        for j in 0..n {
            for i in j..n {
                assert_eq!(general[(i, j)].to_bits(), packed[(i, j)].to_bits());
            }
        }
        assert_eq!(x1, x2);
        let ax = &a * nalgebra::DVector::from_column_slice(&x2);
        for (l, r) in ax.iter().zip(&rhs) {
            assert!((l - r).abs() < 1e-12, "{l} vs {r}");
        }
        // Not positive definite: refused.
        let mut neg = -a;
        assert!(cholesky_factor(neg.as_mut_slice(), n).is_none());
    }
}
