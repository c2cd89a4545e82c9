//! Peak interpolation, oscillation measures and error reporting on analytic signals.

use std::f64::consts::PI;

use mta_models::ride::oscillation::{
    amplitude, damping_ratio, dominant_period_psd, free_decay, robust_amplitude,
    sine_equivalent_amplitude, steady_part, zero_crossing_period,
};
use mta_models::ride::{
    Interpolation, Overlap, PeakSettings, RideError, WelchSettings, Window, find_peaks, welch,
};

fn sine(a: f64, f: f64, phase: f64, fs: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (2.0 * PI * f * i as f64 / fs + phase).sin())
        .collect()
}

#[test]
fn peak_interpolation_between_bins() {
    // One Hann segment of 1024 samples at 1 kHz: bins 0.977 Hz apart. Put the
    // sine at 0.1 … 0.5 bin off a bin centre.
    let (fs, n) = (1000.0, 1024);
    let df = fs / n as f64;
    let settings = WelchSettings::new(fs)
        .with_segment_length(n)
        .with_overlap(Overlap::Samples(0));
    let mut worst = [0.0_f64; 3];
    for offset in [0.1, 0.2, 0.3, 0.4, 0.5] {
        let f0 = (100.0 + offset) * df;
        let x = sine(1.0, f0, 0.4, fs, n);
        let psd = welch(&x, &settings).unwrap();
        for (j, how) in [
            Interpolation::None,
            Interpolation::Parabolic,
            Interpolation::LogParabolic,
        ]
        .into_iter()
        .enumerate()
        {
            let s = PeakSettings {
                interpolation: how,
                min_prominence: Some(1e-6),
                ..PeakSettings::above(50.0)
            };
            let p = find_peaks(&psd.frequencies, &psd.density, &s).unwrap();
            let top = p
                .iter()
                .max_by(|a, b| a.height.total_cmp(&b.height))
                .unwrap();
            worst[j] = worst[j].max((top.frequency - f0).abs() / df);
        }
    }
    println!(
        "worst frequency error in bins: none {:.3}, parabolic {:.3}, log-parabolic {:.3}",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] <= 0.5 + 1e-12);
    assert!(worst[1] < 0.12);
    assert!(worst[2] < 0.02);
}

#[test]
fn peak_height_of_a_sine() {
    // A sine exactly on a bin: density peak = (A²/2) / (ENBW·Δf), with the
    // Hann equivalent noise bandwidth ENBW = 1.5 bins.
    let (fs, n, a) = (512.0, 4096, 0.7);
    let x = sine(a, 64.0, 0.0, fs, n);
    let psd = welch(&x, &WelchSettings::new(fs).with_segment_length(512)).unwrap();
    let df = psd.resolution();
    let p = psd.highest_peaks(1, 10.0).unwrap();
    let expected = a * a / 2.0 / (1.5 * df);
    assert!((p[0].frequency - 64.0).abs() < 1e-9);
    assert!((p[0].height / expected - 1.0).abs() < 1e-9);
    // Rectangular window: ENBW = 1 bin.
    let s = WelchSettings::new(fs)
        .with_segment_length(512)
        .with_window(Window::Rectangular);
    let psd = welch(&x, &s).unwrap();
    let p = psd.highest_peaks(1, 10.0).unwrap();
    assert!((p[0].height / (a * a / 2.0 / df) - 1.0).abs() < 1e-9);
}

#[test]
fn four_highest_peaks_above_10_hz_in_frequency_order() {
    // The paper's Fig. 11 peak frequencies and heights (scaled amplitudes).
    let fs = 500.0;
    let n = 20_000;
    let freqs = [15.9, 23.44, 35.3, 42.87];
    let amps = [1.48, 0.62, 0.38, 0.49];
    let mut x = vec![0.0; n];
    for (f, a) in freqs.iter().zip(amps) {
        for (v, s) in x.iter_mut().zip(sine(a, *f, 0.2 * f, fs, n)) {
            *v += s;
        }
    }
    // Strong low-frequency content below the band (body modes) is ignored.
    for (v, s) in x.iter_mut().zip(sine(3.0, 1.6, 0.0, fs, n)) {
        *v += s;
    }
    let psd = welch(&x, &WelchSettings::new(fs).with_segment_length(2048)).unwrap();
    let peaks = psd.highest_peaks(4, 10.0).unwrap();
    assert_eq!(peaks.len(), 4);
    for (p, f) in peaks.iter().zip(freqs) {
        assert!(
            (p.frequency - f).abs() < 0.03 * psd.resolution() + 1e-3,
            "{p:?} vs {f}"
        );
    }
    // Heights rank as the amplitudes.
    assert!(peaks[0].height > peaks[1].height && peaks[3].height > peaks[2].height);
}

