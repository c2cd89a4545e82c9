//! Gibbs–Appell multibody dynamics (work in progress; see the crate guide once written).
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
pub mod reduced;
pub mod simulation;
pub mod spatial;
pub mod state;
pub mod structural;
#[cfg(feature = "urdf")]
pub mod urdf;
pub mod workspace;

pub use builder::{ModelBuilder, WORLD};
pub use constraint::{
    Constraint, Direction, DrivenJoint, Plane, PointVelocity, RollingContact, TimeFunction,
};
pub use error::{DynamicsError, ElementKind, InertiaViolation, ModelError, PlacementViolation};
pub use force::{ForceElement, ForceFault, JointSpringDamper};
pub use inertia::Inertia;
pub use joint::JointKind;
pub use model::{Body, BodyId, Frame, FrameId, Joint, Model};
pub use spatial::{Force, Mat3, Motion, SpatialInertia, Transform, Vec3};
pub use state::State;
pub use workspace::Workspace;
