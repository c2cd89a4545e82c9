//! Numerical faults end to end: the assembly with every wheel airborne, an extreme speed,
//! very stiff tyres (the explicit integrator refuses with `IntegrateError::Stiff`, the
//! implicit one and `run.method = "auto"` complete), tiny wheel masses, and a force
//! element that returns NaN. Each run either completes with finite output or stops with a
//! typed, one-line error giving the time; never a NaN in the CSV, never a panic.
//!
//! The cases the command line can express run through the binary (`--set` overrides);
//! the rest through the library. Runs are kept short (at most 1 s simulated).

use std::path::{Path, PathBuf};
use std::process::Command;

use appell::constraint::UnknownReference;
use appell::integrate::{IntegrateError, Settings};
use appell::simulation::{Method, SimOptions, simulate};
use appell::{
    DynamicsError, ForceElement, ForceFault, Inertia, JointKind, Model, ModelBuilder, State,
    Transform, Vec3, WORLD, Workspace,
};
use mta_models::output;
use mta_models::scenario::Scenario;

fn scratch_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("numerical_faults")
        .join(name)
}

/// A fresh, empty [`scratch_dir`].
fn scratch(name: &str) -> PathBuf {
    let d = scratch_dir(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every wheel airborne: the assembly dropped from 0.5 m above its resting height on flat
/// ground. While in the air every tyre force is exactly zero; it lands after about
/// $\sqrt{2 \cdot 0.5 / g} \approx 0.32$ s and the run finishes with finite values.
#[test]
fn dropped_assembly_is_airborne_then_lands() {
    let text = "[run]\nduration = 1.0\nsample_rate = 200.0\n[field]\nkind = \"flat\"\n\
                [sower]\npreset = \"Vega-8 Profi\"\n";
    let file = Path::new("drop.toml");
    let resolved = Scenario::load_str(text, file, Path::new("."), &[] as &[&str]).unwrap();
    let assembly = resolved.assembly().unwrap();
    let mut state = assembly.initial_state(resolved.terrain.as_ref()).unwrap();
    let z = assembly.model.q_index("front.z").unwrap();
    state.q[z] += 0.5;
    let columns = output::columns(&assembly);
    let fz: Vec<usize> = columns
        .iter()
        .enumerate()
        .filter(|(_, c)| c.starts_with("wheel.") && c.ends_with(".fz"))
        .map(|(k, _)| k - 1) // `values` has no `t`
        .collect();
    assert_eq!(fz.len(), 6, "four tractor and two sower wheels");
    let front_z = columns.iter().position(|c| c == "front.z").unwrap() - 1;
    let mut first_contact = None;
    let mut rows = 0;
    let summary = mta_models::run::run(&assembly, &state, &resolved.run_options(), |t, v| {
        rows += 1;
        assert!(v.iter().all(|x| x.is_finite()), "t = {t}: {v:?}");
        let touching = fz.iter().any(|&k| v[k] != 0.0);
        if touching && first_contact.is_none() {
            first_contact = Some(t);
        }
        if first_contact.is_none() {
            assert!(
                v[front_z] > state.q[z] - 0.5,
                "t = {t}: fell through the ground"
            );
        }
        std::ops::ControlFlow::Continue(())
    })
    .expect("the drop completes");
    let t_land = first_contact.expect("the assembly lands");
    println!(
        "drop: first contact at t = {t_land} s, {rows} rows, {} steps",
        summary.stats.accepted
    );
    // Free fall of 0.5 m (the sower hangs on the hitch, its wheels a little higher or lower
    // than the tractor's): 0.32 s, give or take a couple of centimetres of drop.
    assert!((0.25..0.45).contains(&t_land), "first contact at {t_land}");
    assert_eq!(rows, 201);
}

/// Runs `mta simulate SCENARIO [--quiet] --out DIR --set ...`; returns the exit status, the
/// standard error and the output directory.
fn cli(name: &str, scenario: &str, sets: &[&str], quiet: bool) -> (Option<i32>, String, PathBuf) {
    let dir = scratch(name);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mta"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["simulate", scenario, "--out"])
        .arg(&dir)
        .env("RUST_BACKTRACE", "1");
    if quiet {
        cmd.arg("--quiet");
    }
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    (o.status.code(), err, dir)
}

/// Reads `DIR/timeseries.csv`: every row complete (as many cells as the header) and finite.
fn read_rows(name: &str, dir: &Path) -> Vec<Vec<f64>> {
    read_csv(name, dir).1
}

/// [`read_rows`] with the header.
fn read_csv(name: &str, dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    assert!(text.ends_with('\n'), "{name}: last row incomplete");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let width = header.len();
    let rows = lines
        .map(|l| {
            let cells: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            assert_eq!(cells.len(), width, "{name}: {l}");
            assert!(
                cells.iter().all(|x| x.is_finite()),
                "{name}: non-finite in {l}"
            );
            cells
        })
        .collect();
    (header, rows)
}

/// Runs `mta simulate SCENARIO --quiet --out DIR --set ...` and checks the outcome: status 0
/// with a summary (standard error empty but for a switch of method), or status 2 with one
/// line naming the time; in both cases every CSV row complete and finite. Returns
/// (completed, stderr, rows, last t).
fn run_cli(name: &str, scenario: &str, sets: &[&str]) -> (bool, String, usize, f64) {
    let (status, err, dir) = cli(name, scenario, sets, true);
    let completed = match status {
        Some(0) => {
            assert!(
                err.lines().all(|l| l.starts_with("mta: stiff at t = ")),
                "{name}: {err}"
            );
            assert!(dir.join("summary.json").exists(), "{name}");
            true
        }
        Some(2) => {
            assert_eq!(err.lines().count(), 1, "{name}: {err}");
            assert!(
                err.contains("simulation failed") && err.contains("t = "),
                "{err}"
            );
            assert!(!err.contains("panicked"), "{err}");
            false
        }
        other => panic!("{name}: status {other:?}: {err}"),
    };
    let rows = read_rows(name, &dir);
    let last = rows.last().map_or(f64::NAN, |r| r[0]);
    println!(
        "{name}: {} after {} rows (last t = {last}) {}",
        if completed { "completed" } else { "failed" },
        rows.len(),
        err.trim()
    );
    (completed, err, rows.len(), last)
}

/// The number after `t = ` in a message.
fn time_in(msg: &str) -> f64 {
    let rest = &msg[msg.find("t = ").expect("a time") + 4..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c)))
        .unwrap_or(rest.len());
    rest[..end].parse().unwrap()
}

