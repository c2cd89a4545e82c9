//! Modal analysis ([`mta_models::modes`]): a rigid body on four vertical spring-dampers
//! against its analytic frequencies, and the tractor preset against a free-decay simulation.

use std::f64::consts::PI;
use std::ops::ControlFlow;
use std::sync::Arc;

use appell::constraint::{UnknownReference, resolve_body};
use appell::integrate::Settings;
use appell::simulation::{Method, SimOptions, simulate};
use appell::{
    BodyId, ForceElement, ForceFault, Inertia, JointKind, Model, ModelBuilder, State, Transform,
    Vec3, WORLD, Workspace,
};
use mta_models::assembly::{Assembly, AssemblyConfig};
use mta_models::modes::{Mode, assembly_modes, modes};
use mta_models::params::TractorParams;
use mta_models::ride::oscillation::free_decay;
use mta_models::terrain::Flat;
use mta_models::tyre::RollingResistance;

/// Four vertical spring-dampers between the world and points of one body:
/// $F_z = k (z_0 - z_p) - c \dot z_p$ at each point $p$.
#[derive(Clone, Debug)]
struct Springs {
    body: String,
    id: Option<BodyId>,
    points: Vec<Vec3>,
    k: f64,
    c: f64,
    z0: f64,
}

impl ForceElement for Springs {
    fn name(&self) -> &str {
        "springs"
    }
    fn bind(&mut self, model: &Model) -> Result<(), UnknownReference> {
        self.id = Some(resolve_body(model, &self.body)?);
        Ok(())
    }
    fn apply(
        &self,
        _m: &Model,
        ws: &mut Workspace,
        _t: f64,
        _q: &[f64],
        _u: &[f64],
        _tau: &mut [f64],
    ) -> Result<(), ForceFault> {
        let b = self.id.expect("bound");
        let pose = *ws.pose(b);
        for p in &self.points {
            let w = pose.act_point(p);
            let vz = ws.point_velocity(b, &w).z;
            let f = Vec3::new(0.0, 0.0, self.k * (self.z0 - w.z) - self.c * vz);
            ws.apply_force(b, &w, &f);
        }
        Ok(())
    }
}

#[test]
fn rigid_body_on_springs_matches_the_analytic_modes() {
    let (m, jx, jy, jz) = (1200.0, 300.0, 900.0, 1000.0);
    let (a, b) = (1.3, 0.8);
    let (k, c) = (4.0e4, 600.0);
    let mut builder = ModelBuilder::new();
    builder.body("b", Inertia::diagonal(m, Vec3::zeros(), jx, jy, jz));
    builder.joint("b", JointKind::Free, WORLD, "b", Transform::identity());
    builder.force(Springs {
        body: "b".into(),
        id: None,
        points: vec![
            Vec3::new(a, b, 0.0),
            Vec3::new(a, -b, 0.0),
            Vec3::new(-a, b, 0.0),
            Vec3::new(-a, -b, 0.0),
        ],
        k,
        c,
        z0: 1.0,
    });
    let model = builder.build().unwrap();
    let mut q0 = vec![0.0; model.nq()];
    q0[model.q_index("b.z").unwrap()] = 1.0;
    q0[model.q_index("b.roll").unwrap()] = 0.01;
    q0[model.q_index("b.pitch").unwrap()] = -0.02;
    let r = modes(&model, &q0, &["b.z", "b.roll", "b.pitch"]).unwrap();
    let g = 9.81;
    let z_eq = r.equilibrium[model.q_index("b.z").unwrap()];
    assert!(
        (z_eq - (1.0 - m * g / (4.0 * k))).abs() < 1e-9,
        "z* = {z_eq}"
    );
    assert_eq!(r.kept, ["b.z", "b.roll", "b.pitch"]);
    assert_eq!(r.modes.len(), 3, "{:?}", r.modes);
    // (name, stiffness, inertia, damping) of bounce, roll, pitch.
    let expected = [
        ("b.z", 4.0 * k, m, 4.0 * c),
        ("b.roll", 4.0 * k * b * b, jx, 4.0 * c * b * b),
        ("b.pitch", 4.0 * k * a * a, jy, 4.0 * c * a * a),
    ];
    for (name, kk, j, cc) in expected {
        let f = (kk / j).sqrt() / (2.0 * PI);
        let zeta = cc / (2.0 * (kk * j).sqrt());
        let mode = r
            .modes
            .iter()
            .find(|md| md.dominant(0.5)[0].0 == name)
            .unwrap_or_else(|| panic!("no {name} mode in {:?}", r.modes));
        let rel = (mode.frequency_hz - f).abs() / f;
        assert!(
            rel < 1e-4,
            "{name}: {} Hz vs {f} Hz ({rel:e})",
            mode.frequency_hz
        );
        assert!(
            (mode.damping_ratio - zeta).abs() < 1e-3,
            "{name}: zeta {} vs {zeta}",
            mode.damping_ratio
        );
        println!(
            "{name}: f = {:.8} Hz (analytic {f:.8}, rel {rel:.1e}), zeta = {:.6} ({zeta:.6})",
            mode.frequency_hz, mode.damping_ratio
        );
        // Uncoupled: the other coordinates do not move.
        for (n, x) in &mode.shape {
            if n != name {
                assert!(x.abs() < 1e-6, "{name} mode moves {n} by {x}");
            }
        }
    }
}

