//! Constraints on links merged into their parents by fixed joints (and on user frames): the
//! point and axes, given in the link's frame, are those of the body it is merged into moved
//! by the link's placement. Each is checked against the same constraint written on the body.

#[path = "support/sleigh.rs"]
mod sleigh_support;
use sleigh_support::sleigh_tree;

use appell::reduced::{choose_partition, reduced_dynamics};
use appell::{
    Direction, ElementKind, Inertia, JointKind, Model, ModelBuilder, ModelError, Plane,
    PointVelocity, RollingContact, Transform, Vec3, WORLD, Workspace,
};

/// Where the merged link sits on its body: off-centre and turned about all three axes.
fn placement() -> Transform {
    Transform::from_xyz_rpy(Vec3::new(-0.3, 0.1, 0.05), Vec3::new(0.2, -0.1, 0.4))
}

/// The Chaplygin sleigh's tree (carriers x, y, heading θ) with a `blade` link welded to the
/// sleigh at [`placement`] and a user frame `mark` on the blade.
fn sleigh() -> ModelBuilder {
    let mut b = sleigh_tree();
    b.body("blade", Inertia::point(0.1, Vec3::zeros()));
    b.joint("mount", JointKind::Fixed, "sleigh", "blade", placement());
    b.frame(
        "mark",
        "blade",
        Transform::from_translation(Vec3::new(0.0, 0.0, -0.1)),
    );
    b
}

/// Reduced dynamics and constraint matrix of both models at one state agree to 1e-12.
fn same_reduced(a: &Model, b: &Model) {
    assert_eq!((a.nu(), a.nv()), (b.nu(), b.nv()));
    let q: Vec<f64> = (0..a.nq()).map(|i| 0.2 + 0.3 * i as f64).collect();
    let v: Vec<f64> = (0..a.nv()).map(|i| 0.7 - 0.5 * i as f64).collect();
    let (mut wa, mut wb) = (Workspace::new(a), Workspace::new(b));
    choose_partition(a, &mut wa, 0.0, &q).unwrap();
    choose_partition(b, &mut wb, 0.0, &q).unwrap();
    assert_eq!(wa.independent(), wb.independent());
    let ra = reduced_dynamics(a, &mut wa, 0.0, &q, &v, None)
        .unwrap()
        .clone();
    let rb = reduced_dynamics(b, &mut wb, 0.0, &q, &v, None)
        .unwrap()
        .clone();
    assert!((&ra - &rb).abs().max() < 1e-12, "{ra} vs {rb}");
    let err = (wa.constraint_matrix() - wb.constraint_matrix())
        .abs()
        .max();
    assert!(err < 1e-12, "A differs by {err}");
    assert!((wa.udot_full() - wb.udot_full()).abs().max() < 1e-12);
}

#[test]
fn knife_edge_on_a_merged_link() {
    let x = placement();
    let p = Vec3::new(0.05, 0.0, 0.0);
    for (on_link, on_body) in [
        (
            Direction::Body(Vec3::y()),
            Direction::Body(x.rotation * Vec3::y()),
        ),
        (
            Direction::Horizontal(Vec3::y()),
            Direction::Horizontal(x.rotation * Vec3::y()),
        ),
        (
            Direction::World(Vec3::new(0.0, 1.0, 0.0)),
            Direction::World(Vec3::new(0.0, 1.0, 0.0)),
        ),
    ] {
        let mut a = sleigh();
        a.constraint(PointVelocity::new("k", "blade", p, on_link));
        let mut b = sleigh();
        b.constraint(PointVelocity::new("k", "sleigh", x.act_point(&p), on_body));
        same_reduced(&a.build().unwrap(), &b.build().unwrap());
    }
}

#[test]
fn knife_edge_on_a_user_frame() {
    let at = placement().compose(&Transform::from_translation(Vec3::new(0.0, 0.0, -0.1)));
    let mut a = sleigh();
    a.constraint(PointVelocity::knife_edge(
        "k",
        "mark",
        Vec3::zeros(),
        Vec3::y(),
    ));
    let mut b = sleigh();
    b.constraint(PointVelocity::knife_edge(
        "k",
        "sleigh",
        at.translation,
        at.rotation * Vec3::y(),
    ));
    same_reduced(&a.build().unwrap(), &b.build().unwrap());
}

