//! The time-history columns of MODELS.md section 5 and their values at one sample.
//!
//! Columns: `t`; for each body (`front`, `rear`, `sower` when hitched, and `tractor` for the
//! tractor's combined centre of mass) `x y z roll pitch yaw vx vy vz ax ay az` as
//! `body.quantity` (centre-of-mass position, velocity and acceleration in the world frame,
//! the angles of that body's frame; the `tractor` angles are the front half-frame's); for each
//! wheel (`fl fr rl rr`, then `sl sr`) `omega rd fz fx fy slip` as `wheel.fl.omega` and so on.

use appell::spatial::zyx_angles;
use appell::structural::point_acceleration;
use appell::{BodyId, Model, Vec3, Workspace};

use crate::assembly::{Assembly, SOWER_WHEELS, TRACTOR_WHEELS};

pub(crate) const BODY_QUANTITIES: [&str; 12] = [
    "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "ax", "ay", "az",
];
pub(crate) const WHEEL_QUANTITIES: [&str; 6] = ["omega", "rd", "fz", "fx", "fy", "slip"];

/// Names of the body groups in column order.
pub fn body_names(assembly: &Assembly) -> Vec<&'static str> {
    let mut v = vec!["front", "rear"];
    if assembly.sower.is_some() {
        v.push("sower");
    }
    v.push("tractor");
    v
}

/// Names of the wheels in column order.
pub fn wheel_names(assembly: &Assembly) -> Vec<&'static str> {
    let mut v: Vec<&'static str> = TRACTOR_WHEELS.to_vec();
    if assembly.sower.is_some() {
        v.extend(SOWER_WHEELS);
    }
    v
}

/// The CSV header.
pub fn columns(assembly: &Assembly) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    for b in body_names(assembly) {
        c.extend(BODY_QUANTITIES.iter().map(|q| format!("{b}.{q}")));
    }
    for w in wheel_names(assembly) {
        c.extend(WHEEL_QUANTITIES.iter().map(|q| format!("wheel.{w}.{q}")));
    }
    c
}

struct Kin {
    x: Vec3,
    v: Vec3,
    a: Vec3,
}

fn com_kinematics(model: &Model, ws: &Workspace, b: BodyId, udot: &[f64]) -> Kin {
    let c = ws.com(b);
    Kin {
        x: c,
        v: ws.point_velocity(b, &c),
        a: point_acceleration(model, ws, b, &c, udot),
    }
}

/// Appends the values of one sample (without `t`) to `out`. Precondition: `ws` evaluated at
/// the sample by the reduced dynamics (positions, velocities, $\dot u$ current).
pub fn row(assembly: &Assembly, ws: &Workspace, u: &[f64], out: &mut Vec<f64>) {
    let model = &assembly.model;
    let udot = ws.udot_full().as_slice();
    let push_body = |out: &mut Vec<f64>, k: &Kin, frame: BodyId| {
        let ang = zyx_angles(&ws.pose(frame).rotation);
        out.extend_from_slice(&[k.x.x, k.x.y, k.x.z, ang.x, ang.y, ang.z]);
        out.extend_from_slice(&[k.v.x, k.v.y, k.v.z, k.a.x, k.a.y, k.a.z]);
    };
    let mut bodies = vec![assembly.front, assembly.rear];
    bodies.extend(assembly.sower);
    for &b in &bodies {
        let k = com_kinematics(model, ws, b, udot);
        push_body(out, &k, b);
    }
    // Tractor: mass-weighted centre of mass of both half-frames and the four wheels.
    let (mut m, mut x, mut v, mut a) = (0.0, Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
    for b in assembly.tractor_bodies() {
        let mb = model.body(b).inertia.mass;
        let k = com_kinematics(model, ws, b, udot);
        m += mb;
        x += k.x * mb;
        v += k.v * mb;
        a += k.a * mb;
    }
    push_body(
        out,
        &Kin {
            x: x / m,
            v: v / m,
            a: a / m,
        },
        assembly.front,
    );
    for tyre in &assembly.tyres {
        let s = tyre.state(ws, u);
        out.extend_from_slice(&[s.omega, s.rd, s.fz, s.fx, s.fy, s.slip]);
    }
}
