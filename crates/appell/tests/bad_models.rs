//! Bad input gives a typed error — the exact enum variant with its payload — and never a
//! panic or a NaN: malformed or unsupported URDF, invalid inertias, broken topology, bad
//! axes and placements, bad constraint parameters, and wrong or non-finite inputs to the
//! dynamics functions.

#[path = "support/sleigh.rs"]
mod sleigh_support;
use sleigh_support::sleigh_tree;

use appell::constraint::UnknownReference;
use appell::dynamics::{
    aba_current, bias, crba, forward_dynamics, forward_dynamics_crba, gravity, inverse_dynamics,
    kinetic_energy, mass_matrix,
};
use appell::kinematics::{update_kinematics, update_positions, update_velocities};
use appell::reduced::{
    choose_partition, partition_needs_switch, pseudo_from_velocities, reduced_dynamics,
    set_partition, switch_partition, velocities_from_pseudo,
};
use appell::structural::update_structural;
use appell::urdf::{RootJoint, UrdfError, WorldLinkViolation, parse_urdf};
use appell::{
    Constraint, Direction, DrivenJoint, DynamicsError, ElementKind, Inertia, InertiaViolation,
    JointCoupling, JointKind, JointSpringDamper, Mat3, Model, ModelBuilder, ModelError,
    ParameterViolation, PlacementViolation, Plane, PointVelocity, RollingContact, TimeFunction,
    Transform, Vec3, WORLD, Workspace,
};

// ---------------------------------------------------------------- URDF helpers

const GOOD_INERTIAL: &str = r#"<inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="1"/>
  <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{GOOD_INERTIAL}</link>"#)
}

fn link_with_inertial(name: &str, mass: &str, ixx: &str, iyy: &str, izz: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/>
  <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial></link>"#
    )
}

/// A joint element; `extra` goes inside (axis, origin, mimic, ...).
fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
  {extra}<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

fn revolute(name: &str, parent: &str, child: &str) -> String {
    joint(
        name,
        "revolute",
        parent,
        child,
        r#"<origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>"#,
    )
}

fn robot(elements: &[String]) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"bad\">\n{}\n</robot>\n",
        elements.join("\n")
    )
}

fn urdf_err(text: &str) -> UrdfError {
    match parse_urdf(text, RootJoint::Fixed) {
        Ok(m) => panic!("expected an error, got a model with {} dof", m.nu()),
        Err(e) => e,
    }
}

fn model_err(text: &str) -> ModelError {
    match urdf_err(text) {
        UrdfError::Model(e) => e,
        other => panic!("expected UrdfError::Model, got {other:?}"),
    }
}

/// The base of every bad URDF below: base -> j1 -> l1.
fn good_parts() -> Vec<String> {
    vec![link("base"), link("l1"), revolute("j1", "base", "l1")]
}

#[test]
fn the_good_urdf_builds() {
    let m = parse_urdf(&robot(&good_parts()), RootJoint::Fixed).unwrap();
    assert_eq!(m.nu(), 1);
    assert_eq!(m.u_names(), ["j1"]);
}

// ---------------------------------------------------------------- URDF syntax and features

#[test]
fn malformed_xml() {
    for text in [
        "<robot name=\"x\"><link name=\"a\"></link><link name=\"b\"",
        "<robot name=\"x\"><link name=\"a\"></robot>",
        "not xml at all",
        "",
    ] {
        match urdf_err(text) {
            UrdfError::Parse { message } => assert!(!message.is_empty(), "{text:?}"),
            other => panic!("{text:?}: expected UrdfError::Parse, got {other:?}"),
        }
    }
}

#[test]
fn non_numeric_attribute_is_a_parse_error() {
    let mut parts = good_parts();
    parts[1] = link_with_inertial("l1", "heavy", "1", "1", "1");
    assert!(matches!(urdf_err(&robot(&parts)), UrdfError::Parse { .. }));
}

#[test]
fn mimic_joint_is_unsupported() {
    let mut parts = good_parts();
    parts.push(link("l2"));
    parts.push(joint(
        "j2",
        "revolute",
        "l1",
        "l2",
        r#"<axis xyz="1 0 0"/><mimic joint="j1" multiplier="1" offset="0"/>"#,
    ));
    match urdf_err(&robot(&parts)) {
        UrdfError::Unsupported { joint, feature } => {
            assert_eq!(joint, "j2");
            assert_eq!(feature, "mimic");
        }
        other => panic!("expected Unsupported, got {other:?}"),
    }
}

#[test]
fn planar_joint_is_unsupported() {
    let mut parts = good_parts();
    parts.push(link("l2"));
    parts.push(joint(
        "slide",
        "planar",
        "l1",
        "l2",
        r#"<axis xyz="0 0 1"/>"#,
    ));
    match urdf_err(&robot(&parts)) {
        UrdfError::Unsupported { joint, feature } => {
            assert_eq!(joint, "slide");
            assert_eq!(feature, "joint type planar");
        }
        other => panic!("expected Unsupported, got {other:?}"),
    }
}

// ---------------------------------------------------------------- URDF topology

#[test]
fn two_roots() {
    let mut parts = good_parts();
    parts.push(link("stray"));
    match urdf_err(&robot(&parts)) {
        UrdfError::MultipleRoots { first, second } => {
            assert_eq!((first.as_str(), second.as_str()), ("base", "stray"));
        }
        other => panic!("expected MultipleRoots, got {other:?}"),
    }
}

#[test]
fn joint_with_an_unknown_parent_link() {
    // The only link is the joint's child, so there is no root either: the unknown parent is
    // what is wrong, not a cycle.
    let parts = [link("a"), revolute("j1", "zz", "a")];
    match urdf_err(&robot(&parts)) {
        UrdfError::Model(ModelError::UnknownParent { name, parent, .. }) => {
            assert_eq!((name.as_str(), parent.as_str()), ("j1", "zz"));
        }
        other => panic!("expected UnknownParent, got {other:?}"),
    }
}

#[test]
fn cycle_without_root() {
    // base -> l1 -> base: every link is a child, so there is no root.
    let mut parts = good_parts();
    parts.push(revolute("back", "l1", "base"));
    assert!(matches!(urdf_err(&robot(&parts)), UrdfError::NoRoot));
}

#[test]
fn cycle_beside_the_root() {
    // base -> l1, and a loop l2 -> l3 -> l2 that never reaches the root.
    let mut parts = good_parts();
    parts.extend([
        link("l2"),
        link("l3"),
        revolute("j23", "l2", "l3"),
        revolute("j32", "l3", "l2"),
    ]);
    assert_eq!(
        model_err(&robot(&parts)),
        ModelError::Cycle {
            body: "l2".to_string()
        }
    );
}

#[test]
fn unknown_parent_link() {
    let mut parts = good_parts();
    parts.push(link("l2"));
    parts.push(revolute("j2", "nowhere", "l2"));
    assert_eq!(
        model_err(&robot(&parts)),
        ModelError::UnknownParent {
            kind: ElementKind::Joint,
            name: "j2".to_string(),
            parent: "nowhere".to_string()
        }
    );
}

