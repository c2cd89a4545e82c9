//! The Chaplygin sleigh's tree of the crate docs, shared by the tests that constrain it:
//! massless carriers `x`, `y` on prismatic joints `x`, `y`, and the `sleigh` body
//! (m = 1.5 kg, diagonal inertia 0.2 kg m²) on the heading hinge `theta`, without its knife
//! edge (each test adds its own constraints and bodies).

use appell::{Inertia, JointKind, ModelBuilder, Transform, Vec3, WORLD};

/// The sleigh's tree, unconstrained.
pub fn sleigh_tree() -> ModelBuilder {
    let mut b = ModelBuilder::new();
    b.body("x", Inertia::zero()).body("y", Inertia::zero());
    b.body(
        "sleigh",
        Inertia::diagonal(1.5, Vec3::zeros(), 0.2, 0.2, 0.2),
    );
    let slide = |axis| JointKind::Prismatic { axis };
    b.joint("x", slide(Vec3::x()), WORLD, "x", Transform::identity());
    b.joint("y", slide(Vec3::y()), "x", "y", Transform::identity());
    let hinge = JointKind::Revolute { axis: Vec3::z() };
    b.joint("theta", hinge, "y", "sleigh", Transform::identity());
    b
}
