//! Errors of the command-line tool: each is one readable line naming the file and the culprit.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// Writes `text` to standard output as it is. A reader that closed the pipe early (`| head`)
/// is not an error (the output is simply not wanted any more); any other failure is
/// [`CliError::Io`] on `<stdout>`, never the panic of `println!`.
pub fn print_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::Io {
            path: PathBuf::from("<stdout>"),
            source: e,
        }),
        _ => Ok(()),
    }
}

/// An error of the `mta` tool. The binary prints it on one line and exits with status 2.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CliError {
    /// A file could not be read or written.
    #[error("{}: {source}", shown(path))]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Another `mta` run is writing into the output folder.
    #[error(
        "{}: another mta run is writing into this folder (use another --out)",
        shown(path)
    )]
    Busy {
        /// The folder.
        path: PathBuf,
    },
    /// A URDF file could not be imported.
    #[error("{}: {source}", shown(path))]
    Urdf {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: appell::urdf::UrdfError,
    },
    /// A JSON file is malformed.
    #[error("{}: malformed JSON: {}", shown(path), escape_control(&source.to_string()))]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's error (with line and column).
        source: serde_json::Error,
    },
    /// A state file names an unknown joint or holds a bad value.
    #[error("{}: {reason}", shown(path))]
    State {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: crate::state_file::StateFileError,
    },
    /// The dynamics failed at the given input.
    #[error("{}: {source}", shown(path))]
    Dynamics {
        /// The model or state file the input came from.
        path: PathBuf,
        /// The error.
        source: appell::DynamicsError,
    },
    /// A simulation failed after the output written so far (which stays complete).
    #[error("{}: simulation failed: {}", shown(path), with_causes(source))]
    Simulation {
        /// The model file.
        path: PathBuf,
        /// The integrator's or the model's error, with the time and the last good state, or
        /// the state the model stopped at (an assembly that overturned).
        source: mta_models::run::RunError,
    },
    /// A scenario file or one of its `--set` overrides is invalid (the error names the file
    /// and the key).
    #[error("{0}")]
    Scenario(#[from] mta_models::scenario::ScenarioError),
    /// A model could not be built from valid parameters.
    #[error("{}: {source}", shown(path))]
    Model {
        /// The scenario (or model) file.
        path: PathBuf,
        /// The model builder's error.
        source: appell::ModelError,
    },
    /// The reproduction failed (a run, the analysis or writing its files).
    #[error("reproduce: {}", with_causes(source))]
    Reproduce {
        /// What failed.
        source: crate::reproduce::ReproduceError,
    },
    /// The run was interrupted (SIGINT/SIGTERM, see [`crate::interrupt`]) after writing
    /// `rows` complete rows up to time `t`. Not a failure of the input: the binary exits with
    /// status [`crate::interrupt::EXIT_STATUS`].
    #[error("interrupted at t = {t} s; {rows} rows kept in {}", shown(path))]
    Interrupted {
        /// Time of the last row written, s (the start time if none was).
        t: f64,
        /// Rows written.
        rows: usize,
        /// Where they are.
        path: PathBuf,
    },
    /// A command-line value is out of range or unknown.
    #[error("{option} {value}: {reason}")]
    Argument {
        /// The option (`--rate`, ...).
        option: &'static str,
        /// The value given.
        value: String,
        /// What is wrong.
        reason: &'static str,
    },
}

/// `e` followed by its chain of sources, joined by `": "` (one line).
fn with_causes(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}

/// `s` with its control characters escaped: a key or value quoted from a file (a JSON key
/// with a line break in it), or any message, cannot split the one-line message.
///
/// ```
/// assert_eq!(mta::error::escape_control("a\nb\tc"), "a\\nb\\tc");
/// assert_eq!(mta::error::escape_control("plain é"), "plain é");
/// ```
pub fn escape_control(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// A path for an error line: as is when it holds no control character, else quoted with
/// its control characters escaped (`"out/a\nb.csv"`, as `{:?}` writes it), so that a file
/// name with a line break cannot split the line.
///
/// ```
/// use std::path::Path;
/// assert_eq!(mta::error::shown(Path::new("out/a.csv")), "out/a.csv");
/// assert_eq!(mta::error::shown(Path::new("out/a\nb.csv")), "\"out/a\\nb.csv\"");
/// ```
pub fn shown(path: &Path) -> String {
    let text = path.to_string_lossy();
    if text.chars().any(char::is_control) {
        format!("{text:?}")
    } else {
        text.into_owned()
    }
}