/// 15 m/s (54 km/h, over five times the working speed) on the field after ploughing for
/// 1 s: completes with finite values (or a typed error with its time).
#[test]
fn extreme_speed_on_the_ploughed_field() {
    let (done, _, rows, last) = run_cli(
        "speed",
        "scenarios/assembly-ploughed.toml",
        &["run.speed=15", "run.duration=1"],
    );
    if done {
        assert_eq!(rows, 201);
        assert_eq!(last, 1.0);
    }
}

/// The scenario overrides of the very stiff tyres: stiffness 1e9 N/m (2200 times the
/// preset's 450 kN/m) and damping 1e8 N s/m, a nearly rigid contact, on flat ground. The
/// damping gives the frame's vertical motion on its tyres a real eigenvalue near
/// $-4 c/m \approx -4.6\cdot 10^4$ 1/s, which bounds an explicit step by stability
/// (DOPRI5: $h \lesssim 3.3/|\lambda| \approx 7\cdot 10^{-5}$ s) while the motion itself is
/// slow. (Stiffness alone is not enough: from the static equilibrium, 1e9 N/m gives an
/// oscillation at 680 rad/s that DOPRI5 follows with millisecond steps, and far stiffer
/// springs on the rough field launch the machine, a violent but not a stiff problem.)
fn stiff_tyres(method: &str) -> [String; 5] {
    [
        "tractor.tyre.stiffness=1e9".into(),
        "tractor.tyre.damping=1e8".into(),
        "field.kind=flat".into(),
        "run.duration=0.5".into(),
        format!("run.method={method}"),
    ]
}

