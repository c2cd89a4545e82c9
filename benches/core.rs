//! Core dynamics benchmarks, at Pinocchio's benchmark state (`benches/data/pinocchio_inputs.json`,
//! copied from the `inputs` of `/work/shared/bench/pinocchio_bench.sh --json`; see
//! `docs/performance.md`).
//!
//! | group | our call | Pinocchio's nearest call |
//! |---|---|---|
//! | `mass_matrix` | `update_positions` + `crba` (= `mass_matrix`) | `crba(model, data, q)` |
//! | `bias` | `bias(q, v)` (kinematics + RNEA) | `nonLinearEffects(model, data, q, v)` |
//! | `inverse_dynamics` | `inverse_dynamics(q, v, a)` | `rnea(model, data, q, v, a)` |
//! | `forward_dynamics` | `forward_dynamics(q, v, tau)` (kinematics + ABA) | `aba(model, data, q, v, tau)` |
//! | `kinematics` | `update_positions(q)` (poses, Jacobian, world inertias) | `computeJointJacobians(model, data, q)` |
//! | `structural` | `update_kinematics(q, v)` + `update_structural` | — |
//!
//! Group `assembly_core`: the pieces of one reduced right-hand side of the machine-tractor
//! assembly (`mta_models::assembly`, tractor + sower, 17 velocities, 9 constraint rows) on
//! flat ground at its initial state: `positions` (`update_positions`),
//! `velocities_from_pseudo` (positions, $A$, $b$, $G$, $g$, $u$), `update_velocities`,
//! `crba`, `bias_current`, `force_elements` (the model crate's loads alone),
//! `forward_dynamics (tree only)` (the unconstrained tree's ABA at the same $q$, $u$, without
//! constraints or loads: a lower bound for any forward dynamics of this tree) and
//! `reduced_dynamics` (everything). The core's share is `reduced_dynamics` − `force_elements`.
//! The models of the other groups include `assembly_tree`, the same tree written as URDF with
//! one-DOF joints (`benches/data/assembly_tree.urdf`, written by `mta urdf scenarios/assembly-seedbed.toml --one-dof --out benches/data/assembly_tree.urdf`), so
//! that Pinocchio times it too.
//! `MTA_BENCH_PIECES=1` also prints the pieces as a table of minimum times over 1 ms batches
//! (robust on a loaded machine; `cargo bench --bench core -- none` skips criterion's runs).
//!
//! Every call's inputs and outputs go through [`black_box`]. Run with
//! `RUSTFLAGS="-C target-cpu=native" cargo bench --bench core` to match Pinocchio's
//! `-march=native` build. `MTA_BENCH_FILTER=<model,...>` restricts the models.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use appell::urdf::{RootJoint, load_urdf};
use appell::{Model, Workspace, dynamics, kinematics, structural};
use criterion::{BenchmarkGroup, Criterion, SamplingMode, criterion_group, criterion_main};
use serde_json::Value;

