//! Building and validating a [`Model`].

use std::collections::{HashMap, HashSet};

use crate::constraint::Constraint;
use crate::error::{ElementKind, ModelError, PlacementViolation};
use crate::force::ForceElement;
use crate::inertia::Inertia;
use crate::joint::JointKind;
use crate::model::{Body, BodyId, Frame, FrameId, Joint, Model};
use crate::spatial::{Transform, Vec3};

/// Name of the fixed world frame; usable as a joint's or frame's parent.
pub const WORLD: &str = "world";

#[derive(Clone, Debug)]
struct JointSpec {
    name: String,
    kind: JointKind,
    parent: String,
    child: String,
    placement: Transform,
}

/// Collects bodies, joints and frames in any order; [`build`](Self::build) validates them
/// and produces an immutable [`Model`].
///
/// Bodies (links) joined by [`JointKind::Fixed`] are merged into one dynamic body; every link
/// remains a named [`Frame`] with its own mass properties. [`PointVelocity`](crate::PointVelocity)
/// and [`RollingContact`](crate::RollingContact) may name such a link (or a user frame), with
/// points and axes in its frame ([`resolve_frame`](crate::constraint::resolve_frame)); code that
/// resolves names with [`resolve_body`](crate::constraint::resolve_body) wants the body's name.
///
/// ```
/// use appell::{Inertia, JointKind, ModelBuilder, Transform, Vec3, WORLD};
/// let mut b = ModelBuilder::new();
/// b.body("link", Inertia::point(1.0, Vec3::new(0.0, 0.0, -1.0)));
/// b.joint("hinge", JointKind::Revolute { axis: Vec3::y() }, WORLD, "link", Transform::identity());
/// let model = b.build().unwrap();
/// assert_eq!(model.nu(), 1);
/// ```
#[derive(Debug)]
pub struct ModelBuilder {
    gravity: Vec3,
    bodies: Vec<(String, Inertia)>,
    joints: Vec<JointSpec>,
    frames: Vec<(String, String, Transform)>,
    constraints: Vec<Box<dyn Constraint>>,
    forces: Vec<Box<dyn ForceElement>>,
}

impl Default for ModelBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl ModelBuilder {
    /// An empty model with gravity $(0, 0, -9.81)$ m/s².
    pub fn new() -> Self {
        Self {
            gravity: Vec3::new(0.0, 0.0, -9.81),
            bodies: Vec::new(),
            joints: Vec::new(),
            frames: Vec::new(),
            constraints: Vec::new(),
            forces: Vec::new(),
        }
    }
    /// Sets gravity (world coordinates).
    pub fn gravity(&mut self, g: Vec3) -> &mut Self {
        self.gravity = g;
        self
    }
    /// Adds a body (link) with its mass properties in its own frame.
    pub fn body(&mut self, name: impl Into<String>, inertia: Inertia) -> &mut Self {
        self.bodies.push((name.into(), inertia));
        self
    }
    /// Adds a joint from `parent` (a body name or [`WORLD`]) to `child`; `placement` is the
    /// joint frame's pose in the parent's frame.
    pub fn joint(
        &mut self,
        name: impl Into<String>,
        kind: JointKind,
        parent: impl Into<String>,
        child: impl Into<String>,
        placement: Transform,
    ) -> &mut Self {
        self.joints.push(JointSpec {
            name: name.into(),
            kind,
            parent: parent.into(),
            child: child.into(),
            placement,
        });
        self
    }
    /// Adds a named frame fixed to `parent` (a body name or [`WORLD`]) at `placement`.
    pub fn frame(
        &mut self,
        name: impl Into<String>,
        parent: impl Into<String>,
        placement: Transform,
    ) -> &mut Self {
        self.frames.push((name.into(), parent.into(), placement));
        self
    }

    /// Adds a velocity constraint (bound to the bodies and joints it names when the model is
    /// built).
    pub fn constraint(&mut self, c: impl Constraint + 'static) -> &mut Self {
        self.constraints.push(Box::new(c));
        self
    }
    /// Adds a force element.
    pub fn force(&mut self, f: impl ForceElement + 'static) -> &mut Self {
        self.forces.push(Box::new(f));
        self
    }

