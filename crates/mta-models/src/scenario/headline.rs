//! Headline figures of a run, computed from its time series with the
//! [ride module](crate::ride): speed, yaw, roll and pitch oscillation, vertical vibration (RMS, ISO 2631 $W_k$
//! RMS, VDV, PSD peaks above 10 Hz), dynamic radii, tyre forces, wheel spin, lift-off.
//!
//! Everything is measured on the *window* after the settling time; the ISO 2631-1 $W_k$
//! weighting is applied in the frequency domain to the window
//! ([`weight_in_frequency_domain`](crate::ride::weight_in_frequency_domain), exact at any
//! sample rate). A figure that cannot be computed (too short a record, no oscillation) is
//! `None` (`null` in JSON).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::ride::{self, Weighting, WelchSettings};

/// Frequency above which the PSD peaks are reported, Hz (the paper's Fig. 11 and 13).
pub const PEAK_MIN_FREQUENCY: f64 = 10.0;
/// Number of PSD peaks reported.
pub const PEAK_COUNT: usize = 4;
/// Longest Welch segment, s (resolution 1/8 Hz).
pub const PSD_SEGMENT: f64 = 8.0;

/// Sampled time histories in columns (the first column is `t`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TimeSeries {
    names: Vec<String>,
    data: Vec<Vec<f64>>,
    sample_rate: f64,
}

impl TimeSeries {
    /// Empty series with these column names (the first must be `t`), sampled at
    /// `sample_rate` Hz.
    pub fn new(names: Vec<String>, sample_rate: f64) -> Self {
        let data = vec![Vec::new(); names.len()];
        Self {
            names,
            data,
            sample_rate,
        }
    }
    /// Appends one row: `t`, then the other columns' values (missing values become NaN).
    pub fn push(&mut self, t: f64, values: &[f64]) {
        self.data[0].push(t);
        for (i, col) in self.data.iter_mut().enumerate().skip(1) {
            col.push(values.get(i - 1).copied().unwrap_or(f64::NAN));
        }
    }
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data[0].len()
    }
    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.data[i].as_slice())
    }
    /// The sample rate, Hz.
    pub fn sample_rate(&self) -> f64 {
        self.sample_rate
    }
}

/// Amplitude (half the peak-to-peak range) and dominant period of an angle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Oscillation {
    /// Half the peak-to-peak range over the window, rad.
    pub amplitude: Option<f64>,
    /// Period of the highest spectral peak (above two cycles per window), s.
    pub period: Option<f64>,
}

/// A peak of a power spectral density.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PsdPeak {
    /// Frequency, Hz.
    pub frequency: f64,
    /// Density, (m/s²)²/Hz.
    pub density: f64,
}

/// Vertical vibration of a centre of mass.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Vibration {
    /// RMS of the vertical acceleration over the window, m/s².
    pub rms: Option<f64>,
    /// ISO 2631-1 $W_k$-weighted RMS over the window (weighting in the frequency domain),
    /// m/s².
    pub wk_rms: Option<f64>,
    /// Vibration dose value of the $W_k$-weighted acceleration over the window, m/s^1.75.
    pub vdv: Option<f64>,
    /// The highest Welch-PSD peaks above 10 Hz, in frequency order.
    pub psd_peaks: Vec<PsdPeak>,
}

/// Figures of one frame (the tractor, the sower).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct BodyFigures {
    /// Roll angle.
    pub roll: Oscillation,
    /// Pitch angle.
    pub pitch: Oscillation,
    /// Vertical acceleration of the centre of mass (`*.az`).
    pub az: Vibration,
}

/// Figures of one wheel over the window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct WheelFigures {
    /// Smallest dynamic radius, m.
    pub rd_min: Option<f64>,
    /// Largest dynamic radius, m.
    pub rd_max: Option<f64>,
    /// Largest normal force, N.
    pub fz_max: Option<f64>,
    /// Largest resultant tyre force $\sqrt{F_z^2 + F_x^2 + F_y^2}$, N.
    pub force_max: Option<f64>,
    /// Mean spin rate, rad/s.
    pub omega_mean: Option<f64>,
    /// Mean slip.
    pub slip_mean: Option<f64>,
    /// Time with $F_z = 0$ (lifted off), s.
    pub liftoff_time: f64,
}

