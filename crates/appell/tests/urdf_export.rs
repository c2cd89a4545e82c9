//! URDF export (`appell::urdf::write_urdf`) checked by reading the file back.
//!
//! - **Round trip**: a model written and parsed again has the same coordinates, bodies,
//!   frames, masses, poses, mass matrix and bias at random states (to rounding: the joint
//!   origins' `rpy` angles are recomputed from the rotation matrices).
//! - **One-DOF form**: spherical and free joints written as chains of one-DOF joints describe
//!   the same configurations ($R = R_z R_y R_x$ of the Cardan coordinates) with the joint
//!   rates $\dot q$ as velocities: the same body poses at the same coordinates, the same kinetic
//!   energy at $u' = \dot q = H(q)\\,u$, and, at rest, accelerations $\ddot q = H(q)\\,\dot u$.
//!   The reference is the model itself through its own $H(q)$ (`Model::q_dot`), an
//!   independent path: the chain's dynamics never see the Cardan-rate map.

use appell::dynamics::{bias, forward_dynamics, kinetic_energy, mass_matrix};
use appell::kinematics::{frame_pose, update_kinematics};
use appell::urdf::{RootJoint, UrdfExport, parse_urdf, write_urdf};
use appell::{Inertia, JointKind, Mat3, Model, ModelBuilder, Transform, Vec3, WORLD, Workspace};

/// A tree with every joint kind: a free base, a spherical joint, a prismatic and revolute
/// joints about general axes, links merged by fixed joints (one off a mid-tree body), user
/// frames on a body and on the world, a placement pitched by exactly 90° (the `rpy` gimbal).
fn every_kind() -> Model {
    let mut b = ModelBuilder::new();
    let tensor = Mat3::new(0.3, 0.02, -0.01, 0.02, 0.4, 0.03, -0.01, 0.03, 0.5);
    b.body(
        "base",
        Inertia::in_frame(
            12.0,
            &Transform::from_translation(Vec3::new(0.1, 0.0, 0.05)),
            tensor,
        ),
    );
    b.body(
        "arm",
        Inertia::cuboid(2.0, Vec3::new(0.0, 0.0, 0.2), Vec3::new(0.1, 0.1, 0.4)),
    );
    b.body(
        "slide",
        Inertia::diagonal(1.0, Vec3::new(0.05, 0.0, 0.0), 0.01, 0.02, 0.03),
    );
    b.body(
        "ball",
        Inertia::diagonal(0.7, Vec3::new(0.0, 0.1, 0.0), 0.01, 0.01, 0.02),
    );
    b.body(
        "wheel",
        Inertia::diagonal(3.0, Vec3::zeros(), 0.2, 0.35, 0.2),
    );
    b.body("bracket", Inertia::point(0.5, Vec3::new(0.02, 0.0, -0.03)));
    b.joint(
        "base_joint",
        JointKind::Free,
        WORLD,
        "base",
        Transform::identity(),
    );
    let shoulder = Transform::from_xyz_rpy(Vec3::new(0.3, 0.1, 0.2), Vec3::new(0.2, -0.4, 0.7));
    let axis = Vec3::new(0.3, -0.5, 0.8);
    b.joint(
        "shoulder",
        JointKind::Revolute { axis },
        "base",
        "arm",
        shoulder,
    );
    let pitched = Transform::from_xyz_rpy(
        Vec3::new(0.0, 0.0, 0.4),
        Vec3::new(0.3, std::f64::consts::FRAC_PI_2, 0.0),
    );
    let slide_axis = Vec3::new(1.0, 0.2, -0.1);
    b.joint(
        "slider",
        JointKind::Prismatic { axis: slide_axis },
        "arm",
        "slide",
        pitched,
    );
    let hitch = Transform::from_xyz_rpy(Vec3::new(-0.5, 0.0, 0.1), Vec3::new(0.0, 0.1, -0.2));
    b.joint("hitch", JointKind::Spherical, "base", "ball", hitch);
    let hub = Transform::from_translation(Vec3::new(0.0, 0.4, -0.2));
    b.joint(
        "spin",
        JointKind::Revolute { axis: Vec3::y() },
        "ball",
        "wheel",
        hub,
    );
    let weld = Transform::from_xyz_rpy(Vec3::new(0.1, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.5));
    b.joint("weld", JointKind::Fixed, "arm", "bracket", weld);
    b.frame(
        "tool",
        "bracket",
        Transform::from_translation(Vec3::new(0.0, 0.0, 0.1)),
    );
    b.frame(
        "marker",
        WORLD,
        Transform::from_translation(Vec3::new(1.0, 2.0, 0.0)),
    );
    b.build().expect("valid tree")
}

