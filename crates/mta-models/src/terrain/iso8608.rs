//! Random two-track profiles of the ISO 8608:2016 road classes.
//!
//! ISO 8608 classifies a profile by its displacement power spectral density
//! (one-sided, in m³ = m² per cycle/m) fitted as
//!
//! $$G_d(n) = G_d(n_0) \left(\frac{n}{n_0}\right)^{-w},\qquad
//!   n_0 = 0.1\ \text{cycles/m},\ w = 2,$$
//!
//! with the geometric-mean value $G_d(n_0)$ of each class listed in
//! [`Iso8608Class::gd_n0`]. A track of length $L$ is generated as a sum of
//! harmonics on the grid $n_k = k/L$ over the band
//! $[n_\text{min}, n_\text{max}]$ with deterministic amplitudes and
//! uniformly random phases,
//!
//! $$h(s) = \sum_k \sqrt{2\\,G_d(n_k)\\,\Delta n}\\;
//!   \cos\left(2\pi n_k s + \varphi_k\right),\qquad \Delta n = 1/L,$$
//!
//! evaluated at once on a uniform grid by an inverse real FFT and then
//! interpolated ([`PeriodicSampledProfile`]). Because every $n_k$ is a
//! multiple of $1/L$, the track repeats exactly with period $L$, so it
//! continues seamlessly beyond $[0, L)$ and a periodogram of one period
//! returns $G_d(n_k)$ in every bin of the band.
//!
//! Phases come from [`ChaCha8Rng`] seeded with the user's seed: the same
//! specification gives bit-identical tracks on every platform.
//!
//! # Left–right coherence
//!
//! With correlation $\rho \in [0, 1]$ the right track is
//! $h_r = \rho\\,h_l + \sqrt{1-\rho^2}\\,h_2$, bin by bin, where $h_2$ is a
//! second independent track with the same spectrum. Its expected PSD is
//! $G_d$ again and the magnitude-squared coherence between the tracks is
//! $\rho^2$ at every frequency (in expectation). $\rho = 0$ gives
//! independent tracks, $\rho = 1$ identical ones.

use super::error::positive;
use super::{PeriodicSampledProfile, TerrainError, TwoTrack};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use std::f64::consts::TAU;
use std::str::FromStr;

/// Reference spatial frequency $n_0 = 0.1$ cycles/m of ISO 8608.
pub const N0: f64 = 0.1;

/// Waviness $w = 2$ of the ISO 8608 fit.
pub const WAVINESS: f64 = 2.0;

/// Largest number of grid samples a generated track may have.
pub const MAX_SAMPLES: usize = 1 << 24;

/// ISO 8608 profile classes, from very good (A) to very poor (H).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[allow(missing_docs)]
pub enum Iso8608Class {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl Iso8608Class {
    /// All classes in order.
    pub const ALL: [Self; 8] = [
        Self::A,
        Self::B,
        Self::C,
        Self::D,
        Self::E,
        Self::F,
        Self::G,
        Self::H,
    ];

    /// Geometric-mean displacement PSD $G_d(n_0)$ of the class, m³:
    /// $16 \cdot 4^{i} \times 10^{-6}$ for class index $i = 0$ (A) ... 7 (H).
    pub fn gd_n0(self) -> f64 {
        let i = self as i32;
        16e-6 * 4f64.powi(i)
    }

    /// $G_d(n) = G_d(n_0)\\,(n/n_0)^{-2}$, m³.
    pub fn gd(self, n: f64) -> f64 {
        self.gd_n0() * (n / N0).powf(-WAVINESS)
    }

    /// The class letter.
    pub fn letter(self) -> char {
        (b'A' + self as u8) as char
    }

