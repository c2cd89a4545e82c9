//! `mta sweep SWEEP.toml --out DIR [--jobs J] [--shard K/N]`: runs a scenario over the
//! cartesian product of parameter lists.
//!
//! # The sweep file
//!
//! ```toml
//! base = "../scenarios/assembly-seedbed.toml"   # relative to the sweep file
//!
//! [parameters]
//! "run.speed" = [2.0, 2.8, 3.5]
//! "tractor.tyre.stiffness" = [350e3, 450e3]
//! ```
//!
//! Every key of `[parameters]` is a scenario key as given to `mta simulate --set` (quoted, or
//! written as nested tables), holding a non-empty array of TOML values. The cases are the
//! cartesian product, numbered from 0 in row-major order of the file's key order (the last
//! key varies fastest). Case `i` is the base scenario loaded with the overrides
//! `key=value` of its values ([`Scenario::load`]), so every other value — an `iso8608` field's
//! `seed` included — is the base scenario's, and a case's result does not depend on which
//! other cases run, in which order or on how many threads.
//!
//! # Output
//!
//! * `DIR/case-NNNN/` (`NNNN` = the case index, 4 digits or more): what
//!   `mta simulate BASE --set ... --out DIR/case-NNNN` writes (`timeseries.csv`,
//!   `summary.json`).
//! * `DIR/summary.csv`: `case`, one column per parameter (the value as written in the sweep
//!   file; strings bare), then the headline figures ([`FIGURES`], taken from each case's
//!   `summary.json` "headline"), one row per case with a `summary.json`, in case order;
//!   empty cells for figures that could not be computed (or no sower). Rebuilt from all case
//!   summaries at the end of every run, written to `summary.csv.tmp` and renamed; shards
//!   running at the same time into one `DIR` take turns (a lock on `DIR/.mta-summary-lock`).
//!
//! `--set KEY=VALUE` (as for `mta simulate`) applies to every case, before its own values;
//! it is part of the case's overrides (so a rerun with other `--set` values does not reuse
//! the old results).
//!
//! Resumable: a case whose `summary.json` exists is skipped (a `summary.json` is only
//! written once its run is complete, or when it was interrupted, and then it says so in
//! `run.interrupted`: such a case is run again and is not in `summary.csv`). On SIGINT or
//! SIGTERM ([`crate::interrupt`]) no further case starts, the running ones stop at their next
//! sample, `summary.csv` is rewritten with the finished cases and the run ends with
//! [`SweepError::Interrupted`]; the same command resumes. A finished case is reused only if it
//! was run with the same overrides and the same fully resolved scenario (every value used,
//! `summary.json` "scenario", compared with what the case resolves to now): a `summary.json`
//! written with other overrides (the sweep file or `--set` changed,
//! [`SweepError::Output`]) or another resolved scenario (the base scenario file or a preset
//! changed, [`SweepError::Stale`], naming the first key that differs) is an error before any
//! case runs, rather than being reused or overwritten; use another `--out`, or delete the
//! case's folder to run it again. The contents of a CSV field profile are not compared, only
//! its path. This holds for the finished cases of every shard, as `summary.csv` lists them
//! all. `--shard K/N` runs only the cases with `index % N == K - 1`.
//!
//! Every case is checked (loaded, which also checks its run options with
//! [`RunOptions::check`](mta_models::run::RunOptions::check)) before any is run; bad input is
//! one error line naming the file and the key. So are the outputs, before any case runs and
//! before the first progress line: `DIR` is created and `summary.csv` written (with the
//! finished cases' rows, what it would hold if no case ran now), which fails when `DIR` cannot
//! be written; a directory at `summary.csv` or where a case writes a file, or a file where a
//! case's folder goes, is [`SweepError::InTheWay`]. Such an error is then the only line on
//! stderr (exit status 2), no case has run and nothing of the finished cases is touched: the
//! same command resumes once the obstacle is gone.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use clap::Args;
use mta_models::scenario::Scenario;
use mta_models::scenario::headline::PEAK_COUNT;
use rayon::prelude::*;
use serde_json::Value as Json;
use toml::{Table, Value};

use crate::error::{CliError, shown};
use crate::progress::Bars;
use crate::scenario_cmd::{ScenarioArgs, simulate_scenario};

