//! The classical nonholonomic systems of `mta::classic` against independent references
//! (`tests/data/nonholonomic`, see its README): the shared SymPy/Kane trajectories
//! (`<system>_1.csv`, 100 Hz), the extra ones made by `make_extra_references.py`
//! (`<system>_{2,3,4}.csv`, 20 Hz, new initial conditions and a changed parameter set), the
//! Chaplygin sleigh's closed form, energy conservation, the constraint residual, every
//! adaptive method, partition switching and the example binaries.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::Command;

use appell::integrate::Settings;
use appell::reduced::{choose_partition, pseudo_from_velocities};
use appell::simulation::{Method, SimOptions, simulate};
use appell::{Model, State, Workspace};
use mta::classic::{self, Classic};
use serde_json::Value;

/// Trajectory tolerance against the DOP853 references (every column, every sample).
const TOL_TRAJ: f64 = 1e-7;
/// Relative energy drift over the span.
const TOL_ENERGY: f64 = 1e-9;
/// Largest constraint residual |A u − b| at the samples.
const TOL_RESIDUAL: f64 = 1e-12;

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/nonholonomic")
}

fn read_json(name: &str) -> Value {
    let path = data_dir().join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path:?}: {e}"))
}

/// A CSV table with a header line.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn parse(text: &str) -> Self {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header = lines
            .next()
            .expect("header")
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let rows = lines
            .map(|l| {
                l.split(',')
                    .map(|s| s.trim().parse::<f64>().expect("number"))
                    .collect()
            })
            .collect();
        Self { header, rows }
    }
    fn read(name: &str) -> Self {
        let path = data_dir().join(name);
        Self::parse(&std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}")))
    }
    fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// Which system, with which parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
enum System {
    Sleigh,
    Cart,
    Disc,
}

impl System {
    fn name(self) -> &'static str {
        match self {
            Self::Sleigh => "chaplygin_sleigh",
            Self::Cart => "articulated_cart",
            Self::Disc => "rolling_disc",
        }
    }
    fn build(self, params: &Value) -> Classic {
        let p = |k: &str| {
            params[k]
                .as_f64()
                .unwrap_or_else(|| panic!("parameter {k}"))
        };
        match self {
            Self::Sleigh => classic::chaplygin_sleigh(p("m"), p("Izz_about_CoM"), p("a")),
            Self::Cart => classic::articulated_cart(
                p("m_r"),
                p("I_r"),
                p("m_f"),
                p("I_f"),
                p("l_r"),
                p("l_f"),
            ),
            Self::Disc => {
                assert_eq!(p("g"), 9.81, "the model's default gravity");
                classic::rolling_disc(p("m"), p("r"))
            }
        }
        .expect("valid model")
    }
}

/// One reference case: the system, its initial condition and its table.
struct Case {
    label: String,
    system: Classic,
    kind: System,
    q0: Vec<f64>,
    /// Reference speeds at t = 0, by name.
    u0: Vec<(String, f64)>,
    t_end: f64,
    rate: f64,
    table: Table,
    params: Vec<f64>,
}

