//! Passive motion of two reference trees under gravity against Pinocchio + SciPy DOP853
//! (`tests/data/sim/`, copied from the shared reference set: Pinocchio's forward dynamics
//! integrated at rtol = atol = 1e-12, sampled at t = k/100 s for 2 s; the initial states are
//! the `state_json` of the `.json` beside each CSV, the models `tests/data/trees/*.urdf`).
//!
//! Every column (`t`, `q.<joint>`, `v.<joint>`, `energy`) of every sample must agree within
//! 1e-7 absolute, columns matched by **name**; the energy drift of our run must stay below
//! 1e-9 relative. Two routes: the library (`appell::simulation::simulate` with
//! `mta::csv_out::SimCsv` writing into memory) and the command-line tool
//! (`mta simulate MODEL --state STATE --t-end 2 --rtol 1e-11`).
//!
//! At the tool's default tolerance (rtol = atol = 1e-10) `q` and `v` stay within 1e-7 but
//! the energy *at samples between steps* does not quite: DOP853's dense output is of order 7
//! against the order-8 steps, and on `chain_5_sim0` (speeds up to 19 rad/s, E = 394 J) it
//! deviates by up to 2.0e-7 J (5e-10 relative) at 4 of 201 samples, while at the step points
//! the drift is 1.2e-8 J. So the strict all-columns check runs at rtol 1e-11 (worst energy
//! error 3e-8 J), and the defaults are checked with `q`, `v` within 1e-7 and the energy
//! within 1e-9 relative, the reference README's criterion ("only its drift matters").
//!
//! Run with `--nocapture` to see the worst error per column kind.

use std::path::{Path, PathBuf};
use std::process::Command;

use appell::simulation::{SimOptions, simulate};
use appell::urdf::{RootJoint, load_urdf};
use mta::csv_out::SimCsv;
use mta::state_file::StateFile;

const CASES: [(&str, &str); 2] = [("chain_5", "chain_5_sim0"), ("tree_5", "tree_5_sim1")];
const TOL: f64 = 1e-7;
const DRIFT: f64 = 1e-9;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// A parsed CSV: header and rows, every row checked to have the header's length.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn parse_csv(text: &str, what: &str) -> Table {
    assert!(text.ends_with('\n'), "{what}: last line incomplete");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap_or_else(|| panic!("{what}: empty"))
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .enumerate()
        .map(|(i, l)| {
            let row: Vec<f64> = l
                .split(',')
                .map(|c| {
                    c.parse()
                        .unwrap_or_else(|e| panic!("{what}: row {i}: {c:?}: {e}"))
                })
                .collect();
            assert_eq!(row.len(), header.len(), "{what}: row {i} incomplete");
            row
        })
        .collect();
    Table { header, rows }
}