/// One benchmark model with its state in our coordinate order.
struct Case {
    name: String,
    model: Model,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau: Vec<f64>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Reorders a vector given in Pinocchio's joint order (`names`) into ours.
fn reorder(model: &Model, names: &[String], x: &[f64]) -> Vec<f64> {
    assert_eq!(names.len(), x.len());
    model
        .q_names()
        .iter()
        .map(|n| {
            let k = names
                .iter()
                .position(|m| m == n)
                .unwrap_or_else(|| panic!("joint {n} missing from the bench inputs"));
            x[k]
        })
        .collect()
}

fn cases() -> Vec<Case> {
    let path = root().join("benches/data/pinocchio_inputs.json");
    let text = std::fs::read_to_string(&path).expect("benches/data/pinocchio_inputs.json");
    let data: Value = serde_json::from_str(&text).expect("valid JSON");
    let filter: Option<Vec<String>> = std::env::var("MTA_BENCH_FILTER")
        .ok()
        .map(|s| s.split(',').map(str::to_owned).collect());
    let vec = |v: &Value| -> Vec<f64> {
        v.as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect()
    };
    let mut out = Vec::new();
    for m in data["models"].as_array().expect("models") {
        let name = m["name"].as_str().expect("name").to_owned();
        if let Some(f) = &filter
            && !f.contains(&name)
        {
            continue;
        }
        let urdf = root().join(Path::new(m["urdf"].as_str().expect("urdf")));
        let model = load_urdf(&urdf, RootJoint::Fixed).expect("URDF loads");
        let names: Vec<String> = m["joint_names"]
            .as_array()
            .expect("joint_names")
            .iter()
            .map(|s| s.as_str().expect("name").to_owned())
            .collect();
        assert_eq!(
            model.nq(),
            names.len(),
            "{name}: nq differs from Pinocchio's"
        );
        let inp = &m["inputs"];
        let outp = &m["outputs"];
        let case = Case {
            q: reorder(&model, &names, &vec(&inp["q"])),
            v: reorder(&model, &names, &vec(&inp["v"])),
            a: reorder(&model, &names, &vec(&inp["a"])),
            tau: reorder(&model, &names, &vec(&inp["tau"])),
            name,
            model,
        };
        check(&case, |k| reorder(&case.model, &names, &vec(&outp[k])));
        out.push(case);
    }
    out
}

/// Our results at the bench state agree with Pinocchio's (`outputs` of its JSON).
fn check(cs: &Case, pin: impl Fn(&str) -> Vec<f64>) {
    let mut ws = Workspace::new(&cs.model);
    let close = |what: &str, ours: &[f64], theirs: &[f64], rtol: f64| {
        let scale = theirs.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
        for (k, (a, b)) in ours.iter().zip(theirs).enumerate() {
            assert!(
                (a - b).abs() <= rtol * scale,
                "{}: {what}[{k}] = {a}, Pinocchio {b}",
                cs.name
            );
        }
    };
    let m = dynamics::mass_matrix(&cs.model, &mut ws, &cs.q).expect("mass matrix");
    let diag: Vec<f64> = (0..cs.model.nu()).map(|k| m[(k, k)]).collect();
    close("M_diag", &diag, &pin("M_diag"), 1e-9);
    let h = dynamics::bias(&cs.model, &mut ws, &cs.q, &cs.v).expect("bias");
    close("nle", h.as_slice(), &pin("nonLinearEffects"), 1e-9);
    let t = dynamics::inverse_dynamics(&cs.model, &mut ws, &cs.q, &cs.v, &cs.a).expect("rnea");
    close("rnea", t.as_slice(), &pin("rnea"), 1e-9);
    // ABA at the wide-limit states is ill-conditioned: a looser tolerance.
    let a = dynamics::forward_dynamics(&cs.model, &mut ws, &cs.q, &cs.v, &cs.tau).expect("aba");
    close("aba", a.as_slice(), &pin("aba"), 1e-6);
}

fn configure(g: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    // Equal-length samples, like Pinocchio's N back-to-back calls per measurement.
    // MTA_BENCH_QUICK=1: many short samples (a robust min on a loaded machine), for A/B
    // comparisons during optimisation.
    let quick = std::env::var_os("MTA_BENCH_QUICK").is_some();
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(if quick { 100 } else { 20 })
        .warm_up_time(Duration::from_millis(if quick { 100 } else { 500 }))
        .measurement_time(Duration::from_millis(if quick { 300 } else { 2000 }));
}

fn bench_core(c: &mut Criterion) {
    let cases = cases();

    let mut g = c.benchmark_group("mass_matrix");
    configure(&mut g);
    for cs in &cases {
        let mut ws = Workspace::new(&cs.model);
        g.bench_function(&cs.name, |b| {
            b.iter(|| {
                let m = dynamics::mass_matrix(black_box(&cs.model), &mut ws, black_box(&cs.q))
                    .expect("mass matrix");
                black_box(m);
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("forward_dynamics");
    configure(&mut g);
    for cs in &cases {
        let mut ws = Workspace::new(&cs.model);
        g.bench_function(&cs.name, |b| {
            b.iter(|| {
                let r = dynamics::forward_dynamics(
                    black_box(&cs.model),
                    &mut ws,
                    black_box(&cs.q),
                    black_box(&cs.v),
                    black_box(&cs.tau),
                )
                .expect("forward dynamics");
                black_box(r);
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("bias");
    configure(&mut g);
    for cs in &cases {
        let mut ws = Workspace::new(&cs.model);
        g.bench_function(&cs.name, |b| {
            b.iter(|| {
                let r = dynamics::bias(
                    black_box(&cs.model),
                    &mut ws,
                    black_box(&cs.q),
                    black_box(&cs.v),
                )
                .expect("bias");
                black_box(r);
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("inverse_dynamics");
    configure(&mut g);
    for cs in &cases {
        let mut ws = Workspace::new(&cs.model);
        g.bench_function(&cs.name, |b| {
            b.iter(|| {
                let r = dynamics::inverse_dynamics(
                    black_box(&cs.model),
                    &mut ws,
                    black_box(&cs.q),
                    black_box(&cs.v),
                    black_box(&cs.a),
                )
                .expect("inverse dynamics");
                black_box(r);
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("kinematics");
    configure(&mut g);
    for cs in &cases {
        let mut ws = Workspace::new(&cs.model);
        g.bench_function(&cs.name, |b| {
            b.iter(|| {
                kinematics::update_positions(black_box(&cs.model), &mut ws, black_box(&cs.q))
                    .expect("positions");
                black_box(ws.joint_jacobian());
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("structural");
    configure(&mut g);
    for cs in &cases {
        let mut ws = Workspace::new(&cs.model);
        g.bench_function(&cs.name, |b| {
            b.iter(|| {
                kinematics::update_kinematics(
                    black_box(&cs.model),
                    &mut ws,
                    black_box(&cs.q),
                    black_box(&cs.v),
                )
                .expect("kinematics");
                structural::update_structural(&cs.model, &mut ws);
                black_box(&ws);
            })
        });
    }
    g.finish();
}

/// The pieces of the assembly's reduced right-hand side (see the module docs).
fn bench_assembly_core(c: &mut Criterion) {
    use appell::reduced::{choose_partition, reduced_dynamics, velocities_from_pseudo};
    use mta_models::assembly::{Assembly, AssemblyConfig};
    use mta_models::params::{SowerParams, TractorParams};
    use mta_models::terrain::Flat;
    use std::sync::Arc;

    let config = AssemblyConfig {
        tractor: TractorParams::khtz_242k(),
        sower: Some(SowerParams::vega_8_profi()),
        speed: 2.8,
    };
    let field = Arc::new(Flat::new(0.0));
    let asm = Assembly::build(&config, field.clone()).expect("assembly");
    let s = asm.initial_state(&*field).expect("initial state");
    let m = &asm.model;
    let (t, q, v) = (s.t, s.q.as_slice(), s.v.as_slice());
    let mut ws = Workspace::new(m);
    choose_partition(m, &mut ws, t, q).expect("partition");
    reduced_dynamics(m, &mut ws, t, q, v, None).expect("rhs");
    let u = ws.u_full().as_slice().to_vec();

    if std::env::var_os("MTA_BENCH_PIECES").is_some() {
        pieces_table(m, &mut ws, t, q, v, &u);
    }
    let mut g = c.benchmark_group("assembly_core");
    configure(&mut g);
    g.bench_function("positions", |b| {
        b.iter(|| kinematics::update_positions(m, &mut ws, black_box(q)).expect("positions"))
    });
    g.bench_function("velocities_from_pseudo", |b| {
        b.iter(|| velocities_from_pseudo(m, &mut ws, t, black_box(q), black_box(v)).expect("u"))
    });
    g.bench_function("update_velocities", |b| {
        b.iter(|| kinematics::update_velocities(m, &mut ws, black_box(&u)).expect("velocities"))
    });
    g.bench_function("crba", |b| {
        b.iter(|| black_box(dynamics::crba(m, &mut ws)[(0, 0)]))
    });
    g.bench_function("bias_current", |b| {
        b.iter(|| black_box(dynamics::bias_current(m, &mut ws)[0]))
    });
    let mut tau = vec![0.0; m.nu()];
    g.bench_function("force_elements", |b| {
        b.iter(|| {
            ws.clear_external_forces();
            tau.fill(0.0);
            for f in m.force_elements() {
                f.apply(m, &mut ws, t, black_box(q), black_box(&u), &mut tau)
                    .expect("force");
            }
            black_box(tau[0])
        })
    });
    g.bench_function("reduced_dynamics", |b| {
        b.iter(|| {
            black_box(
                reduced_dynamics(m, &mut ws, t, black_box(q), black_box(v), None).expect("rhs")[0],
            )
        })
    });
    g.finish();
}

/// Minimum wall time of `f` (s) over 1 ms batches filling about 0.5 s: robust on a loaded
/// machine, for A/B comparisons of the pieces.
fn min_time(mut f: impl FnMut()) -> f64 {
    let start = std::time::Instant::now();
    f();
    let once = start.elapsed().as_secs_f64().max(1e-9);
    let batch = ((1e-3 / once) as usize).max(1);
    (0..500)
        .map(|_| {
            let t = std::time::Instant::now();
            for _ in 0..batch {
                f();
            }
            t.elapsed().as_secs_f64() / batch as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// `MTA_BENCH_PIECES=1`: the `assembly_core` pieces by [`min_time`], as a table.
fn pieces_table(m: &Model, ws: &mut Workspace, t: f64, q: &[f64], v: &[f64], u: &[f64]) {
    use appell::reduced::{reduced_dynamics, velocities_from_pseudo};
    let mut tau = vec![0.0; m.nu()];
    let zero = vec![0.0; m.nu()];
    let rows: [(&str, f64); 8] = [
        (
            "positions",
            min_time(|| kinematics::update_positions(m, ws, black_box(q)).expect("q")),
        ),
        (
            "velocities_from_pseudo",
            min_time(|| velocities_from_pseudo(m, ws, t, black_box(q), black_box(v)).expect("u")),
        ),
        (
            "update_velocities",
            min_time(|| kinematics::update_velocities(m, ws, black_box(u)).expect("u")),
        ),
        (
            "crba",
            min_time(|| {
                black_box(dynamics::crba(m, ws)[(0, 0)]);
            }),
        ),
        (
            "bias_current",
            min_time(|| {
                black_box(dynamics::bias_current(m, ws)[0]);
            }),
        ),
        (
            "force_elements",
            min_time(|| {
                ws.clear_external_forces();
                tau.fill(0.0);
                for f in m.force_elements() {
                    f.apply(m, ws, t, black_box(q), black_box(u), &mut tau)
                        .expect("force");
                }
                black_box(tau[0]);
            }),
        ),
        (
            // The tree alone: ABA at the run's joint velocities, no constraints, no loads.
            "forward_dynamics (tree only)",
            min_time(|| {
                ws.clear_external_forces();
                black_box(
                    dynamics::forward_dynamics(m, ws, black_box(q), black_box(u), &zero)
                        .expect("aba")[0],
                );
            }),
        ),
        (
            "reduced_dynamics",
            min_time(|| {
                black_box(
                    reduced_dynamics(m, ws, t, black_box(q), black_box(v), None).expect("rhs")[0],
                );
            }),
        ),
    ];
    println!(
        "assembly: nu {}, constraint rows {}, nv {}, bodies {}, {} force elements",
        m.nu(),
        m.n_constraint_rows(),
        m.nv(),
        m.n_bodies(),
        m.force_elements().len()
    );
    println!("| assembly_core piece | min (ns) |");
    println!("|---|---|");
    for (name, x) in rows {
        println!("| {name} | {:.0} |", x * 1e9);
    }
    println!(
        "| core = reduced_dynamics - force_elements | {:.0} |",
        (rows[7].1 - rows[5].1) * 1e9
    );
}

criterion_group!(benches, bench_core, bench_assembly_core);
criterion_main!(benches);