fn panda() -> Model {
    let text = include_str!("../../../tests/data/trees/panda.urdf");
    parse_urdf(text, RootJoint::Fixed).expect("panda loads")
}

fn tree_20() -> Model {
    let text = include_str!("../../../tests/data/trees/tree_20.urdf");
    parse_urdf(text, RootJoint::Free).expect("tree_20 loads")
}

/// Deterministic pseudo-random numbers in [-1, 1] (a 64-bit LCG; no dependency).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

fn close(what: &str, a: &[f64], b: &[f64], rtol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= rtol * scale,
            "{what}[{k}]: {x} against {y}"
        );
    }
}

fn close_pose(what: &str, a: &Transform, b: &Transform) {
    close(
        &format!("{what} rotation"),
        a.rotation.as_slice(),
        b.rotation.as_slice(),
        1e-13,
    );
    let (ta, tb) = (a.translation, b.translation);
    close(
        &format!("{what} translation"),
        ta.as_slice(),
        tb.as_slice(),
        1e-13,
    );
}

/// `x` given in `from`'s coordinate order, in `to`'s (matched by name).
fn reorder(from: &Model, to: &Model, x: &[f64]) -> Vec<f64> {
    to.q_names()
        .iter()
        .map(|n| x[from.q_index(n).unwrap_or_else(|| panic!("{n} missing"))])
        .collect()
}

fn round_trip(model: &Model) {
    let text = write_urdf(model, &UrdfExport::default()).expect("writes");
    let back = parse_urdf(&text, RootJoint::Fixed).expect("reads back");
    assert_eq!(back.q_names(), model.q_names());
    assert_eq!(back.u_names(), model.u_names());
    assert_eq!(back.n_bodies(), model.n_bodies());
    for (a, b) in back.bodies().iter().zip(model.bodies()) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.joint.name, b.joint.name);
        let axis = |k: &JointKind| match *k {
            JointKind::Revolute { axis } | JointKind::Prismatic { axis } => axis,
            _ => Vec3::zeros(),
        };
        let (ka, kb) = (&a.joint.kind, &b.joint.kind);
        assert_eq!(ka.name(), kb.name(), "{}", b.joint.name);
        // Normalised again on reading: the last bit may differ.
        close(
            &b.joint.name,
            axis(ka).as_slice(),
            axis(kb).as_slice(),
            1e-15,
        );
        assert_eq!(a.inertia.mass, b.inertia.mass, "{}", b.name);
        assert_eq!(a.inertia.com, b.inertia.com, "{}", b.name);
        let (ia, ib) = (a.inertia.inertia, b.inertia.inertia);
        close(&b.name, ia.as_slice(), ib.as_slice(), 1e-15);
    }
    let (mut ws, mut wb) = (Workspace::new(model), Workspace::new(&back));
    let mut rng = Lcg(7);
    for _ in 0..5 {
        let (q, u) = (rng.vec(model.nq(), 1.2), rng.vec(model.nu(), 2.0));
        let m = mass_matrix(model, &mut ws, &q).expect("M").clone();
        let mb = mass_matrix(&back, &mut wb, &q).expect("M back").clone();
        close("M", mb.as_slice(), m.as_slice(), 1e-12);
        let h = bias(model, &mut ws, &q, &u).expect("h").clone();
        let hb = bias(&back, &mut wb, &q, &u).expect("h back").clone();
        close("bias", hb.as_slice(), h.as_slice(), 1e-12);
        for frame in model.frames() {
            let fb = back.frame_id(&frame.name).expect("every frame written");
            let fa = model.frame_id(&frame.name).expect("frame");
            let (pa, pb) = (frame_pose(model, &ws, fa), frame_pose(&back, &wb, fb));
            close_pose(&frame.name, &pb, &pa);
        }
    }
}

