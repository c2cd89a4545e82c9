//! Tabulated profiles against the exact ones they replace: the paper's fields, an ISO 8608
//! spectrum written as harmonics, and the stretch a scenario's run tabulates.
//!
//! The reference everywhere is the exact profile itself (a sum of sines evaluated by libm);
//! the bounds checked are the classical cubic Hermite ones (Birkhoff & Priver 1967),
//! $|h - p| \le \Delta s^4 M_4/384$ and $|h' - p'| \le \sqrt3\,\Delta s^3 M_4/216$, with
//! $M_4 \le \sum_k |A_k| (2\pi n_k)^4$.

use std::f64::consts::TAU;
use std::path::Path;

use mta_models::scenario::{Scenario, run_stretch};
use mta_models::terrain::paper_fields::{PERIOD, TABLE_HEIGHT_TOLERANCE, TABLE_SLOPE_TOLERANCE};
use mta_models::terrain::{
    HarmonicProfile, HeightField, Iso8608Class, LongitudinalProfile, PaperField, SpatialHarmonic,
    TabulatedProfile, TerrainConfig, TerrainError,
};

/// Counts this thread's allocations (per thread: the harness's other tests are not counted).
#[path = "support/counting_alloc.rs"]
mod counting_alloc;

/// Largest height and slope differences between `table` and its exact profile at `n` points
/// spread irregularly over `[a, b)` (a golden-ratio sequence: no alignment with the grid).
fn max_errors<P: LongitudinalProfile>(
    table: &TabulatedProfile<P>,
    a: f64,
    b: f64,
    n: usize,
) -> (f64, f64) {
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    (0..n).fold((0.0f64, 0.0f64), |(eh, eg), j| {
        let s = a + (b - a) * (j as f64 * golden).fract();
        let (h, g) = table.h_and_slope(s);
        let (he, ge) = table.exact().h_and_slope(s);
        (eh.max((h - he).abs()), eg.max((g - ge).abs()))
    })
}

#[test]
fn paper_fields_meet_the_stated_tolerances_and_bounds() {
    for field in PaperField::ALL {
        let exact = field.left_profile();
        let m4 = exact.derivative_bound(4);
        let table = TabulatedProfile::new(exact, -15.0, 90.0, field.table_spacing()).unwrap();
        let (eh, eg) = max_errors(&table, -15.0, 90.0, 400_000);
        let (bh, bg) = (table.height_error_bound(m4), table.slope_error_bound(m4));
        assert!(
            eh <= bh && bh <= TABLE_HEIGHT_TOLERANCE,
            "{field:?}: {eh} {bh}"
        );
        assert!(
            eg <= bg && bg <= TABLE_SLOPE_TOLERANCE * (1.0 + 1e-12),
            "{field:?}: {eg} {bg}"
        );
        // The tolerances are what the table is built for: the slope bound is met with
        // equality by the chosen spacing, and the measured error is a sizeable part of it
        // (the bound is not vacuous).
        assert!((bg / TABLE_SLOPE_TOLERANCE - 1.0).abs() < 1e-9, "{field:?}");
        assert!(eg > 0.05 * bg, "{field:?}: {eg} vs {bg}");
        println!(
            "{field:?}: spacing {:.4} mm, height {eh:.2e} m (bound {bh:.2e}), slope {eg:.2e} (bound {bg:.2e})",
            1e3 * table.spacing()
        );
    }
}

#[test]
fn single_harmonic_reaches_the_height_bound() {
    // For one sine the interpolation error at mid-interval is A k^4 Δs^4 / 384 to leading
    // order: the bound is sharp, so a wrong constant (or a wrong interpolant) shows here.
    let exact = HarmonicProfile::new(
        0.0,
        vec![SpatialHarmonic {
            amplitude: 0.02,
            wavenumber: 4.536,
            phase: 0.3,
        }],
    )
    .unwrap();
    let m4 = exact.derivative_bound(4);
    let table = TabulatedProfile::new(exact, 0.0, 10.0, 0.01).unwrap();
    let (eh, eg) = max_errors(&table, 0.0, 10.0, 200_000);
    let (bh, bg) = (table.height_error_bound(m4), table.slope_error_bound(m4));
    assert!(eh <= bh && eh > 0.95 * bh, "height {eh} vs bound {bh}");
    assert!(eg <= bg && eg > 0.9 * bg, "slope {eg} vs bound {bg}");
}

