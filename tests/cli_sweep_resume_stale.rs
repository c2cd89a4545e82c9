//! `mta sweep` resuming: a finished case is reused only when its fully resolved scenario is
//! the one it would run now. After an edit of the base scenario the sweep stops (exit 2, one
//! line naming the case and the first key that differs) and leaves the old result alone; bad
//! run options of a case stop the sweep before any case runs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

fn mta(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mta-cli-sweep-stale-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `base_copy.toml` (a copy of scenarios/tractor-seedbed.toml) and a one-case sweep over it.
fn sweep_over_copy(dir: &Path) -> (PathBuf, PathBuf) {
    let base = dir.join("base_copy.toml");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/tractor-seedbed.toml"),
        &base,
    )
    .unwrap();
    let sweep = dir.join("copy.toml");
    std::fs::write(
        &sweep,
        "base = \"base_copy.toml\"\n[parameters]\n\"run.speed\" = [2.0]\n",
    )
    .unwrap();
    (sweep, base)
}

fn sweep_args<'a>(sweep: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["sweep", sweep, "--out", out, "-q", "--json"];
    v.extend_from_slice(extra);
    v
}

fn ok_json(args: &[&str]) -> Value {
    let o = mta(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Runs `mta args` and stops it (this test's own child) if it is still running after 30 s or
/// `watch` passes 10 MB: without the checks a case of 2e10 samples would fill the disk. `None`
/// if it had to be stopped.
fn mta_watched(args: &[&str], watch: &Path) -> Option<Output> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    let started = Instant::now();
    loop {
        if child.try_wait().expect("waits").is_some() {
            return Some(child.wait_with_output().expect("output"));
        }
        let big = std::fs::metadata(watch).is_ok_and(|m| m.len() > 10_000_000);
        if big || started.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Exit status 2, nothing on stdout and exactly one line on stderr containing every `needle`.
fn assert_fails(args: &[&str], needles: &[&str]) {
    assert_fails_with(args, &mta(args), needles);
}

/// As [`assert_fails`] for the output `o` of `mta args`.
fn assert_fails_with(args: &[&str], o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        o.stdout.is_empty(),
        "{args:?}: stdout {}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(
        err.starts_with("mta: ") && !err.contains("panicked"),
        "{err}"
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` not in {err}");
    }
}

#[test]
fn sweep_resume_refuses_a_case_run_before_the_base_changed() {
    let dir = temp_dir("base");
    let (sweep, base) = sweep_over_copy(&dir);
    let out = dir.join("o");
    let (sweep_s, out_s) = (sweep.to_str().unwrap(), out.to_str().unwrap());
    let args = sweep_args(sweep_s, out_s, &["--set", "run.duration=1"]);

    let r = ok_json(&args);
    assert_eq!((&r["run"], &r["skipped"]), (&1.into(), &0.into()));
    // Unchanged: the case is reused.
    let r = ok_json(&args);
    assert_eq!((&r["run"], &r["skipped"]), (&0.into(), &1.into()));
    let summary = out.join("case-0000/summary.json");
    let before = std::fs::read(&summary).unwrap();
    let csv_before = std::fs::read(out.join("summary.csv")).unwrap();

    // The base scenario changes under the same sweep file and --set: not reused.
    let text = std::fs::read_to_string(&base).unwrap();
    let edited = text.replacen(
        "preset = \"KhTZ-242K\"",
        "preset = \"KhTZ-242K\"\nfront.mass = 9000.0",
        1,
    );
    assert_ne!(edited, text, "the base has a [tractor] preset line");
    std::fs::write(&base, edited).unwrap();
    assert_fails(
        &args,
        &[
            "case 0",
            "case-0000",
            "tractor.front.mass",
            "9000",
            "base_copy.toml",
        ],
    );
    // The old result is neither reused nor overwritten.
    assert_eq!(std::fs::read(&summary).unwrap(), before);
    assert_eq!(std::fs::read(out.join("summary.csv")).unwrap(), csv_before);

    // Deleting the case's folder runs it again, with the new base.
    std::fs::remove_dir_all(out.join("case-0000")).unwrap();
    let r = ok_json(&args);
    assert_eq!((&r["run"], &r["skipped"]), (&1.into(), &0.into()));
    let s: Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    assert_eq!(
        s["scenario"]["tractor"]["front"]["mass"].as_f64(),
        Some(9000.0)
    );
    let r = ok_json(&args);
    assert_eq!((&r["run"], &r["skipped"]), (&0.into(), &1.into()));
}

#[test]
fn sweep_checks_every_cases_run_options_before_running_any() {
    let dir = temp_dir("options");
    let (sweep, _) = sweep_over_copy(&dir);
    let out = dir.join("o");
    let (sweep_s, out_s) = (sweep.to_str().unwrap(), out.to_str().unwrap());
    for (set, needles) in [
        (
            &["--set", "run.rtol=1e30", "--set", "run.atol=1e30"][..],
            &["case 0", "run.rtol", "below 1", "1e30", "(from --set)"][..],
        ),
        (&["--set", "run.rtol=1"], &["run.rtol", "below 1"]),
        (
            &["--set", "run.sample_rate=1e9"],
            &["run.sample_rate", "1e8", "(from --set)"],
        ),
    ] {
        let args = sweep_args(sweep_s, out_s, set);
        let o = mta_watched(&args, &out.join("case-0000/timeseries.csv"));
        let written = out.exists();
        let _ = std::fs::remove_dir_all(&out);
        let o = o.unwrap_or_else(|| panic!("{set:?}: still running (stopped), not refused"));
        assert_fails_with(&args, &o, needles);
        assert!(!written, "{set:?}: nothing written on bad input");
    }
}
