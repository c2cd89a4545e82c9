//! Failing runs of `appell::simulation::simulate` and of `mta simulate`: the typed error with
//! its time and last good state, and the CSV streamed so far (`mta::csv_out::SimCsv` into a
//! file) complete up to the failure. Also event location on a model: a pendulum crossing the
//! vertical, against the exact (elliptic-integral) time; and a stiff spring-damper, which
//! the explicit method refuses (`IntegrateError::Stiff`) and `Method::Auto` finishes with
//! Radau IIA, against the exact solution.

#[path = "../crates/appell/tests/support/sleigh.rs"]
mod sleigh_support;

use std::f64::consts::FRAC_PI_2;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::Command;

use appell::constraint::UnknownReference;
use appell::integrate::{
    Direction, Dop853, EventAction, IntegrateError, MemoryRecorder, Settings, Simulation,
};
use appell::simulation::{Method, MultibodySystem, SimOptions, simulate};
use appell::{
    DynamicsError, ForceElement, ForceFault, Inertia, JointKind, JointSpringDamper, Model,
    ModelBuilder, State, Transform, Vec3, WORLD, Workspace,
};
use mta::csv_out::SimCsv;

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_failures");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// How [`Faulty`] fails after its time.
#[derive(Clone, Copy, Debug)]
enum Mode {
    /// Writes NaN into the joint force.
    Nan,
    /// Returns [`ForceFault::Domain`].
    Fault,
}

/// A force element that is zero until `after`, then fails.
#[derive(Clone, Debug)]
struct Faulty {
    after: f64,
    mode: Mode,
}

impl ForceElement for Faulty {
    fn name(&self) -> &str {
        "faulty"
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
        if t > self.after {
            match self.mode {
                Mode::Nan => tau[0] = f64::NAN,
                Mode::Fault => return Err(ForceFault::Domain { what: "t > 0.5" }),
            }
        }
        Ok(())
    }
}

/// A double pendulum (hinges about y, links of 1 m) with optional extra force elements.
fn double_pendulum(force: Option<Faulty>) -> Model {
    let mut b = ModelBuilder::new();
    b.body(
        "upper",
        Inertia::cuboid(1.0, Vec3::new(0.0, 0.0, -0.5), Vec3::new(0.05, 0.05, 1.0)),
    );
    b.body(
        "lower",
        Inertia::cuboid(0.7, Vec3::new(0.0, 0.0, -0.5), Vec3::new(0.05, 0.05, 1.0)),
    );
    b.joint(
        "shoulder",
        JointKind::Revolute { axis: Vec3::y() },
        WORLD,
        "upper",
        Transform::identity(),
    );
    b.joint(
        "elbow",
        JointKind::Revolute { axis: Vec3::y() },
        "upper",
        "lower",
        Transform::from_translation(Vec3::new(0.0, 0.0, -1.0)),
    );
    if let Some(f) = force {
        b.force(f);
    }
    b.build().unwrap()
}

fn swinging() -> State {
    State {
        t: 0.0,
        q: vec![1.2, -0.4],
        v: vec![0.0, 1.0],
    }
}

fn options() -> SimOptions {
    SimOptions {
        method: Method::Dop853,
        settings: Settings::default().rtol(1e-10).atol(1e-10),
        sample_rate: Some(100.0),
        switch_partitions: true,
    }
}

/// Reads a CSV written by [`SimCsv`]: every line complete (ends in a newline, as many cells as
/// the header, every cell a number); returns the rows.
fn read_complete_csv(path: &Path, columns: usize) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "last line incomplete: {text:?}");
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap().split(',').count(), columns);
    lines
        .map(|l| {
            let row: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            assert_eq!(row.len(), columns, "incomplete row {l:?}");
            assert!(row.iter().all(|x| x.is_finite()), "{l}");
            row
        })
        .collect()
}

/// Runs `model` from `state` into a CSV file; returns the error and the rows read back.
fn failing_run(
    model: &Model,
    state: &State,
    t_end: f64,
    opts: &SimOptions,
    file: &str,
) -> (IntegrateError<DynamicsError>, Vec<Vec<f64>>) {
    let path = scratch(file);
    let mut csv = SimCsv::new(model, std::fs::File::create(&path).unwrap()).unwrap();
    let err = simulate(model, state, t_end, opts, &mut csv).expect_err("the run must fail");
    // No explicit flush: every row is on disk already, even before `csv` is dropped.
    let rows = read_complete_csv(&path, 2 + model.nq() + model.nu());
    assert_eq!(rows.len(), csv.rows());
    drop(csv);
    (err, rows)
}

