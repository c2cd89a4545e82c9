//! `mta sweep`: the cartesian product in row-major order, summary.csv, resuming, shards,
//! identical results for any number of jobs, and one-line errors (exit 2).

mod common;

use common::{assert_fails, ok_json, temp_dir};

use std::path::{Path, PathBuf};

use serde_json::Value;

/// A short base scenario (0.5 s of the assembly on the seedbed) and a 2 x 2 sweep over it.
fn sweep_file(dir: &Path) -> PathBuf {
    std::fs::write(
        dir.join("base.toml"),
        "[run]\nduration = 0.5\nsample_rate = 200.0\nmethod = \"dopri5\"\nrtol = 1e-6\n\n\
         [field]\nkind = \"paper-seedbed\"\n\n[sower]\npreset = \"Vega-8 Profi\"\n",
    )
    .unwrap();
    let sweep = dir.join("sweep.toml");
    std::fs::write(
        &sweep,
        "base = \"base.toml\"\n\n[parameters]\n\"run.speed\" = [2.0, 2.8]\n\
         \"tractor.tyre.stiffness\" = [350e3, 450e3]\n",
    )
    .unwrap();
    sweep
}

fn sweep(file: &Path, out: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    ok_json(&args)
}

fn case_dirs(out: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(out)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.starts_with("case-").then_some(name)
        })
        .collect();
    v.sort();
    v
}

