//! The dynamics of the machine-tractor assembly's own tree against Pinocchio 4.1.0.
//!
//! Reference: `tests/data/assembly/pinocchio.json`, computed by Pinocchio (`crba`,
//! `nonLinearEffects`, `computeGeneralizedGravity`, `rnea`, `aba`, `computeKineticEnergy`) by
//! `tests/data/assembly/gen_pinocchio.py` from `benches/data/assembly_tree.urdf` — the shipped
//! presets' tree as this project's URDF export writes it, with the front half-frame's free
//! joint and the sower's ball hitch as chains of one-DOF joints (`tests/cli_urdf.rs`
//! keeps the file in step with the presets) — at four seeded random states.
//!
//! Two routes:
//! 1. the URDF read back (`parse_urdf`): $M$, $h$, gravity forces, inverse and forward
//!    dynamics, kinetic energy per element against Pinocchio's;
//! 2. the model the simulations integrate (`Assembly::build`, free and ball joints with
//!    body-axis angular velocities $u$): with $\dot q = H(q)\\,u$ (`Model::q_dot`), its
//!    $M_u = H^T M_{\dot q} H$ and gravity forces $H^T g_{\dot q}$ against Pinocchio's $M$
//!    and gravity of the chain, and its kinetic energy at $u = H^{-1} \dot q$.
//!
//! Tolerance: 1e-9 absolute or 1e-8 relative per element, as for the other Pinocchio trees
//! (`tests/reference_trees.rs`).

mod common;

use common::json_numbers;
use std::sync::Arc;

use appell::dynamics::{
    bias, forward_dynamics, gravity, inverse_dynamics, kinetic_energy, mass_matrix,
};
use appell::kinematics::update_kinematics;
use appell::urdf::{RootJoint, parse_urdf};
use appell::{Model, Workspace};
use mta_models::assembly::{Assembly, AssemblyConfig};
use mta_models::params::{SowerParams, TractorParams};
use mta_models::terrain::Flat;
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

const ATOL: f64 = 1e-9;
const RTOL: f64 = 1e-8;

fn reference() -> Value {
    serde_json::from_str(include_str!("data/assembly/pinocchio.json")).expect("valid JSON")
}

/// Position in Pinocchio's order of each of `model`'s coordinates (matched by name).
fn order(model: &Model, names: &[String]) -> Vec<usize> {
    model
        .q_names()
        .iter()
        .map(|n| {
            names
                .iter()
                .position(|m| m == n)
                .unwrap_or_else(|| panic!("{n} not in Pinocchio's model"))
        })
        .collect()
}

fn close(what: &str, got: f64, want: f64) {
    let err = (got - want).abs();
    assert!(
        err <= ATOL || err <= RTOL * want.abs(),
        "{what}: {got} against Pinocchio's {want} (error {err:.2e})"
    );
}

fn close_all(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        close(&format!("{what}[{k}]"), *g, *w);
    }
}

/// The state's vectors and matrix in `model`'s order.
struct Ref {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau: Vec<f64>,
    m: DMatrix<f64>,
    nle: Vec<f64>,
    gravity: Vec<f64>,
    rnea: Vec<f64>,
    aba: Vec<f64>,
    kinetic_energy: f64,
}

fn states(model: &Model) -> Vec<Ref> {
    let data = reference();
    let names: Vec<String> = data["joint_names"]
        .as_array()
        .expect("names")
        .iter()
        .map(|s| s.as_str().expect("name").to_owned())
        .collect();
    let p = order(model, &names);
    let pick = |x: &[f64]| p.iter().map(|&i| x[i]).collect::<Vec<f64>>();
    data["states"]
        .as_array()
        .expect("states")
        .iter()
        .map(|s| {
            let rows: Vec<Vec<f64>> = s["M"]
                .as_array()
                .expect("M")
                .iter()
                .map(json_numbers)
                .collect();
            let n = p.len();
            Ref {
                q: pick(&json_numbers(&s["q"])),
                v: pick(&json_numbers(&s["v"])),
                a: pick(&json_numbers(&s["a"])),
                tau: pick(&json_numbers(&s["tau"])),
                m: DMatrix::from_fn(n, n, |i, j| rows[p[i]][p[j]]),
                nle: pick(&json_numbers(&s["nle"])),
                gravity: pick(&json_numbers(&s["gravity"])),
                rnea: pick(&json_numbers(&s["rnea"])),
                aba: pick(&json_numbers(&s["aba"])),
                kinetic_energy: s["kinetic_energy"].as_f64().expect("number"),
            }
        })
        .collect()
}