#[test]
fn iso8608_spectrum_converges_at_fourth_order_within_the_bound() {
    // An ISO 8608 class-C track as harmonics sqrt(2 G_d(n_k) Δn) on n_k = k/L over the
    // default band 0.011 ... 2.83 cycles/m, phases from a fixed LCG.
    let (len, class) = (100.0, Iso8608Class::C);
    let mut seed: u64 = 7;
    let harmonics = (2..=283)
        .map(|k| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let n = k as f64 / len;
            SpatialHarmonic {
                amplitude: (2.0 * class.gd(n) / len).sqrt(),
                wavenumber: n,
                phase: TAU * (seed >> 11) as f64 / (1u64 << 53) as f64,
            }
        })
        .collect();
    let exact = HarmonicProfile::new(0.0, harmonics).unwrap();
    let m4 = exact.derivative_bound(4);
    let mut previous: Option<(f64, f64)> = None;
    for spacing in [0.02, 0.01, 0.005] {
        let table = TabulatedProfile::new(exact.clone(), 0.0, 50.0, spacing).unwrap();
        let (eh, eg) = max_errors(&table, 0.0, 50.0, 100_000);
        assert!(eh <= table.height_error_bound(m4), "{spacing}: {eh}");
        assert!(eg <= table.slope_error_bound(m4), "{spacing}: {eg}");
        if let Some((ph, pg)) = previous {
            // Halving Δs: height error / 16, slope error / 8 (within sampling noise).
            assert!(
                (10.0..24.0).contains(&(ph / eh)),
                "height ratio {}",
                ph / eh
            );
            assert!((5.0..12.0).contains(&(pg / eg)), "slope ratio {}", pg / eg);
        }
        previous = Some((eh, eg));
    }
}

#[test]
fn outside_the_table_the_exact_profile_is_used() {
    let exact = PaperField::Seedbed.left_profile();
    let table = TabulatedProfile::new(exact.clone(), 0.0, 20.0, 0.002).unwrap();
    for s in [-1e-9, -3.0, 20.5, 1e4] {
        assert_eq!(table.h_and_slope(s), exact.h_and_slope(s), "s = {s}");
    }
    assert!(table.h(f64::NAN).is_nan() && table.slope(f64::NAN).is_nan());
    let (a, b) = table.range();
    assert!(a == 0.0 && (20.0..20.0 + 0.002 + 1e-12).contains(&b));
}

#[test]
fn periodic_table_holds_far_from_its_period() {
    let exact = PaperField::Ploughed.left_profile();
    let m4 = exact.derivative_bound(4);
    let table = TabulatedProfile::periodic(exact.clone(), PERIOD, 0.005).unwrap();
    assert!(table.is_periodic() && table.spacing() <= 0.005);
    // The field repeats every 280 m; far away, only the phases' rounding (|s| k eps) adds.
    for s0 in [-700.0, 0.0, 1234.5, 5e3] {
        let (mut eh, mut eg) = (0.0f64, 0.0f64);
        for j in 0..20_000 {
            let s = s0 + j as f64 * 0.000_731;
            let (h, g) = table.h_and_slope(s);
            let (he, ge) = exact.h_and_slope(s);
            eh = eh.max((h - he).abs());
            eg = eg.max((g - ge).abs());
        }
        assert!(eh <= table.height_error_bound(m4) + 1e-12, "{s0}: {eh}");
        assert!(eg <= table.slope_error_bound(m4) + 1e-10, "{s0}: {eg}");
    }
}

#[test]
fn harmonic_height_and_slope_together_equal_the_separate_ones() {
    let p = PaperField::Seedbed.right_profile();
    for j in 0..1000 {
        let s = -50.0 + 0.1373 * j as f64;
        assert_eq!(p.h_and_slope(s), (p.h(s), p.slope(s)));
    }
}

