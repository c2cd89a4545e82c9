//! The machine-tractor assembly as an `appell` model: the articulated tractor KhTZ-242K
//! (Fig. 1-2), optionally with the trailed sower Vega-8 Profi (Fig. 4).
//!
//! | body | joint to its parent | coordinates |
//! |---|---|---|
//! | `front` half-frame | `front`: free joint from the world | $X, Y, Z, \alpha, \beta, \gamma$ |
//! | `fl`, `fr` wheels | `spin_fl`, `spin_fr`: revolute about the front axle | spin angles |
//! | `articulation` (massless) | `psi`: vertical hinge, driven $\psi(t)$ | ψ |
//! | `rear` half-frame | `oscillation`: longitudinal pin | relative roll |
//! | `rl`, `rr` wheels | `spin_rl`, `spin_rr` | spin angles |
//! | `sower` frame | `hitch`: pin (spherical) at $D_{hr} = D_{hf}$ | Cardan angles |
//! | `sl`, `sr` wheels | `spin_sl`, `spin_sr` | spin angles |
//!
//! Constraints: the driven articulation angle (rheonomic) and, with
//! [`LateralModel::Constraint`], no side slip of the ground point under each axle
//! (nonholonomic knife edges at the front, rear and sower axles). Force elements: six tyres,
//! the speed governor on the four tractor wheels, the oscillation pin's spring-damper and the
//! soil on the sower's openers.

use std::sync::Arc;

use appell::{
    BodyId, Direction, DrivenJoint, Inertia, JointKind, JointSpringDamper, Model, ModelBuilder,
    ModelError, Plane, PointVelocity, RollingContact, State, TimeFunction, Transform, Vec3, WORLD,
};

use crate::drive::{DrivelineLock, SpeedGovernor};
use crate::params::{
    BodyParams, Driveline, LateralModel, SowerParams, TractorParams, WheelParams, WheelSpin,
};
use crate::soil::OpenerSoil;
use crate::terrain::HeightField;
use crate::tyre::Tyre;

/// Names of the tractor's wheels, in the paper's order 11, 12, 21, 22.
pub const TRACTOR_WHEELS: [&str; 4] = ["fl", "fr", "rl", "rr"];
/// Names of the sower's wheels.
pub const SOWER_WHEELS: [&str; 2] = ["sl", "sr"];

/// What to build.
#[derive(Clone, Debug, PartialEq)]
pub struct AssemblyConfig {
    /// The tractor.
    pub tractor: TractorParams,
    /// The sower, if hitched.
    pub sower: Option<SowerParams>,
    /// Working speed, m/s (the governor's target and the initial speed).
    pub speed: f64,
}

/// A built assembly: the model and what the output needs to read from it.
#[derive(Clone, Debug)]
pub struct Assembly {
    /// The multibody model.
    pub model: Model,
    /// The configuration it was built from.
    pub config: AssemblyConfig,
    /// Tyres in wheel order (`fl fr rl rr`, then `sl sr`).
    pub tyres: Vec<Tyre>,
    /// The soil on the openers, if a sower is hitched.
    pub soil: Option<OpenerSoil>,
    /// The speed governor.
    pub governor: SpeedGovernor,
    /// Body ids: front, rear, sower.
    pub front: BodyId,
    /// Rear half-frame.
    pub rear: BodyId,
    /// Sower frame.
    pub sower: Option<BodyId>,
    /// Wheel bodies in tyre order.
    pub wheels: Vec<BodyId>,
    /// The terrain the tyres and openers sample.
    pub terrain: Arc<dyn HeightField>,
}

fn body_inertia(b: &BodyParams, origin: [f64; 2]) -> Inertia {
    Inertia::diagonal(
        b.mass,
        Vec3::new(b.com[0] - origin[0], 0.0, b.com[1] - origin[1]),
        b.inertia[0],
        b.inertia[1],
        b.inertia[2],
    )
}

