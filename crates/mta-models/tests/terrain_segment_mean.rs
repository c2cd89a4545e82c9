//! Continuous means over segments (`LongitudinalProfile::interval_mean`,
//! `HeightField::segment_mean`): the exact overrides against an independent fine
//! quadrature of the same field (Gauss–Legendre, 5 points, on pieces split at the
//! interpolants' nodes, where the piecewise cubics and lines are smooth, so the reference
//! is exact to rounding there); the transfer of one harmonic against the analytic
//! $|\mathrm{sinc}(kL/2)|$; the default quadrature against the exact means within its
//! stated bound; no allocation.

use std::f64::consts::TAU;

use mta_models::terrain::paper_fields::PERIOD;
use mta_models::terrain::segment::MAX_PANEL;
use mta_models::terrain::{
    HarmonicProfile, HeightField, Iso8608Class, Iso8608Spec, LongitudinalProfile, PaperField,
    SampledProfile, SpatialHarmonic, TabulatedProfile, TwoTrack,
};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;

/// 5-point Gauss–Legendre on $[-1, 1]$ (Abramowitz & Stegun, table 25.4).
const GL5: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// Mean of `f` over $[a, b]$: pieces between consecutive breakpoints `step` apart (from
/// `origin`), each split into `sub` panels of 5-point Gauss–Legendre.
fn reference_mean(
    a: f64,
    b: f64,
    origin: f64,
    step: f64,
    sub: usize,
    f: impl Fn(f64) -> f64,
) -> f64 {
    let mut cuts = vec![a];
    let mut k = ((a - origin) / step).floor() + 1.0;
    while origin + k * step < b {
        cuts.push(origin + k * step);
        k += 1.0;
    }
    cuts.push(b);
    let mut sum = 0.0;
    for w in cuts.windows(2) {
        let h = (w[1] - w[0]) / sub as f64;
        for p in 0..sub {
            let c = w[0] + (p as f64 + 0.5) * h;
            for (x, wt) in GL5 {
                sum += wt * 0.5 * h * f(c + 0.5 * h * x);
            }
        }
    }
    sum / (b - a)
}

/// Deterministic intervals: starts spread over `[lo, hi]`, lengths 0.2 m and 1 m (patch,
/// footprint).
fn intervals(lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for j in 0..40 {
        let a = lo + (hi - lo) * ((j as f64 * 0.618_034) % 1.0);
        for len in [0.2, 1.0] {
            v.push((a, a + len));
        }
    }
    v
}

fn check_profile<P: LongitudinalProfile>(
    p: &P,
    lo: f64,
    hi: f64,
    origin: f64,
    step: f64,
    scale: f64,
) {
    for (a, b) in intervals(lo, hi) {
        let (h, g) = p.interval_mean(a, b);
        let h_ref = reference_mean(a, b, origin, step, 4, |s| p.h(s));
        let g_ref = reference_mean(a, b, origin, step, 4, |s| p.slope(s));
        assert!(
            (h - h_ref).abs() <= 1e-12 * scale,
            "[{a}, {b}]: h {h} vs {h_ref}"
        );
        let gs = scale / step;
        assert!(
            (g - g_ref).abs() <= 1e-11 * gs,
            "[{a}, {b}]: slope {g} vs {g_ref}"
        );
    }
}

/// Sum of the amplitudes: the scale of the heights.
fn amplitude(p: &HarmonicProfile) -> f64 {
    p.offset().abs() + p.derivative_bound(0)
}

#[test]
fn tabulated_seedbed_mean_is_exact_for_the_interpolant() {
    let scale = amplitude(&PaperField::Seedbed.left_profile());
    // A stretch (cells from the table's start) and a periodic table (cells from 0).
    let stretch = PaperField::Seedbed
        .two_track_tabulated(1.86, 0.0..60.0)
        .unwrap();
    let t = stretch.left();
    let (s0, _) = t.range();
    check_profile(t, 1.0, 55.0, s0, t.spacing(), scale);
    let periodic = PaperField::Seedbed
        .two_track_tabulated(1.86, 0.0..PERIOD)
        .unwrap();
    let t = periodic.right();
    assert!(t.is_periodic());
    check_profile(t, 1.0, 2.0 * PERIOD, 0.0, t.spacing(), scale);
    // Around the period's wrap.
    check_profile(t, PERIOD - 0.6, PERIOD + 0.1, 0.0, t.spacing(), scale);
}

#[test]
fn harmonic_mean_is_exact() {
    let p = PaperField::Ploughed.left_profile();
    // Smooth: fine panels, breakpoints every 5 mm.
    check_profile(&p, 0.0, 100.0, 0.0, 0.005, amplitude(&p));
}

