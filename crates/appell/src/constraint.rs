//! Velocity constraints $A(q, t)\\,u = b(q, t)$: the trait and the built-in constraints.
//!
//! A constraint contributes rows to $A$ and $b$ from the configuration (phase one, after
//! [`update_positions`](crate::kinematics::update_positions)) and, once the velocities are
//! known, the matching entries of
//! $$\gamma = \dot b - \dot A\\,u,$$
//! the right-hand side of the differentiated constraint $A\dot u = \gamma$ (phase two, after
//! [`update_kinematics`](crate::kinematics::update_kinematics)). $\gamma$ is formed from the
//! velocity-product accelerations of the kinematics, never by finite differences.
//!
//! Built-ins: [`PointVelocity`] (a body point's velocity along a direction equals $b(t)$;
//! with $b = 0$ and a body-fixed lateral direction it is a knife edge, the paper's
//! "instantaneous centre of velocities" of an axle), [`RollingContact`] (a wheel rolling on a
//! plane without slip, or with a given slip ratio, eq. (1)), and [`DrivenJoint`] (a
//! rheonomic joint $q_j = f(t)$, e.g. the articulation angle ψ(t)), [`JointCoupling`] (a fixed
//! linear relation of joint velocities: a gear ratio, a locked driveline, a mimic joint).

use std::fmt::Debug;
use std::sync::Arc;

use nalgebra::{DMatrixViewMut, Matrix3xX};

use crate::model::{BodyId, Model};
use crate::spatial::{Transform, Vec3};
use crate::structural::{for_each_ancestor_column, point_bias_acceleration};
use crate::workspace::Workspace;

/// A name that a constraint or force element refers to but the model lacks.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("refers to unknown {kind} '{name}'")]
pub struct UnknownReference {
    /// Kind of the missing element.
    pub kind: crate::ElementKind,
    /// Its name.
    pub name: String,
}

/// What is wrong with a constraint parameter ([`InvalidConstraint`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ParameterViolation {
    /// A NaN or infinite entry (or a vector whose length overflows).
    NonFinite,
    /// A direction or axis of zero length (at most $10^{-12}$, the bound of joint axes).
    ZeroVector,
    /// A length that must be positive (a wheel radius) is zero or negative.
    NotPositive {
        /// The value given.
        value: f64,
    },
    /// Coefficients that are all zero, or none at all: the row would be empty.
    AllZero,
}

impl std::fmt::Display for ParameterViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NonFinite => f.write_str("is not finite"),
            Self::ZeroVector => f.write_str("is a zero vector"),
            Self::NotPositive { value } => write!(f, "must be positive (got {value})"),
            Self::AllZero => f.write_str("are all zero"),
        }
    }
}

/// A constraint parameter that cannot describe the constraint, found by
/// [`Constraint::validate`] when the model is built (reported as
/// [`ModelError::InvalidConstraint`](crate::ModelError::InvalidConstraint)).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{parameter} {violation}")]
pub struct InvalidConstraint {
    /// The parameter (`"radius"`, `"axis"`, `"plane normal"`, ...).
    pub parameter: String,
    /// What is wrong with it.
    pub violation: ParameterViolation,
}

impl InvalidConstraint {
    /// The parameter `parameter` violates `violation`.
    pub fn new(parameter: impl Into<String>, violation: ParameterViolation) -> Self {
        Self {
            parameter: parameter.into(),
            violation,
        }
    }

    /// Checks that every entry of the vector `v` (the parameter `parameter`) is finite.
    pub fn check_finite(parameter: &str, v: &Vec3) -> Result<(), Self> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(Self::new(parameter, ParameterViolation::NonFinite))
        }
    }

    /// Checks that `v` (the parameter `parameter`) is a usable direction: finite, with a
    /// finite length above $10^{-12}$.
    pub fn check_direction(parameter: &str, v: &Vec3) -> Result<(), Self> {
        Self::check_finite(parameter, v)?;
        let n = v.norm();
        if !n.is_finite() {
            Err(Self::new(parameter, ParameterViolation::NonFinite))
        } else if n <= MIN_DIRECTION_NORM {
            Err(Self::new(parameter, ParameterViolation::ZeroVector))
        } else {
            Ok(())
        }
    }
}

