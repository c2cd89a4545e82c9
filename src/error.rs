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
    /// `--out` of a URDF simulation names a directory: there it is the CSV file to write.
    #[error(
        "--out {}: is a directory; for a URDF model --out names the CSV file to write",
        shown(path)
    )]
    OutIsADirectory {
        /// The path given.
        path: PathBuf,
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
    /// The output directory (`--out`) cannot be made.
    #[error("{0}")]
    OutDir(#[from] OutDirError),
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

/// The output directory given by `--out` (a folder: `simulate SCENARIO.toml`, `sweep`,
/// `reproduce`) could not be created.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OutDirError {
    /// `path`, or the folder `file` on the way to it, is an existing file.
    #[error(
        "--out {}: {} an existing file; --out expects a directory (created if missing)",
        shown(path),
        if path == file { "is".to_string() } else { format!("{} is", shown(file)) }
    )]
    NotADirectory {
        /// The directory asked for.
        path: PathBuf,
        /// The file in the way (`path` itself or one of its parents).
        file: PathBuf,
    },
    /// Creating the directory failed otherwise (permissions, a full disk, ...).
    #[error("--out {}: cannot create the directory: {source}", shown(path))]
    Create {
        /// The directory asked for.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Creates the output directory `path` of `--out` and its missing parents; an existing file
/// in the way is [`OutDirError::NotADirectory`] (the bare system error, "File exists", named
/// neither `--out` nor what was expected).
///
/// ```
/// let file = std::env::temp_dir().join(format!("mta-doc-out-{}", std::process::id()));
/// std::fs::write(&file, "x").unwrap();
/// let e = mta::error::create_out_dir(&file).unwrap_err().to_string();
/// assert!(e.starts_with("--out ") && e.contains("expects a directory"), "{e}");
/// std::fs::remove_file(&file).unwrap();
/// ```
pub fn create_out_dir(path: &Path) -> Result<(), OutDirError> {
    std::fs::create_dir_all(path).map_err(|source| {
        // The nearest existing part of the path: a file there is what blocks the folder.
        let existing = path.ancestors().find(|a| a.symlink_metadata().is_ok());
        match existing {
            Some(a) if !a.as_os_str().is_empty() && !a.is_dir() => OutDirError::NotADirectory {
                path: path.to_path_buf(),
                file: a.to_path_buf(),
            },
            _ => OutDirError::Create {
                path: path.to_path_buf(),
                source,
            },
        }
    })
}

/// Parses a whole-number option (`--ensemble`, `--seed`, `--jobs`) for clap: a negative
/// value is "must not be negative", not clap's "unexpected argument '-1'" (the options
/// that use it accept values starting with `-`) nor "invalid digit".
///
/// ```
/// assert_eq!(mta::error::whole_number::<u64>("42"), Ok(42));
/// assert_eq!(mta::error::whole_number::<usize>("-1").unwrap_err(), "must not be negative");
/// assert!(mta::error::whole_number::<u64>("1.5").is_err());
/// ```
pub fn whole_number<T>(s: &str) -> Result<T, String>
where
    T: std::str::FromStr<Err = std::num::ParseIntError>,
{
    use std::num::IntErrorKind;
    s.parse::<T>().map_err(|e| match e.kind() {
        _ if s.starts_with('-') && s[1..].parse::<T>().is_ok() => {
            "must not be negative".to_string()
        }
        IntErrorKind::PosOverflow => "too large".to_string(),
        IntErrorKind::Empty => "a whole number is required".to_string(),
        _ => "expected a whole number".to_string(),
    })
}

/// `e` followed by its chain of sources, joined by `": "` (one line). A cause whose text the
/// line already holds (an error that prints its source itself) is not repeated.
fn with_causes(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !s.contains(&text) {
            s.push_str(": ");
            s.push_str(&text);
        }
        cause = c.source();
    }
    s
}

/// `s` with its control characters escaped: a key or value quoted from a file, or any
/// message, cannot split the one-line message (the core's [`appell::error::escape_control`]).
pub use appell::error::escape_control;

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

#[cfg(test)]
mod tests {
    use super::*;

    /// An error that prints its source itself is not followed by it again ("reproduce:
    /// out: File exists (os error 17): File exists (os error 17)").
    #[test]
    fn a_cause_already_printed_is_not_repeated() {
        let e = CliError::Reproduce {
            source: crate::reproduce::ReproduceError::Io {
                path: PathBuf::from("out/fig09.csv"),
                source: std::io::Error::from_raw_os_error(17),
            },
        };
        let text = e.to_string();
        let os = std::io::Error::from_raw_os_error(17).to_string();
        assert_eq!(text, format!("reproduce: out/fig09.csv: {os}"));
    }
}