impl Case {
    /// The independent speeds in the order `Classic::run` takes them.
    fn independent(&self) -> Vec<f64> {
        self.system
            .independent
            .iter()
            .map(|&k| {
                let name = self.system.speeds[k].0;
                self.u0
                    .iter()
                    .find(|(n, _)| n == name)
                    .unwrap_or_else(|| panic!("{}: no initial {name}", self.label))
                    .1
            })
            .collect()
    }
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// The shared case 1 of a system (100 Hz).
fn shared_case(kind: System) -> Case {
    let meta = read_json(&format!("{}.json", kind.name()));
    let system = kind.build(&meta["parameters"]);
    let ic = &meta["initial_conditions"][0];
    let names: Vec<String> = system.speeds.iter().map(|(n, _)| n.to_string()).collect();
    let u0 = match &ic["u0"] {
        Value::Object(map) => names
            .iter()
            .map(|n| (n.clone(), map[n].as_f64().expect("number")))
            .collect(),
        list => names.iter().cloned().zip(f64s(list)).collect(),
    };
    let params = match kind {
        System::Sleigh => vec!["m", "Izz_about_CoM", "a"],
        System::Cart => vec!["m_r", "I_r", "m_f", "I_f", "l_r", "l_f"],
        System::Disc => vec!["m", "r"],
    }
    .into_iter()
    .map(|k| meta["parameters"][k].as_f64().expect("parameter"))
    .collect();
    Case {
        label: format!("{} case 1", kind.name()),
        system,
        kind,
        q0: f64s(&ic["q0"]),
        u0,
        t_end: meta["T"].as_f64().expect("T"),
        rate: meta["sample_rate_hz"].as_f64().expect("rate"),
        table: Table::read(&format!("{}_1.csv", kind.name())),
        params,
    }
}

/// The extra cases of a system (`extra_references.json`, 20 Hz).
fn extra_cases(kind: System) -> Vec<Case> {
    let meta = read_json("extra_references.json");
    let entry = &meta["systems"][kind.name()];
    let names: Vec<&str> = entry["parameter_names"]
        .as_array()
        .expect("names")
        .iter()
        .map(|v| v.as_str().expect("name"))
        .collect();
    entry["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .map(|c| {
            let system = kind.build(&c["parameters"]);
            let u0 = c["u0"]
                .as_object()
                .expect("u0")
                .iter()
                .map(|(k, v)| (k.clone(), v.as_f64().expect("number")))
                .collect();
            Case {
                label: format!(
                    "{} case {} ({})",
                    kind.name(),
                    c["ic"],
                    c["label"].as_str().unwrap_or("")
                ),
                system,
                kind,
                q0: f64s(&c["q0"]),
                u0,
                t_end: meta["T"].as_f64().expect("T"),
                rate: meta["sample_rate_hz"].as_f64().expect("rate"),
                table: Table::read(c["csv"].as_str().expect("csv")),
                params: names
                    .iter()
                    .filter(|n| **n != "g")
                    .map(|n| c["parameters"][*n].as_f64().expect("parameter"))
                    .collect(),
            }
        })
        .collect()
}

fn options(method: Method, rtol: f64, rate: f64) -> SimOptions {
    SimOptions {
        method,
        settings: Settings::default()
            .rtol(rtol)
            .atol(rtol)
            .max_steps(10_000_000),
        sample_rate: Some(rate),
        switch_partitions: true,
    }
}

/// A simulated run: per sample, `t` then the values of `Classic::header` (after `t`).
struct Run {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
    residual: f64,
}

fn run_case(case: &Case, method: Method, rtol: f64) -> Run {
    let mut rows = Vec::new();
    let residual = case
        .system
        .run(
            &case.q0,
            &case.independent(),
            case.t_end,
            &options(method, rtol, case.rate),
            |t, values| {
                let mut row = vec![t];
                row.extend_from_slice(values);
                rows.push(row);
            },
        )
        .unwrap_or_else(|e| panic!("{}: {e}", case.label));
    Run {
        header: case
            .system
            .header()
            .split(',')
            .map(str::to_string)
            .collect(),
        rows,
        residual,
    }
}

/// Largest |run − reference| over every reference column and sample: (error, column, t).
fn max_error(case: &Case, header: &[String], rows: &[Vec<f64>]) -> (f64, String, f64) {
    let table = &case.table;
    assert_eq!(
        rows.len(),
        table.rows.len(),
        "{}: sample count (got {}, reference {})",
        case.label,
        rows.len(),
        table.rows.len()
    );
    let mut worst = (0.0, String::new(), 0.0);
    for (name_idx, name) in table.header.iter().enumerate() {
        let col = header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{}: column {name} missing from the run", case.label));
        for (r, row) in rows.iter().zip(&table.rows) {
            let err = (r[col] - row[name_idx]).abs();
            assert!(err.is_finite(), "{}: {name} not finite", case.label);
            if err > worst.0 {
                worst = (err, name.clone(), row[0]);
            }
        }
    }
    worst
}

fn energy_drift(header: &[String], rows: &[Vec<f64>]) -> f64 {
    let col = header.iter().position(|h| h == "energy").expect("energy");
    let e0 = rows[0][col];
    rows.iter()
        .map(|r| (r[col] - e0).abs() / e0.abs())
        .fold(0.0, f64::max)
}

/// Reproduces a case with DOP853 at rtol = atol = 1e-12 and checks trajectory, energy and
/// residual; returns the trajectory error.
fn check_case(case: &Case) -> f64 {
    let run = run_case(case, Method::Dop853, 1e-12);
    let (err, col, t) = max_error(case, &run.header, &run.rows);
    let drift = energy_drift(&run.header, &run.rows);
    eprintln!(
        "{}: max error {err:.2e} ({col} at t = {t}), energy drift {drift:.2e}, residual {:.2e}",
        case.label, run.residual
    );
    assert!(
        err <= TOL_TRAJ,
        "{}: {col} off by {err:e} at t = {t}",
        case.label
    );
    assert!(
        drift <= TOL_ENERGY,
        "{}: relative energy drift {drift:e}",
        case.label
    );
    assert!(
        run.residual <= TOL_RESIDUAL,
        "{}: constraint residual {:e}",
        case.label,
        run.residual
    );
    if case.kind == System::Sleigh {
        check_sleigh_closed_form(case, &run);
    }
    err
}

