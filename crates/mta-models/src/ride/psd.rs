//! One-sided power spectral density by Welch's method.
//!
//! The signal $x_n$ ($n = 0,\dots,N-1$, sample rate $f_s$) is cut into $K$
//! segments of length $M$ that start $D = M - L$ samples apart ($L$ = overlap).
//! Each segment is detrended, multiplied by the window $w_m$, zero-padded to
//! the FFT length $N_\mathrm{fft} \ge M$ and transformed:
//!
//! $$ X_k^{(i)} = \sum_{m=0}^{M-1} w_m\thinspace  \tilde x_{iD+m}\thinspace  e^{-2\pi j k m / N_\mathrm{fft}}. $$
//!
//! The one-sided density at $f_k = k f_s / N_\mathrm{fft}$,
//! $k = 0,\dots,\lfloor N_\mathrm{fft}/2\rfloor$, is the average
//!
//! $$ G(f_k) = \frac{c_k}{f_s \sum_m w_m^2}\thinspace \frac1K \sum_{i=0}^{K-1} \bigl|X_k^{(i)}\bigr|^2, $$
//!
//! with $c_k = 1$ at $k = 0$ and at the Nyquist bin of an even
//! $N_\mathrm{fft}$, and $c_k = 2$ otherwise. Its unit is (signal unit)²/Hz,
//! e.g. (m/s²)²/Hz for an acceleration in m/s², and
//! $\sum_k G(f_k)\thinspace \Delta f$ with $\Delta f = f_s/N_\mathrm{fft}$
//! approximates the variance of the detrended signal.
//!
//! This is the estimator of `scipy.signal.welch(..., scaling='density',
//! average='mean')` reimplemented here; the defaults of [`WelchSettings`] are
//! scipy's. Reference: P. D. Welch, "The use of fast Fourier transform for the
//! estimation of power spectra: a method based on time averaging over short,
//! modified periodograms", *IEEE Trans. Audio Electroacoust.* 15 (2), 1967,
//! pp. 70–73.

use std::fmt;
use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};

use super::detrend::Detrend;
use super::error::{Result, RideError, check_positive, check_signal};
use super::peaks::{Peak, PeakSettings, find_peaks, highest_peaks};
use super::window::Window;

/// Segment length used when [`WelchSettings::segment_length`] is `None` and
/// the signal is at least this long (scipy's `nperseg=256`).
pub const DEFAULT_SEGMENT_LENGTH: usize = 256;

/// Overlap of successive Welch segments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Overlap {
    /// Fraction of the segment length in $[0, 1)$; the overlap in samples is
    /// $\lfloor \text{fraction}\cdot M \rfloor$. `Fraction(0.5)` (the default)
    /// equals scipy's `noverlap = nperseg // 2`.
    Fraction(f64),
    /// Overlap in samples; must be smaller than the segment length.
    Samples(usize),
}

impl Default for Overlap {
    fn default() -> Self {
        Overlap::Fraction(0.5)
    }
}

/// Settings of a Welch PSD estimate.
///
/// `WelchSettings::default()` reproduces `scipy.signal.welch(x)` defaults:
/// Hann window, 256-sample segments (or the whole signal if shorter), 50 %
/// overlap, FFT length = segment length, constant (mean) detrending,
/// sample rate 1 Hz, density scaling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchSettings {
    /// Window applied to every segment.
    pub window: Window,
    /// Segment length $M$ in samples; `None` means
    /// $\min(256, N)$ like scipy. An explicit length longer than the signal is
    /// an error ([`RideError::SegmentLongerThanSignal`]).
    pub segment_length: Option<usize>,
    /// Overlap of successive segments.
    pub overlap: Overlap,
    /// FFT length $N_\mathrm{fft} \ge M$ (zero padding); `None` = segment length.
    pub fft_length: Option<usize>,
    /// Trend removed from each segment before windowing.
    pub detrend: Detrend,
    /// Sample rate $f_s$ in Hz (samples per second).
    pub sample_rate: f64,
}

impl Default for WelchSettings {
    fn default() -> Self {
        WelchSettings {
            window: Window::Hann,
            segment_length: None,
            overlap: Overlap::default(),
            fft_length: None,
            detrend: Detrend::Constant,
            sample_rate: 1.0,
        }
    }
}

