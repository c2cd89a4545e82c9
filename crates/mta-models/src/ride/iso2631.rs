//! ISO 2631-1:1997 frequency weightings for whole-body vibration.
//!
//! Annex A of ISO 2631-1 defines every weighting as a product of analog
//! transfer functions in $s = j\omega$ ($\omega_i = 2\pi f_i$):
//!
//! - band-limiting high-pass $H_h(s) = \dfrac{s^2}{s^2 + \omega_1 s/Q_1 + \omega_1^2}$,
//! - band-limiting low-pass $H_l(s) = \dfrac{\omega_2^2}{s^2 + \omega_2 s/Q_2 + \omega_2^2}$,
//! - acceleration–velocity transition
//!   $H_t(s) = \dfrac{1 + s/\omega_3}{1 + s/(Q_4\omega_4) + s^2/\omega_4^2}$,
//! - upward step
//!   $H_s(s) = \dfrac{s^2 + \omega_5 s/Q_5 + \omega_5^2}{s^2 + \omega_6 s/Q_6 + \omega_6^2}$
//!   (gain $(f_5/f_6)^2$ at low and 1 at high frequencies),
//!
//! $$ W(s) = K\thinspace H_h(s)\thinspace H_l(s)\thinspace H_t(s)\thinspace H_s(s). $$
//!
//! An infinite $f_i$ (`None` here) removes the corresponding factor. The
//! parameters of [`Weighting`] are those of ISO 2631-1:1997 Table A.2 (the
//! same as ISO 8041): for $W_k$ (vertical, seated/standing/recumbent)
//! $f_1 = 0.4$, $f_2 = 100$, $f_3 = f_4 = 12.5$ Hz, $Q_4 = 0.63$,
//! $f_5 = 2.37$ Hz, $Q_5 = 0.91$, $f_6 = 3.35$ Hz, $Q_6 = 0.91$; for $W_d$
//! (horizontal) $f_3 = f_4 = 2$ Hz, $Q_4 = 0.63$ and no upward step; all with
//! $Q_1 = Q_2 = 1/\sqrt2$ and $K = 1$.
//!
//! # Time-domain filtering and its accuracy
//!
//! [`WeightingFilter`] realises $W$ as a cascade of digital biquads obtained
//! by the bilinear transform $s \to \kappa (1 - z^{-1})/(1 + z^{-1})$ of each
//! factor, with $\kappa = \omega_p/\tan(\omega_p/2f_s)$ pre-warped at the
//! factor's characteristic frequency $\omega_p$ ($\omega_1$, $\omega_2$,
//! $\omega_4$ and $\sqrt{\omega_5\omega_6}$), so each corner is exact. The
//! remaining frequency warping compresses the response towards the Nyquist
//! frequency; the relative magnitude error against the analog $W_k$ grows
//! roughly as $(f/f_s)^2$ and was measured (tests) as
//!
//! | $f_s$ | up to 50 Hz | up to 100 Hz |
//! |---|---|---|
//! | 1 kHz | 0.5 % | 3.3 % |
//! | 2 kHz | 0.12 % | 0.8 % |
//! | 5 kHz | 0.02 % | 0.13 % |
//!
//! ($W_d$ is more accurate, its weight being small at high frequencies).
//! Choose $f_s \ge 20\times$ the highest frequency of interest for errors
//! below 0.5 %, or use the frequency-domain route. The filter starts from
//! rest, so the first seconds (the 0.4 Hz high-pass settles with a time
//! constant of about 0.6 s) contain a start-up transient.
//!
//! [`weight_in_frequency_domain`] instead multiplies the DFT of the whole
//! record by the exact analog $W(f_k)$: exact for a periodic record, circular
//! (wrap-around) otherwise.

use std::f64::consts::{FRAC_1_SQRT_2, PI};

use realfft::RealFftPlanner;
/// Complex number type of the frequency responses (re-exported from `num-complex`).
pub use realfft::num_complex::Complex;

use super::error::{Result, RideError, check_positive, check_signal};

/// Parameters of an ISO 2631-1 / ISO 8041 weighting (Annex A form); a
/// frequency of `None` stands for $\infty$ (factor absent). Frequencies in Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightingParameters {
    /// High-pass corner $f_1$.
    pub f1: Option<f64>,
    /// High-pass quality factor $Q_1$.
    pub q1: f64,
    /// Low-pass corner $f_2$.
    pub f2: Option<f64>,
    /// Low-pass quality factor $Q_2$.
    pub q2: f64,
    /// Transition numerator corner $f_3$.
    pub f3: Option<f64>,
    /// Transition denominator corner $f_4$ (`None` removes the transition).
    pub f4: Option<f64>,
    /// Transition quality factor $Q_4$.
    pub q4: f64,
    /// Upward-step numerator corner $f_5$.
    pub f5: Option<f64>,
    /// Upward-step numerator quality factor $Q_5$.
    pub q5: f64,
    /// Upward-step denominator corner $f_6$; the step is present only when
    /// both `f5` and `f6` are given.
    pub f6: Option<f64>,
    /// Upward-step denominator quality factor $Q_6$.
    pub q6: f64,
    /// Overall gain $K$.
    pub gain: f64,
}

