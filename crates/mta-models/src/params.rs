//! Parameters of the tractor and the sower, and the presets `KhTZ-242K` and `Vega-8 Profi`.
//!
//! Geometry is given in one *design frame* of the assembly standing straight on flat ground:
//! $x$ forward from the articulation hinge, $y$ to the left of the centre line, $z$ up from
//! the ground. Each body's frame has its origin at the body's centre of mass and axes parallel
//! to the design frame. Every preset value carries its source in [`PROVENANCE`].

use serde::{Deserialize, Serialize};

use crate::soil::SoilParams;
use crate::tyre::{MagicFormula, RollingResistance, SkidPolynomial, Traction, TyreParams};

/// Mass properties of a frame body.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyParams {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass $(x, z)$ in the design frame, m (the body is symmetric in $y$).
    pub com: [f64; 2],
    /// Principal moments about the centre of mass $(J_x, J_y, J_z)$, kg m².
    pub inertia: [f64; 3],
}

/// Mass properties of a wheel (rim and tyre).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelParams {
    /// Mass, kg.
    pub mass: f64,
    /// Spin moment of inertia $J_k$, kg m².
    pub spin_inertia: f64,
    /// Moment of inertia about a diameter, kg m².
    pub diametral_inertia: f64,
}

/// How the lateral motion of the axles is modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LateralModel {
    /// No side slip at each axle: the paper's "instantaneous centre of velocities"
    /// (nonholonomic knife edges).
    #[default]
    Constraint,
    /// Magic Formula side forces limited by adhesion.
    MagicFormula,
}

/// How the driven wheels' spin rates are tied together.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Driveline {
    /// Locked 4WD driveline: equal relative spin rates of the four wheels, as a velocity
    /// constraint ([`crate::drive::DrivelineLock`]).
    #[default]
    Rigid,
    /// Each wheel free on its spin joint, pulled towards the mean spin rate by the torque
    /// coupling `driveline_lock` of the speed governor.
    Coupled,
}

/// How the spin of the sower's (towed, undriven) support wheels is modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum WheelSpin {
    /// Rolling without longitudinal slip at the design rolling radius `axle_height`
    /// (the paper's eq. (1), no-skid rolling), as a velocity constraint: the spin follows
    /// the wheel's forward speed and the rolling resistance reaches the frame through it.
    #[default]
    Rolling,
    /// Spin dynamics (5) with the tyre's longitudinal force law; its slip mode
    /// ($\lambda \approx -C_\kappa r^2/(J_k v)$) is stiff for light wheels.
    Dynamic,
}

/// The articulated tractor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractorParams {
    /// Front half-frame.
    pub front: BodyParams,
    /// Rear half-frame.
    pub rear: BodyParams,
    /// Each of the four wheels.
    pub wheel: WheelParams,
    /// Tyres (all four).
    pub tyre: TyreParams,
    /// Distance from the hinge to the front axle $l_1$, m.
    pub front_axle: f64,
    /// Distance from the hinge to the rear axle $l_2$, m.
    pub rear_axle: f64,
    /// Track width, m.
    pub track: f64,
    /// Height of the articulation hinge, m.
    pub hinge_height: f64,
    /// Design height of the wheel centres, m.
    pub axle_height: f64,
    /// Constant articulation angle ψ, rad (positive: front half turned left).
    pub articulation_angle: f64,
    /// Roll stiffness of the oscillation pin, N m/rad (0: free pin).
    pub oscillation_stiffness: f64,
    /// Roll damping of the oscillation pin, N m s/rad.
    pub oscillation_damping: f64,
    /// Lateral model of the axles.
    pub lateral: LateralModel,
    /// Gain of the speed governor, N m per m/s (all wheels together).
    pub governor_gain: f64,
    /// Largest drive torque per wheel, N m.
    pub max_wheel_torque: f64,
    /// Coupling of the driven wheels' spin rates through the driveline, N m s/rad: a wheel
    /// spinning faster than the mean gets less torque (a locked 4WD driveline's effect).
    pub driveline_lock: f64,
    /// Driveline model: `rigid` (locked, a constraint) or `coupled` (torque coupling
    /// `driveline_lock`).
    pub driveline: Driveline,
    /// Hitch point $D_{hr}$ on the rear half-frame $(x, z)$, design frame, m.
    pub hitch: [f64; 2],
}