    /// Parses a class letter (case-insensitive, surrounding spaces
    /// ignored); `field` names the configuration field in the error.
    ///
    /// # Errors
    /// [`TerrainError::UnknownClass`].
    pub fn parse_field(text: &str, field: &'static str) -> Result<Self, TerrainError> {
        let t = text.trim();
        let mut chars = t.chars();
        match (chars.next(), chars.next()) {
            (Some(c), None) if c.is_ascii_alphabetic() => {
                let u = c.to_ascii_uppercase();
                Self::ALL
                    .into_iter()
                    .find(|k| k.letter() == u)
                    .ok_or_else(|| TerrainError::UnknownClass {
                        field,
                        value: text.to_owned(),
                    })
            }
            _ => Err(TerrainError::UnknownClass {
                field,
                value: text.to_owned(),
            }),
        }
    }
}

impl FromStr for Iso8608Class {
    type Err = TerrainError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse_field(s, "class")
    }
}

impl std::fmt::Display for Iso8608Class {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.letter())
    }
}

/// Specification of a random ISO 8608 two-track profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iso8608Spec {
    /// Road class.
    pub class: Iso8608Class,
    /// Length $L$ of one period, metres (sets $\Delta n = 1/L$).
    pub length: f64,
    /// Lower band edge $n_\text{min}$, cycles/m.
    pub n_min: f64,
    /// Upper band edge $n_\text{max}$, cycles/m.
    pub n_max: f64,
    /// Seed of the phase generator.
    pub seed: u64,
    /// Left–right correlation $\rho \in [0, 1]$ (0: independent tracks).
    pub correlation: f64,
    /// Grid spacing of the interpolated track, metres; `None` picks
    /// $\Delta s \le 1/(16\\,n_\text{max})$ (16 samples per shortest
    /// wavelength).
    pub spacing: Option<f64>,
}

impl Iso8608Spec {
    /// Default band lower edge, cycles/m (wavelength about 90 m).
    pub const DEFAULT_N_MIN: f64 = 0.011;
    /// Default band upper edge, cycles/m (wavelength about 0.35 m).
    pub const DEFAULT_N_MAX: f64 = 2.83;
    /// Default period length, metres.
    pub const DEFAULT_LENGTH: f64 = 250.0;

    /// A specification with the default band, length and spacing and
    /// independent tracks.
    pub fn new(class: Iso8608Class, seed: u64) -> Self {
        Self {
            class,
            length: Self::DEFAULT_LENGTH,
            n_min: Self::DEFAULT_N_MIN,
            n_max: Self::DEFAULT_N_MAX,
            seed,
            correlation: 0.0,
            spacing: None,
        }
    }

    /// Checks the numbers and returns `(k_min, k_max, grid size N)`.
    fn plan(&self) -> Result<(usize, usize, usize), TerrainError> {
        let length = positive("length", self.length)?;
        let n_min = positive("n_min", self.n_min)?;
        let n_max = positive("n_max", self.n_max)?;
        if n_max <= n_min {
            return Err(TerrainError::InvalidParameter {
                field: "n_max",
                value: n_max,
                reason: "must exceed n_min",
            });
        }
        if !(self.correlation.is_finite() && (0.0..=1.0).contains(&self.correlation)) {
            return Err(TerrainError::InvalidParameter {
                field: "correlation",
                value: self.correlation,
                reason: "must lie in [0, 1]",
            });
        }
        let k_min = (n_min * length).ceil().max(1.0);
        let k_max = (n_max * length).floor();
        if k_max < k_min {
            return Err(TerrainError::InvalidParameter {
                field: "length",
                value: length,
                reason: "too short: no multiple of 1/length lies in [n_min, n_max]",
            });
        }
        let ds = match self.spacing {
            Some(ds) => positive("spacing", ds)?,
            None => 1.0 / (16.0 * n_max),
        };
        // Even grid size with the Nyquist bin above k_max. A given spacing that divides the
        // length up to rounding keeps its count (so that the spacing a run reports,
        // `length / n`, gives the same grid again).
        let cells = length / ds;
        let cells = match self.spacing {
            Some(_) => (cells - cells * 1e-12).ceil(),
            None => cells.ceil(),
        };
        let n = cells.max(2.0 * k_max + 2.0);
        if n > MAX_SAMPLES as f64 {
            // Named by what sets the grid's size: a given spacing, else the length.
            let (field, value) = match self.spacing {
                Some(ds) if length / ds > 2.0 * k_max + 2.0 => ("spacing", ds),
                _ => ("length", length),
            };
            return Err(TerrainError::InvalidParameter {
                field,
                value,
                reason: "grid too large for this length, n_max and spacing",
            });
        }
        let mut n = n as usize;
        n += n % 2;
        Ok((k_min as usize, k_max as usize, n))
    }

