//! Ride analysis: spectra, peaks, oscillation measures and ISO 2631-1
//! whole-body-vibration evaluation of simulated (or measured) signals.
//!
//! # Contents
//!
//! | module | holds |
//! |---|---|
//! | [`psd`] | one-sided PSD by Welch's method ([`Welch`], [`WelchSettings`], [`Psd`]) |
//! | [`window`], [`detrend`] | segment windows and trend removal used by [`psd`] |
//! | [`peaks`] | local maxima, prominence, parabolic / log-parabolic refinement |
//! | [`oscillation`] | amplitude, dominant period, logarithmic decrement, damping ratio |
//! | [`stats`] | mean, RMS, standard deviation, quantiles |
//! | [`iso2631`] | ISO 2631-1 frequency weightings $W_k$, $W_d$ (and $W_c$, $W_e$, $W_j$, $W_f$) |
//! | [`exposure`] | weighted RMS, running RMS / MTVV, vibration dose value |
//! | [`error`] | [`RideError`] |
//!
//! # Example: the PSD of a sine and its peak
//!
//! A 15.9 Hz sine of amplitude 2 m/s² sampled at 500 Hz for 20 s: its
//! spectral density (in (m/s²)²/Hz) peaks at the sine frequency, and the
//! power under the peak is the mean square $A^2/2$.
//!
//! ```
//! use mta_models::ride::{welch, WelchSettings};
//!
//! let fs = 500.0;
//! let a: Vec<f64> = (0..10_000)
//!     .map(|n| 2.0 * (2.0 * std::f64::consts::PI * 15.9 * n as f64 / fs).sin())
//!     .collect();
//! let psd = welch(&a, &WelchSettings::new(fs).with_segment_length(1024))?;
//! let peaks = psd.highest_peaks(1, 10.0)?;
//! assert!((peaks[0].frequency - 15.9).abs() < 0.02); // bins are 0.49 Hz apart
//! assert!((psd.band_power(10.0, 20.0) - 2.0).abs() < 0.01); // A²/2
//! # Ok::<(), mta_models::ride::RideError>(())
//! ```
//!
//! # Conventions
//!
//! Signals are slices of equally spaced samples; the sample rate $f_s$ (Hz)
//! is passed explicitly. Spectral densities are one-sided, in
//! (signal unit)²/Hz. No function panics on user input: empty or non-finite
//! signals and out-of-range settings give a [`RideError`].
//!
//! # References
//!
//! - P. D. Welch, "The use of fast Fourier transform for the estimation of
//!   power spectra", *IEEE Trans. Audio Electroacoust.* 15 (2), 70–73, 1967.
//! - ISO 2631-1:1997, *Mechanical vibration and shock — Evaluation of human
//!   exposure to whole-body vibration — Part 1: General requirements*
//!   (Annex A: frequency weightings; Table 3: weighting factors; 6.3: running
//!   RMS, MTVV and VDV).

pub mod detrend;
pub mod error;
pub mod exposure;
pub mod iso2631;
pub mod oscillation;
pub mod peaks;
pub mod psd;
pub mod stats;
pub mod window;

pub use detrend::Detrend;
pub use error::{Result, RideError};
pub use exposure::{crest_factor, mtvv, running_rms, vdv, weighted_rms, weighted_rms_from_psd};
pub use iso2631::{
    Weighting, WeightingFilter, WeightingParameters, weight, weight_in_frequency_domain,
};
pub use oscillation::{Decay, amplitude, dominant_period_psd, free_decay, zero_crossing_period};
pub use peaks::{Interpolation, Peak, PeakSettings, find_peaks, highest_peaks};
pub use psd::{Overlap, Psd, Welch, WelchSettings, welch};
pub use window::Window;