/// `mta sweep`.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// The sweep file (`base = "SCENARIO.toml"` and `[parameters]` with lists).
    pub sweep: PathBuf,
    /// Output directory (created if missing): DIR/summary.csv and DIR/case-NNNN/. A case
    /// already finished there is skipped; if it was run with other values than it resolves
    /// to now (the sweep file, --set or the base scenario changed) the sweep stops with an
    /// error naming the first key that differs, before running anything. A DIR that cannot
    /// be written is also an error before any case runs.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Cases run at once [default: the available cores].
    #[arg(
        long,
        value_name = "J",
        allow_negative_numbers = true,
        value_parser = crate::error::whole_number::<usize>
    )]
    pub jobs: Option<usize>,
    /// Run only the cases with index % N == K - 1 (1 <= K <= N).
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// Override `KEY=VALUE` applied to every case before its swept values (repeatable), e.g.
    /// `--set run.duration=5`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Print one JSON object (cases, run, skipped, failed, ...) on standard output.
    #[arg(long)]
    pub json: bool,
    /// No progress on stderr (errors still go there).
    #[arg(long, short)]
    pub quiet: bool,
}

/// Errors of `mta sweep`: one line naming the file and the key.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The sweep file is not readable or not valid TOML.
    #[error("{}: {message}", shown(file))]
    File {
        /// The sweep file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A key of the sweep file is missing, unknown or has a bad value.
    #[error("{}: {key}: {reason}", shown(file))]
    Key {
        /// The sweep file.
        file: PathBuf,
        /// The key.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A case does not load (unknown scenario key, bad value, missing base file, ...).
    #[error("{}: case {index} ({overrides}): {source}", shown(file))]
    Case {
        /// The sweep file.
        file: PathBuf,
        /// The case index.
        index: usize,
        /// The case's overrides, space separated.
        overrides: String,
        /// The scenario loader's error.
        source: Box<mta_models::scenario::ScenarioError>,
    },
    /// A command-line value is out of range.
    #[error("{option} {value}: {reason}")]
    Argument {
        /// The option.
        option: &'static str,
        /// The value given.
        value: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// The output directory (`--out`) cannot be made.
    #[error("{0}")]
    OutDir(#[from] crate::error::OutDirError),
    /// An output file could not be read or written.
    #[error("{}: {message}", shown(path))]
    Output {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Something of the other kind is in the way of a file or folder the sweep writes (a
    /// folder at `DIR/summary.csv`; a file, or a symbolic link to no folder, at
    /// `DIR/case-NNNN`): found before any case runs.
    #[error(
        "{}: is {}, where the sweep writes {}; remove it or use another --out",
        shown(path),
        if *expected_dir { "not a directory" } else { "a directory" },
        if *expected_dir { "a case's folder" } else { "a file" }
    )]
    InTheWay {
        /// The path taken.
        path: PathBuf,
        /// Whether the sweep writes a folder there (else a file).
        expected_dir: bool,
    },
    /// A finished case in the output directory was run with another scenario than its
    /// overrides give now (the base scenario, or a preset, changed since): it is neither
    /// reused nor overwritten.
    #[error(
        "{}: case {index} was run with {} = {}, but the base scenario {} now gives {}; use another --out, or delete {} to run the case again",
        shown(path),
        difference.key,
        difference.then,
        shown(base),
        difference.now,
        shown(path.parent().unwrap_or(Path::new("")))
    )]
    Stale {
        /// The case's `summary.json`.
        path: PathBuf,
        /// The case index.
        index: usize,
        /// The base scenario.
        base: PathBuf,
        /// The first value that differs.
        difference: Box<Difference>,
    },
    /// The sweep was interrupted (SIGINT/SIGTERM): the finished cases are in `summary.csv`;
    /// the same command resumes with the others.
    #[error(
        "interrupted: {done} of {selected} cases done, {rows} rows in {}; run the same command again to resume",
        shown(summary)
    )]
    Interrupted {
        /// Cases of this shard finished (now or before).
        done: usize,
        /// Cases of this shard.
        selected: usize,
        /// Rows in summary.csv.
        rows: usize,
        /// `DIR/summary.csv`.
        summary: PathBuf,
    },
    /// Some cases failed (each was reported on stderr).
    #[error("{failed} of {selected} cases failed; first: case {index}: {first}")]
    Failed {
        /// Number of failed cases.
        failed: usize,
        /// Number of cases this run was to do.
        selected: usize,
        /// Index of the first failed case.
        index: usize,
        /// Its error.
        first: String,
    },
}