impl WelchSettings {
    /// scipy defaults with the given sample rate in Hz.
    pub fn new(sample_rate: f64) -> Self {
        WelchSettings {
            sample_rate,
            ..Self::default()
        }
    }

    /// Sets the window.
    pub fn with_window(mut self, window: Window) -> Self {
        self.window = window;
        self
    }

    /// Sets the segment length in samples.
    pub fn with_segment_length(mut self, segment_length: usize) -> Self {
        self.segment_length = Some(segment_length);
        self
    }

    /// Sets the overlap.
    pub fn with_overlap(mut self, overlap: Overlap) -> Self {
        self.overlap = overlap;
        self
    }

    /// Sets the FFT length (zero padding of each segment).
    pub fn with_fft_length(mut self, fft_length: usize) -> Self {
        self.fft_length = Some(fft_length);
        self
    }

    /// Sets the detrending.
    pub fn with_detrend(mut self, detrend: Detrend) -> Self {
        self.detrend = detrend;
        self
    }

    /// Checks the settings that do not depend on the signal length.
    pub fn validate(&self) -> Result<()> {
        check_positive("sample_rate", self.sample_rate)?;
        if self.segment_length == Some(0) {
            return Err(RideError::BadSetting {
                name: "segment_length",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        match self.overlap {
            Overlap::Fraction(f) if !(f.is_finite() && (0.0..1.0).contains(&f)) => {
                return Err(RideError::BadSetting {
                    name: "overlap",
                    value: f,
                    reason: "fraction must lie in [0, 1)",
                });
            }
            _ => {}
        }
        if let (Some(m), Some(nfft)) = (self.segment_length, self.fft_length)
            && nfft < m
        {
            return Err(RideError::BadSetting {
                name: "fft_length",
                value: nfft as f64,
                reason: "must not be shorter than the segment length",
            });
        }
        Ok(())
    }

    /// Resolves segment length, overlap and FFT length for a signal of `n`
    /// samples: returns $(M, L, N_\mathrm{fft})$.
    pub fn resolve(&self, n: usize) -> Result<(usize, usize, usize)> {
        self.validate()?;
        if n == 0 {
            return Err(RideError::EmptySignal);
        }
        let m = match self.segment_length {
            None => n.min(DEFAULT_SEGMENT_LENGTH),
            Some(m) if m > n => {
                return Err(RideError::SegmentLongerThanSignal {
                    segment: m,
                    signal: n,
                });
            }
            Some(m) => m,
        };
        let overlap = match self.overlap {
            Overlap::Fraction(f) => (f * m as f64).floor() as usize,
            Overlap::Samples(l) => l,
        };
        if overlap >= m {
            return Err(RideError::BadSetting {
                name: "overlap",
                value: overlap as f64,
                reason: "overlap in samples must be smaller than the segment length",
            });
        }
        let nfft = self.fft_length.unwrap_or(m);
        if nfft < m {
            return Err(RideError::BadSetting {
                name: "fft_length",
                value: nfft as f64,
                reason: "must not be shorter than the segment length",
            });
        }
        Ok((m, overlap, nfft))
    }
}

/// A one-sided power spectral density.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Psd {
    /// Bin frequencies $f_k = k f_s/N_\mathrm{fft}$ in Hz, ascending from 0.
    pub frequencies: Vec<f64>,
    /// Density $G(f_k)$ in (signal unit)²/Hz.
    pub density: Vec<f64>,
    /// Number $K$ of averaged segments.
    pub segments: usize,
    /// Segment length $M$ in samples.
    pub segment_length: usize,
}

impl Psd {
    /// Bin spacing $\Delta f$ in Hz (0 for a single-bin spectrum).
    pub fn resolution(&self) -> f64 {
        if self.frequencies.len() > 1 {
            self.frequencies[1] - self.frequencies[0]
        } else {
            0.0
        }
    }

    /// Power in the band $[f_\mathrm{lo}, f_\mathrm{hi}]$ Hz,
    /// $\sum_{f_\mathrm{lo}\le f_k\le f_\mathrm{hi}} G(f_k)\thinspace \Delta f$, in
    /// (signal unit)². Over the whole spectrum this approximates the variance.
    pub fn band_power(&self, f_lo: f64, f_hi: f64) -> f64 {
        let df = self.resolution();
        self.frequencies
            .iter()
            .zip(&self.density)
            .filter(|(f, _)| **f >= f_lo && **f <= f_hi)
            .map(|(_, g)| g * df)
            .sum()
    }

    /// Local maxima of the density, see [`find_peaks`].
    pub fn peaks(&self, settings: &PeakSettings) -> Result<Vec<Peak>> {
        find_peaks(&self.frequencies, &self.density, settings)
    }

    /// The `n` highest peaks above `f_min` Hz in frequency order, see
    /// [`highest_peaks`].
    pub fn highest_peaks(&self, n: usize, f_min: f64) -> Result<Vec<Peak>> {
        highest_peaks(&self.frequencies, &self.density, n, f_min)
    }
}

/// A reusable Welch estimator: holds the FFT plan, the window and the work
/// buffers, so repeated estimates with the same segment and FFT length do not
/// allocate (apart from growing the caller's output vectors once).
pub struct Welch {
    settings: WelchSettings,
    planner: RealFftPlanner<f64>,
    plan: Option<Arc<dyn RealToComplex<f64>>>,
    segment_length: usize,
    window: Vec<f64>,
    window_power: f64,
    input: Vec<f64>,
    spectrum: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl fmt::Debug for Welch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Welch")
            .field("settings", &self.settings)
            .field("segment_length", &self.segment_length)
            .field("fft_length", &self.input.len())
            .finish_non_exhaustive()
    }
}

impl Welch {
    /// Creates an estimator; validates the settings. When the segment and
    /// FFT lengths are given explicitly the FFT is planned here, otherwise on
    /// first use (and again only if a signal changes the resolved lengths).
    pub fn new(settings: WelchSettings) -> Result<Self> {
        settings.validate()?;
        let mut w = Welch {
            settings,
            planner: RealFftPlanner::new(),
            plan: None,
            segment_length: 0,
            window: Vec::new(),
            window_power: 0.0,
            input: Vec::new(),
            spectrum: Vec::new(),
            scratch: Vec::new(),
        };
        if let Some(m) = settings.segment_length {
            w.prepare(m, settings.fft_length.unwrap_or(m));
        }
        Ok(w)
    }

