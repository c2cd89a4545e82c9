//! Export of a [`Model`]'s tree as URDF ([`write_urdf`]).
//!
//! | here | URDF written |
//! |---|---|
//! | a body | a `<link>` with the body's mass properties (every link merged into it included) |
//! | the world | a massless `world` link, the root (read back as the world, see the [module docs](super)) |
//! | [`JointKind::Revolute`] | `continuous`, or `revolute` with limits $\pm$[`revolute_limit`](UrdfExport::revolute_limit) |
//! | [`JointKind::Prismatic`] | `prismatic` with limits $\pm$[`prismatic_limit`](UrdfExport::prismatic_limit) |
//! | [`JointKind::Spherical`] | `spherical` (the urdf-rs extension this crate reads), or three `revolute`s |
//! | [`JointKind::Free`] | `floating`, or three `prismatic`s and three `revolute`s |
//! | a frame that is not a body's own link | a massless link on a `fixed` joint |
//! | (optional) a body's mass distribution | its inertia-equivalent box as the link's `<visual>` ([`inertia_boxes`](UrdfExport::inertia_boxes)) |
//!
//! With [`one_dof_joints`](UrdfExport::one_dof_joints) a spherical joint `J` becomes the
//! chain `J.yaw` (about $z$), `J.pitch` ($y$), `J.roll` ($x$) through massless links, and a
//! free joint the prismatic joints `J.x`, `J.y`, `J.z` along the parent's axes followed by the
//! same three revolutes: the same configurations as the Cardan coordinates
//! $R = R_z(\gamma) R_y(\beta) R_x(\alpha)$, with one joint named after each coordinate of
//! [`Model::q_names`], and joint rates $\dot q$ in place of the body-axis angular velocity.
//! That form is for readers without ball or free joints in URDF (urdfdom, and so Pinocchio's
//! fixed-base tools).
//!
//! Constraints and force elements have no URDF form and are not written; neither are the
//! links merged into a body one by one (their mass is in the body's link; the frames stay, as
//! massless links). Numbers are written in Rust's shortest round-trip form, so loading the
//! file back gives the same tree up to the rounding of the `rpy` angles of the joint and
//! frame origins (test `crates/appell/tests/urdf_export.rs`).

use std::collections::HashSet;

use crate::builder::WORLD;
use crate::joint::JointKind;
use crate::model::{Body, Model};
use crate::spatial::{Mat3, Transform, Vec3};

use super::UrdfError;

/// How [`write_urdf`] writes the joints that URDF readers treat differently.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct UrdfExport {
    /// The `<robot name>`.
    pub robot_name: String,
    /// Spherical and free joints as chains of one-DOF joints (module docs).
    pub one_dof_joints: bool,
    /// `None`: revolute joints as `continuous` (unbounded, as in the model). `Some(a)`: as
    /// `revolute` with limits $\pm a$ rad, for readers that give `continuous` joints two
    /// coordinates (Pinocchio's `(cos, sin)`).
    pub revolute_limit: Option<f64>,
    /// Limits $\pm$ this many metres on every prismatic joint (URDF requires limits there;
    /// the model has none). Default 1000.
    pub prismatic_limit: f64,
    /// Draw each body with mass as its inertia-equivalent box (a `<visual>`): the uniform
    /// box of the body's mass with the same central inertia, at the centre of mass, along
    /// the principal axes, edges $a_i = \sqrt{6 (J_j + J_k - J_i)/m}$ from the principal
    /// moments $J_i$. The model has no geometry of its own; this makes a viewer show the mass
    /// distribution (as Drake's and MuJoCo's inertia displays do). Default off.
    pub inertia_boxes: bool,
}