#[test]
fn unknown_child_link() {
    let mut parts = good_parts();
    parts.push(revolute("j2", "l1", "ghost"));
    assert_eq!(
        model_err(&robot(&parts)),
        ModelError::UnknownChild {
            joint: "j2".to_string(),
            child: "ghost".to_string()
        }
    );
}

#[test]
fn unknown_child_link_leaves_another_root() {
    // The only joint points at a missing child, so l1 has no parent either: the missing child
    // is what is wrong, not the second root.
    let parts = [link("base"), link("l1"), revolute("j1", "base", "ghost")];
    assert_eq!(
        model_err(&robot(&parts)),
        ModelError::UnknownChild {
            joint: "j1".to_string(),
            child: "ghost".to_string()
        }
    );
    let text = urdf_err(&robot(&parts)).to_string();
    assert!(text.contains("'j1'") && text.contains("'ghost'"), "{text}");
}

/// A `world` link at the root: world -fix-> base -j1-> l1.
fn world_parts() -> Vec<String> {
    let mut parts = good_parts();
    parts.push(r#"<link name="world"/>"#.to_string());
    parts.push(joint("fix", "fixed", "world", "base", ""));
    parts
}

#[test]
fn world_link_that_is_a_child() {
    let mut parts = world_parts();
    parts.push(joint("up", "fixed", "l1", "world", ""));
    match urdf_err(&robot(&parts)) {
        UrdfError::WorldLink {
            reason: WorldLinkViolation::Child { joint },
        } => assert_eq!(joint, "up"),
        other => panic!("expected WorldLink Child, got {other:?}"),
    }
}

#[test]
fn world_link_with_a_mass() {
    let mut parts = world_parts();
    parts[3] = link_with_inertial("world", "2", "1", "1", "1");
    let e = urdf_err(&robot(&parts));
    match &e {
        UrdfError::WorldLink {
            reason: WorldLinkViolation::Mass { mass },
        } => assert_eq!(*mass, 2.0),
        other => panic!("expected WorldLink Mass, got {other:?}"),
    }
    assert_eq!(
        e.to_string(),
        "link 'world' stands for the world, but it has mass 2"
    );
}

#[test]
fn world_link_with_a_free_root() {
    match parse_urdf(&robot(&world_parts()), RootJoint::Free) {
        Err(UrdfError::WorldLink {
            reason: WorldLinkViolation::FreeRoot,
        }) => {}
        other => panic!("expected WorldLink FreeRoot, got {other:?}"),
    }
}

#[test]
fn world_link_beside_another_root() {
    let mut parts = world_parts();
    parts.push(link("stray"));
    match urdf_err(&robot(&parts)) {
        UrdfError::MultipleRoots { first, second } => {
            assert_eq!((first.as_str(), second.as_str()), ("world", "stray"));
        }
        other => panic!("expected MultipleRoots, got {other:?}"),
    }
}

#[test]
fn duplicate_link_name() {
    let mut parts = good_parts();
    parts.push(link("l1"));
    assert_eq!(
        model_err(&robot(&parts)),
        ModelError::DuplicateName {
            kind: ElementKind::Body,
            name: "l1".to_string()
        }
    );
}

#[test]
fn duplicate_joint_name() {
    let mut parts = good_parts();
    parts.push(link("l2"));
    parts.push(revolute("j1", "l1", "l2"));
    assert_eq!(
        model_err(&robot(&parts)),
        ModelError::DuplicateName {
            kind: ElementKind::Joint,
            name: "j1".to_string()
        }
    );
}

#[test]
fn link_with_two_parents() {
    let mut parts = good_parts();
    parts.push(link("l2"));
    parts.push(revolute("j2", "l1", "l2"));
    parts.push(revolute("j3", "base", "l2"));
    assert_eq!(
        model_err(&robot(&parts)),
        ModelError::MultipleParents {
            body: "l2".to_string(),
            first: "j2".to_string(),
            second: "j3".to_string()
        }
    );
}

// ---------------------------------------------------------------- URDF joint parameters

#[test]
fn zero_axis() {
    for kind in ["revolute", "continuous", "prismatic"] {
        let mut parts = good_parts();
        parts.push(link("l2"));
        parts.push(joint("j2", kind, "l1", "l2", r#"<axis xyz="0 0 0"/>"#));
        assert_eq!(
            model_err(&robot(&parts)),
            ModelError::InvalidAxis {
                joint: "j2".to_string()
            },
            "{kind}"
        );
    }
}

#[test]
fn non_finite_axis() {
    let mut parts = good_parts();
    parts.push(link("l2"));
    parts.push(joint(
        "j2",
        "revolute",
        "l1",
        "l2",
        r#"<axis xyz="NaN 0 1"/>"#,
    ));
    assert_eq!(
        model_err(&robot(&parts)),
        ModelError::InvalidAxis {
            joint: "j2".to_string()
        }
    );
}

#[test]
fn non_finite_origin() {
    for origin in [
        r#"<origin xyz="NaN 0 0" rpy="0 0 0"/>"#,
        r#"<origin xyz="0 inf 0" rpy="0 0 0"/>"#,
        r#"<origin xyz="0 0 0" rpy="0 -inf 0"/>"#,
    ] {
        let mut parts = good_parts();
        parts.push(link("l2"));
        parts.push(joint(
            "j2",
            "revolute",
            "l1",
            "l2",
            &format!(r#"{origin}<axis xyz="1 0 0"/>"#),
        ));
        assert_eq!(
            model_err(&robot(&parts)),
            ModelError::InvalidPlacement {
                kind: ElementKind::Joint,
                name: "j2".to_string(),
                reason: PlacementViolation::NonFinite
            },
            "{origin}"
        );
    }
}

// ---------------------------------------------------------------- inertias

fn urdf_inertia_err(mass: &str, ixx: &str, iyy: &str, izz: &str) -> ModelError {
    let mut parts = good_parts();
    parts[1] = link_with_inertial("l1", mass, ixx, iyy, izz);
    model_err(&robot(&parts))
}

fn invalid_inertia(body: &str, violation: InertiaViolation) -> ModelError {
    ModelError::InvalidInertia {
        body: body.to_string(),
        violation,
    }
}

#[test]
fn urdf_inertia_rules() {
    use InertiaViolation::*;
    let cases = [
        (("-1", "1", "1", "1"), NegativeMass),
        (("1", "-0.5", "1", "1"), NotPositiveSemidefinite),
        (("1", "1", "1", "3"), TriangleInequality),
        (("NaN", "1", "1", "1"), NonFinite),
        (("1", "NaN", "1", "1"), NonFinite),
        (("1", "1", "inf", "1"), NonFinite),
        (("0", "1", "1", "3"), TriangleInequality),
        (("0", "-1", "1", "1"), NotPositiveSemidefinite),
    ];
    for ((m, a, b, c), violation) in cases {
        assert_eq!(
            urdf_inertia_err(m, a, b, c),
            invalid_inertia("l1", violation),
            "mass {m}, moments {a} {b} {c}"
        );
    }
}

fn one_body(inertia: Inertia) -> Result<Model, ModelError> {
    let mut b = ModelBuilder::new();
    b.body("arm", inertia).joint(
        "hinge",
        JointKind::Revolute { axis: Vec3::z() },
        WORLD,
        "arm",
        Transform::identity(),
    );
    b.build()
}

#[test]
fn builder_inertia_rules() {
    use InertiaViolation::*;
    let com = Vec3::new(0.1, 0.0, 0.0);
    let mut asym = Mat3::identity();
    asym[(0, 1)] = 0.2;
    let mut nan_com = com;
    nan_com.y = f64::NAN;
    let cases = [
        (Inertia::diagonal(-2.0, com, 1.0, 1.0, 1.0), NegativeMass),
        (
            Inertia::diagonal(2.0, com, 1.0, -1e-3, 1.0),
            NotPositiveSemidefinite,
        ),
        (
            Inertia::diagonal(2.0, com, 0.1, 0.2, 0.5),
            TriangleInequality,
        ),
        (Inertia::new(2.0, com, asym), NotSymmetric),
        (Inertia::diagonal(2.0, nan_com, 1.0, 1.0, 1.0), NonFinite),
        (Inertia::diagonal(2.0, com, 1.0, f64::NAN, 1.0), NonFinite),
        (Inertia::diagonal(f64::NAN, com, 1.0, 1.0, 1.0), NonFinite),
        (
            Inertia::diagonal(0.0, com, 0.1, 0.2, 0.5),
            TriangleInequality,
        ),
    ];
    for (inertia, violation) in cases {
        assert_eq!(
            one_body(inertia).unwrap_err(),
            invalid_inertia("arm", violation),
            "{inertia:?}"
        );
    }
    // A non-PSD tensor with an off-diagonal structure (eigenvalues 2, 2, -0.5... of a
    // symmetric matrix with positive diagonal).
    let j = Mat3::new(1.0, 1.5, 0.0, 1.5, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert_eq!(
        one_body(Inertia::new(1.0, com, j)).unwrap_err(),
        invalid_inertia("arm", NotPositiveSemidefinite)
    );
    // Rules that hold with equality are accepted: a thin rod (0, I, I) and a point mass.
    assert!(one_body(Inertia::diagonal(1.0, com, 0.0, 0.5, 0.5)).is_ok());
    assert!(one_body(Inertia::point(1.0, com)).is_ok());
}

// ---------------------------------------------------------------- builder topology and frames

#[test]
fn builder_topology_errors() {
    let inertia = Inertia::diagonal(1.0, Vec3::zeros(), 0.1, 0.1, 0.1);
    let hinge = JointKind::Revolute { axis: Vec3::x() };
    let x = Transform::identity();

    let mut b = ModelBuilder::new();
    b.body("a", inertia).body("b", inertia);
    b.joint("ja", hinge, WORLD, "a", x);
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::Unattached {
            body: "b".to_string()
        }
    );

    let mut b = ModelBuilder::new();
    b.body("a", inertia).body("b", inertia);
    b.joint("ja", hinge, WORLD, "a", x);
    b.joint("jab", hinge, "a", "b", x);
    b.joint("jba", hinge, "b", "a", x);
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::MultipleParents {
            body: "a".to_string(),
            first: "ja".to_string(),
            second: "jba".to_string()
        }
    );

    let mut b = ModelBuilder::new();
    b.body("a", inertia).body("b", inertia).body("c", inertia);
    b.joint("ja", hinge, WORLD, "a", x);
    b.joint("jbc", hinge, "b", "c", x);
    b.joint("jcb", hinge, "c", "b", x);
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::Cycle {
            body: "b".to_string()
        }
    );

    let mut b = ModelBuilder::new();
    b.body(WORLD, inertia);
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::DuplicateName {
            kind: ElementKind::Body,
            name: WORLD.to_string()
        }
    );

    let mut b = ModelBuilder::new();
    b.body("", inertia);
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::EmptyName {
            kind: ElementKind::Body
        }
    );

    let mut b = ModelBuilder::new();
    b.body("a", inertia).joint("ja", hinge, WORLD, "a", x);
    b.frame("a", "a", x);
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::DuplicateName {
            kind: ElementKind::Frame,
            name: "a".to_string()
        }
    );

    let mut b = ModelBuilder::new();
    b.body("a", inertia).joint("ja", hinge, WORLD, "a", x);
    b.frame("tip", "nothing", x);
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::UnknownParent {
            kind: ElementKind::Frame,
            name: "tip".to_string(),
            parent: "nothing".to_string()
        }
    );

    let mut b = ModelBuilder::new();
    b.body("a", inertia).joint("ja", hinge, WORLD, "a", x);
    b.gravity(Vec3::new(0.0, f64::INFINITY, 0.0));
    assert_eq!(b.build().unwrap_err(), ModelError::InvalidGravity);

    let mut b = ModelBuilder::new();
    let mut skewed = Transform::identity();
    skewed.rotation[(0, 1)] = 0.1;
    b.body("a", inertia).joint("ja", hinge, WORLD, "a", skewed);
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::InvalidPlacement {
            kind: ElementKind::Joint,
            name: "ja".to_string(),
            reason: PlacementViolation::NotARotation
        }
    );

    let mut b = ModelBuilder::new();
    let mut mirror = Transform::identity();
    mirror.rotation[(2, 2)] = -1.0;
    b.body("a", inertia).joint("ja", hinge, WORLD, "a", x);
    b.frame("mirror", "a", mirror);
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::InvalidPlacement {
            kind: ElementKind::Frame,
            name: "mirror".to_string(),
            reason: PlacementViolation::NotARotation
        }
    );

    let mut b = ModelBuilder::new();
    b.body("a", inertia).joint(
        "ja",
        JointKind::Prismatic {
            axis: Vec3::new(0.0, f64::NAN, 0.0),
        },
        WORLD,
        "a",
        x,
    );
    assert_eq!(
        b.build().unwrap_err(),
        ModelError::InvalidAxis {
            joint: "ja".to_string()
        }
    );
}

