//! ISO 2631-1 frequency weightings against the standard's published table,
//! and the exposure measures on pure sines.
//!
//! Reference values: ISO 2631-1:1997, *Mechanical vibration and shock —
//! Evaluation of human exposure to whole-body vibration — Part 1: General
//! requirements*, Table 3 ("Principal frequency weightings in one-third
//! octaves"), columns $W_k$ and $W_d$, weighting factors × 1000 at the
//! nominal one-third-octave band centre frequencies 0.1 … 400 Hz (band
//! numbers −10 … 26). The table is printed to three significant figures.

use std::f64::consts::{PI, SQRT_2};

use mta_models::ride::exposure::{mtvv, running_rms, vdv, weighted_rms, weighted_rms_from_psd};
use mta_models::ride::iso2631::{Weighting, WeightingFilter, weight, weight_in_frequency_domain};
use mta_models::ride::{WelchSettings, welch};

/// Nominal band centre frequencies, Hz.
const BANDS: [f64; 37] = [
    0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0,
    5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0,
    200.0, 250.0, 315.0, 400.0,
];

/// ISO 2631-1:1997 Table 3, $W_k$ × 1000, with the number of decimals printed.
const WK: [(f64, u32); 37] = [
    (31.2, 1),
    (48.6, 1),
    (79.0, 1),
    (121.0, 0),
    (182.0, 0),
    (263.0, 0),
    (352.0, 0),
    (418.0, 0),
    (459.0, 0),
    (477.0, 0),
    (482.0, 0),
    (484.0, 0),
    (494.0, 0),
    (531.0, 0),
    (631.0, 0),
    (804.0, 0),
    (967.0, 0),
    (1039.0, 0),
    (1054.0, 0),
    (1036.0, 0),
    (988.0, 0),
    (902.0, 0),
    (768.0, 0),
    (636.0, 0),
    (513.0, 0),
    (405.0, 0),
    (314.0, 0),
    (246.0, 0),
    (186.0, 0),
    (132.0, 0),
    (88.7, 1),
    (54.0, 1),
    (28.5, 1),
    (15.2, 1),
    (7.90, 2),
    (3.98, 2),
    (1.95, 2),
];

/// ISO 2631-1:1997 Table 3, $W_d$ × 1000, with the number of decimals printed.
const WD: [(f64, u32); 37] = [
    (62.4, 1),
    (97.3, 1),
    (158.0, 0),
    (243.0, 0),
    (365.0, 0),
    (530.0, 0),
    (713.0, 0),
    (853.0, 0),
    (944.0, 0),
    (992.0, 0),
    (1011.0, 0),
    (1008.0, 0),
    (968.0, 0),
    (890.0, 0),
    (776.0, 0),
    (642.0, 0),
    (512.0, 0),
    (409.0, 0),
    (323.0, 0),
    (253.0, 0),
    (212.0, 0),
    (161.0, 0),
    (125.0, 0),
    (100.0, 0),
    (80.0, 1),
    (63.2, 1),
    (49.4, 1),
    (38.8, 1),
    (29.5, 1),
    (21.1, 1),
    (14.1, 1),
    (8.63, 2),
    (4.55, 2),
    (2.43, 2),
    (1.26, 2),
    (0.64, 2),
    (0.31, 2),
];

/// Checks |W(f)| × 1000 against the table to within one unit of the last
/// printed digit (rounding alone allows half a unit; the formulas give up to
/// 0.70 units: Wk 768.70 at 16 Hz printed as 768, 484.55 at 1.25 Hz printed
/// as 484, presumably rounding in the standard's own computation), returning the worst
/// deviation in units of that digit. `exceptions` lists bands (Hz) where the
/// printed value is known not to follow from the Annex A formulas.
fn check_table(w: Weighting, table: &[(f64, u32); 37], exceptions: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for (&f, &(value, decimals)) in BANDS.iter().zip(table) {
        if exceptions.contains(&f) {
            continue;
        }
        let ours = 1000.0 * w.magnitude(f);
        let unit = 10f64.powi(-(decimals as i32));
        let dev = (ours - value).abs() / unit;
        assert!(
            dev <= 1.0,
            "{w:?} at {f} Hz: ours {ours:.4} vs table {value} (deviation {dev:.2} units)"
        );
        worst = worst.max(dev);
    }
    worst
}