/// The weightings of ISO 2631-1:1997 (Table A.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Weighting {
    /// $W_k$: vertical ($z$) acceleration, seated, standing or recumbent.
    Wk,
    /// $W_d$: horizontal ($x$, $y$) acceleration.
    Wd,
    /// $W_c$: seat-back $x$ acceleration.
    Wc,
    /// $W_e$: rotational (roll, pitch, yaw) acceleration.
    We,
    /// $W_j$: vertical head acceleration of a recumbent person.
    Wj,
    /// $W_f$: motion sickness (vertical, 0.1–0.5 Hz).
    Wf,
}

impl Weighting {
    /// The Annex A parameters of this weighting.
    pub fn parameters(self) -> WeightingParameters {
        let band = WeightingParameters {
            f1: Some(0.4),
            q1: FRAC_1_SQRT_2,
            f2: Some(100.0),
            q2: FRAC_1_SQRT_2,
            f3: None,
            f4: None,
            q4: 1.0,
            f5: None,
            q5: 1.0,
            f6: None,
            q6: 1.0,
            gain: 1.0,
        };
        let transition = |f: f64| WeightingParameters {
            f3: Some(f),
            f4: Some(f),
            q4: 0.63,
            ..band
        };
        match self {
            Weighting::Wk => WeightingParameters {
                f5: Some(2.37),
                q5: 0.91,
                f6: Some(3.35),
                q6: 0.91,
                ..transition(12.5)
            },
            Weighting::Wd => transition(2.0),
            Weighting::Wc => transition(8.0),
            Weighting::We => transition(1.0),
            Weighting::Wj => WeightingParameters {
                f5: Some(3.75),
                q5: 0.91,
                f6: Some(5.32),
                q6: 0.91,
                ..band
            },
            Weighting::Wf => WeightingParameters {
                f1: Some(0.08),
                f2: Some(0.63),
                f4: Some(0.25),
                q4: 0.86,
                f5: Some(0.0625),
                q5: 0.80,
                f6: Some(0.1),
                q6: 0.80,
                ..band
            },
        }
    }

    /// Analog weighting $W(j2\pi f)$ at `f` Hz.
    pub fn response(self, f: f64) -> Complex<f64> {
        self.parameters().response(f)
    }

    /// Weighting factor $|W(j2\pi f)|$ at `f` Hz (dimensionless).
    pub fn magnitude(self, f: f64) -> f64 {
        self.response(f).norm()
    }
}

/// A second-order analog section $\dfrac{b_0 s^2 + b_1 s + b_2}{a_0 s^2 + a_1 s + a_2}$
/// with its pre-warping frequency (rad/s).
#[derive(Debug, Clone, Copy)]
struct AnalogSection {
    b: [f64; 3],
    a: [f64; 3],
    warp: f64,
}

impl AnalogSection {
    fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let num = s * s * self.b[0] + s * self.b[1] + self.b[2];
        let den = s * s * self.a[0] + s * self.a[1] + self.a[2];
        num / den
    }
}

impl WeightingParameters {
    fn sections(&self) -> Vec<AnalogSection> {
        let w = |f: f64| 2.0 * PI * f;
        let mut out = Vec::with_capacity(4);
        if let Some(f1) = self.f1 {
            let w1 = w(f1);
            out.push(AnalogSection {
                b: [1.0, 0.0, 0.0],
                a: [1.0, w1 / self.q1, w1 * w1],
                warp: w1,
            });
        }
        if let Some(f2) = self.f2 {
            let w2 = w(f2);
            out.push(AnalogSection {
                b: [0.0, 0.0, w2 * w2],
                a: [1.0, w2 / self.q2, w2 * w2],
                warp: w2,
            });
        }
        if let Some(f4) = self.f4 {
            let w4 = w(f4);
            let b1 = self.f3.map_or(0.0, |f3| 1.0 / w(f3));
            out.push(AnalogSection {
                b: [0.0, b1, 1.0],
                a: [1.0 / (w4 * w4), 1.0 / (self.q4 * w4), 1.0],
                warp: w4,
            });
        }
        if let (Some(f5), Some(f6)) = (self.f5, self.f6) {
            let (w5, w6) = (w(f5), w(f6));
            out.push(AnalogSection {
                b: [1.0, w5 / self.q5, w5 * w5],
                a: [1.0, w6 / self.q6, w6 * w6],
                warp: (w5 * w6).sqrt(),
            });
        }
        out
    }

