//! `mta sweep` resuming: a finished case is reused only when its fully resolved scenario is
//! the one it would run now. After an edit of the base scenario the sweep stops (exit 2, one
//! line naming the case and the first key that differs) and leaves the old result alone; bad
//! run options of a case stop the sweep before any case runs.

mod common;

use common::{assert_fails, assert_refusal, mta_watched, ok_json, temp_dir};

use std::path::{Path, PathBuf};

use serde_json::Value;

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

#[test]
fn sweep_resume_refuses_a_case_run_before_the_base_changed() {
    let dir = temp_dir("cli-sweep-stale", "base");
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
    let dir = temp_dir("cli-sweep-stale", "options");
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
        assert_refusal(&args, &o, needles);
        assert!(!written, "{set:?}: nothing written on bad input");
    }
}
