//! Import of URDF robot descriptions (via the `urdf-rs` crate), and export of a model's tree
//! ([`write_urdf`], module `export`).
//!
//! | URDF joint | joint here |
//! |---|---|
//! | `revolute`, `continuous` | [`JointKind::Revolute`] about the normalised `<axis>` (default x) |
//! | `prismatic` | [`JointKind::Prismatic`] |
//! | `fixed` | merged: the child link's mass joins its parent body; the link stays a named [`Frame`](crate::Frame) |
//! | `floating` | [`JointKind::Free`] |
//! | `spherical` (urdf-rs extension) | [`JointKind::Spherical`] |
//! | `planar`, or any joint with `<mimic>` | [`UrdfError::Unsupported`] naming the joint |
//!
//! The joint frame is the parent link frame composed with `<origin xyz rpy>`, with
//! $R = R_z(\text{yaw}) R_y(\text{pitch}) R_x(\text{roll})$. `<inertial>` gives the mass,
//! the centre of mass (`<origin xyz>`) and the inertia tensor about it in the axes of
//! `<origin rpy>`. A link without `<inertial>` is massless. A mass of zero with a nonzero
//! inertia tensor is kept as it is (a body with rotational inertia only: its spatial inertia
//! is still positive semidefinite, see [`Inertia::validate`]), as Pinocchio does. Limits,
//! damping and geometry are ignored. Element order in the file does not matter.
//!
//! **The root.** The link that is no joint's child is the root link. [`RootJoint`] welds it
//! to the world ([`RootJoint::Fixed`]) or lets it float ([`RootJoint::Free`]) by a joint the
//! importer adds, named [`ROOT_JOINT`] (`root_joint`, or `root_joint_2`, ... if the file
//! already has a joint of that name).
//!
//! **A link named `world`** at the root, with no mass (no `<inertial>`, or mass 0; its inertia
//! tensor is then ignored), is the world itself, as in ROS, Gazebo and Drake: no body and no
//! root joint is made for it, and the file's joints from it attach the robot — a `fixed`
//! joint welds its child to the world at the joint's `<origin>` (the child stays a named
//! frame, fixed to the world), a `floating` joint makes it free, a `revolute` etc. joint
//! hinges it to the world. Several robots may hang from `world`. Such a file is loaded with
//! [`RootJoint::Fixed`]; [`RootJoint::Free`], a `world` link that is some joint's child or
//! that has a mass are [`UrdfError::WorldLink`]. (Pinocchio does not single out the name:
//! there a `world` link is an ordinary massless body welded to Pinocchio's own `universe`
//! frame, and a free-flyer root joint would make that body float.)

use std::path::{Path, PathBuf};

mod export;
pub use export::{UrdfExport, write_urdf};

use thiserror::Error;

use crate::builder::{ModelBuilder, WORLD};
use crate::error::{ElementKind, ModelError, escape_control};
use crate::inertia::Inertia;
use crate::joint::JointKind;
use crate::model::Model;
use crate::spatial::{Mat3, Transform, Vec3};

/// The name of the joint the importer adds between the world and the root link
/// ([`RootJoint`]), unless the URDF has a joint of that name: then the first of
/// `root_joint_2`, `root_joint_3`, ... that the URDF does not have. Either way it is the joint
/// of the model's first body (`model.bodies()[0].joint.name`) under [`RootJoint::Free`], and
/// the last name of [`Model::fixed_joints`] under [`RootJoint::Fixed`]. No joint is added when
/// the root link is `world` (see the [module docs](self)).
pub const ROOT_JOINT: &str = "root_joint";

/// How the URDF's root link is attached to the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum RootJoint {
    /// The root link is welded to the world at the origin (fixed base, as Pinocchio's
    /// `buildModel` without a root joint), by a fixed joint named [`ROOT_JOINT`]. A root
    /// link named `world` is the world itself, and the file's joints from it attach the robot.
    #[default]
    Fixed,
    /// The root link floats on a [`JointKind::Free`] joint named [`ROOT_JOINT`]. An error
    /// ([`WorldLinkViolation::FreeRoot`]) when the root link is `world`: give the base a
    /// `floating` joint from `world` in the file instead.
    Free,
}

/// Why a link named `world` cannot stand for the world.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum WorldLinkViolation {
    /// It is the child of a joint (the world is the root of the tree).
    Child {
        /// The joint.
        joint: String,
    },
    /// It has a mass (the world has none).
    Mass {
        /// The mass.
        mass: f64,
    },
    /// [`RootJoint::Free`] asks the root link, here the world, to float.
    FreeRoot,
}

impl std::fmt::Display for WorldLinkViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Child { joint } => write!(f, "it is the child of joint '{joint}'"),
            Self::Mass { mass } => write!(f, "it has mass {mass}"),
            Self::FreeRoot => f.write_str(
                "RootJoint::Free cannot make the world float (load with RootJoint::Fixed and \
                 give the base a 'floating' joint from 'world' in the file)",
            ),
        }
    }
}

