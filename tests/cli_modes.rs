//! `mta modes`: the table, the JSON and the one-line errors.

use std::process::Command;

fn mta() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mta"))
}

#[test]
fn json_modes_are_positive_sorted_and_named() {
    let out = mta()
        .args(["modes", "scenarios/tractor-seedbed.toml", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert!(modes.len() >= 3, "{v}");
    let f: Vec<f64> = modes
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    assert!(f.iter().all(|&x| x > 0.0), "{f:?}");
    assert!(f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
    for m in modes {
        let z = m["damping_ratio"].as_f64().unwrap();
        assert!((0.0..1.0).contains(&z), "{m}");
        let shape = m["shape"].as_object().unwrap();
        for key in ["bounce", "roll", "pitch", "oscillation_roll", "spin_fl"] {
            assert!(shape.contains_key(key), "{key} missing in {m}");
        }
        let largest = shape
            .values()
            .map(|x| x.as_f64().unwrap().abs())
            .fold(0.0, f64::max);
        assert!((largest - 1.0).abs() < 1e-12, "{m}");
    }
    // The bounce mode of the preset: sqrt(4 C_w / m) / 2 pi = 2.30 Hz (docs/models.md).
    let bounce = modes
        .iter()
        .find(|m| m["shape"]["bounce"].as_f64().unwrap() == 1.0)
        .expect("a bounce mode");
    let fb = bounce["frequency_hz"].as_f64().unwrap();
    assert!((fb - 2.30).abs() < 0.05, "bounce {fb} Hz");
    assert_eq!(v["rolling_regularised"], true);
}

#[test]
fn table_and_overrides() {
    let out = mta()
        .args([
            "modes",
            "scenarios/assembly-seedbed.toml",
            "--set",
            "tractor.tyre.stiffness=400e3",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("frequency/Hz"), "{text}");
    assert!(text.contains("bounce"), "{text}");
    assert!(text.contains("sower_pitch"), "{text}");
}

#[test]
fn errors_are_one_line_with_status_2() {
    for (args, needle) in [
        (
            vec![
                "modes",
                "scenarios/tractor-seedbed.toml",
                "--set",
                "tractor.tyre.stifness=1",
            ],
            "tractor.tyre.stifness",
        ),
        (vec!["modes", "no/such/file.toml"], "no/such/file.toml"),
        (
            vec![
                "modes",
                "scenarios/tractor-seedbed.toml",
                "--set",
                "tractor.tyre.stiffness=-1",
            ],
            "tractor.tyre.stiffness",
        ),
    ] {
        let out = mta().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
        assert!(out.stdout.is_empty());
    }
}
