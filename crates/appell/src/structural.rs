//! The structural matrices of the Gibbs–Appell equations (the paper's eqs. (10)-(12)) and the
//! equations assembled from them.
//!
//! For every body $i$ with centre of mass $C_i$:
//! $$v_{C_i} = W_{C,i}\\, u, \qquad \omega_i = W_{\omega,i}\\, u,$$
//! $$a_{C_i} = W_{C,i}\\, \dot u + a^0_{C_i}, \qquad \varepsilon_i = W_{\omega,i}\\, \dot u + \varepsilon^0_i,$$
//! with $W_{C,i}$ in world axes and $W_{\omega,i}$, $\omega_i$, $\varepsilon_i$ in the body's
//! own axes. Column $k$ of both is zero unless velocity $k$ belongs to a joint on the path
//! from the world to body $i$; only those columns are written.
//!
//! The Gibbs–Appell function $S = \tfrac12\sum_i m_i a_{C_i}^2 + \tfrac12 \varepsilon_i^T J_i \varepsilon_i + \varepsilon_i^T(\omega_i\times J_i\omega_i) + \dots$
//! differentiated by $\dot u$ gives eq. (10):
//! $$\sum_i W_{C,i}^T m_i a_{C_i} + W_{\omega,i}^T\left(J_i \varepsilon_i + \omega_i \times J_i \omega_i\right) - \sum_e W_{P,e}^T P_e = 0 .$$

use nalgebra::{DMatrix, DVector, Matrix3xX};

use crate::model::{BodyId, FrameId, Model};
use crate::spatial::{Motion, Vec3};
use crate::workspace::Workspace;

#[inline]
fn col(ws: &Workspace, k: usize) -> Motion {
    let c = ws.jac.column(k);
    Motion::new(Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5]))
}

/// Calls `f(k)` for every velocity column of the joints from `body` up to the world.
#[inline]
pub(crate) fn for_each_ancestor_column(model: &Model, body: BodyId, mut f: impl FnMut(usize)) {
    let mut a = Some(body);
    while let Some(b) = a {
        let j = &model.bodies[b.0].joint;
        (j.u_index..j.u_index + j.nu()).for_each(&mut f);
        a = model.bodies[b.0].parent;
    }
}

/// Computes $W_{C,i}$, $W_{\omega,i}$, $a^0_{C_i}$ and $\varepsilon^0_i$ of every body from
/// the current kinematics.
///
/// Precondition: [`update_kinematics`](crate::kinematics::update_kinematics) (the
/// velocity-product terms need velocities; after
/// [`update_positions`](crate::kinematics::update_positions) only the W matrices are valid).
/// Outputs: [`Workspace::w_c`], [`Workspace::w_omega`], [`Workspace::a0_c`],
/// [`Workspace::eps0`]. Allocation-free; $O(\sum_i d_i)$ columns.
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]).
#[track_caller]
pub fn update_structural(model: &Model, ws: &mut Workspace) {
    ws.assert_tree(model);
    let chain_len = chain_prefix(model);
    let jac = ws.jac.as_slice();
    for (i, b) in model.bodies.iter().enumerate() {
        let r = ws.pose[i].rotation;
        let rc = ws.com_w[i] - ws.origin;
        let wc = ws.w_c[i].as_mut_slice();
        let wo = ws.w_omega[i].as_mut_slice();
        let set = |k: usize, wc: &mut [f64], wo: &mut [f64]| {
            let c = &jac[6 * k..6 * k + 6];
            let w = Vec3::new(c[0], c[1], c[2]);
            let vc = Vec3::new(c[3], c[4], c[5]) + w.cross(&rc);
            let wb = r.tr_mul(&w);
            wc[3 * k..3 * k + 3].copy_from_slice(vc.as_slice());
            wo[3 * k..3 * k + 3].copy_from_slice(wb.as_slice());
        };
        // Own and ancestor columns: a walk up the tree to the chain prefix, whose columns
        // are one contiguous range.
        let mut a = i;
        let mut body = b;
        while a >= chain_len {
            let j = &body.joint;
            if j.nu() == 1 {
                set(j.u_index, wc, wo);
            } else {
                for k in j.u_index..j.u_index + j.nu() {
                    set(k, wc, wo);
                }
            }
            match body.parent {
                Some(p) => {
                    a = p.0;
                    body = &model.bodies[a];
                }
                None => break,
            }
        }
        if a < chain_len {
            let j = &body.joint;
            for k in 0..j.u_index + j.nu() {
                set(k, wc, wo);
            }
        }
        let v = ws.vel[i];
        let a = ws.acc0[i];
        ws.a0_c[i] = a.linear + a.angular.cross(&rc) + v.angular.cross(&v.point_velocity(&rc));
        ws.eps0[i] = r.tr_mul(&a.angular);
    }
}

