//! Spatial (6D) algebra: rigid transforms, motion and force vectors, rigid-body inertias.
//!
//! Conventions (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2): a motion vector
//! is $(\omega, v_O)$, the angular velocity and the velocity of the body point that currently
//! coincides with the reference point $O$; a force vector is $(n_O, f)$, the moment about $O$
//! and the resultant. Both are stored as two [`Vec3`]s, angular part first.
//!
//! The algorithms of this crate express every spatial quantity in world axes about one
//! reference point per evaluation (the root body's origin), which keeps the parallel-axis
//! terms of the inertias small when a vehicle has travelled far from the world origin.

use nalgebra::{Matrix3, Matrix6, Vector3};

/// Three-vector of `f64`.
pub type Vec3 = Vector3<f64>;
/// 3×3 matrix of `f64`.
pub type Mat3 = Matrix3<f64>;

/// Skew-symmetric matrix $\[a\]\_\times$ with $\[a\]\_\times b = a \times b$.
#[inline]
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation about a unit axis by `angle` (Rodrigues' formula).
#[inline]
pub fn axis_angle(axis: &Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    axis_angle_sc(axis, s, c)
}

/// [`axis_angle`] from the sine and cosine of the angle:
/// $I + s\\,\[k\]\_\times + (1 - c)\\,\[k\]\_\times^2$ with $\[k\]\_\times^2 = k k^T - |k|^2 I$, written out.
#[inline]
pub(crate) fn axis_angle_sc(k: &Vec3, s: f64, c: f64) -> Mat3 {
    let t = 1.0 - c;
    let (x, y, z) = (k.x, k.y, k.z);
    let (sx, sy, sz) = (s * x, s * y, s * z);
    let (tx, ty) = (t * x, t * y);
    let (txy, txz, tyz) = (tx * y, tx * z, ty * z);
    let n2 = x * x + y * y + z * z;
    Mat3::new(
        1.0 + t * (x * x - n2),
        txy - sz,
        txz + sy,
        txy + sz,
        1.0 + t * (y * y - n2),
        tyz - sx,
        txz - sy,
        tyz + sx,
        1.0 + t * (z * z - n2),
    )
}

/// $R\\,A\\,R^T$ for a symmetric $A$ (only the upper triangle of the product is computed;
/// the result is exactly symmetric).
#[inline]
pub(crate) fn rotate_symmetric(r: &Mat3, a: &Mat3) -> Mat3 {
    let ra = r * a;
    let e = |i: usize, j: usize| {
        ra[(i, 0)] * r[(j, 0)] + ra[(i, 1)] * r[(j, 1)] + ra[(i, 2)] * r[(j, 2)]
    };
    let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// Orientation from the paper's Cardan angles: $R = R_z(\gamma) R_y(\beta) R_x(\alpha)$
/// (roll α about x, pitch β about y, yaw γ about z; also URDF's `rpy`).
#[inline]
pub fn rot_zyx(alpha: f64, beta: f64, gamma: f64) -> Mat3 {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let (sg, cg) = gamma.sin_cos();
    rot_zyx_sc([sa, sb, sg], [ca, cb, cg])
}

/// [`rot_zyx`] from the sines `s` and cosines `c` of $(\alpha, \beta, \gamma)$.
#[inline]
pub(crate) fn rot_zyx_sc(s: [f64; 3], c: [f64; 3]) -> Mat3 {
    let ([sa, sb, sg], [ca, cb, cg]) = (s, c);
    Mat3::new(
        cg * cb,
        cg * sb * sa - sg * ca,
        cg * sb * ca + sg * sa,
        sg * cb,
        sg * sb * sa + cg * ca,
        sg * sb * ca - cg * sa,
        -sb,
        cb * sa,
        cb * ca,
    )
}

/// Cardan angles $(\alpha, \beta, \gamma)$ of a rotation matrix, the inverse of [`rot_zyx`]
/// for $|\beta| < \pi/2$.
pub fn zyx_angles(r: &Mat3) -> Vec3 {
    let beta = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    let alpha = r[(2, 1)].atan2(r[(2, 2)]);
    let gamma = r[(1, 0)].atan2(r[(0, 0)]);
    Vec3::new(alpha, beta, gamma)
}

/// A rigid transform: the pose of a child frame in a parent frame, $p_{parent} = R\\,p_{child} + t$.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Transform {
    /// Rotation $R$ (columns: child axes in parent coordinates).
    pub rotation: Mat3,
    /// Translation $t$: child origin in parent coordinates.
    pub translation: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rotation: Mat3::identity(),
            translation: Vec3::zeros(),
        }
    }
    /// A transform from a rotation and a translation.
    pub fn new(rotation: Mat3, translation: Vec3) -> Self {
        Self {
            rotation,
            translation,
        }
    }
    /// A pure translation.
    pub fn from_translation(translation: Vec3) -> Self {
        Self {
            rotation: Mat3::identity(),
            translation,
        }
    }
    /// URDF-style `xyz` + `rpy` (fixed-axis roll, pitch, yaw: $R = R_z R_y R_x$).
    pub fn from_xyz_rpy(xyz: Vec3, rpy: Vec3) -> Self {
        Self {
            rotation: rot_zyx(rpy.x, rpy.y, rpy.z),
            translation: xyz,
        }
    }
    /// Composition `self ∘ other`: `other` is given in `self`'s child frame.
    #[inline]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }
    /// The inverse transform.
    #[inline]
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }
    /// Maps a point from child to parent coordinates.
    #[inline]
    pub fn act_point(&self, p: &Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }
    /// Maps a motion vector from child coordinates (about the child origin) to parent
    /// coordinates (about the parent origin).
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = self.rotation * m.angular;
        Motion {
            angular: w,
            linear: self.rotation * m.linear + self.translation.cross(&w),
        }
    }
    /// Maps a force vector from child to parent coordinates.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rotation * f.linear;
        Force {
            angular: self.rotation * f.angular + self.translation.cross(&lin),
            linear: lin,
        }
    }
}