/// The trailed sower.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SowerParams {
    /// Sower frame.
    pub frame: BodyParams,
    /// Each of the two support wheels.
    pub wheel: WheelParams,
    /// Support-wheel tyres.
    pub tyre: TyreParams,
    /// $x$ of the support wheels' axle, design frame, m.
    pub wheel_x: f64,
    /// Track of the support wheels, m.
    pub wheel_track: f64,
    /// Design height of the support wheels' centres, m.
    pub axle_height: f64,
    /// Working width, m.
    pub width: f64,
    /// Number of seeding rows. Descriptive: it changes no force, since the
    /// [`soil`](Self::soil) parameters are totals over all rows.
    pub rows: u32,
    /// $x$ of the openers' line, design frame, m.
    pub opener_x: f64,
    /// Number of opener groups across the width (points where the soil acts).
    pub opener_groups: u32,
    /// Soil reaction.
    pub soil: SoilParams,
    /// Spin model of the support wheels: `rolling` (no slip) or `dynamic`.
    pub wheel_spin: WheelSpin,
}

/// Source of one preset value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Provenance {
    /// Parameter path (as in a scenario file).
    pub key: &'static str,
    /// Where the value comes from.
    pub source: &'static str,
}

/// Where every preset value comes from.
pub const PROVENANCE: &[Provenance] = &[
    Provenance {
        key: "tractor mass, wheels included (8600 kg)",
        source: "paper, Sec. 5.2",
    },
    Provenance {
        key: "tractor.front.mass / tractor.rear.mass (60/40 of 7600 kg)",
        source: "estimate: typical articulated 4WD split (MODELS.md)",
    },
    Provenance {
        key: "tractor.wheel.mass (250 kg)",
        source: "estimate: 21.3R24 tyre ~150 kg plus rim and hub",
    },
    Provenance {
        key: "tractor.front.inertia, tractor.rear.inertia",
        source: "estimate: uniform boxes 2.4 x 2.0 x 1.6 m (front), 2.0 x 2.0 x 1.4 m (rear)",
    },
    Provenance {
        key: "tractor.front_axle + tractor.rear_axle (2.86 m), hinge at mid-wheelbase",
        source: "KhTZ-17221 class, recollection (MODELS.md)",
    },
    Provenance {
        key: "tractor.track (1.86 m)",
        source: "KhTZ-17221, recollection (MODELS.md)",
    },
    Provenance {
        key: "tractor.tyre.free_radius (0.75 m)",
        source: "paper: dynamic radius 0.68-0.75 m; 21.3R24 class tyre",
    },
    Provenance {
        key: "tractor.tyre.stiffness (450 kN/m)",
        source: "495/70R24 at 1-3 bar: 330-650 kN/m, Keen (FISITA EAEC01/01041)",
    },
    Provenance {
        key: "tractor.tyre.damping (3 kN s/m)",
        source: "damping ratio 0.02-0.06, Kising & Göhlich 1989",
    },
    Provenance {
        key: "tractor.wheel.spin_inertia (60 kg m²)",
        source: "estimate within 40-80 kg m² (MODELS.md)",
    },
    Provenance {
        key: "tractor.tyre.rolling (mu = 0.10)",
        source: "seedbed: between Brixius (0.06) and textbook 0.16-0.18 (MODELS.md)",
    },
    Provenance {
        key: "tractor.tyre.traction (skid polynomial)",
        source: "paper eq. (6), garbled; reading documented in tyre::skid",
    },
    Provenance {
        key: "tractor.hinge_height (0.9 m), CoM heights (1.0 / 0.9 m)",
        source: "estimate (CoM about 1 m high, MODELS.md)",
    },
    Provenance {
        key: "tractor.governor_gain",
        source: "estimate: speed error below 1 % at 2.8 m/s",
    },
    Provenance {
        key: "tractor.driveline (rigid)",
        source: "estimate: 4WD with locked axles and no centre differential, as articulated tractors of the T-150K/KhTZ family drive both axles through one shaft",
    },
    Provenance {
        key: "sower.wheel_spin (rolling)",
        source: "paper eq. (1), no-skid rolling, for the towed support wheels",
    },
    Provenance {
        key: "sower.frame.mass (2500 kg)",
        source: "Vega-8 Profi class 2-3 t, recollection (MODELS.md)",
    },
    Provenance {
        key: "sower.width (5.6 m), sower.rows (8)",
        source: "recollection (MODELS.md)",
    },
    Provenance {
        key: "sower.soil.draft (7.2 kN)",
        source: "ASAE D497, drawn planter, seeding only, about 900 N per row",
    },
    Provenance {
        key: "sower.soil.stiffness, sower.soil.damping, sower.soil.depth",
        source: "estimate: openers carry about 30 % of the frame weight at 5 cm depth; damping ratio of the frame on soil about 0.5",
    },
    Provenance {
        key: "sower.tyre (free radius 0.45 m, 200 kN/m)",
        source: "estimate: small implement tyre",
    },
    Provenance {
        key: "sower geometry (hitch 1.6 m behind the rear axle, CoM 2.6 m behind the hitch)",
        source: "estimate",
    },
];

