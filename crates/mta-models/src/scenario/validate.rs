//! Physical checks of the typed parameters, each naming its scenario key.

use appell::{Inertia, InertiaViolation, Vec3};

use super::RunSection;
use super::error::{Origin, ScenarioError};
use super::merge::Ctx;
use crate::params::{BodyParams, SowerParams, TractorParams, WheelParams};
use crate::soil::SoilParams;
use crate::tyre::{MagicFormula, RollingResistance, Traction, TyreParams};

/// Largest articulation angle |ψ|: the ±30° range of the KhTZ-242K (MODELS.md §3).
pub const MAX_ARTICULATION: f64 = std::f64::consts::PI / 6.0;

/// Largest working speed `run.speed`, m/s: far beyond any tractor, small enough that the
/// wheel spin rates and energies of the initial state stay finite.
pub const MAX_SPEED: f64 = 100.0;

type R = Result<(), ScenarioError>;

/// Whether positive principal moments `m` satisfy the triangle inequality, by the model
/// builder's own check ([`Inertia::validate`], its tolerance included): what passes here
/// also builds.
fn triangle(m: [f64; 3]) -> bool {
    Inertia::diagonal(1.0, Vec3::zeros(), m[0], m[1], m[2]).validate()
        != Err(InertiaViolation::TriangleInequality)
}

