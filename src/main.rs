//! The `mta` command-line tool.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use mta::error::{CliError, print_stdout};
use mta::inspect::inspect;
use mta::state_file::StateFile;

/// Dynamics of machine-tractor assemblies.
#[derive(Parser)]
#[command(
    name = "mta",
    version,
    about,
    after_help = "Each command's --help ends with examples (run from the repository root)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper's figures 9-13 with the shipped defaults: runs the tractor and the
    /// assembly on the field after ploughing and writes DIR/report.md, DIR/fig09.png ...
    /// DIR/fig13.png (with their CSVs) and DIR/metrics.json.
    ///
    /// Every file is written whole (through a temporary file and a rename): an interrupted
    /// reproduction (Ctrl-C, exit status 130) leaves only complete files.
    #[command(display_order = 1, after_help = REPRODUCE_EXAMPLES)]
    Reproduce {
        /// Output folder (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Length of each run, s.
        #[arg(
            long,
            default_value_t = mta::reproduce::DEFAULT_DURATION,
            value_name = "S",
            allow_negative_numbers = true
        )]
        duration: f64,
        /// Print nothing but errors (no tables, no progress).
        #[arg(long, short)]
        quiet: bool,
        /// Print the metrics (the object of metrics.json) as one line of JSON on stdout
        /// instead of the tables.
        #[arg(long)]
        json: bool,
        /// Runs of the assembly besides the nominal one whose relative tolerance differs by
        /// 1e-6, 2e-6, ... (relative): the spread of the figures 12-13 metrics over them goes
        /// into metrics.json ("ensemble") and report.md. 0: none; at most 256.
        #[arg(
            long,
            default_value_t = mta::reproduce::DEFAULT_ENSEMBLE,
            value_name = "N",
            allow_negative_numbers = true,
            value_parser = mta::error::whole_number::<usize>
        )]
        ensemble: usize,
    },
    /// Simulate a scenario of the assembly (`.toml`: DIR/timeseries.csv and
    /// DIR/summary.json), or the passive motion of a URDF tree under gravity (CSV).
    ///
    /// A URDF tree (fixed base, no joint torques) is written as CSV: `t`, `q.<joint>`…,
    /// `v.<joint>`…, `energy`. Rows at exactly t = k/rate. Rows are flushed one by one: if the integration fails,
    /// what was written stays complete, the error (with its time) goes to stderr and the
    /// exit status is 2.
    ///
    /// With a scenario file (`.toml`, see docs/models.md "Scenario files"): runs the
    /// machine-tractor assembly it describes and writes DIR/timeseries.csv (the MODELS.md
    /// columns) and DIR/summary.json (the resolved scenario and headline figures).
    ///
    /// Interrupted (Ctrl-C, SIGTERM): stops after the row of the next sample, keeps every
    /// row, writes summary.json marked `"interrupted": true` and exits with status 130.
    #[command(display_order = 2, after_help = SIMULATE_EXAMPLES)]
    Simulate {
        /// The model: a URDF file (`.urdf`) or a scenario file (`.toml`).
        model: PathBuf,
        /// Initial state: a JSON file holding {"q": {joint: value}, "v": {...}}; missing
        /// joints are 0 (default: all zero). Joint torques (`tau`) must be absent or zero.
        #[arg(long, value_name = "FILE")]
        state: Option<PathBuf>,
        /// End time, s (required for a URDF model).
        #[arg(long = "t-end", value_name = "T", allow_negative_numbers = true)]
        t_end: Option<f64>,
        /// Output samples per second [default: 100].
        #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
        rate: Option<f64>,
        /// Integration method: dop853, dopri5, radau5, rk4 (fixed step 1/(10 rate)), auto
        /// (dopri5, switching to radau5 when the problem is found stiff) [default: dop853].
        #[arg(long, value_name = "NAME")]
        method: Option<String>,
        /// Relative tolerance; the absolute tolerance is the same [default: 1e-10].
        #[arg(long, value_name = "R", allow_negative_numbers = true)]
        rtol: Option<f64>,
        /// Output file (default: standard output); with a scenario: the output directory
        /// (required, created if missing).
        #[arg(long, value_name = "FILE.csv|DIR")]
        out: Option<PathBuf>,
        /// Scenario override `path.to.key=value` (repeatable; the value is read as a TOML
        /// value, else as a string), e.g. `--set tractor.articulation_angle=0.1`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// No progress or messages on stderr (errors still go there).
        #[arg(long, short)]
        quiet: bool,
        /// When done (or interrupted), print a summary as one line of JSON on stdout: with a
        /// scenario the object of summary.json; with a URDF model (which then needs --out
        /// FILE) `{"out", "rows", "t_end", "interrupted", "accepted_steps", "rejected_steps",
        /// "rhs_evals"}`.
        #[arg(long)]
        json: bool,
    },
    /// Print the dynamics of a URDF tree at one state as JSON (mass matrix, bias, gravity,
    /// forward dynamics, kinetic energy, per-link W_C and W_ω).
    #[command(display_order = 3, after_help = INSPECT_EXAMPLES)]
    Inspect {
        /// The URDF model (fixed base).
        model: PathBuf,
        /// State file {"q": {joint: value}, "v": {...}, "tau": {...}}; missing joints are 0.
        #[arg(long)]
        state: Option<PathBuf>,
        /// Nothing on stderr but errors (inspect prints nothing else there; accepted as by
        /// every subcommand).
        #[arg(long, short)]
        quiet: bool,
    },
    /// Small-oscillation modes of a scenario's assembly at rest on flat ground: natural
    /// frequencies, damping ratios and mode shapes of the linearised model about its static
    /// equilibrium, as a table or JSON (`--json`).
    #[command(display_order = 4, after_help = MODES_EXAMPLES)]
    Modes(mta::modes_cmd::ModesArgs),
    /// Run a scenario over the cartesian product of parameter lists (in parallel,
    /// resumable) and write DIR/summary.csv with one row of headline figures per case.
    ///
    /// Interrupted (Ctrl-C, SIGTERM): no further case starts, the running ones stop,
    /// summary.csv keeps the finished cases and the exit status is 130; the same command
    /// resumes with the cases not done.
    #[command(display_order = 5, after_help = SWEEP_EXAMPLES)]
    Sweep(mta::sweep_cmd::SweepArgs),
    /// Generate a two-track ground profile CSV, or analyse one (statistics, spatial PSD,
    /// ISO 8608 class).
    #[command(display_order = 6, after_help = mta::profile_cmd::EXAMPLES)]
    Profile(mta::profile_cmd::ProfileArgs),
    /// Write the kinematic tree of a scenario's assembly (bodies, joints, masses,
    /// placements) as URDF, for viewers and other dynamics libraries; the constraints,
    /// tyres, soil and governor have no URDF form and are left out.
    #[command(display_order = 7, after_help = URDF_EXAMPLES)]
    Urdf(mta::urdf_cmd::UrdfArgs),
}