// ---------------------------------------------------------------- dynamics inputs

/// A floating base (free joint) carrying a revolute arm and a ball-jointed pendulum.
fn floating_model() -> Model {
    let i = Inertia::diagonal(2.0, Vec3::new(0.1, 0.0, -0.2), 0.1, 0.2, 0.25);
    let mut b = ModelBuilder::new();
    b.body("base", i).body("arm", i).body("bob", i);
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
            axis: Vec3::new(0.0, 1.0, 1.0),
        },
        "base",
        "arm",
        Transform::from_translation(Vec3::new(0.3, 0.0, 0.0)),
    );
    b.joint(
        "ball",
        JointKind::Spherical,
        "base",
        "bob",
        Transform::from_translation(Vec3::new(0.0, 0.0, -0.4)),
    );
    b.build().unwrap()
}

fn dim(what: &'static str, expected: usize, got: usize) -> DynamicsError {
    DynamicsError::Dimension {
        what,
        expected,
        got,
    }
}

#[test]
fn wrong_lengths() {
    let m = floating_model();
    let mut ws = Workspace::new(&m);
    let (nq, nu) = (m.nq(), m.nu());
    assert_eq!((nq, nu), (10, 10));
    let q = vec![0.1; nq];
    let u = vec![0.2; nu];
    let short = vec![0.0; nu - 1];
    let long = vec![0.0; nu + 3];

    assert_eq!(e(mass_matrix(&m, &mut ws, &short)), dim("q", nq, nq - 1));
    assert_eq!(e(gravity(&m, &mut ws, &long)), dim("q", nq, nq + 3));
    assert_eq!(e(bias(&m, &mut ws, &q, &short)), dim("u", nu, nu - 1));
    assert_eq!(e(bias(&m, &mut ws, &[], &u)), dim("q", nq, 0));
    assert_eq!(
        e(forward_dynamics(&m, &mut ws, &q, &u, &long)),
        dim("tau", nu, nu + 3)
    );
    assert_eq!(
        e(forward_dynamics(&m, &mut ws, &q, &long, &u)),
        dim("u", nu, nu + 3)
    );
    assert_eq!(
        e(forward_dynamics_crba(&m, &mut ws, &short, &u, &u)),
        dim("q", nq, nq - 1)
    );
    assert_eq!(
        e(forward_dynamics_crba(&m, &mut ws, &q, &u, &short)),
        dim("tau", nu, nu - 1)
    );
    assert_eq!(
        e(inverse_dynamics(&m, &mut ws, &q, &u, &short)),
        dim("udot", nu, nu - 1)
    );
    assert_eq!(
        e(inverse_dynamics(&m, &mut ws, &q, &long, &u)),
        dim("u", nu, nu + 3)
    );
    let mut qd = vec![0.0; nq];
    assert_eq!(
        m.q_dot(&q, &short, &mut qd).unwrap_err(),
        dim("u", nu, nu - 1)
    );
    assert_eq!(
        m.q_dot(&long, &u, &mut qd).unwrap_err(),
        dim("q", nq, nu + 3)
    );
    let mut qd_short = vec![0.0; nq - 1];
    assert_eq!(
        m.q_dot(&q, &u, &mut qd_short).unwrap_err(),
        dim("qdot", nq, nq - 1)
    );
}