/// The first value that differs between a finished case's scenario and the one it resolves
/// to now ([`SweepError::Stale`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Difference {
    /// The dotted scenario key (`tractor.front.mass`).
    pub key: String,
    /// Its value in the case's `summary.json` (JSON text; `(absent)`).
    pub then: String,
    /// Its value now (JSON text; `(absent)`).
    pub now: String,
}

/// What became of a case run now.
#[derive(Debug)]
enum Outcome {
    Done,
    Failed(CliError),
    /// Stopped by a signal (its `summary.json` says so) or not started after one.
    Interrupted,
}

/// Whether a case's `summary.json` is that of an interrupted run (`run.interrupted`): such a
/// case is run again and left out of `summary.csv`.
fn was_interrupted(summary: &Json) -> bool {
    summary.pointer("/run/interrupted").and_then(Json::as_bool) == Some(true)
}

/// A parsed sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The sweep file.
    pub file: PathBuf,
    /// The base scenario, resolved against the sweep file's directory.
    pub base: PathBuf,
    /// The parameters in file order: dotted key and its values.
    pub parameters: Vec<(String, Vec<Value>)>,
}

/// One case of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Index, from 0.
    pub index: usize,
    /// One value per parameter, in [`Sweep::parameters`] order.
    pub values: Vec<Value>,
    /// `key=value` overrides for [`Scenario::load`].
    pub overrides: Vec<String>,
}

fn flatten(
    file: &Path,
    prefix: &str,
    table: &Table,
    out: &mut Vec<(String, Vec<Value>)>,
) -> Result<(), SweepError> {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(t) => flatten(file, &key, t, out)?,
            Value::Array(a) if a.is_empty() => {
                return Err(SweepError::Key {
                    file: file.to_path_buf(),
                    key: format!("parameters.\"{key}\""),
                    reason: "empty list (give at least one value)".into(),
                });
            }
            Value::Array(a) => out.push((key, a.clone())),
            other => {
                return Err(SweepError::Key {
                    file: file.to_path_buf(),
                    key: format!("parameters.\"{key}\""),
                    reason: format!("expected a list of values, got {other}"),
                });
            }
        }
    }
    Ok(())
}