    /// Validates the description and builds the model.
    ///
    /// Checks: non-empty unique names (bodies and frames share a name space; `world` is
    /// reserved); valid inertias ([`Inertia::validate`]); nonzero finite axes; finite
    /// placements with proper rotations; every body the child of exactly one joint, whose
    /// parent exists; no cycles; every constraint and force element bound to bodies and
    /// joints that exist and fit (a driven joint, joint coupling or joint spring needs a
    /// one-degree-of-freedom joint, [`ModelError::NotOneDofJoint`]); every constraint's own
    /// parameters valid ([`Constraint::validate`], [`ModelError::InvalidConstraint`]). Bodies are ordered depth first from the world, children in
    /// the order their joints were added.
    pub fn build(&self) -> Result<Model, ModelError> {
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return Err(ModelError::InvalidGravity);
        }
        // Names.
        let mut link_index: HashMap<&str, usize> = HashMap::new();
        for (i, (name, inertia)) in self.bodies.iter().enumerate() {
            if name.is_empty() {
                return Err(ModelError::EmptyName {
                    kind: ElementKind::Body,
                });
            }
            if name == WORLD || link_index.insert(name, i).is_some() {
                return Err(ModelError::DuplicateName {
                    kind: ElementKind::Body,
                    name: name.clone(),
                });
            }
            inertia
                .validate()
                .map_err(|violation| ModelError::InvalidInertia {
                    body: name.clone(),
                    violation,
                })?;
        }
        let mut joint_names = HashSet::new();
        for j in &self.joints {
            if j.name.is_empty() {
                return Err(ModelError::EmptyName {
                    kind: ElementKind::Joint,
                });
            }
            if !joint_names.insert(j.name.as_str()) {
                return Err(ModelError::DuplicateName {
                    kind: ElementKind::Joint,
                    name: j.name.clone(),
                });
            }
            check_placement(ElementKind::Joint, &j.name, &j.placement)?;
        }
        let mut frame_names = HashSet::new();
        for (name, _, placement) in &self.frames {
            if name.is_empty() {
                return Err(ModelError::EmptyName {
                    kind: ElementKind::Frame,
                });
            }
            if name == WORLD
                || link_index.contains_key(name.as_str())
                || !frame_names.insert(name.as_str())
            {
                return Err(ModelError::DuplicateName {
                    kind: ElementKind::Frame,
                    name: name.clone(),
                });
            }
            check_placement(ElementKind::Frame, name, placement)?;
        }
        // Topology: parent joint of each link, children of each link (None = world).
        let mut parent_joint: Vec<Option<usize>> = vec![None; self.bodies.len()];
        let mut children: HashMap<Option<usize>, Vec<usize>> = HashMap::new();
        for (ji, j) in self.joints.iter().enumerate() {
            let child =
                *link_index
                    .get(j.child.as_str())
                    .ok_or_else(|| ModelError::UnknownChild {
                        joint: j.name.clone(),
                        child: j.child.clone(),
                    })?;
            let parent = if j.parent == WORLD {
                None
            } else {
                Some(*link_index.get(j.parent.as_str()).ok_or_else(|| {
                    ModelError::UnknownParent {
                        kind: ElementKind::Joint,
                        name: j.name.clone(),
                        parent: j.parent.clone(),
                    }
                })?)
            };
            if let Some(first) = parent_joint[child] {
                return Err(ModelError::MultipleParents {
                    body: j.child.clone(),
                    first: self.joints[first].name.clone(),
                    second: j.name.clone(),
                });
            }
            parent_joint[child] = Some(ji);
            children.entry(parent).or_default().push(ji);
        }
        if let Some(i) = parent_joint.iter().position(|p| p.is_none()) {
            return Err(ModelError::Unattached {
                body: self.bodies[i].0.clone(),
            });
        }
        // Depth-first order from the world.
        let mut order: Vec<usize> = Vec::with_capacity(self.joints.len());
        let mut stack: Vec<usize> = children
            .get(&None)
            .map(|c| c.iter().rev().copied().collect())
            .unwrap_or_default();
        while let Some(ji) = stack.pop() {
            order.push(ji);
            let child = link_index[self.joints[ji].child.as_str()];
            if let Some(c) = children.get(&Some(child)) {
                stack.extend(c.iter().rev());
            }
        }
        if order.len() < self.bodies.len() {
            let reached: HashSet<usize> = order
                .iter()
                .map(|&ji| link_index[self.joints[ji].child.as_str()])
                .collect();
            let body = (0..self.bodies.len())
                .find(|i| !reached.contains(i))
                .map(|i| self.bodies[i].0.clone());
            return Err(ModelError::Cycle {
                body: body.unwrap_or_default(),
            });
        }
        // Merge fixed joints; assign indices.
        let mut link_body: Vec<Option<BodyId>> = vec![None; self.bodies.len()];
        let mut link_pose: Vec<Transform> = vec![Transform::identity(); self.bodies.len()];
        let mut bodies: Vec<Body> = Vec::new();
        let mut link_of_frame: Vec<usize> = Vec::new();
        let mut fixed_joints = Vec::new();
        let (mut nq, mut nu) = (0, 0);
        for &ji in &order {
            let j = &self.joints[ji];
            let child = link_index[j.child.as_str()];
            let (parent_body, parent_pose) = if j.parent == WORLD {
                (None, Transform::identity())
            } else {
                let p = link_index[j.parent.as_str()];
                (link_body[p], link_pose[p])
            };
            let placement = parent_pose.compose(&j.placement);
            let kind = normalise(&j.kind, &j.name)?;
            if let JointKind::Fixed = kind {
                link_body[child] = parent_body;
                link_pose[child] = placement;
                fixed_joints.push(j.name.clone());
                if let Some(b) = parent_body {
                    let add = self.bodies[child].1.transformed(&placement);
                    bodies[b.0].inertia = bodies[b.0].inertia.merged(&add);
                }
            } else {
                let id = BodyId(bodies.len());
                link_body[child] = Some(id);
                link_pose[child] = Transform::identity();
                let joint = Joint {
                    name: j.name.clone(),
                    kind,
                    placement,
                    q_index: nq,
                    u_index: nu,
                };
                nq += kind.nq();
                nu += kind.nu();
                bodies.push(Body {
                    name: j.child.clone(),
                    parent: parent_body,
                    joint,
                    inertia: self.bodies[child].1,
                    spatial: Default::default(),
                });
            }
            link_of_frame.push(child);
        }
        for b in &mut bodies {
            b.spatial = b.inertia.spatial();
        }
        // Frames: links in body order, then user frames.
        let mut frames: Vec<Frame> = link_of_frame
            .iter()
            .map(|&l| Frame {
                name: self.bodies[l].0.clone(),
                body: link_body[l],
                placement: link_pose[l],
                inertia: Some(self.bodies[l].1),
            })
            .collect();
        for (name, parent, placement) in &self.frames {
            let (body, pose) = if parent == WORLD {
                (None, Transform::identity())
            } else {
                let p =
                    *link_index
                        .get(parent.as_str())
                        .ok_or_else(|| ModelError::UnknownParent {
                            kind: ElementKind::Frame,
                            name: name.clone(),
                            parent: parent.clone(),
                        })?;
                (link_body[p], link_pose[p])
            };
            frames.push(Frame {
                name: name.clone(),
                body,
                placement: pose.compose(placement),
                inertia: None,
            });
        }
        let body_index = bodies
            .iter()
            .enumerate()
            .map(|(i, b)| (b.name.clone(), BodyId(i)))
            .collect();
        let joint_index = bodies
            .iter()
            .enumerate()
            .map(|(i, b)| (b.joint.name.clone(), BodyId(i)))
            .collect();
        let frame_index = frames
            .iter()
            .enumerate()
            .map(|(i, f)| (f.name.clone(), FrameId(i)))
            .collect();
        let mut q_names = Vec::with_capacity(nq);
        let mut u_names = Vec::with_capacity(nu);
        let mut u_body = Vec::with_capacity(nu);
        for (i, b) in bodies.iter().enumerate() {
            let k = &b.joint.kind;
            push_names(&mut q_names, &b.joint.name, k.q_suffixes(), k.nq());
            push_names(&mut u_names, &b.joint.name, k.u_suffixes(), k.nu());
            u_body.extend(std::iter::repeat_n(BodyId(i), k.nu()));
        }
        let mut model = Model {
            bodies,
            frames,
            gravity: self.gravity,
            nq,
            nu,
            body_index,
            joint_index,
            frame_index,
            q_names,
            u_names,
            fixed_joints,
            u_body,
            constraints: Vec::new(),
            forces: Vec::new(),
            n_rows: 0,
            plan: Default::default(),
        };
        model.plan = crate::plan::Plan::new(&model);
        let mut names = HashSet::new();
        for c in &self.constraints {
            let mut c = c.clone();
            if !names.insert(c.name().to_string()) {
                return Err(ModelError::DuplicateName {
                    kind: ElementKind::Constraint,
                    name: c.name().to_string(),
                });
            }
            c.bind(&model)
                .map_err(|e| reference_error(&model, c.name(), e))?;
            c.validate(&model)
                .map_err(|e| ModelError::InvalidConstraint {
                    constraint: c.name().to_string(),
                    parameter: e.parameter,
                    violation: e.violation,
                })?;
            if c.constant_rows() {
                let r = model.n_rows;
                model.plan.constant_rows.extend(r..r + c.dim());
            }
            model.n_rows += c.dim();
            model.constraints.push(c);
        }
        if model.n_rows > model.nu {
            return Err(ModelError::TooManyConstraints {
                rows: model.n_rows,
                velocities: model.nu,
            });
        }
        for f in &self.forces {
            let mut f = f.clone();
            if !names.insert(f.name().to_string()) {
                return Err(ModelError::DuplicateName {
                    kind: ElementKind::ForceElement,
                    name: f.name().to_string(),
                });
            }
            f.bind(&model)
                .map_err(|e| reference_error(&model, f.name(), e))?;
            model.forces.push(f);
        }
        Ok(model)
    }
}

