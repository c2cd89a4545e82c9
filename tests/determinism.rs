//! Determinism (issue "reliability", item 5): the same inputs give bit-identical outputs
//! across runs of the tool. (Across `--jobs` for sweeps: `tests/cli_sweep.rs`; the random
//! ISO 8608 fields per seed: `crates/mta-models/tests/terrain_iso8608.rs`.)

use std::path::PathBuf;
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mta-determinism-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `mta simulate` on `scenario` with `sets` into a fresh folder; returns the bytes of
/// `timeseries.csv` and `summary.json` without its one machine-dependent value, the wall time.
fn run(tag: &str, scenario: &str, sets: &[&str]) -> (Vec<u8>, serde_json::Value) {
    let out = temp_dir(tag).join("run");
    let mut args = vec![
        "simulate",
        scenario,
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(&args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read(out.join("timeseries.csv")).unwrap();
    let mut summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let wall = summary["run"]
        .as_object_mut()
        .unwrap()
        .remove("wall_time")
        .expect("wall_time recorded");
    assert!(wall.as_f64().unwrap() > 0.0);
    (csv, summary)
}

#[test]
fn a_scenario_run_twice_gives_identical_files() {
    // The assembly on the seedbed (tabulated field, constraints, partition switching) and on
    // a random ISO 8608 field (seeded), each twice in separate processes.
    for (tag, sets) in [
        ("seedbed", vec!["run.duration=1.5", "run.settle=0.5"]),
        (
            "iso",
            vec![
                "run.duration=1.5",
                "run.settle=0.5",
                "field.kind=\"iso8608\"",
                "field.class=\"C\"",
                "field.seed=7",
            ],
        ),
    ] {
        let (csv_a, sum_a) = run(
            &format!("{tag}-a"),
            "scenarios/assembly-seedbed.toml",
            &sets,
        );
        let (csv_b, sum_b) = run(
            &format!("{tag}-b"),
            "scenarios/assembly-seedbed.toml",
            &sets,
        );
        assert!(csv_a.len() > 1000, "{tag}: {} bytes", csv_a.len());
        assert!(csv_a == csv_b, "{tag}: timeseries.csv differs between runs");
        assert_eq!(sum_a, sum_b, "{tag}: summary.json differs between runs");
    }
}