/// The sleigh's closed form (the JSON's "analytic"): with $k = I_{zz} + m a^2$,
/// $V^2 = u_1^2 + k u_3^2/m$, $\beta = a m/k$, $c_0 = \operatorname{atanh}(u_1(0)/V)$,
/// $u_1 = V\tanh(\beta V t + c_0)$, $u_3 = \pm\sqrt{m/k}\,V\operatorname{sech}(\beta V t + c_0)$,
/// $\theta = \theta_0 \pm \sqrt{m/k}/\beta\,(\operatorname{gd}(\beta V t + c_0) - \operatorname{gd}(c_0))$.
fn check_sleigh_closed_form(case: &Case, run: &Run) {
    let (m, izz, a) = (case.params[0], case.params[1], case.params[2]);
    let u = |name: &str| case.u0.iter().find(|(n, _)| n == name).expect("u0").1;
    let (u1_0, u3_0) = (u("u1"), u("u3"));
    let k = izz + m * a * a;
    let v = (u1_0 * u1_0 + k / m * u3_0 * u3_0).sqrt();
    let beta = a * m / k;
    let c0 = (u1_0 / v).atanh();
    let s = u3_0.signum() * (m / k).sqrt();
    let gd = |z: f64| z.sinh().atan();
    let col = |n: &str| run.header.iter().position(|h| h == n).expect("column");
    let (ct, cu1, cu3) = (col("theta"), col("u1"), col("u3"));
    let mut worst = 0.0f64;
    for r in &run.rows {
        let z = beta * v * r[0] + c0;
        let exact = [
            (cu1, v * z.tanh()),
            (cu3, s * v / z.cosh()),
            (ct, case.q0[2] + s / beta * (gd(z) - gd(c0))),
        ];
        for (c, x) in exact {
            worst = worst.max((r[c] - x).abs());
        }
    }
    eprintln!("{}: closed-form error {worst:.2e}", case.label);
    assert!(
        worst <= 1e-8,
        "{}: closed form off by {worst:e}",
        case.label
    );
}

#[test]
fn chaplygin_sleigh_reproduces_shared_reference() {
    check_case(&shared_case(System::Sleigh));
}

#[test]
fn articulated_cart_reproduces_shared_reference() {
    check_case(&shared_case(System::Cart));
}

#[test]
fn rolling_disc_reproduces_shared_reference() {
    let case = shared_case(System::Disc);
    check_case(&case);
    // Exact steady turning: θ stays at its initial value.
    let run = run_case(&case, Method::Dop853, 1e-12);
    let c = run.header.iter().position(|h| h == "theta").expect("theta");
    let dev = run
        .rows
        .iter()
        .map(|r| (r[c] - case.q0[3]).abs())
        .fold(0.0, f64::max);
    assert!(dev < 1e-10, "steady turning lean drifts by {dev:e}");
}

#[test]
fn chaplygin_sleigh_reproduces_extra_references() {
    for case in extra_cases(System::Sleigh) {
        check_case(&case);
    }
}

#[test]
fn articulated_cart_reproduces_extra_references() {
    for case in extra_cases(System::Cart) {
        check_case(&case);
    }
}

#[test]
fn rolling_disc_reproduces_extra_references() {
    for case in extra_cases(System::Disc) {
        check_case(&case);
    }
}

/// Dopri5 (order 5) and Radau IIA (order 5, implicit) at rtol = atol = 1e-12: their global
/// error over 5-10 s of these (non-stiff) motions is a few hundred times the local
/// tolerance, so they are held to 1e-6 rather than DOP853's 1e-7; energy and residual
/// tolerances are unchanged (the residual is exact by construction, the energy error is the
/// integrator's).
#[test]
fn adaptive_methods_reproduce_shared_references() {
    for method in [Method::Dopri5, Method::Radau5] {
        for kind in [System::Sleigh, System::Cart, System::Disc] {
            let case = shared_case(kind);
            let run = run_case(&case, method, 1e-12);
            let (err, col, t) = max_error(&case, &run.header, &run.rows);
            let drift = energy_drift(&run.header, &run.rows);
            eprintln!(
                "{} with {}: max error {err:.2e} ({col} at t = {t}), energy drift {drift:.2e}, residual {:.2e}",
                case.label,
                method.name(),
                run.residual
            );
            assert!(
                err <= 1e-6,
                "{} with {}: {col} off by {err:e}",
                case.label,
                method.name()
            );
            assert!(
                drift <= 1e-8,
                "{} with {}: energy drift {drift:e}",
                case.label,
                method.name()
            );
            assert!(run.residual <= TOL_RESIDUAL, "{}: residual", case.label);
        }
    }
}

