//! Statistics and spectra of sampled profiles (self-contained; no
//! dependency on the ride-analysis module).

use super::LongitudinalProfile;
use realfft::RealFftPlanner;

/// Descriptive statistics of a sampled height signal.
///
/// `range` is $\max h - \min h$, `median` is the median of $h$ itself (not
/// of $h - \bar h$), `std` is the population standard deviation
/// $\sqrt{\tfrac1N\sum (h_i - \bar h)^2}$.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ProfileStats {
    /// Smallest sample, metres.
    pub min: f64,
    /// Largest sample, metres.
    pub max: f64,
    /// Range $\max - \min$, metres.
    pub range: f64,
    /// Median, metres.
    pub median: f64,
    /// Mean, metres.
    pub mean: f64,
    /// Population standard deviation, metres.
    pub std: f64,
}

impl ProfileStats {
    /// Statistics of `samples`; `None` if empty or if any sample is not
    /// finite.
    pub fn from_samples(samples: &[f64]) -> Option<Self> {
        if samples.is_empty() || samples.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let n = samples.len() as f64;
        let mean = samples.iter().sum::<f64>() / n;
        let var = samples.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
        let mut sorted = samples.to_vec();
        sorted.sort_by(f64::total_cmp);
        let m = sorted.len();
        let median = if m % 2 == 1 {
            sorted[m / 2]
        } else {
            0.5 * (sorted[m / 2 - 1] + sorted[m / 2])
        };
        let (min, max) = (sorted[0], sorted[m - 1]);
        Some(Self {
            min,
            max,
            range: max - min,
            median,
            mean,
            std: var.sqrt(),
        })
    }
}

/// `n` samples of `profile` at $s_j = s_0 + j\\,L/n$, $j = 0 \dots n-1$
/// (the end point $s_0 + L$ is excluded, so a whole period is sampled
/// without repeating its first point).
pub fn sample_profile<P: LongitudinalProfile + ?Sized>(
    profile: &P,
    start: f64,
    length: f64,
    n: usize,
) -> Vec<f64> {
    let ds = length / n as f64;
    (0..n).map(|j| profile.h(start + j as f64 * ds)).collect()
}

/// The time series $h(s_0 + v\\,t_j)$, $t_j = j\\,\Delta t$, seen by a wheel
/// that passes $s_0$ at $t = 0$ and keeps the speed `v`.
pub fn time_series<P: LongitudinalProfile + ?Sized>(
    profile: &P,
    s0: f64,
    v: f64,
    dt: f64,
    n: usize,
) -> Vec<f64> {
    (0..n).map(|j| profile.h(s0 + v * j as f64 * dt)).collect()
}

/// A one-sided periodogram of a uniformly sampled signal.
#[derive(Debug, Clone, PartialEq)]
pub struct Periodogram {
    /// Bin frequencies $f_k = k/(N\Delta)$, $k = 0 \dots \lfloor N/2 \rfloor$
    /// (Hz for a time series, cycles/m for a spatial one).
    pub frequency: Vec<f64>,
    /// One-sided power spectral density $G_k = 2|X_k|^2 \Delta / N$
    /// (units² per frequency unit; DC and Nyquist bins not doubled).
    pub psd: Vec<f64>,
    /// Single-sided amplitude spectrum $2|X_k|/N$: a harmonic of amplitude
    /// $A$ falling exactly on a bin shows as $A$.
    pub amplitude: Vec<f64>,
}

impl Periodogram {
    /// Periodogram (rectangular window, mean removed) of `samples` taken at
    /// spacing `delta` (s or m). Returns empty vectors for fewer than two
    /// samples.
    pub fn new(samples: &[f64], delta: f64) -> Self {
        let n = samples.len();
        if n < 2 {
            return Self {
                frequency: Vec::new(),
                psd: Vec::new(),
                amplitude: Vec::new(),
            };
        }
        let mean = samples.iter().sum::<f64>() / n as f64;
        let mut input: Vec<f64> = samples.iter().map(|v| v - mean).collect();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let mut spectrum = fft.make_output_vec();
        // Lengths come from the plan itself, so this cannot fail.
        fft.process(&mut input, &mut spectrum)
            .expect("buffer lengths match the FFT plan");
        let nf = n as f64;
        let mut frequency = Vec::with_capacity(spectrum.len());
        let mut psd = Vec::with_capacity(spectrum.len());
        let mut amplitude = Vec::with_capacity(spectrum.len());
        for (k, x) in spectrum.iter().enumerate() {
            let edge = k == 0 || (n.is_multiple_of(2) && k == n / 2);
            let fold = if edge { 1.0 } else { 2.0 };
            frequency.push(k as f64 / (nf * delta));
            psd.push(fold * x.norm_sqr() * delta / nf);
            amplitude.push(fold * x.norm() / nf);
        }
        Self {
            frequency,
            psd,
            amplitude,
        }
    }

    /// Bin spacing $1/(N\Delta)$.
    pub fn resolution(&self) -> f64 {
        self.frequency.get(1).copied().unwrap_or(0.0)
    }

    /// The bin with the largest amplitude among frequencies in
    /// `[f_lo, f_hi]`: `(frequency, amplitude)`, or `None` if the band holds
    /// no bin.
    pub fn peak_in(&self, f_lo: f64, f_hi: f64) -> Option<(f64, f64)> {
        self.frequency
            .iter()
            .zip(&self.amplitude)
            .filter(|(f, _)| **f >= f_lo && **f <= f_hi)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(f, a)| (*f, *a))
    }
}