/// Errors of URDF import.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The XML is malformed or does not match the URDF schema.
    #[error("malformed URDF: {message}")]
    Parse {
        /// The parser's message.
        message: String,
    },
    /// A joint uses a feature this crate does not support.
    #[error("joint '{joint}': unsupported {feature}")]
    Unsupported {
        /// The joint.
        joint: String,
        /// The feature (`"mimic"`, `"joint type planar"`).
        feature: &'static str,
    },
    /// More than one link has no parent joint.
    #[error("links '{first}' and '{second}' both have no parent joint (a URDF has one root)")]
    MultipleRoots {
        /// First root link.
        first: String,
        /// Second root link.
        second: String,
    },
    /// A link or joint name (or a joint's parent or child reference) holds a control
    /// character (a line break, ...), shown escaped.
    #[error("{element} name \"{name}\" contains a control character")]
    ControlCharacter {
        /// `link`, `joint`, `parent link` or `child link`.
        element: &'static str,
        /// The name, control characters escaped.
        name: String,
    },
    /// A link named `world` stands for the world (the ROS convention), but cannot: it is a
    /// joint's child, has a mass, or [`RootJoint::Free`] was asked for.
    #[error("link 'world' stands for the world, but {reason}")]
    WorldLink {
        /// What is wrong.
        reason: WorldLinkViolation,
    },
    /// [`write_urdf`]: the XML writer failed.
    #[error("cannot write URDF: {message}")]
    Write {
        /// The writer's message.
        message: String,
    },
    /// No link without a parent: the joints form a cycle, or there are no links.
    #[error("no root link (no links, or the joints form a cycle)")]
    NoRoot,
    /// The description is not a valid model.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// Reads a URDF file into a [`Model`].
pub fn load_urdf(path: impl AsRef<Path>, root: RootJoint) -> Result<Model, UrdfError> {
    load_urdf_builder(path, root)?
        .build()
        .map_err(UrdfError::from)
}

/// Parses URDF text into a [`Model`].
pub fn parse_urdf(text: &str, root: RootJoint) -> Result<Model, UrdfError> {
    parse_urdf_builder(text, root)?
        .build()
        .map_err(UrdfError::from)
}

/// Parses URDF text into a [`ModelBuilder`] holding its bodies, joints and frames, to which
/// constraints, force elements and frames can be added before
/// [`build`](ModelBuilder::build): a vehicle described in URDF with its wheels' rolling
/// constraints, say. [`parse_urdf`] is this followed by `build()`.
///
/// ```
/// use appell::urdf::{RootJoint, parse_urdf_builder};
/// use appell::{PointVelocity, Vec3};
///
/// // A sleigh on two slides and a heading hinge, with a knife edge at its origin.
/// let urdf = r#"<robot name="sleigh">
///   <link name="x"/><link name="y"/>
///   <link name="sleigh"><inertial><mass value="1.5"/>
///     <inertia ixx="0.2" iyy="0.2" izz="0.2" ixy="0" ixz="0" iyz="0"/></inertial></link>
///   <joint name="x" type="prismatic"><parent link="world_base"/><child link="x"/>
///     <axis xyz="1 0 0"/><limit lower="-1e3" upper="1e3" effort="0" velocity="0"/></joint>
///   <joint name="y" type="prismatic"><parent link="x"/><child link="y"/>
///     <axis xyz="0 1 0"/><limit lower="-1e3" upper="1e3" effort="0" velocity="0"/></joint>
///   <joint name="theta" type="continuous"><parent link="y"/><child link="sleigh"/>
///     <axis xyz="0 0 1"/></joint>
///   <link name="world_base"/>
/// </robot>"#;
/// let mut b = parse_urdf_builder(urdf, RootJoint::Fixed)?;
/// b.constraint(PointVelocity::knife_edge("blade", "sleigh", Vec3::zeros(), Vec3::y()));
/// let model = b.build()?;
/// assert_eq!((model.nu(), model.nv()), (3, 2));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse_urdf_builder(text: &str, root: RootJoint) -> Result<ModelBuilder, UrdfError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse {
        message: escape_control(&e.to_string()),
    })?;
    check_names(&robot)?;
    builder_from_robot(&robot, root)
}

/// Reads a URDF file into a [`ModelBuilder`] ([`parse_urdf_builder`]).
pub fn load_urdf_builder(
    path: impl AsRef<Path>,
    root: RootJoint,
) -> Result<ModelBuilder, UrdfError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_urdf_builder(&text, root)
}

