//! The machine-tractor assembly (`mta_models::assembly`): the tractor KhTZ-242K with the
//! sower Vega-8 Profi and six wheels (17 joint velocities, 9 constraint rows, 8
//! pseudo-velocities), on the paper's seedbed at 2.8 m/s.
//!
//! Criterion groups:
//!
//! | group | what |
//! |---|---|
//! | `assembly_rhs/reduced_dynamics` | one `appell::reduced::reduced_dynamics` on a prepared workspace at the state 10 s into the run |
//! | `assembly_rhs/system_rhs` | the same through `MultibodySystem::rhs` (adds $\dot q = H(q) u$ and the copies) |
//! | `assembly_rhs/tractor_alone` | `reduced_dynamics` of the tractor without the sower (12 velocities, 3 rows) |
//! | (summary only) | `reduced_dynamics` of the full assembly on flat ground: the cost without the terrain's harmonics |
//! | `assembly_run/seedbed_20s` | `mta_models::run::run` over 20 s, DOPRI5, rtol 1e-6, atol 1e-8, 200 samples/s, output rows formed and dropped |
//!
//! With `--bench`, a summary follows (own timing, the minimum over repetitions): the cost of
//! one right-hand side against the target of 2 µs, and the wall time of the 20 s run against
//! the target of 0.2 s, with the run's evaluation count. Run with
//! `RUSTFLAGS="-C target-cpu=native" CARGO_TARGET_DIR=target/native cargo bench --bench assembly`.
//! With `MTA_BENCH_PROFILE=N` in the environment the binary only evaluates the right-hand
//! side N times (for a profiler such as callgrind); built with `--features section-timing` it
//! then prints the time per phase of `reduced_dynamics` ([`appell::timing`]).
//! `MTA_BENCH_PROJECTION=joint` or `pseudo` overrides the workspaces' choice of
//! [`appell::reduced::MassProjection`] (default: `MassProjection::cheaper_for` the model on
//! the build's vector width).

use std::hint::black_box;
use std::ops::ControlFlow;
use std::sync::Arc;
use std::time::{Duration, Instant};

use appell::integrate::OdeSystem;
use appell::reduced::{MassProjection, choose_partition, pseudo_from_velocities, reduced_dynamics};
use appell::simulation::MultibodySystem;
use appell::{State, Workspace};
use criterion::Criterion;
use mta_models::assembly::{Assembly, AssemblyConfig};
use mta_models::params::{SowerParams, TractorParams};
use mta_models::run::{RunOptions, run};
use mta_models::terrain::{Flat, HeightField, PaperField};

const SPEED: f64 = 2.8;

struct Case {
    assembly: Assembly,
    start: State,
    /// The state 10 s into the run, pseudo-velocities under the partition that a fresh
    /// workspace chooses there.
    mid: State,
}

fn case(sower: bool, flat: bool) -> Case {
    let config = AssemblyConfig {
        tractor: TractorParams::khtz_242k(),
        sower: sower.then(SowerParams::vega_8_profi),
        speed: SPEED,
    };
    // The field as `mta simulate` builds it: tabulated over the stretch a 20 s run covers.
    let field: Arc<dyn HeightField> = if flat {
        Arc::new(Flat::new(0.0))
    } else {
        Arc::new(
            PaperField::Seedbed
                .two_track_tabulated(
                    config.tractor.track,
                    mta_models::scenario::run_stretch(&config, 20.0),
                )
                .expect("field"),
        )
    };
    let assembly = Assembly::build(&config, Arc::clone(&field)).expect("assembly");
    let start = assembly.initial_state(&*field).expect("initial state");
    // Run 10 s; keep q and the joint velocities u of the last sample.
    let mut q = Vec::new();
    let mut u = Vec::new();
    let opts = RunOptions {
        duration: 10.0,
        sample_rate: 1.0,
        ..RunOptions::default()
    };
    let sim = appell::simulation::SimOptions {
        method: opts.method,
        settings: appell::integrate::Settings::default()
            .rtol(opts.rtol)
            .atol(opts.atol)
            .max_step(opts.max_step),
        sample_rate: Some(opts.sample_rate),
        switch_partitions: true,
    };
    let mut obs = |_: &appell::Model,
                   _: &Workspace,
                   _: f64,
                   qs: &[f64],
                   us: &[f64],
                   _: &[f64]|
     -> ControlFlow<()> {
        q = qs.to_vec();
        u = us.to_vec();
        ControlFlow::Continue(())
    };
    appell::simulation::simulate(&assembly.model, &start, opts.duration, &sim, &mut obs)
        .expect("run to mid-state");
    let mut ws = Workspace::new(&assembly.model);
    choose_partition(&assembly.model, &mut ws, opts.duration, &q).expect("partition");
    let mut v = vec![0.0; assembly.model.nv()];
    pseudo_from_velocities(&ws, &u, &mut v);
    let mid = State {
        t: opts.duration,
        q,
        v,
    };
    Case {
        assembly,
        start,
        mid,
    }
}

