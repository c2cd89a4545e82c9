//! Typed errors of scenario files: each names the file and the key.

use std::path::PathBuf;

use crate::number_text::short;
use crate::terrain::TerrainError;
use crate::tyre::SkidError;

/// Where a value came from: the scenario file or a `--set` override.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Written in the file (or taken from a preset).
    File,
    /// Given as `--set KEY=VALUE`.
    Override,
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::File => Ok(()),
            Self::Override => f.write_str(" (from --set)"),
        }
    }
}

/// Everything that can be wrong with a scenario file or its overrides.
///
/// `file` is the scenario file's name as given; `key` the dotted path of the culprit
/// (`tractor.tyre.stiffness`) exactly as it is spelled in the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{}:{line}:{column}: TOML syntax error: {message}", file.display())]
    Syntax {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// A `--set` argument is not of the form `path.to.key=value`.
    #[error("--set {arg}: {reason}")]
    BadOverride {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A key that no section, preset or field kind has.
    #[error("{}: unknown key `{key}`{origin}", file.display())]
    UnknownKey {
        /// The file.
        file: PathBuf,
        /// The key.
        key: String,
        /// File or override.
        origin: Origin,
    },
    /// A value of the wrong TOML type.
    #[error("{}: {key}: expected {expected}, got {found}{origin}", file.display())]
    WrongType {
        /// The file.
        file: PathBuf,
        /// The key.
        key: String,
        /// What the key holds (`a number`, `a table`, ...).
        expected: &'static str,
        /// What was given (TOML type and value).
        found: String,
        /// File or override.
        origin: Origin,
    },
    /// A required key is absent.
    #[error("{}: {key}: missing ({reason}){origin}", file.display())]
    Missing {
        /// The file.
        file: PathBuf,
        /// The key.
        key: String,
        /// Why it is required.
        reason: &'static str,
        /// Where the key that requires it was set (`field.kind` for a field's keys).
        origin: Origin,
    },
    /// A value outside its physical range.
    #[error("{}: {key}: {reason}, got {}{origin}", file.display(), short(*value))]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The key.
        key: String,
        /// The rule (`must be positive`, ...).
        reason: &'static str,
        /// The value given.
        value: f64,
        /// File or override.
        origin: Origin,
    },
    /// A skid polynomial that is not increasing on its working range.
    #[error("{}: {key}: {source}{origin}", file.display())]
    Skid {
        /// The file.
        file: PathBuf,
        /// The key of the traction table.
        key: String,
        /// What is wrong with the polynomial.
        source: SkidError,
        /// File or override.
        origin: Origin,
    },
    /// A preset name that does not exist.
    #[error("{}: {key}: unknown preset `{value}` (expected {expected}){origin}", file.display())]
    UnknownPreset {
        /// The file.
        file: PathBuf,
        /// `tractor.preset` or `sower.preset`.
        key: String,
        /// The name given.
        value: String,
        /// The known names.
        expected: &'static str,
        /// File or override.
        origin: Origin,
    },
    /// A `field.kind` that does not exist.
    #[error(
        "{}: field.kind: unknown field kind `{value}` (expected flat, paper-seedbed, paper-ploughed, iso8608 or csv){origin}",
        file.display()
    )]
    UnknownFieldKind {
        /// The file.
        file: PathBuf,
        /// The kind given.
        value: String,
        /// File or override.
        origin: Origin,
    },
    /// A value the typed parameters reject (an unknown enumeration name, an integer out of
    /// range, an incomplete table after a change of `model`).
    #[error("{}: {key}: {message}{origin}", file.display())]
    Value {
        /// The file.
        file: PathBuf,
        /// The key (or the table) at fault.
        key: String,
        /// The deserializer's message.
        message: String,
        /// File or override.
        origin: Origin,
    },
    /// A `--set` override of a sower key on a scenario whose sower is not hitched (no
    /// `[sower]` section, or `sower.enabled = false` in the file), without
    /// `--set sower.enabled=...`: the override would have hitched the preset sower silently
    /// (or had no effect).
    #[error(
        "{}: {key}: {}; add --set sower.enabled=true to hitch {} (from --set)",
        file.display(),
        if *disabled { "the scenario's sower is unhitched (sower.enabled = false)" } else { "the scenario has no sower" },
        if *disabled { "it" } else { "one" }
    )]
    SowerNotHitched {
        /// The file.
        file: PathBuf,
        /// The first sower key the overrides set.
        key: String,
        /// Whether the file has a `[sower]` section with `enabled = false` (else none).
        disabled: bool,
    },
    /// The field could not be built (bad parameter, unreadable or malformed CSV profile).
    #[error("{}: {key}: {}{origin}", file.display(), super::merge::escape_control(&source.to_string()))]
    Terrain {
        /// The file.
        file: PathBuf,
        /// The key at fault (`field.track`, `field.path`, ...).
        key: String,
        /// The terrain's error.
        source: Box<TerrainError>,
        /// File or override.
        origin: Origin,
    },
}

impl ScenarioError {
    /// The dotted key at fault, when the error names one.
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::UnknownKey { key, .. }
            | Self::WrongType { key, .. }
            | Self::Missing { key, .. }
            | Self::Invalid { key, .. }
            | Self::Skid { key, .. }
            | Self::UnknownPreset { key, .. }
            | Self::Value { key, .. }
            | Self::Terrain { key, .. }
            | Self::SowerNotHitched { key, .. } => Some(key),
            Self::UnknownFieldKind { .. } => Some("field.kind"),
            Self::Io { .. } | Self::Syntax { .. } | Self::BadOverride { .. } => None,
        }
    }

    /// Where the key at fault was set: in the file, or by `--set` ([`Origin::Override`]);
    /// `None` for errors about the file as a whole.
    pub fn origin(&self) -> Option<Origin> {
        match self {
            Self::UnknownKey { origin, .. }
            | Self::WrongType { origin, .. }
            | Self::Missing { origin, .. }
            | Self::Invalid { origin, .. }
            | Self::Skid { origin, .. }
            | Self::UnknownPreset { origin, .. }
            | Self::UnknownFieldKind { origin, .. }
            | Self::Value { origin, .. }
            | Self::Terrain { origin, .. } => Some(*origin),
            Self::SowerNotHitched { .. } => Some(Origin::Override),
            Self::Io { .. } | Self::Syntax { .. } | Self::BadOverride { .. } => None,
        }
    }
}