// Examples of `--help`: real commands, run from the repository root.
const REPRODUCE_EXAMPLES: &str = "\
Examples:
  mta reproduce --out out                      # the five figures, report.md, metrics.json
  mta reproduce --out out/short --duration 5 -q";
const SIMULATE_EXAMPLES: &str = "\
Examples:
  mta simulate tests/data/trees/chain_5.urdf --t-end 2 --out chain.csv
  mta simulate tests/data/trees/panda.urdf --t-end 1 --rate 50 --method radau5 > panda.csv
  mta simulate scenarios/assembly-seedbed.toml --set run.duration=5 --out out/run1
  mta simulate scenarios/tractor-ploughed.toml --set run.speed=3.5 --out out/fast -q";
const INSPECT_EXAMPLES: &str = "\
Examples:
  mta inspect tests/data/trees/chain_2.urdf
  mta inspect tests/data/trees/panda.urdf --state state.json   # {\"q\": {\"panda_joint2\": 0.3}}";
const MODES_EXAMPLES: &str = "\
Examples:
  mta modes scenarios/tractor-seedbed.toml
  mta modes scenarios/assembly-seedbed.toml --set tractor.tyre.stiffness=400e3 --json";
const URDF_EXAMPLES: &str = "\
Examples:
  mta urdf scenarios/assembly-seedbed.toml --out assembly.urdf
  mta urdf scenarios/tractor-seedbed.toml --one-dof --set tractor.front.mass=5000 > tractor.urdf";
