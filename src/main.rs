//! The `mta` command-line tool.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use mta::error::CliError;
use mta::inspect::inspect;
use mta::state_file::StateFile;

/// Dynamics of machine-tractor assemblies.
#[derive(Parser)]
#[command(name = "mta", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the dynamics of a URDF tree at one state as JSON (mass matrix, bias, gravity,
    /// forward dynamics, kinetic energy, per-link W_C and W_ω).
    ///
    /// Example: mta inspect tests/data/trees/panda.urdf --state state.json
    Inspect {
        /// The URDF model (fixed base).
        model: PathBuf,
        /// State file {"q": {joint: value}, "v": {...}, "tau": {...}}; missing joints are 0.
        #[arg(long)]
        state: Option<PathBuf>,
    },
}

fn read(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Inspect { model, state } => {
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
            println!(
                "{}",
                serde_json::to_string_pretty(&report).expect("reports serialize")
            );
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("mta: {e}");
            ExitCode::from(2)
        }
    }
}
