//! The validated, immutable multibody model.

use std::collections::HashMap;

use crate::inertia::Inertia;
use crate::joint::JointKind;
use crate::spatial::{SpatialInertia, Transform, Vec3};

/// Index of a (dynamic) body in a [`Model`]; bodies are stored parents first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub(crate) usize);

impl BodyId {
    /// Position of the body in [`Model::bodies`].
    pub fn index(self) -> usize {
        self.0
    }
}

/// Index of a named frame in a [`Model`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub(crate) usize);

impl FrameId {
    /// Position of the frame in [`Model::frames`].
    pub fn index(self) -> usize {
        self.0
    }
}

/// The joint that connects a body to its parent.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Unique joint name.
    pub name: String,
    /// Kind and parameters (axes normalised).
    pub kind: JointKind,
    /// Pose of the joint frame in the parent body's frame (world frame for a root body).
    pub placement: Transform,
    /// Index of the joint's first coordinate in `q`.
    pub q_index: usize,
    /// Index of the joint's first velocity in `u`.
    pub u_index: usize,
}

impl Joint {
    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.kind.nq()
    }
    /// Number of velocities.
    pub fn nu(&self) -> usize {
        self.kind.nu()
    }
}

/// A rigid body of the dynamics: one or more links welded by fixed joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name (that of its first link).
    pub name: String,
    /// Parent body; `None` for a body attached to the world.
    pub parent: Option<BodyId>,
    /// Joint to the parent.
    pub joint: Joint,
    /// Mass properties in the body frame, including every link merged into the body.
    pub inertia: Inertia,
    /// The same as a spatial inertia about the body-frame origin.
    pub(crate) spatial: SpatialInertia,
}

/// A named frame fixed to a body (or to the world). Every link of the source description is
/// kept as a frame, including links merged into their parents by fixed joints, together with
/// the link's own mass properties.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Unique frame name.
    pub name: String,
    /// Body the frame is fixed to; `None` for the world.
    pub body: Option<BodyId>,
    /// Pose of the frame in the body frame (world frame when `body` is `None`).
    pub placement: Transform,
    /// Mass properties of the link this frame stands for (in the frame's own axes), if any.
    pub inertia: Option<Inertia>,
}

/// A validated multibody tree. Immutable: build it with [`ModelBuilder`](crate::ModelBuilder).
///
/// Coordinates `q` (length [`nq`](Self::nq)) and velocities `u` (length [`nu`](Self::nu)) are
/// ordered joint by joint in body order, parents first.
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) bodies: Vec<Body>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity: Vec3,
    pub(crate) nq: usize,
    pub(crate) nu: usize,
    pub(crate) body_index: HashMap<String, BodyId>,
    pub(crate) joint_index: HashMap<String, BodyId>,
    pub(crate) frame_index: HashMap<String, FrameId>,
    pub(crate) q_names: Vec<String>,
    pub(crate) u_names: Vec<String>,
    pub(crate) fixed_joints: Vec<String>,
    /// For each velocity column, the body whose joint owns it.
    pub(crate) u_body: Vec<BodyId>,
    pub(crate) constraints: Vec<Box<dyn crate::constraint::Constraint>>,
    pub(crate) forces: Vec<Box<dyn crate::force::ForceElement>>,
    /// Total number of constraint rows.
    pub(crate) n_rows: usize,
    /// Evaluation choices derived from the tree once, when it is built.
    pub(crate) plan: crate::plan::Plan,
}