#[test]
fn periodic_sampled_iso8608_mean_is_exact_for_the_interpolant() {
    let (l, _) = Iso8608Spec::new(Iso8608Class::C, 7).generate().unwrap();
    let scale = l.samples().iter().fold(0.0f64, |m, h| m.max(h.abs()));
    check_profile(&l, -3.0, 2.0 * l.period(), 0.0, l.spacing(), scale);
}

#[test]
fn sampled_linear_mean_is_exact() {
    // Uniform 0.05 m samples of a wave, so the reference's breakpoints are the samples; also
    // beyond the data (held constant).
    let s: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
    let h: Vec<f64> = s.iter().map(|s| 0.03 * (7.0 * s).sin() + 0.01).collect();
    let p = SampledProfile::new(s, h).unwrap();
    check_profile(&p, -0.5, 10.2, 0.0, 0.05, 0.04);
}

/// Reference mean of height and gradient along a segment of a field.
fn reference_segment(
    f: &dyn HeightField,
    x: f64,
    y: f64,
    d: (f64, f64),
    l: f64,
    step: f64,
) -> (f64, f64, f64) {
    let along = |s: f64| f.h_and_gradient(x + s * d.0, y + s * d.1);
    // Breakpoints where the segment crosses the cells in x.
    let st = step / d.0.abs();
    let o = -x / d.0;
    (
        reference_mean(-l, l, o, st, 4, |s| along(s).0),
        reference_mean(-l, l, o, st, 4, |s| along(s).1.0),
        reference_mean(-l, l, o, st, 4, |s| along(s).1.1),
    )
}

#[test]
fn two_track_mean_along_the_tracks_is_exact() {
    let f = PaperField::Seedbed
        .two_track_tabulated(1.86, 0.0..60.0)
        .unwrap();
    let step = f.left().spacing();
    let scale = amplitude(&PaperField::Seedbed.left_profile());
    // On the track lines, between them (blend) and beyond; forwards and backwards.
    for (j, y) in [0.93, -0.93, 0.3, -0.5, 1.4].into_iter().enumerate() {
        for dx in [1.0, -1.0] {
            let x = 10.0 + 3.1 * j as f64;
            for l in [0.1, 0.5] {
                let (h, (gx, gy)) = f.segment_mean(x, y, (dx, 0.0), l);
                let (hr, gxr, gyr) = reference_segment(&f, x, y, (dx, 0.0), l, step);
                assert!((h - hr).abs() <= 1e-12 * scale, "y {y}: {h} vs {hr}");
                assert!(
                    (gx - gxr).abs() <= 1e-11 * scale / step,
                    "y {y}: {gx} vs {gxr}"
                );
                assert!((gy - gyr).abs() <= 1e-11 * scale, "y {y}: {gy} vs {gyr}");
            }
        }
    }
}

#[test]
fn two_track_mean_across_the_band_within_the_stated_bound() {
    // The blend weight is taken at the centre: error <= 3/(2b) |d_y| l max|h_l - h_r|.
    let f = PaperField::Seedbed.two_track(1.86).unwrap();
    let b = 1.86;
    let (yaw, l) = (0.035f64, 0.5);
    let d = (yaw.cos(), yaw.sin());
    let max_diff = 2.0 * amplitude(&PaperField::Seedbed.left_profile());
    for j in 0..20 {
        let x = 5.0 + 0.37 * j as f64;
        let (h, _) = f.segment_mean(x, 0.2, d, l);
        let (hr, _, _) = reference_segment(&f, x, 0.2, d, l, 0.005);
        let bound = 1.5 / b * d.1.abs() * l * max_diff;
        assert!((h - hr).abs() <= bound, "{h} vs {hr}, bound {bound}");
    }
}