#[test]
fn wk_matches_iso_table_3() {
    let worst = check_table(Weighting::Wk, &WK, &[]);
    println!("Wk: worst deviation {worst:.2} units of the last printed digit");
}

#[test]
fn wd_matches_iso_table_3() {
    // The 10 Hz entry of Wd is printed as 212, but the Annex A transfer
    // function gives 201.7 (the neighbours 253 and 161 follow the formula to
    // 0.1 %; the printed value breaks the smooth 1/f roll-off): a misprint in
    // the table. It is checked separately with its actual 4.9 % discrepancy.
    let worst = check_table(Weighting::Wd, &WD, &[10.0]);
    println!("Wd: worst deviation {worst:.2} units of the last printed digit (10 Hz excluded)");
    let at10 = 1000.0 * Weighting::Wd.magnitude(10.0);
    assert!((at10 - 201.7).abs() < 0.1, "{at10}");
}

#[test]
fn digital_filter_follows_analog_response() {
    // Accuracy of the pre-warped bilinear realisation: the table in the
    // iso2631 module documentation. Error bounds scale as (1 kHz / fs)².
    for w in [Weighting::Wk, Weighting::Wd] {
        for fs in [1000.0, 2000.0, 5000.0] {
            let filt = WeightingFilter::for_weighting(w, fs).unwrap();
            let mut worst50: f64 = 0.0;
            let mut worst100: f64 = 0.0;
            for i in 0..=400 {
                let f = 0.1 * 1000f64.powf(i as f64 / 400.0); // 0.1 … 100 Hz
                let rel = (filt.response(f).norm() / w.magnitude(f) - 1.0).abs();
                if f <= 50.0 {
                    worst50 = worst50.max(rel);
                }
                worst100 = worst100.max(rel);
            }
            println!(
                "{w:?} at fs = {fs} Hz: max |H| error {worst50:.2e} (≤ 50 Hz), {worst100:.2e} (≤ 100 Hz)"
            );
            let scale = (1000.0 / fs).powi(2);
            assert!(worst50 < 5.5e-3 * scale && worst100 < 3.5e-2 * scale);
        }
    }
}

#[test]
fn filter_output_matches_its_own_response() {
    // The biquad cascade realises its designed digital response: a steady
    // sine comes out scaled by |H(e^{jωT})| (checks the difference equations).
    let fs = 1000.0;
    for (w, f) in [
        (Weighting::Wk, 42.87),
        (Weighting::Wd, 7.0),
        (Weighting::Wk, 0.8),
    ] {
        let x = sine(1.0, f, fs, 60.0);
        let mut filt = WeightingFilter::for_weighting(w, fs).unwrap();
        let y = filt.filter(&x).unwrap();
        let tail = &y[30_000..];
        let r = mta_models::ride::stats::rms(tail).unwrap();
        let expected = filt.response(f).norm() / SQRT_2;
        let rel = r / expected - 1.0;
        println!("{w:?} {f} Hz: output RMS vs |H_digital|/√2: {rel:.2e}");
        assert!(rel.abs() < 1e-4, "{w:?} {f}: {rel:e}");
    }
}

fn sine(a: f64, f: f64, fs: f64, seconds: f64) -> Vec<f64> {
    let n = (seconds * fs).round() as usize;
    (0..n)
        .map(|i| a * (2.0 * PI * f * i as f64 / fs).sin())
        .collect()
}