/// Number of leading bodies that form a chain from the world in body order (body 0 is a
/// root, each next body's parent is the previous one). The ancestor columns of such a body
/// are all columns up to and including its own.
#[inline]
pub(crate) fn chain_prefix(model: &Model) -> usize {
    model
        .bodies
        .iter()
        .enumerate()
        .take_while(|(i, b)| match b.parent {
            None => *i == 0,
            Some(p) => p.0 + 1 == *i,
        })
        .count()
}

/// Jacobian $W_P$ (3 × nu, world axes) of the body point that is at world position `point`:
/// $v_P = W_P\\, u$. Non-ancestor columns are set to zero. Precondition: current positions.
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]), `body` is not one of its bodies or `out`
/// has fewer than nu columns.
#[track_caller]
pub fn point_jacobian(
    model: &Model,
    ws: &Workspace,
    body: BodyId,
    point: &Vec3,
    out: &mut Matrix3xX<f64>,
) {
    ws.assert_tree(model);
    out.fill(0.0);
    let r = point - ws.origin;
    for_each_ancestor_column(model, body, |k| {
        out.set_column(k, &col(ws, k).point_velocity(&r))
    });
}

/// Velocity-product acceleration of a body point at world position `point`: its acceleration
/// at $\dot u = 0$ (world axes). Precondition: current kinematics.
///
/// # Panics
///
/// If `body` is not one of the workspace's bodies.
pub fn point_bias_acceleration(ws: &Workspace, body: BodyId, point: &Vec3) -> Vec3 {
    let r = point - ws.origin;
    let v = ws.vel[body.0];
    let a = ws.acc0[body.0];
    a.linear + a.angular.cross(&r) + v.angular.cross(&v.point_velocity(&r))
}

/// Angular-velocity Jacobian of a frame in the frame's own axes (3 × nu):
/// $\omega_F = W_{\omega,F}\\,u$. Zero for a world-fixed frame. Precondition: current positions.
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]), `frame` is not one of its frames or
/// `out` has fewer than nu columns.
#[track_caller]
pub fn frame_angular_jacobian(
    model: &Model,
    ws: &Workspace,
    frame: FrameId,
    out: &mut Matrix3xX<f64>,
) {
    ws.assert_tree(model);
    out.fill(0.0);
    let f = model.frame(frame);
    if let Some(b) = f.body {
        let r = ws.pose[b.0].rotation * f.placement.rotation;
        for_each_ancestor_column(model, b, |k| {
            out.set_column(k, &r.tr_mul(&col(ws, k).angular))
        });
    }
}

/// Mass matrix assembled from the structural matrices,
/// $M = \sum_i W_{C,i}^T m_i W_{C,i} + W_{\omega,i}^T J_i W_{\omega,i}$ (the paper's
/// definition after eq. (17)). $O(n_b\\, n_u^2)$: a check on [`crba`](crate::dynamics::crba),
/// not a fast path. Precondition: [`update_structural`].
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]) or `out` is not nu × nu.
#[track_caller]
pub fn assemble_mass_matrix(model: &Model, ws: &Workspace, out: &mut DMatrix<f64>) {
    ws.assert_tree(model);
    out.fill(0.0);
    for (i, b) in model.bodies.iter().enumerate() {
        let wc = &ws.w_c[i];
        let wo = &ws.w_omega[i];
        *out += wc.tr_mul(wc) * b.inertia.mass + wo.tr_mul(&(b.inertia.inertia * wo));
    }
}

/// Bias assembled from the structural matrices without external forces,
/// $h = \sum_i W_{C,i}^T m_i (a^0_{C_i} - \mathbf g) + W_{\omega,i}^T (J_i \varepsilon^0_i + \omega_i \times J_i \omega_i)$.
/// Precondition: [`update_structural`] after [`update_kinematics`](crate::kinematics::update_kinematics).
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]) or `out` does not have length nu.
#[track_caller]
pub fn assemble_bias(model: &Model, ws: &Workspace, out: &mut DVector<f64>) {
    ws.assert_tree(model);
    out.fill(0.0);
    for (i, b) in model.bodies.iter().enumerate() {
        let j = &b.inertia.inertia;
        let w = ws.pose[i].rotation.tr_mul(&ws.vel[i].angular);
        let lin = (ws.a0_c[i] - model.gravity) * b.inertia.mass;
        let ang = j * ws.eps0[i] + w.cross(&(j * w));
        *out += ws.w_c[i].tr_mul(&lin) + ws.w_omega[i].tr_mul(&ang);
    }
}

/// Acceleration (world) of the body point at world position `point` for joint accelerations
/// `udot`: $a_P = W_P \dot u + a^0_P$. Precondition: current kinematics.
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]), `body` is not one of its bodies or
/// `udot` is shorter than nu.
#[track_caller]
pub fn point_acceleration(
    model: &Model,
    ws: &Workspace,
    body: BodyId,
    point: &Vec3,
    udot: &[f64],
) -> Vec3 {
    ws.assert_tree(model);
    let r = point - ws.origin;
    let mut a = point_bias_acceleration(ws, body, point);
    for_each_ancestor_column(model, body, |k| {
        a += col(ws, k).point_velocity(&r) * udot[k]
    });
    a
}