    /// Analog weighting $W(j2\pi f)$ at `f` Hz.
    pub fn response(&self, f: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * PI * f);
        self.sections()
            .iter()
            .fold(Complex::new(self.gain, 0.0), |acc, sec| acc * sec.eval(s))
    }

    /// Weighting factor $|W(j2\pi f)|$ at `f` Hz.
    pub fn magnitude(&self, f: f64) -> f64 {
        self.response(f).norm()
    }

    fn validate(&self) -> Result<()> {
        let freqs = [
            ("f1", self.f1),
            ("f2", self.f2),
            ("f3", self.f3),
            ("f4", self.f4),
            ("f5", self.f5),
            ("f6", self.f6),
        ];
        for (name, f) in freqs {
            if let Some(f) = f {
                check_positive(name, f)?;
            }
        }
        if self.f5.is_some() != self.f6.is_some() {
            return Err(RideError::BadSetting {
                name: "f6",
                value: self.f6.unwrap_or(f64::INFINITY),
                reason: "f5 and f6 must both be finite or both infinite",
            });
        }
        for (name, q) in [
            ("q1", self.q1),
            ("q2", self.q2),
            ("q4", self.q4),
            ("q5", self.q5),
            ("q6", self.q6),
        ] {
            check_positive(name, q)?;
        }
        if !self.gain.is_finite() {
            return Err(RideError::BadSetting {
                name: "gain",
                value: self.gain,
                reason: "must be finite",
            });
        }
        Ok(())
    }
}

/// A digital biquad in direct form II transposed.
#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
}

impl Biquad {
    fn bilinear(sec: &AnalogSection, fs: f64) -> Self {
        let k = sec.warp / (sec.warp / (2.0 * fs)).tan();
        let k2 = k * k;
        let [b0, b1, b2] = sec.b;
        let [a0, a1, a2] = sec.a;
        let d0 = a0 * k2 + a1 * k + a2;
        Biquad {
            b: [
                (b0 * k2 + b1 * k + b2) / d0,
                2.0 * (b2 - b0 * k2) / d0,
                (b0 * k2 - b1 * k + b2) / d0,
            ],
            a: [2.0 * (a2 - a0 * k2) / d0, (a0 * k2 - a1 * k + a2) / d0],
            z: [0.0; 2],
        }
    }