#[test]
fn a_tree_of_every_joint_kind_reads_back_the_same() {
    round_trip(&every_kind());
}

#[test]
fn the_reference_trees_read_back_the_same() {
    round_trip(&panda());
    round_trip(&tree_20());
}

#[test]
fn one_dof_chains_describe_the_same_motion() {
    let model = every_kind();
    let options = UrdfExport::default()
        .with_one_dof_joints(true)
        .with_revolute_limit(Some(std::f64::consts::PI));
    let text = write_urdf(&model, &options).expect("writes");
    assert!(
        !text.contains("floating") && !text.contains("spherical") && !text.contains("continuous")
    );
    let chain = parse_urdf(&text, RootJoint::Fixed).expect("reads back");
    assert_eq!((chain.nq(), chain.nu()), (model.nq(), model.nu()));
    assert_eq!(chain.total_mass(), model.total_mass());
    for b in chain.bodies() {
        assert!(b.joint.nq() <= 1, "{} is not one-DOF", b.joint.name);
    }
    let (mut ws, mut wc) = (Workspace::new(&model), Workspace::new(&chain));
    let mut rng = Lcg(11);
    for _ in 0..5 {
        let (q, u) = (rng.vec(model.nq(), 1.2), rng.vec(model.nu(), 2.0));
        let mut qdot = vec![0.0; model.nq()];
        model
            .q_dot(&q, &u, &mut qdot)
            .expect("away from the Cardan singularity");
        let (qc, uc) = (reorder(&model, &chain, &q), reorder(&model, &chain, &qdot));
        update_kinematics(&model, &mut ws, &q, &u).expect("kinematics");
        update_kinematics(&chain, &mut wc, &qc, &uc).expect("chain kinematics");
        for body in model.body_ids() {
            let name = &model.body(body).name;
            let other = chain.body_id(name).expect("every body written");
            close_pose(name, wc.pose(other), ws.pose(body));
        }
        let (t, tc) = (kinetic_energy(&model, &ws), kinetic_energy(&chain, &wc));
        assert!(
            (t - tc).abs() <= 1e-12 * t,
            "kinetic energy {t} against {tc}"
        );
        // At rest, q̈ = H(q) u̇: gravity alone, so the mass matrices and gravity forces meet.
        let zero = vec![0.0; model.nu()];
        let udot = forward_dynamics(&model, &mut ws, &q, &zero, &zero)
            .expect("ABA")
            .clone();
        let mut qddot = vec![0.0; model.nq()];
        model.q_dot(&q, udot.as_slice(), &mut qddot).expect("H");
        let ac = forward_dynamics(&chain, &mut wc, &qc, &zero, &zero).expect("chain ABA");
        close("q̈", ac.as_slice(), &reorder(&model, &chain, &qddot), 1e-10);
    }
}

#[test]
fn one_dof_joints_are_named_after_the_coordinates() {
    let model = every_kind();
    let options = UrdfExport::default().with_one_dof_joints(true);
    let chain = parse_urdf(
        &write_urdf(&model, &options).expect("writes"),
        RootJoint::Fixed,
    )
    .expect("reads back");
    let mut ours = model.q_names().to_vec();
    let mut theirs = chain.q_names().to_vec();
    ours.sort();
    theirs.sort();
    assert_eq!(ours, theirs);
    // The chain's order: translations, then yaw, pitch, roll (R = Rz Ry Rx).
    let names: Vec<&str> = chain.q_names()[..6].iter().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "base_joint.x",
            "base_joint.y",
            "base_joint.z",
            "base_joint.yaw",
            "base_joint.pitch",
            "base_joint.roll"
        ]
    );
}

#[test]
fn limits_are_written_as_asked() {
    let model = every_kind();
    let text = write_urdf(&model, &UrdfExport::default()).expect("writes");
    assert!(text.contains("type=\"continuous\""), "{text}");
    assert!(text.contains("lower=\"-1000\""), "{text}");
    let bounded = UrdfExport::default()
        .with_revolute_limit(Some(3.0))
        .with_robot_name("bounded");
    let text = write_urdf(&model, &bounded).expect("writes");
    assert!(text.contains("<robot name=\"bounded\""), "{text}");
    assert!(
        !text.contains("continuous") && text.contains("upper=\"3\""),
        "{text}"
    );
}