fn wheel_inertia(w: &WheelParams) -> Inertia {
    Inertia::diagonal(
        w.mass,
        Vec3::zeros(),
        w.diametral_inertia,
        w.spin_inertia,
        w.diametral_inertia,
    )
}

fn at(x: f64, y: f64, z: f64) -> Transform {
    Transform::from_translation(Vec3::new(x, y, z))
}

impl Assembly {
    /// Builds the model on `terrain`.
    pub fn build(
        config: &AssemblyConfig,
        terrain: Arc<dyn HeightField>,
    ) -> Result<Self, ModelError> {
        Self::build_with(config, terrain, false)
    }

    /// [`Assembly::build`], `parked`: with the brakes on, i.e. the tractor's forward motion
    /// and its (and the sower's free) wheel spins held by constraints, for the static
    /// equilibrium on sloped ground, where slip-based tyre forces vanish at rest.
    fn build_with(
        config: &AssemblyConfig,
        terrain: Arc<dyn HeightField>,
        parked: bool,
    ) -> Result<Self, ModelError> {
        let t = &config.tractor;
        let mut b = ModelBuilder::new();
        let side_force = t.lateral == LateralModel::MagicFormula;
        // Front half-frame: body frame at its centre of mass.
        let f0 = t.front.com;
        b.body("front", body_inertia(&t.front, f0));
        b.joint(
            "front",
            JointKind::Free,
            WORLD,
            "front",
            Transform::identity(),
        );
        let spin = JointKind::Revolute { axis: Vec3::y() };
        let mut tyres = Vec::new();
        let rolling_sower = config
            .sower
            .as_ref()
            .is_some_and(|s| s.wheel_spin == WheelSpin::Rolling);
        let mut add_wheel = |b: &mut ModelBuilder,
                             name: &str,
                             parent: &str,
                             place: Transform,
                             w: &WheelParams,
                             tyre: &crate::tyre::TyreParams| {
            b.body(name, wheel_inertia(w));
            b.joint(format!("spin_{name}"), spin, parent, name, place);
            let mut tyre = Tyre::new(
                format!("tyre_{name}"),
                name,
                format!("spin_{name}"),
                *tyre,
                side_force,
                Arc::clone(&terrain),
            );
            if SOWER_WHEELS.contains(&name) && rolling_sower {
                tyre = tyre.rolling_without_slip();
            }
            b.force(tyre.clone());
            tyres.push(tyre);
        };
        let half = t.track / 2.0;
        add_wheel(
            &mut b,
            "fl",
            "front",
            at(t.front_axle - f0[0], half, t.axle_height - f0[1]),
            &t.wheel,
            &t.tyre,
        );
        add_wheel(
            &mut b,
            "fr",
            "front",
            at(t.front_axle - f0[0], -half, t.axle_height - f0[1]),
            &t.wheel,
            &t.tyre,
        );
        // Articulation: vertical hinge (driven), then the oscillation pin; the rear frame's
        // origin is the hinge point. The hinge axis points down so that ψ > 0 is the front
        // half turned left relative to the rear (the rear turned right relative to the
        // front): a left turn, centre of the circle at +Y.
        let hinge = [0.0, t.hinge_height];
        b.body("articulation", Inertia::zero());
        b.joint(
            "psi",
            JointKind::Revolute { axis: -Vec3::z() },
            "front",
            "articulation",
            at(-f0[0], 0.0, hinge[1] - f0[1]),
        );
        b.body("rear", body_inertia(&t.rear, hinge));
        b.joint(
            "oscillation",
            JointKind::Revolute { axis: Vec3::x() },
            "articulation",
            "rear",
            Transform::identity(),
        );
        add_wheel(
            &mut b,
            "rl",
            "rear",
            at(-t.rear_axle, half, t.axle_height - hinge[1]),
            &t.wheel,
            &t.tyre,
        );
        add_wheel(
            &mut b,
            "rr",
            "rear",
            at(-t.rear_axle, -half, t.axle_height - hinge[1]),
            &t.wheel,
            &t.tyre,
        );
        let psi = t.articulation_angle;
        b.constraint(DrivenJoint::new(
            "articulation",
            "psi",
            TimeFunction::constant(psi),
        ));
        b.force(JointSpringDamper::new(
            "oscillation_pin",
            "oscillation",
            t.oscillation_stiffness,
            t.oscillation_damping,
            0.0,
        ));
        if !side_force {
            b.constraint(PointVelocity::no_side_slip(
                "front_axle",
                "front",
                Vec3::new(t.front_axle - f0[0], 0.0, -f0[1]),
                Vec3::y(),
            ));
            // The rear axle's condition is stated on the articulation body (the rear half-frame
            // before its roll about the oscillation pin), so that the two axles' lateral
            // directions stay parallel at ψ = 0 whatever the half-frames' relative roll.
            b.constraint(PointVelocity::no_side_slip(
                "rear_axle",
                "articulation",
                Vec3::new(-t.rear_axle, 0.0, -hinge[1]),
                Vec3::y(),
            ));
        }
        let mut soil = None;
        if let Some(s) = &config.sower {
            let h0 = t.hitch;
            b.body("sower", body_inertia(&s.frame, h0));
            b.joint(
                "hitch",
                JointKind::Spherical,
                "rear",
                "sower",
                at(h0[0] - hinge[0], 0.0, h0[1] - hinge[1]),
            );
            let sh = s.wheel_track / 2.0;
            add_wheel(
                &mut b,
                "sl",
                "sower",
                at(s.wheel_x - h0[0], sh, s.axle_height - h0[1]),
                &s.wheel,
                &s.tyre,
            );
            add_wheel(
                &mut b,
                "sr",
                "sower",
                at(s.wheel_x - h0[0], -sh, s.axle_height - h0[1]),
                &s.wheel,
                &s.tyre,
            );
            if s.wheel_spin == WheelSpin::Rolling {
                for w in SOWER_WHEELS {
                    b.constraint(
                        RollingContact::new(
                            format!("rolling_{w}"),
                            w,
                            Vec3::zeros(),
                            Vec3::y(),
                            s.axle_height,
                            Plane::horizontal(0.0),
                        )
                        .longitudinal_only(),
                    );
                }
            }
            if !side_force {
                b.constraint(PointVelocity::no_side_slip(
                    "sower_axle",
                    "sower",
                    Vec3::new(s.wheel_x - h0[0], 0.0, -h0[1]),
                    Vec3::y(),
                ));
            }
            let n = s.opener_groups.max(1);
            let points = (0..n)
                .map(|k| {
                    let y = s.width * ((k as f64 + 0.5) / n as f64 - 0.5);
                    Vec3::new(s.opener_x - h0[0], y, -s.soil.depth - h0[1])
                })
                .collect();
            let element = OpenerSoil::new("soil", "sower", points, s.soil, Arc::clone(&terrain));
            b.force(element.clone());
            soil = Some(element);
        }
        // Drive: feed-forward of the static traction need.
        let g = 9.81;
        let sower_mass = config
            .sower
            .as_ref()
            .map_or(0.0, |s| s.frame.mass + 2.0 * s.wheel.mass);
        // The need is the working speed's, as the force elements give it there: the tractor's
        // four tyres carrying the whole weight, and the openers' draft, both with their
        // regularisation at creeping speed (a feed-forward of the full values drove a target
        // of 0.05 m/s at 0.09 m/s); none when the target is standstill, reversed when the
        // assembly backs up.
        let need = if config.speed == 0.0 {
            0.0
        } else {
            let share = (t.total_mass() + sower_mass) * g / TRACTOR_WHEELS.len() as f64;
            let rolling = -t.tyre.rolling.force(share, config.speed, t.tyre.slip_speed)
                * TRACTOR_WHEELS.len() as f64;
            let draft = config.sower.as_ref().map_or(0.0, |s| {
                s.soil.draft * crate::math::tanh(config.speed / s.soil.draft_speed)
            });
            rolling + draft
        };
        let driven: Vec<String> = TRACTOR_WHEELS.iter().map(|w| format!("spin_{w}")).collect();
        let lock = match t.driveline {
            Driveline::Rigid => {
                b.constraint(DrivelineLock::new("driveline", driven.clone()));
                0.0
            }
            Driveline::Coupled => t.driveline_lock,
        };
        if parked {
            b.constraint(PointVelocity::new(
                "park_x",
                "front",
                Vec3::zeros(),
                Direction::World(Vec3::x()),
            ));
            let held = match t.driveline {
                Driveline::Rigid => &driven[..1],
                Driveline::Coupled => &driven[..],
            };
            let free_sower = config
                .sower
                .as_ref()
                .is_some_and(|s| s.wheel_spin == WheelSpin::Dynamic);
            let sower_spins: Vec<String> = if free_sower {
                SOWER_WHEELS.iter().map(|w| format!("spin_{w}")).collect()
            } else {
                Vec::new()
            };
            for j in held.iter().chain(&sower_spins) {
                b.constraint(DrivenJoint::new(
                    format!("brake_{j}"),
                    j.as_str(),
                    TimeFunction::constant(0.0),
                ));
            }
        }
        let governor = SpeedGovernor::new(
            "governor",
            "front",
            driven,
            config.speed,
            t.governor_gain,
            need * t.axle_height,
            t.max_wheel_torque,
            lock,
        );
        b.force(governor.clone());
        let model = b.build()?;
        let id = |n: &str| model.body_id(n).expect("built above");
        let mut wheels: Vec<BodyId> = TRACTOR_WHEELS.iter().map(|w| id(w)).collect();
        if config.sower.is_some() {
            wheels.extend(SOWER_WHEELS.iter().map(|w| id(w)));
        }
        // The copies kept for the output are bound to the same model (they bound once there).
        let bind = |e: &mut dyn appell::ForceElement| {
            e.bind(&model)
                .map_err(|missing| ModelError::UnknownReference {
                    owner: e.name().to_string(),
                    missing,
                })
        };
        let mut tyres = tyres;
        for ty in &mut tyres {
            bind(ty)?;
        }
        let mut soil = soil;
        if let Some(s) = &mut soil {
            bind(s)?;
        }
        let mut governor = governor;
        bind(&mut governor)?;
        Ok(Self {
            front: id("front"),
            rear: id("rear"),
            sower: model.body_id("sower"),
            wheels,
            tyres,
            soil,
            governor,
            config: config.clone(),
            model,
            terrain,
        })
    }

