//! `mta urdf SCENARIO.toml`: the scenario's assembly tree as URDF, read back by the URDF
//! importer; overrides reach it; `--one-dof` gives the benchmarked tree; `--out` writes a file.

mod common;

use common::{mta, temp_dir};

use appell::urdf::{RootJoint, parse_urdf};

fn stdout_of(args: &[&str]) -> String {
    let o = mta(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn the_assembly_tree_reads_back_with_its_coordinates_and_mass() {
    let text = stdout_of(&["urdf", "scenarios/assembly-seedbed.toml"]);
    let tree = parse_urdf(&text, RootJoint::Fixed).expect("valid URDF");
    assert_eq!((tree.nq(), tree.nu()), (17, 17));
    let front = tree.body(tree.body_id("front").expect("front half-frame"));
    assert_eq!(front.joint.kind.name(), "free");
    let hitch = tree.joint("hitch").expect("the sower's hitch");
    assert_eq!(hitch.kind.name(), "spherical");
    // The tractor alone: 12 coordinates (free base, psi, oscillation pin, four spins).
    let tractor = parse_urdf(
        &stdout_of(&["urdf", "scenarios/tractor-seedbed.toml"]),
        RootJoint::Fixed,
    )
    .expect("valid URDF");
    assert_eq!(tractor.nu(), 12);
    assert!(tractor.total_mass() < tree.total_mass());
}

#[test]
fn overrides_reach_the_tree() {
    let text = stdout_of(&[
        "urdf",
        "scenarios/tractor-seedbed.toml",
        "--set",
        "tractor.front.mass=5000",
    ]);
    let tree = parse_urdf(&text, RootJoint::Fixed).expect("valid URDF");
    let front = tree.body(tree.body_id("front").expect("front"));
    assert_eq!(front.inertia.mass, 5000.0);
}

#[test]
fn one_dof_is_the_benchmarked_tree_and_out_writes_it() {
    let dir = temp_dir("cli-urdf", "out");
    let file = dir.join("tree.urdf");
    let o = mta(&[
        "urdf",
        "scenarios/assembly-seedbed.toml",
        "--one-dof",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.is_empty() && o.stderr.is_empty());
    let text = std::fs::read_to_string(&file).unwrap();
    assert_eq!(text, include_str!("../benches/data/assembly_tree.urdf"));
    assert!(!dir.join("tree.urdf.tmp").exists());
}