    /// The spacing of the grid the tracks are generated on, `length / n`, m: the given
    /// [`spacing`](Self::spacing) rounded to divide the length, or refined to keep the Nyquist
    /// frequency above `n_max`; the automatic one when none is given. A spec with this value
    /// as its spacing generates the same tracks.
    ///
    /// # Errors
    /// As [`generate`](Self::generate).
    pub fn grid_spacing(&self) -> Result<f64, TerrainError> {
        let (_, _, n) = self.plan()?;
        Ok(self.length / n as f64)
    }

    /// Number of harmonics per track.
    ///
    /// # Errors
    /// As [`generate`](Self::generate).
    pub fn harmonic_count(&self) -> Result<usize, TerrainError> {
        let (a, b, _) = self.plan()?;
        Ok(b - a + 1)
    }

    /// Generates the left and right tracks.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] naming the field (`length`,
    /// `n_min`, `n_max`, `correlation`, `spacing`) for bad values or a band
    /// that contains no harmonic.
    pub fn generate(
        &self,
    ) -> Result<(PeriodicSampledProfile, PeriodicSampledProfile), TerrainError> {
        let (k_min, k_max, n) = self.plan()?;
        let dn = 1.0 / self.length;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let count = k_max - k_min + 1;
        let amp: Vec<f64> = (k_min..=k_max)
            .map(|k| (2.0 * self.class.gd(k as f64 * dn) * dn).sqrt())
            .collect();
        // Draw all left phases, then all phases of the independent part.
        let phase_l: Vec<f64> = (0..count).map(|_| rng.random::<f64>() * TAU).collect();
        let phase_2: Vec<f64> = (0..count).map(|_| rng.random::<f64>() * TAU).collect();
        let rho = self.correlation;
        let sigma = (1.0 - rho * rho).max(0.0).sqrt();
        let mut spec_l = vec![Complex::new(0.0, 0.0); n / 2 + 1];
        let mut spec_r = spec_l.clone();
        for j in 0..count {
            // x_m = sum_k A_k cos(2 pi k m / N + phi_k) needs X_k = A_k/2 e^{i phi_k}
            // for realfft's unnormalised inverse.
            let zl = Complex::from_polar(0.5 * amp[j], phase_l[j]);
            let z2 = Complex::from_polar(0.5 * amp[j], phase_2[j]);
            spec_l[k_min + j] = zl;
            spec_r[k_min + j] = zl * rho + z2 * sigma;
        }
        let ifft = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
        let run = |spec: &mut Vec<Complex<f64>>| -> Vec<f64> {
            let mut out = ifft.make_output_vec();
            // DC and Nyquist bins are zero, lengths come from the plan.
            ifft.process(spec, &mut out)
                .expect("spectrum built for this FFT plan");
            out
        };
        let hl = run(&mut spec_l);
        let hr = run(&mut spec_r);
        let ds = self.length / n as f64;
        Ok((
            PeriodicSampledProfile::new(ds, hl)?,
            PeriodicSampledProfile::new(ds, hr)?,
        ))
    }

    /// Generates a two-track height field with the given track width.
    ///
    /// # Errors
    /// As [`generate`](Self::generate) and [`TwoTrack::new`].
    pub fn two_track(&self, track: f64) -> Result<TwoTrack<PeriodicSampledProfile>, TerrainError> {
        let (l, r) = self.generate()?;
        TwoTrack::new(l, r, track)
    }
}
