//! Random ISO 8608 profiles: spectrum, determinism, coherence, errors.

use mta_models::terrain::stats::{Periodogram, sample_profile};
use mta_models::terrain::{Iso8608Class, Iso8608Spec, LongitudinalProfile, TerrainError};

#[test]
fn class_levels_follow_iso_8608() {
    let want = [
        16e-6, 64e-6, 256e-6, 1024e-6, 4096e-6, 16384e-6, 65536e-6, 262144e-6,
    ];
    for (c, w) in Iso8608Class::ALL.iter().zip(want) {
        assert!((c.gd_n0() / w - 1.0).abs() < 1e-12, "{c}");
        assert!((c.gd(0.2) / (w / 4.0) - 1.0).abs() < 1e-12);
    }
    assert_eq!("c".parse::<Iso8608Class>().unwrap(), Iso8608Class::C);
    assert_eq!(" H ".parse::<Iso8608Class>().unwrap(), Iso8608Class::H);
    for bad in ["I", "", "AB", "3"] {
        let e = bad.parse::<Iso8608Class>().unwrap_err();
        assert!(
            matches!(e, TerrainError::UnknownClass { field: "class", .. }),
            "{bad}"
        );
    }
}

/// Mean of the periodogram over bands of `per_band` bins vs the mean of
/// G_d over the same bins; returns the worst relative deviation.
fn worst_band_error(
    p: &Periodogram,
    class: Iso8608Class,
    lo: f64,
    hi: f64,
    per_band: usize,
) -> f64 {
    let bins: Vec<(f64, f64)> = p
        .frequency
        .iter()
        .copied()
        .zip(p.psd.iter().copied())
        .filter(|(f, _)| *f >= lo && *f <= hi)
        .collect();
    assert!(bins.len() >= per_band);
    bins.chunks(per_band)
        .filter(|c| c.len() == per_band)
        .map(|c| {
            let got: f64 = c.iter().map(|b| b.1).sum();
            let want: f64 = c.iter().map(|b| class.gd(b.0)).sum();
            (got / want - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn psd_matches_gd_over_the_band() {
    for class in [Iso8608Class::A, Iso8608Class::C, Iso8608Class::E] {
        let spec = Iso8608Spec {
            length: 200.0,
            ..Iso8608Spec::new(class, 42)
        };
        let (l, r) = spec.generate().unwrap();
        assert!((l.period() - 200.0).abs() < 1e-9);
        // Sample one period on a grid different from the generator's.
        let n = 10_000;
        let ds = 200.0 / n as f64;
        for track in [&l, &r] {
            let p = Periodogram::new(&sample_profile(track, 0.0, 200.0, n), ds);
            // Bin by bin (deterministic amplitudes): within 3 % inside the
            // band, ~0 outside.
            for (f, g) in p.frequency.iter().zip(&p.psd) {
                if *f >= Iso8608Spec::DEFAULT_N_MIN && *f <= Iso8608Spec::DEFAULT_N_MAX {
                    let rel = g / class.gd(*f) - 1.0;
                    assert!(rel.abs() < 0.03, "{class}: n={f} rel={rel}");
                } else if *f > 3.0 {
                    assert!(*g < 1e-4 * class.gd(3.0), "{class}: leakage at {f}");
                }
            }
        }
    }
}

#[test]
fn same_seed_is_bit_identical_and_different_seeds_differ() {
    let spec = Iso8608Spec::new(Iso8608Class::D, 7);
    let (a, b) = spec.generate().unwrap();
    let (c, d) = spec.generate().unwrap();
    assert_eq!(a.samples(), c.samples());
    assert_eq!(b.samples(), d.samples());
    assert_eq!(a.h(12.345).to_bits(), c.h(12.345).to_bits());
    let (e, _) = Iso8608Spec::new(Iso8608Class::D, 8).generate().unwrap();
    assert_ne!(a.samples(), e.samples());
    // Independent tracks by default.
    assert_ne!(a.samples(), b.samples());
}

#[test]
fn correlation_option() {
    let base = Iso8608Spec::new(Iso8608Class::C, 3);
    let (l1, r1) = Iso8608Spec {
        correlation: 1.0,
        ..base
    }
    .generate()
    .unwrap();
    assert_eq!(l1.samples(), r1.samples());
    let (l0, _) = base.generate().unwrap();
    assert_eq!(
        l0.samples(),
        l1.samples(),
        "left track independent of correlation"
    );
    // Sample correlation of the tracks near rho, spectrum kept on average.
    let rho = 0.6;
    let (l, r) = Iso8608Spec {
        correlation: rho,
        length: 500.0,
        ..base
    }
    .generate()
    .unwrap();
    let (x, y) = (l.samples(), r.samples());
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
    let corr = dot(x, y) / (dot(x, x) * dot(y, y)).sqrt();
    assert!((corr - rho).abs() < 0.15, "corr {corr}");
    let p = Periodogram::new(y, r.spacing());
    let worst = worst_band_error(&p, Iso8608Class::C, 0.011, 2.83, 200);
    assert!(worst < 0.25, "right-track band error {worst}");
}

#[test]
fn periodic_profile_is_smooth_and_wraps() {
    let (l, _) = Iso8608Spec::new(Iso8608Class::B, 1).generate().unwrap();
    let period = l.period();
    for j in 0..50 {
        let s = j as f64 * 3.7;
        assert!((l.h(s) - l.h(s + period)).abs() < 1e-12);
        assert!((l.h(s) - l.h(s - period)).abs() < 1e-12);
        let e = 1e-6;
        let fd = (l.h(s + e) - l.h(s - e)) / (2.0 * e);
        assert!((l.slope(s) - fd).abs() < 1e-5 * (1.0 + fd.abs()));
    }
    // Continuity of height and slope at the period boundary.
    let e = 1e-9;
    assert!((l.h(period - e) - l.h(0.0)).abs() < 1e-8);
    assert!((l.slope(period - e) - l.slope(e)).abs() < 1e-5);
}

#[test]
fn bad_specs_are_typed_errors_naming_the_field() {
    let base = Iso8608Spec::new(Iso8608Class::A, 0);
    let cases: [(Iso8608Spec, &str); 6] = [
        (
            Iso8608Spec {
                length: -1.0,
                ..base
            },
            "length",
        ),
        (Iso8608Spec { n_min: 0.0, ..base }, "n_min"),
        (
            Iso8608Spec {
                n_max: 0.005,
                ..base
            },
            "n_max",
        ),
        (
            Iso8608Spec {
                correlation: 1.5,
                ..base
            },
            "correlation",
        ),
        (
            Iso8608Spec {
                spacing: Some(0.0),
                ..base
            },
            "spacing",
        ),
        (
            Iso8608Spec {
                length: 1e9,
                ..base
            },
            "length",
        ),
    ];
    for (spec, field) in cases {
        match spec.generate() {
            Err(TerrainError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    // A band narrower than 1/length contains no harmonic.
    let e = Iso8608Spec {
        length: 10.0,
        n_min: 0.51,
        n_max: 0.55,
        ..base
    }
    .generate()
    .unwrap_err();
    assert!(matches!(
        e,
        TerrainError::InvalidParameter {
            field: "length",
            ..
        }
    ));
}

/// The spacing a run records (`TerrainConfig::resolved`, summary.json's `field.spacing`) is
/// the grid's, `length / n`: the automatic one, a given one rounded to divide the length, or
/// one refined to keep the Nyquist frequency above n_max; given back, it generates the same
/// tracks bit for bit and resolves to itself.
#[test]
fn the_grid_spacing_generates_the_same_tracks_again() {
    for asked in [None, Some(100.0), Some(0.0333), Some(0.07), Some(0.05)] {
        let spec = Iso8608Spec {
            spacing: asked,
            ..Iso8608Spec::new(Iso8608Class::C, 3)
        };
        let ds = spec.grid_spacing().unwrap();
        let n = (spec.length / ds).round();
        assert_eq!(n % 2.0, 0.0, "{asked:?}: an even grid");
        assert!(
            n >= 2.0 * (spec.n_max * spec.length).floor() + 2.0,
            "{asked:?}"
        );
        match asked {
            // Refined: 100 m is far above the Nyquist spacing of n_max = 2.83 cycles/m.
            Some(s) if s > 1.0 => assert!(ds < 1.0 / (2.0 * spec.n_max), "{ds}"),
            Some(s) => assert!((ds / s - 1.0).abs() < 1e-3, "{asked:?}: {ds}"),
            None => assert!((ds * 16.0 * spec.n_max - 1.0).abs() < 1e-4, "{ds}"),
        }
        let again = Iso8608Spec {
            spacing: Some(ds),
            ..spec
        };
        assert_eq!(again.grid_spacing().unwrap(), ds, "{asked:?}");
        let (l1, r1) = spec.generate().unwrap();
        let (l2, r2) = again.generate().unwrap();
        assert_eq!(l1.samples(), l2.samples(), "{asked:?}");
        assert_eq!(r1.samples(), r2.samples(), "{asked:?}");
    }
    // 0.05 divides 250 m: exactly 5 000 cells.
    let spec = Iso8608Spec {
        spacing: Some(0.05),
        ..Iso8608Spec::new(Iso8608Class::C, 0)
    };
    assert_eq!(spec.grid_spacing().unwrap(), 0.05);
}