fn smooth_tractor() -> TractorParams {
    let mut t = TractorParams::khtz_242k();
    t.tyre.rolling = RollingResistance::Smooth {
        mu0: 0.10,
        v_max: t.tyre.slip_speed,
    };
    t
}

/// Coordinate `observe` after offsets `offsets` (name, value) from the equilibrium, at rest
/// on flat ground, sampled at `rate` Hz for `duration` s.
fn free_motion(
    config: &AssemblyConfig,
    q_eq: &[f64],
    offsets: &[(&str, f64)],
    observe: &str,
    duration: f64,
    rate: f64,
) -> Vec<f64> {
    let flat = Flat::new(0.0);
    let assembly = Assembly::build(config, Arc::new(flat)).unwrap();
    let model = &assembly.model;
    let mut q = q_eq.to_vec();
    for (name, dx) in offsets {
        q[model.q_index(name).unwrap()] += dx;
    }
    let k = model.q_index(observe).unwrap();
    let state = State {
        t: 0.0,
        q,
        v: vec![0.0; model.nv()],
    };
    let options = SimOptions {
        method: Method::Dop853,
        // At rest the wheels' slip modes are stiff (real eigenvalues near -2.4e4 1/s): DOP853
        // runs at its stability boundary, which the stiffness test would report. The decay
        // is still resolved to the tolerance, so the test stays off here.
        settings: Settings::default()
            .rtol(1e-9)
            .atol(1e-11)
            .max_step(0.01)
            .stiff_detection(None),
        sample_rate: Some(rate),
        switch_partitions: true,
    };
    let mut x = Vec::new();
    let mut observer = |_m: &Model, _ws: &Workspace, _t: f64, q: &[f64], _u: &[f64], _v: &[f64]| {
        x.push(q[k]);
        ControlFlow::Continue(())
    };
    simulate(model, &state, duration, &options, &mut observer).unwrap();
    x
}

/// Front-frame roll after a small roll offset from the equilibrium (rear half level).
fn roll_decay(config: &AssemblyConfig, q_eq: &[f64], duration: f64, rate: f64) -> Vec<f64> {
    free_motion(
        config,
        q_eq,
        &[("front.roll", 0.01), ("oscillation", -0.01)],
        "front.roll",
        duration,
        rate,
    )
}