impl UrdfExport {
    /// With [`robot_name`](Self::robot_name) set.
    pub fn with_robot_name(mut self, name: impl Into<String>) -> Self {
        self.robot_name = name.into();
        self
    }
    /// With [`one_dof_joints`](Self::one_dof_joints) set.
    pub fn with_one_dof_joints(mut self, on: bool) -> Self {
        self.one_dof_joints = on;
        self
    }
    /// With [`revolute_limit`](Self::revolute_limit) set.
    pub fn with_revolute_limit(mut self, limit: Option<f64>) -> Self {
        self.revolute_limit = limit;
        self
    }
    /// With [`prismatic_limit`](Self::prismatic_limit) set.
    pub fn with_prismatic_limit(mut self, limit: f64) -> Self {
        self.prismatic_limit = limit;
        self
    }
    /// With [`inertia_boxes`](Self::inertia_boxes) set.
    pub fn with_inertia_boxes(mut self, on: bool) -> Self {
        self.inertia_boxes = on;
        self
    }
}

impl Default for UrdfExport {
    fn default() -> Self {
        Self {
            robot_name: "model".into(),
            one_dof_joints: false,
            revolute_limit: None,
            prismatic_limit: 1e3,
            inertia_boxes: false,
        }
    }
}

/// The tree of `model` as URDF text (module docs): every body a link, every joint a joint
/// (or a chain of them), every frame a massless link.
///
/// ```
/// use appell::urdf::{RootJoint, UrdfExport, parse_urdf, write_urdf};
/// use appell::{Inertia, JointKind, ModelBuilder, Transform, Vec3, WORLD};
///
/// let mut b = ModelBuilder::new();
/// b.body("base", Inertia::cuboid(10.0, Vec3::zeros(), Vec3::new(1.0, 0.5, 0.2)));
/// b.body("wheel", Inertia::diagonal(2.0, Vec3::zeros(), 0.1, 0.2, 0.1));
/// b.joint("base_joint", JointKind::Free, WORLD, "base", Transform::identity());
/// let hub = Transform::from_translation(Vec3::new(0.4, 0.3, 0.0));
/// b.joint("spin", JointKind::Revolute { axis: Vec3::y() }, "base", "wheel", hub);
/// let model = b.build()?;
///
/// let text = write_urdf(&model, &UrdfExport::default())?;
/// let back = parse_urdf(&text, RootJoint::Fixed)?;
/// assert_eq!(back.q_names(), model.q_names());
/// assert_eq!(back.total_mass(), model.total_mass());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_urdf(model: &Model, options: &UrdfExport) -> Result<String, UrdfError> {
    let mut w = Writer {
        links: Vec::new(),
        joints: Vec::new(),
        taken: model
            .bodies()
            .iter()
            .flat_map(|b| [b.name.clone(), b.joint.name.clone()])
            .chain(model.frames().iter().map(|f| f.name.clone()))
            .chain(model.fixed_joints().iter().cloned())
            .chain([WORLD.to_string()])
            .collect(),
        options,
    };
    w.links.push(massless_link(WORLD));
    for body in model.bodies() {
        let mut link = body_link(body);
        if options.inertia_boxes {
            link.visual.extend(inertia_box(&body.inertia));
        }
        w.links.push(link);
        let parent = body
            .parent
            .map_or(WORLD, |p| model.body(p).name.as_str())
            .to_string();
        w.joint(body, parent);
    }
    for frame in model.frames() {
        let own_link = frame.body.is_some_and(|b| {
            model.body(b).name == frame.name && frame.placement == Transform::identity()
        });
        if own_link {
            continue;
        }
        let parent = frame.body.map_or(WORLD, |b| model.body(b).name.as_str());
        w.links.push(massless_link(&frame.name));
        let name = w.fresh(&format!("{}_fixed", frame.name));
        w.joints.push(joint(
            name,
            urdf_rs::JointType::Fixed,
            &frame.placement,
            parent,
            &frame.name,
            Vec3::x(),
            urdf_rs::JointLimit::default(),
        ));
    }
    let robot = urdf_rs::Robot {
        name: options.robot_name.clone(),
        version: None,
        links: w.links,
        joints: w.joints,
        materials: Vec::new(),
    };
    urdf_rs::write_to_string(&robot).map_err(|e| UrdfError::Write {
        message: e.to_string(),
    })
}