/// The error of a relation between two keys: named by the second when only it came from
/// `--set` (the user's change broke the relation), else by the first.
fn blame(
    ctx: &Ctx<'_>,
    first: (String, &'static str, f64),
    second: (String, &'static str, f64),
) -> ScenarioError {
    let (key, reason, value) =
        if ctx.origin(&second.0) == Origin::Override && ctx.origin(&first.0) == Origin::File {
            second
        } else {
            first
        };
    ctx.invalid(key, reason, value)
}

struct V<'a> {
    ctx: &'a Ctx<'a>,
    prefix: String,
}

impl V<'_> {
    fn key(&self, k: &str) -> String {
        format!("{}.{k}", self.prefix)
    }
    fn sub(&self, k: &str) -> Self {
        V {
            ctx: self.ctx,
            prefix: self.key(k),
        }
    }
    fn finite(&self, k: &str, x: f64) -> R {
        if x.is_finite() {
            Ok(())
        } else {
            Err(self.ctx.invalid(self.key(k), "must be finite", x))
        }
    }
    fn positive(&self, k: &str, x: f64) -> R {
        self.finite(k, x)?;
        if x > 0.0 {
            Ok(())
        } else {
            Err(self.ctx.invalid(self.key(k), "must be positive", x))
        }
    }
    fn non_negative(&self, k: &str, x: f64) -> R {
        self.finite(k, x)?;
        if x >= 0.0 {
            Ok(())
        } else {
            Err(self.ctx.invalid(self.key(k), "must be non-negative", x))
        }
    }
    fn finite_all(&self, k: &str, xs: &[f64]) -> R {
        xs.iter().try_for_each(|&x| self.finite(k, x))
    }
    fn at_least_one(&self, k: &str, n: u32) -> R {
        if n >= 1 {
            Ok(())
        } else {
            Err(self
                .ctx
                .invalid(self.key(k), "must be at least 1", f64::from(n)))
        }
    }

    fn body(&self, b: &BodyParams) -> R {
        self.positive("mass", b.mass)?;
        self.above_ground("com", b.com)?;
        for &j in &b.inertia {
            self.positive("inertia", j)?;
        }
        if triangle(b.inertia) {
            Ok(())
        } else {
            Err(self.ctx.invalid(
                self.key("inertia"),
                "principal moments must satisfy the triangle inequality (each at most the sum of the other two)",
                b.inertia.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ))
        }
    }

    fn wheel(&self, w: &WheelParams) -> R {
        self.positive("mass", w.mass)?;
        self.positive("spin_inertia", w.spin_inertia)?;
        self.positive("diametral_inertia", w.diametral_inertia)?;
        // The wheel body's principal moments, as the assembly builds them.
        if triangle([w.diametral_inertia, w.spin_inertia, w.diametral_inertia]) {
            return Ok(());
        }
        // Only `spin_inertia <= 2 diametral_inertia` can fail.
        Err(blame(
            self.ctx,
            (
                self.key("spin_inertia"),
                "must be at most twice diametral_inertia (triangle inequality of the principal moments)",
                w.spin_inertia,
            ),
            (
                self.key("diametral_inertia"),
                "must be at least half of spin_inertia (triangle inequality of the principal moments)",
                w.diametral_inertia,
            ),
        ))
    }

    /// A height above the ground in the design position: the `z` of an `(x, z)` point.
    fn above_ground(&self, k: &str, xz: [f64; 2]) -> R {
        self.finite_all(k, &xz)?;
        if xz[1] > 0.0 {
            Ok(())
        } else {
            Err(self.ctx.invalid(
                self.key(k),
                "must lie above the ground: its height z (the second value) must be positive",
                xz[1],
            ))
        }
    }

    /// The design axle height is the tyre's free radius less its static deflection: at or
    /// above the free radius the wheels would not carry the machine.
    fn axle_below_free_radius(&self, axle_height: f64, tyre: &TyreParams) -> R {
        if axle_height < tyre.free_radius {
            return Ok(());
        }
        Err(blame(
            self.ctx,
            (
                self.key("axle_height"),
                "must be below tyre.free_radius (the free radius less the static deflection)",
                axle_height,
            ),
            (
                self.key("tyre.free_radius"),
                "must exceed axle_height (the free radius less the static deflection)",
                tyre.free_radius,
            ),
        ))
    }

    fn magic(&self, m: &MagicFormula) -> R {
        self.positive("b", m.b)?;
        self.positive("c", m.c)?;
        self.non_negative("mu", m.mu)?;
        self.finite("e", m.e)
    }

    fn tyre(&self, t: &TyreParams) -> R {
        self.positive("free_radius", t.free_radius)?;
        self.positive("stiffness", t.stiffness)?;
        self.non_negative("damping", t.damping)?;
        let r = self.sub("rolling");
        match t.rolling {
            RollingResistance::Constant { mu } => r.non_negative("mu", mu)?,
            RollingResistance::Smooth { mu0, v_max } => {
                r.non_negative("mu0", mu0)?;
                r.positive("v_max", v_max)?;
            }
            RollingResistance::Pressure {
                pressure,
                nominal_pressure,
                nominal_load,
                alpha,
                beta,
                a,
                b,
                c,
            } => {
                r.positive("pressure", pressure)?;
                r.positive("nominal_pressure", nominal_pressure)?;
                r.positive("nominal_load", nominal_load)?;
                r.finite("alpha", alpha)?;
                r.finite("beta", beta)?;
                r.non_negative("a", a)?;
                r.finite("b", b)?;
                r.finite("c", c)?;
            }
        }
        let tr = self.sub("traction");
        match &t.traction {
            Traction::Skid(s) => {
                tr.finite("a1", s.a1)?;
                tr.finite("a2", s.a2)?;
                tr.finite("a3", s.a3)?;
                tr.finite("a4", s.a4)?;
                tr.positive("max_skid", s.max_skid)?;
                if s.max_skid >= 1.0 {
                    return Err(self.ctx.invalid(
                        tr.key("max_skid"),
                        "must be below 1 (a skid of 100 %)",
                        s.max_skid,
                    ));
                }
                tr.positive("reference_load", s.reference_load)?;
                s.check().map_err(|source| ScenarioError::Skid {
                    file: self.ctx.file.to_path_buf(),
                    origin: self.ctx.origin(&tr.prefix),
                    key: tr.prefix.clone(),
                    source,
                })?;
            }
            Traction::MagicFormula(m) => tr.magic(m)?,
        }
        self.sub("lateral").magic(&t.lateral)?;
        self.positive("adhesion", t.adhesion)?;
        self.positive("slip_speed", t.slip_speed)?;
        self.non_negative("patch_length", t.patch_length)?;
        if t.patch_length > 2.0 * t.free_radius {
            return Err(self.ctx.invalid(
                self.key("patch_length"),
                "must be at most the tyre's diameter, 2 free_radius",
                t.patch_length,
            ));
        }
        // The tyre's own check, for anything added to it later.
        t.validate().map_err(|k| {
            self.ctx
                .value_error(self.key(k), "out of range (TyreParams::validate)")
        })
    }

    fn soil(&self, s: &SoilParams) -> R {
        self.positive("depth", s.depth)?;
        self.non_negative("stiffness", s.stiffness)?;
        self.non_negative("damping", s.damping)?;
        self.non_negative("draft", s.draft)?;
        self.positive("draft_speed", s.draft_speed)?;
        self.non_negative("footprint", s.footprint)
    }
}