const SWEEP_EXAMPLES: &str = "\
Examples:
  mta sweep sweeps/example.toml --out out/sweep --jobs 2 --set run.duration=5
  mta sweep sweeps/example.toml --out out/shards --shard 1/3 --json -q   # a third of the cases";

/// Options of `mta simulate` as given on the command line (unset ones take the defaults of
/// the model kind).
struct SimulateArgs {
    state: Option<PathBuf>,
    t_end: Option<f64>,
    rate: Option<f64>,
    method: Option<String>,
    rtol: Option<f64>,
    out: Option<PathBuf>,
    quiet: bool,
    json: bool,
}

fn load_state(state: &Option<PathBuf>, model: &Path) -> Result<(StateFile, PathBuf), CliError> {
    Ok(match state {
        Some(p) => (
            serde_json::from_str::<StateFile>(&read(p)?).map_err(|source| CliError::Json {
                path: p.clone(),
                source,
            })?,
            p.clone(),
        ),
        None => (StateFile::default(), model.to_path_buf()),
    })
}

fn read(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Any error of a subcommand: printed on one line, exit status 2 (130 after an
/// interruption).
type Failure = Box<dyn std::error::Error>;

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Profile(args) => Ok(mta::profile_cmd::run(&args)?),
        Command::Sweep(args) => Ok(mta::sweep_cmd::run(&args).map(|_| ())?),
        Command::Modes(args) => Ok(mta::modes_cmd::run(&args)?),
        Command::Urdf(args) => Ok(mta::urdf_cmd::run(&args)?),
        Command::Reproduce {
            out,
            duration,
            quiet,
            json,
            ensemble,
        } => {
            if ensemble > 256 {
                return Err(CliError::Argument {
                    option: "--ensemble",
                    value: ensemble.to_string(),
                    reason: "must be at most 256",
                }
                .into());
            }
            if !(duration.is_finite() && duration >= 2.0) {
                return Err(CliError::Argument {
                    option: "--duration",
                    value: duration.to_string(),
                    reason: "must be at least 2 s",
                }
                .into());
            }
            mta::error::create_out_dir(&out).map_err(CliError::from)?;
            let bars = mta::progress::Bars::new(quiet);
            let rep = mta::reproduce::reproduce_with(
                &out,
                &mta::reproduce::Figure::ALL,
                duration,
                ensemble,
                &bars,
                |_, table| {
                    if !(quiet || json) {
                        // Informational: the files are the product, a closed pipe is not.
                        let _ = print_stdout(&format!("{table}\n"));
                    }
                },
            )
            .map_err(|source| CliError::Reproduce { source })?;
            if json {
                print_stdout(&format!("{}\n", rep.to_json()))?;
            } else if !quiet {
                print_stdout(&mta::reproduce::ensemble_table(&rep))?;
                print_stdout(&format!("wrote {}\n", out.join("report.md").display()))?;
            }
            Ok(())
        }
        Command::Inspect {
            model,
            state,
            quiet: _,
        } => {
            let m = appell::urdf::parse_urdf(&read(&model)?, appell::urdf::RootJoint::Fixed)
                .map_err(|source| CliError::Urdf {
                    path: model.clone(),
                    source,
                })?;
            let (file, path) = match &state {
                Some(p) => (
                    serde_json::from_str::<StateFile>(&read(p)?).map_err(|source| {
                        CliError::Json {
                            path: p.clone(),
                            source,
                        }
                    })?,
                    p.clone(),
                ),
                None => (StateFile::default(), model.clone()),
            };
            let vectors = file.to_vectors(&m).map_err(|reason| CliError::State {
                path: path.clone(),
                reason,
            })?;
            let report =
                inspect(&m, &vectors).map_err(|source| CliError::Dynamics { path, source })?;
            print_stdout(&format!(
                "{}\n",
                serde_json::to_string_pretty(&report).expect("reports serialize")
            ))?;
            Ok(())
        }
        Command::Simulate {
            model,
            state,
            t_end,
            rate,
            method,
            rtol,
            out,
            set,
            quiet,
            json,
        } => {
            let ext = model
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            if ext.as_deref() == Some("toml") {
                return Ok(simulate_scenario_file(
                    model,
                    ScenarioOptions {
                        state,
                        t_end,
                        rate,
                        method,
                        rtol,
                        out,
                        set,
                        quiet,
                        json,
                    },
                )?);
            }
            if let Some(first) = set.first() {
                return Err(CliError::Argument {
                    option: "--set",
                    value: first.clone(),
                    reason: "applies to scenario files (.toml) only",
                }
                .into());
            }
            let args = SimulateArgs {
                state,
                t_end,
                rate,
                method,
                rtol,
                out,
                quiet,
                json,
            };
            match ext.as_deref() {
                Some("urdf") => Ok(simulate_urdf(&model, &args)?),
                _ => Err(CliError::Argument {
                    option: "MODEL",
                    value: mta::error::shown(&model),
                    reason: "unknown model file type (expected .urdf or a .toml scenario)",
                }
                .into()),
            }
        }
    }
}