impl Model {
    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// Number of joint velocities (degrees of freedom of the tree).
    pub fn nu(&self) -> usize {
        self.nu
    }
    /// Number of bodies.
    pub fn n_bodies(&self) -> usize {
        self.bodies.len()
    }
    /// Gravity acceleration in world coordinates (default $(0, 0, -9.81)$ m/s²).
    pub fn gravity(&self) -> Vec3 {
        self.gravity
    }
    /// Bodies in parent-before-child order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// One body.
    pub fn body(&self, id: BodyId) -> &Body {
        &self.bodies[id.0]
    }
    /// Ids of all bodies, parents first.
    pub fn body_ids(&self) -> impl Iterator<Item = BodyId> + '_ {
        (0..self.bodies.len()).map(BodyId)
    }
    /// Named frames (every link, plus user frames).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    /// One frame.
    pub fn frame(&self, id: FrameId) -> &Frame {
        &self.frames[id.0]
    }
    /// Looks up a body by name.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.body_index.get(name).copied()
    }
    /// Looks up a movable joint by name; returns the body it moves.
    pub fn joint_body(&self, name: &str) -> Option<BodyId> {
        self.joint_index.get(name).copied()
    }
    /// Looks up a movable joint by name.
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joint_body(name).map(|b| &self.bodies[b.0].joint)
    }
    /// Looks up a frame by name.
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frame_index.get(name).copied()
    }
    /// The body a named frame moves with, and the frame's pose in that body's frame: a body's
    /// own name gives the body at the identity; a link merged into its parent by a fixed
    /// joint, or a user frame, gives the body it is fixed to and its placement there. `None`
    /// for an unknown name and for a frame fixed to the world (it moves with no body).
    pub fn body_of_frame(&self, name: &str) -> Option<(BodyId, Transform)> {
        let frame = self.frame(self.frame_id(name)?);
        Some((frame.body?, frame.placement))
    }
    /// Names of the coordinates, in `q` order: a one-coordinate joint's name, or
    /// `joint.suffix` for multi-coordinate joints (see [`JointKind::q_suffixes`]).
    pub fn q_names(&self) -> &[String] {
        &self.q_names
    }
    /// Names of the velocities, in `u` order (see [`JointKind::u_suffixes`]).
    pub fn u_names(&self) -> &[String] {
        &self.u_names
    }
    /// Names of the fixed joints that were merged away.
    pub fn fixed_joints(&self) -> &[String] {
        &self.fixed_joints
    }
    /// Index of a coordinate by name.
    pub fn q_index(&self, name: &str) -> Option<usize> {
        self.q_names.iter().position(|n| n == name)
    }
    /// Index of a velocity by name.
    pub fn u_index(&self, name: &str) -> Option<usize> {
        self.u_names.iter().position(|n| n == name)
    }
    /// The body whose joint owns velocity column `k`.
    pub fn velocity_owner(&self, k: usize) -> BodyId {
        self.u_body[k]
    }
    /// Whether `ancestor` is `body` or one of its ancestors.
    pub fn is_ancestor(&self, ancestor: BodyId, body: BodyId) -> bool {
        let mut b = Some(body);
        while let Some(id) = b {
            if id == ancestor {
                return true;
            }
            if id.0 < ancestor.0 {
                return false;
            }
            b = self.bodies[id.0].parent;
        }
        false
    }
    /// The velocity constraints, in the order their rows appear in $A$.
    pub fn constraints(&self) -> &[Box<dyn crate::constraint::Constraint>] {
        &self.constraints
    }
    /// The force elements.
    pub fn force_elements(&self) -> &[Box<dyn crate::force::ForceElement>] {
        &self.forces
    }
    /// Number of constraint rows $m$ (rows of $A$).
    pub fn n_constraint_rows(&self) -> usize {
        self.n_rows
    }
    /// The rows of $A$ whose coefficients are constant
    /// ([`Constraint::constant_rows`](crate::constraint::Constraint::constant_rows)),
    /// ascending (found by the builder).
    pub(crate) fn constant_rows(&self) -> &[usize] {
        &self.plan.constant_rows
    }
    /// Number of independent velocities $n_v = n_u - m$.
    pub fn nv(&self) -> usize {
        self.nu - self.n_rows
    }
    /// Total mass of the bodies.
    pub fn total_mass(&self) -> f64 {
        // From +0: an empty f64 sum is -0, which would print as "-0" for a model of no
        // moving bodies.
        self.bodies.iter().fold(0.0, |m, b| m + b.inertia.mass)
    }
    /// The neutral configuration: all coordinates zero.
    pub fn neutral_q(&self) -> Vec<f64> {
        vec![0.0; self.nq]
    }
    /// Kinematic equation $\dot q = H(q)\\,u$ (identity except the Cardan-angle rates of
    /// spherical and free joints).
    pub fn q_dot(
        &self,
        q: &[f64],
        u: &[f64],
        qdot: &mut [f64],
    ) -> Result<(), crate::DynamicsError> {
        crate::error::check_input("q", q, self.nq)?;
        crate::error::check_input("u", u, self.nu)?;
        if qdot.len() != self.nq {
            return Err(crate::DynamicsError::Dimension {
                what: "qdot",
                expected: self.nq,
                got: qdot.len(),
            });
        }
        self.q_dot_by(q, u, qdot, |_, _, x| {
            let (s, c) = x.sin_cos();
            [s, c]
        })
    }

    /// [`q_dot`](Self::q_dot) at the coordinates `q` of the workspace's current positions
    /// (the last [`update_positions`](crate::kinematics::update_positions) or evaluation):
    /// the Cardan rates from the sines and cosines that pass computed, not afresh. Sizes are
    /// the caller's to guarantee (the system's right-hand side, after `reduced_dynamics`).
    pub(crate) fn q_dot_current(
        &self,
        ws: &crate::Workspace,
        q: &[f64],
        u: &[f64],
        qdot: &mut [f64],
    ) -> Result<(), crate::DynamicsError> {
        self.q_dot_by(q, u, qdot, |i, k, _| {
            let a = self.plan.bodies[i].angle + k;
            [ws.sines[a], ws.cosines[a]]
        })
    }

    /// The joints' rates in turn, the Cardan angles' sines and cosines from
    /// `sin_cos(body, k, angle)`; a singular pitch becomes the error naming the joint.
    fn q_dot_by(
        &self,
        q: &[f64],
        u: &[f64],
        qdot: &mut [f64],
        sin_cos: impl Fn(usize, usize, f64) -> [f64; 2],
    ) -> Result<(), crate::DynamicsError> {
        for (i, b) in self.bodies.iter().enumerate() {
            let j = &b.joint;
            let (iq, iu) = (j.q_index, j.u_index);
            j.kind
                .q_dot_with(
                    &q[iq..iq + j.nq()],
                    &u[iu..iu + j.nu()],
                    &mut qdot[iq..iq + j.nq()],
                    |k, x| sin_cos(i, k, x),
                )
                .map_err(|pitch| crate::DynamicsError::CardanSingularity {
                    joint: j.name.clone(),
                    pitch,
                })?;
        }
        Ok(())
    }
}
