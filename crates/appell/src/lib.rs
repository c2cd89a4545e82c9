//! Gibbs–Appell multibody dynamics for trees of rigid bodies, with the structural matrices as
//! public output and velocity (nonholonomic and rheonomic) constraints through
//! pseudo-velocities.
//!
//! `appell` builds a tree of rigid bodies from fixed, revolute, prismatic, spherical and free
//! joints (by hand or from URDF), and for any state gives
//!
//! * the **structural matrices** $W_{C,i}$ ($v_{C_i} = W_{C,i} u$, world axes) and
//!   $W_{\omega,i}$ ($\omega_i^{(i)} = W_{\omega,i} u$, body axes) of every body, with the
//!   velocity-product accelerations $a^0_{C_i}$, $\varepsilon^0_i$;
//! * the mass matrix $M$ (CRBA), the bias $h$ (RNEA), forward dynamics (ABA or CRBA +
//!   Cholesky), energies;
//! * under velocity constraints $A(q,t) u = b(q,t)$ (knife edges, rolling contacts,
//!   prescribed joint motion), the pseudo-velocities $u = G v + g$ and the reduced (Maggi)
//!   equations $\tilde M \dot v = \tilde F$ with $\tilde M = G^T M G$;
//! * time integration (DOPRI5, DOP853, RK4, Radau IIA) and a simulation driver that samples
//!   at exact times, locates events and switches the velocity partition when it degrades.
//!
//! The theory, with the mapping to the equations (8)–(17) of the machine–tractor-assembly
//! paper the project follows, is in `docs/theory.md` of the repository; the integrators'
//! design in `docs/integration.md`; the independent references the tests compare with in
//! `docs/validation.md`.
//!
//! # Quick start
//!
//! A double pendulum (structural matrices and forward dynamics), then a Chaplygin sleigh (a
//! body with a knife edge: one nonholonomic constraint) simulated for two seconds.
//!
//! ```
//! use std::ops::ControlFlow;
//!
//! use appell::dynamics::{forward_dynamics, kinetic_energy};
//! use appell::kinematics::update_kinematics;
//! use appell::reduced::choose_partition;
//! use appell::simulation::{SimOptions, simulate};
//! use appell::structural::update_structural;
//! use appell::{Inertia, JointKind, Model, ModelBuilder, PointVelocity, State, Transform};
//! use appell::{Vec3, WORLD, Workspace};
//! use nalgebra::DVector;
//!
//! // A double pendulum swinging about y: point masses 1 m below each hinge.
//! let mut b = ModelBuilder::new();
//! b.body("upper", Inertia::point(2.0, Vec3::new(0.0, 0.0, -1.0)));
//! b.body("lower", Inertia::point(1.0, Vec3::new(0.0, 0.0, -1.0)));
//! let hinge = JointKind::Revolute { axis: Vec3::y() };
//! b.joint("shoulder", hinge, WORLD, "upper", Transform::identity());
//! let elbow = Transform::from_translation(Vec3::new(0.0, 0.0, -1.0));
//! b.joint("elbow", hinge, "upper", "lower", elbow);
//! let model = b.build()?;
//! let mut ws = Workspace::new(&model); // all buffers, allocated once
//!
//! // Structural matrices at (q, u): the CoM velocity is W_C u, the angular velocity W_ω u.
//! let (q, u) = ([0.3, -0.2], [0.5, 1.0]);
//! update_kinematics(&model, &mut ws, &q, &u)?;
//! update_structural(&model, &mut ws);
//! let lower = model.body_id("lower").unwrap();
//! let v_c = ws.w_c(lower) * DVector::from_column_slice(&u);
//! assert!((v_c - ws.com_velocity(lower)).norm() < 1e-12);
//! assert!(((ws.w_omega(lower) * DVector::from_column_slice(&u))[1] - 1.5).abs() < 1e-12);
//!
//! // Forward dynamics without joint torques.
//! let qdd = forward_dynamics(&model, &mut ws, &q, &u, &[0.0, 0.0])?;
//! assert!(qdd.iter().all(|a| a.is_finite()));
//!
//! // A Chaplygin sleigh: carriers x, y (massless prismatic links), heading θ, and a
//! // knife edge 0.3 m behind the centre of mass that forbids sideways sliding.
//! let mut b = ModelBuilder::new();
//! b.body("x", Inertia::zero()).body("y", Inertia::zero());
//! b.body("sleigh", Inertia::diagonal(1.5, Vec3::zeros(), 0.2, 0.2, 0.2));
//! b.joint("x", JointKind::Prismatic { axis: Vec3::x() }, WORLD, "x", Transform::identity());
//! b.joint("y", JointKind::Prismatic { axis: Vec3::y() }, "x", "y", Transform::identity());
//! b.joint("theta", JointKind::Revolute { axis: Vec3::z() }, "y", "sleigh", Transform::identity());
//! b.constraint(PointVelocity::knife_edge("knife", "sleigh", Vec3::new(-0.3, 0.0, 0.0), Vec3::y()));
//! let sleigh: Model = b.build()?;
//! assert_eq!((sleigh.nu(), sleigh.nv()), (3, 2));
//!
//! // The independent velocities at θ = 0 are (ẋ, θ̇); ẏ = 0.3 θ̇ follows from the knife edge.
//! let mut ws = Workspace::new(&sleigh);
//! choose_partition(&sleigh, &mut ws, 0.0, &[0.0; 3])?;
//! assert_eq!(ws.independent(), &[0, 2]);
//! let start = State { t: 0.0, q: vec![0.0; 3], v: vec![1.0, 2.0] };
//!
//! let (mut worst, mut energy) = (0.0_f64, Vec::new());
//! let mut observer = |m: &Model, ws: &Workspace, _t: f64, _q: &[f64], u: &[f64], _v: &[f64]| {
//!     worst = worst.max(ws.constraint_residual(u)); // |A u - b|
//!     energy.push(kinetic_energy(m, ws));
//!     ControlFlow::Continue(())
//! };
//! let summary = simulate(&sleigh, &start, 2.0, &SimOptions::default(), &mut observer)?;
//! assert_eq!(summary.samples, 201); // t = k/100 s, k = 0..=200
//! assert!(worst < 1e-12);
//! assert!((energy[200] - energy[0]).abs() < 1e-8 * energy[0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Concepts and types
//!
//! | concept | type or function |
//! |---|---|
//! | the tree: bodies, joints, frames, constraints, force elements, gravity; immutable once built | [`Model`], built by [`ModelBuilder`] (bodies, joints and frames by name, in any order; [`WORLD`] is the fixed root), or by `urdf::load_urdf` (feature `urdf`; `urdf::load_urdf_builder` to add constraints and loads before building; `urdf::write_urdf` writes the tree back) |
//! | mass, centre of mass and central inertia of a body | [`Inertia`]; spatial algebra in [`spatial`] ([`Transform`], [`Motion`], [`Force`], [`SpatialInertia`]) |
//! | how a joint moves, its $q$ and $u$ (the table in [`JointKind`]); $\dot q = H(q) u$ | [`JointKind`]: `Fixed`, `Revolute`, `Prismatic`, `Spherical` (Cardan angles), `Free` |
//! | the state integrated: time, coordinates, independent velocities | [`State`] ($v = u$ without constraints, the pseudo-velocities with) |
//! | every buffer of an evaluation, and its results | [`Workspace`]: poses, velocities, $W_C$, $W_\omega$, $M$, $h$, $A$, $b$, $\gamma$, $G$, $g$, $\tilde M$, $\tilde F$, $\dot v$ |
//! | kinematics and structural matrices | [`kinematics::update_kinematics`], [`structural::update_structural`], [`Workspace::w_c`], [`Workspace::w_omega`], [`structural::point_jacobian`] |
//! | the unconstrained equations $M\dot u + h = \tau$ | [`dynamics`]: [`crba`](dynamics::crba), [`bias`](dynamics::bias), [`inverse_dynamics`](dynamics::inverse_dynamics), [`forward_dynamics`](dynamics::forward_dynamics) (ABA), [`forward_dynamics_crba`](dynamics::forward_dynamics_crba) |
//! | a velocity constraint $A u = b$ with $\gamma = \dot b - \dot A u$ | the [`Constraint`] trait (`rows` writes $A$, $b$; `gamma` writes $\gamma$); built in: [`PointVelocity`] (knife edge, no side slip), [`RollingContact`] (thin wheel on a [`Plane`], optional slip), [`DrivenJoint`] (prescribed $q_j(t)$ from a [`TimeFunction`]), [`JointCoupling`] (gear ratios, locked drivelines) |
//! | an applied load that depends on the state (spring, damper, tyre, soil, drive) | the [`ForceElement`] trait (`apply` adds forces through [`Workspace::apply_force`] and joint forces into `tau`); built in: [`JointSpringDamper`] |
//! | pseudo-velocities and the reduced equations | [`reduced`]: [`choose_partition`](reduced::choose_partition), [`set_partition`](reduced::set_partition), [`velocities_from_pseudo`](reduced::velocities_from_pseudo), [`reduced_dynamics`](reduced::reduced_dynamics) ($\tilde M$ formed as [`MassProjection`](reduced::MassProjection) says, [`Workspace::set_mass_projection`]) |
//! | time integration of any ODE | [`integrate`]: the `OdeSystem` trait, steppers `Dopri5`, `Dop853`, `Rk4`, `Radau5`, the `Simulation` driver (samples, events, hooks) |
//! | simulating a model | [`simulation::simulate`] with [`SimOptions`](simulation::SimOptions) and an [`Observer`](simulation::Observer) (any `FnMut(&Model, &Workspace, t, q, u, v) -> ControlFlow<()>`), which sees the workspace evaluated at each sample |
//! | errors | [`ModelError`] (building: unknown names, cycles, bad inertia, …), [`DynamicsError`] (evaluation: dimensions, a workspace of other sizes, non-finite inputs or results, Cardan singularity, singular or redundant constraints, force faults), `integrate::IntegrateError` (a run, with the last good state) |
//!
//! Units are SI (m, kg, s, rad, N, N·m); gravity is $(0, 0, -9.81)$ m/s² unless set with
//! [`ModelBuilder::gravity`]. World and parent-frame vectors are plain, body-axes vectors are
//! marked in the docs; angles of spherical and free joints are Cardan angles
//! $R = R_z(\gamma) R_y(\beta) R_x(\alpha)$, singular at $\cos\beta = 0$
//! ([`DynamicsError::CardanSingularity`], never a NaN).
//!
//! # Allocation
//!
//! Building a [`Model`] and creating a [`Workspace`] allocate. Everything evaluated on a
//! prepared workspace does not: kinematics, structural matrices, CRBA, RNEA, ABA, the
//! constraint rows, the partition's LU, $G$, $g$, the reduced equations and their Cholesky
//! factor, and the built-in constraints and force elements (`tests/alloc_free.rs` counts with a
//! global allocator); the steppers allocate nothing per step and a run's allocation count
//! does not depend on its length (`tests/integrate_alloc.rs`). Results are returned as
//! references into the workspace. Implementations of [`Constraint`] and [`ForceElement`] must
//! keep that promise. Error values allocate (they carry names and the last good state).
//!
//! # References
//!
//! * P. Appell, Sur une forme générale des équations de la dynamique, *C. R. Acad. Sci.
//!   Paris* 129 (1899) 317–320.
//! * G. A. Maggi, *Principii della teoria matematica del movimento dei corpi*, Hoepli, 1896.
//! * R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer, 2008 (CRBA, RNEA, ABA,
//!   spatial algebra).
//! * E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
//!   Springer, 1993; E. Hairer, G. Wanner, *… II*, 2nd ed., 1996 (the integrators).
//! * I. Galych, R. Antoshchenkov, V. Antoshchenkov et al., Estimating the dynamics of a
//!   machine-tractor assembly considering the effect of the supporting surface profile,
//!   *Eastern-European Journal of Enterprise Technologies* 1/7 (109), 2021,
//!   DOI [10.15587/1729-4061.2021.225117](https://doi.org/10.15587/1729-4061.2021.225117)
//!   (the structural matrices $W_C$, $W_\omega$ and the reduced equations (8)–(17)).
#![deny(missing_docs)]
// Numerical kernels index several parallel arrays by the same velocity column; an index loop
// says that more plainly than zipped iterators.
#![allow(clippy::needless_range_loop)]

pub mod builder;
pub mod constraint;
pub mod dynamics;
pub mod error;
pub mod force;
pub mod inertia;
pub mod integrate;
pub mod joint;
pub mod kinematics;
pub mod model;
mod plan;
pub mod reduced;
pub mod simulation;
pub mod spatial;
pub mod state;
pub mod structural;
pub mod timing;
mod trig;
#[cfg(feature = "urdf")]
pub mod urdf;
pub mod workspace;

pub use builder::{ModelBuilder, WORLD};
pub use constraint::{
    Constraint, Direction, DrivenJoint, InvalidConstraint, JointCoupling, ParameterViolation,
    Plane, PointVelocity, RollingContact, TimeFunction,
};
pub use error::{DynamicsError, ElementKind, InertiaViolation, ModelError, PlacementViolation};
pub use force::{ForceElement, ForceFault, JointSpringDamper};
pub use inertia::Inertia;
pub use joint::JointKind;
pub use model::{Body, BodyId, Frame, FrameId, Joint, Model};
pub use spatial::{Force, Mat3, Motion, SpatialInertia, Transform, Vec3};
pub use state::State;
pub use workspace::Workspace;