#[test]
fn weighted_rms_and_vdv_of_a_sine() {
    let fs = 1000.0;
    let amp = 2.0;
    for (w, f) in [
        (Weighting::Wk, 5.0),
        (Weighting::Wk, 16.0),
        (Weighting::Wd, 1.0),
        (Weighting::Wk, 42.87),
    ] {
        let seconds = 40.0;
        let x = sine(amp, f, fs, seconds);
        let expected_rms = w.magnitude(f) * amp / SQRT_2;

        // Frequency-domain weighting of a record with an integer number of
        // periods (true for these f and 40 s except 42.87 Hz: 1714.8 periods).
        let xw = weight_in_frequency_domain(&x, fs, &w.parameters()).unwrap();
        let integer_periods = (f * seconds - (f * seconds).round()).abs() < 1e-9;
        if integer_periods {
            let r = mta_models::ride::stats::rms(&xw).unwrap();
            assert!((r / expected_rms - 1.0).abs() < 1e-12, "{w:?} {f}: {r}");
            // VDV of B sin: (B^4 · 3T/8)^{1/4}.
            let expected_vdv = w.magnitude(f) * amp * (3.0 * seconds / 8.0).powf(0.25);
            let v = vdv(&xw, fs).unwrap();
            assert!((v / expected_vdv - 1.0).abs() < 1e-12, "{w:?} {f}: vdv {v}");
        }

        // Time-domain filter, discarding a 10 s start-up transient; allowed
        // error: the documented design error at fs = 1 kHz, ≈ 0.5 % · (f/50 Hz)².
        let tol = 1e-3 + 5.5e-3 * (f / 50.0_f64).powi(2);
        let r = weighted_rms(&x, fs, w, 10.0).unwrap();
        let rel = r / expected_rms - 1.0;
        println!("{w:?} {f} Hz: time-domain weighted RMS error {rel:.2e}");
        assert!(rel.abs() < tol, "{w:?} {f}: {r} vs {expected_rms}");

        // VDV of the steady weighted signal over the last 20 s.
        let aw = weight(&x, fs, w).unwrap();
        let tail = &aw[aw.len() - 20_000..];
        let expected_vdv = w.magnitude(f) * amp * (3.0_f64 * 20.0 / 8.0).powf(0.25);
        let v = vdv(tail, fs).unwrap();
        assert!((v / expected_vdv - 1.0).abs() < tol, "{w:?} {f}: vdv {v}");

        // Running RMS over 1 s windows of the steady part: ≈ constant = MTVV.
        let run = running_rms(tail, fs, 1.0).unwrap();
        assert_eq!(run.len(), tail.len() - 1000 + 1);
        let m = mtvv(tail, fs, 1.0).unwrap();
        assert!(
            (m / expected_rms - 1.0).abs() < tol + 2e-3,
            "{w:?} {f}: mtvv {m}"
        );
    }
}

#[test]
fn weighted_rms_from_psd_matches_time_domain() {
    // Two tones through Wk: the spectral route and the filter agree.
    let fs = 1000.0;
    let x: Vec<f64> = (0..60_000)
        .map(|i| {
            let t = i as f64 / fs;
            (2.0 * PI * 4.0 * t).sin() + 0.5 * (2.0 * PI * 23.44 * t).sin()
        })
        .collect();
    let expected = ((Weighting::Wk.magnitude(4.0)).powi(2) / 2.0
        + (0.5 * Weighting::Wk.magnitude(23.44)).powi(2) / 2.0)
        .sqrt();
    let psd = welch(&x, &WelchSettings::new(fs).with_segment_length(8192)).unwrap();
    let spectral = weighted_rms_from_psd(&psd, Weighting::Wk).unwrap();
    let time = weighted_rms(&x, fs, Weighting::Wk, 5.0).unwrap();
    println!("expected {expected:.6}, from PSD {spectral:.6}, time domain {time:.6}");
    assert!((spectral / expected - 1.0).abs() < 5e-3);
    assert!((time / expected - 1.0).abs() < 2e-3);
}