#[test]
fn sweep_rows_resume_shards_and_jobs() {
    let dir = temp_dir("cli-sweep", "main");
    let file = sweep_file(&dir);

    // 2 x 2 with two jobs.
    let a = dir.join("a");
    let r = sweep(&file, &a, &["--jobs", "2"]);
    assert_eq!(
        (&r["cases"], &r["run"], &r["skipped"], &r["failed"]),
        (&4.into(), &4.into(), &0.into(), &0.into())
    );
    let summary = std::fs::read_to_string(a.join("summary.csv")).unwrap();
    let lines: Vec<&str> = summary.lines().collect();
    assert_eq!(lines.len(), 5, "{summary}");
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(
        &header[..3],
        ["case", "run.speed", "tractor.tyre.stiffness"]
    );
    for col in [
        "tractor.az.peak1.frequency",
        "tractor.az.peak1.density",
        "sower.az.peak1.frequency",
        "tractor.az.rms",
        "tractor.az.wk_rms",
        "sower.az.wk_rms",
        "tyre_force_max",
        "rd_min",
        "liftoff_time",
    ] {
        assert!(header.contains(&col), "{col} not in {header:?}");
    }
    // Row-major in the file's key order: the last key varies fastest.
    let expected = [
        ("0", 2.0, 350e3),
        ("1", 2.0, 450e3),
        ("2", 2.8, 350e3),
        ("3", 2.8, 450e3),
    ];
    let wk = header
        .iter()
        .position(|h| *h == "tractor.az.wk_rms")
        .unwrap();
    for (line, (case, speed, stiffness)) in lines[1..].iter().zip(expected) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len(), "{line}");
        assert_eq!(cells[0], case);
        assert_eq!(cells[1].parse::<f64>().unwrap(), speed);
        assert_eq!(cells[2].parse::<f64>().unwrap(), stiffness);
        assert!(cells[wk].parse::<f64>().unwrap() > 0.0, "{line}");
        // Each case's summary is the scenario run with its overrides.
        let s: Value = serde_json::from_str(
            &std::fs::read_to_string(a.join(format!("case-000{case}/summary.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(s["scenario"]["run"]["speed"].as_f64(), Some(speed));
        assert_eq!(
            s["scenario"]["tractor"]["tyre"]["stiffness"].as_f64(),
            Some(stiffness)
        );
        assert_eq!(s["scenario"]["run"]["duration"].as_f64(), Some(0.5));
    }

    // A rerun skips every case and leaves the summaries untouched.
    let mtimes = |out: &Path| -> Vec<std::time::SystemTime> {
        (0..4)
            .map(|i| {
                std::fs::metadata(out.join(format!("case-000{i}/summary.json")))
                    .unwrap()
                    .modified()
                    .unwrap()
            })
            .collect()
    };
    let before = mtimes(&a);
    let r = sweep(&file, &a, &["--jobs", "2"]);
    assert_eq!((&r["run"], &r["skipped"]), (&0.into(), &4.into()));
    assert_eq!(mtimes(&a), before);
    assert_eq!(
        std::fs::read_to_string(a.join("summary.csv")).unwrap(),
        summary
    );
    assert!(!a.join("summary.csv.tmp").exists());
    // Results of other overrides are not reused.
    assert_fails(
        &[
            "sweep",
            file.to_str().unwrap(),
            "--out",
            a.to_str().unwrap(),
            "--set",
            "run.duration=0.4",
        ],
        &["case-0000", "summary.json", "other parameters"],
    );

    // One job: bit-identical summary.
    let b = dir.join("b");
    sweep(&file, &b, &["--jobs", "1"]);
    assert_eq!(
        std::fs::read(b.join("summary.csv")).unwrap(),
        summary.as_bytes()
    );

    // Shards 1/2 and 2/2 cover every case exactly once; together in one folder they give
    // the same summary.
    let (s1, s2) = (dir.join("s1"), dir.join("s2"));
    let r1 = sweep(&file, &s1, &["--shard", "1/2"]);
    let r2 = sweep(&file, &s2, &["--shard", "2/2"]);
    assert_eq!((&r1["selected"], &r2["selected"]), (&2.into(), &2.into()));
    assert_eq!(case_dirs(&s1), ["case-0000", "case-0002"]);
    assert_eq!(case_dirs(&s2), ["case-0001", "case-0003"]);
    let rows = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p.join("summary.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(str::to_owned)
            .collect()
    };
    let mut union = rows(&s1);
    union.extend(rows(&s2));
    union.sort();
    assert_eq!(union, lines[1..]);
    let s = dir.join("s");
    sweep(&file, &s, &["--shard", "1/2"]);
    let r = sweep(&file, &s, &["--shard", "2/2"]);
    assert_eq!(r["rows"], 4);
    assert_eq!(
        std::fs::read_to_string(s.join("summary.csv")).unwrap(),
        summary
    );
}

#[test]
fn bad_sweeps_are_one_line_exit_2() {
    let dir = temp_dir("cli-sweep", "bad");
    let good = sweep_file(&dir);
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let missing = write(
        "missing.toml",
        "base = \"nowhere.toml\"\n[parameters]\n\"run.speed\" = [2.0]\n",
    );
    assert_fails(
        &["sweep", &missing, "--out", out],
        &["missing.toml", "base", "nowhere.toml"],
    );
    let unknown = write(
        "unknown.toml",
        "base = \"base.toml\"\n[parameters]\n\"run.sped\" = [2.0]\n",
    );
    assert_fails(
        &["sweep", &unknown, "--out", out],
        &["unknown.toml", "run.sped"],
    );
    let empty = write(
        "empty.toml",
        "base = \"base.toml\"\n[parameters]\n\"run.speed\" = []\n",
    );
    assert_fails(
        &["sweep", &empty, "--out", out],
        &["empty.toml", "run.speed", "empty list"],
    );
    let no_base = write("nobase.toml", "[parameters]\n\"run.speed\" = [2.0]\n");
    assert_fails(&["sweep", &no_base, "--out", out], &["nobase.toml", "base"]);
    let good = good.to_str().unwrap();
    for shard in ["3/2", "0/2", "1/0", "half"] {
        assert_fails(
            &["sweep", good, "--out", out, "--shard", shard],
            &["--shard", shard],
        );
    }
    assert!(!Path::new(out).exists(), "nothing written on bad input");
}

#[test]
fn cases_are_row_major_in_the_files_key_order() {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/assembly-seedbed.toml");
    // Keys deliberately not in alphabetical order; one written as nested tables.
    let text = format!(
        "base = {:?}\n[parameters]\n\"tractor.tyre.stiffness\" = [350e3, 450e3, 550e3]\n\
         run.speed = [2.0, 2.8]\n\"run.method\" = [\"dopri5\"]\n",
        base.to_str().unwrap()
    );
    let s = mta::sweep_cmd::Sweep::parse(&text, Path::new("inline.toml")).unwrap();
    let keys: Vec<&str> = s.parameters.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(keys, ["tractor.tyre.stiffness", "run.speed", "run.method"]);
    assert_eq!(s.len(), 6);
    let c = s.case(3);
    assert_eq!(
        c.overrides,
        [
            "tractor.tyre.stiffness=450000.0",
            "run.speed=2.8",
            "run.method=\"dopri5\""
        ]
    );
    let c = s.case(5);
    assert_eq!(c.overrides[0], "tractor.tyre.stiffness=550000.0");
    assert_eq!(c.overrides[1], "run.speed=2.8");
}

/// What can be known to fail before the cases run is the only line on stderr (no progress
/// line before it, no case run): a directory at `summary.csv` or at a file of a case's folder,
/// a file at a case's folder, an output folder that cannot be written. The sweep resumes
/// once the obstacle is gone. (Each used to run every case first, printing its progress, and
/// fail at the end, or fail the blocked case after the others had run.)
#[test]
fn output_errors_are_reported_before_any_case_runs() {
    let dir = temp_dir("cli-sweep", "outputs");
    std::fs::write(
        dir.join("base.toml"),
        "[run]\nduration = 0.2\nsample_rate = 100.0\nmethod = \"dopri5\"\n",
    )
    .unwrap();
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        "base = \"base.toml\"\n[parameters]\n\"run.speed\" = [2.0, 2.8]\n",
    )
    .unwrap();
    let file = file.to_str().unwrap();
    // Without --quiet: a progress line would be a second line.
    let refused = |out: &Path, needles: &[&str]| {
        assert_fails(
            &["sweep", file, "--out", out.to_str().unwrap(), "--jobs", "1"],
            needles,
        );
    };

    // summary.csv is a directory.
    let a = dir.join("a");
    std::fs::create_dir_all(a.join("summary.csv")).unwrap();
    refused(&a, &["a/summary.csv", "is a directory"]);
    assert!(case_dirs(&a).is_empty(), "no case ran");
    assert!(!a.join("summary.csv.tmp").exists());

    // A file where case 1's folder goes: case 0 does not run first.
    let b = dir.join("b");
    std::fs::create_dir_all(&b).unwrap();
    std::fs::write(b.join("case-0001"), "x").unwrap();
    refused(&b, &["b/case-0001", "is not a directory"]);
    // A symbolic link to nothing where case 0's folder goes: not called a file.
    let b2 = dir.join("b2");
    std::fs::create_dir_all(&b2).unwrap();
    std::os::unix::fs::symlink(dir.join("nowhere"), b2.join("case-0000")).unwrap();
    refused(&b2, &["b2/case-0000", "is not a directory"]);
    assert_eq!(case_dirs(&b), ["case-0001"]);

    // A directory where case 0 writes its summary (the run would fail at its very end).
    let c = dir.join("c");
    std::fs::create_dir_all(c.join("case-0000/summary.json.tmp")).unwrap();
    refused(&c, &["c/case-0000/summary.json.tmp", "is a directory"]);
    assert!(!c.join("case-0000/timeseries.csv").exists());

    // An output folder that cannot be written: read-only (unless we may write anyway, as
    // root may), and /proc/self, which nobody can write into.
    let d = dir.join("d");
    std::fs::create_dir_all(&d).unwrap();
    let mut perms = std::fs::metadata(&d).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o555);
    std::fs::set_permissions(&d, perms).unwrap();
    if std::fs::write(d.join("probe"), "x").is_err() {
        refused(&d, &["d/summary.csv.tmp"]);
    }
    if Path::new("/proc/self").is_dir() {
        refused(Path::new("/proc/self"), &["/proc/self/summary.csv.tmp"]);
    }

    // Resuming: case 0 done, then summary.csv blocked; the refusal leaves case 0 alone, and
    // once the obstacle is gone the same command runs case 1 only.
    let e = dir.join("e");
    let one = sweep(Path::new(file), &e, &["--shard", "1/2"]);
    assert_eq!(one["run"], 1);
    std::fs::remove_file(e.join("summary.csv")).unwrap();
    std::fs::create_dir(e.join("summary.csv")).unwrap();
    let before = std::fs::read(e.join("case-0000/summary.json")).unwrap();
    refused(&e, &["e/summary.csv", "is a directory"]);
    assert_eq!(
        std::fs::read(e.join("case-0000/summary.json")).unwrap(),
        before
    );
    std::fs::remove_dir(e.join("summary.csv")).unwrap();
    let r = sweep(Path::new(file), &e, &[]);
    assert_eq!(
        (&r["run"], &r["skipped"], &r["rows"]),
        (&1.into(), &1.into(), &2.into())
    );
}