impl Sweep {
    /// Reads a sweep file.
    pub fn load(file: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(file).map_err(|e| SweepError::File {
            file: file.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::parse(&text, file)
    }

    /// Parses sweep text; `file` names it in errors and its directory is the base of a
    /// relative `base`.
    pub fn parse(text: &str, file: &Path) -> Result<Self, SweepError> {
        let table: Table = text
            .parse()
            .map_err(|e: toml::de::Error| SweepError::File {
                file: file.to_path_buf(),
                message: format!(
                    "TOML syntax error: {}",
                    e.message().lines().next().unwrap_or("")
                ),
            })?;
        let key_err = |key: &str, reason: String| SweepError::Key {
            file: file.to_path_buf(),
            key: key.to_string(),
            reason,
        };
        let mut base = None;
        let mut parameters = Vec::new();
        for (k, v) in &table {
            match (k.as_str(), v) {
                ("base", Value::String(s)) => base = Some(PathBuf::from(s)),
                ("base", other) => {
                    return Err(key_err(
                        "base",
                        format!("expected a file name, got {other}"),
                    ));
                }
                ("parameters", Value::Table(t)) => flatten(file, "", t, &mut parameters)?,
                ("parameters", other) => {
                    return Err(key_err(
                        "parameters",
                        format!("expected a table, got {other}"),
                    ));
                }
                (other, _) => {
                    return Err(key_err(
                        other,
                        "unknown key (expected base and [parameters])".into(),
                    ));
                }
            }
        }
        let base = base.ok_or_else(|| {
            key_err(
                "base",
                "missing (the base scenario file, relative to the sweep file)".into(),
            )
        })?;
        let base = if base.is_relative() {
            file.parent().unwrap_or(Path::new("")).join(base)
        } else {
            base
        };
        if !base.is_file() {
            return Err(key_err(
                "base",
                format!("{}: no such scenario file", shown(&base)),
            ));
        }
        Ok(Self {
            file: file.to_path_buf(),
            base,
            parameters,
        })
    }

    /// Number of cases (the product of the list lengths).
    pub fn len(&self) -> usize {
        self.parameters.iter().map(|(_, v)| v.len()).product()
    }

    /// Whether there are no cases (never: lists are not empty).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Case `index` (row-major: the last parameter varies fastest).
    pub fn case(&self, index: usize) -> Case {
        let mut rest = index;
        let mut values = vec![Value::Boolean(false); self.parameters.len()];
        for (i, (_, list)) in self.parameters.iter().enumerate().rev() {
            values[i] = list[rest % list.len()].clone();
            rest /= list.len();
        }
        let overrides = self
            .parameters
            .iter()
            .zip(&values)
            .map(|((k, _), v)| format!("{k}={v}"))
            .collect();
        Case {
            index,
            values,
            overrides,
        }
    }
}

/// A headline figure of `summary.csv`: column name and JSON pointer into `summary.json`.
pub type Figure = (String, String);

/// The headline columns of `summary.csv` (after `case` and the parameters): for `tractor`
/// and `sower`, the [`PEAK_COUNT`] PSD peaks of `az` (`.peakI.frequency`, Hz, and
/// `.peakI.density`, (m/s²)²/Hz), `az.rms` and `az.wk_rms` (m/s²); then `mean_forward_speed`
/// (m/s), `tyre_force_max` (N), `rd_min` (m) and `liftoff_time` (s).
pub fn figures() -> Vec<Figure> {
    let mut f = Vec::new();
    for body in ["tractor", "sower"] {
        for i in 0..PEAK_COUNT {
            for q in ["frequency", "density"] {
                f.push((
                    format!("{body}.az.peak{}.{q}", i + 1),
                    format!("/headline/{body}/az/psd_peaks/{i}/{q}"),
                ));
            }
        }
        for q in ["rms", "wk_rms"] {
            f.push((format!("{body}.az.{q}"), format!("/headline/{body}/az/{q}")));
        }
    }
    for q in [
        "mean_forward_speed",
        "tyre_force_max",
        "rd_min",
        "liftoff_time",
    ] {
        f.push((q.to_string(), format!("/headline/{q}")));
    }
    f
}

/// Names of [`figures`], for documentation.
pub const FIGURES: &str = "tractor.az.peakI.{frequency,density}, tractor.az.{rms,wk_rms}, \
    sower.az.peakI.{frequency,density}, sower.az.{rms,wk_rms}, mean_forward_speed, \
    tyre_force_max, rd_min, liftoff_time";

/// The case's folder in `out`.
pub fn case_dir(out: &Path, index: usize) -> PathBuf {
    out.join(format!("case-{index:04}"))
}

fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Shortest round-trip text of `x`, in exponent form when very small or large.
fn number(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-4..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

fn value_cell(v: &Value) -> String {
    match v {
        Value::String(s) => csv_cell(s),
        other => csv_cell(&other.to_string()),
    }
}

fn parse_shard(s: &str) -> Result<(usize, usize), SweepError> {
    let bad = |reason| SweepError::Argument {
        option: "--shard",
        value: s.to_string(),
        reason,
    };
    let (k, n) = s.split_once('/').ok_or_else(|| bad("expected K/N"))?;
    let k: usize = k.trim().parse().map_err(|_| bad("expected K/N"))?;
    let n: usize = n.trim().parse().map_err(|_| bad("expected K/N"))?;
    if n == 0 || k == 0 || k > n {
        return Err(bad("K must lie in 1..=N"));
    }
    Ok((k, n))
}

/// What a sweep run did (the `--json` object).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweepReport {
    /// All cases of the sweep.
    pub cases: usize,
    /// Cases of this shard.
    pub selected: usize,
    /// Cases run now.
    pub run: usize,
    /// Cases skipped (summary.json present).
    pub skipped: usize,
    /// Cases that failed.
    pub failed: usize,
    /// Cases stopped or not started because of an interruption (run again to resume).
    pub interrupted: usize,
    /// Rows in summary.csv (cases with a summary, all shards).
    pub rows: usize,
    /// `DIR/summary.csv`.
    pub summary: PathBuf,
    /// Wall time, s.
    pub wall_time: f64,
}

fn read_summary(path: &Path) -> Result<Json, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|e| SweepError::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    serde_json::from_str(&text).map_err(|e| SweepError::Output {
        path: path.to_path_buf(),
        message: format!("malformed JSON: {e}"),
    })
}

/// The first dotted key at which the scenario tables `then` and `now` differ, with the value
/// of each (`None`: absent).
fn first_difference<'a>(
    prefix: &str,
    then: Option<&'a Json>,
    now: Option<&'a Json>,
) -> Option<(String, Option<&'a Json>, Option<&'a Json>)> {
    if let (Some(Json::Object(a)), Some(Json::Object(b))) = (then, now) {
        let mut keys = a.keys().chain(b.keys().filter(|k| !a.contains_key(*k)));
        return keys.find_map(|k| {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            first_difference(&key, a.get(k), b.get(k))
        });
    }
    (then != now).then(|| (prefix.to_string(), then, now))
}

