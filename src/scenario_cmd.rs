//! `mta simulate SCENARIO.toml [--set KEY=VALUE]... --out DIR`: runs a scenario file and
//! writes `DIR/timeseries.csv` and `DIR/summary.json`.
//!
//! * `timeseries.csv`: header [`mta_models::output::columns`] (MODELS.md §5), one row per
//!   sample, each flushed as it is written, so a failing run keeps every row computed.
//! * `summary.json` (written to `summary.json.tmp`, then renamed): `scenario` (every
//!   parameter used, presets and field included, as resolved by
//!   [`Scenario::load`]), `headline` ([`mta_models::scenario::headline`]), `source`,
//!   `overrides`, and `run` (rows, end time, integrator counters, wall time,
//!   `interrupted` and `t_end_reached`, the time of the last row).
//!
//! A failed run leaves `timeseries.csv` complete up to the failure and no `summary.json`.
//! A directory at `DIR/timeseries.csv`, `DIR/summary.json` or `DIR/summary.json.tmp` is an
//! error before the run starts.
//! An interrupted run ([`crate::interrupt`]) stops after the row of the next sample, keeps
//! every row, writes `summary.json` with `"interrupted": true` (its headline figures are
//! those of the rows kept) and returns [`CliError::Interrupted`].
//!
//! On stderr (without `quiet`): a line saying what ran and one saying what was written, once
//! the run has ended; while it runs, on a terminal, that first line stands above the
//! progress bar. A failure prints nothing but its error (one line).
//!
//! A run holds an exclusive lock on `DIR/.mta-lock` while it writes (released by the system
//! when the process ends): a second run into the same folder is refused with
//! [`CliError::Busy`] before it touches a file.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use mta_models::output;
use mta_models::scenario::headline::{Headline, TimeSeries, headline};
use mta_models::scenario::{ResolvedScenario, Scenario};

use crate::csv_out::CsvWriter;
use crate::error::CliError;
use crate::progress::Bars;
use crate::reproduce::write_atomic;

/// What `mta simulate SCENARIO.toml` was asked to do.
#[derive(Clone, Debug)]
pub struct ScenarioArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// `--set KEY=VALUE` overrides, in order.
    pub overrides: Vec<String>,
    /// The output directory (created if missing).
    pub out: PathBuf,
    /// No progress or chatter on stderr.
    pub quiet: bool,
}

/// What a finished scenario run produced.
#[derive(Clone, Debug)]
pub struct ScenarioOutput {
    /// `DIR/timeseries.csv`.
    pub timeseries: PathBuf,
    /// `DIR/summary.json`.
    pub summary: PathBuf,
    /// Number of rows written.
    pub rows: usize,
    /// The headline figures.
    pub headline: Headline,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |source| CliError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An exclusive lock on `DIR/.mta-lock`, held while the returned file lives (the system
/// releases it when the process ends, however it ends); [`CliError::Busy`] if another run
/// holds it.
fn lock_folder(dir: &Path) -> Result<std::fs::File, CliError> {
    let path = dir.join(LOCK_FILE);
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(io(&path))?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(CliError::Busy {
            path: dir.to_path_buf(),
        }),
        Err(std::fs::TryLockError::Error(e)) => Err(io(&path)(e)),
    }
}

/// Why [`bad_override`] refuses a `--set`.
pub const CONTROL_IN_OVERRIDE: &str =
    "contains a control character (a line break, say); give one KEY=VALUE per --set";

/// The first of `overrides` that holds a control character. The value is read as TOML, where
/// a line break ends it: `--set $'run.speed=3.0\n[tractor]\nfront_axle=99'` was taken as
/// `run.speed=3.0` alone, the rest silently dropped.
pub fn bad_override(overrides: &[String]) -> Option<&String> {
    overrides.iter().find(|o| o.chars().any(char::is_control))
}

/// [`bad_override`] as the error of `--set`.
pub fn check_overrides(overrides: &[String]) -> Result<(), CliError> {
    match bad_override(overrides) {
        Some(o) => Err(CliError::Argument {
            option: "--set",
            value: o.clone(),
            reason: CONTROL_IN_OVERRIDE,
        }),
        None => Ok(()),
    }
}

/// Loads the scenario file `path` with the `--set` overrides for a subcommand that takes
/// scenarios only (`modes`, `urdf`): another file type (a URDF, say, which would be read as
/// TOML and fail with a syntax error) is refused with `reason`.
pub fn load_scenario_only(
    path: &std::path::Path,
    overrides: &[String],
    reason: &'static str,
) -> Result<mta_models::scenario::ResolvedScenario, CliError> {
    let ext = path.extension().and_then(|e| e.to_str());
    if !ext.is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        return Err(CliError::Argument {
            option: "SCENARIO",
            value: crate::error::shown(path),
            reason,
        });
    }
    check_overrides(overrides)?;
    Ok(Scenario::load(path, overrides)?)
}

/// The time series a scenario run writes into its folder.
pub const TIMESERIES_CSV: &str = "timeseries.csv";
/// The summary a scenario run writes into its folder once it ends.
pub const SUMMARY_JSON: &str = "summary.json";
/// The summary's temporary name while it is written (`write_atomic`'s sibling of
/// [`SUMMARY_JSON`]).
pub const SUMMARY_TMP: &str = "summary.json.tmp";
/// The lock a scenario run holds on its folder.
pub const LOCK_FILE: &str = ".mta-lock";
/// Every file a scenario run writes into its folder (`mta sweep` checks them before any case
/// runs).
pub const RUN_FILES: [&str; 4] = [TIMESERIES_CSV, SUMMARY_JSON, SUMMARY_TMP, LOCK_FILE];