#[test]
fn tractor_roll_mode_matches_a_free_decay() {
    let config = AssemblyConfig {
        tractor: smooth_tractor(),
        sower: None,
        speed: 0.0,
    };
    let (r, regularised) = assembly_modes(&config).unwrap();
    assert!(!regularised);
    for m in &r.modes {
        println!(
            "{:.4} Hz ({:.4} s) zeta {:.4}: {:?}",
            m.frequency_hz,
            1.0 / m.frequency_hz,
            m.damping_ratio,
            m.dominant(0.05)
        );
    }
    // The mode that rolls the front half (the rear half's own roll on the pin does not move
    // the front frame).
    let roll = r
        .modes
        .iter()
        .find(|m| m.shape.iter().any(|(n, x)| n == "roll" && x.abs() > 0.5))
        .expect("a roll mode");
    let rate = 400.0;
    let x = roll_decay(&config, &r.equilibrium, 5.0, rate);
    let decay = free_decay(&x, rate, Some(0.0)).unwrap();
    let f = decay.natural_frequency();
    let rel = (f - roll.frequency_hz).abs() / roll.frequency_hz;
    println!(
        "roll: modes {:.4} Hz, zeta {:.4}; free decay {f:.4} Hz (period {:.4} s), zeta {:.4}; \
         rel {rel:.2e}",
        roll.frequency_hz, roll.damping_ratio, decay.damped_period, decay.damping_ratio
    );
    assert!(rel < 0.03, "roll: {f} Hz vs {} Hz", roll.frequency_hz);
    assert!((decay.damping_ratio - roll.damping_ratio).abs() < 0.01);
}

/// The mode in which `name` has the largest share: its component over the mode's largest
/// non-spin component (the roll mode's sway equals its roll when the centre of mass is 1 m
/// above the ground line, so "largest component" alone is a tie).
fn mode_of<'a>(r: &'a mta_models::modes::ModalAnalysis, name: &str) -> &'a Mode {
    let share = |m: &Mode| {
        let top = m
            .shape
            .iter()
            .filter(|(n, _)| !n.starts_with("spin_"))
            .map(|(_, v)| v.abs())
            .fold(0.0, f64::max);
        let own = m
            .shape
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0.0, |(_, v)| v.abs());
        if top > 0.0 { own / top } else { 0.0 }
    };
    r.modes
        .iter()
        .filter(|m| share(m) > 0.999)
        .max_by(|a, b| share(a).total_cmp(&share(b)))
        .unwrap_or_else(|| panic!("no {name} mode in {:?}", r.modes))
}

#[test]
fn tractor_preset_against_the_hand_calculations() {
    let preset = AssemblyConfig {
        tractor: TractorParams::khtz_242k(),
        sower: None,
        speed: 2.8,
    };
    let (r, regularised) = assembly_modes(&preset).unwrap();
    assert!(regularised);
    assert!(r.residual < 1e-9, "residual {}", r.residual);
    assert_eq!(
        r.kept,
        ["front.z", "front.roll", "front.pitch", "oscillation"]
    );
    // The regularised constant rolling resistance gives the smooth form's modes.
    let (s, _) = assembly_modes(&AssemblyConfig {
        tractor: smooth_tractor(),
        ..preset.clone()
    })
    .unwrap();
    for (a, b) in r.modes.iter().zip(&s.modes) {
        assert!((a.frequency_hz - b.frequency_hz).abs() < 1e-9 * a.frequency_hz);
    }
    // docs/models.md, "Consistency checks": heave sqrt(4 C_w / m)/2 pi = 2.30 Hz, pitch on
    // the tyres about the CoM 2.8 Hz (0.35 s).
    let bounce = mode_of(&r, "bounce");
    assert!(
        (bounce.frequency_hz / 2.30 - 1.0).abs() < 0.01,
        "{bounce:?}"
    );
    let pitch = mode_of(&r, "pitch");
    assert!(
        (1.0 / pitch.frequency_hz / 0.35 - 1.0).abs() < 0.03,
        "{pitch:?}"
    );
    // With the pin locked the tractor rolls as one body: 0.58 s (1.73 Hz).
    let mut locked = preset.clone();
    locked.tractor.oscillation_stiffness = 1e9;
    let (l, _) = assembly_modes(&locked).unwrap();
    let roll = mode_of(&l, "roll");
    assert!((roll.frequency_hz / 1.73 - 1.0).abs() < 0.03, "{roll:?}");
    for m in r.modes.iter().chain(&l.modes) {
        assert!(m.damping_ratio > 0.0 && m.damping_ratio < 1.0, "{m:?}");
    }
}