/// A spatial motion vector (twist or spatial acceleration): angular part, then the linear
/// velocity (acceleration) of the point at the reference origin.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Angular velocity $\omega$ (or angular acceleration).
    pub angular: Vec3,
    /// Velocity $v_O$ of the body point at the reference origin (or its spatial acceleration).
    pub linear: Vec3,
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Self {
        Self::default()
    }
    /// A motion from its parts.
    pub fn new(angular: Vec3, linear: Vec3) -> Self {
        Self { angular, linear }
    }
    /// Velocity of the body point at `p` (same coordinates as the reference origin).
    #[inline]
    pub fn point_velocity(&self, p: &Vec3) -> Vec3 {
        self.linear + self.angular.cross(p)
    }
    /// Spatial cross product on motions, $m \times n$.
    #[inline]
    pub fn cross_motion(&self, n: &Motion) -> Motion {
        Motion {
            angular: self.angular.cross(&n.angular),
            linear: self.angular.cross(&n.linear) + self.linear.cross(&n.angular),
        }
    }
    /// Spatial cross product on forces, $m \times^\* f$.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            linear: self.angular.cross(&f.linear),
        }
    }
    /// Dot product with a force: power $\omega \cdot n + v \cdot f$.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }
    /// Scales both parts.
    #[inline]
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            angular: self.angular * s,
            linear: self.linear * s,
        }
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion {
            angular: self.angular + o.angular,
            linear: self.linear + o.linear,
        }
    }
}

impl std::ops::AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.angular += o.angular;
        self.linear += o.linear;
    }
}

/// A spatial force vector (wrench): moment about the reference origin, then the resultant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Moment $n_O$ about the reference origin.
    pub angular: Vec3,
    /// Resultant force $f$.
    pub linear: Vec3,
}

impl Force {
    /// The zero force.
    pub fn zero() -> Self {
        Self::default()
    }
    /// A force from its parts.
    pub fn new(angular: Vec3, linear: Vec3) -> Self {
        Self { angular, linear }
    }
    /// The wrench of a force `f` applied at point `p` (coordinates about the reference origin).
    #[inline]
    pub fn at_point(f: &Vec3, p: &Vec3) -> Force {
        Force {
            angular: p.cross(f),
            linear: *f,
        }
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force {
            angular: self.angular + o.angular,
            linear: self.linear + o.linear,
        }
    }
}

impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.angular += o.angular;
        self.linear += o.linear;
    }
}

impl std::ops::SubAssign for Force {
    #[inline]
    fn sub_assign(&mut self, o: Force) {
        self.angular -= o.angular;
        self.linear -= o.linear;
    }
}

/// A rigid-body spatial inertia about a reference origin: mass $m$, first moment
/// $h = m\\,c$ and rotational inertia $I_O$ about the origin. Sums of such inertias (in the
/// same coordinates) are inertias of the union of the bodies.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SpatialInertia {
    /// Mass $m$.
    pub mass: f64,
    /// First moment of mass $h = m\\,c$ ($c$: centre of mass).
    pub first_moment: Vec3,
    /// Rotational inertia about the reference origin, $I_O = I_C + m \[c\]\_\times^T \[c\]\_\times$.
    pub rotational: Mat3,
}