/// The error of a dynamics call that must fail.
fn e<T: std::fmt::Debug>(r: Result<T, DynamicsError>) -> DynamicsError {
    r.expect_err("the call must fail")
}

/// Asserts a `NonFinite` error for `what[index]` holding `bad`.
fn assert_non_finite(err: DynamicsError, what: &str, index: usize, bad: f64) {
    match err {
        DynamicsError::NonFinite {
            what: w,
            index: i,
            value,
        } => {
            assert_eq!((w, i), (what, index));
            if bad.is_nan() {
                assert!(value.is_nan(), "value {value}");
            } else {
                assert_eq!(value, bad);
            }
        }
        other => panic!("expected NonFinite for {what}[{index}], got {other:?}"),
    }
}

#[test]
fn non_finite_inputs() {
    let m = floating_model();
    let mut ws = Workspace::new(&m);
    let good = vec![0.1; m.nu()];
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut x = good.clone();
        x[7] = bad;
        assert_non_finite(e(mass_matrix(&m, &mut ws, &x)), "q", 7, bad);
        assert_non_finite(e(gravity(&m, &mut ws, &x)), "q", 7, bad);
        assert_non_finite(e(bias(&m, &mut ws, &x, &good)), "q", 7, bad);
        assert_non_finite(e(bias(&m, &mut ws, &good, &x)), "u", 7, bad);
        assert_non_finite(
            e(forward_dynamics(&m, &mut ws, &good, &good, &x)),
            "tau",
            7,
            bad,
        );
        assert_non_finite(
            e(forward_dynamics(&m, &mut ws, &good, &x, &good)),
            "u",
            7,
            bad,
        );
        assert_non_finite(
            e(forward_dynamics_crba(&m, &mut ws, &x, &good, &good)),
            "q",
            7,
            bad,
        );
        assert_non_finite(
            e(forward_dynamics_crba(&m, &mut ws, &good, &good, &x)),
            "tau",
            7,
            bad,
        );
        assert_non_finite(
            e(inverse_dynamics(&m, &mut ws, &good, &good, &x)),
            "udot",
            7,
            bad,
        );
        let mut qd = vec![0.0; m.nq()];
        assert_non_finite(m.q_dot(&x, &good, &mut qd).unwrap_err(), "q", 7, bad);
        assert_non_finite(m.q_dot(&good, &x, &mut qd).unwrap_err(), "u", 7, bad);
    }
    // The workspace is still usable after the errors.
    let udot = forward_dynamics(&m, &mut ws, &good, &good, &good).unwrap();
    assert!(udot.iter().all(|v| v.is_finite()));
}

#[test]
fn cardan_singularity_of_a_free_joint() {
    let m = floating_model();
    let u = vec![0.3; m.nu()];
    let mut qd = vec![0.0; m.nq()];
    let half_pi = std::f64::consts::FRAC_PI_2;
    // q = [X, Y, Z, α, β, γ] of the free joint, then the shoulder, then the ball.
    for pitch in [half_pi, -half_pi, half_pi - 1e-10, 3.0 * half_pi] {
        let mut q = vec![0.1; m.nq()];
        q[4] = pitch;
        match m.q_dot(&q, &u, &mut qd).unwrap_err() {
            DynamicsError::CardanSingularity { joint, pitch: p } => {
                assert_eq!(joint, "float");
                assert_eq!(p, pitch);
            }
            other => panic!("expected CardanSingularity, got {other:?}"),
        }
    }
    // The ball joint's pitch is q[8].
    let mut q = vec![0.1; m.nq()];
    q[8] = -half_pi;
    assert_eq!(
        m.q_dot(&q, &u, &mut qd).unwrap_err(),
        DynamicsError::CardanSingularity {
            joint: "ball".to_string(),
            pitch: -half_pi
        }
    );
    // Close to, but not at, the singularity the rates are large but finite.
    let mut q = vec![0.1; m.nq()];
    q[4] = half_pi - 1e-6;
    m.q_dot(&q, &u, &mut qd).unwrap();
    assert!(qd.iter().all(|v| v.is_finite()));
    assert!(qd[5].abs() > 1e4, "yaw rate {}", qd[5]);
}