/// The analysed part of the record.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Window {
    /// First time, s.
    pub start: f64,
    /// Last time, s.
    pub end: f64,
    /// Number of samples.
    pub samples: usize,
    /// Sample rate, Hz.
    pub sample_rate: f64,
}

/// The headline figures of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Headline {
    /// The analysed window.
    pub window: Window,
    /// Mean speed of the tractor's centre of mass along its path (horizontal, negative when
    /// it moves against the front half-frame's heading), m/s.
    pub mean_forward_speed: Option<f64>,
    /// Largest |yaw| of the tractor (front half-frame), rad.
    pub max_abs_yaw: Option<f64>,
    /// The tractor (combined centre of mass; angles of the front half-frame).
    pub tractor: BodyFigures,
    /// The sower, if hitched.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sower: Option<BodyFigures>,
    /// Smallest dynamic radius of the tractor's wheels, m.
    pub rd_min: Option<f64>,
    /// Largest dynamic radius of the tractor's wheels, m.
    pub rd_max: Option<f64>,
    /// Largest resultant tyre force of all wheels, N.
    pub tyre_force_max: Option<f64>,
    /// Mean spin rate of the tractor's four wheels, rad/s.
    pub wheel_spin_mean: Option<f64>,
    /// Total time during which any tyre has $F_z = 0$, s.
    pub liftoff_time: f64,
    /// Per wheel (`fl fr rl rr sl sr`).
    pub wheels: BTreeMap<String, WheelFigures>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn min_max(x: &[f64]) -> (Option<f64>, Option<f64>) {
    if x.is_empty() {
        return (None, None);
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    (finite(lo), finite(hi))
}

fn oscillation(x: &[f64], fs: f64) -> Oscillation {
    // One sample shows no oscillation: no amplitude (not 0).
    if x.len() < 2 {
        return Oscillation::default();
    }
    let span = x.len() as f64 / fs;
    Oscillation {
        amplitude: ride::amplitude(x).ok().and_then(finite),
        period: ride::dominant_period_psd(x, fs, (2.0 / span).max(0.1))
            .ok()
            .and_then(finite),
    }
}

fn vibration(full: &[f64], skip: usize, fs: f64) -> Vibration {
    let w = &full[skip.min(full.len())..];
    // Frequency-domain weighting of the window: exact analog W_k at any sample rate (the
    // bilinear filter needs f_s > 200 Hz for W_k's 100 Hz corner).
    // A weighted signal needs a spectrum: not from one sample (whose weighted value, at 0 Hz,
    // would read 0).
    let aw = (w.len() >= 2)
        .then(|| ride::weight_in_frequency_domain(w, fs, &Weighting::Wk.parameters()).ok())
        .flatten();
    Vibration {
        rms: ride::stats::rms(w).ok().and_then(finite),
        wk_rms: aw
            .as_deref()
            .and_then(|aw| ride::stats::rms(aw).ok())
            .and_then(finite),
        vdv: aw
            .as_deref()
            .and_then(|aw| ride::vdv(aw, fs).ok())
            .and_then(finite),
        psd_peaks: psd_peaks(w, fs),
    }
}

fn psd_peaks(x: &[f64], fs: f64) -> Vec<PsdPeak> {
    let n = x.len();
    if n < 16 {
        return Vec::new();
    }
    let max_seg = ((PSD_SEGMENT * fs) as usize).max(16);
    let mut seg = 1usize << (usize::BITS - 1 - n.leading_zeros());
    seg = seg.min(max_seg.next_power_of_two());
    let settings = WelchSettings::new(fs).with_segment_length(seg);
    ride::welch(x, &settings)
        .and_then(|p| p.highest_peaks(PEAK_COUNT, PEAK_MIN_FREQUENCY))
        .map(|peaks| {
            peaks
                .into_iter()
                .map(|p| PsdPeak {
                    frequency: p.frequency,
                    density: p.height,
                })
                .collect()
        })
        .unwrap_or_default()
}

fn body(ts: &TimeSeries, name: &str, skip: usize) -> Option<BodyFigures> {
    let fs = ts.sample_rate;
    let col = |q: &str| ts.column(&format!("{name}.{q}"));
    let roll = col("roll")?;
    let pitch = col("pitch")?;
    let az = col("az")?;
    Some(BodyFigures {
        roll: oscillation(&roll[skip..], fs),
        pitch: oscillation(&pitch[skip..], fs),
        az: vibration(az, skip, fs),
    })
}

fn mean(x: &[f64]) -> Option<f64> {
    ride::stats::mean(x).ok().and_then(finite)
}

/// The headline figures of `ts` (columns of [`crate::output::columns`]) after `settle`
/// seconds.
pub fn headline(ts: &TimeSeries, settle: f64) -> Headline {
    let fs = ts.sample_rate;
    let Some(t) = ts.column("t") else {
        return Headline::default();
    };
    if t.is_empty() {
        return Headline::default();
    }
    let t0 = t[0];
    let mut skip = t.partition_point(|&x| x < t0 + settle - 1e-9);
    if skip >= t.len() {
        skip = t.len() - 1;
    }
    let window = Window {
        start: t[skip],
        end: t[t.len() - 1],
        samples: t.len() - skip,
        sample_rate: fs,
    };
    let mut h = Headline {
        window,
        ..Default::default()
    };
    if let (Some(vx), Some(vy), Some(yaw)) = (
        ts.column("tractor.vx"),
        ts.column("tractor.vy"),
        ts.column("tractor.yaw"),
    ) {
        // The speed along the path: in a turn the centre of mass does not move along the
        // front half-frame's heading (at ψ = 0.5 the projection read 5 % low), so the
        // horizontal speed, signed by that heading (negative when backing).
        let along: Vec<f64> = (skip..t.len())
            .map(|i| {
                let speed = vx[i].hypot(vy[i]);
                let ahead = vx[i] * yaw[i].cos() + vy[i] * yaw[i].sin();
                if ahead < 0.0 { -speed } else { speed }
            })
            .collect();
        h.mean_forward_speed = mean(&along);
        h.max_abs_yaw = min_max(&yaw[skip..].iter().map(|y| y.abs()).collect::<Vec<_>>()).1;
    }
    h.tractor = body(ts, "tractor", skip).unwrap_or_default();
    h.sower = body(ts, "sower", skip);

    let dt = 1.0 / fs;
    let mut lifted = vec![false; t.len() - skip];
    let mut spins = Vec::new();
    let (mut rd_lo, mut rd_hi, mut f_hi) = (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for w in ["fl", "fr", "rl", "rr", "sl", "sr"] {
        let col = |q: &str| ts.column(&format!("wheel.{w}.{q}")).map(|c| &c[skip..]);
        let (Some(omega), Some(rd), Some(fz), Some(fx), Some(fy), Some(slip)) = (
            col("omega"),
            col("rd"),
            col("fz"),
            col("fx"),
            col("fy"),
            col("slip"),
        ) else {
            continue;
        };
        let force: Vec<f64> = (0..fz.len())
            .map(|i| (fz[i] * fz[i] + fx[i] * fx[i] + fy[i] * fy[i]).sqrt())
            .collect();
        let mut off = 0usize;
        for (i, &f) in fz.iter().enumerate() {
            if f <= 0.0 {
                off += 1;
                lifted[i] = true;
            }
        }
        let (rmin, rmax) = min_max(rd);
        let fig = WheelFigures {
            rd_min: rmin,
            rd_max: rmax,
            fz_max: min_max(fz).1,
            force_max: min_max(&force).1,
            omega_mean: mean(omega),
            slip_mean: mean(slip),
            liftoff_time: off as f64 * dt,
        };
        if w.starts_with(['f', 'r']) {
            rd_lo = rd_lo.min(rmin.unwrap_or(f64::NAN));
            rd_hi = rd_hi.max(rmax.unwrap_or(f64::NAN));
            spins.extend_from_slice(omega);
        }
        f_hi = f_hi.max(fig.force_max.unwrap_or(f64::NAN));
        h.wheels.insert(w.to_string(), fig);
    }
    h.rd_min = finite(rd_lo);
    h.rd_max = finite(rd_hi);
    h.tyre_force_max = finite(f_hi);
    h.wheel_spin_mean = mean(&spins);
    h.liftoff_time = lifted.iter().filter(|&&l| l).count() as f64 * dt;
    h
}