/// A wheel of radius 0.4 on carriers x, y (at the wheel's height), heading θ and spin φ,
/// with a `rim` link welded to it at [`placement`].
fn wheel() -> ModelBuilder {
    let mut b = ModelBuilder::new();
    b.body("x", Inertia::zero()).body("y", Inertia::zero());
    b.body("hub", Inertia::diagonal(2.0, Vec3::zeros(), 0.1, 0.1, 0.1));
    b.body(
        "wheel",
        Inertia::diagonal(1.0, Vec3::zeros(), 0.05, 0.1, 0.05),
    );
    b.body("rim", Inertia::point(0.2, Vec3::new(0.0, 0.0, 0.4)));
    b.joint(
        "x",
        JointKind::Prismatic { axis: Vec3::x() },
        WORLD,
        "x",
        Transform::from_translation(Vec3::new(0.0, 0.0, 0.4)),
    );
    b.joint(
        "y",
        JointKind::Prismatic { axis: Vec3::y() },
        "x",
        "y",
        Transform::identity(),
    );
    b.joint(
        "theta",
        JointKind::Revolute { axis: Vec3::z() },
        "y",
        "hub",
        Transform::identity(),
    );
    b.joint(
        "phi",
        JointKind::Revolute { axis: Vec3::y() },
        "hub",
        "wheel",
        Transform::identity(),
    );
    b.joint("weld", JointKind::Fixed, "wheel", "rim", placement());
    b
}

#[test]
fn rolling_contact_on_a_merged_link() {
    // The wheel's centre and spin axis, in the rim's frame.
    let back = placement().inverse();
    let (centre, axis) = (back.act_point(&Vec3::zeros()), back.rotation * Vec3::y());
    let plane = Plane::horizontal(0.0);
    let mut a = wheel();
    a.constraint(RollingContact::new("roll", "rim", centre, axis, 0.4, plane));
    let mut b = wheel();
    b.constraint(RollingContact::new(
        "roll",
        "wheel",
        Vec3::zeros(),
        Vec3::y(),
        0.4,
        plane,
    ));
    same_reduced(&a.build().unwrap(), &b.build().unwrap());
}

#[test]
fn a_link_welded_to_the_world_is_no_body() {
    let mut b = sleigh();
    b.body("post", Inertia::zero());
    b.joint(
        "plant",
        JointKind::Fixed,
        WORLD,
        "post",
        Transform::identity(),
    );
    b.constraint(PointVelocity::knife_edge(
        "k",
        "post",
        Vec3::zeros(),
        Vec3::y(),
    ));
    match b.build().unwrap_err() {
        ModelError::UnknownReference { owner, missing } => {
            assert_eq!(owner, "k");
            assert_eq!(
                (missing.kind, missing.name.as_str()),
                (ElementKind::Body, "post")
            );
        }
        other => panic!("expected UnknownReference, got {other:?}"),
    }
}

/// Binding is idempotent: the point and axes in the body's frame are formed from what was
/// given each time, so a constraint bound again (to a rebuilt model) is not moved twice.
#[test]
fn binding_again_moves_nothing_twice() {
    use appell::Constraint;
    let model = sleigh().build().unwrap();
    let mut knife = PointVelocity::new(
        "k",
        "blade",
        Vec3::new(0.05, 0.0, 0.0),
        Direction::Body(Vec3::y()),
    );
    knife.bind(&model).unwrap();
    let once = format!("{knife:?}");
    knife.bind(&model).unwrap();
    assert_eq!(format!("{knife:?}"), once);

    let model = wheel().build().unwrap();
    let back = placement().inverse();
    let mut roll = RollingContact::new(
        "roll",
        "rim",
        back.act_point(&Vec3::zeros()),
        back.rotation * Vec3::y(),
        0.4,
        Plane::horizontal(0.0),
    );
    roll.bind(&model).unwrap();
    let once = format!("{roll:?}");
    roll.bind(&model).unwrap();
    assert_eq!(format!("{roll:?}"), once);
}
