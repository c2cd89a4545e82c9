//! `Stepper::step` and the driver's step loop must not allocate: checked with a
//! counting global allocator. Kept in its own test binary, with a single test, so no
//! other test thread allocates while counting.

#[path = "integrate_common.rs"]
mod integrate_common;

use appell::integrate::{Dop853, Dopri5, Radau5, Rk4, Settings, Simulation, Stepper};
use integrate_common::*;
use std::ops::ControlFlow;

#[path = "support/counting_alloc.rs"]
mod counting_alloc;

fn allocs() -> usize {
    counting_alloc::allocations()
}

fn steps_allocate<St: Stepper>(st: &mut St, n_steps: usize) -> usize {
    let sys = &mut Chain(6);
    let mut y0 = vec![0.0; 12];
    y0[0] = 1.0;
    st.init(sys, 0.0, &y0).unwrap();
    st.step(sys, 1e9).unwrap(); // first step may pick h; nothing is allocated there either
    let mut out = [0.0; 12];
    let before = allocs();
    for _ in 0..n_steps {
        st.step(sys, 1e9).unwrap();
        st.dense(0.5 * (st.t() + st.t_prev()), &mut out);
    }
    allocs() - before
}

#[test]
fn no_allocation_per_step() {
    let s = Settings::default().rtol(1e-8).atol(1e-10);
    let n = 500;
    let counts = [
        (
            "DOPRI5",
            steps_allocate(&mut Dopri5::new(12, s.clone()).unwrap(), n),
        ),
        (
            "DOP853",
            steps_allocate(&mut Dop853::new(12, s.clone()).unwrap(), n),
        ),
        (
            "RK4",
            steps_allocate(&mut Rk4::with_step(12, 0.01).unwrap(), n),
        ),
        (
            "RADAU5",
            steps_allocate(&mut Radau5::new(12, s.clone()).unwrap(), n),
        ),
    ];
    for (name, c) in counts {
        assert_eq!(c, 0, "{name} allocated {c} times in {n} steps");
    }

    // The driver allocates per run, not per step: same count for 10x the steps.
    let run = |t_end: f64| {
        let mut st = Dop853::new(12, s.clone()).unwrap();
        let mut sim = Simulation::new().sample_rate(50.0).event(
            |_, y| y[0],
            appell::integrate::Direction::Both,
            appell::integrate::EventAction::Record,
        );
        let mut y0 = vec![0.0; 12];
        y0[0] = 1.0;
        let mut sink = |_: f64, _: &[f64]| ControlFlow::Continue(());
        let before = allocs();
        let summary = sim
            .run(&mut st, &mut Chain(6), 0.0, &y0, t_end, &mut sink)
            .unwrap();
        let used = allocs() - before;
        drop(summary);
        used
    };
    let short = run(10.0);
    let long = run(100.0);
    assert_eq!(short, long, "driver allocations grow with the run length");
}
