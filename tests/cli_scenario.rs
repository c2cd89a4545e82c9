//! `mta simulate SCENARIO.toml`: the shipped scenarios, `--set` overrides, errors (exit 2,
//! one line naming the file and the key), and the two output files.

mod common;

use common::{assert_fails, mta, temp_dir};

use std::path::Path;
use std::process::Output;

use serde_json::Value;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn run_scenario(scenario: &str, sets: &[&str], out: &Path) -> Value {
    let out_s = out.to_str().unwrap();
    let mut args = vec!["simulate", scenario, "--quiet", "--out", out_s];
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = mta(&args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    assert!(o.stderr.is_empty(), "--quiet: {}", stderr(&o));
    assert!(!out.join("summary.json.tmp").exists());
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn header(out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (head, rows)
}

#[test]
fn assembly_seedbed_end_to_end() {
    let out = temp_dir("cli-scenario", "e2e").join("nested/run");
    let s = run_scenario(
        "scenarios/assembly-seedbed.toml",
        &["run.duration=0.5"],
        &out,
    );
    let (head, rows) = header(&out);
    for c in [
        "t",
        "front.x",
        "front.az",
        "rear.roll",
        "sower.az",
        "sower.vx",
        "tractor.yaw",
        "tractor.az",
        "wheel.fl.omega",
        "wheel.rr.rd",
        "wheel.sl.fz",
        "wheel.sr.slip",
    ] {
        assert!(head.iter().any(|h| h == c), "no column {c}: {head:?}");
    }
    assert_eq!(head[0], "t");
    assert_eq!(head.len(), 1 + 4 * 12 + 6 * 6);
    assert_eq!(rows.len(), 101, "0.5 s at 200 Hz");
    assert!(rows.iter().all(|r| r.len() == head.len()));
    assert_eq!(rows[100][0], 0.5);

    // The resolved scenario: every parameter, presets included.
    let sc = &s["scenario"];
    assert_eq!(sc["run"]["duration"], 0.5);
    assert_eq!(sc["run"]["speed"], 2.8);
    assert_eq!(sc["run"]["method"], "auto");
    assert_eq!(sc["run"]["sample_rate"], 200.0);
    assert_eq!(sc["field"]["kind"], "paper-seedbed");
    assert_eq!(sc["field"]["track"], 1.86);
    assert_eq!(sc["tractor"]["preset"], "KhTZ-242K");
    assert_eq!(sc["tractor"]["tyre"]["stiffness"], 450e3);
    assert_eq!(sc["tractor"]["front"]["mass"], 4560.0);
    assert_eq!(sc["sower"]["preset"], "Vega-8 Profi");
    assert_eq!(sc["sower"]["enabled"], true);
    assert_eq!(sc["sower"]["soil"]["draft"], 7200.0);
    assert_eq!(s["overrides"][0], "run.duration=0.5");

    // Headline figures.
    let h = &s["headline"];
    let v = h["mean_forward_speed"].as_f64().unwrap();
    assert!((v - 2.8).abs() < 0.3, "{v}");
    assert!(h["max_abs_yaw"].as_f64().unwrap() < 1e-3, "{h}");
    for body in ["tractor", "sower"] {
        let az = &h[body]["az"];
        assert!(az["rms"].as_f64().unwrap() > 0.0, "{body}: {az}");
        assert!(az["wk_rms"].as_f64().unwrap() > 0.0, "{body}: {az}");
        assert!(az["psd_peaks"].is_array());
        assert!(h[body]["roll"]["amplitude"].as_f64().is_some());
        assert!(h[body]["pitch"].is_object());
    }
    let (rd_min, rd_max) = (h["rd_min"].as_f64().unwrap(), h["rd_max"].as_f64().unwrap());
    assert!(
        0.5 < rd_min && rd_min <= rd_max && rd_max <= 0.75,
        "{rd_min} {rd_max}"
    );
    assert!(h["tyre_force_max"].as_f64().unwrap() > 1e4);
    assert!(h["wheel_spin_mean"].as_f64().unwrap() > 3.0);
    assert!(h["liftoff_time"].as_f64().unwrap() >= 0.0);
    assert_eq!(h["wheels"].as_object().unwrap().len(), 6);
    assert_eq!(s["run"]["rows"], 101);
    std::fs::remove_dir_all(out.parent().unwrap().parent().unwrap()).ok();
}

#[test]
fn every_shipped_scenario_runs() {
    for name in [
        "tractor-seedbed",
        "tractor-ploughed",
        "assembly-seedbed",
        "assembly-ploughed",
    ] {
        let out = temp_dir("cli-scenario", name);
        let s = run_scenario(
            &format!("scenarios/{name}.toml"),
            &["run.duration=0.05"],
            &out,
        );
        let sc = &s["scenario"];
        assert_eq!(sc["run"]["duration"], 0.05);
        assert_eq!(sc["tractor"]["preset"], "KhTZ-242K");
        assert_eq!(sc["tractor"]["articulation_angle"], 0.0);
        let assembly = name.starts_with("assembly");
        assert_eq!(sc["sower"]["enabled"], assembly, "{name}");
        assert_eq!(s["headline"]["sower"].is_object(), assembly, "{name}");
        let (head, rows) = header(&out);
        assert_eq!(head.iter().any(|h| h.starts_with("sower.")), assembly);
        assert_eq!(rows.len(), 11);
        std::fs::remove_dir_all(&out).ok();
    }
}

#[test]
fn overrides_take_effect() {
    let out = temp_dir("cli-scenario", "psi");
    let s = run_scenario(
        "scenarios/tractor-seedbed.toml",
        &["tractor.articulation_angle=0.1", "run.duration=1"],
        &out,
    );
    assert_eq!(s["scenario"]["tractor"]["articulation_angle"], 0.1);
    assert_eq!(s["scenario"]["run"]["duration"], 1.0);
    let (_, rows) = header(&out);
    assert_eq!(rows.len(), 201);
    // Turning: the heading changes.
    let yaw = s["headline"]["max_abs_yaw"].as_f64().unwrap();
    assert!(yaw > 1e-3, "{yaw}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn scenarios_not_shipped_run() {
    let dir = temp_dir("cli-scenario", "custom");
    // An ISO 8608 field with a seed, sower hitched, some tractor overrides.
    let iso = dir.join("iso.toml");
    std::fs::write(
        &iso,
        r#"
[run]
duration = 0.2
sample_rate = 100
[field]
kind = "iso8608"
class = "C"
seed = 11
length = 120.0
[tractor]
tyre.stiffness = 5e5
[sower]
"#,
    )
    .unwrap();
    let out = dir.join("iso-out");
    let s = run_scenario(iso.to_str().unwrap(), &[], &out);
    assert_eq!(s["scenario"]["field"]["seed"], 11);
    assert_eq!(s["scenario"]["field"]["class"], "C");
    assert_eq!(s["scenario"]["tractor"]["tyre"]["stiffness"], 5e5);
    assert_eq!(s["scenario"]["sower"]["preset"], "Vega-8 Profi");
    assert_eq!(header(&out).1.len(), 21);

    // A measured profile next to the scenario file, referenced relatively; the tractor alone.
    let mut csv = String::from("distance,left,right\n");
    for i in 0..=400 {
        let x = -20.0 + i as f64 * 0.25;
        csv.push_str(&format!(
            "{x},{},{}\n",
            0.01 * (1.3 * x).sin(),
            0.01 * (0.9 * x).cos()
        ));
    }
    std::fs::write(dir.join("profile.csv"), csv).unwrap();
    let file = dir.join("csv.toml");
    std::fs::write(
        &file,
        "[run]\nduration = 0.2\n[field]\nkind = \"csv\"\npath = \"profile.csv\"\n",
    )
    .unwrap();
    let out = dir.join("csv-out");
    let s = run_scenario(file.to_str().unwrap(), &["run.speed=2"], &out);
    let path = s["scenario"]["field"]["path"].as_str().unwrap();
    assert!(
        Path::new(path).is_absolute() && path.ends_with("profile.csv"),
        "{path}"
    );
    assert_eq!(s["scenario"]["run"]["speed"], 2.0);
    assert_eq!(s["scenario"]["sower"]["enabled"], false);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_scenarios_exit_2_with_one_line() {
    let dir = temp_dir("cli-scenario", "bad");
    let out = dir.join("out");
    let out_s = out.to_str().unwrap();
    let seedbed = "scenarios/tractor-seedbed.toml";
    let set = |kv: &'static str| vec!["simulate", seedbed, "--out", out_s, "--set", kv];
    assert_fails(
        &set("tractor.wheels.mass=3"),
        &[seedbed, "tractor.wheels", "unknown key"],
    );
    assert_fails(
        &set("tractor.tyre.stiffness=soft"),
        &[seedbed, "tractor.tyre.stiffness", "expected a number"],
    );
    assert_fails(
        &set("tractor.tyre.stiffness=-1"),
        &[seedbed, "tractor.tyre.stiffness: must be positive, got -1"],
    );
    assert_fails(
        &set("tractor.tyre.stiffness=nan"),
        &[seedbed, "tractor.tyre.stiffness", "finite"],
    );
    assert_fails(
        &set("run.duration=-1"),
        &[seedbed, "run.duration: must be positive, got -1"],
    );
    assert_fails(
        &set("field.kind=gravel"),
        &[seedbed, "field.kind", "gravel"],
    );
    assert_fails(
        &set("tractor.preset=MTZ-80"),
        &[seedbed, "tractor.preset", "MTZ-80"],
    );
    assert_fails(
        &set("tractor.articulation_angle=0.6"),
        &[seedbed, "tractor.articulation_angle", "30"],
    );
    assert_fails(&set("run.duration"), &["--set run.duration", "KEY=VALUE"]);

    // In the file itself.
    let bad = |name: &str, text: &str, needles: &[&str]| {
        let f = dir.join(name);
        std::fs::write(&f, text).unwrap();
        let fs = f.to_str().unwrap().to_string();
        let mut n: Vec<&str> = needles.to_vec();
        n.push(&fs);
        assert_fails(&["simulate", &fs, "--out", out_s], &n);
    };
    bad(
        "unknown.toml",
        "[tractor]\ntyre.stifness = 1\n",
        &["tractor.tyre.stifness"],
    );
    bad(
        "type.toml",
        "[run]\nduration = \"long\"\n",
        &["run.duration", "expected a number"],
    );
    bad(
        "neg.toml",
        "[tractor]\ntyre.stiffness = -450e3\n",
        &["tractor.tyre.stiffness", "must be positive"],
    );
    bad(
        "dur.toml",
        "[run]\nduration = -2\n",
        &["run.duration", "must be positive"],
    );
    bad(
        "kind.toml",
        "[field]\nkind = \"moon\"\n",
        &["field.kind", "moon"],
    );
    bad(
        "preset.toml",
        "[sower]\npreset = \"Vega-12\"\n",
        &["sower.preset", "Vega-12"],
    );
    bad(
        "syntax.toml",
        "[run\nduration = 1\n",
        &["TOML syntax error"],
    );
    bad(
        "skid.toml",
        "[tractor]\ntyre.traction.a1 = -1e-5\n",
        &["tractor.tyre.traction", "not increasing"],
    );
    assert!(!out.join("summary.json").exists());

    // Command-line misuse with a scenario.
    assert_fails(&["simulate", seedbed], &["--out", "required"]);
    assert_fails(
        &["simulate", seedbed, "--out", out_s, "--t-end", "1"],
        &["--t-end", "run.duration"],
    );
    assert_fails(
        &["simulate", "scenarios/none.toml", "--out", out_s],
        &["scenarios/none.toml"],
    );
    assert_fails(
        &[
            "simulate",
            "tests/data/trees/chain_5.urdf",
            "--t-end",
            "1",
            "--set",
            "run.duration=1",
        ],
        &["--set", "scenario"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Every key of the resolved scenarios (and of the iso8608 and csv fields) has a row in the
/// "Scenario files" section of docs/models.md, and its default there is the preset's value.
#[test]
fn docs_list_every_key_with_its_default() {
    use mta_models::scenario::Scenario;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let docs = std::fs::read_to_string(root.join("docs/models.md")).unwrap();
    let none: [&str; 0] = [];
    let mut tables = vec![
        Scenario::load(root.join("scenarios/assembly-seedbed.toml"), &none)
            .unwrap()
            .to_json(),
    ];
    for text in [
        "[field]\nkind = \"iso8608\"\nclass = \"C\"\nspacing = 0.05\n",
        "[field]\nkind = \"flat\"\n",
    ] {
        tables.push(
            Scenario::load_str(text, Path::new("t.toml"), root, &none)
                .unwrap()
                .to_json(),
        );
    }
    fn leaves(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
        match v.as_object() {
            Some(m) => m.iter().for_each(|(k, x)| {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(&p, x, out)
            }),
            None => out.push((prefix.to_string(), v.clone())),
        }
    }
    let mut keys = Vec::new();
    leaves("", &tables[0], &mut keys);
    for t in &tables[1..] {
        leaves("field", &t["field"], &mut keys);
    }
    keys.push(("field.path".into(), Value::Null));
    for (key, value) in keys {
        let row = docs
            .lines()
            .find(|l| l.starts_with(&format!("| `{key}` |")))
            .unwrap_or_else(|| panic!("docs/models.md has no row for `{key}`"));
        let default = row.split('|').nth(3).unwrap().trim();
        match &value {
            Value::Number(n) => {
                if let Ok(d) = default.parse::<f64>() {
                    let n = n.as_f64().unwrap();
                    if !key.starts_with("field.") || key == "field.height" {
                        assert_eq!(d, n, "{key}: docs say {default}, preset {n}");
                    }
                }
            }
            Value::String(s) if !key.starts_with("field.") => {
                assert_eq!(default, format!("`\"{s}\"`"), "{key}");
            }
            Value::Bool(b) => assert_eq!(default, b.to_string(), "{key}"),
            _ => {}
        }
    }
}

/// A run that fails (here: fixed-step RK4 with a step of 0.2 s, a tenth of the 2 s sample
/// interval: $h\omega$ = 2.9 to 3.9 is beyond RK4's stability limit of about 2.8 on the imaginary
/// axis for the modes of 2.3-3.1 Hz, 14-19.5 rad/s, that `mta modes` gives for this
/// scenario; at 0.1 s it is stable) exits 2 with one line, keeps the rows computed so far complete,
/// and writes no summary.
/// A working speed below the shipped ones (not a shipped scenario): at 0.5 m/s the tyres' slip
/// stiffness (growing as 1/v) makes a spin mode too fast for DOPRI5, which refuses; the
/// shipped method `auto` switches to Radau IIA and the governor still holds the speed.
#[test]
fn a_low_working_speed_runs_with_the_shipped_method() {
    let out = temp_dir("cli-scenario", "low-speed");
    let out_s = out.to_str().unwrap();
    let sets = ["--set", "run.duration=2", "--set", "run.speed=0.5"];
    let mut args = vec![
        "simulate",
        "scenarios/tractor-seedbed.toml",
        "--quiet",
        "--out",
        out_s,
    ];
    args.extend(sets);
    let o = mta(&args);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    // The one line `auto` prints even when quiet: where it switched.
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("switched from dopri5 to radau5"), "{err}");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["scenario"]["run"]["method"], "auto");
    assert_eq!(s["run"]["switch"]["to"], "radau5");
    assert_eq!(s["run"]["t_end_reached"], 2.0);
    let v = s["headline"]["mean_forward_speed"].as_f64().unwrap();
    assert!((v - 0.5).abs() < 0.02 * 0.5, "mean forward speed {v}");
    // The premise: DOPRI5 alone refuses this run (exit 2, one line naming radau5).
    args.extend(["--set", "run.method=dopri5"]);
    let o = mta(&args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("radau5"), "{err}");
    std::fs::remove_dir_all(&out).ok();
}

/// States the model does not describe end the run with exit 2 and one line, the rows up to
/// and including the sample that shows them kept: a tractor that turns over (8 m/s in a turn
/// at ψ = 0.2 on flat ground: the centrifugal moment m v²/R h exceeds the restoring m g t/2
/// at R ≈ 15 m) and a wheel pressed into the ground past its free radius (a front half-frame of
/// 100 t on tyres of 450 kN/m).
#[test]
fn an_overturned_or_sunk_machine_stops_the_run() {
    for (name, sets, needle, t_max) in [
        (
            "overturn",
            &[
                "field.kind=flat",
                "run.duration=12",
                "run.sample_rate=50",
                "tractor.articulation_angle=0.2",
                "run.speed=8",
            ][..],
            "front half-frame overturned at t = ",
            3.0,
        ),
        (
            "sunk",
            &[
                "field.kind=flat",
                "run.duration=2",
                "tractor.front.mass=1e5",
            ][..],
            "centre of wheel fl went below the ground",
            0.5,
        ),
    ] {
        let out = temp_dir("cli-scenario", name);
        let mut args = vec![
            "simulate",
            "scenarios/tractor-seedbed.toml",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        for s in sets {
            args.extend(["--set", s]);
        }
        let o = mta(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(err.contains(needle), "{name}: {err}");
        assert!(err.contains("simulation failed"), "{name}: {err}");
        let (head, rows) = header(&out);
        assert!(!rows.is_empty(), "{name}");
        assert!(rows.iter().all(|r| r.len() == head.len()), "{name}");
        let t_last = rows.last().unwrap()[0];
        assert!(t_last < t_max, "{name}: last row at {t_last}");
        if name == "overturn" {
            // The last row is the one that shows it: the front frame rolled past 90°.
            let roll = head.iter().position(|c| c == "front.roll").unwrap();
            let pitch = head.iter().position(|c| c == "front.pitch").unwrap();
            let (r, p) = (rows.last().unwrap()[roll], rows.last().unwrap()[pitch]);
            assert!(r.cos() * p.cos() < 0.0, "roll {r}, pitch {p}");
            assert!(
                rows.iter()
                    .rev()
                    .skip(1)
                    .all(|row| row[roll].cos() * row[pitch].cos() >= 0.0)
            );
        }
        assert!(!out.join("summary.json").exists(), "{name}");
        std::fs::remove_dir_all(&out).ok();
    }
}

#[test]
fn a_failing_run_keeps_its_rows_and_writes_no_summary() {
    let out = temp_dir("cli-scenario", "fail");
    // A summary of an earlier run in the same directory must not survive.
    std::fs::write(out.join("summary.json"), "{}").unwrap();
    let o = mta(&[
        "simulate",
        "scenarios/tractor-seedbed.toml",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "run.method=rk4",
        "--set",
        "run.sample_rate=0.5",
        "--set",
        "run.max_step=0.2",
        "--set",
        "run.duration=30",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("simulation failed"), "{err}");
    assert!(err.contains("tractor-seedbed.toml"), "{err}");
    let (head, rows) = header(&out);
    assert_eq!(head[0], "t");
    // 16 rows (t = 0, 2, ..., 30 s) if the run had finished.
    assert!(!rows.is_empty() && rows.len() < 16, "{}", rows.len());
    assert!(rows.iter().all(|r| r.len() == head.len()));
    assert!(!out.join("summary.json").exists());
    assert!(!out.join("summary.json.tmp").exists());
    std::fs::remove_dir_all(&out).ok();
}

/// Summaries are re-read (`--json` prints the summary.json just written, the tests compare
/// them): the JSON parser must give back the double that was written. This number came out of
/// an interrupted run and was parsed one ulp off by serde_json's default float parser.
#[test]
fn summary_floats_survive_a_round_trip() {
    for text in [
        "1.8235224041322598e-11",
        "0.1",
        "2.79451266151586",
        "5e-324",
        "1.7976931348623157e308",
    ] {
        let v: Value = serde_json::from_str(text).unwrap();
        // Rust's own parser rounds correctly.
        let exact: f64 = text.parse().unwrap();
        assert_eq!(v.as_f64(), Some(exact), "{text} parsed as {v}");
    }
}

/// A reader that closes stdout early (`| head`) is not an error: `--json` used to panic
/// (`failed printing to stdout: Broken pipe`, exit 101).
#[test]
fn json_to_a_closed_pipe_is_not_a_panic() {
    let out = temp_dir("cli-scenario", "pipe");
    let out_s = out.to_str().unwrap();
    let args = [
        "simulate",
        "scenarios/tractor-seedbed.toml",
        "--set",
        "run.duration=0.3",
        "--out",
        out_s,
        "--json",
        "-q",
    ];
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("runs");
    // Close the read end before the summary is printed.
    drop(child.stdout.take());
    let o = child.wait_with_output().expect("waits");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.join("summary.json").is_file());
}

/// A second run into a folder another run is writing to is refused before it touches a file
/// (three runs into one `--out` interleaved their rows silently). The other run is played by
/// this test holding the folder's lock.
#[test]
fn a_folder_in_use_by_another_run_is_refused() {
    let out = temp_dir("cli-scenario", "busy");
    let lock = std::fs::File::create(out.join(".mta-lock")).unwrap();
    lock.lock().unwrap();
    std::fs::write(out.join("summary.json"), "{}").unwrap();
    let out_s = out.to_str().unwrap();
    assert_fails(
        &[
            "simulate",
            "scenarios/tractor-seedbed.toml",
            "--set",
            "run.duration=0.2",
            "--out",
            out_s,
            "-q",
        ],
        &[out_s, "another mta run"],
    );
    // The other run's files are untouched.
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        "{}"
    );
    assert!(!out.join("timeseries.csv").exists());
    lock.unlock().unwrap();
}

/// A directory where the run writes `summary.json.tmp` (at its end) is refused before the run
/// starts, touching nothing: it used to run to the end, rewriting `timeseries.csv`, and fail
/// then.
#[test]
fn a_directory_at_the_summarys_temporary_file_is_refused_before_the_run() {
    let out = temp_dir("cli-scenario", "summary-tmp-dir");
    std::fs::create_dir(out.join("summary.json.tmp")).unwrap();
    std::fs::write(out.join("timeseries.csv"), "old").unwrap();
    let out_s = out.to_str().unwrap();
    let tmp = out.join("summary.json.tmp");
    assert_fails(
        &[
            "simulate",
            "scenarios/tractor-seedbed.toml",
            "--set",
            "run.duration=0.2",
            "--out",
            out_s,
        ],
        &[tmp.to_str().unwrap(), "is a directory"],
    );
    assert_eq!(
        std::fs::read_to_string(out.join("timeseries.csv")).unwrap(),
        "old"
    );
}
