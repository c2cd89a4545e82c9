//! Typed errors of the ride-analysis functions.

/// Result alias of the ride-analysis module.
pub type Result<T> = std::result::Result<T, RideError>;

/// Errors reported by the ride-analysis functions.
///
/// Every function of [`crate::ride`] validates its input and returns one of
/// these instead of panicking.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RideError {
    /// The signal (or spectrum) has no samples.
    #[error("the signal is empty")]
    EmptySignal,

    /// The requested segment is longer than the signal.
    #[error("segment length {segment} is longer than the signal ({signal} samples)")]
    SegmentLongerThanSignal {
        /// Requested segment length in samples.
        segment: usize,
        /// Length of the signal in samples.
        signal: usize,
    },

    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite ({value})")]
    NonFinite {
        /// Index of the first offending sample.
        index: usize,
        /// Its value.
        value: f64,
    },

    /// A setting is out of its admissible range.
    #[error("bad setting `{name}` = {value}: {reason}")]
    BadSetting {
        /// Name of the setting (field or argument name).
        name: &'static str,
        /// The rejected value (integers are converted to `f64`).
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },

    /// Two slices that must have the same length do not.
    #[error("length mismatch: `{what}` has {found} elements, expected {expected}")]
    LengthMismatch {
        /// Which argument has the wrong length.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },

    /// The signal is too short for the requested measure.
    #[error("signal too short: {needed} samples needed, {found} given")]
    TooShort {
        /// Minimum number of samples.
        needed: usize,
        /// Number of samples given.
        found: usize,
    },

    /// Too few oscillations (crossings or extrema) to estimate a measure.
    #[error("not enough oscillations: {needed} {what} needed, {found} found")]
    NotEnoughOscillations {
        /// What was counted (`"zero crossings"`, `"cycles"`, ...).
        what: &'static str,
        /// Minimum number required.
        needed: usize,
        /// Number found.
        found: usize,
    },

    /// The spectrum has no peak satisfying the criteria.
    #[error("no spectral peak satisfies the criteria")]
    NoPeak,
}

/// Checks that `x` is non-empty and has only finite samples.
pub(crate) fn check_signal(x: &[f64]) -> Result<()> {
    if x.is_empty() {
        return Err(RideError::EmptySignal);
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(RideError::NonFinite {
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}

/// Checks that a sample rate (or any strictly positive real setting) is valid.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(RideError::BadSetting {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}