#[test]
fn massless_leaf_is_singular() {
    let mut b = ModelBuilder::new();
    b.body("a", Inertia::diagonal(1.0, Vec3::x(), 0.1, 0.1, 0.1))
        .body("ghost", Inertia::zero());
    b.joint(
        "ja",
        JointKind::Revolute { axis: Vec3::z() },
        WORLD,
        "a",
        Transform::identity(),
    );
    b.joint(
        "jg",
        JointKind::Revolute { axis: Vec3::x() },
        "a",
        "ghost",
        Transform::from_translation(Vec3::x()),
    );
    let m = b.build().unwrap();
    let mut ws = Workspace::new(&m);
    let z = [0.0, 0.0];
    assert_eq!(
        forward_dynamics(&m, &mut ws, &z, &z, &z).unwrap_err(),
        DynamicsError::SingularInertia {
            joint: "jg".to_string()
        }
    );
    assert_eq!(
        forward_dynamics_crba(&m, &mut ws, &z, &z, &z).unwrap_err(),
        DynamicsError::MassMatrixNotPositiveDefinite
    );
}

// ---------------------------------------------------------------- constraint parameters

/// The x/y/θ Chaplygin sleigh of the crate docs, without its knife edge, and a disc on a
/// free joint for rolling contacts.
fn sleigh_builder() -> ModelBuilder {
    let mut b = sleigh_tree();
    b.body("disc", Inertia::diagonal(1.0, Vec3::zeros(), 0.1, 0.2, 0.1));
    b.joint(
        "float",
        JointKind::Free,
        WORLD,
        "disc",
        Transform::from_translation(Vec3::new(0.0, 0.0, 0.3)),
    );
    b
}

fn constraint_err(c: impl Constraint + 'static) -> ModelError {
    let mut b = sleigh_builder();
    b.constraint(c);
    match b.build() {
        Ok(m) => panic!("expected an error, got a model with nv = {}", m.nv()),
        Err(e) => e,
    }
}

fn invalid(constraint: &str, parameter: &str, violation: ParameterViolation) -> ModelError {
    ModelError::InvalidConstraint {
        constraint: constraint.to_string(),
        parameter: parameter.to_string(),
        violation,
    }
}

/// A prescribed point velocity is a speed along the unit direction, whatever the length of
/// the vector given; unit vectors are kept bit for bit.
#[test]
fn point_velocity_direction_is_normalised() {
    for (n, name) in [(Vec3::y() * 2.0, "long"), (Vec3::y() * 1e-3, "short")] {
        let mut b = sleigh_builder();
        b.constraint(
            PointVelocity::knife_edge(name, "sleigh", Vec3::zeros(), n)
                .with_value(TimeFunction::constant(1.0)),
        );
        b.constraint(
            PointVelocity::new(
                format!("{name}_world"),
                "sleigh",
                Vec3::zeros(),
                Direction::World(Vec3::x() * 3.0),
            )
            .with_value(TimeFunction::constant(0.5)),
        );
        let m = b.build().unwrap();
        let mut ws = Workspace::new(&m);
        let q = vec![0.0; m.nq()];
        choose_partition(&m, &mut ws, 0.0, &q).unwrap();
        let v = vec![0.0; m.nv()];
        velocities_from_pseudo(&m, &mut ws, 0.0, &q, &v).unwrap();
        let u = ws.u_full();
        assert!((u[1] - 1.0).abs() < 1e-14, "{name}: ẏ = {}", u[1]);
        assert!((u[0] - 0.5).abs() < 1e-14, "{name}: ẋ = {}", u[0]);
    }
    let unit = Vec3::new(0.0, 1.0, 0.0);
    let c = PointVelocity::knife_edge("k", "sleigh", Vec3::zeros(), unit);
    assert!(format!("{c:?}").contains(&format!("{:?}", Direction::Body(unit))));
}

#[test]
fn point_velocity_parameters_are_checked_at_build_time() {
    let nan = Vec3::new(f64::NAN, 0.0, 0.0);
    assert_eq!(
        constraint_err(PointVelocity::knife_edge("k", "sleigh", nan, Vec3::y())),
        invalid("k", "point", ParameterViolation::NonFinite)
    );
    for (dir, violation) in [
        (
            Direction::Body(Vec3::zeros()),
            ParameterViolation::ZeroVector,
        ),
        (
            Direction::World(Vec3::x() * 1e-13),
            ParameterViolation::ZeroVector,
        ),
        (
            Direction::Horizontal(Vec3::zeros()),
            ParameterViolation::ZeroVector,
        ),
        (Direction::World(nan), ParameterViolation::NonFinite),
        (
            Direction::Body(Vec3::new(1e200, 1e200, 0.0)),
            ParameterViolation::NonFinite,
        ),
    ] {
        let e = constraint_err(PointVelocity::new(
            "k",
            "sleigh",
            Vec3::zeros(),
            dir.clone(),
        ));
        assert_eq!(e, invalid("k", "direction", violation), "{dir:?}");
    }
    assert_eq!(
        invalid("k", "direction", ParameterViolation::ZeroVector).to_string(),
        "constraint 'k': direction is a zero vector"
    );
}

#[test]
fn rolling_contact_parameters_are_checked_at_build_time() {
    let roll = |centre, axis, radius, plane| {
        constraint_err(RollingContact::new(
            "roll", "disc", centre, axis, radius, plane,
        ))
    };
    let flat = Plane::horizontal(0.0);
    let (o, y) = (Vec3::zeros(), Vec3::y());
    let nan = Vec3::new(0.0, f64::NAN, 0.0);
    let e = roll(o, y, -0.3, flat);
    assert_eq!(
        e,
        invalid(
            "roll",
            "radius",
            ParameterViolation::NotPositive { value: -0.3 }
        )
    );
    assert_eq!(
        e.to_string(),
        "constraint 'roll': radius must be positive (got -0.3)"
    );
    assert_eq!(
        roll(o, y, 0.0, flat),
        invalid(
            "roll",
            "radius",
            ParameterViolation::NotPositive { value: 0.0 }
        )
    );
    for r in [f64::NAN, f64::INFINITY] {
        assert_eq!(
            roll(o, y, r, flat),
            invalid("roll", "radius", ParameterViolation::NonFinite)
        );
    }
    assert_eq!(
        roll(nan, y, 0.3, flat),
        invalid("roll", "centre", ParameterViolation::NonFinite)
    );
    assert_eq!(
        roll(o, Vec3::zeros(), 0.3, flat),
        invalid("roll", "axis", ParameterViolation::ZeroVector)
    );
    assert_eq!(
        roll(o, nan, 0.3, flat),
        invalid("roll", "axis", ParameterViolation::NonFinite)
    );
    let no_normal = Plane {
        point: o,
        normal: Vec3::zeros(),
    };
    assert_eq!(
        roll(o, y, 0.3, no_normal),
        invalid("roll", "plane normal", ParameterViolation::ZeroVector)
    );
    let bad_point = Plane {
        point: nan,
        normal: Vec3::z(),
    };
    assert_eq!(
        roll(o, y, 0.3, bad_point),
        invalid("roll", "plane point", ParameterViolation::NonFinite)
    );
    // A plane normal of any nonzero length is normalised.
    let mut b = sleigh_builder();
    let long = Plane {
        point: o,
        normal: Vec3::z() * 2.0,
    };
    b.constraint(RollingContact::new("roll", "disc", o, y, 0.3, long));
    assert!(b.build().is_ok());
}