    /// The initial state of a run: the machine at rest in static equilibrium on `terrain`
    /// where it stands (height, roll and pitch of the front half-frame, the oscillation pin,
    /// the sower's roll and pitch on the hitch; see [`Assembly::settle`]), then set moving
    /// forward at the working speed with each wheel spinning at $v / r_d$ for its static
    /// dynamic radius (no slip). Starting from equilibrium instead of the design geometry
    /// avoids a drop onto the tyres at $t = 0$, so that the transient the run's `settle` window
    /// discards is only the slip and governor building up. If the equilibrium solve fails
    /// (e.g. a parameter set with no equilibrium), the design geometry of
    /// [`Assembly::design_state`] is returned, as before.
    ///
    /// # Errors
    /// [`DynamicsError::NonFinite`](appell::DynamicsError::NonFinite) (`what` = `"speed"`)
    /// for a working speed that is not finite, before anything is computed; the errors of the
    /// kinematics.
    pub fn initial_state(&self, terrain: &dyn HeightField) -> Result<State, appell::DynamicsError> {
        let design = self.design_state(terrain)?;
        let Ok(q) = self.settle(&design.q) else {
            return Ok(design);
        };
        let model = &self.model;
        let mut u = vec![0.0; model.nu()];
        let mut ws = appell::Workspace::new(model);
        appell::kinematics::update_kinematics(model, &mut ws, &q, &u)?;
        let v = self.config.speed;
        u[model.u_index("front.vx").expect("velocity")] = v;
        let rolling = self
            .config
            .sower
            .as_ref()
            .filter(|s| s.wheel_spin == WheelSpin::Rolling)
            .map(|s| s.axle_height);
        let names = TRACTOR_WHEELS.iter().chain(SOWER_WHEELS.iter());
        for (i, (tyre, name)) in self.tyres.iter().zip(names).enumerate() {
            // A rolling sower wheel spins at its constraint's radius, a free one at r_d.
            let r = match rolling {
                Some(r) if i >= TRACTOR_WHEELS.len() => r,
                _ => tyre.state(&ws, &u).rd,
            };
            let k = model.u_index(&format!("spin_{name}")).expect("velocity");
            u[k] = if r > 0.0 { v / r } else { 0.0 };
        }
        appell::reduced::choose_partition(model, &mut ws, 0.0, &q)?;
        let mut vv = vec![0.0; model.nv()];
        appell::reduced::pseudo_from_velocities(&ws, &u, &mut vv);
        Ok(State { t: 0.0, q, v: vv })
    }