/// Length at or below which a direction counts as zero (as for joint axes).
const MIN_DIRECTION_NORM: f64 = 1e-12;

/// `v / |v|` for a usable direction; anything else (zero, tiny, non-finite) is kept as given,
/// for [`Constraint::validate`] to report. A vector whose computed length is exactly 1 (the
/// coordinate axes, for one) is returned bit for bit.
fn unit_or_raw(v: Vec3) -> Vec3 {
    let n = v.norm();
    if n.is_finite() && n > MIN_DIRECTION_NORM {
        v / n
    } else {
        v
    }
}

/// Resolves a body name. A link merged into its parent by a fixed joint is no body (see
/// [`resolve_frame`]).
pub fn resolve_body(model: &Model, name: &str) -> Result<BodyId, UnknownReference> {
    model.body_id(name).ok_or_else(|| UnknownReference {
        kind: crate::ElementKind::Body,
        name: name.to_string(),
    })
}

/// Resolves a body name, or the name of a frame fixed to a body (a link merged into its
/// parent by a fixed joint, or a user frame; [`Model::body_of_frame`]): the body, and for a
/// frame its pose in the body frame, in which points and axes given in the frame's axes
/// are to be expressed. [`PointVelocity`] and [`RollingContact`] accept either name.
pub fn resolve_frame(
    model: &Model,
    name: &str,
) -> Result<(BodyId, Option<Transform>), UnknownReference> {
    if let Some(body) = model.body_id(name) {
        return Ok((body, None));
    }
    let (body, placement) = model.body_of_frame(name).ok_or_else(|| UnknownReference {
        kind: crate::ElementKind::Body,
        name: name.to_string(),
    })?;
    Ok((body, Some(placement)))
}

/// Resolves the name of a one-degree-of-freedom (revolute or prismatic) joint. A joint the
/// model lacks is an unknown [`Joint`](crate::ElementKind::Joint); one that exists with
/// another number of degrees of freedom (spherical, free, or fixed and merged away) is an
/// unknown [`OneDofJoint`](crate::ElementKind::OneDofJoint), which
/// [`ModelBuilder::build`](crate::ModelBuilder::build) reports as
/// [`ModelError::NotOneDofJoint`](crate::ModelError::NotOneDofJoint).
pub fn resolve_one_dof_joint<'m>(
    model: &'m Model,
    name: &str,
) -> Result<&'m crate::model::Joint, UnknownReference> {
    match model.joint(name) {
        Some(j) if j.nu() == 1 => Ok(j),
        found => Err(UnknownReference {
            kind: if found.is_some() || model.fixed_joints().iter().any(|f| f == name) {
                crate::ElementKind::OneDofJoint
            } else {
                crate::ElementKind::Joint
            },
            name: name.to_string(),
        }),
    }
}

/// Clones a boxed constraint (implemented for every `Constraint + Clone`).
pub trait ConstraintClone {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Constraint>;
}

impl<T: Constraint + Clone + 'static> ConstraintClone for T {
    fn clone_box(&self) -> Box<dyn Constraint> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn Constraint> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// A set of velocity constraints $A(q, t)\\,u = b(q, t)$, linear in the joint velocities.
