//! The reduced (Maggi) equations on the assembly's own tree under its kinds of velocity
//! constraints, against Pinocchio and a Lagrange-multiplier solve.
//!
//! Reference: `tests/data/assembly/constrained.json`, from `tests/data/assembly/gen_constrained.py`:
//! the tree of `benches/data/assembly_tree.urdf` (the presets' tree with one-DOF joints) under
//! nine constraint rows of the assembly's kinds — the articulation driven at zero rate, the
//! locked driveline (three rows), no side slip at the three axles (the body's y axis projected
//! on the ground), the two sower wheels rolling on $z = 0$ — each row formed from Pinocchio's
//! joint Jacobians, $\gamma = -\dot A u$ by central differences along $\dot q = u$, and
//! $\dot u$ from $[M\\; A^T; A\\; 0][\dot u; \lambda] = [\tau - h; \gamma]$ with Pinocchio's
//! $M$ and $h$, at four seeded states with $A u = 0$.
//!
//! Here the same tree is read with `parse_urdf_builder`, the same constraints are added with
//! this crate's `DrivenJoint`, `JointCoupling`, `PointVelocity::no_side_slip` and
//! `RollingContact`, and `reduced_dynamics` gives $\dot u = G \dot v + w$ from the
//! pseudo-velocities. The central differences of the reference (step $h$ = 1e-6) carry a
//! rounding error of about $\epsilon / h \approx$ 1e-10 relative in $\gamma$ (truncation
//! $h^2$, far less), hence the tolerance 1e-9 relative to the largest acceleration; measured:
//! 4e-11.

mod common;

use appell::reduced::{choose_partition, pseudo_from_velocities, reduced_dynamics};
use appell::urdf::{RootJoint, parse_urdf_builder};
use appell::{
    DrivenJoint, JointCoupling, Model, Plane, PointVelocity, RollingContact, TimeFunction, Vec3,
    Workspace,
};
use common::json_numbers;
use serde_json::Value;

fn reference() -> Value {
    serde_json::from_str(include_str!("data/assembly/constrained.json")).expect("valid JSON")
}

fn text(v: &Value) -> &str {
    v.as_str().expect("string")
}

/// The tree with the reference's constraints.
fn constrained(spec: &Value) -> Model {
    let urdf = include_str!("../benches/data/assembly_tree.urdf");
    let mut b = parse_urdf_builder(urdf, RootJoint::Fixed).expect("loads");
    for j in spec["driven"].as_array().expect("driven") {
        b.constraint(DrivenJoint::new(
            format!("drive_{}", text(j)),
            text(j),
            TimeFunction::constant(0.0),
        ));
    }
    let reference = text(&spec["locked"]["reference"]);
    for j in spec["locked"]["others"].as_array().expect("others") {
        b.constraint(JointCoupling::new(
            format!("lock_{}", text(j)),
            [(text(j), 1.0), (reference, -1.0)],
        ));
    }
    for c in spec["no_side_slip"].as_array().expect("no_side_slip") {
        let p = json_numbers(&c["point"]);
        b.constraint(PointVelocity::no_side_slip(
            text(&c["name"]),
            text(&c["body"]),
            Vec3::new(p[0], p[1], p[2]),
            Vec3::y(),
        ));
    }
    for c in spec["rolling"].as_array().expect("rolling") {
        b.constraint(
            RollingContact::new(
                text(&c["name"]),
                text(&c["body"]),
                Vec3::zeros(),
                Vec3::y(),
                c["radius"].as_f64().expect("radius"),
                Plane::horizontal(0.0),
            )
            .longitudinal_only(),
        );
    }
    b.build().expect("valid constrained tree")
}

#[test]
fn the_reduced_equations_on_the_assembly_tree_match_the_multiplier_solution() {
    let data = reference();
    let model = constrained(&data["constraints"]);
    assert_eq!(
        (model.nu(), model.n_constraint_rows(), model.nv()),
        (17, 9, 8)
    );
    let names: Vec<&str> = data["joint_names"]
        .as_array()
        .expect("names")
        .iter()
        .map(text)
        .collect();
    // Our coordinate k is Pinocchio's p[k].
    let p: Vec<usize> = model
        .q_names()
        .iter()
        .map(|n| names.iter().position(|m| m == n).expect("same joints"))
        .collect();
    let pick = |x: &[f64]| p.iter().map(|&i| x[i]).collect::<Vec<f64>>();
    let mut ws = Workspace::new(&model);
    for (k, s) in data["states"]
        .as_array()
        .expect("states")
        .iter()
        .enumerate()
    {
        let (q, u, tau) = (
            pick(&json_numbers(&s["q"])),
            pick(&json_numbers(&s["u"])),
            pick(&json_numbers(&s["tau"])),
        );
        let want = pick(&json_numbers(&s["udot"]));
        choose_partition(&model, &mut ws, 0.0, &q).expect("a partition");
        let mut v = vec![0.0; model.nv()];
        pseudo_from_velocities(&ws, &u, &mut v);
        reduced_dynamics(&model, &mut ws, 0.0, &q, &v, Some(&tau)).expect("reduced dynamics");
        // The pseudo-velocities give back the reference's rates (they satisfy A u = 0).
        for (j, (a, b)) in ws.u_full().iter().zip(&u).enumerate() {
            assert!(
                (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                "state {k}: u[{j}] = {a}, {b}"
            );
        }
        let scale = want.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
        for (j, (a, b)) in ws.udot_full().iter().zip(&want).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9 * scale,
                "state {k}: u̇ of {} = {a}, the multiplier solution {b} (scale {scale})",
                model.u_names()[j]
            );
        }
    }
}
