//! `mta inspect` on bad input: exit status 2 and exactly one line on stderr that names the
//! file and the culprit (joint, link, or line and column), with no panic message and no
//! backtrace — even with `RUST_BACKTRACE=1` set.
//!
//! JSON cannot hold NaN or infinity: `NaN` is a syntax error and serde_json rejects a number
//! such as `1e999` that overflows `f64` ("number out of range" with line and column) rather
//! than reading it as infinity. So a non-finite value never reaches the state-file checks
//! through the CLI; that check (`StateFileError::NonFinite`) is tested through the library.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use mta::state_file::{StateFile, StateFileError};

fn good_model() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/trees/chain_2.urdf")
}

/// A fresh directory for one test's files, removed when dropped.
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(test: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("mta-cli-inspect-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn mta(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("runs mta")
}

fn inspect(model: &Path, state: Option<&Path>) -> Output {
    let mut args = vec![std::ffi::OsStr::new("inspect"), model.as_os_str()];
    if let Some(s) = state {
        args.push("--state".as_ref());
        args.push(s.as_os_str());
    }
    mta(&args)
}

/// Exit status 2, nothing on stdout, one stderr line containing every `needle`.
fn assert_one_line_error(out: &Output, needles: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(out.stdout.is_empty(), "stdout not empty");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("backtrace") && !stderr.contains("RUST_"),
        "panic or backtrace: {stderr}"
    );
    assert!(
        stderr.ends_with('\n'),
        "stderr ends with a newline: {stderr:?}"
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "exactly one line: {stderr:?}");
    assert!(lines[0].starts_with("mta: "), "{stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "'{n}' missing from: {stderr}");
    }
    lines[0].to_string()
}

#[test]
fn good_input_succeeds() {
    let dir = scratch("good");
    let state = write(&dir, "s.json", r#"{"q": {"j1": 0.5}, "v": {"j4": -1.0}}"#);
    for out in [
        inspect(&good_model(), Some(&state)),
        inspect(&good_model(), None),
    ] {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stderr.is_empty());
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["joints"], serde_json::json!(["j1", "j4"]));
    }
}

#[test]
fn missing_model_file() {
    let dir = scratch("missing-model");
    let path = dir.join("no_such_model.urdf");
    let line = assert_one_line_error(&inspect(&path, None), &[path.to_str().unwrap()]);
    assert!(
        line.contains("No such file") || line.contains("not found"),
        "{line}"
    );
}

#[test]
fn missing_state_file() {
    let dir = scratch("missing-state");
    let path = dir.join("no_such_state.json");
    assert_one_line_error(
        &inspect(&good_model(), Some(&path)),
        &[path.to_str().unwrap()],
    );
}

#[test]
fn malformed_urdf() {
    let dir = scratch("malformed-urdf");
    for (i, text) in [
        "<robot name=\"x\"><link name=\"a\"></link><link name=\"b\"",
        "<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n",
        "",
    ]
    .iter()
    .enumerate()
    {
        let p = write(&dir, &format!("bad{i}.urdf"), text);
        assert_one_line_error(&inspect(&p, None), &[p.to_str().unwrap(), "malformed URDF"]);
    }
}

#[test]
fn invalid_urdf_model_names_the_element() {
    let dir = scratch("invalid-urdf");
    let model = std::fs::read_to_string(good_model()).unwrap();
    // A mimic tag on joint j4.
    let mimic = model.replacen(
        "<joint name=\"j4\" type=\"prismatic\">",
        "<joint name=\"j4\" type=\"prismatic\"><mimic joint=\"j1\"/>",
        1,
    );
    assert_ne!(mimic, model, "the fixture has a prismatic joint j4");
    let p = write(&dir, "mimic.urdf", &mimic);
    assert_one_line_error(&inspect(&p, None), &[p.to_str().unwrap(), "j4", "mimic"]);
    // A negative mass on the tool link.
    let neg = negate_first_mass_after(&model, "<link name=\"tool\">");
    let p = write(&dir, "negative_mass.urdf", &neg);
    assert_one_line_error(
        &inspect(&p, None),
        &[p.to_str().unwrap(), "tool", "negative mass"],
    );
}

