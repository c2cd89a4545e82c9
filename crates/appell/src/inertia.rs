//! Mass properties of a rigid body.

use crate::error::InertiaViolation;
use crate::spatial::{Mat3, SpatialInertia, Transform, Vec3, skew};

/// Mass properties of a rigid body in its own frame: mass, centre of mass $c$ and the
/// inertia tensor $J_C$ about the centre of mass (body axes).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Inertia {
    /// Mass $m$ in kg; zero for a massless body.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vec3,
    /// Inertia tensor about the centre of mass in body axes, kg m².
    pub inertia: Mat3,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// Mass properties from mass, centre of mass and inertia tensor about it.
    pub fn new(mass: f64, com: Vec3, inertia: Mat3) -> Self {
        Self { mass, com, inertia }
    }
    /// A massless body.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vec3::zeros(),
            inertia: Mat3::zeros(),
        }
    }
    /// A point mass at `com`.
    pub fn point(mass: f64, com: Vec3) -> Self {
        Self {
            mass,
            com,
            inertia: Mat3::zeros(),
        }
    }
    /// Principal moments on the body axes: $J_C = \mathrm{diag}(j_x, j_y, j_z)$.
    pub fn diagonal(mass: f64, com: Vec3, jx: f64, jy: f64, jz: f64) -> Self {
        Self {
            mass,
            com,
            inertia: Mat3::from_diagonal(&Vec3::new(jx, jy, jz)),
        }
    }
    /// A uniform solid cuboid with side lengths `size` centred at `com`.
    pub fn cuboid(mass: f64, com: Vec3, size: Vec3) -> Self {
        let (a, b, c) = (size.x * size.x, size.y * size.y, size.z * size.z);
        Self::diagonal(
            mass,
            com,
            mass * (b + c) / 12.0,
            mass * (a + c) / 12.0,
            mass * (a + b) / 12.0,
        )
    }
    /// Mass properties given in another frame `placement` (URDF's `<inertial><origin>`):
    /// the inertia frame's pose in the body frame.
    pub fn in_frame(mass: f64, placement: &Transform, inertia: Mat3) -> Self {
        let r = placement.rotation;
        Self {
            mass,
            com: placement.translation,
            inertia: r * inertia * r.transpose(),
        }
    }
    /// The same body seen from a parent frame in which this body's frame has pose `x`.
    pub fn transformed(&self, x: &Transform) -> Self {
        let r = x.rotation;
        Self {
            mass: self.mass,
            com: x.act_point(&self.com),
            inertia: r * self.inertia * r.transpose(),
        }
    }
    /// Combined mass properties of two bodies given in the same frame.
    pub fn merged(&self, other: &Inertia) -> Self {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            return Self {
                mass: 0.0,
                com: Vec3::zeros(),
                inertia: self.inertia + other.inertia,
            };
        }
        let c = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |b: &Inertia| {
            let d = skew(&(b.com - c));
            b.inertia - d * d * b.mass
        };
        Self {
            mass: m,
            com: c,
            inertia: shift(self) + shift(other),
        }
    }
    /// Spatial inertia about the body-frame origin.
    pub fn spatial(&self) -> SpatialInertia {
        SpatialInertia::from_com(self.mass, &self.com, &self.inertia)
    }
    /// Checks the physical rules: finite entries; mass ≥ 0; the tensor is symmetric and
    /// positive semidefinite and its principal moments satisfy the triangle inequality.
    /// Relative tolerance $10^{-9}$ of the largest moment.
    ///
    /// A mass of zero with a nonzero tensor is valid: a body with rotational inertia only
    /// (the limit of a ring whose mass goes to zero as its radius grows). Its spatial inertia
    /// $\begin{pmatrix} J & 0 \cr 0 & 0 \end{pmatrix}$ is positive semidefinite, it resists
    /// angular but not linear acceleration, and the centre of mass does not matter. Such
    /// links are common in URDF files, and Pinocchio accepts them.
    pub fn validate(&self) -> Result<(), InertiaViolation> {
        let finite = self.mass.is_finite()
            && self.com.iter().all(|v| v.is_finite())
            && self.inertia.iter().all(|v| v.is_finite());
        if !finite {
            return Err(InertiaViolation::NonFinite);
        }
        if self.mass < 0.0 {
            return Err(InertiaViolation::NegativeMass);
        }
        let scale = self.inertia.abs().max();
        let tol = 1e-9 * scale.max(f64::MIN_POSITIVE);
        if (self.inertia - self.inertia.transpose()).abs().max() > tol {
            return Err(InertiaViolation::NotSymmetric);
        }
        let sym = (self.inertia + self.inertia.transpose()) * 0.5;
        let mut e = sym.symmetric_eigenvalues();
        e.as_mut_slice().sort_by(f64::total_cmp);
        if e[0] < -tol {
            return Err(InertiaViolation::NotPositiveSemidefinite);
        }
        if e[0] + e[1] < e[2] - tol {
            return Err(InertiaViolation::TriangleInequality);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn validation_rules() {
        assert!(
            Inertia::cuboid(2.0, Vec3::zeros(), Vec3::new(1.0, 2.0, 3.0))
                .validate()
                .is_ok()
        );
        assert!(Inertia::zero().validate().is_ok());
        assert_eq!(
            Inertia::diagonal(-1.0, Vec3::zeros(), 1.0, 1.0, 1.0).validate(),
            Err(InertiaViolation::NegativeMass)
        );
        assert_eq!(
            Inertia::diagonal(1.0, Vec3::zeros(), 1.0, 1.0, 3.0).validate(),
            Err(InertiaViolation::TriangleInequality)
        );
        assert_eq!(
            Inertia::diagonal(1.0, Vec3::zeros(), -1.0, 1.0, 1.0).validate(),
            Err(InertiaViolation::NotPositiveSemidefinite)
        );
        let mut j = Mat3::identity();
        j[(0, 1)] = 0.1;
        assert_eq!(
            Inertia::new(1.0, Vec3::zeros(), j).validate(),
            Err(InertiaViolation::NotSymmetric)
        );
        assert_eq!(
            Inertia::diagonal(f64::NAN, Vec3::zeros(), 1.0, 1.0, 1.0).validate(),
            Err(InertiaViolation::NonFinite)
        );
        // Rotational inertia only: valid, and held to the same rules on the tensor.
        assert!(
            Inertia::diagonal(0.0, Vec3::zeros(), 1.0, 1.0, 1.0)
                .validate()
                .is_ok()
        );
        assert_eq!(
            Inertia::diagonal(0.0, Vec3::zeros(), 1.0, 1.0, 3.0).validate(),
            Err(InertiaViolation::TriangleInequality)
        );
        assert_eq!(
            Inertia::diagonal(0.0, Vec3::zeros(), -1.0, 1.0, 1.0).validate(),
            Err(InertiaViolation::NotPositiveSemidefinite)
        );
    }

    #[test]
    fn merging_point_masses() {
        let a = Inertia::point(1.0, Vec3::new(1.0, 0.0, 0.0));
        let b = Inertia::point(1.0, Vec3::new(-1.0, 0.0, 0.0));
        let m = a.merged(&b);
        assert_relative_eq!(m.com, Vec3::zeros());
        assert_relative_eq!(m.inertia, Mat3::from_diagonal(&Vec3::new(0.0, 2.0, 2.0)));
    }
}
