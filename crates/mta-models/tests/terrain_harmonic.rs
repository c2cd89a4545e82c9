//! Spatial harmonic profiles: eq. (20) in space and the delay of eq. (7).

use mta_models::terrain::stats::{Periodogram, time_series};
use mta_models::terrain::{
    HarmonicProfile, HeightField, LongitudinalProfile, SpatialHarmonic, TerrainError, TimeHarmonic,
    TwoTrack,
};

const V0: f64 = 2.8;

fn field() -> TwoTrack<HarmonicProfile> {
    let left = HarmonicProfile::from_time_harmonics(
        0.01,
        &[
            TimeHarmonic {
                amplitude: 0.03,
                frequency: 1.5,
                phase: 0.3,
            },
            TimeHarmonic {
                amplitude: 0.004,
                frequency: 15.6,
                phase: 1.1,
            },
        ],
        V0,
    )
    .unwrap();
    let right = HarmonicProfile::from_time_harmonics(
        0.0,
        &[TimeHarmonic {
            amplitude: 0.02,
            frequency: 4.0,
            phase: -0.7,
        }],
        V0,
    )
    .unwrap();
    TwoTrack::new(left, right, 1.86).unwrap()
}

#[test]
fn time_harmonics_become_spatial_with_n_equal_f_over_v() {
    let f = field();
    let hs = f.left().harmonics();
    assert!((hs[0].wavenumber - 1.5 / V0).abs() < 1e-15);
    assert!((hs[1].wavenumber - 15.6 / V0).abs() < 1e-15);
    // Crossed from s = 0 at the nominal speed, the profile reproduces h(t).
    for j in 0..200 {
        let t = j as f64 * 0.0137;
        let ht = 0.01
            + 0.03 * (std::f64::consts::TAU * 1.5 * t + 0.3).sin()
            + 0.004 * (std::f64::consts::TAU * 15.6 * t + 1.1).sin();
        assert!((f.left().h(V0 * t) - ht).abs() < 1e-12);
    }
    let back = f.left().time_harmonics(V0);
    assert!((back[1].frequency - 15.6).abs() < 1e-12);
}

#[test]
fn rear_wheel_sees_front_signal_delayed_by_l_over_v() {
    let f = field();
    let l = 2.86; // wheelbase
    let x0 = 3.0; // front axle position at t = 0
    for &v in &[1.0, 2.8, 4.5] {
        let dt_delay = l / v;
        for &y in &[0.93, -0.93] {
            for j in 0..500 {
                let t = dt_delay + j as f64 * 0.01;
                let x_front = x0 + v * t;
                let rear = f.h(x_front - l, y);
                let front_delayed = f.h(x0 + v * (t - dt_delay), y);
                assert!((rear - front_delayed).abs() < 1e-12, "v={v} y={y} t={t}");
            }
        }
    }
}

#[test]
fn frequencies_scale_with_speed() {
    let f = field();
    let (dt, n) = (0.005, 20_000); // 100 s record, 0.01 Hz bins
    for &v in &[1.4, 2.8, 5.6] {
        let s = time_series(f.left(), 0.0, v, dt, n);
        let p = Periodogram::new(&s, dt);
        for &(f0, a0) in &[(1.5, 0.03), (15.6, 0.004)] {
            let expect = f0 * v / V0;
            let (fp, ap) = p.peak_in(expect * 0.8, expect * 1.2).unwrap();
            assert!((fp - expect).abs() <= 0.011, "v={v}: peak {fp} vs {expect}");
            assert!((ap / a0 - 1.0).abs() < 0.02, "amplitude {ap} vs {a0}");
        }
    }
}

#[test]
fn slope_matches_finite_difference() {
    let f = field();
    let e = 1e-6;
    for j in 0..100 {
        let s = -5.0 + j as f64 * 0.173;
        let fd = (f.left().h(s + e) - f.left().h(s - e)) / (2.0 * e);
        assert!((f.left().slope(s) - fd).abs() < 1e-6);
    }
}

#[test]
fn advanced_profile_is_a_shift() {
    let f = field();
    let shifted = f.left().advanced_by(0.77);
    for j in 0..50 {
        let s = j as f64 * 0.31;
        assert!((shifted.h(s) - f.left().h(s + 0.77)).abs() < 1e-12);
    }
    assert!((shifted.variance() - f.left().variance()).abs() < 1e-18);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let th = [TimeHarmonic {
        amplitude: 0.01,
        frequency: 1.0,
        phase: 0.0,
    }];
    let e = HarmonicProfile::from_time_harmonics(0.0, &th, 0.0).unwrap_err();
    assert!(matches!(
        e,
        TerrainError::InvalidParameter {
            field: "v_nominal",
            ..
        }
    ));
    let bad = [TimeHarmonic {
        amplitude: 0.01,
        frequency: f64::NAN,
        phase: 0.0,
    }];
    let e = HarmonicProfile::from_time_harmonics(0.0, &bad, 2.8).unwrap_err();
    assert!(matches!(
        e,
        TerrainError::InvalidParameter {
            field: "frequency",
            ..
        }
    ));
    let e = HarmonicProfile::new(
        0.0,
        vec![SpatialHarmonic {
            amplitude: f64::INFINITY,
            wavenumber: 1.0,
            phase: 0.0,
        }],
    )
    .unwrap_err();
    assert!(matches!(
        e,
        TerrainError::InvalidParameter {
            field: "amplitude",
            ..
        }
    ));
}
