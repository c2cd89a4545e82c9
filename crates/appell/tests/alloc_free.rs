//! The right-hand-side algorithms allocate nothing on a prepared [`Workspace`]: checked with a
//! counting global allocator. One test in its own binary, so that no other test thread
//! allocates while counting.

use appell::dynamics::{
    aba_current, bias, bias_current, crba, forward_dynamics, forward_dynamics_crba, gravity,
    inverse_dynamics, kinetic_energy, mass_matrix, potential_energy,
};
use appell::kinematics::{update_kinematics, update_positions};
use appell::structural::update_structural;
use appell::{Inertia, JointKind, Model, ModelBuilder, Transform, Vec3, WORLD, Workspace};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;

fn allocs() -> usize {
    counting_alloc::allocations()
}

/// Allocations made by `f` (after one warm-up call).
fn count(mut f: impl FnMut()) -> usize {
    f();
    let before = allocs();
    for _ in 0..3 {
        f();
    }
    allocs() - before
}

/// A floating base with every joint kind below it: revolute arms, a prismatic slider, a
/// ball joint, a second free body, a fixed (merged) link and a massless intermediate link.
fn model() -> Model {
    let i = |m: f64| Inertia::diagonal(m, Vec3::new(0.05, -0.02, 0.1), 0.1, 0.15, 0.2);
    let at = |x: f64, y: f64, z: f64| {
        Transform::from_xyz_rpy(Vec3::new(x, y, z), Vec3::new(0.3, -0.2, 0.5))
    };
    let mut b = ModelBuilder::new();
    for (name, inertia) in [
        ("base", i(20.0)),
        ("upper", i(3.0)),
        ("lower", i(2.0)),
        ("slider", i(1.0)),
        ("ball", i(1.5)),
        ("drone", i(0.8)),
        ("plate", i(0.5)),
        ("knuckle", Inertia::zero()),
        ("finger", i(0.3)),
    ] {
        b.body(name, inertia);
    }
    b.joint(
        "float",
        JointKind::Free,
        WORLD,
        "base",
        Transform::identity(),
    );
    b.joint(
        "shoulder",
        JointKind::Revolute {
            axis: Vec3::new(0.0, 1.0, 0.2),
        },
        "base",
        "upper",
        at(0.3, 0.0, 0.2),
    );
    b.joint(
        "elbow",
        JointKind::Revolute { axis: Vec3::x() },
        "upper",
        "lower",
        at(0.0, 0.0, -0.4),
    );
    b.joint(
        "slide",
        JointKind::Prismatic {
            axis: Vec3::new(1.0, 1.0, 0.0),
        },
        "lower",
        "slider",
        at(0.1, 0.0, -0.3),
    );
    b.joint(
        "hip",
        JointKind::Spherical,
        "base",
        "ball",
        at(-0.3, 0.1, -0.2),
    );
    b.joint(
        "tether",
        JointKind::Free,
        "ball",
        "drone",
        at(0.0, 0.0, -0.5),
    );
    b.joint(
        "weld",
        JointKind::Fixed,
        "upper",
        "plate",
        at(0.1, 0.1, 0.1),
    );
    b.joint(
        "k1",
        JointKind::Revolute { axis: Vec3::z() },
        "slider",
        "knuckle",
        at(0.05, 0.0, 0.0),
    );
    b.joint(
        "k2",
        JointKind::Revolute { axis: Vec3::y() },
        "knuckle",
        "finger",
        at(0.05, 0.0, 0.0),
    );
    b.build().expect("valid model")
}

#[test]
fn dynamics_allocate_nothing() {
    let m = model();
    let (nq, nu) = (m.nq(), m.nu());
    assert_eq!(nu, 6 + 1 + 1 + 1 + 3 + 6 + 1 + 1);
    let mut ws = Workspace::new(&m);
    let q: Vec<f64> = (0..nq).map(|k| 0.1 * (k as f64 + 1.0).sin()).collect();
    let u: Vec<f64> = (0..nu).map(|k| 0.5 * (k as f64 * 0.7).cos()).collect();
    let tau: Vec<f64> = (0..nu).map(|k| (k as f64 * 1.3).sin()).collect();
    let mut qdot = vec![0.0; nq];
    ws.apply_force(
        m.body_id("finger").unwrap(),
        &Vec3::new(0.1, 0.2, 0.3),
        &Vec3::new(1.0, -2.0, 0.5),
    );

    let mut counts: Vec<(&str, usize)> = Vec::new();
    counts.push((
        "forward_dynamics",
        count(|| {
            forward_dynamics(&m, &mut ws, &q, &u, &tau).unwrap();
        }),
    ));
    counts.push((
        "forward_dynamics_crba",
        count(|| {
            forward_dynamics_crba(&m, &mut ws, &q, &u, &tau).unwrap();
        }),
    ));
    counts.push((
        "bias",
        count(|| {
            bias(&m, &mut ws, &q, &u).unwrap();
        }),
    ));
    counts.push((
        "gravity",
        count(|| {
            gravity(&m, &mut ws, &q).unwrap();
        }),
    ));
    counts.push((
        "mass_matrix",
        count(|| {
            mass_matrix(&m, &mut ws, &q).unwrap();
        }),
    ));
    counts.push((
        "inverse_dynamics",
        count(|| {
            inverse_dynamics(&m, &mut ws, &q, &u, &tau).unwrap();
        }),
    ));
    counts.push((
        "update_positions + update_kinematics",
        count(|| {
            update_positions(&m, &mut ws, &q).unwrap();
            update_kinematics(&m, &mut ws, &q, &u).unwrap();
        }),
    ));
    counts.push((
        "update_structural",
        count(|| {
            update_structural(&m, &mut ws);
        }),
    ));
    counts.push((
        "crba, bias_current, aba_current",
        count(|| {
            crba(&m, &mut ws);
            bias_current(&m, &mut ws);
            aba_current(&m, &mut ws, &tau).unwrap();
        }),
    ));
    counts.push((
        "energies, Model::q_dot",
        count(|| {
            std::hint::black_box(kinetic_energy(&m, &ws) + potential_energy(&m, &ws));
            m.q_dot(&q, &u, &mut qdot).unwrap();
        }),
    ));

    // The counter is live: an allocation is seen.
    let seen = count(|| {
        std::hint::black_box(vec![0u8; 16]);
    });
    assert!(seen > 0, "the counting allocator counts");

    let bad: Vec<_> = counts.iter().filter(|(_, n)| *n > 0).collect();
    assert!(bad.is_empty(), "allocations per 3 calls: {bad:?}");
    // The results are meaningful (not an early error return).
    forward_dynamics(&m, &mut ws, &q, &u, &tau).unwrap();
    assert!(ws.udot().iter().all(|x| x.is_finite()));
    assert!(ws.udot().amax() > 0.0);
}
