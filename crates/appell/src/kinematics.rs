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
    Mat3, Motion, SpatialInertia, Transform, Vec3, axis_angle_sc, rot_zyx_sc, rotate_symmetric,
};
use crate::workspace::Workspace;

/// Poses, Jacobian columns, world inertias and centres of mass at `q` (no velocities).
///
/// Preconditions: `q.len() == model.nq()`, finite; a workspace of the model's sizes
/// ([`DynamicsError::WorkspaceMismatch`] otherwise). Allocation-free.
pub fn update_positions(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<(), DynamicsError> {
    ws.check_tree(model)?;
    positions_fitted(model, ws, q)
}

/// [`update_positions`] on a workspace known to fit the model (its caller checked).
pub(crate) fn positions_fitted(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
) -> Result<(), DynamicsError> {
    check_input("q", q, model.nq())?;
    positions_pass(model, ws, q);
    Ok(())
}

/// Positions plus spatial velocities $v_i$, velocity-product accelerations $c_i$ and the
/// accumulated $a^0_i = a^0_\lambda + c_i$ (the spatial accelerations at $\dot u = 0$
/// without gravity).
///
/// Preconditions: `q.len() == model.nq()`, `u.len() == model.nu()`, finite; a workspace of
/// the model's sizes ([`DynamicsError::WorkspaceMismatch`] otherwise). Allocation-free.
pub fn update_kinematics(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    u: &[f64],
) -> Result<(), DynamicsError> {
    ws.check_tree(model)?;
    kinematics_fitted(model, ws, q, u)
}

/// [`update_kinematics`] on a workspace known to fit the model (its caller checked).
pub(crate) fn kinematics_fitted(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    u: &[f64],
) -> Result<(), DynamicsError> {
    check_input("q", q, model.nq())?;
    check_input("u", u, model.nu())?;
    positions_pass(model, ws, q);
    velocities_pass(model, ws, u);
    Ok(())
}

/// `r` times the rotation by the angle with sine `s`, cosine `c` about coordinate axis `a`
/// (0, 1, 2: x, y, z): column `a` stays, the two others (in cyclic order after `a`) turn.
#[inline]
fn turn_columns(r: &Mat3, a: usize, s: f64, c: f64) -> Mat3 {
    // For axis a with cyclic successors (b, d): col_b' = c col_b + s col_d,
    // col_d' = c col_d - s col_b. One arm per axis, with fixed column indices: a copy of `r`
    // with two columns overwritten at run-time indices went through memory, and its wide
    // loads straddled the narrower stores that had just written `r` (a store-forwarding
    // stall, which a libm call in front of it used to hide).
    let turn = |u: Vec3, w: Vec3| (u * c + w * s, w * c - u * s);
    let (x, y, z) = (r.column(0).into(), r.column(1).into(), r.column(2).into());
    let cols = match a {
        0 => {
            let (y, z) = turn(y, z);
            [x, y, z]
        }
        1 => {
            let (z, x) = turn(z, x);
            [x, y, z]
        }
        _ => {
            let (x, y) = turn(x, y);
            [x, y, z]
        }
    };
    Mat3::from_columns(&cols)
}

/// Stores `c` as Jacobian column `k` (angular rows first).
#[inline]
fn set_column(jac: &mut [f64], k: usize, c: &Motion) {
    let dst = &mut jac[6 * k..6 * k + 6];
    dst[..3].copy_from_slice(c.angular.as_slice());
    dst[3..].copy_from_slice(c.linear.as_slice());
}

/// Jacobian column `k` as a motion.
#[inline]
pub(crate) fn column(jac: &[f64], k: usize) -> Motion {
    let c = &jac[6 * k..6 * k + 6];
    Motion::new(Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5]))
}