    /// Static equilibrium at rest, starting from the coordinates `q0`: the same machine built
    /// with the working speed 0 (governor target and feed-forward 0, no draft) and parked
    /// (forward motion and wheel spins held, as brakes would: on sloped ground the tyres'
    /// slip-based forces vanish at rest and nothing else holds it) on the same terrain, solved
    /// by [`crate::modes::equilibrium`] for the coordinates that have a stiffness at rest
    /// (front height, roll, pitch, the oscillation pin and the hitch's roll and pitch).
    /// Horizontal position, heading, ψ and the hitch yaw stay as in `q0`. With
    /// [`LateralModel::MagicFormula`] nothing holds the machine sideways on a cross slope and
    /// the solve may fail.
    ///
    /// Stiff tyres (far above the preset's) are pressed centimetres deep at the design
    /// geometry and the solve from there fails; then it continues from the equilibrium at the
    /// tyres capped at the preset-like stiffness 450 kN/m, raising the cap by steps of 3 until
    /// every tyre has its own.
    pub fn settle(&self, q0: &[f64]) -> Result<Vec<f64>, crate::modes::ModesError> {
        let direct = Self::settle_config(&self.config, &self.terrain, q0);
        let stiffest = self.config.sower.as_ref().map_or(0.0, |s| s.tyre.stiffness);
        let stiffest = stiffest.max(self.config.tractor.tyre.stiffness);
        let mut cap = 450e3;
        if direct.is_ok() || stiffest <= cap {
            return direct;
        }
        let mut q = q0.to_vec();
        loop {
            // Each tyre at its own stiffness, or at the cap of this stage if that is lower.
            let mut config = self.config.clone();
            let t = &mut config.tractor.tyre.stiffness;
            *t = t.min(cap);
            if let Some(sower) = &mut config.sower {
                sower.tyre.stiffness = sower.tyre.stiffness.min(cap);
            }
            q = Self::settle_config(&config, &self.terrain, &q)?;
            if cap >= stiffest {
                return Ok(q);
            }
            cap *= 3.0;
        }
    }