/// Checks the tractor's parameters (keys under `tractor.`).
pub(crate) fn tractor(ctx: &Ctx<'_>, t: &TractorParams) -> R {
    let v = V {
        ctx,
        prefix: "tractor".into(),
    };
    v.sub("front").body(&t.front)?;
    v.sub("rear").body(&t.rear)?;
    v.sub("wheel").wheel(&t.wheel)?;
    v.sub("tyre").tyre(&t.tyre)?;
    v.positive("front_axle", t.front_axle)?;
    v.positive("rear_axle", t.rear_axle)?;
    v.positive("track", t.track)?;
    v.positive("hinge_height", t.hinge_height)?;
    v.positive("axle_height", t.axle_height)?;
    v.axle_below_free_radius(t.axle_height, &t.tyre)?;
    v.finite("articulation_angle", t.articulation_angle)?;
    if t.articulation_angle.abs() >= MAX_ARTICULATION {
        return Err(ctx.invalid(
            v.key("articulation_angle"),
            "must lie strictly within ±30° (|ψ| < 0.5236 rad)",
            t.articulation_angle,
        ));
    }
    v.non_negative("oscillation_stiffness", t.oscillation_stiffness)?;
    v.non_negative("oscillation_damping", t.oscillation_damping)?;
    v.non_negative("governor_gain", t.governor_gain)?;
    v.positive("max_wheel_torque", t.max_wheel_torque)?;
    v.non_negative("driveline_lock", t.driveline_lock)?;
    v.above_ground("hitch", t.hitch)
}

/// Checks the sower's parameters (keys under `sower.`).
pub(crate) fn sower(ctx: &Ctx<'_>, s: &SowerParams) -> R {
    let v = V {
        ctx,
        prefix: "sower".into(),
    };
    v.sub("frame").body(&s.frame)?;
    v.sub("wheel").wheel(&s.wheel)?;
    v.sub("tyre").tyre(&s.tyre)?;
    v.finite("wheel_x", s.wheel_x)?;
    v.positive("wheel_track", s.wheel_track)?;
    v.positive("axle_height", s.axle_height)?;
    v.axle_below_free_radius(s.axle_height, &s.tyre)?;
    v.positive("width", s.width)?;
    v.at_least_one("rows", s.rows)?;
    v.finite("opener_x", s.opener_x)?;
    v.at_least_one("opener_groups", s.opener_groups)?;
    v.sub("soil").soil(&s.soil)
}

/// Checks the run section (keys under `run.`).
pub(crate) fn run(ctx: &Ctx<'_>, r: &RunSection) -> R {
    let v = V {
        ctx,
        prefix: "run".into(),
    };
    v.positive("speed", r.speed)?;
    if r.speed > MAX_SPEED {
        return Err(ctx.invalid(v.key("speed"), "must be at most 100 m/s", r.speed));
    }
    v.positive("duration", r.duration)?;
    v.positive("sample_rate", r.sample_rate)?;
    v.positive("rtol", r.rtol)?;
    v.positive("atol", r.atol)?;
    v.positive("max_step", r.max_step)?;
    // The run's own bounds (rtol below 1, at most 1e8 output samples), before anything runs.
    r.options().check().map_err(|e| match e.with {
        Some(other) => blame(
            ctx,
            (e.key.into(), e.reason, e.value),
            (other.into(), e.reason, e.value),
        ),
        None => ctx.invalid(e.key.into(), e.reason, e.value),
    })?;
    if let Some(s) = r.settle {
        v.non_negative("settle", s)?;
        if s >= r.duration {
            return Err(ctx.invalid(v.key("settle"), "must be shorter than run.duration", s));
        }
    }
    Ok(())
}