/// Rows at t = k/100 for every k with k/100 <= t_good, no more, no less.
fn check_rows_up_to(rows: &[Vec<f64>], t_good: f64) {
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k as f64 / 100.0);
    }
    let last = rows.last().unwrap()[0];
    assert!(
        last <= t_good,
        "row at {last} after the last good time {t_good}"
    );
    assert!(
        t_good - last < 0.01,
        "rows end at {last}, last good time {t_good}"
    );
}

/// The model checks the joint forces of its elements, so a NaN comes back as a typed
/// force-element error (not as the integrator's generic non-finite derivative).
#[test]
fn nan_force_gives_typed_error_with_time_and_state() {
    let model = double_pendulum(Some(Faulty {
        after: 0.5,
        mode: Mode::Nan,
    }));
    let (err, rows) = failing_run(&model, &swinging(), 2.0, &options(), "nan.csv");
    let (t_good, y) = (err.time().unwrap(), err.last_state().unwrap().to_vec());
    match &err {
        IntegrateError::System {
            source:
                DynamicsError::ForceElement {
                    element,
                    fault: ForceFault::NonFinite { value },
                },
            t_eval,
            t,
            ..
        } => {
            assert_eq!(element, "faulty");
            assert!(value.is_nan());
            assert!(*t <= 0.5 && *t_eval > 0.5, "t = {t}, t_eval = {t_eval}");
        }
        other => panic!("expected a force-element error, got {other:?}"),
    }
    assert!(t_good > 0.4, "last good t = {t_good}");
    check_rows_up_to(&rows, t_good);
    // The last good state is that of the same motion without the fault.
    assert_eq!(y.len(), 4);
    let clean = double_pendulum(None);
    let mut nothing = |_: &Model, _: &Workspace, _: f64, _: &[f64], _: &[f64], _: &[f64]| {
        ControlFlow::Continue(())
    };
    let ok = simulate(&clean, &swinging(), t_good, &options(), &mut nothing).unwrap();
    for (a, b) in y.iter().zip(&ok.y) {
        assert!((a - b).abs() < 1e-8, "last good state {y:?} vs {:?}", ok.y);
    }
    println!("NaN force: {err}");
}

#[test]
fn force_fault_gives_typed_system_error() {
    let model = double_pendulum(Some(Faulty {
        after: 0.5,
        mode: Mode::Fault,
    }));
    let (err, rows) = failing_run(&model, &swinging(), 2.0, &options(), "fault.csv");
    match &err {
        IntegrateError::System {
            source: DynamicsError::ForceElement { element, fault },
            t_eval,
            t,
            y,
        } => {
            assert_eq!(element, "faulty");
            assert!(matches!(fault, ForceFault::Domain { what: "t > 0.5" }));
            assert!(*t <= 0.5 && *t_eval > 0.5, "t = {t}, t_eval = {t_eval}");
            assert_eq!(y.len(), 4);
            assert!(y.iter().all(|x| x.is_finite()));
        }
        other => panic!("expected a force-element error, got {other:?}"),
    }
    check_rows_up_to(&rows, err.time().unwrap());
    let text = err.to_string();
    assert!(
        text.contains("t = 0.5") || text.contains("t = 0.4"),
        "{text}"
    );
}

#[test]
fn too_many_steps() {
    let model = double_pendulum(None);
    let mut opts = options();
    opts.settings = opts.settings.max_steps(5);
    let (err, rows) = failing_run(&model, &swinging(), 2.0, &opts, "steps.csv");
    match &err {
        IntegrateError::TooManySteps { max_steps, t, y } => {
            assert_eq!(*max_steps, 5);
            assert!(*t > 0.0 && *t < 2.0);
            assert_eq!(y.len(), 4);
        }
        other => panic!("expected TooManySteps, got {other:?}"),
    }
    check_rows_up_to(&rows, err.time().unwrap());
}