    /// The settings of this estimator.
    pub fn settings(&self) -> &WelchSettings {
        &self.settings
    }

    fn prepare(&mut self, m: usize, nfft: usize) {
        if self.plan.is_some() && self.segment_length == m && self.input.len() == nfft {
            return;
        }
        let plan = self.planner.plan_fft_forward(nfft);
        self.input = plan.make_input_vec();
        self.spectrum = plan.make_output_vec();
        self.scratch = plan.make_scratch_vec();
        self.window.resize(m, 0.0);
        self.settings.window.fill(&mut self.window);
        self.window_power = self.window.iter().map(|w| w * w).sum();
        self.segment_length = m;
        self.plan = Some(plan);
    }

    /// Estimates the PSD of `x` into a new [`Psd`].
    pub fn estimate(&mut self, x: &[f64]) -> Result<Psd> {
        let mut psd = Psd::default();
        self.estimate_into(x, &mut psd)?;
        Ok(psd)
    }

    /// Estimates the PSD of `x` into `out`, reusing its vectors.
    pub fn estimate_into(&mut self, x: &[f64], out: &mut Psd) -> Result<()> {
        check_signal(x)?;
        let (m, overlap, nfft) = self.settings.resolve(x.len())?;
        self.prepare(m, nfft);
        let plan = match &self.plan {
            Some(p) => Arc::clone(p),
            None => unreachable!("prepare always sets a plan"),
        };
        let step = m - overlap;
        let segments = (x.len() - overlap) / step;
        let nbins = nfft / 2 + 1;
        out.density.clear();
        out.density.resize(nbins, 0.0);
        for i in 0..segments {
            let seg = &x[i * step..i * step + m];
            self.input[..m].copy_from_slice(seg);
            self.settings.detrend.apply(&mut self.input[..m]);
            for (v, w) in self.input[..m].iter_mut().zip(&self.window) {
                *v *= w;
            }
            self.input[m..].iter_mut().for_each(|v| *v = 0.0);
            // The buffers were made by the plan itself, so this cannot fail;
            // report a length mismatch rather than panic if it ever did.
            plan.process_with_scratch(&mut self.input, &mut self.spectrum, &mut self.scratch)
                .map_err(|_| RideError::LengthMismatch {
                    what: "FFT buffer",
                    expected: nfft,
                    found: self.input.len(),
                })?;
            for (g, c) in out.density.iter_mut().zip(&self.spectrum) {
                *g += c.norm_sqr();
            }
        }
        let fs = self.settings.sample_rate;
        let scale = 1.0 / (fs * self.window_power * segments as f64);
        let last_doubled = if nfft % 2 == 0 { nbins - 1 } else { nbins };
        for (k, g) in out.density.iter_mut().enumerate() {
            let c = if k == 0 || k >= last_doubled {
                1.0
            } else {
                2.0
            };
            *g *= c * scale;
        }
        out.frequencies.clear();
        out.frequencies
            .extend((0..nbins).map(|k| k as f64 * fs / nfft as f64));
        out.segments = segments;
        out.segment_length = m;
        Ok(())
    }
}

/// One-shot Welch estimate: `Welch::new(*settings)?.estimate(x)`.
///
/// ```
/// use mta_models::ride::{welch, WelchSettings};
/// let fs = 100.0;
/// let x: Vec<f64> = (0..1000).map(|n| (2.0 * std::f64::consts::PI * 10.0 * n as f64 / fs).sin()).collect();
/// let psd = welch(&x, &WelchSettings::new(fs)).unwrap();
/// // Total power ≈ variance of a unit sine = 1/2.
/// assert!((psd.band_power(0.0, 50.0) - 0.5).abs() < 0.01);
/// ```
pub fn welch(x: &[f64], settings: &WelchSettings) -> Result<Psd> {
    Welch::new(*settings)?.estimate(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_noise_level_and_parseval() {
        // Deterministic pseudo-noise: the mean level of a white PSD is σ²/(fs/2).
        let mut s = 12345_u64;
        let x: Vec<f64> = (0..20000)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
            })
            .collect();
        let fs = 50.0;
        let psd = welch(&x, &WelchSettings::new(fs)).unwrap();
        let var = 1.0 / 12.0;
        let mean_level = psd.density[1..128].iter().sum::<f64>() / 127.0;
        assert!((mean_level / (var / (fs / 2.0)) - 1.0).abs() < 0.03);
        assert!((psd.band_power(0.0, fs) / var - 1.0).abs() < 0.03);
        assert_eq!(psd.frequencies.len(), 129);
        assert_eq!(psd.segments, (20000 - 128) / 128);
    }