fn positions_pass(model: &Model, ws: &mut Workspace, q: &[f64]) {
    // Every joint angle's sine and cosine in one batch.
    let n = model.plan.angles.len();
    for (a, &k) in ws.angles[..n].iter_mut().zip(&model.plan.angles) {
        *a = q[k];
    }
    crate::trig::sin_cos(&ws.angles[..n], &mut ws.sines[..n], &mut ws.cosines[..n]);
    let (sines, cosines) = (&ws.sines[..n], &ws.cosines[..n]);
    // The sines and cosines of the three Cardan angles from batch index `a` on.
    let cardan = |a: usize| {
        rot_zyx_sc(
            [sines[a], sines[a + 1], sines[a + 2]],
            [cosines[a], cosines[a + 1], cosines[a + 2]],
        )
    };
    let jac = ws.jac.as_mut_slice();
    for (i, b) in model.bodies.iter().enumerate() {
        let plan = model.plan.bodies[i];
        let j = &b.joint;
        // Joint frame in world axes: parent pose ∘ placement.
        let (rp, tp) = match b.parent {
            Some(p) => {
                let pp = &ws.pose[p.0];
                let r = if plan.plain_placement {
                    pp.rotation
                } else {
                    pp.rotation * j.placement.rotation
                };
                (r, pp.rotation * j.placement.translation + pp.translation)
            }
            None => (j.placement.rotation, j.placement.translation),
        };
        let qj = &q[j.q_index..j.q_index + j.nq()];
        let k = j.u_index;
        // Child pose, and the Jacobian columns: a rotation axis w through the child origin
        // gives (w, (t - origin) × w).
        let pose = match j.kind {
            JointKind::Revolute { axis } => {
                let (sn, cs) = (sines[plan.angle], cosines[plan.angle]);
                let (r, w) = match plan.coordinate_axis {
                    Some((a, neg)) => {
                        let (s, w) = if neg {
                            (-sn, -rp.column(a))
                        } else {
                            (sn, rp.column(a).into_owned())
                        };
                        (turn_columns(&rp, a, s, cs), w)
                    }
                    None => (rp * axis_angle_sc(&axis, sn, cs), rp * axis),
                };
                if i == 0 {
                    ws.origin = tp;
                }
                set_column(jac, k, &Motion::new(w, (tp - ws.origin).cross(&w)));
                Transform::new(r, tp)
            }
            JointKind::Prismatic { axis } => {
                let d = rp * axis;
                let t = tp + d * qj[0];
                if i == 0 {
                    ws.origin = t;
                }
                set_column(jac, k, &Motion::new(Vec3::zeros(), d));
                Transform::new(rp, t)
            }
            JointKind::Spherical => {
                let r = rp * cardan(plan.angle);
                if i == 0 {
                    ws.origin = tp;
                }
                let t = tp - ws.origin;
                for a in 0..3 {
                    let w = r.column(a).into_owned();
                    set_column(jac, k + a, &Motion::new(w, t.cross(&w)));
                }
                Transform::new(r, tp)
            }
            JointKind::Free => {
                let (rj, p) = (cardan(plan.angle), Vec3::new(qj[0], qj[1], qj[2]));
                // A floating base placed without rotation: the joint frame is the world's.
                let (r, t) = if b.parent.is_none() && plan.plain_placement {
                    (rj, p + tp)
                } else {
                    (rp * rj, rp * p + tp)
                };
                if i == 0 {
                    ws.origin = t;
                }
                let tw = t - ws.origin;
                // Linear speeds in joint-frame axes (the parent's, rotated by the
                // placement): columns (0, rp e_a); angular speeds in child axes.
                for a in 0..3 {
                    set_column(jac, k + a, &Motion::new(Vec3::zeros(), rp.column(a).into()));
                    let w = r.column(a).into_owned();
                    set_column(jac, k + 3 + a, &Motion::new(w, tw.cross(&w)));
                }
                Transform::new(r, t)
            }
            JointKind::Fixed => {
                if i == 0 {
                    ws.origin = tp;
                }
                Transform::new(rp, tp)
            }
        };
        ws.pose[i] = pose;
        let inertia = &b.inertia;
        let com = if plan.com_at_origin {
            pose.translation
        } else {
            pose.act_point(&inertia.com)
        };
        ws.com_w[i] = com;
        ws.inertia_w[i] = if plan.massless {
            SpatialInertia::default()
        } else {
            let jw = if plan.diagonal_inertia {
                rotate_diagonal(&pose.rotation, &inertia.inertia.diagonal())
            } else {
                rotate_symmetric(&pose.rotation, &inertia.inertia)
            };
            SpatialInertia::from_com(inertia.mass, &(com - ws.origin), &jw)
        };
    }
}

