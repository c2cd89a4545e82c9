//! Typed errors of model building and of the dynamics algorithms.

use thiserror::Error;

/// What is wrong with an inertia (see [`Inertia::validate`](crate::Inertia::validate)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum InertiaViolation {
    /// A mass, centre-of-mass or inertia entry is NaN or infinite.
    NonFinite,
    /// The mass is negative.
    NegativeMass,
    /// The inertia tensor is not symmetric.
    NotSymmetric,
    /// A principal moment is negative (the tensor is not positive semidefinite).
    NotPositiveSemidefinite,
    /// The principal moments violate the triangle inequality $I_1 + I_2 \ge I_3$.
    TriangleInequality,
}

impl std::fmt::Display for InertiaViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "non-finite mass, centre of mass or inertia",
            Self::NegativeMass => "negative mass",
            Self::NotSymmetric => "inertia tensor not symmetric",
            Self::NotPositiveSemidefinite => "inertia tensor not positive semidefinite",
            Self::TriangleInequality => "principal moments violate the triangle inequality",
        })
    }
}

/// The kind of named element an error refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ElementKind {
    /// A body (link).
    Body,
    /// A joint.
    Joint,
    /// A named frame.
    Frame,
    /// A velocity constraint.
    Constraint,
    /// A force element.
    ForceElement,
    /// A one-degree-of-freedom (revolute or prismatic) joint, as a driven joint, a joint
    /// coupling or a joint spring needs: the kind of an
    /// [`UnknownReference`](crate::constraint::UnknownReference) to a joint that exists with
    /// another number of degrees of freedom.
    OneDofJoint,
}

impl std::fmt::Display for ElementKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Body => "body",
            Self::Joint => "joint",
            Self::Frame => "frame",
            Self::Constraint => "constraint",
            Self::ForceElement => "force element",
            Self::OneDofJoint => "one-degree-of-freedom joint",
        })
    }
}

/// Errors found while validating a model in [`ModelBuilder::build`](crate::ModelBuilder::build).
#[derive(Clone, Debug, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// Two elements of one kind share a name (bodies and frames share one name space).
    #[error("duplicate {kind} name '{name}'")]
    DuplicateName {
        /// Kind of the second element.
        kind: ElementKind,
        /// The repeated name.
        name: String,
    },
    /// An element has an empty name.
    #[error("a {kind} has an empty name")]
    EmptyName {
        /// Kind of the element.
        kind: ElementKind,
    },
    /// A joint or frame names a parent body that does not exist.
    #[error("{kind} '{name}' refers to unknown parent body '{parent}'")]
    UnknownParent {
        /// Kind of the referring element.
        kind: ElementKind,
        /// Name of the referring element.
        name: String,
        /// The missing parent.
        parent: String,
    },
    /// A joint names a child body that does not exist.
    #[error("joint '{joint}' refers to unknown child body '{child}'")]
    UnknownChild {
        /// The joint.
        joint: String,
        /// The missing child.
        child: String,
    },
    /// A body is the child of more than one joint.
    #[error("body '{body}' is the child of two joints, '{first}' and '{second}'")]
    MultipleParents {
        /// The body.
        body: String,
        /// First joint.
        first: String,
        /// Second joint.
        second: String,
    },
    /// A body is not connected to the world by any joint.
    #[error("body '{body}' has no joint connecting it to its parent")]
    Unattached {
        /// The body.
        body: String,
    },
    /// The joints form a closed loop.
    #[error("the joints form a cycle through body '{body}'")]
    Cycle {
        /// A body on the cycle.
        body: String,
    },
    /// A body's inertia is invalid.
    #[error("body '{body}': {violation}")]
    InvalidInertia {
        /// The body.
        body: String,
        /// What is wrong.
        violation: InertiaViolation,
    },
    /// A revolute or prismatic joint has a zero (or non-finite) axis.
    #[error("joint '{joint}' has a zero or non-finite axis")]
    InvalidAxis {
        /// The joint.
        joint: String,
    },
    /// A placement (joint or frame origin) has non-finite entries or a rotation that is not
    /// orthonormal.
    #[error("{kind} '{name}' has an invalid placement ({reason})")]
    InvalidPlacement {
        /// Kind of the element.
        kind: ElementKind,
        /// Its name.
        name: String,
        /// Why.
        reason: PlacementViolation,
    },
    /// A constraint or force element names a body or joint the model lacks.
    #[error("'{owner}' {missing}")]
    UnknownReference {
        /// The constraint or force element.
        owner: String,
        /// What it refers to.
        missing: crate::constraint::UnknownReference,
    },
    /// A constraint or force element needs a one-degree-of-freedom joint, and the joint it
    /// names exists but is of another kind (spherical, free, or fixed and merged away).
    #[error("'{owner}' needs a one-degree-of-freedom joint, but '{joint}' is a {kind} joint")]
    NotOneDofJoint {
        /// The constraint or force element.
        owner: String,
        /// The joint it names.
        joint: String,
        /// The joint's kind ([`JointKind::name`](crate::JointKind::name): `"spherical"`,
        /// `"free"`, `"fixed"`).
        kind: &'static str,
    },
    /// A constraint's parameter cannot describe it, as
    /// [`Constraint::validate`](crate::Constraint::validate) found: a zero or non-finite
    /// direction, a non-positive radius, a non-finite point, ...
    #[error("constraint '{constraint}': {parameter} {violation}")]
    InvalidConstraint {
        /// The constraint.
        constraint: String,
        /// The parameter (`"radius"`, `"axis"`, `"plane normal"`, ...).
        parameter: String,
        /// What is wrong with it.
        violation: crate::constraint::ParameterViolation,
    },
    /// More constraint rows than velocities.
    #[error("{rows} constraint rows but only {velocities} velocities")]
    TooManyConstraints {
        /// Constraint rows.
        rows: usize,
        /// Joint velocities.
        velocities: usize,
    },
    /// The gravity vector has non-finite entries.
    #[error("gravity has non-finite entries")]
    InvalidGravity,
}