fn negate_first_mass_after(text: &str, marker: &str) -> String {
    let start = text.find(marker).expect("marker");
    let rel = text[start..].find("<mass value=\"").expect("mass") + start;
    let at = rel + "<mass value=\"".len();
    format!("{}-{}", &text[..at], &text[at..])
}

#[test]
fn state_with_unknown_joint() {
    let dir = scratch("unknown-joint");
    for (section, text) in [
        ("q", r#"{"q": {"j1": 0.1, "elbow": 0.2}}"#),
        ("v", r#"{"v": {"fix2": 1.0}}"#),
        ("tau", r#"{"tau": {"J1": 1.0}}"#),
    ] {
        let p = write(&dir, &format!("{section}.json"), text);
        let name = match section {
            "q" => "elbow",
            "v" => "fix2",
            _ => "J1",
        };
        assert_one_line_error(
            &inspect(&good_model(), Some(&p)),
            &[
                p.to_str().unwrap(),
                &format!("\"{section}\""),
                &format!("'{name}'"),
            ],
        );
    }
}

#[test]
fn malformed_json() {
    let dir = scratch("malformed-json");
    for (i, (text, at)) in [
        (r#"{"q": {"j1": 0.1,}}"#, "line 1 column"),
        ("{\"q\": {\n  \"j1\": 0.1\n", "line 3 column"),
        (r#"{"q": {"j1": "0.1"}}"#, "line 1 column"),
        (r#"{"q": [0.1, 0.2]}"#, "line 1 column"),
        (r#"{"pos": {"j1": 0.1}}"#, "unknown field `pos`"),
        ("", "line 1 column"),
    ]
    .iter()
    .enumerate()
    {
        let p = write(&dir, &format!("bad{i}.json"), text);
        assert_one_line_error(
            &inspect(&good_model(), Some(&p)),
            &[p.to_str().unwrap(), "malformed JSON", at],
        );
    }
}

#[test]
fn non_finite_values_cannot_pass_through_json() {
    let dir = scratch("non-finite");
    for (i, text) in [
        "{\"q\": {\"j1\": 0.1},\n \"v\": {\"j4\": 1e999}}",
        "{\"tau\": {\"j1\": -1e400}}",
        "{\"q\": {\"j1\": NaN}}",
        "{\"q\": {\"j1\": Infinity}}",
    ]
    .iter()
    .enumerate()
    {
        let p = write(&dir, &format!("nonfinite{i}.json"), text);
        let line = assert_one_line_error(
            &inspect(&good_model(), Some(&p)),
            &[p.to_str().unwrap(), "malformed JSON", "line "],
        );
        if text.contains("e999") {
            assert!(
                line.contains("out of range") && line.contains("line 2"),
                "{line}"
            );
        }
    }
}

#[test]
fn non_finite_state_values_are_typed_errors_in_the_library() {
    let model =
        appell::urdf::load_urdf(good_model(), appell::urdf::RootJoint::Fixed).expect("model");
    for (section, bad) in [
        ("q", f64::INFINITY),
        ("v", f64::NAN),
        ("tau", f64::NEG_INFINITY),
    ] {
        let mut file = StateFile::default();
        let map: BTreeMap<String, f64> = [("j1".to_string(), 0.0), ("j4".to_string(), bad)].into();
        match section {
            "q" => file.q = map,
            "v" => file.v = map,
            _ => file.tau = map,
        }
        assert_eq!(
            file.to_vectors(&model).unwrap_err(),
            StateFileError::NonFinite {
                section,
                name: "j4".to_string()
            }
        );
    }
}

#[test]
fn unknown_subcommand_and_missing_argument_are_usage_errors() {
    // clap reports usage errors itself with status 2 (several lines of usage help are fine
    // here; the point is no panic).
    for args in [&["frobnicate"][..], &["inspect"][..]] {
        let os: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_ref()).collect();
        let out = mta(&os);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}
