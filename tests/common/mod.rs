//! Helpers shared by the command-line tests: running the binary, scratch folders, and the
//! shape of a refusal (exit status 2, nothing on stdout, one line on stderr).

// Each test binary uses its own subset.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs `mta args` from the repository root.
pub fn mta(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("runs")
}

/// Runs `mta args`, which must succeed, and parses its stdout as JSON.
pub fn ok_json(args: &[&str]) -> serde_json::Value {
    let o = mta(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// A fresh, empty scratch folder `mta-GROUP-PID-NAME` in the system's temporary folder.
pub fn temp_dir(group: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mta-{group}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `mta args` and stops it (this test's own child) if it is still running after 30 s or
/// the file `watch` passes 10 MB, so that a regression that writes gigabytes cannot fill the
/// disk. `None` if it had to be stopped.
pub fn mta_watched(args: &[&str], watch: &Path) -> Option<Output> {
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

/// Exit status 2, nothing on stdout and exactly one line on stderr, `mta: ...` without a
/// panic, containing every `needle`.
pub fn assert_fails(args: &[&str], needles: &[&str]) {
    assert_refusal(args, &mta(args), needles);
}

/// As [`assert_fails`] for the output `o` of `mta args`.
pub fn assert_refusal(args: &[&str], o: &Output, needles: &[&str]) {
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

/// The numbers of a JSON array (a reference fixture's vector).
pub fn json_numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}