/// Settings no method can use are refused before the run, named, whatever the method:
/// `max_steps(0)` and a relative tolerance below round-off are invalid, and `Rk4` without
/// its fixed step says that the step is missing.
#[test]
fn unusable_settings_are_refused_before_the_run() {
    let model = double_pendulum(None);
    let run = |method: Method, settings: Settings| {
        let opts = SimOptions {
            method,
            settings,
            ..options()
        };
        let mut calls = 0;
        let mut obs = |_: &Model, _: &Workspace, _: f64, _: &[f64], _: &[f64], _: &[f64]| {
            calls += 1;
            ControlFlow::Continue(())
        };
        let err = simulate(&model, &swinging(), 1.0, &opts, &mut obs).unwrap_err();
        assert_eq!(calls, 0, "{method:?}: the observer ran");
        err
    };
    for method in [
        Method::Dopri5,
        Method::Dop853,
        Method::Radau5,
        Method::Rk4,
        Method::Auto,
    ] {
        let base = Settings::default().initial_step(1e-3);
        match run(method, base.clone().max_steps(0)) {
            IntegrateError::InvalidSetting { name, value } => {
                assert_eq!((name, value), ("max_steps", 0.0), "{method:?}")
            }
            other => panic!("{method:?}: expected InvalidSetting, got {other:?}"),
        }
        match run(method, base.rtol(1e-20).atol(1e-23)) {
            IntegrateError::InvalidSetting { name, value } => {
                assert_eq!((name, value), ("rtol", 1e-20), "{method:?}")
            }
            other => panic!("{method:?}: expected InvalidSetting, got {other:?}"),
        }
    }
    let err = run(Method::Rk4, Settings::default());
    assert!(
        matches!(
            err,
            IntegrateError::MissingSetting {
                name: "initial_step"
            }
        ),
        "{err:?}"
    );
}

/// A free body with an attitude servo pulling its pitch to π/2 (critically damped):
/// pitch → π/2 exponentially, and the Cardan rates become undefined in finite time.
#[derive(Clone, Debug)]
struct PitchServo;

impl ForceElement for PitchServo {
    fn name(&self) -> &str {
        "pitch servo"
    }
    fn bind(&mut self, _model: &Model) -> Result<(), UnknownReference> {
        Ok(())
    }
    fn apply(
        &self,
        _model: &Model,
        _ws: &mut Workspace,
        _t: f64,
        q: &[f64],
        u: &[f64],
        tau: &mut [f64],
    ) -> Result<(), ForceFault> {
        let (k, c) = (100.0, 20.0);
        tau[3] -= c * u[3];
        tau[4] -= k * (q[4] - FRAC_PI_2) + c * u[4];
        tau[5] -= c * u[5];
        Ok(())
    }
}

fn free_body(servo: bool) -> Model {
    let mut b = ModelBuilder::new();
    b.gravity(Vec3::zeros());
    b.body("box", Inertia::diagonal(1.0, Vec3::zeros(), 1.0, 1.0, 1.0));
    b.joint(
        "float",
        JointKind::Free,
        WORLD,
        "box",
        Transform::identity(),
    );
    if servo {
        b.force(PitchServo);
    }
    b.build().unwrap()
}

#[test]
fn cardan_singularity_of_a_free_joint() {
    // Reached during the run.
    let model = free_body(true);
    let state = State {
        t: 0.0,
        q: vec![0.0; 6],
        v: vec![0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
    };
    let (err, rows) = failing_run(&model, &state, 10.0, &options(), "cardan.csv");
    match &err {
        IntegrateError::System {
            source: DynamicsError::CardanSingularity { joint, pitch },
            t,
            y,
            ..
        } => {
            assert_eq!(joint, "float");
            assert!((pitch - FRAC_PI_2).abs() < 1e-7, "pitch {pitch}");
            assert!(*t > 0.5 && *t < 10.0, "t = {t}");
            assert_eq!(y.len(), 12);
            assert!((y[4] - FRAC_PI_2).abs() < 1e-6);
        }
        other => panic!("expected a Cardan singularity, got {other:?}"),
    }
    check_rows_up_to(&rows, err.time().unwrap());
    println!("servo: {err}");

    // Starting there.
    let model = free_body(false);
    let mut state = State::neutral(&model);
    state.q[4] = FRAC_PI_2;
    state.v[5] = 1.0;
    let mut nothing = |_: &Model, _: &Workspace, _: f64, _: &[f64], _: &[f64], _: &[f64]| {
        ControlFlow::Continue(())
    };
    let err = simulate(&model, &state, 1.0, &options(), &mut nothing).unwrap_err();
    assert!(
        matches!(
            &err,
            IntegrateError::System {
                source: DynamicsError::CardanSingularity { .. },
                t: 0.0,
                ..
            }
        ),
        "{err:?}"
    );
}

/// Complete elliptic integral of the first kind $K(k)$ by the arithmetic-geometric mean.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    std::f64::consts::PI / (2.0 * a)
}