/// $R\\,\mathrm{diag}(d)\\,R^T$ (only the upper triangle is computed; exactly symmetric).
#[inline]
fn rotate_diagonal(r: &Mat3, d: &Vec3) -> Mat3 {
    let rd = Mat3::from_columns(&[r.column(0) * d.x, r.column(1) * d.y, r.column(2) * d.z]);
    let e = |i: usize, j: usize| {
        rd[(i, 0)] * r[(j, 0)] + rd[(i, 1)] * r[(j, 1)] + rd[(i, 2)] * r[(j, 2)]
    };
    let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// Velocities and velocity-product accelerations on the stored Jacobian.
fn velocities_pass(model: &Model, ws: &mut Workspace, u: &[f64]) {
    let jac = ws.jac.as_slice();
    for (i, b) in model.bodies.iter().enumerate() {
        let j = &b.joint;
        let k0 = j.u_index;
        let cols = &jac[6 * k0..6 * (k0 + j.nu())];
        let uj = &u[k0..k0 + j.nu()];
        let joint_velocity = |cols: &[f64], uj: &[f64]| {
            let mut vj = Motion::zero();
            for (c, &x) in cols.chunks_exact(6).zip(uj) {
                vj +=
                    Motion::new(Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5])).scale(x);
            }
            vj
        };
        let (vj, extra) = match j.kind {
            // The free joint's linear speeds are in the joint frame, fixed in the parent:
            // their column (0, R_P ṗ) turns with the child's angular velocity ω relative
            // to the parent, the term (0, -ω × R_P ṗ) of c.
            JointKind::Free => {
                let lin = joint_velocity(&cols[..18], &uj[..3]);
                let ang = joint_velocity(&cols[18..], &uj[3..]);
                let extra = Motion::new(Vec3::zeros(), -ang.angular.cross(&lin.linear));
                (lin + ang, Some(extra))
            }
            _ => (joint_velocity(cols, uj), None),
        };
        let (v_parent, a_parent) = match b.parent {
            Some(p) => (ws.vel[p.0], ws.acc0[p.0]),
            None => (Motion::zero(), Motion::zero()),
        };
        let v = v_parent + vj;
        ws.vel[i] = v;
        let mut c = v.cross_motion(&vj);
        if let Some(e) = extra {
            c += e;
        }
        ws.bias_acc[i] = c;
        ws.acc0[i] = a_parent + c;
    }
}

/// World pose of a frame, from the body poses of the last kinematics update.
///
/// # Panics
///
/// If `ws` does not fit `model` ([`Workspace::check_sizes`]) or `frame` is not one of its
/// frames.
#[track_caller]
pub fn frame_pose(model: &Model, ws: &Workspace, frame: crate::FrameId) -> Transform {
    ws.assert_tree(model);
    let f = model.frame(frame);
    match f.body {
        Some(b) => ws.pose[b.0].compose(&f.placement),
        None => f.placement,
    }
}

/// Velocities and velocity-product accelerations for joint velocities `u` on the positions of
/// the last [`update_positions`] (which it does not repeat): the second half of
/// [`update_kinematics`], used when the velocities are known only after the positions (the
/// pseudo-velocity map $u = G(q) v + g$). A workspace that does not fit the model gives
/// [`DynamicsError::WorkspaceMismatch`]. Allocation-free.
pub fn update_velocities(
    model: &Model,
    ws: &mut Workspace,
    u: &[f64],
) -> Result<(), DynamicsError> {
    ws.check_tree(model)?;
    velocities_fitted(model, ws, u)
}