/// Checks that the finished case `c`, whose `summary.json` at `path` is `json`, was run with
/// its overrides and with the scenario they resolve to now (`now`, as
/// [`ResolvedScenario::to_json`](mta_models::scenario::ResolvedScenario::to_json)): a
/// changed sweep file, `--set`, base scenario (or preset) is an error, not a reused result.
fn check_written(
    path: &Path,
    base: &Path,
    c: &Case,
    json: &Json,
    now: &Json,
) -> Result<(), SweepError> {
    let written: Vec<String> = json
        .get("overrides")
        .and_then(|o| serde_json::from_value(o.clone()).ok())
        .unwrap_or_default();
    if written != c.overrides {
        return Err(SweepError::Output {
            path: path.to_path_buf(),
            message: format!(
                "written for other parameters ({}), not case {} ({}); use another --out",
                written.join(" "),
                c.index,
                c.overrides.join(" ")
            ),
        });
    }
    // `now` through JSON text, as the summary was: equal values parse to equal numbers.
    let now: Json = serde_json::to_string(now)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Json::Null);
    let shown_value = |v: Option<&Json>| v.map_or_else(|| "(absent)".to_string(), Json::to_string);
    if let Some((key, then, now)) = first_difference("", json.get("scenario"), Some(&now)) {
        let key = if key.is_empty() { "scenario" } else { &key };
        return Err(SweepError::Stale {
            path: path.to_path_buf(),
            index: c.index,
            base: base.to_path_buf(),
            difference: Box::new(Difference {
                key: crate::error::escape_control(key),
                then: crate::error::escape_control(&shown_value(then)),
                now: crate::error::escape_control(&shown_value(now)),
            }),
        });
    }
    Ok(())
}

