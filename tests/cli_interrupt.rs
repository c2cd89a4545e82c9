//! Interruptions end to end (issue 9, "nothing lost"): the built `mta` is sent SIGINT while
//! it runs, as Ctrl-C would. It must exit with status 130 and leave every row written so far
//! whole (each row has the header's column count and parses), a `summary.json` that parses
//! and says it was interrupted, and a `summary.csv` of complete cases only; a re-run of the
//! sweep resumes with the cases not finished and ends with every case once.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mta-cli-interrupt-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs")
}

/// Waits (at most two minutes) until `ready()`; panics with the child's output otherwise.
fn wait_until(child: &mut Child, what: &str, mut ready: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ready() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("{what}: mta ended first ({status})");
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "{what}: timed out"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Sends SIGINT and collects the output.
fn interrupt(child: Child) -> Output {
    signal(child, libc::SIGINT)
}

/// Sends `sig` and collects the output.
fn signal(child: Child, sig: libc::c_int) -> Output {
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: kill(2) on our own child's pid, which has not been reaped yet.
    assert_eq!(unsafe { libc::kill(pid, sig) }, 0);
    child.wait_with_output().unwrap()
}

/// Number of complete lines of a file (0 if it does not exist yet).
fn lines(path: &Path) -> usize {
    std::fs::read(path).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count())
}

/// The rows of a numeric CSV: every line whole, with the header's column count, every cell
/// a number.
fn rows(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(
        text.ends_with('\n'),
        "{}: ends inside a row",
        path.display()
    );
    let mut it = text.lines();
    let header: Vec<String> = it.next().unwrap().split(',').map(String::from).collect();
    let data: Vec<Vec<f64>> = it
        .enumerate()
        .map(|(k, line)| {
            let cells: Vec<f64> = line
                .split(',')
                .map(|c| c.parse().unwrap_or_else(|_| panic!("row {k}: {c:?}")))
                .collect();
            assert_eq!(cells.len(), header.len(), "row {k} of {}", path.display());
            cells
        })
        .collect();
    (header, data)
}

fn last_line(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes)
        .lines()
        .last()
        .unwrap_or("")
        .to_string()
}