#[test]
fn joint_coupling_coefficients_are_checked_at_build_time() {
    assert_eq!(
        constraint_err(JointCoupling::new(
            "gear",
            [("x", 1.0), ("theta", f64::NAN)]
        )),
        invalid(
            "gear",
            "coefficient of joint 'theta'",
            ParameterViolation::NonFinite
        )
    );
    assert_eq!(
        constraint_err(JointCoupling::new("gear", [("x", 0.0), ("theta", 0.0)])),
        invalid("gear", "coefficients", ParameterViolation::AllZero)
    );
    assert_eq!(
        constraint_err(JointCoupling::new("gear", Vec::<(String, f64)>::new())),
        invalid("gear", "coefficients", ParameterViolation::AllZero)
    );
}

/// A driven joint, a joint coupling and a joint spring on a joint that exists but is not a
/// one-degree-of-freedom joint say so; a joint that does not exist stays unknown.
#[test]
fn one_dof_elements_on_other_joints() {
    let not_one_dof = |owner: &str, joint: &str, kind: &'static str| ModelError::NotOneDofJoint {
        owner: owner.to_string(),
        joint: joint.to_string(),
        kind,
    };
    let with_mount = || {
        let mut b = sleigh_builder();
        b.body("blade", Inertia::point(0.1, Vec3::zeros()));
        b.joint(
            "mount",
            JointKind::Fixed,
            "sleigh",
            "blade",
            Transform::from_translation(Vec3::new(-0.3, 0.0, 0.0)),
        );
        b
    };
    let e = constraint_err(DrivenJoint::new("d", "float", TimeFunction::constant(0.0)));
    assert_eq!(e, not_one_dof("d", "float", "free"));
    assert_eq!(
        e.to_string(),
        "'d' needs a one-degree-of-freedom joint, but 'float' is a free joint"
    );
    let mut b = with_mount();
    b.constraint(JointCoupling::new("c", [("x", 1.0), ("mount", 1.0)]));
    assert_eq!(b.build().unwrap_err(), not_one_dof("c", "mount", "fixed"));
    let mut b = with_mount();
    b.force(JointSpringDamper::new("spring", "float", 1.0, 0.1, 0.0));
    assert_eq!(
        b.build().unwrap_err(),
        not_one_dof("spring", "float", "free")
    );
    // Spherical, and an unknown joint.
    let mut b = ModelBuilder::new();
    b.body("bob", Inertia::point(1.0, Vec3::new(0.0, 0.0, -1.0)));
    b.joint(
        "ball",
        JointKind::Spherical,
        WORLD,
        "bob",
        Transform::identity(),
    );
    b.force(JointSpringDamper::new("spring", "ball", 1.0, 0.1, 0.0));
    assert_eq!(
        b.build().unwrap_err(),
        not_one_dof("spring", "ball", "spherical")
    );
    assert_eq!(
        constraint_err(DrivenJoint::new("d", "ghost", TimeFunction::constant(0.0))),
        ModelError::UnknownReference {
            owner: "d".to_string(),
            missing: UnknownReference {
                kind: ElementKind::Joint,
                name: "ghost".to_string()
            }
        }
    );
}

/// `pseudo_from_velocities` cannot return an error (its callers are set-up code that has the
/// lengths right), but a wrong length panics naming the vectors, not with an index.
#[test]
#[should_panic(
    expected = "pseudo_from_velocities: u has length 1 (expected nu = 9), v has length 2"
)]
fn pseudo_from_velocities_names_wrong_lengths() {
    let mut b = sleigh_builder();
    b.constraint(PointVelocity::knife_edge(
        "k",
        "sleigh",
        Vec3::zeros(),
        Vec3::y(),
    ));
    let m = b.build().unwrap();
    let mut ws = Workspace::new(&m);
    choose_partition(&m, &mut ws, 0.0, &vec![0.0; m.nq()]).unwrap();
    let mut v = [0.0; 2];
    pseudo_from_velocities(&ws, &[0.0], &mut v);
}

/// What depends on the configuration is found when the rows are formed: a disc lying flat on
/// its plane, or a no-side-slip axis turned vertical, has no contact or lateral direction.
/// The error names the constraint (no NaN escapes).
#[test]
fn configuration_dependent_degeneracy_names_the_constraint() {
    let mut b = sleigh_builder();
    b.constraint(RollingContact::new(
        "flat",
        "disc",
        Vec3::zeros(),
        Vec3::z(),
        0.3,
        Plane::horizontal(0.0),
    ));
    let m = b.build().unwrap();
    let mut ws = Workspace::new(&m);
    match choose_partition(&m, &mut ws, 0.0, &vec![0.0; m.nq()]) {
        Err(DynamicsError::RedundantConstraints { constraints }) => {
            assert_eq!(constraints, ["flat"])
        }
        other => panic!("expected RedundantConstraints, got {other:?}"),
    }
    let mut b = sleigh_builder();
    b.constraint(PointVelocity::no_side_slip(
        "up",
        "sleigh",
        Vec3::zeros(),
        Vec3::z(),
    ));
    let m = b.build().unwrap();
    let mut ws = Workspace::new(&m);
    match choose_partition(&m, &mut ws, 0.0, &vec![0.0; m.nq()]) {
        Err(DynamicsError::RedundantConstraints { constraints }) => {
            assert_eq!(constraints, ["up"])
        }
        other => panic!("expected RedundantConstraints, got {other:?}"),
    }
}

// ---------------------------------------------------------------- a workspace of other sizes

/// A chain of `n` hinges about y, point masses 1 m below each hinge.
fn hinge_chain(n: usize) -> Model {
    let mut b = ModelBuilder::new();
    let mut parent = WORLD.to_string();
    for k in 0..n {
        let name = format!("link{k}");
        b.body(&name, Inertia::point(1.0, Vec3::new(0.0, 0.0, -1.0)));
        let place = if k == 0 {
            Transform::identity()
        } else {
            Transform::from_translation(Vec3::new(0.0, 0.0, -1.0))
        };
        b.joint(
            &name,
            JointKind::Revolute { axis: Vec3::y() },
            &parent,
            &name,
            place,
        );
        parent = name;
    }
    b.build().unwrap()
}

/// A constraint of [`sleigh`].
#[derive(Clone, Copy)]
enum Row {
    /// A knife edge at x = the value (a row with state-dependent coefficients).
    Knife(f64),
    /// The heading driven at 0.5 rad/s (a row with constant coefficients).
    Turn,
}

