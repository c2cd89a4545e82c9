//! `mta simulate SCENARIO.toml`: integrator tolerances of 100 % or more and runs of more than
//! 1e8 output samples are refused (exit 2, one line naming the key) instead of giving garbage
//! or writing gigabytes.

mod common;

use std::path::Path;
use std::process::Output;

use common::{assert_refusal, mta_watched, temp_dir};

/// `mta simulate scenarios/tractor-seedbed.toml --out OUT` with `sets`, stopped if it runs on
/// ([`mta_watched`] on its `timeseries.csv`).
fn simulate(out: &Path, sets: &[&str]) -> Option<Output> {
    let out_s = out.to_str().unwrap();
    let mut args = vec![
        "simulate",
        "scenarios/tractor-seedbed.toml",
        "--out",
        out_s,
        "-q",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    mta_watched(&args, &out.join("timeseries.csv"))
}

/// Refused with one line naming `needles`, before anything is written.
fn assert_refused(name: &str, sets: &[&str], needles: &[&str]) {
    let dir = temp_dir("cli-run-options", name);
    let out = dir.join("run");
    let o = simulate(&out, sets)
        .unwrap_or_else(|| panic!("{sets:?}: still running (stopped), not refused"));
    assert_refusal(sets, &o, needles);
    assert!(!out.join("summary.json").exists(), "{sets:?}: no summary");
    assert!(
        !out.join("timeseries.csv").exists(),
        "{sets:?}: no time series"
    );
    let _ = std::fs::remove_dir_all(&dir);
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
        &["run.duration=1e7", "run.max_step=1"],
        &["run.sample_rate", "run.duration", "1e8"],
    );
}

#[test]
fn simulate_refuses_a_max_step_too_small_to_finish() {
    // 1e-300 made no progress on t and ran on, deaf to one SIGINT, for its 5e7 steps.
    for (name, step) in [("step-1e-300", "1e-300"), ("step-1e-9", "1e-9")] {
        assert_refused(
            name,
            &["run.duration=1", &format!("run.max_step={step}")],
            &["run.max_step", "5e7"],
        );
    }
}

#[test]
fn simulate_accepts_tolerances_below_one() {
    let dir = temp_dir("cli-run-options", "ok");
    let out = dir.join("run");
    let o = simulate(
        &out,
        &["run.duration=0.2", "run.rtol=1e-3", "run.sample_rate=100"],
    )
    .expect("finishes");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("summary.json").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