    #[inline]
    fn step(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z[0];
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
        self.z[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    fn response(&self, zinv: Complex<f64>) -> Complex<f64> {
        let num = zinv * zinv * self.b[2] + zinv * self.b[1] + self.b[0];
        let den = zinv * zinv * self.a[1] + zinv * self.a[0] + 1.0;
        num / den
    }
}

/// Time-domain realisation of a weighting at a given sample rate: a cascade
/// of pre-warped bilinear biquads (see the module documentation for its
/// accuracy). Keeps its state between calls, so a long record may be fed in
/// pieces.
#[derive(Debug, Clone)]
pub struct WeightingFilter {
    sections: Vec<Biquad>,
    gain: f64,
    sample_rate: f64,
}

impl WeightingFilter {
    /// Designs the filter of `params` at `sample_rate` Hz, which must exceed
    /// twice every finite corner frequency $f_1 \dots f_6$: for the ISO 2631-1 weightings,
    /// whose band limit $f_2$ is 100 Hz, more than 200 Hz (so not the 200 Hz of a default
    /// run's output; [`weight_in_frequency_domain`] weighs any sample rate exactly).
    pub fn new(params: &WeightingParameters, sample_rate: f64) -> Result<Self> {
        check_positive("sample_rate", sample_rate)?;
        params.validate()?;
        let sections = params.sections();
        for s in &sections {
            if s.warp >= PI * sample_rate {
                return Err(RideError::BadSetting {
                    name: "sample_rate",
                    value: sample_rate,
                    reason: "must exceed twice every corner frequency of the weighting (the 100 Hz band limit of the ISO 2631-1 weightings needs more than 200 Hz; weight_in_frequency_domain has no such limit)",
                });
            }
        }
        Ok(WeightingFilter {
            sections: sections
                .iter()
                .map(|s| Biquad::bilinear(s, sample_rate))
                .collect(),
            gain: params.gain,
            sample_rate,
        })
    }

    /// Designs the filter of a standard weighting.
    pub fn for_weighting(weighting: Weighting, sample_rate: f64) -> Result<Self> {
        Self::new(&weighting.parameters(), sample_rate)
    }

    /// Sample rate in Hz.
    pub fn sample_rate(&self) -> f64 {
        self.sample_rate
    }

    /// Clears the state (back to rest).
    pub fn reset(&mut self) {
        self.sections.iter_mut().for_each(|s| s.z = [0.0; 2]);
    }

    /// Filters one sample.
    pub fn process(&mut self, x: f64) -> f64 {
        self.sections
            .iter_mut()
            .fold(self.gain * x, |acc, s| s.step(acc))
    }

    /// Filters `x` into `out` (resized to `x.len()`), continuing from the
    /// current state.
    pub fn filter_into(&mut self, x: &[f64], out: &mut Vec<f64>) -> Result<()> {
        check_signal(x)?;
        out.clear();
        out.extend(x.iter().map(|&v| self.process(v)));
        Ok(())
    }

    /// Filters `x` from rest into a new vector (the state is reset first).
    pub fn filter(&mut self, x: &[f64]) -> Result<Vec<f64>> {
        self.reset();
        let mut out = Vec::with_capacity(x.len());
        self.filter_into(x, &mut out)?;
        Ok(out)
    }

    /// Frequency response of the digital filter at `f` Hz, $H(e^{j2\pi f/f_s})$.
    pub fn response(&self, f: f64) -> Complex<f64> {
        let zinv = Complex::from_polar(1.0, -2.0 * PI * f / self.sample_rate);
        self.sections
            .iter()
            .fold(Complex::new(self.gain, 0.0), |acc, s| {
                acc * s.response(zinv)
            })
    }
}

/// Applies `weighting` to `x` (sampled at `sample_rate` Hz) in the time
/// domain, from rest. See [`WeightingFilter`].
pub fn weight(x: &[f64], sample_rate: f64, weighting: Weighting) -> Result<Vec<f64>> {
    WeightingFilter::for_weighting(weighting, sample_rate)?.filter(x)
}

/// Applies the exact analog weighting in the frequency domain: the DFT of the
/// whole record is multiplied by $W(j2\pi f_k)$ (magnitude and phase) and
/// transformed back. The record is treated as one period of a periodic
/// signal, so this is exact for periodic records (an integer number of
/// periods of every component) and circular filtering otherwise; there is no
/// start-up transient. The DC bin is weighted by $W(0)$ (zero for every ISO
/// weighting) and the Nyquist bin of an even record by $\mathrm{Re}\thinspace W(f_s/2)$.
pub fn weight_in_frequency_domain(
    x: &[f64],
    sample_rate: f64,
    params: &WeightingParameters,
) -> Result<Vec<f64>> {
    check_positive("sample_rate", sample_rate)?;
    check_signal(x)?;
    params.validate()?;
    let n = x.len();
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(n);
    let mut input = x.to_vec();
    let mut spec = fwd.make_output_vec();
    let mismatch = |_| RideError::LengthMismatch {
        what: "FFT buffer",
        expected: n,
        found: n,
    };
    fwd.process(&mut input, &mut spec).map_err(mismatch)?;
    let nbins = spec.len();
    for (k, c) in spec.iter_mut().enumerate() {
        let h = params.response(k as f64 * sample_rate / n as f64);
        *c *= h;
    }
    spec[0].im = 0.0;
    if n.is_multiple_of(2) {
        spec[nbins - 1].im = 0.0;
    }
    let mut out = inv.make_output_vec();
    inv.process(&mut spec, &mut out).map_err(mismatch)?;
    let scale = 1.0 / n as f64;
    out.iter_mut().for_each(|v| *v *= scale);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wk_shape() {
        // Flat (~1) between 4 and 8 Hz, about 0.5 around 1 Hz, zero at DC.
        assert!((Weighting::Wk.magnitude(6.3) - 1.054).abs() < 0.002);
        assert!((Weighting::Wk.magnitude(1.0) - 0.482).abs() < 0.002);
        assert_eq!(Weighting::Wk.magnitude(0.0), 0.0);
        assert!(Weighting::Wd.magnitude(1.0) > 1.0);
    }

    #[test]
    fn bad_parameters() {
        let mut p = Weighting::Wk.parameters();
        assert!(WeightingFilter::new(&p, 150.0).is_err()); // below 2 × 100 Hz
        p.q4 = -1.0;
        assert!(matches!(
            WeightingFilter::new(&p, 1000.0),
            Err(RideError::BadSetting { name: "q4", .. })
        ));
    }
}
