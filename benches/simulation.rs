//! Whole runs of `appell::simulation::simulate` on the reference trees
//! (`tests/data/trees/{chain_5,tree_20,panda}.urdf`) and chains
//! (`tests/data/chains/chain_rev_{8,32}.urdf`), fixed base, passive under gravity, from
//! q_i = 0.5 sin(i + 1), v = 0, for 1 s of simulated time with DOP853 at rtol = atol = 1e-8
//! and 100 samples per second.
//!
//! Criterion groups:
//!
//! | group | what |
//! |---|---|
//! | `sim_rhs/<model>` | one right-hand side `MultibodySystem::rhs` (reduced dynamics + q̇) at the initial state |
//! | `sim_run/<model>` | `simulate` over 1 s with an observer that does nothing |
//! | `sim_csv/<model>` | the same with `mta::csv_out::SimCsv` (energy + CSV formatting) into `io::sink()` |
//!
//! With `--bench`, a summary table follows (own timing, minimum of repeated runs): right-hand
//! side evaluations per run and per second, wall time per simulated second, the cost of one
//! right-hand side (at the run's final state), and the driver's share of the run,
//! `1 − n_rhs · t_rhs / t_run` (everything that is not a right-hand side evaluation: step
//! control, dense output, sampling, the extra evaluation of the model at every sample); the
//! last share also counts the one model evaluation per sample as right-hand side work.
//! `MTA_BENCH_FILTER=<model,...>` restricts the models.

use std::hint::black_box;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use appell::integrate::{OdeSystem, Settings};
use appell::simulation::{Method, MultibodySystem, SimOptions, simulate};
use appell::urdf::{RootJoint, load_urdf};
use appell::{Model, State, Workspace};
use criterion::Criterion;
use mta::csv_out::SimCsv;

const MODELS: [&str; 5] = [
    "trees/chain_5",
    "trees/tree_20",
    "trees/panda",
    "chains/chain_rev_8",
    "chains/chain_rev_32",
];
const T_END: f64 = 1.0;

struct Case {
    name: String,
    model: Model,
    state: State,
}

fn cases() -> Vec<Case> {
    let filter: Option<Vec<String>> = std::env::var("MTA_BENCH_FILTER")
        .ok()
        .map(|f| f.split(',').map(str::to_owned).collect());
    MODELS
        .iter()
        .filter_map(|path| {
            let name = path.rsplit('/').next().unwrap().to_string();
            if let Some(f) = &filter
                && !f.contains(&name)
            {
                return None;
            }
            let file = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("tests/data")
                .join(format!("{path}.urdf"));
            let model = load_urdf(&file, RootJoint::Fixed).expect("reference model");
            let state = State {
                t: 0.0,
                q: (0..model.nq())
                    .map(|i| 0.5 * ((i + 1) as f64).sin())
                    .collect(),
                v: vec![0.0; model.nu()],
            };
            Some(Case { name, model, state })
        })
        .collect()
}

fn options() -> SimOptions {
    SimOptions {
        method: Method::Dop853,
        settings: Settings::default().rtol(1e-8).atol(1e-8),
        sample_rate: Some(100.0),
        switch_partitions: true,
    }
}

fn nothing(_: &Model, _: &Workspace, _: f64, _: &[f64], _: &[f64], _: &[f64]) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

fn run_noop(c: &Case) -> usize {
    let summary = simulate(
        &c.model,
        black_box(&c.state),
        T_END,
        &options(),
        &mut nothing,
    )
    .expect("run");
    black_box(summary.stats.rhs_evals)
}

fn run_csv(c: &Case) -> usize {
    let mut csv = SimCsv::new(&c.model, std::io::sink()).expect("sink");
    let summary =
        simulate(&c.model, black_box(&c.state), T_END, &options(), &mut csv).expect("run");
    csv.finish().expect("sink");
    black_box(summary.stats.rhs_evals)
}

