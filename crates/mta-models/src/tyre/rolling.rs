//! Rolling resistance, eqs. (2)-(4) of the paper.
//!
//! Every form returns the resistance force magnitude $P_f \ge 0$ for a normal load $F_z$;
//! it is zero when $F_z \le 0$ (the wheel has lifted off, the paper's ref. \[17\]).

/// Rolling-resistance models.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RollingResistance {
    /// Eq. (2): $P_f = \mu F_z$, directed against the travel (sign of $v$).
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
    /// speed `v` (opposes `v`).
    #[inline]
    pub fn force(&self, fz: f64, v: f64) -> f64 {
        if fz <= 0.0 {
            return 0.0;
        }
        match *self {
            Self::Constant { mu } => -mu * fz * sign(v),
            Self::Smooth { mu0, v_max } => -mu0 * (v / v_max).tanh() * fz,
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
                -mag * sign(v)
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

#[inline]
fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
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
            assert_eq!(m.force(0.0, 2.0), 0.0);
            assert_eq!(m.force(-5.0, 2.0), 0.0);
            assert!(m.force(2e4, 2.0) < 0.0);
            assert!(m.force(2e4, -2.0) > 0.0);
        }
        assert!((RollingResistance::Constant { mu: 0.1 }.force(2e4, 1.0) + 2e3).abs() < 1e-9);
    }
}
