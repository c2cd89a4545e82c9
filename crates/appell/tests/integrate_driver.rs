//! The `Simulation` driver: sampling, events, stop conditions, hooks.

#[path = "integrate_common.rs"]
mod integrate_common;

use appell::integrate::{
    Direction, Dop853, Dopri5, EventAction, HookAction, MemoryRecorder, Radau5, Settings,
    Simulation, StopReason,
};
use integrate_common::*;
use std::f64::consts::PI;
use std::ops::ControlFlow;

#[test]
fn samples_exactly_on_the_grid() {
    let mut st = Dopri5::new(2, Settings::default().rtol(1e-10).atol(1e-12)).unwrap();
    let mut rec = MemoryRecorder::new(2);
    let rate = 30.0;
    let s = Simulation::new()
        .sample_rate(rate)
        .run(
            &mut st,
            &mut Oscillator(1.0),
            0.5,
            &[0.5f64.sin(), 0.5f64.cos()],
            10.5,
            &mut rec,
        )
        .unwrap();
    assert_eq!(s.reason, StopReason::Finished);
    assert_eq!(rec.len(), 301);
    for k in 0..rec.len() {
        let (t, y) = rec.sample(k);
        assert_eq!(t, 0.5 + k as f64 / rate, "sample {k}");
        assert!((y[0] - t.sin()).abs() < 1e-8);
    }
    assert_eq!(s.t, 10.5);
}

#[test]
fn zeros_of_sine_located_to_1e_10() {
    let mut st = Dop853::new(2, Settings::default().rtol(1e-12).atol(1e-14)).unwrap();
    let mut rec = MemoryRecorder::new(2);
    Simulation::new()
        .event(|_, y| y[0], Direction::Both, EventAction::Record)
        .run(
            &mut st,
            &mut Oscillator(1.0),
            0.0,
            &[0.0, 1.0],
            20.0,
            &mut rec,
        )
        .unwrap();
    let ev = rec.events();
    assert_eq!(ev.len(), 6, "{ev:?}"); // pi .. 6 pi
    for (i, h) in ev.iter().enumerate() {
        let exact = (i + 1) as f64 * PI;
        assert!((h.t - exact).abs() < 1e-10, "event {i}: {} vs {exact}", h.t);
        assert_eq!(h.rising, i % 2 == 1);
        assert!(rec.event_state(i)[0].abs() < 1e-10);
    }
    // Direction filter.
    let mut rec = MemoryRecorder::new(2);
    Simulation::new()
        .event(|_, y| y[0], Direction::Rising, EventAction::Record)
        .run(
            &mut st,
            &mut Oscillator(1.0),
            0.0,
            &[0.0, 1.0],
            20.0,
            &mut rec,
        )
        .unwrap();
    assert_eq!(rec.events().len(), 3);
    assert!(rec.events().iter().all(|h| h.rising));
}

#[test]
fn stop_event_ends_the_run_at_the_event() {
    let mut st = Dopri5::new(2, Settings::default().rtol(1e-10).atol(1e-12)).unwrap();
    let mut rec = MemoryRecorder::new(2);
    let s = Simulation::new()
        .sample_rate(10.0)
        .event(|t, _| t - 1.234, Direction::Rising, EventAction::Stop)
        .run(
            &mut st,
            &mut Oscillator(1.0),
            0.0,
            &[0.0, 1.0],
            10.0,
            &mut rec,
        )
        .unwrap();
    assert_eq!(s.reason, StopReason::Event { index: 0 });
    assert!((s.t - 1.234).abs() < 1e-12);
    assert!((s.y[0] - 1.234f64.sin()).abs() < 1e-8);
    assert_eq!(rec.len(), 13); // 0.0 ..= 1.2
    assert!(rec.times().last().unwrap() < &1.234);
}

