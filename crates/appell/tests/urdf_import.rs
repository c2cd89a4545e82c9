//! URDF import of what real files contain: a `world` link at the root (the ROS convention),
//! a joint named like the importer's root joint, and links of zero mass with a rotational
//! inertia. Each is checked against a model built by hand or a computation by hand.

use appell::dynamics::{forward_dynamics, forward_dynamics_crba, inverse_dynamics, mass_matrix};
use appell::urdf::{ROOT_JOINT, RootJoint, parse_urdf};
use appell::{
    DynamicsError, Inertia, JointKind, Mat3, Model, ModelBuilder, Transform, Vec3, WORLD, Workspace,
};

const INERTIAL: &str = r#"<inertial><origin xyz="0.1 0.05 -0.2" rpy="0 0 0"/><mass value="1.5"/>
  <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial>"#;

/// The mass properties of [`INERTIAL`].
fn inertia() -> Inertia {
    Inertia::diagonal(1.5, Vec3::new(0.1, 0.05, -0.2), 0.1, 0.2, 0.25)
}

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{INERTIAL}</link>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, origin: &str, axis: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
  <origin {origin}/><axis xyz="{axis}"/></joint>"#
    )
}

fn robot(elements: &[String]) -> String {
    format!("<robot name=\"r\">\n{}\n</robot>\n", elements.join("\n"))
}