///
/// Implementations must be allocation-free in [`rows`](Self::rows) and
/// [`gamma`](Self::gamma), and must not depend on anything but the model, the workspace's
/// kinematics and `t`.
pub trait Constraint: ConstraintClone + Debug + Send + Sync {
    /// Unique name, used in error messages.
    fn name(&self) -> &str;
    /// Number of rows $m_c$.
    fn dim(&self) -> usize;
    /// Resolves body and joint names once the tree is built.
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference>;
    /// Checks the constraint's own parameters (finite points, nonzero directions, positive
    /// radii, ...) once it is bound; [`ModelBuilder::build`](crate::ModelBuilder::build)
    /// calls it after [`bind`](Self::bind) and reports an error as
    /// [`ModelError::InvalidConstraint`](crate::ModelError::InvalidConstraint). What depends
    /// on the configuration (a disc lying flat on its plane) cannot be checked here. Default:
    /// no checks.
    fn validate(&self, _model: &Model) -> Result<(), InvalidConstraint> {
        Ok(())
    }
    /// Writes the rows of $A$ (`a`: $m_c \times n_u$, zero on entry) and $b$ from the
    /// current positions.
    fn rows(
        &self,
        model: &Model,
        ws: &Workspace,
        t: f64,
        a: DMatrixViewMut<'_, f64>,
        b: &mut [f64],
    );
    /// Writes $\gamma = \dot b - \dot A u$ from the current kinematics (positions and
    /// velocities `u`).
    fn gamma(&self, model: &Model, ws: &Workspace, t: f64, u: &[f64], gamma: &mut [f64]);
    /// Whether the rows of $A$ are constant: the same entries at every $q$ and $t$ (only $b$
    /// may depend on $t$), as for a driven joint or a fixed coupling of joint velocities.
    /// Such rows are eliminated once per partition rather than at every evaluation
    /// (`reduced` module); [`gamma`](Self::gamma) must then be $\dot b$. Default `false`.
    fn constant_rows(&self) -> bool {
        false
    }
}

/// A time function with its first two derivatives, $t \mapsto (f, \dot f, \ddot f)$.
#[derive(Clone)]
pub struct TimeFunction(Arc<dyn Fn(f64) -> [f64; 3] + Send + Sync>);

impl TimeFunction {
    /// From a closure returning $(f, \dot f, \ddot f)$.
    pub fn new(f: impl Fn(f64) -> [f64; 3] + Send + Sync + 'static) -> Self {
        Self(Arc::new(f))
    }
    /// The constant $f(t) = c$.
    pub fn constant(c: f64) -> Self {
        Self::new(move |_| [c, 0.0, 0.0])
    }
    /// Evaluates $(f, \dot f, \ddot f)$ at `t`.
    pub fn eval(&self, t: f64) -> [f64; 3] {
        (self.0)(t)
    }
}

impl Debug for TimeFunction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("TimeFunction")
    }
}

/// A direction in space: fixed in the world, fixed in a body (moving with it), or a body axis
/// projected on the horizontal plane.
///
/// Any nonzero length will do: [`PointVelocity::new`] normalises the vector (a zero or
/// non-finite one is rejected when the model is built,
/// [`ModelError::InvalidConstraint`](crate::ModelError::InvalidConstraint)).
#[derive(Clone, Debug, PartialEq)]
pub enum Direction {
    /// World axes.
    World(Vec3),
    /// The body's own axes (body named by the constraint).
    Body(Vec3),
    /// A body axis projected on the world's horizontal plane and normalised,
    /// $n = P R a / |P R a|$ with $P = I - e_z e_z^T$: the ground-plane lateral direction of a
    /// vehicle axle, unaffected by the body's roll.
    Horizontal(Vec3),
}

/// The velocity of a body point along a direction equals $b(t)$:
/// $n^T W_P\\, u = b(t)$, with
/// $\gamma = \dot b - \dot n \cdot v_P - n \cdot a^0_P$ ($a^0_P$: the point's
/// velocity-product acceleration; $\dot n = \omega \times n$ for a body-fixed direction).
///
/// With $b = 0$ and a body-fixed lateral direction this is a knife edge.
///
/// The direction $n$ is normalised on construction, so $b(t)$ is a speed (m/s) whatever the
/// length of the vector given. Checked when the model is built
/// ([`Constraint::validate`]): a finite point and a finite, nonzero direction. A
/// [`Direction::Horizontal`] axis that turns vertical has no horizontal projection; that
/// depends on the configuration and shows only when the constraint rows are formed.
#[derive(Clone, Debug)]
pub struct PointVelocity {
    name: String,
    body_name: String,
    body: Option<BodyId>,
    /// The point and direction as given, in the axes of the named body or frame.
    given: (Vec3, Direction),
    /// The same in the body's axes ([`bind`](Constraint::bind) sets them from `given`).
    point: Vec3,
    direction: Direction,
    value: Option<TimeFunction>,
}