impl Table {
    fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// The reference state as a state file (`{"q": ..., "v": ...}`).
fn state_json(case: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(data().join(format!("sim/{case}.json"))).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["state_json"].clone()
}

/// Compares `ours` with the reference; returns the worst errors (q, v, energy) and the
/// energy drift of `ours`.
fn compare(case: &str, route: &str, ours: &Table, energy_tol: f64) -> ([f64; 3], f64) {
    let reference = parse_csv(
        &std::fs::read_to_string(data().join(format!("sim/{case}.csv"))).unwrap(),
        case,
    );
    let mut want_header = reference.header.clone();
    let mut got_header = ours.header.clone();
    want_header.sort();
    got_header.sort();
    assert_eq!(got_header, want_header, "{case} ({route}): columns differ");
    assert_eq!(ours.header[0], "t");
    assert_eq!(ours.header.last().unwrap(), "energy");
    assert_eq!(
        ours.rows.len(),
        reference.rows.len(),
        "{case} ({route}): number of samples"
    );
    assert_eq!(ours.rows.len(), 201);
    let mut worst = [0.0f64; 3];
    let mut failures = Vec::new();
    for (k, (got, want)) in ours.rows.iter().zip(&reference.rows).enumerate() {
        // Sample times are exactly k/100.
        assert_eq!(got[0], k as f64 / 100.0, "{case} ({route}): t of row {k}");
        for (j, name) in ours.header.iter().enumerate() {
            let r = reference.column(name).unwrap();
            let err = (got[j] - want[r]).abs();
            let slot = match name.as_bytes()[0] {
                b'q' => 0,
                b'v' => 1,
                b'e' => 2,
                _ => {
                    assert_eq!(got[j], want[r], "{case}: {name} at row {k}");
                    continue;
                }
            };
            worst[slot] = worst[slot].max(err);
            let tol = if slot == 2 { energy_tol } else { TOL };
            if err.is_nan() || err > tol {
                failures.push(format!(
                    "t = {}: {name} = {} vs {} (error {err:e})",
                    got[0], got[j], want[r]
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{case} ({route}): {} values outside the tolerance, first: {}",
        failures.len(),
        failures[..failures.len().min(5)].join("; ")
    );
    let e = ours.column("energy").unwrap();
    let e0 = ours.rows[0][e];
    let drift = ours
        .rows
        .iter()
        .map(|r| (r[e] - e0).abs())
        .fold(0.0, f64::max)
        / e0.abs();
    println!(
        "{case} ({route}): worst |Δq| {:.2e}, |Δv| {:.2e}, |Δenergy| {:.2e}; energy drift {drift:.2e} relative",
        worst[0], worst[1], worst[2]
    );
    assert!(drift < DRIFT, "{case} ({route}): energy drift {drift:e}");
    (worst, drift)
}

#[test]
fn library_reproduces_references() {
    for (model, case) in CASES {
        let m = load_urdf(data().join(format!("trees/{model}.urdf")), RootJoint::Fixed).unwrap();
        let file: StateFile = serde_json::from_value(state_json(case)).unwrap();
        let vectors = file.to_vectors(&m).unwrap();
        let state = appell::State {
            t: 0.0,
            q: vectors.q,
            v: vectors.v,
        };
        let mut options = SimOptions::default();
        options.settings = options.settings.rtol(1e-11).atol(1e-11);
        options.sample_rate = Some(100.0);
        let mut csv = SimCsv::new(&m, Vec::new()).unwrap();
        let summary = simulate(&m, &state, 2.0, &options, &mut csv).unwrap();
        assert_eq!(summary.samples, 201);
        assert_eq!(summary.t, 2.0);
        let text = String::from_utf8(csv.finish().unwrap()).unwrap();
        compare(case, "library, rtol 1e-11", &parse_csv(&text, case), TOL);
    }
}

#[test]
fn cli_reproduces_references() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_reference");
    std::fs::create_dir_all(&dir).unwrap();
    for (model, case) in CASES {
        let state = dir.join(format!("{case}_state.json"));
        std::fs::write(&state, state_json(case).to_string()).unwrap();
        let urdf = data().join(format!("trees/{model}.urdf"));
        // Strict, to standard output.
        let out = Command::new(env!("CARGO_BIN_EXE_mta"))
            .arg("simulate")
            .arg(&urdf)
            .arg("--state")
            .arg(&state)
            .args(["--t-end", "2", "--rtol", "1e-11"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{case}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stderr.is_empty());
        let stdout = String::from_utf8(out.stdout).unwrap();
        compare(case, "cli, rtol 1e-11", &parse_csv(&stdout, case), TOL);
        // Defaults, to standard output.
        let out = Command::new(env!("CARGO_BIN_EXE_mta"))
            .arg("simulate")
            .arg(&urdf)
            .arg("--state")
            .arg(&state)
            .args(["--t-end", "2"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{case}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stderr.is_empty());
        let stdout = String::from_utf8(out.stdout).unwrap();
        let ours = parse_csv(&stdout, case);
        let e0 = ours.rows[0][ours.column("energy").unwrap()];
        compare(case, "cli, defaults", &ours, DRIFT * e0.abs());
        // To a file, with the defaults spelled out: the same bytes.
        let csv = dir.join(format!("{case}.csv"));
        let out = Command::new(env!("CARGO_BIN_EXE_mta"))
            .arg("simulate")
            .arg(&urdf)
            .arg("--state")
            .arg(&state)
            .args(["--t-end", "2", "--rate", "100", "--method", "dop853"])
            .args(["--rtol", "1e-10", "--out"])
            .arg(&csv)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{case}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stdout.is_empty() && out.stderr.is_empty());
        assert_eq!(std::fs::read_to_string(&csv).unwrap(), stdout);
    }
}

/// The other adaptive methods at their natural tolerance still follow the reference.
#[test]
fn cli_other_methods() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_reference");
    std::fs::create_dir_all(&dir).unwrap();
    let (model, case) = CASES[1];
    let state = dir.join(format!("{case}_methods_state.json"));
    std::fs::write(&state, state_json(case).to_string()).unwrap();
    for (method, rtol, tol) in [("dopri5", "1e-11", 1e-6), ("radau5", "1e-10", 1e-5)] {
        let out = Command::new(env!("CARGO_BIN_EXE_mta"))
            .arg("simulate")
            .arg(data().join(format!("trees/{model}.urdf")))
            .arg("--state")
            .arg(&state)
            .args(["--t-end", "2", "--method", method, "--rtol", rtol])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let ours = parse_csv(&String::from_utf8(out.stdout).unwrap(), method);
        let reference = parse_csv(
            &std::fs::read_to_string(data().join(format!("sim/{case}.csv"))).unwrap(),
            case,
        );
        assert_eq!(ours.rows.len(), reference.rows.len());
        let mut worst = 0.0f64;
        for (got, want) in ours.rows.iter().zip(&reference.rows) {
            for (j, name) in ours.header.iter().enumerate() {
                let r = reference.column(name).unwrap();
                worst = worst.max((got[j] - want[r]).abs());
            }
        }
        println!("{case} ({method}, rtol {rtol}): worst error {worst:.2e}");
        assert!(worst < tol, "{method}: worst error {worst:e}");
    }
}