/// Options of `mta simulate SCENARIO.toml` as given on the command line.
struct ScenarioOptions {
    state: Option<PathBuf>,
    t_end: Option<f64>,
    rate: Option<f64>,
    method: Option<String>,
    rtol: Option<f64>,
    out: Option<PathBuf>,
    set: Vec<String>,
    quiet: bool,
    json: bool,
}

/// `mta simulate SCENARIO.toml --out DIR`: the URDF options do not apply (the scenario's
/// `run` section and `--set` replace them).
fn simulate_scenario_file(scenario: PathBuf, o: ScenarioOptions) -> Result<(), CliError> {
    let unused = |option: &'static str, value: String, reason: &'static str| {
        Err(CliError::Argument {
            option,
            value,
            reason,
        })
    };
    if let Some(p) = &o.state {
        return unused(
            "--state",
            mta::error::shown(p),
            "does not apply to a scenario",
        );
    }
    if let Some(t) = o.t_end {
        return unused(
            "--t-end",
            t.to_string(),
            "does not apply to a scenario (use --set run.duration=T)",
        );
    }
    if let Some(r) = o.rate {
        return unused(
            "--rate",
            r.to_string(),
            "does not apply to a scenario (use --set run.sample_rate=HZ)",
        );
    }
    if let Some(m) = o.method {
        return unused(
            "--method",
            m,
            "does not apply to a scenario (use --set run.method=NAME)",
        );
    }
    if let Some(r) = o.rtol {
        return unused(
            "--rtol",
            r.to_string(),
            "does not apply to a scenario (use --set run.rtol=R)",
        );
    }
    let Some(out) = o.out else {
        return unused(
            "--out",
            String::new(),
            "is required with a scenario (the output directory)",
        );
    };
    let result = mta::scenario_cmd::simulate_scenario(&mta::scenario_cmd::ScenarioArgs {
        scenario,
        overrides: o.set,
        out: out.clone(),
        quiet: o.quiet,
    });
    if o.json && matches!(result, Ok(_) | Err(CliError::Interrupted { .. })) {
        // The summary just written (complete or marked interrupted), on one line.
        let path = out.join(mta::scenario_cmd::SUMMARY_JSON);
        let text = read(&path)?;
        let summary: serde_json::Value =
            serde_json::from_str(&text).map_err(|source| CliError::Json { path, source })?;
        print_stdout(&format!("{summary}\n"))?;
    }
    result.map(|_| ())
}