struct Writer<'o> {
    links: Vec<urdf_rs::Link>,
    joints: Vec<urdf_rs::Joint>,
    /// Every name in use, so that the links and joints the export adds are unique.
    taken: HashSet<String>,
    options: &'o UrdfExport,
}

impl Writer<'_> {
    /// `base`, or `base_2`, `base_3`, ... if taken; then taken.
    fn fresh(&mut self, base: &str) -> String {
        let name = std::iter::once(base.to_string())
            .chain((2..).map(|k| format!("{base}_{k}")))
            .find(|n| !self.taken.contains(n))
            .expect("fewer names than integers");
        self.taken.insert(name.clone());
        name
    }

    fn revolute(&self) -> (urdf_rs::JointType, urdf_rs::JointLimit) {
        match self.options.revolute_limit {
            None => (
                urdf_rs::JointType::Continuous,
                urdf_rs::JointLimit::default(),
            ),
            Some(a) => (urdf_rs::JointType::Revolute, limits(a)),
        }
    }

    /// The joint of `body` from the link `parent`, or its chain of one-DOF joints.
    fn joint(&mut self, body: &Body, parent: String) {
        let j = &body.joint;
        let kind = j.kind;
        let (ty, limit, axis) = match kind {
            JointKind::Fixed => (
                urdf_rs::JointType::Fixed,
                urdf_rs::JointLimit::default(),
                Vec3::x(),
            ),
            JointKind::Revolute { axis } => {
                let (ty, limit) = self.revolute();
                (ty, limit, axis)
            }
            JointKind::Prismatic { axis } => (
                urdf_rs::JointType::Prismatic,
                limits(self.options.prismatic_limit),
                axis,
            ),
            JointKind::Spherical | JointKind::Free if self.options.one_dof_joints => {
                return self.chain(body, parent);
            }
            JointKind::Spherical => (
                urdf_rs::JointType::Spherical,
                urdf_rs::JointLimit::default(),
                Vec3::x(),
            ),
            JointKind::Free => (
                urdf_rs::JointType::Floating,
                urdf_rs::JointLimit::default(),
                Vec3::x(),
            ),
        };
        self.joints.push(joint(
            j.name.clone(),
            ty,
            &j.placement,
            &parent,
            &body.name,
            axis,
            limit,
        ));
    }

    /// A spherical or free joint as one-DOF joints named after its coordinates (module docs).
    fn chain(&mut self, body: &Body, parent: String) {
        let j = &body.joint;
        let translations = if j.kind == JointKind::Free {
            &[("x", Vec3::x()), ("y", Vec3::y()), ("z", Vec3::z())][..]
        } else {
            &[]
        };
        let rotations = [
            ("yaw", Vec3::z()),
            ("pitch", Vec3::y()),
            ("roll", Vec3::x()),
        ];
        let steps = translations.len() + rotations.len();
        let mut from = parent;
        let mut placement = j.placement;
        let prismatic = limits(self.options.prismatic_limit);
        for (k, (suffix, axis, rotates)) in translations
            .iter()
            .map(|&(s, a)| (s, a, false))
            .chain(rotations.iter().map(|&(s, a)| (s, a, true)))
            .enumerate()
        {
            let to = if k + 1 == steps {
                body.name.clone()
            } else {
                let link = self.fresh(&format!("{}.{suffix}_link", j.name));
                self.links.push(massless_link(&link));
                link
            };
            let (ty, limit) = if rotates {
                self.revolute()
            } else {
                (urdf_rs::JointType::Prismatic, prismatic.clone())
            };
            let name = self.fresh(&format!("{}.{suffix}", j.name));
            self.joints
                .push(joint(name, ty, &placement, &from, &to, axis, limit));
            placement = Transform::identity();
            from = to;
        }
    }
}