/// [`update_velocities`] on a workspace known to fit the model (its caller checked).
pub(crate) fn velocities_fitted(
    model: &Model,
    ws: &mut Workspace,
    u: &[f64],
) -> Result<(), DynamicsError> {
    check_input("u", u, model.nu())?;
    velocities_pass(model, ws, u);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Inertia, ModelBuilder, WORLD};
    use approx::assert_relative_eq;

    /// One workspace serves every model of its sizes: the evaluation plan lives in the model.
    /// Two chains of the same shape, one with a massless middle body, a diagonal inertia and
    /// coordinate axes, the other with none of these, give through one workspace the mass
    /// matrices and biases that fresh workspaces give.
    #[test]
    fn one_workspace_serves_models_of_the_same_sizes() {
        let chain = |special: bool| {
            let mut b = ModelBuilder::new();
            let full = Inertia::new(
                2.0,
                Vec3::new(0.1, 0.2, 0.0),
                crate::Mat3::new(0.5, 0.1, 0.0, 0.1, 0.4, 0.05, 0.0, 0.05, 0.3),
            );
            let (mid, axis) = if special {
                (Inertia::zero(), Vec3::y())
            } else {
                (full, Vec3::new(0.0, 0.6, 0.8))
            };
            b.body("a", full).body("b", mid).body("c", full);
            let p = Transform::from_xyz_rpy(Vec3::new(0.3, 0.0, 0.1), Vec3::new(0.1, 0.2, 0.0));
            b.joint("a", JointKind::Free, WORLD, "a", p);
            b.joint("b", JointKind::Revolute { axis }, "a", "b", p);
            b.joint("c", JointKind::Revolute { axis: Vec3::z() }, "b", "c", p);
            b.build().expect("model")
        };
        let (m1, m2) = (chain(true), chain(false));
        assert_ne!(m1.plan, m2.plan);
        let q: Vec<f64> = (0..m1.nq()).map(|i| 0.2 * (i as f64 + 1.0)).collect();
        let u: Vec<f64> = (0..m1.nu()).map(|i| 0.3 - 0.1 * i as f64).collect();
        let mut shared = Workspace::new(&m1);
        for m in [&m1, &m2, &m1] {
            let mut fresh = Workspace::new(m);
            let want = crate::dynamics::mass_matrix(m, &mut fresh, &q)
                .unwrap()
                .clone();
            let got = crate::dynamics::mass_matrix(m, &mut shared, &q).unwrap();
            assert_eq!(*got, want);
            let want = crate::dynamics::bias(m, &mut fresh, &q, &u)
                .unwrap()
                .clone();
            let got = crate::dynamics::bias(m, &mut shared, &q, &u).unwrap();
            assert_eq!(*got, want);
        }
    }

    /// The specialised joint paths (coordinate-axis revolutes, rotated placements, free and
    /// spherical joints below other bodies, a massless body) give the poses and Jacobian
    /// columns of the definition: pose = parent ∘ placement ∘ X_J(q), column = world
    /// motion of the child for unit joint velocity, by finite differences of the poses.
    #[test]
    fn specialised_paths_match_the_definition() {
        let mut b = ModelBuilder::new();
        let place = |x: f64, roll: f64| {
            Transform::from_xyz_rpy(Vec3::new(x, 0.2, -0.1), Vec3::new(roll, -0.3, 0.4))
        };
        let body = |m: f64| Inertia::diagonal(m, Vec3::new(0.1, 0.0, 0.05), 0.3, 0.4, 0.5);
        b.body("base", body(5.0));
        b.joint("base", JointKind::Free, WORLD, "base", place(0.5, 0.2));
        let joints = [
            ("rx", JointKind::Revolute { axis: Vec3::x() }, "base"),
            ("rny", JointKind::Revolute { axis: -Vec3::y() }, "rx"),
            ("rz", JointKind::Revolute { axis: Vec3::z() }, "rny"),
            (
                "rg",
                JointKind::Revolute {
                    axis: Vec3::new(0.6, 0.0, 0.8),
                },
                "rz",
            ),
            ("sph", JointKind::Spherical, "rg"),
            (
                "pr",
                JointKind::Prismatic {
                    axis: Vec3::new(0.0, 0.6, 0.8),
                },
                "sph",
            ),
            ("fr", JointKind::Free, "pr"),
        ];
        for (n, (name, kind, parent)) in joints.iter().enumerate() {
            let m = if *name == "rz" { 0.0 } else { 1.0 + n as f64 };
            b.body(*name, if m == 0.0 { Inertia::zero() } else { body(m) });
            let p = if n % 2 == 0 {
                place(0.3, 0.1 * n as f64)
            } else {
                Transform::from_translation(Vec3::new(0.2, -0.1, 0.3))
            };
            b.joint(*name, *kind, *parent, *name, p);
        }
        let model = b.build().expect("model");
        let mut ws = Workspace::new(&model);
        assert!(
            model.plan.bodies[3].massless
                && model.plan.bodies[2].coordinate_axis == Some((1, true))
        );
        // The batch of angles: the base's Cardan angles, four revolutes, the spherical
        // joint's angles and the last free joint's; not the displacement nor positions.
        let angles: Vec<usize> = (3..13).chain(17..20).collect();
        assert_eq!(model.plan.angles, angles);
        let q: Vec<f64> = (0..model.nq())
            .map(|i| 0.3 * (i as f64 + 1.0).sin())
            .collect();
        update_positions(&model, &mut ws, &q).unwrap();
        let poses = |q: &[f64]| {
            let mut out: Vec<Transform> = Vec::new();
            for bd in &model.bodies {
                let j = &bd.joint;
                let local = j
                    .placement
                    .compose(&j.kind.transform(&q[j.q_index..j.q_index + j.nq()]));
                out.push(match bd.parent {
                    Some(p) => out[p.0].compose(&local),
                    None => local,
                });
            }
            out
        };
        let reference = poses(&q);
        for (i, x) in reference.iter().enumerate() {
            assert_relative_eq!(ws.pose[i].rotation, x.rotation, epsilon = 1e-14);
            assert_relative_eq!(ws.pose[i].translation, x.translation, epsilon = 1e-14);
        }
        // Column k: world angular velocity and the velocity of the body point at the
        // reference origin, for u = e_k (q_dot = H(q) e_k; H = I here but for the angle
        // rates, which `q_dot` supplies).
        let h = 1e-6;
        for k in 0..model.nu() {
            let i = model.u_body[k].0;
            let mut u = vec![0.0; model.nu()];
            u[k] = 1.0;
            let mut qd = vec![0.0; model.nq()];
            for bd in &model.bodies {
                let j = &bd.joint;
                let (a, b) = (j.q_index, j.q_index + j.nq());
                let (c, d) = (j.u_index, j.u_index + j.nu());
                j.kind.q_dot(&q[a..b], &u[c..d], &mut qd[a..b]).unwrap();
            }
            let step = |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(x, v)| x + s * v).collect() };
            let (xp, xm) = (poses(&step(h))[i], poses(&step(-h))[i]);
            let rdot = (xp.rotation - xm.rotation) / (2.0 * h);
            let tdot = (xp.translation - xm.translation) / (2.0 * h);
            let wx = rdot * reference[i].rotation.transpose();
            let w = Vec3::new(wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]);
            let v_origin = tdot + w.cross(&(ws.origin - reference[i].translation));
            let col = column(ws.jac.as_slice(), k);
            assert_relative_eq!(col.angular, w, epsilon = 1e-8);
            assert_relative_eq!(col.linear, v_origin, epsilon = 1e-8);
        }
    }

    #[test]
    fn turned_columns_are_coordinate_rotations() {
        let r = crate::spatial::rot_zyx(0.3, -0.5, 1.1);
        let (s, c) = 0.7f64.sin_cos();
        for a in 0..3 {
            let e = Vec3::ith(a, 1.0);
            assert_relative_eq!(
                turn_columns(&r, a, s, c),
                r * crate::spatial::axis_angle(&e, 0.7),
                epsilon = 1e-15
            );
        }
    }
}