/// `mta: interrupted at t = T s; N rows kept in PATH` → (T, N, PATH).
fn parse_interrupted(line: &str) -> (f64, usize, String) {
    let rest = line
        .strip_prefix("mta: interrupted at t = ")
        .unwrap_or_else(|| panic!("{line:?}"));
    let (t, rest) = rest.split_once(" s; ").unwrap();
    let (n, path) = rest.split_once(" rows kept in ").unwrap();
    (t.parse().unwrap(), n.parse().unwrap(), path.to_string())
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A 600 s `simulate` of the shipped tractor scenario with `flag`, once it has written 200 rows
/// (one simulated second, well before its end): the child, its output folder and its CSV.
fn long_tractor_run(name: &str, flag: &str) -> (Child, PathBuf, PathBuf) {
    let out = temp_dir(name).join("run");
    let csv = out.join("timeseries.csv");
    let mut child = spawn(&[
        "simulate",
        "scenarios/tractor-seedbed.toml",
        "--set",
        "run.duration=600",
        "--out",
        out.to_str().unwrap(),
        flag,
    ]);
    wait_until(&mut child, "rows", || lines(&csv) > 200);
    (child, out, csv)
}

#[test]
fn scenario_keeps_its_rows_and_marks_the_summary() {
    let (child, out, csv) = long_tractor_run("scenario", "--json");
    let o = interrupt(child);
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    let (t, n, path) = parse_interrupted(&last_line(&o.stderr));
    assert_eq!(path, csv.to_str().unwrap());

    let (header, data) = rows(&csv);
    assert_eq!(header[0], "t");
    assert_eq!(data.len(), n);
    assert!(n > 200);
    // Rows at k / 200 Hz without a gap, the last one at the time reported.
    for (k, r) in data.iter().enumerate() {
        assert!(
            (r[0] - k as f64 / 200.0).abs() < 1e-9,
            "row {k}: t = {}",
            r[0]
        );
    }
    assert_eq!(data.last().unwrap()[0], t);
    assert!(t < 600.0);

    let summary = json(&out.join("summary.json"));
    let run = &summary["run"];
    assert_eq!(run["interrupted"], Value::Bool(true), "{run}");
    assert_eq!(run["t_end_reached"].as_f64(), Some(t));
    assert_eq!(run["rows"].as_u64(), Some(n as u64));
    assert!(summary["headline"].is_object());
    assert!(!out.join("summary.json.tmp").exists());
    // `--json`: the same summary on stdout, one line.
    let printed: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(printed, summary);
    assert_eq!(o.stdout.iter().filter(|&&c| c == b'\n').count(), 1);
}

/// SIGTERM (what a scheduler sends before killing a job) is handled like Ctrl-C.
#[test]
fn sigterm_is_an_interruption_too() {
    let (child, out, csv) = long_tractor_run("sigterm", "--quiet");
    let o = signal(child, libc::SIGTERM);
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    let (t, n, _) = parse_interrupted(&last_line(&o.stderr));
    // --quiet: the interruption line is the only one.
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    let (_, data) = rows(&csv);
    assert_eq!(data.len(), n);
    let run = &json(&out.join("summary.json"))["run"];
    assert_eq!(run["interrupted"], Value::Bool(true));
    assert_eq!(run["t_end_reached"].as_f64(), Some(t));
}

#[test]
fn urdf_simulation_keeps_its_rows() {
    let dir = temp_dir("urdf");
    let csv = dir.join("chain.csv");
    let mut child = spawn(&[
        "simulate",
        "tests/data/trees/chain_5.urdf",
        "--t-end",
        "1e6",
        "--out",
        csv.to_str().unwrap(),
        "--json",
    ]);
    wait_until(&mut child, "rows", || lines(&csv) > 50);
    let o = interrupt(child);
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    let (t, n, path) = parse_interrupted(&last_line(&o.stderr));
    assert_eq!(path, csv.to_str().unwrap());
    let (header, data) = rows(&csv);
    assert_eq!(header.last().map(String::as_str), Some("energy"));
    assert_eq!(data.len(), n);
    assert_eq!(data.last().unwrap()[0], t);
    // `--json`: the summary on stdout says so too.
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["interrupted"], Value::Bool(true));
    assert_eq!(summary["rows"].as_u64(), Some(n as u64));
    assert_eq!(summary["t_end"].as_f64(), Some(t));
    // The passive chain conserves its energy: the rows kept are those of a sound run
    // (dop853 at rtol 1e-10; the drift bound is generous, the point is completeness).
    let e0 = data[0][header.len() - 1];
    for r in &data {
        assert!(
            (r[header.len() - 1] - e0).abs() < 1e-6 * (1.0 + e0.abs()),
            "{r:?}"
        );
    }
}