impl PointVelocity {
    /// The point `point` (body axes) of `body` has no velocity along `direction`
    /// (normalised here). `body` may also name a frame fixed to a body, such as a link
    /// merged by a fixed joint: `point` and a body direction are then in the frame's axes
    /// ([`resolve_frame`]).
    pub fn new(
        name: impl Into<String>,
        body: impl Into<String>,
        point: Vec3,
        direction: Direction,
    ) -> Self {
        let direction = match direction {
            Direction::World(n) => Direction::World(unit_or_raw(n)),
            Direction::Body(n) => Direction::Body(unit_or_raw(n)),
            Direction::Horizontal(n) => Direction::Horizontal(unit_or_raw(n)),
        };
        Self {
            name: name.into(),
            body_name: body.into(),
            body: None,
            given: (point, direction.clone()),
            point,
            direction,
            value: None,
        }
    }
    /// A knife edge: no velocity of `point` along the body-fixed `lateral` axis.
    pub fn knife_edge(
        name: impl Into<String>,
        body: impl Into<String>,
        point: Vec3,
        lateral: Vec3,
    ) -> Self {
        Self::new(name, body, point, Direction::Body(lateral))
    }
    /// A vehicle axle's no-side-slip condition: no velocity of `point` along the horizontal
    /// projection of the body's `lateral` axis ([`Direction::Horizontal`]).
    pub fn no_side_slip(
        name: impl Into<String>,
        body: impl Into<String>,
        point: Vec3,
        lateral: Vec3,
    ) -> Self {
        Self::new(name, body, point, Direction::Horizontal(lateral))
    }
    /// Prescribes the velocity $b(t)$ (m/s along the unit direction) instead of zero.
    pub fn with_value(mut self, value: TimeFunction) -> Self {
        self.value = Some(value);
        self
    }
    /// (body, point, direction) in world axes, and for a horizontal direction the turned axis
    /// $R a$ with the length of its horizontal part.
    fn geometry(&self, ws: &Workspace) -> (BodyId, Vec3, Vec3, (Vec3, f64)) {
        let body = self.body.expect("bound");
        let pose = ws.pose(body);
        let p = pose.act_point(&self.point);
        let (n, turned) = match &self.direction {
            Direction::World(n) => (*n, (Vec3::zeros(), 0.0)),
            Direction::Body(n) => (pose.rotation * n, (Vec3::zeros(), 0.0)),
            Direction::Horizontal(n) => {
                let r = pose.rotation * n;
                let h = Vec3::new(r.x, r.y, 0.0);
                let len = h.norm();
                (h / len, (r, len))
            }
        };
        (body, p, n, turned)
    }
}

