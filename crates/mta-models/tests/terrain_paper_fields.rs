//! The paper's two fields: statistics within 5 % and harmonics where stated.

use mta_models::terrain::paper_fields::{NOMINAL_SPEED, PERIOD, STATS_LENGTH};
use mta_models::terrain::stats::{Periodogram, time_series};
use mta_models::terrain::{HeightField, LongitudinalProfile, PaperField, ProfileStats};

fn check(field: PaperField, st: &ProfileStats, what: &str) {
    let t = field.targets();
    for (name, got, want) in [
        ("range", st.range, t.range),
        ("median", st.median, t.median),
        ("std", st.std, t.std),
    ] {
        let rel = got / want - 1.0;
        assert!(
            rel.abs() < 0.05,
            "{} {what} {name}: {got:.5} vs {want:.5} ({:+.2} %)",
            field.name(),
            100.0 * rel
        );
    }
}

#[test]
fn statistics_within_5_percent_over_the_first_56_m() {
    for field in PaperField::ALL {
        let st = field.statistics();
        check(field, &st.left, "left");
        check(field, &st.right, "right");
        // Both tracks are statistically alike.
        assert!((st.left.std / st.right.std - 1.0).abs() < 0.01);
        assert!((st.left.range / st.right.range - 1.0).abs() < 0.01);
        println!(
            "{}: left {:?}\n  right {:?}",
            field.name(),
            st.left,
            st.right
        );
    }
}

#[test]
fn statistics_within_5_percent_over_a_whole_period() {
    for field in PaperField::ALL {
        let st = field.statistics_over(0.0, PERIOD).unwrap();
        check(field, &st.left, "left/period");
        check(field, &st.right, "right/period");
    }
}

#[test]
fn field_is_periodic_with_280_m() {
    for field in PaperField::ALL {
        let p = field.left_profile();
        for j in 0..100 {
            let s = j as f64 * 1.37;
            assert!((p.h(s) - p.h(s + PERIOD)).abs() < 1e-9);
        }
    }
}

#[test]
fn stated_harmonics_are_peaks_at_their_frequencies_at_2_8_m_s() {
    let (dt, n) = (1.0 / 256.0, 5120); // 20 s record at 2.8 m/s = 56 m
    assert!((n as f64 * dt * NOMINAL_SPEED - STATS_LENGTH).abs() < 1e-9);
    for field in PaperField::ALL {
        for track in [field.left_profile(), field.right_profile()] {
            let series = time_series(&track, 0.0, NOMINAL_SPEED, dt, n);
            let p = Periodogram::new(&series, dt);
            assert!((p.resolution() - 0.05).abs() < 1e-12);
            for h in field.harmonics() {
                let (fp, ap) = p.peak_in(h.frequency - 0.2, h.frequency + 0.2).unwrap();
                if h.stated {
                    assert!(
                        (fp - h.frequency).abs() <= 0.1,
                        "{}: peak {fp} Hz vs stated {} Hz",
                        field.name(),
                        h.frequency
                    );
                    assert!((ap / h.amplitude - 1.0).abs() < 0.05, "amplitude {ap}");
                } else if h.frequency > 1.0 {
                    // Added harmonics are weaker than every stated one.
                    let weakest = field
                        .harmonics()
                        .iter()
                        .filter(|k| k.stated)
                        .map(|k| k.amplitude)
                        .fold(f64::INFINITY, f64::min);
                    assert!(ap < weakest, "added {} Hz too strong: {ap}", h.frequency);
                }
            }
            // Above the long-wave undulation the two stated harmonics are
            // the two strongest peaks.
            let mut bins: Vec<(f64, f64)> = p
                .frequency
                .iter()
                .copied()
                .zip(p.amplitude.iter().copied())
                .filter(|(f, _)| *f > 0.5)
                .collect();
            bins.sort_by(|a, b| b.1.total_cmp(&a.1));
            let stated: Vec<f64> = field
                .harmonics()
                .iter()
                .filter(|k| k.stated)
                .map(|k| k.frequency)
                .collect();
            for (f, _) in &bins[..2] {
                assert!(stated.iter().any(|s| (s - f).abs() <= 0.1), "{f} Hz");
            }
        }
    }
}

#[test]
fn added_harmonics_are_documented_and_few() {
    for field in PaperField::ALL {
        let added: Vec<f64> = field
            .harmonics()
            .iter()
            .filter(|k| !k.stated)
            .map(|k| k.frequency)
            .collect();
        assert_eq!(added, vec![0.05, 15.9, 23.44]);
        assert_eq!(field.harmonics().iter().filter(|k| k.stated).count(), 2);
    }
    let t = PaperField::Ploughed.harmonics();
    assert_eq!((t[0].amplitude, t[0].frequency), (0.03, 1.5));
    assert_eq!((t[1].amplitude, t[1].frequency), (0.004, 15.6));
    let t = PaperField::Seedbed.harmonics();
    assert_eq!((t[0].amplitude, t[0].frequency), (0.02, 12.7));
    assert_eq!((t[1].amplitude, t[1].frequency), (0.004, 24.8));
}

#[test]
fn dominant_harmonic_is_in_antiphase_across_tracks() {
    for field in PaperField::ALL {
        let f0 = field.harmonics()[0].frequency;
        let n0 = f0 / NOMINAL_SPEED;
        let l = field.left_profile();
        let r = field.right_profile();
        let dphi = r.harmonics()[0].phase - l.harmonics()[0].phase;
        let c = dphi.cos();
        assert!((c + 1.0).abs() < 1e-9, "{}: cos dphi = {c}", field.name());
        assert!((field.right_shift() * n0 - 0.5).abs() < 1e-12);
    }
}

#[test]
fn two_track_field_puts_tracks_at_half_track() {
    let g = PaperField::Ploughed.two_track(1.86).unwrap();
    let l = PaperField::Ploughed.left_profile();
    let r = PaperField::Ploughed.right_profile();
    assert_eq!(g.h(5.0, 0.93), l.h(5.0));
    assert_eq!(g.h(5.0, -0.93), r.h(5.0));
}