/// A workspace with the partition chosen at the mid-run state and one evaluation done.
fn prepared(c: &Case) -> Workspace {
    let m = &c.assembly.model;
    let mut ws = Workspace::new(m);
    // `MTA_BENCH_PROJECTION=joint|pseudo` overrides the model's choice of the mass projection.
    match std::env::var("MTA_BENCH_PROJECTION").as_deref() {
        Ok("joint") => ws.set_mass_projection(MassProjection::JointSpace),
        Ok("pseudo") => ws.set_mass_projection(MassProjection::PseudoVelocity),
        _ => {}
    }
    choose_partition(m, &mut ws, c.mid.t, &c.mid.q).expect("partition");
    reduced_dynamics(m, &mut ws, c.mid.t, &c.mid.q, &c.mid.v, None).expect("rhs");
    ws
}

fn eval(c: &Case, ws: &mut Workspace) -> f64 {
    let m = &c.assembly.model;
    let vdot = reduced_dynamics(
        m,
        ws,
        c.mid.t,
        black_box(&c.mid.q),
        black_box(&c.mid.v),
        None,
    )
    .expect("rhs");
    vdot[0]
}

fn system_setup(c: &Case) -> (MultibodySystem<'_>, Vec<f64>, Vec<f64>) {
    let sys = MultibodySystem::new(&c.assembly.model);
    {
        let ws = sys.workspace();
        let mut ws = ws.borrow_mut();
        choose_partition(&c.assembly.model, &mut ws, c.mid.t, &c.mid.q).expect("partition");
    }
    let mut y = c.mid.q.clone();
    y.extend_from_slice(&c.mid.v);
    let dy = vec![0.0; y.len()];
    (sys, y, dy)
}

fn run_options() -> RunOptions {
    RunOptions {
        duration: 20.0,
        ..RunOptions::default()
    }
}

/// The 20 s run; returns the number of right-hand side evaluations.
fn run_20s(c: &Case) -> usize {
    let summary = run(
        &c.assembly,
        black_box(&c.start),
        &run_options(),
        |_, row| {
            black_box(row[0]);
            ControlFlow::Continue(())
        },
    )
    .expect("run");
    summary.stats.rhs_evals
}

fn criterion_benches(c: &mut Criterion, full: &Case, tractor: &Case) {
    let mut g = c.benchmark_group("assembly_rhs");
    g.measurement_time(Duration::from_secs(2));
    let mut ws = prepared(full);
    g.bench_function("reduced_dynamics", |b| {
        b.iter(|| black_box(eval(full, &mut ws)))
    });
    let (mut sys, y, mut dy) = system_setup(full);
    g.bench_function("system_rhs", |b| {
        b.iter(|| {
            sys.rhs(full.mid.t, black_box(&y), &mut dy).expect("rhs");
            black_box(dy[0])
        })
    });
    let mut ws_t = prepared(tractor);
    g.bench_function("tractor_alone", |b| {
        b.iter(|| black_box(eval(tractor, &mut ws_t)))
    });
    g.finish();
    let mut g = c.benchmark_group("assembly_run");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("seedbed_20s", |b| b.iter(|| black_box(run_20s(full))));
    g.finish();
}