impl Constraint for PointVelocity {
    fn name(&self) -> &str {
        &self.name
    }
    fn dim(&self) -> usize {
        1
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        let (body, frame) = resolve_frame(model, &self.body_name)?;
        self.body = Some(body);
        // From what was given, so that binding again (a rebuilt model) does not move it twice.
        let (point, direction) = self.given.clone();
        (self.point, self.direction) = match frame {
            None => (point, direction),
            Some(x) => (
                x.act_point(&point),
                match direction {
                    Direction::World(n) => Direction::World(n),
                    Direction::Body(n) => Direction::Body(x.rotation * n),
                    Direction::Horizontal(n) => Direction::Horizontal(x.rotation * n),
                },
            ),
        };
        Ok(())
    }
    fn validate(&self, _model: &Model) -> Result<(), InvalidConstraint> {
        InvalidConstraint::check_finite("point", &self.point)?;
        let (Direction::World(n) | Direction::Body(n) | Direction::Horizontal(n)) = &self.direction;
        InvalidConstraint::check_direction("direction", n)
    }
    fn rows(
        &self,
        model: &Model,
        ws: &Workspace,
        t: f64,
        mut a: DMatrixViewMut<'_, f64>,
        b: &mut [f64],
    ) {
        let (body, p, n, _) = self.geometry(ws);
        let r = p - ws.origin();
        for_each_ancestor_column(model, body, |k| {
            let c = ws.joint_jacobian().column(k);
            let w = Vec3::new(c[0], c[1], c[2]);
            let v = Vec3::new(c[3], c[4], c[5]) + w.cross(&r);
            a[(0, k)] = n.dot(&v);
        });
        b[0] = self.value.as_ref().map_or(0.0, |f| f.eval(t)[0]);
    }
    fn gamma(&self, _model: &Model, ws: &Workspace, t: f64, _u: &[f64], gamma: &mut [f64]) {
        let (body, p, n, (r, len)) = self.geometry(ws);
        let v = ws.point_velocity(body, &p);
        let a0 = point_bias_acceleration(ws, body, &p);
        let ndot = match &self.direction {
            Direction::World(_) => Vec3::zeros(),
            Direction::Body(_) => ws.angular_velocity_world(body).cross(&n),
            Direction::Horizontal(_) => {
                let rdot = ws.angular_velocity_world(body).cross(&r);
                let pdot = Vec3::new(rdot.x, rdot.y, 0.0);
                (pdot - n * n.dot(&pdot)) / len
            }
        };
        let bdot = self.value.as_ref().map_or(0.0, |f| f.eval(t)[1]);
        gamma[0] = bdot - ndot.dot(&v) - n.dot(&a0);
    }
}

/// A plane surface for rolling contacts: a point on it and its upward normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point of the plane (world).
    pub point: Vec3,
    /// Upward normal (world; any nonzero length, [`RollingContact::new`] normalises it).
    pub normal: Vec3,
}

impl Plane {
    /// The horizontal plane $z = h$.
    pub fn horizontal(h: f64) -> Self {
        Self {
            point: Vec3::new(0.0, 0.0, h),
            normal: Vec3::z(),
        }
    }
}

/// A thin wheel (disc of radius $r$, spin axis $a$ fixed in the wheel body through its centre
/// $C$) rolling on a plane with normal $n$, eq. (1) of the paper.
///
/// The contact point is $P = C + r\\,d$ with $d = -(n - (n\cdot a)a)/|n - (n\cdot a)a|$, the
/// longitudinal direction $e_1 = a \times n / |a \times n|$ and the lateral one
/// $e_2 = n \times e_1$. With the rolling speed $\rho = -(\omega \times r d)\cdot e_1$ the rows are
/// $$e_1 \cdot v_C = (1 - \delta)\\,\rho \quad\text{(longitudinal, slip ratio } \delta(t)\text{)},\qquad
///   e_2 \cdot (v_C + \omega \times r d) = 0 \quad\text{(lateral, optional)}.$$
/// With $\delta = 0$ both say that the wheel's material point at the contact does not move
/// tangentially. The normal direction is left to the geometry (holonomic) or to a tyre force.
///
/// Checked when the model is built ([`Constraint::validate`]): a finite centre, a finite
/// positive radius (a negative one would reverse the rolling), a finite nonzero axis, a
/// finite plane point and a finite nonzero plane normal. A disc lying flat on its plane
/// ($a \parallel n$) has no contact direction; that depends on the configuration and shows
/// only when the constraint rows are formed.
#[derive(Clone, Debug)]
pub struct RollingContact {
    name: String,
    body_name: String,
    body: Option<BodyId>,
    /// The centre and axis as given, in the axes of the named body or frame.
    given: (Vec3, Vec3),
    /// The same in the body's axes ([`bind`](Constraint::bind) sets them from `given`).
    axis: Vec3,
    centre: Vec3,
    radius: f64,
    plane: Plane,
    slip: Option<TimeFunction>,
    lateral: bool,
}