/// `mta simulate MODEL.urdf`: the fixed-base tree under gravity, CSV rows as it goes.
fn simulate_urdf(model: &Path, args: &SimulateArgs) -> Result<(), CliError> {
    use appell::simulation::{Method, Observer, SimOptions, simulate};

    let positive = |option: &'static str, x: f64| {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(CliError::Argument {
                option,
                value: x.to_string(),
                reason: "must be a positive finite number",
            })
        }
    };
    let t_end = match args.t_end {
        None => {
            return Err(CliError::Argument {
                option: "--t-end",
                value: String::new(),
                reason: "is required with a URDF model",
            });
        }
        Some(t) if t.is_finite() && t >= 0.0 => t,
        Some(t) => {
            return Err(CliError::Argument {
                option: "--t-end",
                value: t.to_string(),
                reason: "must be a finite number >= 0",
            });
        }
    };
    if args.json && args.out.is_none() {
        return Err(CliError::Argument {
            option: "--json",
            value: String::new(),
            reason: "needs --out FILE with a URDF model (the CSV would share standard output)",
        });
    }
    let rate = positive("--rate", args.rate.unwrap_or(100.0))?;
    // The scenarios' bound on the output (mta_models::run::MAX_SAMPLES): --rate 1e12 wrote
    // 446 MB in 5 s.
    if t_end * rate > mta_models::run::MAX_SAMPLES {
        return Err(CliError::Argument {
            option: "--rate",
            value: rate.to_string(),
            reason: "gives more than 1e8 output rows over --t-end",
        });
    }
    let rtol = positive("--rtol", args.rtol.unwrap_or(1e-10))?;
    if rtol >= 1.0 {
        return Err(CliError::Argument {
            option: "--rtol",
            value: rtol.to_string(),
            reason: "must be below 1",
        });
    }
    let method = match &args.method {
        None => Method::Dop853,
        Some(name) => Method::from_name(name).ok_or_else(|| CliError::Argument {
            option: "--method",
            value: name.clone(),
            reason: "unknown method (expected dop853, dopri5, radau5, rk4 or auto)",
        })?,
    };
    let m = appell::urdf::parse_urdf(&read(model)?, appell::urdf::RootJoint::Fixed).map_err(
        |source| CliError::Urdf {
            path: model.to_path_buf(),
            source,
        },
    )?;
    let (file, state_path) = load_state(&args.state, model)?;
    let vectors = file.to_vectors(&m).map_err(|reason| CliError::State {
        path: state_path.clone(),
        reason,
    })?;
    if let Some((name, _)) = file.tau.iter().find(|(_, x)| **x != 0.0) {
        return Err(CliError::Argument {
            option: "--state",
            value: format!("{}: \"tau\".\"{name}\"", mta::error::shown(&state_path)),
            reason: "simulate has no joint torques (the tree moves passively)",
        });
    }
    let initial = appell::State {
        t: 0.0,
        q: vectors.q,
        v: vectors.v,
    };
    let mut settings = appell::integrate::Settings::default().rtol(rtol).atol(rtol);
    if method == Method::Rk4 {
        settings = settings.initial_step(0.1 / rate);
    }
    let options = SimOptions {
        method,
        settings,
        sample_rate: Some(rate),
        switch_partitions: true,
    };
    if let Some(p) = args.out.as_ref().filter(|p| p.is_dir()) {
        return Err(CliError::OutIsADirectory { path: p.clone() });
    }
    let (sink, out_name): (Box<dyn std::io::Write>, PathBuf) = match &args.out {
        Some(p) => (
            Box::new(std::fs::File::create(p).map_err(|source| CliError::Io {
                path: p.clone(),
                source,
            })?),
            p.clone(),
        ),
        None => (
            Box::new(std::io::stdout().lock()),
            PathBuf::from("<stdout>"),
        ),
    };
    let io_err = |source| CliError::Io {
        path: out_name.clone(),
        source,
    };
    let mut csv = mta::csv_out::SimCsv::new(&m, sink).map_err(io_err)?;
    let bars = mta::progress::Bars::new(args.quiet);
    let bar = bars.time("simulate", t_end);
    let mut interrupted = false;
    let mut observer =
        |m: &appell::Model, ws: &appell::Workspace, t, q: &[f64], u: &[f64], v: &[f64]| {
            let flow = csv.observe(m, ws, t, q, u, v);
            bar.set(t);
            // Checked after the row is written whole: the run stops at a sample boundary.
            interrupted = flow.is_continue() && mta::interrupt::requested();
            if interrupted {
                std::ops::ControlFlow::Break(())
            } else {
                flow
            }
        };
    let result = simulate(&m, &initial, t_end, &options, &mut observer);
    bar.finish();
    let (rows, last_t) = (csv.rows(), csv.last_time());
    // Rows written so far are flushed whatever happened; a write error comes first (the run
    // stopped because of it).
    let written = csv.finish();
    written.map_err(io_err)?;
    let summary = result.map_err(|source| CliError::Simulation {
        path: model.to_path_buf(),
        source: source.into(),
    })?;
    if let Some(switch) = &summary.switch {
        eprintln!("mta: {switch}");
    }
    if args.json {
        let json = serde_json::json!({
            "out": out_name,
            "switch": summary.switch.as_ref().map(mta::scenario_cmd::switch_json),
            "rows": rows,
            "t_end": last_t,
            "interrupted": interrupted,
            "accepted_steps": summary.stats.accepted,
            "rejected_steps": summary.stats.rejected,
            "rhs_evals": summary.stats.rhs_evals,
        });
        print_stdout(&format!("{json}\n"))?;
    }
    if interrupted {
        return Err(CliError::Interrupted {
            t: last_t.unwrap_or(initial.t),
            rows,
            path: out_name,
        });
    }
    Ok(())
}

