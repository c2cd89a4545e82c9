//! A tyre on a frame fixed to the wheel body: the same physical wheel described two ways gives
//! the same tyre state.
//!
//! (A) the wheel body's y axis is the spin axis and its origin the wheel centre, the tyre on
//! the body; (B) the wheel body spins about its z axis with its origin 0.1 m along the axis
//! from the centre (a URDF-style wheel link), the tyre on a user frame at the centre whose y
//! axis is the body's z axis. Same hub motion, same spin rate, on the seedbed field: contact
//! point, axes, deflection, slip and forces agree to rounding.

use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

use appell::kinematics::update_kinematics;
use appell::{
    ForceElement, Inertia, JointKind, Model, ModelBuilder, Transform, Vec3, WORLD, Workspace,
};
use mta_models::params::TractorParams;
use mta_models::terrain::{HeightField, PaperField};
use mta_models::tyre::Tyre;

/// A hub on a free joint carrying a wheel on a spin joint; `b_form` picks description (B).
fn wheel_model(b_form: bool) -> Model {
    let mut b = ModelBuilder::new();
    b.body(
        "hub",
        Inertia::diagonal(300.0, Vec3::zeros(), 20.0, 30.0, 25.0),
    );
    b.joint("base", JointKind::Free, WORLD, "hub", Transform::identity());
    let (jx, jy) = (35.0, 60.0);
    let centre = Vec3::new(0.2, 0.9, -0.1);
    if b_form {
        // Body z = the physical spin axis (hub y); origin 0.1 m back along it.
        let turn = Transform::from_xyz_rpy(Vec3::zeros(), Vec3::new(-FRAC_PI_2, 0.0, 0.0));
        let at = Transform::from_translation(centre - Vec3::y() * 0.1).compose(&turn);
        b.body(
            "wheel",
            Inertia::diagonal(250.0, Vec3::new(0.0, 0.0, 0.1), jx, jx, jy),
        );
        b.joint(
            "spin",
            JointKind::Revolute { axis: Vec3::z() },
            "hub",
            "wheel",
            at,
        );
        // The tyre's frame: at the centre, its y axis the body's z axis.
        let frame =
            Transform::from_xyz_rpy(Vec3::new(0.0, 0.0, 0.1), Vec3::new(FRAC_PI_2, 0.0, 0.0));
        b.frame("tyre", "wheel", frame);
    } else {
        b.body("wheel", Inertia::diagonal(250.0, Vec3::zeros(), jx, jy, jx));
        let at = Transform::from_translation(centre);
        b.joint(
            "spin",
            JointKind::Revolute { axis: Vec3::y() },
            "hub",
            "wheel",
            at,
        );
    }
    b.build().expect("valid")
}

#[test]
fn a_tyre_on_a_frame_of_the_wheel_is_the_same_tyre() {
    let field: Arc<dyn HeightField> = Arc::new(PaperField::Seedbed.two_track(1.86).expect("field"));
    let params = TractorParams::khtz_242k().tyre;
    let (a, b) = (wheel_model(false), wheel_model(true));
    // Hub 0.75 m up (the tyre compressed on the field), rolled, pitched and yawed a little,
    // moving forward with some sideways and vertical speed; the wheel spinning.
    let q = [3.0, 0.2, 0.75, 0.05, -0.03, 0.2, 1.3];
    let u = [2.8, 0.1, -0.05, 0.02, 0.03, 0.01, 3.9];
    let mut states = Vec::new();
    for (model, wheel) in [(&a, "wheel"), (&b, "tyre")] {
        let mut tyre = Tyre::new("t", wheel, "spin", params, true, Arc::clone(&field));
        tyre.bind(model).expect("binds");
        let mut ws = Workspace::new(model);
        update_kinematics(model, &mut ws, &q, &u).expect("kinematics");
        states.push(tyre.state(&ws, &u));
    }
    let (sa, sb) = (&states[0], &states[1]);
    assert!(sa.fz > 1e3, "the tyre carries load: {}", sa.fz);
    let close = |what: &str, x: f64, y: f64| {
        assert!(
            (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
            "{what}: {x} against {y}"
        );
    };
    for (what, x, y) in [
        ("fz", sa.fz, sb.fz),
        ("fx", sa.fx, sb.fx),
        ("fy", sa.fy, sb.fy),
        ("rd", sa.rd, sb.rd),
        ("slip", sa.slip, sb.slip),
        ("vx", sa.vx, sb.vx),
        ("omega", sa.omega, sb.omega),
    ] {
        close(what, x, y);
    }
    for k in 0..3 {
        close("contact", sa.contact[k], sb.contact[k]);
        for (ax, bx) in sa.axes.iter().zip(&sb.axes) {
            close("axes", ax[k], bx[k]);
        }
    }
    // Bound to the body itself in (B), the tyre would take the body's y axis (radial there):
    // a different wheel.
    let mut wrong = Tyre::new("t", "wheel", "spin", params, true, field);
    wrong.bind(&b).expect("binds");
    let mut ws = Workspace::new(&b);
    update_kinematics(&b, &mut ws, &q, &u).expect("kinematics");
    assert!((wrong.state(&ws, &u).fz - sa.fz).abs() > 1.0);
}