#[test]
fn names_the_export_adds_do_not_clash() {
    // A body already named like the link the one-DOF form would add for the yaw joint.
    let mut b = ModelBuilder::new();
    b.body("base", Inertia::diagonal(1.0, Vec3::zeros(), 0.1, 0.1, 0.1));
    b.body("base_joint.x_link", Inertia::point(0.2, Vec3::zeros()));
    b.joint(
        "base_joint",
        JointKind::Free,
        WORLD,
        "base",
        Transform::identity(),
    );
    let hinge = JointKind::Revolute { axis: Vec3::z() };
    b.joint(
        "j",
        hinge,
        "base",
        "base_joint.x_link",
        Transform::identity(),
    );
    let model = b.build().expect("valid");
    let options = UrdfExport::default().with_one_dof_joints(true);
    let chain = parse_urdf(
        &write_urdf(&model, &options).expect("writes"),
        RootJoint::Fixed,
    )
    .expect("unique names read back");
    assert_eq!(chain.nq(), model.nq());
    assert_eq!(chain.total_mass(), model.total_mass());
}

/// The inertia-equivalent boxes: a body whose inertia is a uniform box's (turned by its
/// inertial frame) is drawn as that box: at its centre of mass, of the box's inertia (edges
/// and axes in whatever order the eigen solver gives them, so compared through the inertia
/// the drawn box has); massless bodies get none.
#[test]
fn inertia_boxes_are_the_uniform_boxes_of_the_bodies_inertias() {
    let size = Vec3::new(1.2, 0.5, 0.3);
    let turn = Transform::from_xyz_rpy(Vec3::new(0.1, -0.2, 0.3), Vec3::new(0.4, -0.3, 1.1));
    let cuboid = Inertia::cuboid(8.0, Vec3::zeros(), size);
    let mut b = ModelBuilder::new();
    b.body("block", Inertia::in_frame(8.0, &turn, cuboid.inertia));
    b.body("carrier", Inertia::zero());
    b.joint(
        "slide",
        JointKind::Prismatic { axis: Vec3::x() },
        WORLD,
        "carrier",
        Transform::identity(),
    );
    b.joint(
        "hinge",
        JointKind::Revolute { axis: Vec3::z() },
        "carrier",
        "block",
        Transform::identity(),
    );
    let model = b.build().expect("valid");
    let body = model.body(model.body_id("block").unwrap()).inertia;
    let text = write_urdf(&model, &UrdfExport::default().with_inertia_boxes(true)).expect("writes");
    let robot = urdf_rs::read_from_string(&text).expect("valid URDF");
    let link = |name: &str| robot.links.iter().find(|l| l.name == name).expect("link");
    assert!(
        link("carrier").visual.is_empty(),
        "a massless body has no box"
    );
    let visual = &link("block").visual;
    assert_eq!(visual.len(), 1);
    let urdf_rs::Geometry::Box { size: edges } = &visual[0].geometry else {
        panic!("{:?}", visual[0].geometry)
    };
    let mut got = edges.0;
    got.sort_by(f64::total_cmp);
    let mut want = [size.x, size.y, size.z];
    want.sort_by(f64::total_cmp);
    close("edges", &got, &want, 1e-12);
    let o = &visual[0].origin;
    close("centre", &o.xyz.0, body.com.as_slice(), 1e-15);
    let axes = Transform::from_xyz_rpy(Vec3::zeros(), Vec3::from(o.rpy.0)).rotation;
    let drawn = Inertia::cuboid(8.0, Vec3::zeros(), Vec3::from(edges.0)).inertia;
    let drawn = axes * drawn * axes.transpose();
    close(
        "inertia of the drawn box",
        drawn.as_slice(),
        body.inertia.as_slice(),
        1e-12,
    );
    // Without the option, no visuals.
    let plain = write_urdf(&model, &UrdfExport::default()).expect("writes");
    assert!(!plain.contains("<visual"));
}