/// Minimum wall time of `f` over repetitions filling about `budget`.
/// With the feature `section-timing`: ns per rhs in each phase of `reduced_dynamics`, the
/// minimum over 40 batches of `n / 40` evaluations (robust on a shared machine).
fn print_phases(case: &Case, ws: &mut Workspace, n: usize) {
    use appell::timing::{Phase, reset, totals};
    let per = (n / 40).max(1);
    let mut best = [f64::INFINITY; Phase::COUNT];
    for _ in 0..40 {
        reset();
        for _ in 0..per {
            black_box(eval(case, ws));
        }
        for (b, t) in best.iter_mut().zip(totals()) {
            *b = b.min(t as f64 / per as f64);
        }
    }
    let sum: f64 = best.iter().sum();
    println!("| phase of reduced_dynamics | ns per rhs | share |\n|---|---|---|");
    for (p, b) in Phase::ALL.iter().zip(best) {
        println!("| {} | {b:.0} | {:.1} % |", p.name(), 100.0 * b / sum);
    }
    println!("| sum (each phase adds one clock read) | {sum:.0} | |");
}

fn min_time(budget: Duration, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    f();
    let once = start.elapsed().as_secs_f64().max(1e-9);
    let reps = ((budget.as_secs_f64() / once) as usize).clamp(5, 1_000_000);
    let batch = ((1e-3 / once) as usize).max(1);
    (0..reps.div_ceil(batch))
        .map(|_| {
            let t = Instant::now();
            for _ in 0..batch {
                f();
            }
            t.elapsed().as_secs_f64() / batch as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn summary(full: &Case, tractor: &Case, flat: &Case) {
    let mut ws = prepared(full);
    let t_rhs = min_time(Duration::from_secs(1), || {
        black_box(eval(full, &mut ws));
    });
    let (mut sys, y, mut dy) = system_setup(full);
    let t_sys = min_time(Duration::from_secs(1), || {
        sys.rhs(full.mid.t, black_box(&y), &mut dy).expect("rhs");
        black_box(dy[0]);
    });
    let mut ws_t = prepared(tractor);
    let t_tractor = min_time(Duration::from_secs(1), || {
        black_box(eval(tractor, &mut ws_t));
    });
    let mut ws_f = prepared(flat);
    let t_flat = min_time(Duration::from_secs(1), || {
        black_box(eval(flat, &mut ws_f));
    });
    let n = run_20s(full);
    let t_run = min_time(Duration::from_secs(15), || {
        run_20s(full);
    });
    let m = &full.assembly.model;
    println!();
    println!(
        "assembly: nq {}, nu {}, constraint rows {}, nv {}, {} force elements",
        m.nq(),
        m.nu(),
        m.n_constraint_rows(),
        m.nv(),
        m.force_elements().len()
    );
    println!("| quantity | value | target |");
    println!("|---|---|---|");
    println!(
        "| rhs, reduced_dynamics, tractor + sower (µs) | {:.2} | ≤ 2 |",
        t_rhs * 1e6
    );
    println!(
        "| rhs, MultibodySystem::rhs, tractor + sower (µs) | {:.2} | |",
        t_sys * 1e6
    );
    println!(
        "| rhs, reduced_dynamics, tractor alone (µs) | {:.2} | |",
        t_tractor * 1e6
    );
    println!(
        "| rhs, reduced_dynamics, tractor + sower on flat ground (µs) | {:.2} | |",
        t_flat * 1e6
    );
    println!("| 20 s on the seedbed, wall (s) | {:.3} | < 0.2 |", t_run);
    println!("| rhs evaluations in the run | {n} | |");
    println!(
        "| rhs share of the run | {:.0} % | |",
        100.0 * n as f64 * t_sys / t_run
    );
}

fn main() {
    let full = case(true, false);
    // `MTA_BENCH_PROFILE=N`: N right-hand sides and nothing else, for a profiler
    // (`valgrind --tool=callgrind --toggle-collect='*reduced_dynamics*'`).
    if let Some(n) = std::env::var("MTA_BENCH_PROFILE")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
    {
        let mut ws = prepared(&full);
        for _ in 0..n {
            black_box(eval(&full, &mut ws));
        }
        if cfg!(feature = "section-timing") {
            print_phases(&full, &mut ws, n);
        }
        return;
    }
    let tractor = case(false, false);
    let mut c = Criterion::default().configure_from_args();
    criterion_benches(&mut c, &full, &tractor);
    c.final_summary();
    // `cargo test --benches` runs this binary without `--bench`: skip the timed summary.
    if std::env::args().any(|a| a == "--bench") {
        let flat = case(true, true);
        summary(&full, &tractor, &flat);
    }
}