fn rhs_setup(c: &Case) -> (MultibodySystem<'_>, Vec<f64>, Vec<f64>) {
    let sys = MultibodySystem::new(&c.model);
    let mut y = c.state.q.clone();
    y.extend_from_slice(&c.state.v);
    let dy = vec![0.0; y.len()];
    (sys, y, dy)
}

fn criterion_benches(c: &mut Criterion, cases: &[Case]) {
    let mut g = c.benchmark_group("sim_rhs");
    g.measurement_time(Duration::from_secs(2));
    for case in cases {
        let (mut sys, y, mut dy) = rhs_setup(case);
        g.bench_function(&case.name, |b| {
            b.iter(|| {
                sys.rhs(0.0, black_box(&y), &mut dy).unwrap();
                black_box(dy[0])
            })
        });
    }
    g.finish();
    for (group, f) in [
        ("sim_run", run_noop as fn(&Case) -> usize),
        ("sim_csv", run_csv),
    ] {
        let mut g = c.benchmark_group(group);
        g.sample_size(10).measurement_time(Duration::from_secs(3));
        for case in cases {
            g.bench_function(&case.name, |b| b.iter(|| f(case)));
        }
        g.finish();
    }
}

/// Minimum wall time of `f` over repetitions filling about `budget` (the minimum, not the
/// median: on a loaded machine it is the estimate least disturbed by other processes).
fn min_time(budget: Duration, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    f();
    let once = start.elapsed().as_secs_f64().max(1e-9);
    let reps = ((budget.as_secs_f64() / once) as usize).clamp(5, 1_000_000);
    // Batch short calls so that one measurement lasts at least ~1 ms.
    let batch = ((1e-3 / once) as usize).max(1);
    let times: Vec<f64> = (0..reps.div_ceil(batch))
        .map(|_| {
            let t = Instant::now();
            for _ in 0..batch {
                f();
            }
            t.elapsed().as_secs_f64() / batch as f64
        })
        .collect();
    times.into_iter().fold(f64::INFINITY, f64::min)
}

fn summary(cases: &[Case]) {
    println!();
    println!(
        "| model | nq | rhs evals / run | accepted steps | samples | t_rhs (µs) | run, no-op observer (ms) | rhs evals / s | wall per simulated s (ms) | driver share | driver share without sample evaluations | run with CSV observer (ms) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for case in cases {
        let run = simulate(&case.model, &case.state, T_END, &options(), &mut nothing).expect("run");
        let (stats, samples) = (run.stats, run.samples);
        // The right-hand side at the final state of the run (moving, v != 0).
        let (mut sys, _, mut dy) = rhs_setup(case);
        let y = run.y.clone();
        let t_rhs = min_time(Duration::from_millis(500), || {
            sys.rhs(T_END, black_box(&y), &mut dy).unwrap();
            black_box(dy[0]);
        });
        let n = stats.rhs_evals;
        let t_run = min_time(Duration::from_secs(2), || {
            run_noop(case);
        });
        let t_csv = min_time(Duration::from_secs(2), || {
            run_csv(case);
        });
        println!(
            "| {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.3e} | {:.2} | {:.1} % | {:.1} % | {:.2} |",
            case.name,
            case.model.nq(),
            n,
            stats.accepted,
            samples,
            t_rhs * 1e6,
            t_run * 1e3,
            n as f64 / t_run,
            t_run / T_END * 1e3,
            100.0 * (1.0 - n as f64 * t_rhs / t_run),
            100.0 * (1.0 - (n + samples) as f64 * t_rhs / t_run),
            t_csv * 1e3,
        );
    }
}

fn main() {
    let cases = cases();
    let mut c = Criterion::default().configure_from_args();
    criterion_benches(&mut c, &cases);
    c.final_summary();
    // `cargo test --benches` runs this binary without `--bench`: criterion then only checks
    // that every bench runs once; skip the timed summary too.
    if std::env::args().any(|a| a == "--bench") {
        summary(&cases);
    }
}
