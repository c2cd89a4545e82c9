//! Rolling resistance, eqs. (2)-(4) of the paper.
//!
//! Every form returns the resistance force for a normal load $F_z$, directed against the
//! travel; it is zero when $F_z \le 0$ (the wheel has lifted off, the paper's ref. \[17\]).
//!
//! The direction of the constant (2) and pressure-dependent (4) forms is not taken as
//! $\operatorname{sign} v$ but as $\tanh(v / v_\varepsilon)$, $v_\varepsilon$ the tyre's slip
//! regularisation speed (0.1 m/s): the sign would flip the force by $2 P_f$ whenever a creeping
//! contact speed changes sign, and a parked machine then never comes to rest for the
//! integrator (a parked tractor took 2 million steps for 1.7 s). Simscape's rolling-resistance
//! block makes the same choice, $\mu = \mu_0 \tanh(4 v / v_{th})$, and Modelica's
//! `Translational.Components.RollingResistance` regularises below $v_0 = 0.1$ m/s. At working
//! speed the two agree exactly: $\tanh(2.8 / 0.1) = 1$ in double precision.

use crate::math::tanh;

/// Rolling-resistance models.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RollingResistance {
    /// Eq. (2): $P_f = \mu F_z$, directed against the travel ($\tanh(v/v_\varepsilon)$).
    Constant {
        /// Coefficient $\mu$.
        mu: f64,
    },
    /// Eq. (3): $P_f = \mu_0 \tanh(v / v_{max}) F_z$, continuous through $v = 0$.
    Smooth {
        /// Asymptotic coefficient $\mu_0$.
        mu0: f64,
        /// Velocity scale $v_{max}$, m/s.
        v_max: f64,
    },
    /// Eq. (4), the SAE J2452 form (as in Simscape's rolling-resistance block):
    /// $P_f = (p/p_0)^\alpha (F_z/F_{z0})^\beta F_{z0} (A + B|v| + C v^2)$.
    Pressure {
        /// Inflation pressure $p$, Pa.
        pressure: f64,
        /// Nominal pressure $p_0$, Pa.
        nominal_pressure: f64,
        /// Nominal load $F_{z0}$, N.
        nominal_load: f64,
        /// Pressure exponent α.
        alpha: f64,
        /// Load exponent β.
        beta: f64,
        /// Constant coefficient $A$.
        a: f64,
        /// Linear coefficient $B$, s/m.
        b: f64,
        /// Quadratic coefficient $C$, s²/m².
        c: f64,
    },
}

impl Default for RollingResistance {
    fn default() -> Self {
        Self::Constant { mu: 0.10 }
    }
}

impl RollingResistance {
    /// Signed resistance force along the direction of travel for load `fz` and longitudinal
    /// speed `v` (opposes `v`), the direction regularised over the speed `v_eps` > 0
    /// (module docs).
    #[inline]
    pub fn force(&self, fz: f64, v: f64, v_eps: f64) -> f64 {
        if fz <= 0.0 {
            return 0.0;
        }
        let direction = tanh(v / v_eps);
        match *self {
            Self::Constant { mu } => -mu * fz * direction,
            Self::Smooth { mu0, v_max } => -mu0 * tanh(v / v_max) * fz,
            Self::Pressure {
                pressure,
                nominal_pressure,
                nominal_load,
                alpha,
                beta,
                a,
                b,
                c,
            } => {
                let mag = (pressure / nominal_pressure).powf(alpha)
                    * (fz / nominal_load).powf(beta)
                    * nominal_load
                    * (a + b * v.abs() + c * v * v);
                -mag * direction
            }
        }
    }
    /// Checks the parameters (finite, non-negative coefficients, positive scales).
    pub fn is_valid(&self) -> bool {
        match *self {
            Self::Constant { mu } => mu.is_finite() && mu >= 0.0,
            Self::Smooth { mu0, v_max } => {
                mu0.is_finite() && mu0 >= 0.0 && v_max.is_finite() && v_max > 0.0
            }
            Self::Pressure {
                pressure,
                nominal_pressure,
                nominal_load,
                alpha,
                beta,
                a,
                b,
                c,
            } => {
                [pressure, nominal_pressure, nominal_load]
                    .iter()
                    .all(|x| x.is_finite() && *x > 0.0)
                    && [alpha, beta, a, b, c].iter().all(|x| x.is_finite())
                    && a >= 0.0
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_when_airborne_and_opposes_motion() {
        for m in [
            RollingResistance::Constant { mu: 0.1 },
            RollingResistance::Smooth {
                mu0: 0.1,
                v_max: 0.5,
            },
            RollingResistance::Pressure {
                pressure: 1.4e5,
                nominal_pressure: 1.4e5,
                nominal_load: 2e4,
                alpha: -0.003,
                beta: 0.97,
                a: 0.08,
                b: 0.001,
                c: 0.0,
            },
        ] {
            assert_eq!(m.force(0.0, 2.0, 0.1), 0.0);
            assert_eq!(m.force(-5.0, 2.0, 0.1), 0.0);
            assert!(m.force(2e4, 2.0, 0.1) < 0.0);
            assert!(m.force(2e4, -2.0, 0.1) > 0.0);
            // Continuous through rest: zero at v = 0, small for a creeping wheel.
            assert_eq!(m.force(2e4, 0.0, 0.1), 0.0);
            assert!(m.force(2e4, 1e-6, 0.1).abs() < 1e-3 * m.force(2e4, 2.0, 0.1).abs());
        }
        // Eq. (2) exactly at working speed: tanh(28) rounds to 1.
        let c = RollingResistance::Constant { mu: 0.1 };
        assert_eq!(c.force(2e4, 2.8, 0.1), -2e3);
        assert_eq!(c.force(2e4, -2.8, 0.1), 2e3);
    }
}