#[test]
fn event_locates_pendulum_crossing_the_vertical() {
    // A point mass on a massless rod of 1 m, released at rest from 1 rad.
    let (len, g, theta0) = (1.0, 9.81, 1.0f64);
    let mut b = ModelBuilder::new();
    b.body("bob", Inertia::point(1.0, Vec3::new(0.0, 0.0, -len)));
    b.joint(
        "hinge",
        JointKind::Revolute { axis: Vec3::y() },
        WORLD,
        "bob",
        Transform::identity(),
    );
    let model = b.build().unwrap();
    // Quarter period: K(sin(θ0/2)) sqrt(L/g); crossings at (2n+1) T/4.
    let quarter = elliptic_k((0.5 * theta0).sin()) * (len / g).sqrt();
    let small_angle = 0.5 * std::f64::consts::PI * (len / g).sqrt();
    assert!(
        quarter > small_angle * 1.05,
        "finite amplitude lengthens the period"
    );

    let mut sys = MultibodySystem::new(&model);
    let mut stepper = Dop853::new(2, Settings::default().rtol(1e-13).atol(1e-13)).unwrap();
    let mut rec = MemoryRecorder::new(2);
    let summary = Simulation::new()
        .sample_rate(10.0)
        .event(|_t, y| y[0], Direction::Both, EventAction::Record)
        .run(&mut stepper, &mut sys, 0.0, &[theta0, 0.0], 3.0, &mut rec)
        .unwrap();
    let hits = rec.events();
    let expected: Vec<f64> = (0..)
        .map(|n| (2 * n + 1) as f64 * quarter)
        .take_while(|&t| t <= 3.0)
        .collect();
    assert_eq!(hits.len(), expected.len(), "{hits:?}");
    assert_eq!(summary.events, expected.len());
    for (i, (hit, want)) in hits.iter().zip(&expected).enumerate() {
        assert_eq!(hit.rising, i % 2 == 1, "direction of crossing {i}");
        assert!(
            (hit.t - want).abs() < 1e-9,
            "crossing {i} at {} vs exact {want} (error {:e})",
            hit.t,
            hit.t - want
        );
        let y = rec.event_state(i);
        assert!(y[0].abs() < 1e-9, "angle at the event {}", y[0]);
        // Energy: the speed at the bottom.
        let speed = (2.0 * g * len * (1.0 - theta0.cos())).sqrt() / len;
        assert!((y[1].abs() - speed).abs() < 1e-8);
    }
    println!(
        "pendulum: {} crossings, worst error {:.2e} s",
        hits.len(),
        hits.iter()
            .zip(&expected)
            .map(|(h, w)| (h.t - w).abs())
            .fold(0.0, f64::max)
    );
}

const FLOATING: &str = r#"<robot name="floater">
  <link name="base"/>
  <link name="box">
    <inertial><origin xyz="0 0 0"/><mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="float" type="floating"><parent link="base"/><child link="box"/></joint>
</robot>
"#;

/// The tool on a failing run: exit status 2, one line naming the file, the time and the
/// culprit, and the CSV written so far complete.
#[test]
fn cli_failure_keeps_the_csv_and_names_the_time() {
    let urdf = scratch("floater.urdf");
    std::fs::write(&urdf, FLOATING).unwrap();
    let state = scratch("floater_state.json");
    std::fs::write(
        &state,
        r#"{"q": {"float.pitch": 1.5707963267948966}, "v": {"float.wz": 1}}"#,
    )
    .unwrap();
    let csv = scratch("floater.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_mta"))
        .arg("simulate")
        .arg(&urdf)
        .arg("--state")
        .arg(&state)
        .args(["--t-end", "1", "--out"])
        .arg(&csv)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    let line = lines[0];
    for needle in [urdf.to_str().unwrap(), "t = 0", "float", "Cardan"] {
        assert!(line.contains(needle), "{needle:?} missing in {line:?}");
    }
    // The integrator evaluates the right-hand side before the first sample, so only the
    // header was written, and it is complete.
    let rows = read_complete_csv(&csv, 1 + 6 + 6 + 1);
    assert!(rows.is_empty());
}