/// A 2 x 2 sweep of the tractor alone over 60 s cases, one at a time.
fn sweep_file(dir: &Path) -> PathBuf {
    let base = root().join("scenarios/tractor-seedbed.toml");
    let sweep = dir.join("sweep.toml");
    std::fs::write(
        &sweep,
        format!(
            "base = {:?}\n\n[parameters]\n\"run.speed\" = [2.0, 2.8]\n\
             \"tractor.tyre.stiffness\" = [350e3, 450e3]\n",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    sweep
}

fn case_summary(out: &Path, i: usize) -> PathBuf {
    out.join(format!("case-{i:04}/summary.json"))
}

/// `summary.csv` as (case index, the row's text).
fn summary_rows(out: &Path) -> Vec<(usize, String)> {
    let text = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(text.ends_with('\n'));
    let mut it = text.lines();
    let columns = it.next().unwrap().split(',').count();
    it.map(|l| {
        assert_eq!(l.split(',').count(), columns, "{l}");
        (l.split(',').next().unwrap().parse().unwrap(), l.to_string())
    })
    .collect()
}

#[test]
fn sweep_keeps_finished_cases_and_resumes() {
    let dir = temp_dir("sweep");
    let file = sweep_file(&dir);
    let out = dir.join("out");
    let args = [
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "1",
        "--set",
        "run.duration=60",
    ];
    let mut child = spawn(&args);
    // Case 0 finished and case 1 under way.
    wait_until(&mut child, "case 1 running", || {
        case_summary(&out, 0).is_file() && lines(&out.join("case-0001/timeseries.csv")) > 100
    });
    let o = interrupt(child);
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    let line = last_line(&o.stderr);
    assert!(
        line.starts_with("mta: interrupted: ") && line.contains("run the same command again"),
        "{line}"
    );

    // The cases that finished, and only they, are in summary.csv.
    let finished: Vec<usize> = (0..4)
        .filter(|&i| {
            let p = case_summary(&out, i);
            p.is_file() && json(&p)["run"]["interrupted"] == Value::Bool(false)
        })
        .collect();
    assert!(finished.contains(&0));
    assert!(finished.len() < 4, "nothing was left to resume");
    let before = summary_rows(&out);
    assert_eq!(before.iter().map(|(i, _)| *i).collect::<Vec<_>>(), finished);
    // The case under way stopped early, said so, and kept its rows.
    let stopped = json(&case_summary(&out, 1));
    if !finished.contains(&1) {
        assert_eq!(stopped["run"]["interrupted"], Value::Bool(true));
        assert!(stopped["run"]["t_end_reached"].as_f64().unwrap() < 60.0);
        let (_, data) = rows(&out.join("case-0001/timeseries.csv"));
        assert_eq!(data.len() as u64, stopped["run"]["rows"].as_u64().unwrap());
    }

    // Resume: the finished cases are skipped, the others run, every case is there once.
    let mut again: Vec<&str> = args.to_vec();
    again.extend(["--json", "--quiet"]);
    let o = Command::new(env!("CARGO_BIN_EXE_mta"))
        .args(&again)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["skipped"].as_u64(), Some(finished.len() as u64));
    assert_eq!(report["run"].as_u64(), Some(4 - finished.len() as u64));
    assert_eq!(report["interrupted"].as_u64(), Some(0));
    let after = summary_rows(&out);
    assert_eq!(
        after.iter().map(|(i, _)| *i).collect::<Vec<_>>(),
        [0, 1, 2, 3]
    );
    // The rows of the cases kept are unchanged.
    for row in &before {
        assert!(after.contains(row), "{row:?}");
    }
    for i in 0..4 {
        assert_eq!(
            json(&case_summary(&out, i))["run"]["interrupted"],
            Value::Bool(false)
        );
    }
}

#[test]
fn reproduce_leaves_complete_files() {
    let dir = temp_dir("reproduce");
    let out = dir.join("out");
    let mut child = spawn(&[
        "reproduce",
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "60",
        "--quiet",
    ]);
    wait_until(&mut child, "fig09", || out.join("fig09.png").is_file());
    let o = interrupt(child);
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    assert!(last_line(&o.stderr).contains("interrupted"), "{o:?}");
    assert!(
        !out.join("report.md").exists(),
        "the reproduction ran to its end"
    );
    let mut names = Vec::new();
    for e in std::fs::read_dir(&out).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_str().unwrap().to_string();
        assert!(!name.contains(".tmp"), "{name} left behind");
        match p.extension().and_then(|e| e.to_str()) {
            Some("csv") => {
                let (_, data) = rows(&p);
                assert!(!data.is_empty(), "{name}");
            }
            Some("png") => {
                image::open(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            _ => panic!("unexpected {name}"),
        }
        names.push(name);
    }
    assert!(names.iter().any(|n| n == "fig09.csv"), "{names:?}");
}
