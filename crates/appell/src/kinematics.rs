//! Forward kinematics: poses, joint Jacobian, velocities and velocity-product accelerations.
//!
//! For body $i$ with parent $\lambda(i)$, joint placement $X_{P,i}$ and joint motion
//! $X_J(q_i)$, the world pose is ${}^0X_i = {}^0X_{\lambda} X_{P,i} X_J(q_i)$. With the
//! joint's motion subspace $S_i$ (child axes) the world-axes Jacobian columns are
//! $J_i = {}^0X_i S_i$, the spatial velocity is $v_i = v_\lambda + J_i u_i$ and the
//! velocity-product acceleration is
//! $$c_i = \dot J_i u_i = v_i \times (J_i u_i) + {}^0X_i\\, \mathring S_i u_i ,$$
//! so that the spatial acceleration is $a_i = a_\lambda + J_i \dot u_i + c_i$
//! (Featherstone 2008, §3.5, written in world axes).

use crate::error::{DynamicsError, check_input};
use crate::joint::JointKind;
use crate::model::Model;
use crate::spatial::{
    Mat3, Motion, SpatialInertia, Transform, Vec3, axis_angle_sc, rotate_symmetric,
};
use crate::workspace::Workspace;

/// Poses, Jacobian columns, world inertias and centres of mass at `q` (no velocities).
///
/// Preconditions: `q.len() == model.nq()`, finite. Allocation-free.
pub fn update_positions(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<(), DynamicsError> {
    check_input("q", q, model.nq())?;
    positions_pass(model, ws, q, None);
    Ok(())
}

/// Positions plus spatial velocities $v_i$, velocity-product accelerations $c_i$ and the
/// accumulated $a^0_i = a^0_\lambda + c_i$ (the spatial accelerations at $\dot u = 0$
/// without gravity).
///
/// Preconditions: `q.len() == model.nq()`, `u.len() == model.nu()`, finite. Allocation-free.
pub fn update_kinematics(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    u: &[f64],
) -> Result<(), DynamicsError> {
    check_input("q", q, model.nq())?;
    check_input("u", u, model.nu())?;
    positions_pass(model, ws, q, Some(u));
    Ok(())
}

fn positions_pass(model: &Model, ws: &mut Workspace, q: &[f64], u: Option<&[f64]>) {
    let mut s = [Motion::zero(); 6];
    for (i, b) in model.bodies.iter().enumerate() {
        let j = &b.joint;
        let parent = b.parent.map(|p| p.0);
        // Joint rotation, pose and world-axes Jacobian columns. One-dof joints are
        // specialised: no 3x3 product for the joint motion, one column.
        let (pose, vj, rj) = match j.kind {
            JointKind::Revolute { axis } => {
                let (sn, cs) = q[j.q_index].sin_cos();
                let rj = axis_angle_sc(&axis, sn, cs);
                let pose = compose_rotation(parent.map(|p| &ws.pose[p]), &j.placement, &rj);
                if i == 0 {
                    ws.origin = pose.translation;
                }
                let w = pose.rotation * axis;
                let c = Motion::new(w, (pose.translation - ws.origin).cross(&w));
                let vj = write_column(ws, j.u_index, &c, u);
                (pose, vj, rj)
            }
            JointKind::Prismatic { axis } => {
                let pose_joint = match parent {
                    Some(p) => ws.pose[p].compose(&j.placement),
                    None => j.placement,
                };
                let d = pose_joint.rotation * axis;
                let pose = Transform::new(
                    pose_joint.rotation,
                    pose_joint.translation + d * q[j.q_index],
                );
                if i == 0 {
                    ws.origin = pose.translation;
                }
                let c = Motion::new(Vec3::zeros(), d);
                let vj = write_column(ws, j.u_index, &c, u);
                (pose, vj, Mat3::identity())
            }
            _ => {
                let xj = j.kind.transform(&q[j.q_index..j.q_index + j.nq()]);
                let local = j.placement.compose(&xj);
                let pose = match parent {
                    Some(p) => ws.pose[p].compose(&local),
                    None => local,
                };
                if i == 0 {
                    ws.origin = pose.translation;
                }
                let xw = Transform::new(pose.rotation, pose.translation - ws.origin);
                j.kind.motion_subspace(&xj.rotation, &mut s);
                let mut vj = Motion::zero();
                for (k, col) in s.iter().take(j.nu()).enumerate() {
                    vj += write_column(ws, j.u_index + k, &xw.act_motion(col), u);
                }
                (pose, vj, xj.rotation)
            }
        };
        ws.pose[i] = pose;
        let inertia = &b.inertia;
        let r = pose.rotation;
        let com = pose.act_point(&inertia.com);
        ws.com_w[i] = com;
        ws.inertia_w[i] = SpatialInertia::from_com(
            inertia.mass,
            &(com - ws.origin),
            &rotate_symmetric(&r, &inertia.inertia),
        );
        if let Some(u) = u {
            let (v_parent, a_parent) = match parent {
                Some(p) => (ws.vel[p], ws.acc0[p]),
                None => (Motion::zero(), Motion::zero()),
            };
            let v = v_parent + vj;
            ws.vel[i] = v;
            let mut c = v.cross_motion(&vj);
            if let JointKind::Free = j.kind {
                let cj = j.kind.bias(&rj, &u[j.u_index..j.u_index + j.nu()]);
                let xw = Transform::new(pose.rotation, pose.translation - ws.origin);
                c += xw.act_motion(&cj);
            }
            ws.bias_acc[i] = c;
            ws.acc0[i] = a_parent + c;
        }
    }
}

/// Pose of a joint's child frame, `parent ∘ placement ∘ (rj, 0)`, for a joint with a pure
/// rotation `rj`.
#[inline]
fn compose_rotation(parent: Option<&Transform>, placement: &Transform, rj: &Mat3) -> Transform {
    let r_local = placement.rotation * rj;
    match parent {
        Some(p) => Transform::new(
            p.rotation * r_local,
            p.rotation * placement.translation + p.translation,
        ),
        None => Transform::new(r_local, placement.translation),
    }
}

/// Stores Jacobian column `idx`; returns its contribution `c u_idx` to the joint velocity.
#[inline]
fn write_column(ws: &mut Workspace, idx: usize, c: &Motion, u: Option<&[f64]>) -> Motion {
    let mut dst = ws.jac.column_mut(idx);
    dst.fixed_rows_mut::<3>(0).copy_from(&c.angular);
    dst.fixed_rows_mut::<3>(3).copy_from(&c.linear);
    match u {
        Some(u) => c.scale(u[idx]),
        None => Motion::zero(),
    }
}

/// World pose of a frame, from the body poses of the last kinematics update.
pub fn frame_pose(model: &Model, ws: &Workspace, frame: crate::FrameId) -> Transform {
    let f = model.frame(frame);
    match f.body {
        Some(b) => ws.pose[b.0].compose(&f.placement),
        None => f.placement,
    }
}

/// Velocities and velocity-product accelerations for joint velocities `u` on the positions of
/// the last [`update_positions`] (which it does not repeat): the second half of
/// [`update_kinematics`], used when the velocities are known only after the positions (the
/// pseudo-velocity map $u = G(q) v + g$). Allocation-free.
pub fn update_velocities(
    model: &Model,
    ws: &mut Workspace,
    u: &[f64],
) -> Result<(), DynamicsError> {
    check_input("u", u, model.nu())?;
    for (i, b) in model.bodies.iter().enumerate() {
        let j = &b.joint;
        let mut vj = Motion::zero();
        for k in j.u_index..j.u_index + j.nu() {
            let c = ws.jac.column(k);
            vj += Motion::new(
                crate::spatial::Vec3::new(c[0], c[1], c[2]),
                crate::spatial::Vec3::new(c[3], c[4], c[5]),
            )
            .scale(u[k]);
        }
        let (v_parent, a_parent, parent_pose) = match b.parent {
            Some(p) => (ws.vel[p.0], ws.acc0[p.0], ws.pose[p.0]),
            None => (Motion::zero(), Motion::zero(), Transform::identity()),
        };
        let v = v_parent + vj;
        ws.vel[i] = v;
        let mut c = v.cross_motion(&vj);
        if let crate::JointKind::Free = j.kind {
            let pose = ws.pose[i];
            let r_joint = parent_pose
                .compose(&j.placement)
                .rotation
                .tr_mul(&pose.rotation);
            let cj = j.kind.bias(&r_joint, &u[j.u_index..j.u_index + j.nu()]);
            c += Transform::new(pose.rotation, pose.translation - ws.origin).act_motion(&cj);
        }
        ws.bias_acc[i] = c;
        ws.acc0[i] = a_parent + c;
    }
    Ok(())
}