#[test]
fn assembly_with_the_sower_has_damped_modes() {
    let config = AssemblyConfig {
        tractor: TractorParams::khtz_242k(),
        sower: Some(mta_models::params::SowerParams::vega_8_profi()),
        speed: 2.8,
    };
    let (r, _) = assembly_modes(&config).unwrap();
    assert!(r.residual < 1e-9, "residual {}", r.residual);
    assert!(r.modes.len() >= 5, "{:?}", r.modes);
    assert!(
        r.modes
            .windows(2)
            .all(|w| w[0].frequency_hz <= w[1].frequency_hz)
    );
    for m in &r.modes {
        assert!(m.damping_ratio > 0.0 && m.damping_ratio < 1.0, "{m:?}");
        assert!(m.shape.iter().any(|(_, x)| *x == 1.0));
    }
    assert!(r.kept.iter().any(|k| k == "hitch.pitch"));
}

#[test]
fn the_linearisation_does_not_depend_on_the_step() {
    use mta_models::modes::{STEP, jacobian_with_step};
    let config = AssemblyConfig {
        tractor: smooth_tractor(),
        sower: None,
        speed: 0.0,
    };
    let (r, _) = assembly_modes(&config).unwrap();
    let flat = Flat::new(0.0);
    let assembly = Assembly::build(&config, Arc::new(flat)).unwrap();
    let model = &assembly.model;
    let a = jacobian_with_step(model, &r.equilibrium, STEP).unwrap();
    let b = jacobian_with_step(model, &r.equilibrium, 10.0 * STEP).unwrap();
    // Entries, relative to the largest entry of their column (neutral columns, zero to
    // rounding, left out).
    let big = a.amax();
    let mut worst = 0.0f64;
    for c in 0..a.ncols() {
        let scale = a.column(c).amax();
        if scale > 1e-7 * big {
            worst = worst.max((a.column(c) - b.column(c)).amax() / scale);
        }
    }
    // The oscillatory eigenvalues.
    let pairs = |m: &nalgebra::DMatrix<f64>| {
        let mut v: Vec<_> = m
            .complex_eigenvalues()
            .iter()
            .filter(|l| l.im > 1.0)
            .copied()
            .collect();
        v.sort_by(|x, y| x.im.total_cmp(&y.im));
        v
    };
    let (ea, eb) = (pairs(&a), pairs(&b));
    assert_eq!(ea.len(), 4);
    assert_eq!(ea.len(), eb.len());
    let shift = ea
        .iter()
        .zip(&eb)
        .map(|(x, y)| (x - y).norm() / x.norm())
        .fold(0.0f64, f64::max);
    println!(
        "10x step: entries change by {worst:.1e} (relative), oscillatory eigenvalues by \
         {shift:.1e}"
    );
    assert!(worst < 1e-5, "{worst:e}");
    assert!(shift < 1e-7, "{shift:e}");
}

#[test]
fn tractor_bounce_and_pitch_modes_match_free_decays() {
    let config = AssemblyConfig {
        tractor: smooth_tractor(),
        sower: None,
        speed: 0.0,
    };
    let (r, _) = assembly_modes(&config).unwrap();
    let rate = 400.0;
    for (label, coordinate) in [("bounce", "front.z"), ("pitch", "front.pitch")] {
        let mode = mode_of(&r, label);
        let value = |n: &str| mode.shape.iter().find(|(m, _)| m == n).unwrap().1;
        // Start in the mode's shape (positions only), largest of z, pitch = 1 cm / 10 mrad.
        let scale = 0.01 / value(label).abs();
        let offsets = [
            ("front.z", scale * value("bounce")),
            ("front.pitch", scale * value("pitch")),
        ];
        let eq = &r.equilibrium;
        let x = free_motion(&config, eq, &offsets, coordinate, 3.0, rate);
        let level = eq[r.coordinates.iter().position(|n| n == coordinate).unwrap()];
        let decay = free_decay(&x, rate, Some(level)).unwrap();
        let f = decay.natural_frequency();
        let rel = (f - mode.frequency_hz).abs() / mode.frequency_hz;
        println!(
            "{label}: modes {:.4} Hz, zeta {:.4}; free decay {f:.4} Hz, zeta {:.4}; rel {rel:.1e}",
            mode.frequency_hz, mode.damping_ratio, decay.damping_ratio
        );
        assert!(rel < 0.03, "{label}: {f} Hz vs {} Hz", mode.frequency_hz);
    }
}
