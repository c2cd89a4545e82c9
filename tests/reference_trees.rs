//! The dynamics of every rigid-body tree in `tests/data/trees` against Pinocchio 4.1.0
//! (see `tests/data/README.md` for the origin and conventions of the fixtures).
//!
//! Every quantity of every fixture state is compared per element, within 1e-9 absolute or
//! 1e-8 relative (the reference README's tolerance), by joint **name**: the fixture lists its
//! columns in Pinocchio's depth-first order, ours may differ. Three routes are checked:
//!
//! 1. the library: `appell::urdf::parse_urdf` + `mta::inspect::inspect`;
//! 2. the core directly: `appell::dynamics::*` (including `forward_dynamics_crba`) and
//!    `appell::structural::*` (per-body `W_C`, `W_ω`, and the Gibbs–Appell sums
//!    `assemble_mass_matrix` / `assemble_bias`, which must equal CRBA / RNEA);
//! 3. the command-line tool `mta inspect MODEL --state STATE` (the built binary).
//!
//! Run with `--nocapture` to see the worst absolute and relative error per quantity.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use appell::dynamics::{
    bias, crba, forward_dynamics, forward_dynamics_crba, gravity, kinetic_energy, mass_matrix,
};
use appell::kinematics::update_kinematics;
use appell::structural::{assemble_bias, assemble_mass_matrix, update_structural};
use appell::urdf::{RootJoint, parse_urdf};
use appell::{Model, Workspace};
use mta::inspect::inspect;
use mta::state_file::StateVectors;
use nalgebra::{DMatrix, DVector};
use serde_json::{Value, json};

const MODELS: [&str; 9] = [
    "chain_1", "chain_2", "chain_3", "chain_5", "chain_8", "chain_20", "tree_5", "tree_20", "panda",
];
const ATOL: f64 = 1e-9;
const RTOL: f64 = 1e-8;

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/trees")
}

/// Worst errors per quantity, and every element outside the tolerance.
#[derive(Default)]
struct Stats {
    worst: BTreeMap<String, (f64, f64)>,
    failures: Vec<String>,
}

impl Stats {
    /// Records `got` against the reference `want`; fails when the element is outside both
    /// `atol` and `rtol`.
    fn check_tol(&mut self, quantity: &str, what: &str, got: f64, want: f64, atol: f64, rtol: f64) {
        let abs = (got - want).abs();
        let rel = if want.abs() > atol / rtol {
            abs / want.abs()
        } else {
            0.0
        };
        let e = self.worst.entry(quantity.to_string()).or_insert((0.0, 0.0));
        e.0 = e.0.max(abs);
        e.1 = e.1.max(rel);
        let ok = got.is_finite() && (abs <= atol || abs <= rtol * want.abs());
        if !ok && self.failures.len() < 50 {
            self.failures.push(format!(
                "{what}: got {got:e}, reference {want:e} (|diff| {abs:e})"
            ));
        }
    }
    fn check(&mut self, quantity: &str, what: &str, got: f64, want: f64) {
        self.check_tol(quantity, what, got, want, ATOL, RTOL);
    }
    fn finish(&self, title: &str) {
        eprintln!("{title}: worst errors per quantity (absolute, relative)");
        for (q, (a, r)) in &self.worst {
            eprintln!("  {q:<40} {a:9.2e} {r:9.2e}");
        }
        assert!(
            self.failures.is_empty(),
            "{} element(s) outside 1e-9 abs / 1e-8 rel:\n{}",
            self.failures.len(),
            self.failures.join("\n")
        );
    }
}

struct Fixture {
    name: &'static str,
    urdf_path: PathBuf,
    urdf: String,
    json: Value,
}