fn limits(a: f64) -> urdf_rs::JointLimit {
    urdf_rs::JointLimit {
        lower: -a,
        upper: a,
        ..Default::default()
    }
}

fn uvec(v: Vec3) -> urdf_rs::Vec3 {
    urdf_rs::Vec3([v.x, v.y, v.z])
}

fn origin(x: &Transform) -> urdf_rs::Pose {
    urdf_rs::Pose {
        xyz: uvec(x.translation),
        rpy: uvec(rpy(&x.rotation)),
    }
}

/// Roll, pitch and yaw of $R = R_z(\text{yaw}) R_y(\text{pitch}) R_x(\text{roll})$, also at
/// pitch $\pm\pi/2$ (where [`zyx_angles`](crate::spatial::zyx_angles) loses the yaw; here
/// the roll takes it).
fn rpy(r: &Mat3) -> Vec3 {
    let cb = r[(0, 0)].hypot(r[(1, 0)]);
    let pitch = (-r[(2, 0)]).atan2(cb);
    if cb > 1e-12 {
        Vec3::new(
            r[(2, 1)].atan2(r[(2, 2)]),
            pitch,
            r[(1, 0)].atan2(r[(0, 0)]),
        )
    } else {
        // R = R_y(±π/2) R_x(roll): yaw folded into the roll.
        Vec3::new((-r[(1, 2)]).atan2(r[(1, 1)]), pitch, 0.0)
    }
}

fn joint(
    name: String,
    joint_type: urdf_rs::JointType,
    placement: &Transform,
    parent: &str,
    child: &str,
    axis: Vec3,
    limit: urdf_rs::JointLimit,
) -> urdf_rs::Joint {
    urdf_rs::Joint {
        name,
        joint_type,
        origin: origin(placement),
        parent: urdf_rs::LinkName {
            link: parent.into(),
        },
        child: urdf_rs::LinkName { link: child.into() },
        axis: urdf_rs::Axis { xyz: uvec(axis) },
        limit,
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    }
}

fn massless_link(name: &str) -> urdf_rs::Link {
    urdf_rs::Link {
        name: name.into(),
        inertial: urdf_rs::Inertial::default(),
        visual: Vec::new(),
        collision: Vec::new(),
    }
}

fn body_link(body: &Body) -> urdf_rs::Link {
    let i = &body.inertia;
    // Merged links leave the tensor symmetric only to rounding: write the mean of both halves.
    let t = (i.inertia + i.inertia.transpose()) * 0.5;
    urdf_rs::Link {
        name: body.name.clone(),
        inertial: urdf_rs::Inertial {
            origin: urdf_rs::Pose {
                xyz: uvec(i.com),
                rpy: urdf_rs::Vec3([0.0; 3]),
            },
            mass: urdf_rs::Mass { value: i.mass },
            inertia: urdf_rs::Inertia {
                ixx: t[(0, 0)],
                ixy: t[(0, 1)],
                ixz: t[(0, 2)],
                iyy: t[(1, 1)],
                iyz: t[(1, 2)],
                izz: t[(2, 2)],
            },
        },
        visual: Vec::new(),
        collision: Vec::new(),
    }
}

/// The inertia-equivalent box of `i` ([`UrdfExport::inertia_boxes`]); none for a massless body.
fn inertia_box(i: &crate::inertia::Inertia) -> Option<urdf_rs::Visual> {
    if i.mass <= 0.0 {
        return None;
    }
    let eig = ((i.inertia + i.inertia.transpose()) * 0.5).symmetric_eigen();
    let mut axes = eig.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    let j = eig.eigenvalues;
    let edge = |k: usize| {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        (6.0 * (j[a] + j[b] - j[k]) / i.mass).max(0.0).sqrt()
    };
    Some(urdf_rs::Visual {
        name: None,
        origin: origin(&Transform::new(axes, i.com)),
        geometry: urdf_rs::Geometry::Box {
            size: urdf_rs::Vec3([edge(0), edge(1), edge(2)]),
        },
        material: None,
    })
}
