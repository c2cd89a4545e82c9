//! The kinematic tree of the shipped assembly (KhTZ-242K + Vega-8 Profi, nq = nu = 17) as
//! URDF on standard output, for timing other libraries on the same tree.
//!
//! `cargo run --release --example assembly_urdf > tests/data/trees/assembly_tree.urdf`
//!
//! The free joint of the front half-frame and the sower's ball hitch are written as chains of
//! one-DOF joints and the revolute joints with limits ±π (`appell::urdf::UrdfExport`), the
//! form Pinocchio's fixed-base benchmark (`/work/shared/bench/pinocchio_bench.sh`) reads.
//! The constraints, tyres and soil have no URDF form: the file is the unconstrained tree.

use std::sync::Arc;

use appell::urdf::{UrdfError, UrdfExport, write_urdf};
use mta_models::assembly::{Assembly, AssemblyConfig};
use mta_models::params::{SowerParams, TractorParams};
use mta_models::terrain::Flat;

/// The shipped assembly's tree in the one-DOF URDF form (also read by `tests/assembly_urdf.rs`).
pub fn tree_urdf() -> Result<String, UrdfError> {
    let config = AssemblyConfig {
        tractor: TractorParams::khtz_242k(),
        sower: Some(SowerParams::vega_8_profi()),
        speed: 2.8,
    };
    let assembly = Assembly::build(&config, Arc::new(Flat::new(0.0))).expect("the presets build");
    let options = UrdfExport::default()
        .with_robot_name("khtz_242k_vega_8_profi")
        .with_one_dof_joints(true)
        .with_revolute_limit(Some(std::f64::consts::PI));
    write_urdf(&assembly.model, &options)
}

fn main() {
    match tree_urdf() {
        Ok(text) => print!("{text}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