/// Runs the sweep (see the module documentation).
pub fn run(args: &SweepArgs) -> Result<SweepReport, SweepError> {
    let started = Instant::now();
    let (k, n) = match &args.shard {
        Some(s) => parse_shard(s)?,
        None => (1, 1),
    };
    let jobs = match args.jobs {
        Some(0) => {
            return Err(SweepError::Argument {
                option: "--jobs",
                value: "0".into(),
                reason: "must be at least 1",
            });
        }
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if let Some(o) = crate::scenario_cmd::bad_override(&args.set) {
        return Err(SweepError::Argument {
            option: "--set",
            value: o.clone(),
            reason: crate::scenario_cmd::CONTROL_IN_OVERRIDE,
        });
    }
    let sweep = Sweep::load(&args.sweep)?;
    let total = sweep.len();
    let cases: Vec<Case> = (0..total)
        .map(|i| {
            let mut c = sweep.case(i);
            c.overrides.splice(0..0, args.set.iter().cloned());
            c
        })
        .collect();
    // Check every case before running any, and every finished case in DIR against it (all
    // shards: summary.csv holds them all).
    let mut finished = vec![false; total];
    for c in &cases {
        // Loading checks the run options too (RunOptions::check, through the scenario's
        // validation).
        let resolved =
            Scenario::load(&sweep.base, &c.overrides).map_err(|source| SweepError::Case {
                file: sweep.file.clone(),
                index: c.index,
                overrides: c.overrides.join(" "),
                source: Box::new(source),
            })?;
        let summary = case_dir(&args.out, c.index).join(crate::scenario_cmd::SUMMARY_JSON);
        if !summary.is_file() {
            continue;
        }
        let json = read_summary(&summary)?;
        if was_interrupted(&json) {
            continue;
        }
        check_written(&summary, &sweep.base, c, &json, &resolved.to_json())?;
        finished[c.index] = true;
    }
    let selected: Vec<&Case> = cases.iter().filter(|c| c.index % n == k - 1).collect();
    let todo: Vec<&Case> = selected
        .iter()
        .copied()
        .filter(|c| !finished[c.index])
        .collect();
    let skipped = selected.len() - todo.len();
    crate::error::create_out_dir(&args.out)?;
    // What can fail in writing is tried now, before any case runs or any progress line.
    check_outputs(&args.out, &todo)?;
    write_summary_csv(&sweep, &cases, &args.out)?;
    if !args.quiet {
        eprintln!(
            "mta: sweep {}: {total} cases, {} in this shard, {skipped} done already, {} to run on {jobs} threads",
            sweep.file.display(),
            selected.len(),
            todo.len()
        );
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|_| SweepError::Argument {
            option: "--jobs",
            value: jobs.to_string(),
            reason: "the thread pool could not be built",
        })?;
    let bars = Bars::new(args.quiet);
    let bar = bars.count("cases", todo.len());
    let (done, failed) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let results: Vec<(usize, Outcome)> = pool.install(|| {
        todo.par_iter()
            .map(|c| {
                // After a signal no case starts; the running ones stop at their next sample.
                if crate::interrupt::requested() {
                    return (c.index, Outcome::Interrupted);
                }
                let t = Instant::now();
                let r = simulate_scenario(&ScenarioArgs {
                    scenario: sweep.base.clone(),
                    overrides: c.overrides.clone(),
                    out: case_dir(&args.out, c.index),
                    quiet: true,
                });
                let outcome = match r {
                    Ok(_) => Outcome::Done,
                    Err(CliError::Interrupted { .. }) => Outcome::Interrupted,
                    Err(e) => Outcome::Failed(e),
                };
                let d = match &outcome {
                    Outcome::Interrupted => return (c.index, outcome),
                    Outcome::Done => done.fetch_add(1, Ordering::Relaxed) + 1,
                    Outcome::Failed(_) => {
                        let f = failed.fetch_add(1, Ordering::Relaxed) + 1;
                        bar.set_message(format!("({f} failed)"));
                        done.load(Ordering::Relaxed)
                    }
                };
                bar.inc(1);
                if !args.quiet {
                    bars.suspend(|| match &outcome {
                        Outcome::Failed(e) => eprintln!("mta: case {} failed: {e}", c.index),
                        _ => eprintln!(
                            "mta: case {} done in {:.1} s ({d}/{})",
                            c.index,
                            t.elapsed().as_secs_f64(),
                            todo.len()
                        ),
                    });
                }
                (c.index, outcome)
            })
            .collect()
    });
    bar.finish_and_clear();
    let failures: Vec<(usize, &CliError)> = results
        .iter()
        .filter_map(|(i, o)| match o {
            Outcome::Failed(e) => Some((*i, e)),
            _ => None,
        })
        .collect();
    let interrupted = results
        .iter()
        .filter(|(_, o)| matches!(o, Outcome::Interrupted))
        .count();
    let rows = write_summary_csv(&sweep, &cases, &args.out)?;
    let report = SweepReport {
        cases: total,
        selected: selected.len(),
        run: results.len() - failures.len() - interrupted,
        skipped,
        failed: failures.len(),
        interrupted,
        rows,
        summary: args.out.join("summary.csv"),
        wall_time: started.elapsed().as_secs_f64(),
    };
    if args.json {
        let text = serde_json::to_string(&report).expect("reports serialize");
        crate::error::print_stdout(&format!("{text}\n")).map_err(|e| SweepError::Output {
            path: PathBuf::from("<stdout>"),
            message: e.to_string(),
        })?;
    }
    if !args.quiet {
        eprintln!(
            "mta: wrote {} ({rows} rows) in {:.1} s",
            report.summary.display(),
            report.wall_time
        );
    }
    if interrupted > 0 {
        return Err(SweepError::Interrupted {
            done: skipped + report.run,
            selected: selected.len(),
            rows,
            summary: report.summary,
        });
    }
    if let Some((index, e)) = failures.first() {
        return Err(SweepError::Failed {
            failed: failures.len(),
            selected: selected.len(),
            index: *index,
            first: e.to_string(),
        });
    }
    Ok(report)
}

/// Checks, before any case runs, the paths the sweep will write: `out/summary.csv` (and its
/// `.tmp`) must not be a directory; the folder of every case in `todo` must not be a file,
/// and where it exists already, must be writable (`.mta-lock` is opened there, as the case's
/// run will) and hold no directory where the run writes a file. That `out` is writable is
/// tried by writing `summary.csv` itself ([`write_summary_csv`]) right after this.
fn check_outputs(out: &Path, todo: &[&Case]) -> Result<(), SweepError> {
    let in_the_way =
        |path: PathBuf, expected_dir: bool| SweepError::InTheWay { path, expected_dir };
    for name in ["summary.csv", "summary.csv.tmp"] {
        let path = out.join(name);
        if path.is_dir() {
            return Err(in_the_way(path, false));
        }
    }
    for c in todo {
        let dir = case_dir(out, c.index);
        if dir.symlink_metadata().is_err() {
            continue;
        }
        if !dir.is_dir() {
            return Err(in_the_way(dir, true));
        }
        for name in crate::scenario_cmd::RUN_FILES {
            let path = dir.join(name);
            if path.is_dir() {
                return Err(in_the_way(path, false));
            }
        }
        let lock = dir.join(crate::scenario_cmd::LOCK_FILE);
        std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock)
            .map_err(|e| SweepError::Output {
                path: lock,
                message: e.to_string(),
            })?;
    }
    Ok(())
}

