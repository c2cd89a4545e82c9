//! Pacejka's Magic Formula for the longitudinal and lateral tyre forces.
//!
//! $$F = D \sin\\!\big(C \arctan(B x - E (B x - \arctan B x))\big),\qquad D = \mu F_z,$$
//! with $x$ the slip ratio $\kappa$ (longitudinal) or the slip angle $\alpha$ in radians
//! (lateral). H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., 2012, ch. 4. The
//! defaults are the textbook's generic dry-road shape factors with the peak friction
//! lowered to a field soil's.

/// Shape coefficients of one Magic Formula curve.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagicFormula {
    /// Stiffness factor $B$.
    pub b: f64,
    /// Shape factor $C$.
    pub c: f64,
    /// Peak friction $\mu$ ($D = \mu F_z$).
    pub mu: f64,
    /// Curvature factor $E$.
    pub e: f64,
}

impl MagicFormula {
    /// Generic longitudinal curve on soil: B = 10, C = 1.65, μ = 0.6, E = 0.5 (estimate).
    pub fn longitudinal_soil() -> Self {
        Self {
            b: 10.0,
            c: 1.65,
            mu: 0.6,
            e: 0.5,
        }
    }
    /// Generic lateral curve on soil: B = 8, C = 1.3, μ = 0.5, E = -0.5 (estimate).
    pub fn lateral_soil() -> Self {
        Self {
            b: 8.0,
            c: 1.3,
            mu: 0.5,
            e: -0.5,
        }
    }
    /// Force at slip `x` and load `fz` (zero for $F_z \le 0$).
    #[inline]
    pub fn force(&self, x: f64, fz: f64) -> f64 {
        if fz <= 0.0 {
            return 0.0;
        }
        let bx = self.b * x;
        self.mu * fz * (self.c * (bx - self.e * (bx - bx.atan())).atan()).sin()
    }
}