#[test]
fn period_and_amplitude_of_a_sine() {
    // Roll of the paper's Fig. 9a: amplitude 0.07 rad, period 0.63 s.
    let (fs, a, period) = (100.0, 0.07, 0.63);
    let x: Vec<f64> = sine(a, 1.0 / period, 0.5, fs, 1000)
        .iter()
        .map(|v| v + 0.01)
        .collect();
    let t_zc = zero_crossing_period(&x, fs).unwrap();
    let t_psd = dominant_period_psd(&x, fs, 0.2).unwrap();
    println!(
        "period: zero crossings {:.3e} rel, PSD {:.3e} rel",
        t_zc / period - 1.0,
        t_psd / period - 1.0
    );
    assert!((t_zc / period - 1.0).abs() < 1e-3);
    assert!((t_psd / period - 1.0).abs() < 5e-3);
    // Half peak-to-peak: sampled extremes are within A(1 - cos(π f/fs)).
    let amp = amplitude(&x).unwrap();
    assert!(amp <= a && amp > a * (PI / (period * fs)).cos());
    let robust = robust_amplitude(&x, 0.01).unwrap();
    assert!(
        (robust / (a * (0.01 * PI).cos()) - 1.0).abs() < 2e-3,
        "{robust}"
    );
    assert!((sine_equivalent_amplitude(&x).unwrap() / a - 1.0).abs() < 5e-3);
    // A spike ruins the plain amplitude but not the robust one.
    let mut spiky = x.clone();
    spiky[500] += 1.0;
    assert!(amplitude(&spiky).unwrap() > 0.4);
    assert!((robust_amplitude(&spiky, 0.01).unwrap() / robust - 1.0).abs() < 1e-3);
    // Steady part after a decaying transient.
    let with_transient: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(i, v)| v + 0.5 * (-(i as f64) / 20.0).exp())
        .collect();
    let steady = steady_part(&with_transient, 0.3).unwrap();
    assert_eq!(steady.len(), 700);
    assert!((amplitude(steady).unwrap() / a - 1.0).abs() < 2e-3);
}

#[test]
fn free_decay_of_a_damped_oscillator() {
    // Pitch of the paper's Fig. 9a is damped: x_eq + B e^{-ζ ω_n t} cos(ω_d t).
    let fs = 200.0;
    for (zeta, fnat, x_eq) in [(0.05, 1.5, 0.0), (0.12, 1.52, 0.3), (0.02, 4.0, -1.0)] {
        let wn = 2.0 * PI * fnat;
        let wd = wn * (1.0_f64 - zeta * zeta).sqrt();
        let x: Vec<f64> = (0..1600)
            .map(|i| {
                let t = i as f64 / fs;
                x_eq + 0.03 * (-zeta * wn * t).exp() * (wd * t).cos()
            })
            .collect();
        let d = free_decay(&x, fs, None).unwrap();
        let delta = 2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt();
        println!(
            "ζ = {zeta}: δ rel err {:.2e}, ζ rel err {:.2e}, T_d rel err {:.2e}, {} extrema",
            d.log_decrement / delta - 1.0,
            d.damping_ratio / zeta - 1.0,
            d.damped_period * wd / (2.0 * PI) - 1.0,
            d.extrema.len()
        );
        assert!((d.log_decrement / delta - 1.0).abs() < 2e-3);
        assert!((d.damping_ratio / zeta - 1.0).abs() < 2e-3);
        assert!((d.damped_period * wd / (2.0 * PI) - 1.0).abs() < 1e-3);
        assert!((d.natural_frequency() / fnat - 1.0).abs() < 1e-3);
        // Known equilibrium gives the same answer.
        let d2 = free_decay(&x, fs, Some(x_eq)).unwrap();
        assert!((d2.damping_ratio / zeta - 1.0).abs() < 2e-3);
    }
    assert!((damping_ratio(2.0 * PI * 0.1 / (1.0_f64 - 0.01).sqrt()) - 0.1).abs() < 1e-15);
}

#[test]
fn errors_are_typed() {
    let fs = 100.0;
    assert_eq!(amplitude(&[]), Err(RideError::EmptySignal));
    assert!(matches!(
        zero_crossing_period(&[0.0, 1.0, f64::NAN, 0.0], fs),
        Err(RideError::NonFinite { index: 2, .. })
    ));
    assert!(matches!(
        zero_crossing_period(&[1.0; 10], fs),
        Err(RideError::NotEnoughOscillations { .. })
    ));
    assert!(matches!(
        free_decay(&sine(1.0, 1.0, 0.0, fs, 120), fs, None),
        Err(RideError::NotEnoughOscillations { needed: 3, .. })
    ));
    assert!(matches!(
        dominant_period_psd(&[1.0, 2.0], fs, 0.0),
        Err(RideError::TooShort {
            needed: 8,
            found: 2
        })
    ));
    assert!(matches!(
        robust_amplitude(&[1.0, 2.0], 0.5),
        Err(RideError::BadSetting { name: "tail", .. })
    ));
    let e = welch(&[1.0; 10], &WelchSettings::new(fs).with_segment_length(20)).unwrap_err();
    assert_eq!(
        e,
        RideError::SegmentLongerThanSignal {
            segment: 20,
            signal: 10
        }
    );
    assert_eq!(
        e.to_string(),
        "segment length 20 is longer than the signal (10 samples)"
    );
    let e = welch(&[1.0, f64::INFINITY], &WelchSettings::new(fs)).unwrap_err();
    assert_eq!(
        e,
        RideError::NonFinite {
            index: 1,
            value: f64::INFINITY
        }
    );
}