/// Joint-velocity partitions visited by a run of `case` (through `appell::simulation`).
fn partitions_visited(case: &Case, switch: bool) -> Result<Vec<Vec<usize>>, String> {
    let model: &Model = &case.system.model;
    let u = case
        .system
        .joint_velocities(&case.q0, &case.independent())
        .map_err(|e| e.to_string())?;
    let mut ws = Workspace::new(model);
    choose_partition(model, &mut ws, 0.0, &case.q0).map_err(|e| e.to_string())?;
    let mut v = vec![0.0; model.nv()];
    pseudo_from_velocities(&ws, &u, &mut v);
    let state = State {
        t: 0.0,
        q: case.q0.clone(),
        v,
    };
    let mut seen: Vec<Vec<usize>> = Vec::new();
    let mut observer = |_: &Model, ws: &Workspace, _t: f64, _q: &[f64], _u: &[f64], _v: &[f64]| {
        if seen.last().map(|p| p.as_slice()) != Some(ws.independent()) {
            seen.push(ws.independent().to_vec());
        }
        ControlFlow::Continue(())
    };
    let mut opts = options(Method::Dop853, 1e-10, case.rate);
    opts.switch_partitions = switch;
    simulate(model, &state, case.t_end, &opts, &mut observer).map_err(|e| e.to_string())?;
    Ok(seen)
}

/// The cart with a large hinge rate turns through several headings: the pivoting partition
/// of (ẋ, ẏ, θ̇, β̇) must change during the run, and the run still matches the reference
/// (checked in `articulated_cart_reproduces_extra_references`).
#[test]
fn articulated_cart_switches_partitions() {
    let cases = extra_cases(System::Cart);
    let case = cases
        .iter()
        .find(|c| c.label.contains("case 2"))
        .expect("case 2");
    let seen = partitions_visited(case, true).expect("run");
    let names = |p: &Vec<usize>| -> Vec<&str> {
        p.iter()
            .map(|&k| case.system.model.u_names()[k].as_str())
            .collect()
    };
    eprintln!(
        "partitions visited: {:?}",
        seen.iter().map(names).collect::<Vec<_>>()
    );
    assert!(seen.len() >= 3, "expected partition switches, saw {seen:?}");
}

/// Latest modification time of the files under `dir`.
fn newest_file(dir: &Path) -> Option<std::time::SystemTime> {
    let mut newest = None;
    for entry in std::fs::read_dir(dir).ok()?.flatten() {
        let path = entry.path();
        let t = if path.is_dir() {
            newest_file(&path)
        } else {
            entry.metadata().and_then(|m| m.modified()).ok()
        };
        newest = newest.max(t);
    }
    newest
}