/// Shards running at once into one folder rebuild `summary.csv` in turn: while another
/// process holds `DIR/.mta-summary-lock`, a sweep (here one whose cases are all finished,
/// which otherwise rewrites `summary.csv` at once) waits, and then writes the full table.
#[test]
fn concurrent_shards_rebuild_the_summary_in_turn() {
    let dir = temp_dir("cli-sweep", "summary-turns");
    let file = dir.join("sweep.toml");
    std::fs::write(
        dir.join("base.toml"),
        "[run]\nduration = 0.05\nsample_rate = 100.0\n",
    )
    .unwrap();
    std::fs::write(
        &file,
        "base = \"base.toml\"\n[parameters]\n\"run.speed\" = [2.0, 2.8]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let first = sweep(&file, &out, &[]);
    assert_eq!(first["run"], 2);
    let table = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    std::fs::write(out.join("summary.csv"), "placeholder").unwrap();

    let lock = std::fs::File::create(out.join(".mta-summary-lock")).unwrap();
    lock.lock().unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_mta"))
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the sweep did not wait for its turn"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("summary.csv")).unwrap(),
        "placeholder"
    );
    lock.unlock().unwrap();
    let status = child.wait().unwrap();
    assert!(status.success(), "{status}");
    assert_eq!(
        std::fs::read_to_string(out.join("summary.csv")).unwrap(),
        table
    );
}