/// Shards running at the same time into one `out` rebuild `summary.csv` in turn (they share
/// its temporary file's name): an exclusive lock on `out/.mta-summary-lock`, held while the
/// summaries are read and the file written. Best effort: where the lock file cannot be made
/// (an unwritable `out`), writing `summary.csv` fails next, with the clearer error.
fn summary_turn(out: &Path) -> Option<std::fs::File> {
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(out.join(".mta-summary-lock"))
        .ok()?;
    file.lock().ok()?;
    Some(file)
}

/// Rebuilds `out/summary.csv` from every case's `summary.json` (tmp file + rename, one shard
/// at a time, under a lock on `out/.mta-summary-lock`); returns the number of rows.
pub fn write_summary_csv(sweep: &Sweep, cases: &[Case], out: &Path) -> Result<usize, SweepError> {
    let _turn = summary_turn(out);
    let figures = figures();
    let mut text = String::from("case");
    for (k, _) in &sweep.parameters {
        text.push(',');
        text.push_str(&csv_cell(k));
    }
    for (name, _) in &figures {
        text.push(',');
        text.push_str(name);
    }
    text.push('\n');
    let mut rows = 0;
    for c in cases {
        let path = case_dir(out, c.index).join(crate::scenario_cmd::SUMMARY_JSON);
        if !path.is_file() {
            continue;
        }
        let json = read_summary(&path)?;
        if was_interrupted(&json) {
            continue;
        }
        text.push_str(&c.index.to_string());
        for v in &c.values {
            text.push(',');
            text.push_str(&value_cell(v));
        }
        for (_, pointer) in &figures {
            text.push(',');
            if let Some(x) = json.pointer(pointer).and_then(Json::as_f64) {
                text.push_str(&number(x));
            }
        }
        text.push('\n');
        rows += 1;
    }
    crate::reproduce::write_atomic(&out.join("summary.csv"), text.as_bytes()).map_err(|e| {
        SweepError::Output {
            path: e.path,
            message: e.source.to_string(),
        }
    })?;
    Ok(rows)
}