fn chain() -> Model {
    parse_urdf(
        include_str!("../benches/data/assembly_tree.urdf"),
        RootJoint::Fixed,
    )
    .expect("loads")
}

#[test]
fn the_assembly_tree_from_its_urdf_matches_pinocchio() {
    let model = chain();
    let total = reference()["total_mass"].as_f64().expect("mass");
    close("total mass", model.total_mass(), total);
    let mut ws = Workspace::new(&model);
    for (k, s) in states(&model).iter().enumerate() {
        let m = mass_matrix(&model, &mut ws, &s.q).expect("M").clone();
        close_all(&format!("state {k}: M"), m.as_slice(), s.m.as_slice());
        let h = bias(&model, &mut ws, &s.q, &s.v).expect("h").clone();
        close_all(&format!("state {k}: nle"), h.as_slice(), &s.nle);
        let g = gravity(&model, &mut ws, &s.q).expect("g").clone();
        close_all(&format!("state {k}: gravity"), g.as_slice(), &s.gravity);
        let t = inverse_dynamics(&model, &mut ws, &s.q, &s.v, &s.a)
            .expect("rnea")
            .clone();
        close_all(&format!("state {k}: rnea"), t.as_slice(), &s.rnea);
        let a = forward_dynamics(&model, &mut ws, &s.q, &s.v, &s.tau)
            .expect("aba")
            .clone();
        close_all(&format!("state {k}: aba"), a.as_slice(), &s.aba);
        update_kinematics(&model, &mut ws, &s.q, &s.v).expect("kinematics");
        close(
            &format!("state {k}: kinetic energy"),
            kinetic_energy(&model, &ws),
            s.kinetic_energy,
        );
    }
}

/// $H(q)$ of `model` ($\dot q = H u$), column by column from `Model::q_dot`.
fn rate_map(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let n = model.nu();
    let mut h = DMatrix::zeros(model.nq(), n);
    let (mut e, mut col) = (vec![0.0; n], vec![0.0; model.nq()]);
    for j in 0..n {
        e.fill(0.0);
        e[j] = 1.0;
        model
            .q_dot(q, &e, &mut col)
            .expect("away from the Cardan singularity");
        h.set_column(j, &DVector::from_column_slice(&col));
    }
    h
}

#[test]
fn the_simulated_assembly_model_matches_pinocchio_through_its_rate_map() {
    let config = AssemblyConfig {
        tractor: TractorParams::khtz_242k(),
        sower: Some(SowerParams::vega_8_profi()),
        speed: 2.8,
    };
    let assembly = Assembly::build(&config, Arc::new(Flat::new(0.0))).expect("presets build");
    let model = &assembly.model;
    let mut ws = Workspace::new(model);
    for (k, s) in states(model).iter().enumerate() {
        let h = rate_map(model, &s.q);
        let m = mass_matrix(model, &mut ws, &s.q).expect("M").clone();
        let want = h.transpose() * &s.m * &h;
        close_all(&format!("state {k}: Hᵀ M H"), m.as_slice(), want.as_slice());
        let g = gravity(model, &mut ws, &s.q).expect("g").clone();
        let want = h.transpose() * DVector::from_column_slice(&s.gravity);
        close_all(&format!("state {k}: Hᵀ g"), g.as_slice(), want.as_slice());
        let u = h
            .clone()
            .lu()
            .solve(&DVector::from_column_slice(&s.v))
            .expect("H invertible");
        update_kinematics(model, &mut ws, &s.q, u.as_slice()).expect("kinematics");
        close(
            &format!("state {k}: kinetic energy"),
            kinetic_energy(model, &ws),
            s.kinetic_energy,
        );
    }
}