impl RollingContact {
    /// Rolling without slip, longitudinal and lateral, of the wheel `body` (spin `axis` and
    /// `centre` in body axes, `radius`) on `plane`. The axis and the plane normal are
    /// normalised here. `body` may also name a frame fixed to a body: `axis` and `centre`
    /// are then in the frame's axes ([`resolve_frame`]).
    pub fn new(
        name: impl Into<String>,
        body: impl Into<String>,
        centre: Vec3,
        axis: Vec3,
        radius: f64,
        plane: Plane,
    ) -> Self {
        let axis = unit_or_raw(axis);
        Self {
            name: name.into(),
            body_name: body.into(),
            body: None,
            given: (centre, axis),
            axis,
            centre,
            radius,
            plane: Plane {
                point: plane.point,
                normal: unit_or_raw(plane.normal),
            },
            slip: None,
            lateral: true,
        }
    }
    /// Prescribes the slip ratio $\delta(t)$ of the longitudinal row.
    pub fn with_slip(mut self, slip: TimeFunction) -> Self {
        self.slip = Some(slip);
        self
    }
    /// Keeps only the longitudinal row (lateral motion left to side forces).
    pub fn longitudinal_only(mut self) -> Self {
        self.lateral = false;
        self
    }
    /// The contact's geometry in world axes on the current positions.
    fn geometry(&self, ws: &Workspace) -> ContactGeometry {
        let body = self.body.expect("bound");
        let pose = ws.pose(body);
        let c = pose.act_point(&self.centre);
        let a = pose.rotation * self.axis;
        let n = self.plane.normal;
        // n's part across the axis and a × n (that part turned by 90° about the unit axis)
        // have the same length: one square root and one reciprocal for both.
        let p = n - a * n.dot(&a);
        let inv = 1.0 / p.norm();
        let d = p * -inv;
        let e1 = a.cross(&n) * inv;
        let e2 = n.cross(&e1);
        ContactGeometry {
            body,
            c,
            a,
            rd: d * self.radius,
            e1,
            e2,
            p,
            inv,
        }
    }
}

/// [`RollingContact`]'s geometry (world axes): what both its rows and its $\gamma$ use.
struct ContactGeometry {
    body: BodyId,
    /// Wheel centre.
    c: Vec3,
    /// Spin axis (unit).
    a: Vec3,
    /// Contact offset $r\\,d$ from the centre.
    rd: Vec3,
    /// Longitudinal and lateral directions.
    e1: Vec3,
    e2: Vec3,
    /// The normal's part across the axis, $p = n - (n\cdot a)a$, and $1/|p|$.
    p: Vec3,
    inv: f64,
}