/// What is wrong with a placement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum PlacementViolation {
    /// A NaN or infinite entry.
    NonFinite,
    /// The rotation is not orthonormal with determinant +1.
    NotARotation,
}

impl std::fmt::Display for PlacementViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "non-finite entry",
            Self::NotARotation => "rotation not orthonormal",
        })
    }
}

/// Errors of the dynamics algorithms on a built model.
#[derive(Clone, Debug, PartialEq, Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// An input vector has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// Which input (`"q"`, `"u"`, `"tau"`, ...).
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// An input contains a NaN or infinite entry.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Index of the first bad entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A Cardan-angle joint is at (or too near) $\beta = \pm\pi/2$, where the angle rates
    /// are undefined.
    #[error("joint '{joint}' is at the Cardan singularity (pitch {pitch} rad)")]
    CardanSingularity {
        /// The joint.
        joint: String,
        /// Its pitch angle β.
        pitch: f64,
    },
    /// The articulated or joint-space inertia is singular (e.g. a massless subtree).
    #[error("singular inertia at joint '{joint}'")]
    SingularInertia {
        /// The joint whose articulated inertia could not be inverted.
        joint: String,
    },
    /// The joint-space mass matrix is not positive definite.
    #[error("mass matrix not positive definite")]
    MassMatrixNotPositiveDefinite,
    /// The reduced mass matrix $G^T M G$ is not positive definite.
    #[error("reduced mass matrix not positive definite")]
    ReducedMassNotPositiveDefinite,
    /// Constraint rows are linearly dependent on the others at this configuration, with
    /// consistent right-hand sides: redundant constraints, or a constraint whose geometry
    /// degenerates here (a rolling disc lying flat on its plane, a no-side-slip axis turned
    /// vertical).
    #[error(
        "redundant or degenerate constraints (their rows are linearly dependent at this \
         configuration): {}",
        .constraints.join(", ")
    )]
    RedundantConstraints {
        /// Names of the constraints whose rows are linearly dependent (each row that could
        /// not be pivoted and the rows it is a combination of), in model order.
        constraints: Vec<String>,
    },
    /// Constraint rows are linearly dependent with contradicting right-hand sides.
    #[error("conflicting constraints: {}", .constraints.join(", "))]
    ConflictingConstraints {
        /// Names of the constraints whose rows are linearly dependent (each row that could
        /// not be pivoted and the rows it is a combination of), in model order.
        constraints: Vec<String>,
    },
    /// The chosen independent velocities leave a singular dependent block $A_d$.
    #[error("independent velocities leave the constraints unsolvable for the dependent ones")]
    SingularPartition,
    /// A velocity name given as independent is unknown.
    #[error("unknown velocity '{name}'")]
    UnknownVelocity {
        /// The name.
        name: String,
    },
    /// A workspace used with a model it does not fit: [`Workspace::new`](crate::Workspace::new)
    /// made it for a model of other sizes (see
    /// [`Workspace::check_sizes`](crate::Workspace::check_sizes)).
    #[error(
        "workspace does not fit the model: {what} {found} in the workspace, {expected} in the model"
    )]
    WorkspaceMismatch {
        /// Which size: `"bodies"`, `"coordinates"`, `"velocities"`, `"constraint rows"`,
        /// `"constant-coefficient constraint rows"` (their number), or
        /// `"constant-coefficient constraint row"` (the index of the first that differs, when
        /// their number agrees).
        what: &'static str,
        /// The model's value.
        expected: usize,
        /// The workspace's value.
        found: usize,
    },
    /// An external force applied to the workspace
    /// ([`Workspace::apply_force`](crate::Workspace::apply_force),
    /// [`apply_torque`](crate::Workspace::apply_torque)) has a NaN or infinite component.
    #[error("external force on body '{body}' is not finite ({value})")]
    NonFiniteExternalForce {
        /// The body the force acts on.
        body: String,
        /// The first non-finite component (torque about the reference point first, then
        /// force).
        value: f64,
    },
    /// A result came out NaN or infinite from finite inputs: the computation overflowed
    /// (inputs of extreme magnitude, such as velocities of $10^{200}$).
    #[error("{what}[{index}] is not finite ({value}): the computation overflowed")]
    NonFiniteResult {
        /// Which result (`"udot"`, `"tau"`, `"h"`, `"gravity forces"`, `"M"`, `"vdot"`, ...).
        what: &'static str,
        /// Index of the first bad entry (column-major for a matrix; the body for
        /// `"articulated inertia"`).
        index: usize,
        /// The value.
        value: f64,
    },
    /// A force element failed.
    #[error("force element '{element}': {fault}")]
    ForceElement {
        /// The element.
        element: String,
        /// What went wrong.
        fault: crate::force::ForceFault,
    },
}