/// The build error for a failed [`Constraint::bind`] or [`ForceElement::bind`] of `owner`:
/// a reference to a one-degree-of-freedom joint that exists with another kind becomes
/// [`ModelError::NotOneDofJoint`], naming that kind; anything else an unknown reference.
fn reference_error(
    model: &Model,
    owner: &str,
    missing: crate::constraint::UnknownReference,
) -> ModelError {
    if missing.kind == ElementKind::OneDofJoint {
        let kind = match model.joint(&missing.name) {
            Some(j) => Some(j.kind.name()),
            None if model.fixed_joints().contains(&missing.name) => Some(JointKind::Fixed.name()),
            None => None,
        };
        if let Some(kind) = kind {
            return ModelError::NotOneDofJoint {
                owner: owner.to_string(),
                joint: missing.name,
                kind,
            };
        }
    }
    ModelError::UnknownReference {
        owner: owner.to_string(),
        missing,
    }
}

fn push_names(out: &mut Vec<String>, joint: &str, suffixes: &[&str], n: usize) {
    if suffixes.is_empty() {
        out.extend(std::iter::repeat_n(joint.to_string(), n));
    } else {
        out.extend(suffixes.iter().map(|s| format!("{joint}.{s}")));
    }
}

fn normalise(kind: &JointKind, name: &str) -> Result<JointKind, ModelError> {
    let unit = |a: &Vec3| {
        let n = a.norm();
        if n.is_finite() && n > 1e-12 {
            Ok(a / n)
        } else {
            Err(ModelError::InvalidAxis {
                joint: name.to_string(),
            })
        }
    };
    Ok(match kind {
        JointKind::Revolute { axis } => JointKind::Revolute { axis: unit(axis)? },
        JointKind::Prismatic { axis } => JointKind::Prismatic { axis: unit(axis)? },
        k => *k,
    })
}

fn check_placement(kind: ElementKind, name: &str, x: &Transform) -> Result<(), ModelError> {
    let bad = |reason| ModelError::InvalidPlacement {
        kind,
        name: name.to_string(),
        reason,
    };
    if !x
        .rotation
        .iter()
        .chain(x.translation.iter())
        .all(|v| v.is_finite())
    {
        return Err(bad(PlacementViolation::NonFinite));
    }
    let r = &x.rotation;
    let orth = (r.transpose() * r - crate::spatial::Mat3::identity())
        .abs()
        .max();
    if orth > 1e-9 || r.determinant() < 0.0 {
        return Err(bad(PlacementViolation::NotARotation));
    }
    Ok(())
}
