//! Joint kinds: their coordinates, velocities, motion subspaces and kinematic equations.
//!
//! A joint connects a parent body to a child body. Its *joint frame* is fixed in the parent
//! (the joint's placement); the child frame coincides with the joint frame at zero
//! coordinates and moves relative to it as the coordinates change.

use crate::spatial::{Mat3, Motion, Transform, Vec3, axis_angle, rot_zyx};

/// Below this $|\cos\beta|$ a Cardan-angle joint is reported as singular.
pub const CARDAN_COS_MIN: f64 = 1e-8;

/// The kind of a joint, with its parameters.
///
/// | kind | `q` | `u` (joint velocities) |
/// |---|---|---|
/// | `Fixed` | — | — |
/// | `Revolute` (hinge) | angle θ | $\dot\theta$ |
/// | `Prismatic` | displacement $s$ | $\dot s$ |
/// | `Spherical` (pin) | Cardan angles α, β, γ, $R = R_z(\gamma)R_y(\beta)R_x(\alpha)$ | relative angular velocity in the child frame |
/// | `Free` | $X, Y, Z, \alpha, \beta, \gamma$ | $\dot X, \dot Y, \dot Z$ (parent axes), $\omega_x, \omega_y, \omega_z$ (child axes) |
///
/// The free joint's coordinates and speeds are the paper's six independent speeds
/// $\dot X, \dot Y, \dot Z, \omega_x, \omega_y, \omega_z$ of a vehicle frame.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum JointKind {
    /// Rigid connection (the child is merged into its parent for dynamics).
    Fixed,
    /// Rotation about `axis` (joint-frame coordinates; normalised when the model is built).
    Revolute {
        /// Rotation axis.
        axis: Vec3,
    },
    /// Translation along `axis` (joint-frame coordinates; normalised when the model is built).
    Prismatic {
        /// Translation axis.
        axis: Vec3,
    },
    /// Ball joint with Cardan-angle coordinates.
    Spherical,
    /// Six degrees of freedom: position and Cardan angles.
    Free,
}