    /// [`Assembly::settle`] for `config` on `terrain`, one solve from `q0`.
    fn settle_config(
        config: &AssemblyConfig,
        terrain: &Arc<dyn HeightField>,
        q0: &[f64],
    ) -> Result<Vec<f64>, crate::modes::ModesError> {
        let mut rest = config.clone();
        rest.speed = 0.0;
        let parked = Assembly::build_with(&rest, Arc::clone(terrain), true)?;
        let stiff = parked.stiff_coordinates();
        let (q, _) = crate::modes::equilibrium(&parked.model, q0, &stiff)?;
        Ok(q)
    }

    /// The same machine at rest with the brakes on, on the same terrain: working speed 0
    /// (governor target and feed-forward 0, no draft), the front half-frame's forward motion
    /// and the wheel spins held by constraints (`park_x`, `brake_spin_*`). Its coordinates are
    /// this assembly's; the statics of [`Assembly::settle`] are solved on it.
    pub fn parked(&self) -> Result<Assembly, ModelError> {
        let mut config = self.config.clone();
        config.speed = 0.0;
        Assembly::build_with(&config, Arc::clone(&self.terrain), true)
    }

    /// The coordinates with a stiffness at rest, as [`Assembly::settle`] solves for them. The
    /// hitch yaw has none (the sower axle's no-side-slip condition lets it turn only while
    /// rolling): it stays at its symmetric value 0, like $X$, $Y$ and the heading.
    pub fn stiff_coordinates(&self) -> Vec<&'static str> {
        let mut stiff = vec!["front.z", "front.roll", "front.pitch", "oscillation"];
        if self.config.sower.is_some() {
            stiff.extend(["hitch.roll", "hitch.pitch"]);
        }
        stiff
    }

    /// The design geometry standing on the terrain under the tractor (height of the ground
    /// averaged under the four tractor wheels added to every $z$), at the articulation angle,
    /// moving forward at the working speed with the wheels spinning at $v / r$ (design axle
    /// height). The pseudo-velocities follow the model's partition at this configuration.
    /// The start of the equilibrium solve of [`Assembly::initial_state`].
    ///
    /// # Errors
    /// As [`Assembly::initial_state`].
    pub fn design_state(&self, terrain: &dyn HeightField) -> Result<State, appell::DynamicsError> {
        let speed = self.config.speed;
        if !speed.is_finite() {
            return Err(appell::DynamicsError::NonFinite {
                what: "speed",
                index: 0,
                value: speed,
            });
        }
        let t = &self.config.tractor;
        let model = &self.model;
        let half = t.track / 2.0;
        let ground = [
            terrain.h(t.front_axle, half),
            terrain.h(t.front_axle, -half),
            terrain.h(-t.rear_axle, half),
            terrain.h(-t.rear_axle, -half),
        ]
        .iter()
        .sum::<f64>()
            / 4.0;
        let mut q = vec![0.0; model.nq()];
        let mut u = vec![0.0; model.nu()];
        let set_q =
            |q: &mut [f64], name: &str, v: f64| q[model.q_index(name).expect("coordinate")] = v;
        set_q(&mut q, "front.x", t.front.com[0]);
        set_q(&mut q, "front.z", t.front.com[1] + ground);
        set_q(&mut q, "psi", t.articulation_angle);
        let v = self.config.speed;
        u[model.u_index("front.vx").expect("velocity")] = v;
        let spin_rate = v / t.axle_height;
        for w in TRACTOR_WHEELS {
            u[model.u_index(&format!("spin_{w}")).expect("velocity")] = spin_rate;
        }
        if let Some(s) = &self.config.sower {
            let rate = v / s.axle_height;
            for w in SOWER_WHEELS {
                u[model.u_index(&format!("spin_{w}")).expect("velocity")] = rate;
            }
        }
        let mut ws = appell::Workspace::new(model);
        appell::reduced::choose_partition(model, &mut ws, 0.0, &q)?;
        let mut vv = vec![0.0; model.nv()];
        appell::reduced::pseudo_from_velocities(&ws, &u, &mut vv);
        Ok(State { t: 0.0, q, v: vv })
    }

    /// Bodies of the tractor (front, rear, four wheels) for its combined centre of mass.
    pub fn tractor_bodies(&self) -> Vec<BodyId> {
        let mut v = vec![self.front, self.rear];
        v.extend(&self.wheels[..4]);
        v
    }
}