    #[test]
    fn settings_errors() {
        let x = vec![0.0; 100];
        let s = WelchSettings::default().with_segment_length(101);
        assert_eq!(
            welch(&x, &s),
            Err(RideError::SegmentLongerThanSignal {
                segment: 101,
                signal: 100
            })
        );
        let s = WelchSettings::default().with_overlap(Overlap::Fraction(1.0));
        assert!(matches!(
            welch(&x, &s),
            Err(RideError::BadSetting {
                name: "overlap",
                ..
            })
        ));
        let s = WelchSettings::default()
            .with_segment_length(10)
            .with_overlap(Overlap::Samples(10));
        assert!(matches!(
            welch(&x, &s),
            Err(RideError::BadSetting {
                name: "overlap",
                ..
            })
        ));
        assert!(matches!(
            welch(&x, &WelchSettings::new(-1.0)),
            Err(RideError::BadSetting {
                name: "sample_rate",
                ..
            })
        ));
        assert_eq!(
            welch(&[], &WelchSettings::default()),
            Err(RideError::EmptySignal)
        );
        let s = WelchSettings::default()
            .with_segment_length(8)
            .with_fft_length(4);
        assert!(matches!(
            welch(&x, &s),
            Err(RideError::BadSetting {
                name: "fft_length",
                ..
            })
        ));
    }

    #[test]
    fn reuse_does_not_replan() {
        let mut w = Welch::new(WelchSettings::new(10.0).with_segment_length(64)).unwrap();
        let x: Vec<f64> = (0..640).map(|n| (n as f64 * 0.3).sin()).collect();
        let mut out = Psd::default();
        w.estimate_into(&x, &mut out).unwrap();
        let ptr = out.density.as_ptr();
        let first = out.density.clone();
        w.estimate_into(&x, &mut out).unwrap();
        assert_eq!(ptr, out.density.as_ptr());
        assert_eq!(first, out.density);
    }
}