/// Checks that a slice has the expected length and finite entries.
pub(crate) fn check_input(
    what: &'static str,
    x: &[f64],
    expected: usize,
) -> Result<(), DynamicsError> {
    if x.len() != expected {
        return Err(DynamicsError::Dimension {
            what,
            expected,
            got: x.len(),
        });
    }
    if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(DynamicsError::NonFinite { what, index, value });
    }
    Ok(())
}

/// Whether every entry of `x` is finite. The common case is one branch-free pass, four lanes
/// at a time: `0 x` is zero for finite `x` and NaN otherwise.
#[inline]
pub(crate) fn all_finite(x: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for (a, v) in acc.iter_mut().zip(c) {
            *a += 0.0 * v;
        }
    }
    let tail = chunks.remainder().iter().fold(0.0, |s, &v| s + 0.0 * v);
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail == 0.0
}

/// The error for a result `x` (`what`) with a non-finite entry: the first non-finite external
/// force of the workspace if `external` (the result includes them) and there is one, else
/// [`DynamicsError::NonFiniteResult`] for the first bad entry of `x`. Error path only.
#[cold]
pub(crate) fn non_finite_result(
    model: &crate::Model,
    ws: &crate::Workspace,
    what: &'static str,
    x: &[f64],
    external: bool,
) -> DynamicsError {
    if external {
        for (b, f) in model.bodies().iter().zip(&ws.ext) {
            if let Some(&value) = f
                .angular
                .iter()
                .chain(f.linear.iter())
                .find(|v| !v.is_finite())
            {
                return DynamicsError::NonFiniteExternalForce {
                    body: b.name.clone(),
                    value,
                };
            }
        }
    }
    let (index, value) = x
        .iter()
        .copied()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
        .unwrap_or((0, f64::NAN));
    DynamicsError::NonFiniteResult { what, index, value }
}

/// `Ok` if every entry of the result `x` is finite, else the error of [`non_finite_result`].
#[inline]
pub(crate) fn check_result(
    model: &crate::Model,
    ws: &crate::Workspace,
    what: &'static str,
    x: &[f64],
    external: bool,
) -> Result<(), DynamicsError> {
    if all_finite(x) {
        Ok(())
    } else {
        Err(non_finite_result(model, ws, what, x, external))
    }
}

/// `s` with its control characters escaped (`\n`, `\r`, `\u{0}`, ...): user text quoted in
/// an error (a name from a file, a key, a value, a parser's message) cannot split the
/// message over lines.
///
/// ```
/// assert_eq!(appell::error::escape_control("a\nb\tc"), "a\\nb\\tc");
/// assert_eq!(appell::error::escape_control("plain é"), "plain é");
/// ```
pub fn escape_control(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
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