/// Bad arguments and files: exit status 2 and one line naming the culprit, before any
/// output.
#[test]
fn cli_bad_input() {
    let urdf = scratch("floater_bad.urdf");
    std::fs::write(&urdf, FLOATING).unwrap();
    let bad_state = scratch("bad_state.json");
    std::fs::write(&bad_state, r#"{"q": {"nope": 1}}"#).unwrap();
    let u = urdf.to_str().unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec![u, "--t-end", "1", "--method", "euler"],
            vec!["--method", "euler"],
        ),
        (vec![u, "--t-end", "1", "--rate", "0"], vec!["--rate"]),
        (vec![u, "--t-end", "1", "--rtol", "-1"], vec!["--rtol"]),
        (vec![u, "--t-end", "nan"], vec!["--t-end"]),
        (vec![u], vec!["--t-end", "required"]),
        (
            vec![u, "--t-end", "1", "--state", bad_state.to_str().unwrap()],
            vec![bad_state.to_str().unwrap(), "nope"],
        ),
        (
            vec!["/no/such/model.urdf", "--t-end", "1"],
            vec!["/no/such/model.urdf"],
        ),
    ];
    for (args, needles) in cases {
        let out = Command::new(env!("CARGO_BIN_EXE_mta"))
            .arg("simulate")
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?}");
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        for n in needles {
            assert!(stderr.contains(n), "{args:?}: {n:?} missing in {stderr:?}");
        }
    }
}

/// Stiffness and damping of [`stiff_slider`]: the characteristic roots of
/// $s^2 + c s + k = 0$ are $\approx -10$ and $\approx -10^5$ (a stiffness ratio of $10^4$).
const SLIDER_K: f64 = 1e6;
const SLIDER_C: f64 = 1e5;

/// A unit mass on a horizontal prismatic joint with a very stiff, heavily damped spring,
/// released at x = 0.1 m: $\ddot x = -k x - c \dot x$.
fn stiff_slider() -> Model {
    let mut b = ModelBuilder::new();
    b.body("slider", Inertia::point(1.0, Vec3::zeros()));
    b.joint(
        "slide",
        JointKind::Prismatic { axis: Vec3::x() },
        WORLD,
        "slider",
        Transform::identity(),
    );
    b.force(JointSpringDamper::new(
        "spring", "slide", SLIDER_K, SLIDER_C, 0.0,
    ));
    b.build().unwrap()
}

fn slider_start() -> State {
    State {
        t: 0.0,
        q: vec![0.1],
        v: vec![0.0],
    }
}

/// Exact $x(t)$ of [`stiff_slider`] from $x_0 = 0.1$, $\dot x_0 = 0$:
/// $x = A e^{s_1 t} + B e^{s_2 t}$ with $A + B = x_0$, $s_1 A + s_2 B = 0$.
fn slider_exact(t: f64) -> f64 {
    let d = (SLIDER_C * SLIDER_C - 4.0 * SLIDER_K).sqrt();
    let (s1, s2) = ((-SLIDER_C + d) / 2.0, (-SLIDER_C - d) / 2.0);
    let x0 = 0.1;
    let a = x0 * s2 / (s2 - s1);
    let b = -x0 * s1 / (s2 - s1);
    a * (s1 * t).exp() + b * (s2 * t).exp()
}

fn slider_options(method: Method) -> SimOptions {
    SimOptions {
        method,
        // The largest step of the assembly's runs: RADAU5's collocation dense output is
        // of order 3, so the samples between its (very long) steps need it.
        settings: Settings::default().rtol(1e-8).atol(1e-10).max_step(0.01),
        sample_rate: Some(100.0),
        switch_partitions: true,
    }
}