/// base -j1-> l1 -j2-> l2, revolute about z and y.
fn arm() -> Vec<String> {
    vec![
        link("base"),
        link("l1"),
        link("l2"),
        joint("j1", "revolute", "base", "l1", r#"xyz="0 0 0.5""#, "0 0 1"),
        joint("j2", "continuous", "l1", "l2", r#"xyz="0.3 0 0""#, "0 1 0"),
    ]
}

/// The placement of `<origin>` in [`world_arm`]'s joint from `world`.
const MOUNT: &str = r#"xyz="0.2 -0.1 1.0" rpy="0.1 -0.2 0.3""#;

fn mount() -> Transform {
    Transform::from_xyz_rpy(Vec3::new(0.2, -0.1, 1.0), Vec3::new(0.1, -0.2, 0.3))
}

/// [`arm`] hung from a `world` link by a joint of `kind` at [`MOUNT`].
fn world_arm(kind: &str) -> String {
    let mut parts = arm();
    parts.push(r#"<link name="world"/>"#.to_string());
    parts.push(joint("mount", kind, "world", "base", MOUNT, "1 0 0"));
    robot(&parts)
}

/// [`arm`] by hand, `base` on a joint of `kind` to the world at [`mount`].
fn arm_by_hand(kind: JointKind, name: &str) -> Model {
    let mut b = ModelBuilder::new();
    b.body("base", inertia())
        .body("l1", inertia())
        .body("l2", inertia());
    b.joint(name, kind, WORLD, "base", mount());
    b.joint(
        "j1",
        JointKind::Revolute { axis: Vec3::z() },
        "base",
        "l1",
        Transform::from_translation(Vec3::new(0.0, 0.0, 0.5)),
    );
    b.joint(
        "j2",
        JointKind::Revolute { axis: Vec3::y() },
        "l1",
        "l2",
        Transform::from_translation(Vec3::new(0.3, 0.0, 0.0)),
    );
    b.build().unwrap()
}

/// Forward dynamics of both models at the same (arbitrary) state agree to 1e-12.
fn same_dynamics(a: &Model, b: &Model) {
    assert_eq!((a.nq(), a.nu()), (b.nq(), b.nu()));
    let q: Vec<f64> = (0..a.nq()).map(|i| 0.3 + 0.17 * i as f64).collect();
    let u: Vec<f64> = (0..a.nu()).map(|i| -0.4 + 0.23 * i as f64).collect();
    let tau: Vec<f64> = (0..a.nu()).map(|i| 0.5 - 0.31 * i as f64).collect();
    let (mut wa, mut wb) = (Workspace::new(a), Workspace::new(b));
    let fa = forward_dynamics(a, &mut wa, &q, &u, &tau).unwrap().clone();
    let fb = forward_dynamics(b, &mut wb, &q, &u, &tau).unwrap().clone();
    let err = (&fa - &fb).abs().max();
    assert!(err < 1e-12, "{fa} vs {fb}");
}

#[test]
fn world_link_with_a_fixed_joint_fixes_the_base_at_the_origin() {
    let m = parse_urdf(&world_arm("fixed"), RootJoint::Fixed).unwrap();
    assert_eq!(m.u_names(), ["j1", "j2"]);
    // No root joint of the importer's: the file's own fixed joint welds the base.
    assert_eq!(m.fixed_joints(), ["mount"]);
    assert!(m.body_id("world").is_none());
    let base = m.frame(m.frame_id("base").unwrap());
    assert_eq!(base.body, None);
    assert!((base.placement.translation - mount().translation).norm() < 1e-15);
    assert!((base.placement.rotation - mount().rotation).abs().max() < 1e-15);
    same_dynamics(&m, &arm_by_hand(JointKind::Fixed, "mount"));
}

#[test]
fn world_link_at_identity_is_the_plain_fixed_base() {
    let mut parts = arm();
    parts.push(r#"<link name="world"/>"#.to_string());
    parts.push(joint(
        "mount",
        "fixed",
        "world",
        "base",
        r#"xyz="0 0 0""#,
        "1 0 0",
    ));
    let with_world = parse_urdf(&robot(&parts), RootJoint::Fixed).unwrap();
    let plain = parse_urdf(&robot(&arm()), RootJoint::Fixed).unwrap();
    same_dynamics(&with_world, &plain);
    assert_eq!(plain.fixed_joints(), [ROOT_JOINT]);
}

#[test]
fn world_link_with_a_floating_joint_frees_the_base() {
    let m = parse_urdf(&world_arm("floating"), RootJoint::Fixed).unwrap();
    assert_eq!(m.nu(), 8);
    assert_eq!(m.bodies()[0].joint.name, "mount");
    assert!(m.fixed_joints().is_empty());
    same_dynamics(&m, &arm_by_hand(JointKind::Free, "mount"));
    // At the origin the same as the importer's own free root joint.
    let mut parts = arm();
    parts.push(r#"<link name="world"/>"#.to_string());
    parts.push(joint(
        "mount",
        "floating",
        "world",
        "base",
        r#"xyz="0 0 0""#,
        "1 0 0",
    ));
    let with_world = parse_urdf(&robot(&parts), RootJoint::Fixed).unwrap();
    let free = parse_urdf(&robot(&arm()), RootJoint::Free).unwrap();
    same_dynamics(&with_world, &free);
}

#[test]
fn world_link_with_a_revolute_joint_hinges_the_base_to_the_world() {
    let m = parse_urdf(&world_arm("revolute"), RootJoint::Fixed).unwrap();
    assert_eq!(m.u_names(), ["mount", "j1", "j2"]);
    same_dynamics(
        &m,
        &arm_by_hand(JointKind::Revolute { axis: Vec3::x() }, "mount"),
    );
}

#[test]
fn world_link_may_hold_several_robots_and_be_alone() {
    let mut parts = world_arm("fixed").replace("</robot>", "");
    parts.push_str(&link("box"));
    parts.push_str(&joint(
        "box_joint",
        "floating",
        "world",
        "box",
        r#"xyz="2 0 0""#,
        "1 0 0",
    ));
    parts.push_str("</robot>");
    let m = parse_urdf(&parts, RootJoint::Fixed).unwrap();
    assert_eq!(m.nu(), 2 + 6);
    let alone = parse_urdf(
        &robot(&[r#"<link name="world"/>"#.to_string()]),
        RootJoint::Fixed,
    );
    assert_eq!(alone.unwrap().n_bodies(), 0);
}

#[test]
fn world_link_with_a_massless_inertial_is_the_world() {
    // Mass 0 (its tensor, if any, is ignored): still the world.
    let text = world_arm("fixed").replace(
        r#"<link name="world"/>"#,
        r#"<link name="world"><inertial><mass value="0"/>
           <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    );
    let m = parse_urdf(&text, RootJoint::Fixed).unwrap();
    same_dynamics(&m, &arm_by_hand(JointKind::Fixed, "mount"));
}

#[test]
fn urdf_joint_named_root_joint_does_not_collide_with_the_root_joint() {
    let mut parts = arm();
    parts[3] = parts[3].replace("\"j1\"", "\"root_joint\"");
    let text = robot(&parts);
    let free = parse_urdf(&text, RootJoint::Free).unwrap();
    assert_eq!(free.bodies()[0].joint.name, "root_joint_2");
    assert_eq!(free.u_names()[0], "root_joint_2.vx");
    assert_eq!(&free.u_names()[6..], ["root_joint", "j2"]);
    let fixed = parse_urdf(&text, RootJoint::Fixed).unwrap();
    assert_eq!(fixed.fixed_joints(), ["root_joint_2"]);
    assert_eq!(fixed.u_names(), ["root_joint", "j2"]);
    // Both names taken: the next.
    parts[4] = parts[4].replace("\"j2\"", "\"root_joint_2\"");
    let free = parse_urdf(&robot(&parts), RootJoint::Free).unwrap();
    assert_eq!(free.bodies()[0].joint.name, "root_joint_3");
}

/// One link on a hinge about z from a fixed base, with `inertial` as its `<inertial>`.
fn rotor(kind: &str, inertial: &str) -> String {
    robot(&[
        link("base"),
        format!(r#"<link name="rotor">{inertial}</link>"#),
        joint("spin", kind, "base", "rotor", r#"xyz="0 0 0.5""#, "0 0 1"),
    ])
}

const ROTOR: &str = r#"<inertial><origin xyz="0.3 -0.2 0.1" rpy="0 0 0"/><mass value="0"/>
  <inertia ixx="1.5" ixy="0" ixz="0" iyy="1.5" iyz="0" izz="2"/></inertial>"#;

#[test]
fn massless_link_with_rotational_inertia_is_kept() {
    // Mass 0, I_zz = 2 about the hinge axis: tau = I_zz qdd at any state, gravity and the
    // centre of mass play no part (mass 0), and the spin axis is principal (no gyroscopic
    // torque about it).
    let m = parse_urdf(&rotor("continuous", ROTOR), RootJoint::Fixed).unwrap();
    assert_eq!(m.bodies()[0].inertia.mass, 0.0);
    let mut ws = Workspace::new(&m);
    for (q, u) in [(0.0, 0.0), (0.7, -3.0)] {
        let aba = forward_dynamics(&m, &mut ws, &[q], &[u], &[1.0]).unwrap()[0];
        assert!((aba - 0.5).abs() < 1e-15, "ABA {aba}");
        let crba = forward_dynamics_crba(&m, &mut ws, &[q], &[u], &[1.0]).unwrap()[0];
        assert!((crba - 0.5).abs() < 1e-15, "CRBA {crba}");
        let tau = inverse_dynamics(&m, &mut ws, &[q], &[u], &[0.5]).unwrap()[0];
        assert!((tau - 1.0).abs() < 1e-15, "RNEA {tau}");
        assert!((mass_matrix(&m, &mut ws, &[q]).unwrap()[(0, 0)] - 2.0).abs() < 1e-15);
    }
}

#[test]
fn massless_link_with_rotational_inertia_about_a_tilted_axis() {
    // Rotated inertial frame: the moment about the hinge axis z is that of the tensor
    // R diag(1, 2, 2.5) R^T, i.e. e_z^T R J R^T e_z.
    let inertial = r#"<inertial><origin xyz="0 0 0" rpy="0.4 0.3 0"/><mass value="0"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="2.5"/></inertial>"#;
    let m = parse_urdf(&rotor("revolute", inertial), RootJoint::Fixed).unwrap();
    let r = Transform::from_xyz_rpy(Vec3::zeros(), Vec3::new(0.4, 0.3, 0.0)).rotation;
    let j = r * Mat3::from_diagonal(&Vec3::new(1.0, 2.0, 2.5)) * r.transpose();
    let izz = j[(2, 2)];
    let mut ws = Workspace::new(&m);
    let qdd = forward_dynamics(&m, &mut ws, &[0.2], &[0.0], &[1.0]).unwrap()[0];
    assert!((qdd - 1.0 / izz).abs() < 1e-14, "{qdd} vs {}", 1.0 / izz);
}

#[test]
fn massless_link_with_rotational_inertia_merged_by_a_fixed_joint() {
    // A rotational inertia welded onto a moving link adds to it: l1 of mass 1.5 (INERTIAL)
    // plus a fixed "flywheel" of mass 0 and J = diag(1, 1, 2) (a thin disc's).
    let parts = [
        link("base"),
        link("l1"),
        r#"<link name="flywheel"><inertial><origin xyz="0.4 0 0"/><mass value="0"/>
          <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="2"/></inertial></link>"#
            .to_string(),
        joint("j1", "revolute", "base", "l1", r#"xyz="0 0 0.5""#, "0 0 1"),
        joint(
            "weld",
            "fixed",
            "l1",
            "flywheel",
            r#"xyz="0.2 0 0""#,
            "1 0 0",
        ),
    ];
    let m = parse_urdf(&robot(&parts), RootJoint::Fixed).unwrap();
    let mut ws = Workspace::new(&m);
    let izz = mass_matrix(&m, &mut ws, &[0.3]).unwrap()[(0, 0)];
    // l1 about the hinge axis: J_zz + m (x^2 + y^2) of its centre of mass, plus 2.
    let own = 0.25 + 1.5 * (0.1f64.powi(2) + 0.05f64.powi(2));
    assert!((izz - (own + 2.0)).abs() < 1e-14, "{izz} vs {}", own + 2.0);
}

#[test]
fn massless_link_with_rotational_inertia_welded_to_the_world() {
    // The root link of a fixed base (and a world-fixed link) never moves: its mass
    // properties do not matter, whatever they are.
    let mut parts = arm();
    parts[0] = format!(
        r#"<link name="base">{}</link>"#,
        ROTOR.replace("izz=\"2\"", "izz=\"1\"")
    );
    let m = parse_urdf(&robot(&parts), RootJoint::Fixed).unwrap();
    let plain = parse_urdf(&robot(&arm()), RootJoint::Fixed).unwrap();
    same_dynamics(&m, &plain);
}

#[test]
fn massless_link_with_rotational_inertia_on_a_slider_is_singular() {
    // Rotational inertia does not resist a translation: a leaf on a prismatic joint with
    // mass 0 has a zero articulated inertia, as a link with no inertial at all.
    let m = parse_urdf(&rotor("prismatic", ROTOR), RootJoint::Fixed).unwrap();
    let mut ws = Workspace::new(&m);
    assert_eq!(
        forward_dynamics(&m, &mut ws, &[0.0], &[0.0], &[1.0]).unwrap_err(),
        DynamicsError::SingularInertia {
            joint: "spin".to_string()
        }
    );
}

/// A URDF of one link welded to the world has no moving body: its total mass is +0 (an empty
/// floating-point sum is -0, which printed as "-0").
#[test]
fn a_model_without_moving_bodies_weighs_plus_zero() {
    let m = parse_urdf(
        r#"<robot name="r"><link name="base_link"/></robot>"#,
        RootJoint::Fixed,
    )
    .unwrap();
    assert_eq!(m.total_mass().to_bits(), 0.0f64.to_bits());
    assert_eq!(format!("{}", m.total_mass()), "0");
}