#[test]
fn bouncing_ball_restarts_from_events() {
    // Drop from 10 m, coefficient of restitution 0.8: bounce times are analytic.
    let (g, e) = (9.81, 0.8);
    let mut st = Dop853::new(2, Settings::default().rtol(1e-12).atol(1e-12)).unwrap();
    let mut sim = Simulation::new().event(|_, y| y[0], Direction::Falling, EventAction::Stop);
    let (mut t, mut y) = (0.0, vec![10.0, 0.0]);
    let mut v_impact = (2.0 * g * 10.0f64).sqrt();
    let mut t_exact = v_impact / g;
    for bounce in 0..5 {
        let mut sink = |_: f64, _: &[f64]| ControlFlow::Continue(());
        let s = sim
            .run(&mut st, &mut Ball, t, &y, 100.0, &mut sink)
            .unwrap();
        assert_eq!(s.reason, StopReason::Event { index: 0 });
        assert!(
            (s.t - t_exact).abs() < 1e-9,
            "bounce {bounce}: {} vs {t_exact}",
            s.t
        );
        t = s.t;
        y = vec![0.0, -e * s.y[1]];
        v_impact *= e;
        t_exact += 2.0 * v_impact / g;
    }
}

#[test]
fn stop_condition_progress_and_recorder_break() {
    let mut st = Dopri5::new(2, Settings::default()).unwrap();
    let mut calls = 0;
    let mut last_fraction = 0.0;
    let s = Simulation::new()
        .progress(|p| {
            calls += 1;
            last_fraction = p.fraction();
        })
        .stop_when(|t, _| t > 2.0)
        .run(
            &mut st,
            &mut Oscillator(1.0),
            0.0,
            &[0.0, 1.0],
            10.0,
            &mut MemoryRecorder::new(2),
        )
        .unwrap();
    assert_eq!(s.reason, StopReason::Condition);
    assert!(s.t > 2.0 && s.t < 10.0);
    assert!(calls > 0 && last_fraction > 0.2);

    let mut n = 0;
    let mut rec = |_: f64, _: &[f64]| {
        n += 1;
        if n == 5 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let s = Simulation::new()
        .sample_rate(100.0)
        .run(
            &mut st,
            &mut Oscillator(1.0),
            0.0,
            &[0.0, 1.0],
            10.0,
            &mut rec,
        )
        .unwrap();
    assert_eq!(s.reason, StopReason::Recorder);
    assert_eq!(s.t, 0.04);
}

#[test]
fn after_step_hook_projects_and_restarts() {
    // Keep the oscillator on the unit circle by projection after each step.
    let mut st = Radau5::new(2, Settings::default().rtol(1e-4).atol(1e-6)).unwrap();
    let mut resets = 0;
    let s = Simulation::new()
        .after_step(|_, y| {
            let r = (y[0] * y[0] + y[1] * y[1]).sqrt();
            y[0] /= r;
            y[1] /= r;
            resets += 1;
            HookAction::Modified
        })
        .run(
            &mut st,
            &mut Oscillator(1.0),
            0.0,
            &[0.0, 1.0],
            50.0,
            &mut MemoryRecorder::new(2),
        )
        .unwrap();
    assert_eq!(s.reason, StopReason::Finished);
    assert!(resets > 10);
    let r = (s.y[0] * s.y[0] + s.y[1] * s.y[1]).sqrt();
    assert!((r - 1.0).abs() < 1e-12);
}

#[test]
fn every_step_is_recorded_without_rate_and_backward_runs_work() {
    let mut st = Dop853::new(1, Settings::default().rtol(1e-10).atol(1e-12)).unwrap();
    let mut rec = MemoryRecorder::new(1);
    let s = Simulation::new()
        .run(&mut st, &mut CosDecay, 0.0, &[1.0], 4.0, &mut rec)
        .unwrap();
    assert_eq!(rec.len(), s.stats.accepted + 1);
    assert!(rec.times().windows(2).all(|w| w[1] > w[0]));
    let mut rec = MemoryRecorder::new(1);
    let y4 = s.y[0];
    Simulation::new()
        .sample_rate(4.0)
        .run(&mut st, &mut CosDecay, 4.0, &[y4], 0.0, &mut rec)
        .unwrap();
    assert_eq!(rec.len(), 17);
    let (t, y) = rec.sample(16);
    assert_eq!(t, 0.0);
    assert!((y[0] - 1.0).abs() < 1e-8);
}