#[test]
fn single_harmonic_passes_with_sinc() {
    // The seedbed's 23.44 Hz harmonic at 2.8 m/s, over the 1 m footprint and the 0.2 m patch,
    // on the exact harmonic and on its table. Transfer |mean| over sine and cosine phases.
    let n = 23.44 / 2.8;
    let k = TAU * n;
    for len in [1.0, 0.2] {
        let analytic = ((k * len / 2.0).sin() / (k * len / 2.0)).abs();
        let mut transfer = Vec::new();
        for phase in [0.0, 0.25 * TAU] {
            let p = HarmonicProfile::new(
                0.0,
                vec![SpatialHarmonic {
                    amplitude: 1.0,
                    wavenumber: n,
                    phase,
                }],
            )
            .unwrap();
            let tab = TabulatedProfile::new(p.clone(), -5.0, 20.0, 1e-3).unwrap();
            let f = TwoTrack::new(tab, p, 1.86).unwrap();
            // Left track (the table), right track (exact) at the same centre x = 3.
            let (hl, _) = f.segment_mean(3.0, 0.93, (1.0, 0.0), len / 2.0);
            let (hr, _) = f.segment_mean(3.0, -0.93, (1.0, 0.0), len / 2.0);
            let table_error = f.left().height_error_bound(k.powi(4));
            assert!(
                (hl - hr).abs() <= table_error,
                "table vs exact: {hl} vs {hr}"
            );
            transfer.push(hr);
        }
        // mean = sinc(kL/2) sin(k x + phase): the two phases give sin and cos parts.
        let m = transfer[0].hypot(transfer[1]);
        assert!((m - analytic).abs() < 1e-12, "L {len}: {m} vs {analytic}");
    }
    // The footprint: 3.5 % (the 5-point comb passed 69 %).
    let x = k * 0.5;
    assert!((x.sin() / x).abs() < 0.04);
}

/// A field exposing only heights and gradients: the trait's defaults apply.
#[derive(Debug)]
struct Plain<F>(F);
impl<F: HeightField> HeightField for Plain<F> {
    fn h(&self, x: f64, y: f64) -> f64 {
        self.0.h(x, y)
    }
    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        self.0.gradient(x, y)
    }
}
#[derive(Debug)]
struct PlainProfile<'a>(&'a HarmonicProfile);
impl LongitudinalProfile for PlainProfile<'_> {
    fn h(&self, s: f64) -> f64 {
        self.0.h(s)
    }
    fn slope(&self, s: f64) -> f64 {
        self.0.slope(s)
    }
}

#[test]
fn default_quadrature_matches_the_exact_means_within_its_bound() {
    let p = PaperField::Seedbed.left_profile();
    // Stated bound of the composite 3-point rule: 5.0e-7 (k Δ)^6 A per harmonic.
    let bound: f64 = p
        .harmonics()
        .iter()
        .map(|hk| 5.0e-7 * (TAU * hk.wavenumber * MAX_PANEL).powi(6) * hk.amplitude.abs())
        .sum();
    let slope_bound: f64 = p
        .harmonics()
        .iter()
        .map(|hk| {
            5.0e-7
                * (TAU * hk.wavenumber * MAX_PANEL).powi(6)
                * hk.amplitude.abs()
                * TAU
                * hk.wavenumber
        })
        .sum();
    let exact = PaperField::Seedbed.two_track(1.86).unwrap();
    let plain = Plain(exact.clone());
    let mut worst: f64 = 0.0;
    for j in 0..30 {
        let x = 2.0 + 0.731 * j as f64;
        for (y, l) in [(0.93, 0.1), (-0.93, 0.5), (1.2, 0.5)] {
            let (he, (gxe, _)) = exact.segment_mean(x, y, (1.0, 0.0), l);
            let (hd, (gxd, gyd)) = plain.segment_mean(x, y, (1.0, 0.0), l);
            assert!((he - hd).abs() <= bound, "{he} vs {hd} (bound {bound})");
            assert!((gxe - gxd).abs() <= slope_bound);
            assert_eq!(gyd, 0.0);
            worst = worst.max((he - hd).abs());
        }
        let (a, b) = (x, x + 1.0);
        let (he, _) = p.interval_mean(a, b);
        let (hd, _) = PlainProfile(&p).interval_mean(a, b);
        assert!((he - hd).abs() <= bound);
    }
    // The rule is not exact here: the comparison tests something.
    assert!(worst > 0.0);
}

#[test]
fn evaluation_allocates_nothing() {
    let tab = PaperField::Seedbed
        .two_track_tabulated(1.86, 0.0..60.0)
        .unwrap();
    let per = PaperField::Seedbed
        .two_track_tabulated(1.86, 0.0..PERIOD)
        .unwrap();
    let harm = PaperField::Seedbed.two_track(1.86).unwrap();
    let iso = Iso8608Spec::new(Iso8608Class::B, 3)
        .two_track(1.86)
        .unwrap();
    let plain = Plain(PaperField::Seedbed.two_track(1.86).unwrap());
    let fields: [&dyn HeightField; 5] = [&tab, &per, &harm, &iso, &plain];
    let before = counting_alloc::allocations();
    let mut acc = 0.0;
    for f in fields {
        for j in 0..50 {
            let x = 1.0 + 0.9 * j as f64;
            let (h, (gx, gy)) = f.segment_mean(x, 0.4 - 0.02 * j as f64, (0.999, 0.0447), 0.5);
            acc += h + gx + gy;
        }
    }
    let after = counting_alloc::allocations();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "segment means allocated");
}