/// Runs `method` on the slider, collecting (t, x) at every sample.
fn slider_run(method: Method) -> (appell::integrate::RunSummary, Vec<(f64, f64)>) {
    let mut samples = Vec::new();
    let mut obs = |_: &Model, _: &Workspace, t: f64, q: &[f64], _: &[f64], _: &[f64]| {
        samples.push((t, q[0]));
        ControlFlow::Continue(())
    };
    let sum = simulate(
        &stiff_slider(),
        &slider_start(),
        1.0,
        &slider_options(method),
        &mut obs,
    )
    .unwrap_or_else(|e| panic!("{method:?}: {e}"));
    (sum, samples)
}

/// DOPRI5 on the stiff slider: `Stiff` after the initial layer, with the time, the last
/// good state (on the exact solution) and the rows so far complete on disk.
#[test]
fn explicit_method_refuses_a_stiff_model() {
    let (err, rows) = failing_run(
        &stiff_slider(),
        &slider_start(),
        1.0,
        &slider_options(Method::Dopri5),
        "stiff.csv",
    );
    let msg = err.to_string();
    println!("stiff slider, dopri5: {msg}");
    match &err {
        IntegrateError::Stiff {
            method,
            t,
            steps,
            y,
            ..
        } => {
            assert_eq!(*method, "DOPRI5");
            assert_eq!(*steps, 15);
            // The fast mode (1e-5 s) has died out, the slow one (0.1 s) not yet.
            assert!(*t > 1e-4 && *t < 0.1, "t = {t}");
            assert!((y[0] - slider_exact(*t)).abs() < 1e-6, "{y:?} at {t}");
        }
        other => panic!("expected Stiff, got {other:?}"),
    }
    check_rows_up_to(&rows, err.time().unwrap());
    assert!(!msg.contains('\n') && msg.contains("stiff") && msg.contains("radau5"));
}

/// `Method::Auto` on the stiff slider: switches where DOPRI5 alone stops, then every
/// sample t = k/100 exactly once, on the exact solution and on RADAU5's alone.
#[test]
fn auto_method_switches_to_radau5_on_a_stiff_model() {
    let (sum, samples) = slider_run(Method::Auto);
    let sw = sum.switch.expect("a switch");
    println!("stiff slider, auto: {sw}; {:?}", sum.stats);
    assert_eq!((sw.from, sw.to), ("DOPRI5", "RADAU5"));
    let mut nothing = |_: &Model, _: &Workspace, _: f64, _: &[f64], _: &[f64], _: &[f64]| {
        ControlFlow::Continue(())
    };
    let refused = simulate(
        &stiff_slider(),
        &slider_start(),
        1.0,
        &slider_options(Method::Dopri5),
        &mut nothing,
    )
    .expect_err("dopri5 refuses");
    assert_eq!(
        Some(sw.t),
        refused.time(),
        "the switch is at DOPRI5's last point"
    );
    let (radau, alone) = slider_run(Method::Radau5);
    assert_eq!(radau.switch, None);
    assert_eq!(samples.len(), 101);
    assert_eq!(alone.len(), 101);
    for (k, (&(t, x), &(ta, xa))) in samples.iter().zip(&alone).enumerate() {
        assert_eq!(t, k as f64 / 100.0, "sample {k}");
        assert_eq!(ta, t);
        let exact = slider_exact(t);
        assert!((x - exact).abs() < 1e-7, "t = {t}: {x} vs exact {exact}");
        assert!((x - xa).abs() < 1e-7, "t = {t}: {x} vs radau5 {xa}");
    }
    assert!(sum.stats.jacobians > 0);
}

/// `Method::Auto` on the (non-stiff) double pendulum is DOPRI5, bit for bit.
#[test]
fn auto_method_is_dopri5_on_a_non_stiff_model() {
    let model = double_pendulum(None);
    let run = |method| {
        let mut samples: Vec<Vec<f64>> = Vec::new();
        let mut obs = |_: &Model, _: &Workspace, t: f64, q: &[f64], u: &[f64], _: &[f64]| {
            samples.push([&[t], q, u].concat());
            ControlFlow::Continue(())
        };
        let mut opts = options();
        opts.method = method;
        let sum = simulate(&model, &swinging(), 5.0, &opts, &mut obs).unwrap();
        (sum, samples)
    };
    let (auto, a) = run(Method::Auto);
    let (dopri5, d) = run(Method::Dopri5);
    assert_eq!(auto.switch, None);
    assert_eq!(auto, dopri5);
    assert_eq!(a, d);
    assert_eq!(a.len(), 501);
}