#[test]
fn two_track_table_follows_the_exact_field_across_the_width() {
    let exact = PaperField::Seedbed.two_track(1.86).unwrap();
    let table = PaperField::Seedbed
        .two_track_tabulated(1.86, -10.0..60.0)
        .unwrap();
    let (mut eh, mut egx, mut egy) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..20_000 {
        let x = -10.0 + 70.0 * (i as f64 * 0.618_033_988_75).fract();
        let y = -3.0 + 6.0 * (i as f64 * 0.754_877_666_2).fract();
        let (h, (gx, gy)) = table.h_and_gradient(x, y);
        let (he, (gxe, gye)) = exact.h_and_gradient(x, y);
        eh = eh.max((h - he).abs());
        egx = egx.max((gx - gxe).abs());
        egy = egy.max((gy - gye).abs());
    }
    // Blend of two tables: the same bounds; the lateral slope (h_l - h_r) w'(u) with
    // max w' = 1.5/b carries the height error times 2 * 1.5 / b.
    assert!(eh <= TABLE_HEIGHT_TOLERANCE, "{eh}");
    assert!(egx <= TABLE_SLOPE_TOLERANCE, "{egx}");
    assert!(egy <= 3.0 / 1.86 * TABLE_HEIGHT_TOLERANCE, "{egy}");
    // A stretch of a period or more is tabulated periodically.
    let long = PaperField::Seedbed
        .two_track_tabulated(1.86, 0.0..PERIOD)
        .unwrap();
    assert!(long.left().is_periodic() && long.right().is_periodic());
    assert!(!table.left().is_periodic());
}

#[test]
fn bad_ranges_are_typed_errors() {
    let p = PaperField::Seedbed.left_profile();
    let field = |e: TerrainError| match e {
        TerrainError::InvalidParameter { field, .. } => field,
        other => panic!("{other}"),
    };
    let new = |a, b, ds| TabulatedProfile::new(p.clone(), a, b, ds).map(|_| ());
    assert_eq!(field(new(f64::NAN, 1.0, 0.01).unwrap_err()), "start");
    assert_eq!(field(new(0.0, f64::INFINITY, 0.01).unwrap_err()), "end");
    assert_eq!(field(new(1.0, 1.0, 0.01).unwrap_err()), "end");
    assert_eq!(field(new(0.0, 1.0, 0.0).unwrap_err()), "spacing");
    assert_eq!(field(new(0.0, 1e6, 1e-4).unwrap_err()), "spacing");
    let periodic = TabulatedProfile::periodic(p.clone(), -1.0, 0.01).map(|_| ());
    assert_eq!(field(periodic.unwrap_err()), "period");
    let cfg = TerrainConfig::PaperSeedbed { track: 1.86 };
    assert_eq!(
        field(cfg.build_for(Path::new(""), 5.0..f64::NAN).unwrap_err()),
        "end"
    );
}