impl Constraint for RollingContact {
    fn name(&self) -> &str {
        &self.name
    }
    fn dim(&self) -> usize {
        if self.lateral { 2 } else { 1 }
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        let (body, frame) = resolve_frame(model, &self.body_name)?;
        self.body = Some(body);
        let (centre, axis) = self.given;
        (self.centre, self.axis) = match frame {
            None => (centre, axis),
            Some(x) => (x.act_point(&centre), x.rotation * axis),
        };
        Ok(())
    }
    fn validate(&self, _model: &Model) -> Result<(), InvalidConstraint> {
        InvalidConstraint::check_finite("centre", &self.centre)?;
        if !self.radius.is_finite() {
            return Err(InvalidConstraint::new(
                "radius",
                ParameterViolation::NonFinite,
            ));
        }
        if self.radius <= 0.0 {
            return Err(InvalidConstraint::new(
                "radius",
                ParameterViolation::NotPositive { value: self.radius },
            ));
        }
        InvalidConstraint::check_direction("axis", &self.axis)?;
        InvalidConstraint::check_finite("plane point", &self.plane.point)?;
        InvalidConstraint::check_direction("plane normal", &self.plane.normal)
    }
    fn rows(
        &self,
        model: &Model,
        ws: &Workspace,
        t: f64,
        mut a: DMatrixViewMut<'_, f64>,
        b: &mut [f64],
    ) {
        let ContactGeometry {
            body,
            c,
            rd,
            e1,
            e2,
            ..
        } = self.geometry(ws);
        let keep = 1.0 - self.slip.as_ref().map_or(0.0, |s| s.eval(t)[0]);
        let r = c - ws.origin();
        for_each_ancestor_column(model, body, |k| {
            let col = ws.joint_jacobian().column(k);
            let w = Vec3::new(col[0], col[1], col[2]);
            let vc = Vec3::new(col[3], col[4], col[5]) + w.cross(&r);
            let spin = w.cross(&rd);
            a[(0, k)] = e1.dot(&vc) + keep * e1.dot(&spin);
            if self.lateral {
                a[(1, k)] = e2.dot(&(vc + spin));
            }
        });
        b[0] = 0.0;
        if self.lateral {
            b[1] = 0.0;
        }
    }
    fn gamma(&self, _model: &Model, ws: &Workspace, t: f64, _u: &[f64], gamma: &mut [f64]) {
        let ContactGeometry {
            body,
            c,
            a,
            rd,
            e1,
            e2,
            p,
            inv,
        } = self.geometry(ws);
        let (keep, keep_dot) = match &self.slip {
            Some(s) => {
                let [d, dd, _] = s.eval(t);
                (1.0 - d, -dd)
            }
            None => (1.0, 0.0),
        };
        let n = self.plane.normal;
        let w = ws.angular_velocity_world(body);
        let vc = ws.point_velocity(body, &c);
        let spin = w.cross(&rd);
        // Velocity-product accelerations of the centre and of the body rotation.
        let a0c = point_bias_acceleration(ws, body, &c);
        let eps0 = ws.acc0[body.0].angular;
        // Time derivatives of the geometry: the axis turns with the wheel, the plane is fixed.
        let adot = w.cross(&a);
        // d = -p/|p| and e1 = x/|x| with |x| = |p| (see `geometry`): d/dt (y/|y|) =
        // (ẏ - y (y·ẏ)/|y|²)/|y|.
        let inv2 = inv * inv;
        let pdot = -(adot * n.dot(&a) + a * n.dot(&adot));
        let ddot = (p * (p.dot(&pdot) * inv2) - pdot) * inv;
        let rddot = ddot * self.radius;
        let x = a.cross(&n);
        let xdot = adot.cross(&n);
        let e1dot = (xdot - x * (x.dot(&xdot) * inv2)) * inv;
        let e2dot = n.cross(&e1dot);
        // Row 1: e1·v_C + k e1·(ω × r d) = 0.
        let spin_acc0 = eps0.cross(&rd) + w.cross(&rddot);
        gamma[0] = -(e1dot.dot(&vc)
            + e1.dot(&a0c)
            + keep_dot * e1.dot(&spin)
            + keep * (e1dot.dot(&spin) + e1.dot(&spin_acc0)));
        if self.lateral {
            gamma[1] = -(e2dot.dot(&(vc + spin)) + e2.dot(&(a0c + spin_acc0)));
        }
    }
}

/// A driven (rheonomic) one-degree-of-freedom joint: $u_j = \dot f(t)$, so that
/// $q_j = f(t)$ when started at $q_j(0) = f(0)$; $\gamma = \ddot f$. The one-joint case of
/// [`JointCoupling`] (coefficient 1), which it is built on. On a joint that exists but is
/// spherical, free or fixed, building the model fails with
/// [`ModelError::NotOneDofJoint`](crate::ModelError::NotOneDofJoint).
#[derive(Clone, Debug)]
pub struct DrivenJoint(JointCoupling);

impl DrivenJoint {
    /// Drives the joint named `joint` along `motion`.
    pub fn new(name: impl Into<String>, joint: impl Into<String>, motion: TimeFunction) -> Self {
        Self(JointCoupling::new(name, [(joint.into(), 1.0)]).with_value(motion))
    }
    /// The prescribed motion.
    pub fn motion(&self) -> &TimeFunction {
        &self.0.value
    }
    /// Velocity column of the driven joint (after binding).
    pub fn column(&self) -> Option<usize> {
        self.0.columns.first().map(|&(col, _)| col)
    }
}

