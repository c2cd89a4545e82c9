//! `mta profile generate` / `mta profile analyse`: the round trip recovers the paper fields'
//! statistics (MODELS.md §2) and the class of an ISO 8608 profile; errors are one line, exit 2.

mod common;

use common::{mta, temp_dir};

use std::path::Path;

use serde_json::Value;

fn ok(args: &[&str]) -> String {
    let o = mta(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn analyse_json(file: &Path) -> Value {
    let out = ok(&["profile", "analyse", file.to_str().unwrap(), "--json"]);
    assert_eq!(out.lines().count(), 1, "one JSON object: {out}");
    serde_json::from_str(&out).unwrap()
}

fn within(x: f64, target: f64, tol: f64, what: &str) {
    assert!(
        (x / target - 1.0).abs() <= tol,
        "{what}: {x} vs {target} (more than {} %)",
        100.0 * tol
    );
}

#[test]
fn paper_fields_round_trip_within_5_percent() {
    let dir = temp_dir("cli-profile", "paper");
    // MODELS.md §2: range, median, standard deviation.
    for (kind, range, median, std) in [
        ("paper-ploughed", 0.135, 0.0503, 0.03),
        ("paper-seedbed", 0.115, 0.0252, 0.025),
    ] {
        let csv = dir.join(format!("{kind}.csv"));
        ok(&[
            "profile",
            "generate",
            "--field",
            kind,
            "--out",
            csv.to_str().unwrap(),
        ]);
        let text = std::fs::read_to_string(&csv).unwrap();
        assert_eq!(text.lines().next(), Some("distance,left,right"));
        let a = analyse_json(&csv);
        assert_eq!(a["samples"], 5600, "{kind}: 56 m every 0.01 m");
        for track in ["left", "right"] {
            let s = &a[track]["stats"];
            let what = format!("{kind} {track}");
            within(s["range"].as_f64().unwrap(), range, 0.05, &what);
            within(s["median"].as_f64().unwrap(), median, 0.05, &what);
            within(s["std"].as_f64().unwrap(), std, 0.05, &what);
            let peaks = a[track]["peaks"].as_array().unwrap();
            assert!(!peaks.is_empty() && peaks.len() <= 4, "{what}: {peaks:?}");
        }
        assert_eq!(
            a["psd_frequency"].as_array().unwrap().len(),
            a["left"]["psd"].as_array().unwrap().len()
        );
    }
    // The seedbed's stated harmonic: 0.02 m at 12.7 Hz at 2.8 m/s.
    let a = analyse_json(&dir.join("paper-seedbed.csv"));
    let peaks = a["left"]["peaks"].as_array().unwrap();
    assert!(
        peaks
            .iter()
            .any(|p| (p["f"].as_f64().unwrap() - 12.7).abs() < 0.05
                && (p["amplitude"].as_f64().unwrap() - 0.02).abs() < 1e-3),
        "{peaks:?}"
    );
}

#[test]
fn iso8608_class_is_recovered_and_plotted() {
    let dir = temp_dir("cli-profile", "iso");
    for (class, seed) in [("C", "1"), ("E", "7")] {
        let csv = dir.join(format!("{class}.csv"));
        ok(&[
            "profile",
            "generate",
            "--field",
            "iso8608",
            "--class",
            class,
            "--seed",
            seed,
            "--length",
            "100",
            "--spacing",
            "0.02",
            "--out",
            csv.to_str().unwrap(),
        ]);
        let a = analyse_json(&csv);
        assert_eq!(a["samples"], 5000);
        assert_eq!(a["iso8608"]["class"], class, "{a:?}");
        for track in ["left", "right"] {
            assert_eq!(a[track]["iso8608"]["class"], class);
        }
    }
    // Text report and picture.
    let png = dir.join("c.png");
    let text = ok(&[
        "profile",
        "analyse",
        dir.join("C.csv").to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(text.contains("class C"), "{text}");
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG"), "a PNG");
}

#[test]
fn bad_input_is_one_line_exit_2() {
    let dir = temp_dir("cli-profile", "bad");
    let out = dir.join("x.csv");
    let out = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["profile", "generate", "--field", "gravel", "--out", out],
            "--field gravel",
        ),
        (
            vec![
                "profile", "generate", "--field", "iso8608", "--class", "Z", "--out", out,
            ],
            "--class Z",
        ),
        (
            vec![
                "profile",
                "generate",
                "--field",
                "flat",
                "--spacing",
                "-1",
                "--out",
                out,
            ],
            "--spacing",
        ),
        (
            vec!["profile", "analyse", "no-such-profile.csv"],
            "no-such-profile.csv",
        ),
    ] {
        let o = mta(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("mta: ") && err.contains(needle), "{err}");
    }
}

/// A picture that cannot be written: one line with the file and the system's reason, not
/// plotters' Debug text (`backend error: Drawing backend error: ImageError(IoError(Os {
/// code: 2, kind: NotFound, ... }))`).
#[test]
fn an_unwritable_plot_is_one_readable_line() {
    let dir = temp_dir("cli-profile", "unwritable-plot");
    let csv = dir.join("flat.csv");
    let csv_s = csv.to_str().unwrap();
    ok(&["profile", "generate", "--field", "flat", "--out", csv_s]);
    // A folder where the picture should go.
    let plot = dir.join("taken.png");
    std::fs::create_dir_all(&plot).unwrap();
    let plot_s = plot.to_str().unwrap();
    let args = ["profile", "analyse", csv_s, "--plot", plot_s];
    let o = mta(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    let os = std::io::Error::from_raw_os_error(21).to_string();
    assert_eq!(err, format!("mta: cannot draw {plot_s}: {os}\n"));
    std::fs::remove_dir_all(&dir).ok();
}
