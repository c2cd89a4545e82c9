//! `mta simulate SCENARIO.toml`: integrator tolerances of 100 % or more and runs of more than
//! 1e8 output samples are refused (exit 2, one line naming the key) instead of giving garbage
//! or writing gigabytes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mta-cli-run-options-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn args<'a>(out: &'a str, sets: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "simulate",
        "scenarios/tractor-seedbed.toml",
        "--out",
        out,
        "-q",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    args
}

/// Runs `mta simulate` and stops it (this test's own child) if it is still running after
/// 30 s or its `timeseries.csv` passes 10 MB: without the check a run of 2e10 samples would
/// fill the disk. `None` if it had to be stopped.
fn simulate_watched(out: &Path, sets: &[&str]) -> Option<Output> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(args(out.to_str().unwrap(), sets))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    let started = Instant::now();
    let csv = out.join("timeseries.csv");
    loop {
        if child.try_wait().expect("waits").is_some() {
            return Some(child.wait_with_output().expect("output"));
        }
        let big = std::fs::metadata(&csv).is_ok_and(|m| m.len() > 10_000_000);
        if big || started.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn assert_refused(name: &str, sets: &[&str], needles: &[&str]) {
    let dir = temp_dir(name);
    let out = dir.join("run");
    let o = simulate_watched(&out, sets);
    let csv_len = std::fs::metadata(out.join("timeseries.csv")).map_or(0, |m| m.len());
    let summary = out.join("summary.json").exists();
    let _ = std::fs::remove_dir_all(&dir);
    let o = o.unwrap_or_else(|| panic!("{sets:?}: still running (stopped), not refused"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{sets:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{sets:?}: {err}");
    assert!(
        err.starts_with("mta: ") && !err.contains("panicked"),
        "{err}"
    );
    for n in needles {
        assert!(err.contains(n), "{sets:?}: `{n}` not in {err}");
    }
    assert!(!summary, "{sets:?}: no summary of a refused run");
    assert!(csv_len < 10_000, "{sets:?}: at most the header written");
}

#[test]
fn simulate_refuses_rtol_of_one_or_more() {
    // Radau IIA with rtol = atol = 1e30 used to exit 0 with the tractor 2e7 m up.
    assert_refused(
        "rtol-1e30",
        &[
            "run.duration=1",
            "run.method=radau5",
            "run.rtol=1e30",
            "run.atol=1e30",
        ],
        &["run.rtol", "below 1"],
    );
    assert_refused(
        "rtol-1",
        &["run.duration=1", "run.rtol=1"],
        &["run.rtol", "below 1"],
    );
    // Still refused: zero, negative and NaN tolerances.
    for (name, rtol) in [("rtol-0", "0"), ("rtol-neg", "-1e-6"), ("rtol-nan", "nan")] {
        assert_refused(
            name,
            &["run.duration=1", &format!("run.rtol={rtol}")],
            &["run.rtol"],
        );
    }
}

#[test]
fn simulate_refuses_more_than_1e8_output_samples() {
    assert_refused(
        "rate-1e9",
        &["run.sample_rate=1e9"],
        &["run.sample_rate", "1e8"],
    );
    assert_refused(
        "duration-1e7",
        &["run.duration=1e7"],
        &["run.sample_rate", "run.duration", "1e8"],
    );
}

#[test]
fn simulate_accepts_tolerances_below_one() {
    let dir = temp_dir("ok");
    let out = dir.join("run");
    let o = simulate_watched(
        &out,
        &["run.duration=0.2", "run.rtol=1e-3", "run.sample_rate=100"],
    )
    .expect("finishes");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("summary.json").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