/// Very stiff tyres with the explicit dopri5 of the scenario: it refuses with status 2 and
/// one line naming the stiffness, the method, the time and the remedy (radau5); the rows
/// up to that time are on disk, complete. With radau5 the run completes.
#[test]
fn very_stiff_tyres_explicit_refuses_implicit_completes() {
    let sets = stiff_tyres("dopri5");
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let (done, err, rows, last) = run_cli("stiff-dopri5", "scenarios/assembly-seedbed.toml", &sets);
    assert!(!done, "dopri5 must refuse");
    assert!(
        err.contains("stiff") && err.contains("DOPRI5") && err.contains("radau5"),
        "{err}"
    );
    let t = time_in(&err);
    assert!(t > 0.0 && t < 0.5, "{err}");
    // Samples at 200 Hz: every one up to the stiff time, none after it.
    assert_eq!(rows, (t * 200.0).floor() as usize + 1, "{err}");
    assert!(last <= t);

    let sets = stiff_tyres("radau5");
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let (done, err, rows, last) = run_cli("stiff-radau5", "scenarios/assembly-seedbed.toml", &sets);
    assert!(done, "{err}");
    assert_eq!((rows, last), (101, 0.5));
}

/// Very stiff tyres with `run.method = "auto"`: DOPRI5 finds the problem stiff, the run
/// continues with Radau IIA from DOPRI5's last point and completes, every sample time once.
/// Its motion is that of radau5 alone: the positions, angles and velocities of the bodies
/// agree to 1e-4 of the largest value of their kind, 100 times the run's rtol = 1e-6 (the
/// two runs part at DOPRI5's stiff time, then each carries its own global error).
/// Accelerations and the wheels' forces and slips are left out (no error control of their
/// own).
#[test]
fn very_stiff_tyres_auto_switches_and_completes() {
    let run = |name: &str, method: &str| {
        let sets = stiff_tyres(method);
        let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
        let (done, err, _, _) = run_cli(name, "scenarios/assembly-seedbed.toml", &sets);
        assert!(done, "{name}: {err}");
        read_csv(name, &scratch_dir(name))
    };
    let (header, auto) = run("stiff-auto", "auto");
    let (_, radau) = run("stiff-auto-radau5", "radau5");
    assert_eq!(auto.len(), 101);
    assert_eq!(radau.len(), 101);
    for (k, (a, b)) in auto.iter().zip(&radau).enumerate() {
        assert_eq!(
            (a[0], b[0]),
            (k as f64 / 200.0, k as f64 / 200.0),
            "sample {k}"
        );
    }
    let state = |c: &str| {
        let (body, q) = c.split_once('.').unwrap_or(("", ""));
        ["front", "rear", "sower", "tractor"].contains(&body) && !["ax", "ay", "az"].contains(&q)
    };
    // Errors relative to the size of the quantity's kind (positions, angles, velocities):
    // a lateral velocity that is rounding-small on its own is measured against the speed.
    let kind = |n: &str| match n.split_once('.').map_or("", |(_, q)| q) {
        "x" | "y" | "z" => 0,
        "roll" | "pitch" | "yaw" => 1,
        _ => 2,
    };
    let mut scales = [1e-3f64; 3];
    for (c, name) in header.iter().enumerate().filter(|(_, n)| state(n)) {
        let m = radau.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        scales[kind(name)] = scales[kind(name)].max(m);
    }
    let mut worst = (0.0f64, "");
    for (c, name) in header.iter().enumerate().filter(|(_, n)| state(n)) {
        let scale = scales[kind(name)];
        for (a, b) in auto.iter().zip(&radau) {
            let d = (a[c] - b[c]).abs() / scale;
            if d > worst.0 {
                worst = (d, name);
            }
        }
    }
    println!(
        "auto vs radau5: worst difference {:.2e} of the scale of {}",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-4, "{worst:?}");
}