/// The Chaplygin-sleigh tree of the crate docs (carriers x, y, heading θ) with the given
/// constraints, in order.
fn sleigh(rows: &[Row]) -> Model {
    let mut b = sleigh_tree();
    for row in rows {
        match *row {
            Row::Knife(at) => b.constraint(PointVelocity::knife_edge(
                "knife",
                "sleigh",
                Vec3::new(at, 0.0, 0.0),
                Vec3::y(),
            )),
            Row::Turn => b.constraint(DrivenJoint::new(
                "turn",
                "theta",
                TimeFunction::new(|t| [0.5 * t, 0.5, 0.0]),
            )),
        };
    }
    b.build().unwrap()
}

fn mismatch(what: &'static str, expected: usize, found: usize) -> DynamicsError {
    DynamicsError::WorkspaceMismatch {
        what,
        expected,
        found,
    }
}

/// Every entry point that takes a model and a workspace refuses a workspace made for other
/// sizes, in both directions (before: a panic for a smaller workspace, results of the
/// workspace's size for a larger one: `forward_dynamics` of a pendulum with a double
/// pendulum's workspace gave two accelerations).
#[test]
fn a_workspace_of_other_sizes_is_refused() {
    let (one, two) = (hinge_chain(1), hinge_chain(2));
    for (model, other, n, n_other) in [(&two, &one, 2, 1), (&one, &two, 1, 2)] {
        let mut ws = Workspace::new(other);
        let x = vec![0.1; n];
        let want = mismatch("bodies", n, n_other);
        assert_eq!(e(forward_dynamics(model, &mut ws, &x, &x, &x)), want);
        assert_eq!(e(forward_dynamics_crba(model, &mut ws, &x, &x, &x)), want);
        assert_eq!(e(inverse_dynamics(model, &mut ws, &x, &x, &x)), want);
        assert_eq!(e(bias(model, &mut ws, &x, &x)), want);
        assert_eq!(e(gravity(model, &mut ws, &x)), want);
        assert_eq!(e(mass_matrix(model, &mut ws, &x)), want);
        assert_eq!(e(update_positions(model, &mut ws, &x)), want);
        assert_eq!(e(update_kinematics(model, &mut ws, &x, &x)), want);
        assert_eq!(e(update_velocities(model, &mut ws, &x)), want);
        assert_eq!(e(aba_current(model, &mut ws, &x)), want);
        assert_eq!(e(reduced_dynamics(model, &mut ws, 0.0, &x, &x, None)), want);
        assert_eq!(e(velocities_from_pseudo(model, &mut ws, 0.0, &x, &x)), want);
        assert_eq!(e(choose_partition(model, &mut ws, 0.0, &x)), want);
        assert_eq!(e(partition_needs_switch(model, &mut ws)), want);
        let mut v = x.clone();
        assert_eq!(e(switch_partition(model, &mut ws, 0.0, &x, &mut v)), want);
        assert_eq!(ws.check_sizes(model), Err(want.clone()));
        assert_eq!(ws.check_sizes(other), Ok(()));
        // The workspace still serves its own model.
        let y = vec![0.1; n_other];
        assert_eq!(
            forward_dynamics(other, &mut ws, &y, &y, &y).unwrap().len(),
            n_other
        );
    }
    assert_eq!(
        mismatch("bodies", 2, 1).to_string(),
        "workspace does not fit the model: bodies 1 in the workspace, 2 in the model"
    );

    // Same bodies, other coordinates: a ball joint's three against a hinge's one.
    let mut b = ModelBuilder::new();
    b.body("link0", Inertia::point(1.0, Vec3::new(0.0, 0.0, -1.0)));
    b.joint(
        "link0",
        JointKind::Spherical,
        WORLD,
        "link0",
        Transform::identity(),
    );
    let ball = b.build().unwrap();
    let mut ws = Workspace::new(&one);
    assert_eq!(
        e(forward_dynamics(
            &ball, &mut ws, &[0.0; 3], &[0.0; 3], &[0.0; 3]
        )),
        mismatch("coordinates", 3, 1)
    );
}

/// The reduced equations need the same constraint rows as well (before: a panic in nalgebra
/// for a workspace without the knife edge, and a constant-coefficient row taken for the
/// knife edge's when the two swap places); the tree's functions need only the tree.
#[test]
fn a_workspace_of_other_constraint_rows_is_refused() {
    let free = sleigh(&[]);
    let knifed = sleigh(&[Row::Knife(-0.3)]);
    let driven = sleigh(&[Row::Turn]);
    let both = sleigh(&[Row::Knife(-0.3), Row::Turn]);
    let swapped = sleigh(&[Row::Turn, Row::Knife(-0.3)]);
    let q = [0.1, 0.2, 0.3];
    let cases = [
        (&knifed, &free, mismatch("constraint rows", 1, 0)),
        (&free, &knifed, mismatch("constraint rows", 0, 1)),
        (
            &driven,
            &knifed,
            mismatch("constant-coefficient constraint rows", 1, 0),
        ),
        (
            &swapped,
            &both,
            mismatch("constant-coefficient constraint row", 0, 1),
        ),
    ];
    for (model, other, want) in cases {
        let mut ws = Workspace::new(other);
        let v = vec![0.5; model.nv()];
        assert_eq!(
            e(reduced_dynamics(model, &mut ws, 0.0, &q, &v, None)),
            want,
            "{want}"
        );
        assert_eq!(e(velocities_from_pseudo(model, &mut ws, 0.0, &q, &v)), want);
        assert_eq!(e(choose_partition(model, &mut ws, 0.0, &q)), want);
        assert_eq!(e(set_partition(model, &mut ws, 0.0, &q, &["x"])), want);
        assert_eq!(e(partition_needs_switch(model, &mut ws)), want);
        // The tree is the same: its functions accept the workspace.
        let u = [0.5; 3];
        let mut fresh = Workspace::new(model);
        assert_eq!(
            forward_dynamics(model, &mut ws, &q, &u, &u).unwrap(),
            forward_dynamics(model, &mut fresh, &q, &u, &u).unwrap()
        );
    }
    // Models of the same sizes share a workspace: two knife edges at other places, and a
    // driven heading with the knife edge in the same row order.
    let elsewhere = sleigh(&[Row::Knife(0.4)]);
    let both_elsewhere = sleigh(&[Row::Knife(0.4), Row::Turn]);
    for (a, b) in [(&knifed, &elsewhere), (&both, &both_elsewhere)] {
        let mut shared = Workspace::new(a);
        let v = vec![0.5; a.nv()];
        for m in [a, b, a] {
            let mut fresh = Workspace::new(m);
            let want = reduced_dynamics(m, &mut fresh, 0.2, &q, &v, None)
                .unwrap()
                .clone();
            let got = reduced_dynamics(m, &mut shared, 0.2, &q, &v, None).unwrap();
            assert_eq!(*got, want);
        }
    }
}