/// Runs the scenario (see the module documentation).
pub fn simulate_scenario(args: &ScenarioArgs) -> Result<ScenarioOutput, CliError> {
    let started = Instant::now();
    check_overrides(&args.overrides)?;
    let resolved = Scenario::load(&args.scenario, &args.overrides)?;
    let assembly = resolved.assembly().map_err(|source| CliError::Model {
        path: args.scenario.clone(),
        source,
    })?;
    let state = assembly
        .initial_state(resolved.terrain.as_ref())
        .map_err(|source| CliError::Dynamics {
            path: args.scenario.clone(),
            source,
        })?;
    crate::error::create_out_dir(&args.out)?;
    // One run at a time in a folder: two would interleave their rows in one file.
    let _lock = lock_folder(&args.out)?;
    let csv_path = args.out.join(TIMESERIES_CSV);
    let summary_path = args.out.join(SUMMARY_JSON);
    // The summary goes through `summary.json.tmp` once the run has ended: a directory there
    // is found now, not after the whole run.
    let summary_tmp = args.out.join(SUMMARY_TMP);
    if summary_tmp.is_dir() {
        return Err(io(&summary_tmp)(std::io::ErrorKind::IsADirectory.into()));
    }
    // A summary of an earlier run must not survive next to a new time series.
    match std::fs::remove_file(&summary_path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(io(&summary_path)(e));
        }
        _ => {}
    }
    let columns = output::columns(&assembly);
    let file = std::fs::File::create(&csv_path).map_err(io(&csv_path))?;
    let mut csv = CsvWriter::new(file, &columns).map_err(io(&csv_path))?;
    let options = resolved.run_options();
    let mut series = TimeSeries::new(columns.clone(), options.sample_rate);
    // What runs: above the progress bar while it runs, on stderr once the run has ended
    // without an error (a failure is then the only line).
    let description = describe(&resolved);
    let bars = Bars::new(args.quiet);
    let bar = bars.time_with_heading(&description, "simulate", options.duration);
    let t0 = state.t;
    let (mut write_error, mut interrupted) = (None, false);
    let mut last_t = t0;
    let result = mta_models::run::run(&assembly, &state, &options, |t, values| {
        csv.start_row();
        csv.push(t);
        values.iter().for_each(|&x| csv.push(x));
        if let Err(e) = csv.end_row(values.len() + 1) {
            write_error = Some(e);
            return ControlFlow::Break(());
        }
        series.push(t, values);
        last_t = t;
        bar.set(t - t0);
        // Checked after the row is written whole: the run stops at a sample boundary.
        if crate::interrupt::requested() {
            interrupted = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    });
    bar.finish();
    let rows = csv.rows();
    let finished = csv.finish();
    if let Some(e) = write_error {
        return Err(io(&csv_path)(e));
    }
    finished.map_err(io(&csv_path))?;
    let summary = result.map_err(|source| CliError::Simulation {
        path: args.scenario.clone(),
        source,
    })?;

    let figures = headline(&series, resolved.settle());
    let json = serde_json::json!({
        "source": args.scenario.display().to_string(),
        "overrides": args.overrides,
        "scenario": resolved.to_json(),
        "headline": figures,
        "run": {
            "rows": rows,
            "t_end": summary.t,
            "rhs_evals": summary.stats.rhs_evals,
            "accepted_steps": summary.stats.accepted,
            "rejected_steps": summary.stats.rejected,
            "wall_time": started.elapsed().as_secs_f64(),
            "interrupted": interrupted,
            "t_end_reached": last_t,
            "switch": summary.switch.as_ref().map(switch_json),
        },
        "columns": columns,
    });
    let text = serde_json::to_string_pretty(&json).expect("summaries serialize") + "\n";
    write_atomic(&summary_path, text.as_bytes()).map_err(|e| CliError::Io {
        path: e.path,
        source: e.source,
    })?;
    if !args.quiet {
        eprintln!("mta: {description}");
    }
    // A warning, not progress: printed even with --quiet.
    if let Some(switch) = &summary.switch {
        eprintln!("mta: {switch}");
    }
    if interrupted {
        return Err(CliError::Interrupted {
            t: last_t,
            rows,
            path: csv_path,
        });
    }
    if !args.quiet {
        eprintln!(
            "mta: wrote {} ({rows} rows) and {} in {:.1} s",
            csv_path.display(),
            summary_path.display(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(ScenarioOutput {
        timeseries: csv_path,
        summary: summary_path,
        rows,
        headline: figures,
    })
}

/// One line: what runs.
fn describe(s: &ResolvedScenario) -> String {
    let what = match s.sower_preset {
        Some(sower) => format!("{} + {sower}", s.tractor_preset),
        None => s.tractor_preset.to_string(),
    };
    format!(
        "{}: {what} on {}, {} s at {} m/s, psi = {} rad",
        s.source.display(),
        s.field.kind(),
        s.run.duration,
        s.run.speed,
        s.tractor.articulation_angle
    )
}

/// `{"t", "from", "to"}` of an automatic method switch, method names in lowercase as a
/// scenario's `run.method`.
pub fn switch_json(s: &appell::integrate::MethodSwitch) -> serde_json::Value {
    serde_json::json!({
        "t": s.t,
        "from": s.from.to_ascii_lowercase(),
        "to": s.to.to_ascii_lowercase(),
    })
}
