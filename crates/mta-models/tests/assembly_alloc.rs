//! The assembly's right-hand side allocates nothing: a counting global allocator around
//! `reduced_dynamics` (and `MultibodySystem::rhs`) of the tractor with the sower on the
//! paper's seedbed, on a prepared workspace, with both lateral models (no-side-slip
//! constraints, Magic Formula side forces), over many states of a real run (wheels loaded,
//! unloaded, partition as chosen there).

use std::ops::ControlFlow;

use appell::integrate::{OdeSystem, Settings};
use appell::reduced::{MassProjection, reduced_dynamics};
use appell::simulation::{Method, MultibodySystem, SimOptions, simulate};
use appell::{Model, Workspace};
use mta_models::params::{LateralModel, TractorParams};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;
#[path = "support/seedbed.rs"]
mod seedbed;
use seedbed::seedbed_assembly;

fn check(lateral: LateralModel) {
    let mut tractor = TractorParams::khtz_242k();
    tractor.lateral = lateral;
    let (a, field) = seedbed_assembly(tractor);
    let mut start = a.initial_state(&*field).unwrap();
    // Raised by 5 cm: the first samples have wheels in the air.
    start.q[a.model.q_index("front.z").unwrap()] += 0.05;
    // States (q, v) along 2 s of a run, with the partition in use at each.
    let mut states: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
    let sim = SimOptions {
        method: Method::Dopri5,
        settings: Settings::default().rtol(1e-6).atol(1e-8).max_step(0.01),
        sample_rate: Some(20.0),
        switch_partitions: true,
    };
    let mut obs = |_: &Model, _: &Workspace, t: f64, q: &[f64], _: &[f64], v: &[f64]| {
        states.push((t, q.to_vec(), v.to_vec()));
        ControlFlow::Continue(())
    };
    simulate(&a.model, &start, 2.0, &sim, &mut obs).unwrap();
    assert!(states.len() > 30);

    let m = &a.model;
    let mut ws = Workspace::new(m);
    let (t0, q0, v0) = &states[0];
    reduced_dynamics(m, &mut ws, *t0, q0, v0, None).unwrap();
    let mut sys = MultibodySystem::new(m);
    let mut y: Vec<f64> = q0.iter().chain(v0).copied().collect();
    let mut dy = vec![0.0; y.len()];
    sys.rhs(*t0, &y, &mut dy).unwrap();

    let before = counting_alloc::allocations();
    let mut acc = 0.0;
    for round in 0..10 {
        // Both ways of forming the reduced mass matrix.
        ws.set_mass_projection(if round % 2 == 0 {
            MassProjection::PseudoVelocity
        } else {
            MassProjection::JointSpace
        });
        for (t, q, v) in &states {
            let vdot = reduced_dynamics(m, &mut ws, *t, q, v, None).unwrap();
            acc += vdot[0];
            y[..q.len()].copy_from_slice(q);
            y[q.len()..].copy_from_slice(v);
            sys.rhs(*t, &y, &mut dy).unwrap();
            acc += dy[0];
        }
    }
    let after = counting_alloc::allocations();
    assert!(acc.is_finite());
    assert_eq!(
        after - before,
        0,
        "{lateral:?}: the right-hand side allocated {} times over {} evaluations",
        after - before,
        20 * states.len()
    );
}

// One test: the allocation counter is global, and a second test running in parallel would
// count the harness's allocations on its thread.
#[test]
fn rhs_is_allocation_free() {
    check(LateralModel::Constraint);
    check(LateralModel::MagicFormula);
}