impl SpatialInertia {
    /// Inertia of a body of mass `mass`, centre of mass `com` and inertia `inertia_com`
    /// about it, all in the same coordinates.
    #[inline]
    pub fn from_com(mass: f64, com: &Vec3, inertia_com: &Mat3) -> Self {
        // $-m [c]_\times^2 = m (|c|^2 I - c c^T)$, written out.
        let h = com * mass;
        let (x, y, z) = (com.x, com.y, com.z);
        let (hx, hy, hz) = (h.x, h.y, h.z);
        let (xy, xz, yz) = (-hx * y, -hx * z, -hy * z);
        let parallel = Mat3::new(
            hy * y + hz * z,
            xy,
            xz,
            xy,
            hx * x + hz * z,
            yz,
            xz,
            yz,
            hx * x + hy * y,
        );
        Self {
            mass,
            first_moment: h,
            rotational: inertia_com + parallel,
        }
    }
    /// The spatial momentum $I\\,v$ of a motion.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            angular: self.rotational * m.angular + self.first_moment.cross(&m.linear),
            linear: m.linear * self.mass - self.first_moment.cross(&m.angular),
        }
    }
    /// The 6×6 matrix (angular rows and columns first).
    #[inline]
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let i = &self.rotational;
        let (x, y, z) = (
            self.first_moment.x,
            self.first_moment.y,
            self.first_moment.z,
        );
        let m = self.mass;
        // Column-major: [I_O, [h]x; -[h]x, m 1] = [I_O, [h]x; [h]x^T, m 1].
        #[rustfmt::skip]
        let cols = [
            i[(0, 0)], i[(1, 0)], i[(2, 0)], 0.0, -z, y,
            i[(0, 1)], i[(1, 1)], i[(2, 1)], z, 0.0, -x,
            i[(0, 2)], i[(1, 2)], i[(2, 2)], -y, x, 0.0,
            0.0, z, -y, m, 0.0, 0.0,
            -z, 0.0, x, 0.0, m, 0.0,
            y, -x, 0.0, 0.0, 0.0, m,
        ];
        Matrix6::from_column_slice(&cols)
    }
}

impl std::ops::AddAssign for SpatialInertia {
    #[inline]
    fn add_assign(&mut self, o: SpatialInertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// Spatial matrix times motion: a 6×6 force-from-motion matrix applied to a motion vector.
#[inline]
pub fn mat6_mul_motion(a: &Matrix6<f64>, m: &Motion) -> Force {
    let f = a.fixed_view::<6, 3>(0, 0) * m.angular + a.fixed_view::<6, 3>(0, 3) * m.linear;
    Force {
        angular: f.fixed_rows::<3>(0).into_owned(),
        linear: f.fixed_rows::<3>(3).into_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cardan_round_trip() {
        let r = rot_zyx(0.3, -0.4, 1.2);
        assert_relative_eq!(zyx_angles(&r), Vec3::new(0.3, -0.4, 1.2), epsilon = 1e-14);
        let ex = axis_angle(&Vec3::x(), 0.3);
        let ey = axis_angle(&Vec3::y(), -0.4);
        let ez = axis_angle(&Vec3::z(), 1.2);
        assert_relative_eq!(r, ez * ey * ex, epsilon = 1e-14);
    }

    #[test]
    fn motion_force_duality() {
        let x = Transform::new(rot_zyx(0.1, 0.2, 0.3), Vec3::new(1.0, -2.0, 0.5));
        let m = Motion::new(Vec3::new(0.3, 0.1, -0.2), Vec3::new(1.0, 2.0, 3.0));
        let f = Force::new(Vec3::new(-1.0, 0.5, 0.2), Vec3::new(0.7, 0.1, 0.4));
        // Power is frame independent.
        assert_relative_eq!(
            m.dot(&f),
            x.act_motion(&m).dot(&x.act_force(&f)),
            epsilon = 1e-12
        );
        let inv = x.inverse();
        assert_relative_eq!(
            inv.act_motion(&x.act_motion(&m)).linear,
            m.linear,
            epsilon = 1e-12
        );
        // Inertia times motion equals the 6x6 product.
        let i = SpatialInertia::from_com(2.0, &Vec3::new(0.1, 0.2, 0.3), &Mat3::identity());
        let a = i.to_matrix();
        let f1 = i.mul_motion(&m);
        let f2 = mat6_mul_motion(&a, &m);
        assert_relative_eq!(f1.angular, f2.angular, epsilon = 1e-12);
        assert_relative_eq!(f1.linear, f2.linear, epsilon = 1e-12);
    }
}