/// The functions that return their result directly panic with the mismatch (before:
/// `crba` of a pendulum with a double pendulum's workspace returned a 2 × 2 matrix).
#[test]
#[should_panic(
    expected = "workspace does not fit the model: bodies 2 in the workspace, 1 in the model"
)]
fn crba_panics_for_a_workspace_of_other_sizes() {
    let (one, two) = (hinge_chain(1), hinge_chain(2));
    let mut ws = Workspace::new(&two);
    update_positions(&two, &mut ws, &[0.1, 0.2]).unwrap();
    let _ = crba(&one, &mut ws);
}

#[test]
#[should_panic(
    expected = "workspace does not fit the model: bodies 1 in the workspace, 2 in the model"
)]
fn update_structural_panics_for_a_workspace_of_other_sizes() {
    let (one, two) = (hinge_chain(1), hinge_chain(2));
    let mut ws = Workspace::new(&one);
    update_kinematics(&one, &mut ws, &[0.1], &[0.2]).unwrap();
    update_structural(&two, &mut ws);
}

#[test]
#[should_panic(
    expected = "workspace does not fit the model: bodies 2 in the workspace, 1 in the model"
)]
fn kinetic_energy_panics_for_a_workspace_of_other_sizes() {
    let (one, two) = (hinge_chain(1), hinge_chain(2));
    let mut ws = Workspace::new(&two);
    update_kinematics(&two, &mut ws, &[0.1, 0.2], &[0.3, 0.4]).unwrap();
    let _ = kinetic_energy(&one, &ws);
}

// ---------------------------------------------------------------- non-finite results

/// Asserts a `NonFiniteResult` for `what`.
fn assert_overflow(err: DynamicsError, what: &str) {
    match err {
        DynamicsError::NonFiniteResult { what: w, value, .. } => {
            assert_eq!(w, what);
            assert!(!value.is_finite(), "{value}");
        }
        other => panic!("expected NonFiniteResult for {what}, got {other:?}"),
    }
}

/// A NaN external force is an error, not `Ok(NaN)` (before: ABA, CRBA and RNEA returned
/// NaN accelerations and forces).
#[test]
fn a_non_finite_external_force_is_an_error() {
    let m = hinge_chain(2);
    let mut ws = Workspace::new(&m);
    let z = [0.0; 2];
    let lower = m.body_id("link1").unwrap();
    for bad in [f64::NAN, f64::INFINITY] {
        update_kinematics(&m, &mut ws, &z, &z).unwrap();
        ws.apply_force(lower, &Vec3::zeros(), &Vec3::new(bad, 0.0, 0.0));
        let want = |err: DynamicsError| match err {
            DynamicsError::NonFiniteExternalForce { body, value } => {
                assert_eq!(body, "link1");
                assert!(!value.is_finite());
            }
            other => panic!("expected NonFiniteExternalForce, got {other:?}"),
        };
        want(e(forward_dynamics(&m, &mut ws, &z, &z, &z)));
        want(e(aba_current(&m, &mut ws, &z)));
        want(e(forward_dynamics_crba(&m, &mut ws, &z, &z, &z)));
        want(e(inverse_dynamics(&m, &mut ws, &z, &z, &z)));
        want(e(bias(&m, &mut ws, &z, &z)));
        // Gravity forces do not include external forces.
        assert!(
            gravity(&m, &mut ws, &z)
                .unwrap()
                .iter()
                .all(|x| x.is_finite())
        );
        ws.clear_external_forces();
    }
    assert_eq!(
        DynamicsError::NonFiniteExternalForce {
            body: "link1".into(),
            value: f64::NAN
        }
        .to_string(),
        "external force on body 'link1' is not finite (NaN)"
    );
    // Cleared, everything is finite again.
    assert!(
        forward_dynamics(&m, &mut ws, &z, &z, &z)
            .unwrap()
            .iter()
            .all(|x| x.is_finite())
    );
}

/// Finite inputs so large that the computation overflows give `NonFiniteResult` in every
/// path (before: `Ok` with NaN or infinite entries).
#[test]
fn overflowing_inputs_are_an_error() {
    let m = hinge_chain(2);
    let mut ws = Workspace::new(&m);
    let (z, fast) = ([0.0; 2], [1e200; 2]);
    assert_overflow(e(forward_dynamics(&m, &mut ws, &z, &fast, &z)), "udot");
    assert_overflow(e(forward_dynamics_crba(&m, &mut ws, &z, &fast, &z)), "udot");
    assert_overflow(e(inverse_dynamics(&m, &mut ws, &z, &fast, &z)), "tau");
    assert_overflow(e(bias(&m, &mut ws, &z, &fast)), "h");
    assert_overflow(
        e(reduced_dynamics(&m, &mut ws, 0.0, &z, &fast, None)),
        "vdot",
    );
    let huge = [1.7e308, -1.7e308];
    assert_overflow(
        e(forward_dynamics(&m, &mut ws, &[0.1, 0.2], &z, &huge)),
        "udot",
    );
    assert_overflow(
        e(inverse_dynamics(&m, &mut ws, &[0.1, 0.2], &z, &huge)),
        "tau",
    );
    // With constraints: the sleigh at speeds of 1e200.
    let s = sleigh(&[Row::Knife(-0.3)]);
    let mut wss = Workspace::new(&s);
    assert_overflow(
        e(reduced_dynamics(
            &s,
            &mut wss,
            0.0,
            &[0.0; 3],
            &[1e200; 2],
            None,
        )),
        "vdot",
    );

    // A slider 1e200 m from the hinge: its inertia about the reference point overflows.
    let mut b = ModelBuilder::new();
    b.body("arm", Inertia::point(1.0, Vec3::new(0.0, 0.0, -1.0)));
    b.body(
        "slider",
        Inertia::diagonal(1.0, Vec3::zeros(), 0.1, 0.1, 0.1),
    );
    b.joint(
        "hinge",
        JointKind::Revolute { axis: Vec3::y() },
        WORLD,
        "arm",
        Transform::identity(),
    );
    b.joint(
        "slide",
        JointKind::Prismatic { axis: Vec3::x() },
        "arm",
        "slider",
        Transform::identity(),
    );
    let far = b.build().unwrap();
    let mut wf = Workspace::new(&far);
    let q = [0.1, 1e200];
    assert_overflow(e(mass_matrix(&far, &mut wf, &q)), "M");
    assert_overflow(e(forward_dynamics_crba(&far, &mut wf, &q, &z, &z)), "M");
    assert_overflow(e(reduced_dynamics(&far, &mut wf, 0.0, &q, &z, None)), "M");
    assert_overflow(
        e(forward_dynamics(&far, &mut wf, &q, &z, &z)),
        "articulated inertia",
    );
    assert!(
        DynamicsError::NonFiniteResult {
            what: "udot",
            index: 1,
            value: f64::NAN
        }
        .to_string()
        .starts_with("udot[1] is not finite (NaN)")
    );
    // The workspaces are still usable.
    assert!(forward_dynamics(&m, &mut ws, &z, &z, &z).is_ok());
    assert!(forward_dynamics(&far, &mut wf, &[0.1, 2.0], &z, &z).is_ok());
}