impl Constraint for DrivenJoint {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn dim(&self) -> usize {
        1
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        self.0.bind(model)
    }
    fn validate(&self, model: &Model) -> Result<(), InvalidConstraint> {
        self.0.validate(model)
    }
    fn rows(
        &self,
        model: &Model,
        ws: &Workspace,
        t: f64,
        a: DMatrixViewMut<'_, f64>,
        b: &mut [f64],
    ) {
        self.0.rows(model, ws, t, a, b);
    }
    fn gamma(&self, model: &Model, ws: &Workspace, t: f64, u: &[f64], gamma: &mut [f64]) {
        self.0.gamma(model, ws, t, u, gamma);
    }
    fn constant_rows(&self) -> bool {
        true
    }
}

/// A fixed linear coupling of one-degree-of-freedom joint velocities (finite coefficients,
/// not all zero; checked when the model is built),
/// $\sum_k c_k u_{j_k} = \dot f(t)$: a gear or belt ratio ($u_a - r\\,u_b = 0$), a mimic joint,
/// a differential ($u_l + u_r - 2u_c = 0$); $\gamma = \ddot f$. Its row is constant
/// ([`Constraint::constant_rows`]), so it is eliminated once per partition.
#[derive(Clone, Debug)]
pub struct JointCoupling {
    name: String,
    joints: Vec<(String, f64)>,
    columns: Vec<(usize, f64)>,
    value: TimeFunction,
}

impl JointCoupling {
    /// $\sum_k c_k u_{j_k} = 0$ over the pairs (joint name, $c_k$).
    pub fn new<S: Into<String>>(
        name: impl Into<String>,
        joints: impl IntoIterator<Item = (S, f64)>,
    ) -> Self {
        Self {
            name: name.into(),
            joints: joints.into_iter().map(|(j, c)| (j.into(), c)).collect(),
            columns: Vec::new(),
            value: TimeFunction::constant(0.0),
        }
    }
    /// The right-hand side from $f(t)$: $\sum_k c_k u_{j_k} = \dot f(t)$, so that
    /// $\sum_k c_k q_{j_k} - f(t)$ stays at its initial value.
    pub fn with_value(mut self, f: TimeFunction) -> Self {
        self.value = f;
        self
    }
}

impl Constraint for JointCoupling {
    fn name(&self) -> &str {
        &self.name
    }
    fn dim(&self) -> usize {
        1
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        self.columns.clear();
        for (joint, c) in &self.joints {
            let j = resolve_one_dof_joint(model, joint)?;
            self.columns.push((j.u_index, *c));
        }
        Ok(())
    }
    fn validate(&self, _model: &Model) -> Result<(), InvalidConstraint> {
        if let Some((joint, _)) = self.joints.iter().find(|(_, c)| !c.is_finite()) {
            return Err(InvalidConstraint::new(
                format!("coefficient of joint '{joint}'"),
                ParameterViolation::NonFinite,
            ));
        }
        if self.joints.iter().all(|&(_, c)| c == 0.0) {
            return Err(InvalidConstraint::new(
                "coefficients",
                ParameterViolation::AllZero,
            ));
        }
        Ok(())
    }
    fn rows(
        &self,
        _model: &Model,
        _ws: &Workspace,
        t: f64,
        mut a: DMatrixViewMut<'_, f64>,
        b: &mut [f64],
    ) {
        for &(col, c) in &self.columns {
            a[(0, col)] += c;
        }
        b[0] = self.value.eval(t)[1];
    }
    fn gamma(&self, _model: &Model, _ws: &Workspace, t: f64, _u: &[f64], gamma: &mut [f64]) {
        gamma[0] = self.value.eval(t)[2];
    }
    fn constant_rows(&self) -> bool {
        true
    }
}

/// Jacobian of a body point as a helper for constraint implementations (3 × nu, world).
pub fn point_jacobian_of(
    model: &Model,
    ws: &Workspace,
    body: BodyId,
    point_world: &Vec3,
    out: &mut Matrix3xX<f64>,
) {
    crate::structural::point_jacobian(model, ws, body, point_world, out);
}