/// Names end up in error messages (one line each): no control characters.
fn check_names(robot: &urdf_rs::Robot) -> Result<(), UrdfError> {
    let names = robot
        .links
        .iter()
        .map(|l| ("link", &l.name))
        .chain(robot.joints.iter().flat_map(|j| {
            [
                ("joint", &j.name),
                ("parent link", &j.parent.link),
                ("child link", &j.child.link),
            ]
        }));
    for (element, name) in names {
        if name.chars().any(char::is_control) {
            return Err(UrdfError::ControlCharacter {
                element,
                name: escape_control(name),
            });
        }
    }
    Ok(())
}

fn v3(v: &urdf_rs::Vec3) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}

fn pose(p: &urdf_rs::Pose) -> Transform {
    Transform::from_xyz_rpy(v3(&p.xyz), v3(&p.rpy))
}

fn builder_from_robot(robot: &urdf_rs::Robot, root: RootJoint) -> Result<ModelBuilder, UrdfError> {
    let world_link = robot.links.iter().find(|l| l.name == WORLD);
    if let Some(w) = world_link {
        if let Some(j) = robot.joints.iter().find(|j| j.child.link == WORLD) {
            return Err(UrdfError::WorldLink {
                reason: WorldLinkViolation::Child {
                    joint: j.name.clone(),
                },
            });
        }
        let mass = w.inertial.mass.value;
        if mass != 0.0 {
            return Err(UrdfError::WorldLink {
                reason: WorldLinkViolation::Mass { mass },
            });
        }
        if root == RootJoint::Free {
            return Err(UrdfError::WorldLink {
                reason: WorldLinkViolation::FreeRoot,
            });
        }
    }
    let mut b = ModelBuilder::new();
    for link in robot.links.iter().filter(|l| l.name != WORLD) {
        let i = &link.inertial;
        let t = &i.inertia;
        let tensor = Mat3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        b.body(
            link.name.clone(),
            Inertia::in_frame(i.mass.value, &pose(&i.origin), tensor),
        );
    }
    let mut is_child = std::collections::HashSet::new();
    for j in &robot.joints {
        if j.mimic.is_some() {
            return Err(UrdfError::Unsupported {
                joint: j.name.clone(),
                feature: "mimic",
            });
        }
        let axis = v3(&j.axis.xyz);
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                JointKind::Revolute { axis }
            }
            urdf_rs::JointType::Prismatic => JointKind::Prismatic { axis },
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            urdf_rs::JointType::Floating => JointKind::Free,
            urdf_rs::JointType::Spherical => JointKind::Spherical,
            urdf_rs::JointType::Planar => {
                return Err(UrdfError::Unsupported {
                    joint: j.name.clone(),
                    feature: "joint type planar",
                });
            }
        };
        is_child.insert(j.child.link.as_str());
        b.joint(
            j.name.clone(),
            kind,
            j.parent.link.clone(),
            j.child.link.clone(),
            pose(&j.origin),
        );
    }
    // A parent or child that is no link leaves links without a root above them, or a
    // second root: name it, rather than report the missing or extra root that follows.
    let is_link = |name: &str| robot.links.iter().any(|l| l.name == name);
    for j in &robot.joints {
        if !is_link(&j.parent.link) {
            return Err(UrdfError::Model(ModelError::UnknownParent {
                kind: ElementKind::Joint,
                name: j.name.clone(),
                parent: j.parent.link.clone(),
            }));
        }
        if !is_link(&j.child.link) {
            return Err(UrdfError::Model(ModelError::UnknownChild {
                joint: j.name.clone(),
                child: j.child.link.clone(),
            }));
        }
    }
    let mut roots = robot
        .links
        .iter()
        .filter(|l| !is_child.contains(l.name.as_str()));
    let first = roots.next().ok_or(UrdfError::NoRoot)?;
    if let Some(second) = roots.next() {
        return Err(UrdfError::MultipleRoots {
            first: first.name.clone(),
            second: second.name.clone(),
        });
    }
    if world_link.is_some() {
        // The root is the world itself: the file's own joints attach the robot to it.
        return Ok(b);
    }
    let kind = match root {
        RootJoint::Fixed => JointKind::Fixed,
        RootJoint::Free => JointKind::Free,
    };
    b.joint(
        root_joint_name(robot),
        kind,
        WORLD,
        first.name.clone(),
        Transform::identity(),
    );
    Ok(b)
}

/// [`ROOT_JOINT`], or, if the URDF has a joint of that name, the first of `root_joint_2`,
/// `root_joint_3`, ... that it has not.
fn root_joint_name(robot: &urdf_rs::Robot) -> String {
    let taken = |name: &str| robot.joints.iter().any(|j| j.name == name);
    std::iter::once(ROOT_JOINT.to_string())
        .chain((2..).map(|k| format!("{ROOT_JOINT}_{k}")))
        .find(|name| !taken(name))
        .expect("fewer joints than names")
}
