//! Energy conservation of `appell::simulation::simulate` on a conservative random tree of 12
//! bodies (revolute, prismatic and spherical joints in a deterministic mix, random placements,
//! axes and inertias from a fixed seed), over 10 s at rtol = atol = 1e-10 with DOP853:
//!
//! 1. fixed base under gravity;
//! 2. the same tree on a free-floating root (free joint) without gravity: with gravity the
//!    free fall's kinetic energy would grow as t² and dominate the measure, without it the
//!    check is about the internal motion and the root's tumbling alone.
//!
//! Prismatic joints carry undamped springs ([`JointSpringDamper`] with zero damping) so that
//! the bodies stay near each other; their potential ½ k (s − s₀)² is added to the energy.
//! The drift max_t |E(t) − E(0)| must stay below 1e-8 relative to |E(0)| (checked to be of
//! the order of the kinetic energy, so that the measure is not flattered by a large offset).

use std::ops::ControlFlow;

use appell::dynamics::{kinetic_energy, potential_energy};
use appell::integrate::Settings;
use appell::simulation::{Method, SimOptions, simulate};
use appell::{
    Inertia, JointKind, JointSpringDamper, Model, ModelBuilder, State, Transform, Vec3, WORLD,
    Workspace,
};

const BODIES: usize = 12;
const SPRING: f64 = 40.0;
const T_END: f64 = 10.0;
const DRIFT: f64 = 1e-8;
const SEEDS: [u64; 3] = [20240611, 1, 2];

/// SplitMix64: a tiny deterministic generator (no dependency, same numbers everywhere).
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn index(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            let n = v.norm();
            if n > 0.2 && n <= 1.0 {
                return v / n;
            }
        }
    }
}

/// The random tree; `free_root` puts body 0 on a free joint (and switches gravity off).
/// Returns the model and the rest positions of the springs by coordinate index.
fn random_tree(seed: u64, free_root: bool) -> (Model, Vec<(String, f64)>) {
    let mut rng = Rng(seed);
    let mut b = ModelBuilder::new();
    if free_root {
        b.gravity(Vec3::zeros());
    }
    let mut springs = Vec::new();
    for i in 0..BODIES {
        let name = format!("b{i}");
        let size = Vec3::new(
            rng.uniform(0.05, 0.3),
            rng.uniform(0.05, 0.3),
            rng.uniform(0.2, 0.6),
        );
        let com = Vec3::new(
            rng.uniform(-0.05, 0.05),
            rng.uniform(-0.05, 0.05),
            rng.uniform(-0.3, -0.1),
        );
        b.body(&name, Inertia::cuboid(rng.uniform(0.5, 2.0), com, size));
        let parent = if i == 0 {
            WORLD.to_string()
        } else {
            format!("b{}", rng.index(i))
        };
        let placement = if i == 0 {
            Transform::identity()
        } else {
            Transform::from_xyz_rpy(
                Vec3::new(
                    rng.uniform(-0.15, 0.15),
                    rng.uniform(-0.15, 0.15),
                    rng.uniform(-0.4, -0.2),
                ),
                Vec3::new(
                    rng.uniform(-0.5, 0.5),
                    rng.uniform(-0.5, 0.5),
                    rng.uniform(-0.5, 0.5),
                ),
            )
        };
        // Revolute, prismatic, spherical in turn, the first joint free if asked.
        let joint = format!("j{i}");
        let kind = if i == 0 && free_root {
            JointKind::Free
        } else {
            match i % 3 {
                0 => JointKind::Revolute { axis: rng.unit() },
                1 => JointKind::Prismatic { axis: rng.unit() },
                _ => JointKind::Spherical,
            }
        };
        if matches!(kind, JointKind::Prismatic { .. }) {
            b.force(JointSpringDamper::new(
                format!("spring {joint}"),
                &joint,
                SPRING,
                0.0,
                0.0,
            ));
            springs.push((joint.clone(), 0.0));
        }
        b.joint(&joint, kind, parent, name, placement);
    }
    (b.build().expect("valid random tree"), springs)
}

fn random_state(model: &Model, seed: u64) -> State {
    let mut rng = Rng(seed ^ 0x5eed);
    let mut state = State::neutral(model);
    for q in &mut state.q {
        *q = rng.uniform(-0.5, 0.5);
    }
    for v in &mut state.v {
        *v = rng.uniform(-1.0, 1.0);
    }
    state
}

/// Runs 10 s; returns (drift relative to |E0|, E0, max kinetic energy, rhs evaluations).
fn energy_drift(model: &Model, springs: &[(String, f64)], state: &State) -> (f64, f64, f64, usize) {
    let spring_q: Vec<(usize, f64)> = springs
        .iter()
        .map(|(j, rest)| (model.q_index(j).unwrap(), *rest))
        .collect();
    let mut e0 = None;
    let mut worst = 0.0f64;
    let mut t_max = 0.0f64;
    let mut samples = 0;
    let mut observer = |m: &Model, ws: &Workspace, _t: f64, q: &[f64], _u: &[f64], _v: &[f64]| {
        let kinetic = kinetic_energy(m, ws);
        let elastic: f64 = spring_q
            .iter()
            .map(|&(i, rest)| 0.5 * SPRING * (q[i] - rest).powi(2))
            .sum();
        let e = kinetic + potential_energy(m, ws) + elastic;
        let e0 = *e0.get_or_insert(e);
        worst = worst.max((e - e0).abs());
        t_max = t_max.max(kinetic);
        samples += 1;
        ControlFlow::Continue(())
    };
    let options = SimOptions {
        method: Method::Dop853,
        settings: Settings::default().rtol(1e-10).atol(1e-10),
        sample_rate: Some(100.0),
        switch_partitions: true,
    };
    let summary = simulate(model, state, T_END, &options, &mut observer).unwrap();
    assert_eq!(samples, 1001);
    assert_eq!(summary.t, T_END);
    let e0 = e0.unwrap();
    (worst / e0.abs(), e0, t_max, summary.stats.rhs_evals)
}

fn check(free_root: bool) {
    for seed in SEEDS {
        let (model, springs) = random_tree(seed, free_root);
        assert_eq!(model.n_bodies(), BODIES);
        assert!(model.nu() > BODIES, "spherical joints present");
        let state = random_state(&model, seed);
        let (drift, e0, t_max, rhs) = energy_drift(&model, &springs, &state);
        println!(
            "seed {seed}, {} root: nq = {}, E0 = {e0:.6} J, max T = {t_max:.3} J, drift {drift:.2e} relative, {rhs} rhs evaluations",
            if free_root { "free" } else { "fixed" },
            model.nq()
        );
        assert!(
            e0.abs() > 0.1 * t_max,
            "seed {seed}: E0 {e0} too small to measure against"
        );
        assert!(drift < DRIFT, "seed {seed}: energy drift {drift:e}");
    }
}

#[test]
fn fixed_base_tree_conserves_energy() {
    check(false);
}

#[test]
fn free_floating_tree_conserves_energy() {
    check(true);
}
