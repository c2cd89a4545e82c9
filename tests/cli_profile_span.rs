//! `mta profile analyse` (and a scenario's CSV field) on a profile whose distances are finite
//! but whose span is not (`-1e308` to `1e308` overflows): the error says so, not "heights must
//! be finite".

mod common;

use common::{assert_refusal, mta, temp_dir};

use mta::profile_cmd::analyse;
use mta_models::terrain::TwoTrackSamples;

/// Refused with one line naming `needles`, and not as a matter of the heights.
fn assert_fails(args: &[&str], needles: &[&str]) {
    let o = mta(args);
    assert_refusal(args, &o, needles);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("heights"), "{args:?}: {err}");
}

#[test]
fn profile_analyse_names_an_infinite_distance_span() {
    let dir = temp_dir("cli-profile-span", "analyse");
    for (name, text) in [
        ("two.csv", "distance,left,right\n-1e308,0,0\n1e308,0,0\n"),
        // Three rows: the resampling path used to report "3 samples every inf m", exit 0.
        (
            "three.csv",
            "distance,left,right\n-1e308,0,0\n0,0.1,0\n1e308,0,0\n",
        ),
    ] {
        let csv = dir.join(name);
        std::fs::write(&csv, text).unwrap();
        let csv = csv.to_str().unwrap();
        assert_fails(
            &["profile", "analyse", csv],
            &[name, "distance", "span", "not finite", "-1e308", "1e308"],
        );
        assert_fails(&["profile", "analyse", csv, "--json"], &[name, "span"]);
    }
}

#[test]
fn scenario_csv_field_names_an_infinite_distance_span() {
    let dir = temp_dir("cli-profile-span", "scenario");
    std::fs::write(
        dir.join("big.csv"),
        "distance,left,right\n-1e308,0,0\n1e308,0,0\n",
    )
    .unwrap();
    let scenario = dir.join("s.toml");
    std::fs::write(
        &scenario,
        "[run]\nduration = 0.2\n[field]\nkind = \"csv\"\npath = \"big.csv\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    assert_fails(
        &[
            "simulate",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ],
        &["field.path", "big.csv", "span", "not finite"],
    );
    assert!(!out.exists(), "nothing written on bad input");
}

#[test]
fn analyse_of_samples_with_an_infinite_span_says_so() {
    let s = TwoTrackSamples {
        distance: vec![-1e308, 1e308],
        left: vec![0.0; 2],
        right: vec![0.0; 2],
    };
    let e = analyse(&s, 2.8, "in-memory").unwrap_err().to_string();
    assert!(
        e.contains("span") && e.contains("not finite") && !e.contains("heights"),
        "{e}"
    );
    // Too few samples is an error, not a panic.
    let e = analyse(&TwoTrackSamples::default(), 2.8, "empty")
        .unwrap_err()
        .to_string();
    assert!(e.contains("two rows"), "{e}");
}

/// Heights that are finite but whose squares overflow (±1e300) are refused, not reported
/// as `std inf` and a PSD of nulls.
#[test]
fn profile_analyse_refuses_heights_whose_squares_overflow() {
    let dir = temp_dir("cli-profile-span", "huge");
    let csv = dir.join("huge.csv");
    std::fs::write(
        &csv,
        "distance,left,right\n0,1e300,0\n1,-1e300,0\n2,1e300,0\n3,0,0\n",
    )
    .unwrap();
    for json in [false, true] {
        let mut args = vec!["profile", "analyse", csv.to_str().unwrap()];
        if json {
            args.push("--json");
        }
        let o = mta(&args);
        assert_refusal(&args, &o, &["huge.csv", "heights too large"]);
    }
}
