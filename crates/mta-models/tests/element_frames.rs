//! Force elements named by a frame fixed to a body (a merged link or a user frame) act as on
//! the body with the frame's origin and axes: the same physical element described two ways
//! gives the same state.
//!
//! Tyre:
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
use mta_models::drive::SpeedGovernor;
use mta_models::params::{SowerParams, TractorParams};
use mta_models::soil::OpenerSoil;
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

/// A body on a free joint with a user frame `f`, turned and offset.
fn framed_body() -> (Model, Transform) {
    let mut b = ModelBuilder::new();
    b.body(
        "frame",
        Inertia::diagonal(900.0, Vec3::new(0.1, 0.0, 0.2), 300.0, 400.0, 500.0),
    );
    b.joint(
        "base",
        JointKind::Free,
        WORLD,
        "frame",
        Transform::identity(),
    );
    let f = Transform::from_xyz_rpy(Vec3::new(-0.4, 0.3, -0.2), Vec3::new(0.05, -0.1, 0.3));
    b.frame("f", "frame", f);
    (b.build().expect("valid"), f)
}

/// Openers given in a frame's axes are the openers at the same points of the body, and the
/// frame's x axis is the heading; a governor on the frame measures its origin's speed along
/// its x axis.
#[test]
fn soil_and_governor_on_a_frame_act_at_the_frames_points_and_axes() {
    let field: Arc<dyn HeightField> = Arc::new(PaperField::Seedbed.two_track(1.86).expect("field"));
    let (model, f) = framed_body();
    // No footprint: the depth is the field's height at the opener point itself, whatever the
    // heading the footprint would be averaged along.
    let soil = mta_models::soil::SoilParams {
        footprint: 0.0,
        ..SowerParams::vega_8_profi().soil
    };
    let in_frame = vec![Vec3::new(0.2, -0.5, -0.35), Vec3::new(0.2, 0.5, -0.36)];
    let in_body: Vec<Vec3> = in_frame.iter().map(|p| f.act_point(p)).collect();
    let q = [2.0, 0.1, 0.5, 0.02, 0.04, 0.3];
    let u = [2.8, 0.2, -0.1, 0.05, -0.02, 0.1];
    let mut ws = Workspace::new(&model);
    update_kinematics(&model, &mut ws, &q, &u).expect("kinematics");

    let mut on_frame = OpenerSoil::new("s", "f", in_frame, soil, Arc::clone(&field));
    on_frame.bind(&model).expect("binds");
    // Binding again (a rebuilt model) does not move the points twice.
    on_frame.bind(&model).expect("binds again");
    let mut on_body = OpenerSoil::new("s", "frame", in_body, soil, field);
    on_body.bind(&model).expect("binds");
    let forward = ws.pose(model.body_id("frame").unwrap()).rotation * f.rotation.column(0);
    for k in 0..2 {
        let (sa, oa, ha) = on_frame.opener(&ws, k);
        let (sb, ob, _) = on_body.opener(&ws, k);
        assert!(sa.depth > 0.0, "opener {k} works: depth {}", sa.depth);
        assert!(
            (oa - ob).amax() <= 1e-12,
            "opener {k} at {oa:?} against {ob:?}"
        );
        // The heading: the frame's x axis on the ground plane.
        let h = Vec3::new(forward.x, forward.y, 0.0).normalize();
        assert!((ha - h).amax() <= 1e-12, "heading {ha:?} against {h:?}");
        // Same point and depth; the draft follows the frame's heading.
        assert!((sa.depth - sb.depth).abs() <= 1e-12 && (sa.fz - sb.fz).abs() <= 1e-6 * sb.fz);
        let v = ws
            .point_velocity(model.body_id("frame").unwrap(), &oa)
            .dot(&h);
        // The draft of one of the two openers (docs/models.md), along the frame's heading.
        let fx = -0.5 * soil.draft * sa.depth / soil.depth * (v / soil.draft_speed).tanh();
        assert!(
            (sa.fx - fx).abs() <= 1e-6 * fx.abs(),
            "draft {} against {fx}",
            sa.fx
        );
    }

    let mut gov = SpeedGovernor::new("g", "f", vec![], 2.8, 1e3, 0.0, 1e4, 0.0);
    gov.bind(&model).expect("binds");
    let body = model.body_id("frame").unwrap();
    let origin = ws.pose(body).act_point(&f.translation);
    let want = ws.point_velocity(body, &origin).dot(&forward);
    assert!(
        (gov.forward_speed(&ws) - want).abs() <= 1e-12,
        "{} against {want}",
        gov.forward_speed(&ws)
    );
}
