//! Import of URDF robot descriptions (via the `urdf-rs` crate).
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
//! `<origin rpy>`. A link without `<inertial>` is massless. Limits, damping and geometry are
//! ignored. Element order in the file does not matter.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::builder::{ModelBuilder, WORLD};
use crate::error::{ElementKind, ModelError};
use crate::inertia::Inertia;
use crate::joint::JointKind;
use crate::model::Model;
use crate::spatial::{Mat3, Transform, Vec3};

/// How the URDF's root link is attached to the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum RootJoint {
    /// The root link is the world (fixed base, as Pinocchio's `buildModel` without a root joint).
    #[default]
    Fixed,
    /// The root link floats on a [`JointKind::Free`] joint named `root_joint`.
    Free,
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
    /// No link without a parent: the joints form a cycle, or there are no links.
    #[error("no root link (no links, or the joints form a cycle)")]
    NoRoot,
    /// The description is not a valid model.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// Reads a URDF file into a [`Model`].
pub fn load_urdf(path: impl AsRef<Path>, root: RootJoint) -> Result<Model, UrdfError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_urdf(&text, root)
}

/// Parses URDF text into a [`Model`].
pub fn parse_urdf(text: &str, root: RootJoint) -> Result<Model, UrdfError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse {
        message: escape_control(&e.to_string()),
    })?;
    check_names(&robot)?;
    builder_from_robot(&robot, root)?
        .build()
        .map_err(UrdfError::from)
}

/// `s` with its control characters escaped (`\n`, `\u{0}`, ...): one line.
fn escape_control(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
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
    let mut b = ModelBuilder::new();
    for link in &robot.links {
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
    // A parent that is no link leaves its child without a root above it: name it, rather
    // than report the missing root that follows.
    if let Some(j) = robot
        .joints
        .iter()
        .find(|j| !robot.links.iter().any(|l| l.name == j.parent.link))
    {
        return Err(UrdfError::Model(ModelError::UnknownParent {
            kind: ElementKind::Joint,
            name: j.name.clone(),
            parent: j.parent.link.clone(),
        }));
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
    let kind = match root {
        RootJoint::Fixed => JointKind::Fixed,
        RootJoint::Free => JointKind::Free,
    };
    b.joint(
        "root_joint",
        kind,
        WORLD,
        first.name.clone(),
        Transform::identity(),
    );
    Ok(b)
}
