//! `benches/data/assembly_tree.urdf` (the tree both the core bench and Pinocchio time, with
//! Pinocchio's inputs and outputs in `benches/data/pinocchio_inputs.json`) is what
//! `cargo run --example assembly_urdf` writes from the shipped presets today: a change of the
//! presets or of the export shows here, not as a silently stale benchmark.

use appell::urdf::{RootJoint, parse_urdf};

#[allow(dead_code)] // the example's `main`
#[path = "../examples/assembly_urdf.rs"]
mod example;

#[test]
fn the_benchmarked_tree_is_the_shipped_assembly() {
    let text = example::tree_urdf().expect("writes");
    let committed = include_str!("../benches/data/assembly_tree.urdf");
    assert!(
        text == committed,
        "benches/data/assembly_tree.urdf is stale: regenerate it with \
         `cargo run --release --example assembly_urdf > benches/data/assembly_tree.urdf` \
         and Pinocchio's inputs (docs/performance.md)"
    );
    let tree = parse_urdf(committed, RootJoint::Fixed).expect("reads");
    assert_eq!((tree.nq(), tree.nu()), (17, 17));
}