/// The switch message of the command line: `mta: stiff at t = T: switched from dopri5 to
/// radau5`, at the time DOPRI5 alone stops.
#[test]
fn very_stiff_tyres_auto_reports_the_switch() {
    let sets = stiff_tyres("auto");
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let (status, err, _) = cli(
        "stiff-auto-msg",
        "scenarios/assembly-seedbed.toml",
        &sets,
        false,
    );
    assert_eq!(status, Some(0), "{err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("mta: stiff at t = "))
        .unwrap_or_else(|| panic!("no switch message in {err}"));
    assert!(line.ends_with("switched from dopri5 to radau5"), "{line}");
    let sets = stiff_tyres("dopri5");
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let (status, refused, _) = cli(
        "stiff-auto-msg-dopri5",
        "scenarios/assembly-seedbed.toml",
        &sets,
        true,
    );
    assert_eq!(status, Some(2), "{refused}");
    assert_eq!(time_in(line), time_in(&refused), "{line} / {refused}");
}

/// Wheels of a milligram (spin and diametral inertia as in the preset): completes or a
/// typed error with its time; never NaN.
#[test]
fn tiny_wheel_masses() {
    run_cli(
        "tiny-mass",
        "scenarios/assembly-seedbed.toml",
        &[
            "tractor.wheel.mass=1e-6",
            "sower.wheel.mass=1e-6",
            "run.duration=1",
        ],
    );
}

/// A user force element that writes NaN after `t = 0.3` s.
#[derive(Clone, Debug)]
struct NanAfter(f64);

impl ForceElement for NanAfter {
    fn name(&self) -> &str {
        "nan-after"
    }
    fn bind(&mut self, _model: &Model) -> Result<(), UnknownReference> {
        Ok(())
    }
    fn apply(
        &self,
        _model: &Model,
        _ws: &mut Workspace,
        t: f64,
        _q: &[f64],
        _u: &[f64],
        tau: &mut [f64],
    ) -> Result<(), ForceFault> {
        if t > self.0 {
            tau[2] = f64::NAN;
        }
        Ok(())
    }
}

/// A tumbling free body with the NaN element: every integrator (explicit, implicit, fixed
/// step) stops with the typed force-element error, the time (last good t at most 0.3 s)
/// and a finite last good state, printed on one line.
#[test]
fn nan_force_element_through_the_library() {
    let mut b = ModelBuilder::new();
    b.body(
        "box",
        Inertia::cuboid(2.0, Vec3::zeros(), Vec3::new(0.4, 0.3, 0.2)),
    );
    b.joint(
        "float",
        JointKind::Free,
        WORLD,
        "box",
        Transform::identity(),
    );
    b.force(NanAfter(0.3));
    let model = b.build().unwrap();
    let mut v = vec![0.0; model.nv()];
    v.iter_mut()
        .zip([0.5, 0.0, 2.0, 1.0, 0.2, 3.0])
        .for_each(|(x, y)| *x = y);
    let initial = State {
        t: 0.0,
        q: vec![0.0; model.nq()],
        v,
    };
    for method in [Method::Dopri5, Method::Dop853, Method::Radau5, Method::Rk4] {
        let mut settings = Settings::default().rtol(1e-8).atol(1e-8);
        if method == Method::Rk4 {
            settings = settings.initial_step(1e-3);
        }
        let options = SimOptions {
            method,
            settings,
            sample_rate: Some(100.0),
            switch_partitions: true,
        };
        let mut nothing = |_: &Model, _: &Workspace, _: f64, _: &[f64], _: &[f64], _: &[f64]| {
            std::ops::ControlFlow::Continue(())
        };
        let err = simulate(&model, &initial, 1.0, &options, &mut nothing)
            .expect_err("the NaN stops the run");
        let msg = err.to_string();
        match &err {
            IntegrateError::System {
                source:
                    DynamicsError::ForceElement {
                        element,
                        fault: ForceFault::NonFinite { .. },
                    },
                t,
                t_eval,
                ..
            } => {
                assert_eq!(element, "nan-after");
                assert!(
                    *t <= 0.3 && *t_eval > 0.3,
                    "{method:?}: t = {t}, t_eval = {t_eval}"
                );
            }
            other => panic!("{method:?}: expected a force-element error, got {other:?}"),
        }
        let t_good = err.time().unwrap();
        // The step that crossed 0.3 s may have been long (dop853 takes 0.05 -> 0.35).
        assert!(
            (0.0..=0.3).contains(&t_good),
            "{method:?}: last good t = {t_good}"
        );
        let y = err.last_state().unwrap();
        assert_eq!(y.len(), model.nq() + model.nv());
        assert!(y.iter().all(|x| x.is_finite()), "{method:?}: {y:?}");
        assert!(!msg.contains('\n') && msg.contains("t = "), "{msg}");
        println!(
            "{method:?}: {msg}; source: {}",
            std::error::Error::source(&err)
                .map(|s| s.to_string())
                .unwrap_or_default()
        );
    }
}