fn fixtures() -> Vec<Fixture> {
    MODELS
        .iter()
        .map(|&name| {
            let urdf_path = data_dir().join(format!("{name}.urdf"));
            let urdf = std::fs::read_to_string(&urdf_path).expect("fixture URDF");
            let text = std::fs::read_to_string(data_dir().join(format!("{name}.json")))
                .expect("fixture JSON");
            let json: Value = serde_json::from_str(&text).expect("fixture JSON parses");
            assert_eq!(json["states"].as_array().map(Vec::len), Some(4), "{name}");
            Fixture {
                name,
                urdf_path,
                urdf,
                json,
            }
        })
        .collect()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn names(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("array of names")
        .iter()
        .map(|n| n.as_str().expect("name").to_string())
        .collect()
}

/// Dense q, v, tau in the model's order from the fixture state's name -> value maps.
fn state_vectors(model: &Model, state: &Value) -> StateVectors {
    let dense = |key: &str, names: &[String]| {
        let map = state[key].as_object().expect("dict joint -> value");
        assert_eq!(map.len(), names.len(), "{key}: one value per joint");
        let mut out = vec![f64::NAN; names.len()];
        for (joint, value) in map {
            let k = names
                .iter()
                .position(|n| n == joint)
                .unwrap_or_else(|| panic!("{key}: fixture joint {joint} not in the model"));
            out[k] = f(value);
        }
        out
    };
    StateVectors {
        q: dense("q", model.q_names()),
        v: dense("v", model.u_names()),
        tau: dense("tau", model.u_names()),
    }
}

/// `perm[i]`: our column of the fixture's i-th joint.
fn permutation(fixture_joints: &[String], ours: &[String]) -> Vec<usize> {
    let mut sorted_a = fixture_joints.to_vec();
    let mut sorted_b = ours.to_vec();
    sorted_a.sort();
    sorted_b.sort();
    assert_eq!(sorted_a, sorted_b, "joint sets differ");
    fixture_joints
        .iter()
        .map(|n| ours.iter().position(|o| o == n).expect("joint present"))
        .collect()
}

/// Compares an `inspect` report (as JSON: the library's report serialized, or the CLI's
/// stdout) with one fixture state.
fn compare_report(stats: &mut Stats, label: &str, state: &Value, report: &Value) {
    let fj = names(&state["joints"]);
    let p = permutation(&fj, &names(&report["joints"]));
    let n = fj.len();
    for i in 0..n {
        for j in 0..n {
            stats.check(
                "mass_matrix",
                &format!("{label} M[{},{}]", fj[i], fj[j]),
                f(&report["mass_matrix"][p[i]][p[j]]),
                f(&state["mass_matrix"][i][j]),
            );
        }
        for key in ["bias", "gravity", "qdd"] {
            stats.check(
                key,
                &format!("{label} {key}[{}]", fj[i]),
                f(&report[key][p[i]]),
                f(&state[key][i]),
            );
        }
    }
    stats.check(
        "kinetic_energy",
        &format!("{label} kinetic_energy"),
        f(&report["kinetic_energy"]),
        f(&state["kinetic_energy"]),
    );
    let bodies = state["bodies"].as_object().expect("bodies");
    for (link, want) in bodies {
        let got = &report["bodies"][link];
        assert!(
            got.is_object(),
            "{label}: link {link} missing from the report"
        );
        for r in 0..3 {
            stats.check(
                "bodies.com",
                &format!("{label} {link}.com[{r}]"),
                f(&got["com"][r]),
                f(&want["com"][r]),
            );
            for c in 0..n {
                for key in ["w_c", "w_omega"] {
                    stats.check(
                        &format!("bodies.{key}"),
                        &format!("{label} {link}.{key}[{r}][{}]", fj[c]),
                        f(&got[key][r][p[c]]),
                        f(&want[key][r][c]),
                    );
                }
            }
        }
    }
}

#[test]
fn library_inspect_matches_pinocchio() {
    let mut stats = Stats::default();
    let mut n_states = 0;
    for fx in fixtures() {
        let model = parse_urdf(&fx.urdf, RootJoint::Fixed).expect("fixture URDF imports");
        assert_eq!(model.nu(), fx.json["n_dof"].as_u64().unwrap() as usize);
        for (k, state) in fx.json["states"].as_array().unwrap().iter().enumerate() {
            let sv = state_vectors(&model, state);
            let report = inspect(&model, &sv).expect("inspect succeeds");
            let value = serde_json::to_value(&report).expect("report serializes");
            compare_report(&mut stats, &format!("{}#{k} lib", fx.name), state, &value);
            n_states += 1;
        }
    }
    assert_eq!(n_states, 36);
    stats.finish("library inspect vs Pinocchio");
}

/// The core's functions directly: mass matrix, bias, gravity, both forward dynamics, kinetic
/// energy, per-body structural matrices, and the Gibbs–Appell sums.
#[test]
fn core_api_matches_pinocchio() {
    let mut stats = Stats::default();
    for fx in fixtures() {
        let model = parse_urdf(&fx.urdf, RootJoint::Fixed).expect("fixture URDF imports");
        let mut ws = Workspace::new(&model);
        let nu = model.nu();
        for (k, state) in fx.json["states"].as_array().unwrap().iter().enumerate() {
            let label = format!("{}#{k} core", fx.name);
            let sv = state_vectors(&model, state);
            let (q, v, tau) = (&sv.q, &sv.v, &sv.tau);
            let fj = names(&state["joints"]);
            let p = permutation(&fj, model.u_names());
            let vec_of = |key: &str| -> Vec<f64> {
                let mut out = vec![0.0; nu];
                for (i, &pi) in p.iter().enumerate() {
                    out[pi] = f(&state[key][i]);
                }
                out
            };
            let mut m_ref = DMatrix::zeros(nu, nu);
            for i in 0..nu {
                for j in 0..nu {
                    m_ref[(p[i], p[j])] = f(&state["mass_matrix"][i][j]);
                }
            }
            let cmp_vec = |stats: &mut Stats, key: &str, got: &DVector<f64>, want: &[f64]| {
                for c in 0..nu {
                    stats.check(
                        &format!("core {key}"),
                        &format!("{label} {key}[{}]", model.u_names()[c]),
                        got[c],
                        want[c],
                    );
                }
            };

            let m = mass_matrix(&model, &mut ws, q).unwrap().clone();
            for i in 0..nu {
                for j in 0..nu {
                    stats.check(
                        "core mass_matrix",
                        &format!("{label} M[{i},{j}]"),
                        m[(i, j)],
                        m_ref[(i, j)],
                    );
                }
            }
            let h = bias(&model, &mut ws, q, v).unwrap().clone();
            cmp_vec(&mut stats, "bias", &h, &vec_of("bias"));
            let g = gravity(&model, &mut ws, q).unwrap().clone();
            cmp_vec(&mut stats, "gravity", &g, &vec_of("gravity"));
            let qdd_ref = vec_of("qdd");
            let a = forward_dynamics(&model, &mut ws, q, v, tau)
                .unwrap()
                .clone();
            cmp_vec(&mut stats, "qdd (ABA)", &a, &qdd_ref);
            let c = forward_dynamics_crba(&model, &mut ws, q, v, tau)
                .unwrap()
                .clone();
            cmp_vec(&mut stats, "qdd (CRBA+Cholesky)", &c, &qdd_ref);

            update_kinematics(&model, &mut ws, q, v).unwrap();
            stats.check(
                "core kinetic_energy",
                &format!("{label} T"),
                kinetic_energy(&model, &ws),
                f(&state["kinetic_energy"]),
            );

            // Gibbs–Appell sums over the structural matrices equal CRBA and RNEA. Both are
            // computed here, so the tolerance is that of two algebraically identical sums in
            // floating point: 1e-11 of the largest entry.
            update_structural(&model, &mut ws);
            let m_crba = crba(&model, &mut ws).clone();
            let mut m_ga = DMatrix::zeros(nu, nu);
            assemble_mass_matrix(&model, &ws, &mut m_ga);
            let scale_m = m_crba.abs().max();
            for i in 0..nu {
                for j in 0..nu {
                    stats.check_tol(
                        "Σ W^T m W vs CRBA (rel. to max)",
                        &format!("{label} M_GA[{i},{j}]"),
                        m_ga[(i, j)] / scale_m,
                        m_crba[(i, j)] / scale_m,
                        1e-11,
                        1e-300,
                    );
                }
            }
            let h_rnea = appell::dynamics::bias_current(&model, &mut ws).clone();
            let mut h_ga = DVector::zeros(nu);
            assemble_bias(&model, &ws, &mut h_ga);
            let scale_h = h_rnea.abs().max().max(1.0);
            for i in 0..nu {
                stats.check_tol(
                    "Σ W^T (m a0 ...) vs RNEA (rel. to max)",
                    &format!("{label} h_GA[{i}]"),
                    h_ga[i] / scale_h,
                    h_rnea[i] / scale_h,
                    1e-11,
                    1e-300,
                );
            }

            // Per dynamic body: W_ω is that of the body's own link; W_C and the CoM are the
            // mass-weighted means over the massive links merged into the body.
            let bodies = state["bodies"].as_object().unwrap();
            for id in model.body_ids() {
                let body = model.body(id);
                let frame_of = |fr: &appell::Frame| fr.body == Some(id);
                if let Some(want) = bodies.get(&body.name) {
                    for r in 0..3 {
                        for (c, &pc) in p.iter().enumerate() {
                            stats.check(
                                "core W_ω (body)",
                                &format!("{label} {}.w_omega[{r}][{}]", body.name, fj[c]),
                                ws.w_omega(id)[(r, pc)],
                                f(&want["w_omega"][r][c]),
                            );
                        }
                    }
                }
                let links: Vec<(f64, &Value)> = model
                    .frames()
                    .iter()
                    .filter(|fr| frame_of(fr))
                    .filter_map(|fr| {
                        let m = fr.inertia.map_or(0.0, |i| i.mass);
                        (m > 0.0).then(|| (m, &bodies[&fr.name]))
                    })
                    .collect();
                let total: f64 = links.iter().map(|(m, _)| m).sum();
                if total == 0.0 {
                    continue;
                }
                assert!(
                    (total - body.inertia.mass).abs() <= 1e-12 * total,
                    "{label}: merged mass of {}",
                    body.name
                );
                for r in 0..3 {
                    let com: f64 = links.iter().map(|(m, l)| m * f(&l["com"][r])).sum();
                    stats.check(
                        "core CoM (merged body)",
                        &format!("{label} {}.com[{r}]", body.name),
                        ws.com(id)[r],
                        com / total,
                    );
                    for (c, &pc) in p.iter().enumerate() {
                        let wc: f64 = links.iter().map(|(m, l)| m * f(&l["w_c"][r][c])).sum();
                        stats.check(
                            "core W_C (merged body)",
                            &format!("{label} {}.w_c[{r}][{}]", body.name, fj[c]),
                            ws.w_c(id)[(r, pc)],
                            wc / total,
                        );
                    }
                }
            }
        }
    }
    stats.finish("core API vs Pinocchio");
}

/// The built `mta` binary, state written to a temporary file, stdout parsed as JSON.
#[test]
fn cli_inspect_matches_pinocchio() {
    let mut stats = Stats::default();
    let dir = std::env::temp_dir().join(format!("mta-reference-trees-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for fx in fixtures() {
        for (k, state) in fx.json["states"].as_array().unwrap().iter().enumerate() {
            let state_path = dir.join(format!("{}_{k}.json", fx.name));
            let file = json!({"q": state["q"], "v": state["v"], "tau": state["tau"]});
            std::fs::write(&state_path, serde_json::to_string(&file).unwrap()).unwrap();
            let out = Command::new(env!("CARGO_BIN_EXE_mta"))
                .arg("inspect")
                .arg(&fx.urdf_path)
                .arg("--state")
                .arg(&state_path)
                .output()
                .expect("runs mta");
            assert!(
                out.status.success(),
                "{} state {k}: mta failed: {}",
                fx.name,
                String::from_utf8_lossy(&out.stderr)
            );
            let report: Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
            compare_report(&mut stats, &format!("{}#{k} cli", fx.name), state, &report);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    stats.finish("CLI inspect vs Pinocchio");
}
