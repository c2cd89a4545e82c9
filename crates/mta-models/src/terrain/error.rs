//! Typed errors of the terrain module.

use std::path::PathBuf;

/// Everything that can go wrong while building or loading a terrain.
///
/// Evaluating a finished height field never fails; all checks happen at
/// construction time, so user input (configuration values, CSV files) is
/// reported through this type instead of panicking.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TerrainError {
    /// A numeric parameter is out of its admissible range or not finite.
    #[error("invalid terrain parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the offending parameter (as spelled in the configuration).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// An ISO 8608 class name that is not one of `A` ... `H`.
    #[error(
        "unknown ISO 8608 class `{value}` in field `{field}` (expected one of A, B, C, D, E, F, G, H)"
    )]
    UnknownClass {
        /// Name of the configuration field holding the class.
        field: &'static str,
        /// The rejected text.
        value: String,
    },
    /// In-memory samples handed to a sampled profile are unusable.
    #[error("invalid profile samples at index {index}: {reason}")]
    InvalidSamples {
        /// Index of the first offending sample.
        index: usize,
        /// Why the samples were rejected.
        reason: &'static str,
    },
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A required column is absent from the CSV header.
    #[error("{}: header has no column `{column}` (expected `distance,left,right`)", path.display())]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The missing column's name.
        column: &'static str,
    },
    /// A cell is not a number.
    #[error("{}:{line}: column {index} (`{column}`): `{}` is not a number", path.display(), value.escape_debug())]
    NotANumber {
        /// The file.
        path: PathBuf,
        /// 1-based line number in the file.
        line: u64,
        /// Column name.
        column: &'static str,
        /// 1-based column position in the record.
        index: usize,
        /// The offending text.
        value: String,
    },
    /// A cell parses as a number but is NaN or infinite.
    #[error("{}:{line}: column {index} (`{column}`): value {value} is not finite", path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// 1-based line number in the file.
        line: u64,
        /// Column name.
        column: &'static str,
        /// 1-based column position in the record.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The distance column does not increase strictly.
    #[error("{}:{line}: column {index} (`distance`): {value} does not exceed the previous distance {previous}", path.display())]
    NotIncreasing {
        /// The file.
        path: PathBuf,
        /// 1-based line number in the file.
        line: u64,
        /// 1-based column position of `distance` in the record.
        index: usize,
        /// The previous row's distance.
        previous: f64,
        /// This row's distance.
        value: f64,
    },
    /// Fewer data rows than an interpolated profile needs.
    #[error("{}: {rows} data row(s), at least {min} required", path.display())]
    TooFewRows {
        /// The file.
        path: PathBuf,
        /// Number of data rows found.
        rows: usize,
        /// Minimum number of rows.
        min: usize,
    },
    /// The CSV layer rejected the file (e.g. a record with a different
    /// number of fields than the header).
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line number, when the CSV layer reports one.
        line: Option<u64>,
        /// Description from the CSV layer.
        message: String,
    },
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, TerrainError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(TerrainError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, TerrainError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(TerrainError::InvalidParameter {
            field,
            value,
            reason: "must be finite",
        })
    }
}