#[test]
fn build_for_tabulates_the_paper_fields_only() {
    let range = -20.0..80.0;
    let points = [(0.3, 0.93), (7.77, -0.2), (55.0, -0.93), (-12.0, 2.5)];
    for cfg in [
        TerrainConfig::PaperSeedbed { track: 1.86 },
        TerrainConfig::PaperPloughed { track: 1.86 },
    ] {
        let exact = cfg.build().unwrap();
        let table = cfg.build_for(Path::new(""), range.clone()).unwrap();
        let mut differs = false;
        for (x, y) in points {
            let (h, (gx, gy)) = table.h_and_gradient(x, y);
            let (he, (gxe, gye)) = exact.h_and_gradient(x, y);
            assert!((h - he).abs() <= TABLE_HEIGHT_TOLERANCE);
            assert!((gx - gxe).abs() <= TABLE_SLOPE_TOLERANCE);
            assert!((gy - gye).abs() <= 2.0 * TABLE_HEIGHT_TOLERANCE);
            differs |= h != he;
        }
        assert!(differs, "{cfg:?} was not tabulated");
    }
    // ISO 8608 tracks are tables already: built exactly as before.
    let cfg: TerrainConfig =
        serde_json::from_str(r#"{"kind": "iso8608", "class": "D", "seed": 3}"#).unwrap();
    let (a, b) = (
        cfg.build().unwrap(),
        cfg.build_for(Path::new(""), range).unwrap(),
    );
    for (x, y) in points {
        assert_eq!(a.h_and_gradient(x, y), b.h_and_gradient(x, y));
    }
}

#[test]
fn a_scenario_tabulates_the_stretch_its_run_covers() {
    let text = "[run]\nspeed = 2.8\nduration = 20.0\n[field]\nkind = \"paper-seedbed\"\n\
                [sower]\npreset = \"Vega-8 Profi\"\n";
    let s = Scenario::load_str(text, Path::new("t.toml"), Path::new("."), &[] as &[&str]).unwrap();
    let exact = PaperField::Seedbed.two_track(s.tractor.track).unwrap();
    let sower = s.sower.unwrap();
    // From behind the sower's openers to beyond the front axle after 20 s at 2.8 m/s.
    let (lo, hi) = (
        sower.opener_x.min(sower.wheel_x) - 1.0,
        s.tractor.front_axle + 56.0,
    );
    let (mut eh, mut differs) = (0.0f64, false);
    for i in 0..=10_000 {
        let x = lo + (hi - lo) * i as f64 / 10_000.0 + 1e-4;
        let (h, he) = (s.terrain.h(x, 0.93), exact.h(x, 0.93));
        eh = eh.max((h - he).abs());
        differs |= h != he;
    }
    assert!(differs && eh <= TABLE_HEIGHT_TOLERANCE, "{eh}");
    // The stretch: from 2 m behind the openers' footprint to 2 m beyond the front patch
    // after 1.25 x 56 m of travel.
    let r = run_stretch(&s.assembly_config(), s.run.duration);
    let behind = (sower.opener_x - 0.5 * sower.soil.footprint)
        .min(sower.wheel_x - 0.5 * sower.tyre.patch_length);
    assert!((r.start - (behind - 2.0)).abs() < 1e-12, "{r:?}");
    let ahead = s.tractor.front_axle + 0.5 * s.tractor.tyre.patch_length;
    assert!((r.end - (ahead + 1.25 * 56.0 + 2.0)).abs() < 1e-9, "{r:?}");
}

#[test]
fn tabulated_evaluation_is_allocation_free() {
    let range = -10.0..40.0;
    let fields: Vec<Box<dyn HeightField>> = vec![
        Box::new(
            PaperField::Seedbed
                .two_track_tabulated(1.86, range.clone())
                .unwrap(),
        ),
        Box::new(
            PaperField::Ploughed
                .two_track_tabulated(1.86, 0.0..PERIOD)
                .unwrap(),
        ),
        TerrainConfig::PaperSeedbed { track: 1.86 }
            .build_for(Path::new(""), range)
            .unwrap(),
    ];
    let before = counting_alloc::allocations();
    let mut acc = 0.0;
    for f in &fields {
        // Inside and outside the table (the exact fallback), on and between the tracks.
        for j in 0..2000 {
            let (x, y) = (j as f64 * 0.037 - 20.0, (j % 13) as f64 * 0.3 - 2.0);
            let (h, (gx, gy)) = f.h_and_gradient(x, y);
            let (hm, _) = f.mean_h_and_gradient(x, y, (0.1, 0.01), &[-1.0, 0.0, 1.0]);
            acc += h + gx + gy + hm + f.h(x, y) + f.normal(x, y).z;
        }
    }
    let after = counting_alloc::allocations();
    assert!(acc.is_finite());
    assert_eq!(after, before, "tabulated height-field evaluation allocated");
}

#[test]
fn mean_over_points_is_the_mean_of_the_samples() {
    // The default method against the samples taken one by one (reference: the definition).
    let f = PaperField::Seedbed.two_track(1.86).unwrap();
    let (x, y, d) = (3.3, 0.5, (0.1, -0.02));
    let offsets = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let (h, (gx, gy)) = f.mean_h_and_gradient(x, y, d, &offsets);
    let samples: Vec<_> = offsets
        .iter()
        .map(|o| f.h_and_gradient(x + o * d.0, y + o * d.1))
        .collect();
    let mean = |k: fn(&(f64, (f64, f64))) -> f64| samples.iter().map(k).sum::<f64>() / 5.0;
    assert!((h - mean(|s| s.0)).abs() < 1e-15);
    assert!((gx - mean(|s| s.1.0)).abs() < 1e-14);
    assert!((gy - mean(|s| s.1.1)).abs() < 1e-14);
    assert_eq!(f.mean_h_and_gradient(x, y, d, &[]), (0.0, (0.0, 0.0)));
}