/// Clap's usage error on one line: its paragraphs without the usage and the help hint
/// (`unrecognized subcommand 'frob'`, `the following required arguments were not provided:
/// <MODEL>`), each paragraph's lines joined.
fn one_line_usage_error(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let parts: Vec<String> = text
        .split("\n\n")
        .filter(|p| {
            let p = p.trim_start();
            !(p.is_empty() || p.starts_with("Usage:") || p.starts_with("For more information"))
        })
        .map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect();
    let msg = parts.join("; ");
    let msg = msg.strip_prefix("error: ").unwrap_or(&msg);
    format!("{msg} (see mta --help)")
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help, --version: clap's own text on stdout, exit 0.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            eprintln!("mta: a command is required (see mta --help)");
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("mta: {}", one_line_usage_error(&e));
            return ExitCode::from(2);
        }
    };
    let long_running = matches!(
        cli.command,
        Command::Reproduce { .. } | Command::Simulate { .. } | Command::Sweep(_)
    );
    let handler = if long_running {
        mta::interrupt::install()
    } else {
        Ok(())
    };
    if let Err(e) = handler {
        // Not fatal: Ctrl-C then ends the tool at once (rows written so far stay whole).
        eprintln!("mta: warning: interruptions not handled: {e}");
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line whatever the message quotes (a file name with a line break, say).
            eprintln!("mta: {}", mta::error::escape_control(&e.to_string()));
            if mta::interrupt::requested() {
                ExitCode::from(mta::interrupt::EXIT_STATUS)
            } else {
                ExitCode::from(2)
            }
        }
    }
}