impl TractorParams {
    /// The KhTZ-242K preset.
    pub fn khtz_242k() -> Self {
        let tyre = TyreParams {
            free_radius: 0.75,
            stiffness: 450e3,
            damping: 3.0e3,
            rolling: RollingResistance::Constant { mu: 0.10 },
            traction: Traction::Skid(SkidPolynomial::default()),
            lateral: MagicFormula::lateral_soil(),
            adhesion: 0.6,
            slip_speed: 0.1,
            patch_length: 0.2,
        };
        let front_mass = 0.6 * 7600.0;
        let rear_mass = 0.4 * 7600.0;
        Self {
            front: BodyParams {
                mass: front_mass,
                com: [0.75, 1.0],
                inertia: box_inertia(front_mass, 2.4, 2.0, 1.6),
            },
            rear: BodyParams {
                mass: rear_mass,
                com: [-0.85, 0.9],
                inertia: box_inertia(rear_mass, 2.0, 2.0, 1.4),
            },
            wheel: WheelParams {
                mass: 250.0,
                spin_inertia: 60.0,
                diametral_inertia: 35.0,
            },
            tyre,
            front_axle: 1.43,
            rear_axle: 1.43,
            track: 1.86,
            hinge_height: 0.9,
            axle_height: 0.70,
            articulation_angle: 0.0,
            oscillation_stiffness: 0.0,
            oscillation_damping: 2.0e3,
            lateral: LateralModel::Constraint,
            governor_gain: 4.0e4,
            max_wheel_torque: 2.0e4,
            driveline_lock: 3.0e4,
            driveline: Driveline::Rigid,
            hitch: [-3.0, 0.55],
        }
    }
    /// Total mass, wheels included.
    pub fn total_mass(&self) -> f64 {
        self.front.mass + self.rear.mass + 4.0 * self.wheel.mass
    }
}

impl SowerParams {
    /// The Vega-8 Profi preset.
    pub fn vega_8_profi() -> Self {
        let tyre = TyreParams {
            free_radius: 0.45,
            stiffness: 200e3,
            damping: 1.5e3,
            rolling: RollingResistance::Constant { mu: 0.10 },
            traction: Traction::MagicFormula(MagicFormula::longitudinal_soil()),
            lateral: MagicFormula::lateral_soil(),
            adhesion: 0.6,
            slip_speed: 0.1,
            patch_length: 0.15,
        };
        let mass = 2500.0;
        Self {
            frame: BodyParams {
                mass,
                com: [-5.6, 0.8],
                inertia: box_inertia(mass, 2.0, 5.6, 1.2),
            },
            wheel: WheelParams {
                mass: 60.0,
                spin_inertia: 4.0,
                diametral_inertia: 2.5,
            },
            tyre,
            wheel_x: -5.2,
            wheel_track: 3.0,
            axle_height: 0.43,
            width: 5.6,
            rows: 8,
            opener_x: -6.4,
            opener_groups: 4,
            soil: SoilParams {
                depth: 0.05,
                stiffness: 2.0e5,
                damping: 3.0e4,
                draft: 7.2e3,
                draft_speed: 0.2,
                footprint: 1.0,
            },
            wheel_spin: WheelSpin::Rolling,
        }
    }
}

/// Principal moments of a uniform box of mass `m` and sides `lx`, `ly`, `lz`.
pub fn box_inertia(m: f64, lx: f64, ly: f64, lz: f64) -> [f64; 3] {
    [
        m * (ly * ly + lz * lz) / 12.0,
        m * (lx * lx + lz * lz) / 12.0,
        m * (lx * lx + ly * ly) / 12.0,
    ]
}