fn ignore(_: &Model, _: &Workspace, _: f64, _: &[f64], _: &[f64], _: &[f64]) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

/// A state whose q and v have the wrong lengths is refused before the run, naming which,
/// even when their total is right (before: q of length 3 and v of length 1 for the 2 + 2
/// double pendulum ran, q[2] taken as v[0]).
#[test]
fn a_wrongly_split_state_is_refused() {
    let model = double_pendulum(None);
    for (nq, nv, what, expected, found) in [
        (3, 1, "state.q", 2, 3),
        (1, 3, "state.q", 2, 1),
        (2, 1, "state.v", 2, 1),
        (2, 3, "state.v", 2, 3),
    ] {
        let state = State {
            t: 0.0,
            q: vec![0.1; nq],
            v: vec![0.0; nv],
        };
        let mut samples = 0;
        let mut count = |_: &Model, _: &Workspace, _: f64, _: &[f64], _: &[f64], _: &[f64]| {
            samples += 1;
            ControlFlow::Continue(())
        };
        let err = simulate(&model, &state, 0.1, &options(), &mut count).unwrap_err();
        match &err {
            IntegrateError::DimensionMismatch {
                what: w,
                expected: e,
                found: f,
            } => assert_eq!((*w, *e, *f), (what, expected, found)),
            other => panic!("expected DimensionMismatch, got {other:?}"),
        }
        assert_eq!(samples, 0);
        assert_eq!(
            err.to_string(),
            format!("dimension mismatch for {what}: expected {expected}, found {found}")
        );
    }
}

/// The Chaplygin sleigh of the crate docs.
fn chaplygin_sleigh() -> Model {
    let mut b = sleigh_support::sleigh_tree();
    b.constraint(appell::PointVelocity::knife_edge(
        "knife",
        "sleigh",
        Vec3::new(-0.3, 0.0, 0.0),
        Vec3::y(),
    ));
    b.build().unwrap()
}

/// `State::neutral` of a constrained model has the pseudo-velocities, `nv` of them, and
/// simulates (before: `v` had `nu` entries and the run failed with "right-hand side failed
/// evaluating at t = 0", the size mismatch only in `source()`). The message for a state of
/// joint velocities names `state.v` itself.
#[test]
fn the_neutral_state_of_a_constrained_model_simulates() {
    let model = chaplygin_sleigh();
    let state = State::neutral(&model);
    assert_eq!((state.q.len(), state.v.len()), (3, 2));
    let summary = simulate(&model, &state, 0.1, &options(), &mut ignore).unwrap();
    assert_eq!(summary.samples, 11);
    assert!(summary.y.iter().all(|x| *x == 0.0), "{:?}", summary.y);

    let joint_velocities = State {
        v: vec![0.0; model.nu()],
        ..state
    };
    let err = simulate(&model, &joint_velocities, 0.1, &options(), &mut ignore).unwrap_err();
    assert_eq!(
        err.to_string(),
        "dimension mismatch for state.v: expected 2, found 3"
    );
}

/// With `t_end` off the sample grid the last sample is the last grid point before it, and the
/// end state is only in the summary (as `simulate` and `SimOptions::sample_rate` document); on
/// the grid `t_end` is sampled.
#[test]
fn the_last_sample_is_the_last_grid_point_not_after_t_end() {
    let model = double_pendulum(None);
    for (t_end, samples, last) in [(0.995, 100, 0.99), (1.0, 101, 1.0), (2.0, 201, 2.0)] {
        let mut seen = Vec::new();
        let mut record = |_: &Model, _: &Workspace, t: f64, _: &[f64], _: &[f64], _: &[f64]| {
            seen.push(t);
            ControlFlow::Continue(())
        };
        let summary = simulate(&model, &swinging(), t_end, &options(), &mut record).unwrap();
        assert_eq!(summary.samples, samples, "t_end = {t_end}");
        assert_eq!(seen.len(), samples);
        assert!((seen[samples - 1] - last).abs() < 1e-12, "{seen:?}");
        assert_eq!(summary.t, t_end);
        assert_eq!(summary.y.len(), 4);
    }
}