impl JointKind {
    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        match self {
            Self::Fixed => 0,
            Self::Revolute { .. } | Self::Prismatic { .. } => 1,
            Self::Spherical => 3,
            Self::Free => 6,
        }
    }
    /// Number of velocities.
    pub fn nu(&self) -> usize {
        self.nq()
    }
    /// Short name of the kind (`"revolute"`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Revolute { .. } => "revolute",
            Self::Prismatic { .. } => "prismatic",
            Self::Spherical => "spherical",
            Self::Free => "free",
        }
    }
    /// Suffixes of the coordinate names (empty for one-coordinate joints, whose coordinate
    /// carries the joint's name).
    pub fn q_suffixes(&self) -> &'static [&'static str] {
        match self {
            Self::Spherical => &["roll", "pitch", "yaw"],
            Self::Free => &["x", "y", "z", "roll", "pitch", "yaw"],
            _ => &[],
        }
    }
    /// Suffixes of the velocity names.
    pub fn u_suffixes(&self) -> &'static [&'static str] {
        match self {
            Self::Spherical => &["wx", "wy", "wz"],
            Self::Free => &["vx", "vy", "vz", "wx", "wy", "wz"],
            _ => &[],
        }
    }

    /// Pose of the child frame in the joint frame at coordinates `q` (length [`nq`](Self::nq);
    /// entries beyond it are ignored).
    ///
    /// # Panics
    /// If `q` is shorter than [`nq`](Self::nq). This is the kernel of the positions pass, so
    /// the length is the caller's to guarantee; [`Model`](crate::Model)'s functions check it
    /// and return [`DynamicsError::Dimension`](crate::DynamicsError::Dimension).
    #[inline]
    pub fn transform(&self, q: &[f64]) -> Transform {
        match self {
            Self::Fixed => Transform::identity(),
            Self::Revolute { axis } => Transform::new(axis_angle(axis, q[0]), Vec3::zeros()),
            Self::Prismatic { axis } => Transform::from_translation(axis * q[0]),
            Self::Spherical => Transform::new(rot_zyx(q[0], q[1], q[2]), Vec3::zeros()),
            Self::Free => Transform::new(rot_zyx(q[3], q[4], q[5]), Vec3::new(q[0], q[1], q[2])),
        }
    }

    /// Motion-subspace columns $S$ in child-frame coordinates (about the child origin): the
    /// child's velocity relative to the parent is $v_J = S u$. `r` is the joint's rotation
    /// (from [`transform`](Self::transform)); it enters only for the free joint, whose linear
    /// speeds are in parent axes. Writes `nu` columns into `out`.
    #[inline]
    pub fn motion_subspace(&self, r: &Mat3, out: &mut [Motion; 6]) {
        match self {
            Self::Fixed => {}
            Self::Revolute { axis } => out[0] = Motion::new(*axis, Vec3::zeros()),
            Self::Prismatic { axis } => out[0] = Motion::new(Vec3::zeros(), *axis),
            Self::Spherical => {
                for (k, col) in out.iter_mut().take(3).enumerate() {
                    *col = Motion::new(Vec3::ith(k, 1.0), Vec3::zeros());
                }
            }
            Self::Free => {
                let rt = r.transpose();
                for k in 0..3 {
                    out[k] = Motion::new(Vec3::zeros(), rt.column(k).into_owned());
                    out[k + 3] = Motion::new(Vec3::ith(k, 1.0), Vec3::zeros());
                }
            }
        }
    }

    /// Velocity-product term $c_J = \mathring{S} u$ of the joint (child coordinates): the
    /// apparent derivative of the motion subspace. Nonzero only for the free joint, where
    /// $c_J = (0, -\omega \times R^T \dot p)$.
    #[inline]
    pub fn bias(&self, r: &Mat3, u: &[f64]) -> Motion {
        match self {
            Self::Free => {
                let w = Vec3::new(u[3], u[4], u[5]);
                let v = r.transpose() * Vec3::new(u[0], u[1], u[2]);
                Motion::new(Vec3::zeros(), -w.cross(&v))
            }
            _ => Motion::zero(),
        }
    }

    /// Kinematic equation $\dot q = H(q) u$. For Cardan angles with $R = R_z R_y R_x$ and
    /// child-axis angular velocity $\omega$:
    /// $$\dot\alpha = \omega_x + \tan\beta(\sin\alpha\\,\omega_y + \cos\alpha\\,\omega_z),\quad
    ///   \dot\beta = \cos\alpha\\,\omega_y - \sin\alpha\\,\omega_z,\quad
    ///   \dot\gamma = (\sin\alpha\\,\omega_y + \cos\alpha\\,\omega_z)/\cos\beta.$$
    /// Returns `Err(pitch)` when $|\cos\beta| <$ [`CARDAN_COS_MIN`].
    ///
    /// # Panics
    /// If `q` or `qdot` is shorter than [`nq`](Self::nq) or `u` shorter than
    /// [`nu`](Self::nu). [`Model::q_dot`](crate::Model::q_dot) checks the lengths for the
    /// whole model and returns [`DynamicsError::Dimension`](crate::DynamicsError::Dimension)
    /// instead.
    #[inline]
    pub fn q_dot(&self, q: &[f64], u: &[f64], qdot: &mut [f64]) -> Result<(), f64> {
        self.q_dot_with(q, u, qdot, |_, x| {
            let (s, c) = x.sin_cos();
            [s, c]
        })
    }

    /// [`q_dot`](Self::q_dot) with the sines and cosines of the Cardan angles α, β from
    /// `sin_cos(k, angle)` (`k` = 0 for α, 1 for β; `[sin, cos]`): the positions pass has
    /// them already.
    #[inline]
    pub(crate) fn q_dot_with(
        &self,
        q: &[f64],
        u: &[f64],
        qdot: &mut [f64],
        sin_cos: impl Fn(usize, f64) -> [f64; 2],
    ) -> Result<(), f64> {
        match self {
            Self::Fixed => Ok(()),
            Self::Revolute { .. } | Self::Prismatic { .. } => {
                qdot[0] = u[0];
                Ok(())
            }
            Self::Spherical => cardan_rates(sin_cos(0, q[0]), sin_cos(1, q[1]), q[1], u, qdot),
            Self::Free => {
                qdot[..3].copy_from_slice(&u[..3]);
                let (a, b) = (sin_cos(0, q[3]), sin_cos(1, q[4]));
                cardan_rates(a, b, q[4], &u[3..], &mut qdot[3..])
            }
        }
    }
}

/// The Cardan rates from the sines and cosines of α and β (`[sin, cos]`); `pitch` is β, for
/// the error.
fn cardan_rates(
    [sa, ca]: [f64; 2],
    [sb, cb]: [f64; 2],
    pitch: f64,
    w: &[f64],
    out: &mut [f64],
) -> Result<(), f64> {
    if cb.abs() < CARDAN_COS_MIN {
        return Err(pitch);
    }
    let t = sa * w[1] + ca * w[2];
    out[0] = w[0] + sb / cb * t;
    out[1] = ca * w[1] - sa * w[2];
    out[2] = t / cb;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::skew;
    use approx::assert_relative_eq;

    /// The Cardan rates integrate the body angular velocity: $\dot R = R [\omega]_\times$.
    #[test]
    fn cardan_rates_match_rotation_derivative() {
        let q = [0.3, -0.7, 1.1];
        let w = [0.4, -1.3, 0.8];
        let mut qd = [0.0; 3];
        JointKind::Spherical.q_dot(&q, &w, &mut qd).unwrap();
        let h = 1e-6;
        let rp = rot_zyx(q[0] + h * qd[0], q[1] + h * qd[1], q[2] + h * qd[2]);
        let rm = rot_zyx(q[0] - h * qd[0], q[1] - h * qd[1], q[2] - h * qd[2]);
        let rdot = (rp - rm) / (2.0 * h);
        let r = rot_zyx(q[0], q[1], q[2]);
        assert_relative_eq!(rdot, r * skew(&Vec3::new(w[0], w[1], w[2])), epsilon = 1e-8);
    }

    #[test]
    fn singularity_is_reported() {
        let mut qd = [0.0; 3];
        let q = [0.0, std::f64::consts::FRAC_PI_2, 0.0];
        assert!(
            JointKind::Spherical
                .q_dot(&q, &[1.0, 1.0, 1.0], &mut qd)
                .is_err()
        );
    }
}