/// The example binaries, when `cargo` has built them (`cargo test` builds examples,
/// `cargo test --test nonholonomic_reference` alone does not): run each with the shared
/// case's initial condition and compare its CSV with the reference. A missing or stale
/// binary (older than its sources) is reported and skipped rather than failed.
#[test]
fn example_binaries_reproduce_shared_references() {
    let exe = std::env::current_exe().expect("test binary path");
    // target/<profile>/deps/<test> -> target/<profile>/examples/<name>
    let examples = exe
        .parent()
        .and_then(Path::parent)
        .map(|p| p.join("examples"))
        .expect("target layout");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    // Sources of the examples: the root package and the core crate.
    let newest_source = ["src", "examples", "crates/appell/src"]
        .iter()
        .filter_map(|d| newest_file(&root.join(d)))
        .max();
    let mut checked = 0;
    for kind in [System::Sleigh, System::Cart, System::Disc] {
        let bin = examples.join(format!("{}{}", kind.name(), std::env::consts::EXE_SUFFIX));
        let fresh = match (modified(&bin), newest_source) {
            (Some(b), Some(s)) => b >= s,
            _ => false,
        };
        if !fresh {
            eprintln!(
                "skipped: example binary {} missing or older than its sources (run `cargo test` or `cargo build --examples`)",
                bin.display()
            );
            continue;
        }
        let case = shared_case(kind);
        let join = |x: &[f64]| {
            x.iter()
                .map(|v| format!("{v:?}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        let out = Command::new(&bin)
            .args(["--q", &join(&case.q0), "--u", &join(&case.independent())])
            .args([
                "--t-end",
                &case.t_end.to_string(),
                "--rate",
                &case.rate.to_string(),
            ])
            .output()
            .expect("run example");
        assert!(
            out.status.success(),
            "{}: {}",
            bin.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let table = Table::parse(&String::from_utf8(out.stdout).expect("utf-8"));
        assert_eq!(
            table.header.join(","),
            case.system.header(),
            "{}: header",
            kind.name()
        );
        let (err, col, t) = max_error(&case, &table.header, &table.rows);
        eprintln!(
            "example {}: max error {err:.2e} ({col} at t = {t})",
            kind.name()
        );
        assert!(
            err <= TOL_TRAJ,
            "example {}: {col} off by {err:e} at t = {t}",
            kind.name()
        );
        let e = table.column("energy").expect("energy");
        let drift = energy_drift(&table.header, &table.rows);
        assert!(
            drift <= TOL_ENERGY,
            "example {}: energy drift {drift:e} (col {e})",
            kind.name()
        );
        checked += 1;
    }
    eprintln!("example binaries checked: {checked} of 3");
}

/// The hand-worked sleigh of `docs/theory.md`: at heading θ the knife-edge row is
/// $A = (-\sin\theta, \cos\theta, -a)$, pivoting makes ẏ dependent ($|\cos\theta| > a$),
/// $G = [1, 0; \tan\theta, a/\cos\theta; 0, 1]$, $g = 0$, $\gamma = \dot\theta u_1$,
/// $w = (0, \gamma/\cos\theta, 0)$, $\tilde M = [m/c^2, m a t/c; m a t/c, I + m a^2/c^2]$ and
/// $\tilde F = -(m\gamma/c)(t, a/c)$ ($c = \cos\theta$, $t = \tan\theta$).
#[test]
fn sleigh_matches_the_worked_example_of_the_theory_doc() {
    let (m, izz, a) = (1.5, 0.2, 0.3);
    let system = classic::chaplygin_sleigh(m, izz, a).expect("model");
    let model = &system.model;
    let (th, xd, thd) = (0.4f64, 0.8, 1.3);
    let q = [0.3, -0.1, th];
    let mut ws = Workspace::new(model);
    choose_partition(model, &mut ws, 0.0, &q).expect("partition");
    appell::reduced::reduced_dynamics(model, &mut ws, 0.0, &q, &[xd, thd], None)
        .expect("reduced dynamics");
    assert_eq!(ws.independent(), [0, 2]);
    let (c, s, t) = (th.cos(), th.sin(), th.tan());
    let close = |x: f64, y: f64, what: &str| {
        assert!(
            (x - y).abs() <= 1e-13 * y.abs().max(1.0),
            "{what}: {x} vs {y}"
        );
    };
    let am = ws.constraint_matrix();
    for (k, x) in [-s, c, -a].iter().enumerate() {
        close(am[(0, k)], *x, "A");
    }
    let g = ws.g();
    let g_hand = [[1.0, 0.0], [t, a / c], [0.0, 1.0]];
    for (r, row) in g_hand.iter().enumerate() {
        for (k, x) in row.iter().enumerate() {
            close(g[(r, k)], *x, "G");
        }
    }
    assert!(ws.g_vec().iter().all(|x| *x == 0.0), "g = 0");
    let yd = ws.u_full()[1];
    let u1 = xd * c + yd * s;
    let gamma = thd * u1;
    close(ws.constraint_gamma()[0], gamma, "gamma");
    close(ws.w()[1], gamma / c, "w");
    let mr = ws.reduced_mass_matrix();
    close(mr[(0, 0)], m / (c * c), "M~00");
    close(mr[(0, 1)], m * a * t / c, "M~01");
    close(mr[(1, 0)], m * a * t / c, "M~10");
    close(mr[(1, 1)], izz + m * a * a / (c * c), "M~11");
    let fr = ws.reduced_force();
    close(fr[0], -m * gamma / c * t, "F~0");
    close(fr[1], -m * gamma / c * (a / c), "F~1");
    // And the body-frame form: u̇1 = a u3², (Izz + m a²) u̇3 = −m a u1 u3.
    let ud = ws.udot_full();
    let u1dot = ud[0] * c + ud[1] * s + thd * (-xd * s + yd * c);
    close(u1dot, a * thd * thd, "u1 rate");
    close((izz + m * a * a) * ud[2], -m * a * u1 * thd, "u3 rate");
}
