//! Flat ground and the lateral rule of two-track fields.

use mta_models::terrain::{
    ConstantProfile, Flat, HarmonicProfile, HeightField, SpatialHarmonic, TerrainError, TwoTrack,
};

fn tracks() -> TwoTrack<HarmonicProfile> {
    let l = HarmonicProfile::new(
        0.05,
        vec![SpatialHarmonic {
            amplitude: 0.02,
            wavenumber: 0.5,
            phase: 0.2,
        }],
    )
    .unwrap();
    let r = HarmonicProfile::new(
        -0.01,
        vec![SpatialHarmonic {
            amplitude: 0.03,
            wavenumber: 0.8,
            phase: 1.0,
        }],
    )
    .unwrap();
    TwoTrack::new(l, r, 2.0)
        .unwrap()
        .with_centre_y(0.5)
        .unwrap()
}

#[test]
fn flat_is_flat() {
    let f = Flat::new(0.3);
    assert_eq!(f.h(12.0, -4.0), 0.3);
    assert_eq!(f.gradient(1.0, 2.0), (0.0, 0.0));
    let n = f.normal(0.0, 0.0);
    assert_eq!((n.x, n.y, n.z), (0.0, 0.0, 1.0));
}

#[test]
fn each_track_line_reproduces_its_profile_and_outside_is_constant() {
    use mta_models::terrain::LongitudinalProfile;
    let f = tracks();
    for j in 0..40 {
        let x = j as f64 * 0.37;
        let (hl, hr) = (f.left().h(x), f.right().h(x));
        assert_eq!(f.h(x, 1.5), hl); // y_c + b/2
        assert_eq!(f.h(x, -0.5), hr); // y_c - b/2
        assert_eq!(f.h(x, 7.0), hl);
        assert_eq!(f.h(x, -9.0), hr);
        // Midway: the mean of both.
        assert!((f.h(x, 0.5) - 0.5 * (hl + hr)).abs() < 1e-15);
        assert_eq!(f.gradient(x, 1.5).1, 0.0);
        assert_eq!(f.gradient(x, 3.0).1, 0.0);
        assert!((f.gradient(x, 1.5).0 - f.left().slope(x)).abs() < 1e-15);
    }
}

#[test]
fn gradient_matches_finite_differences_and_is_continuous() {
    let f = tracks();
    let e = 1e-6;
    for i in 0..30 {
        for j in 0..41 {
            let x = -3.0 + i as f64 * 0.41;
            let y = -2.0 + j as f64 * 0.125;
            let (gx, gy) = f.gradient(x, y);
            let fx = (f.h(x + e, y) - f.h(x - e, y)) / (2.0 * e);
            let fy = (f.h(x, y + e) - f.h(x, y - e)) / (2.0 * e);
            assert!((gx - fx).abs() < 1e-6, "x={x} y={y}");
            assert!((gy - fy).abs() < 1e-6, "x={x} y={y}");
            let (h2, g2) = f.h_and_gradient(x, y);
            assert_eq!(h2, f.h(x, y));
            assert_eq!(g2, (gx, gy));
        }
        // Lateral slope tends to zero at the track lines from inside.
        let x = i as f64;
        assert!(f.gradient(x, 1.5 - 1e-9).1.abs() < 1e-8);
        assert!(f.gradient(x, -0.5 + 1e-9).1.abs() < 1e-8);
    }
}

#[test]
fn normals_are_unit_and_upward() {
    let f = tracks();
    for j in 0..20 {
        let n = f.normal(j as f64 * 0.5, 0.1 * j as f64 - 1.0);
        assert!((n.norm() - 1.0).abs() < 1e-14);
        assert!(n.z > 0.0);
    }
}

#[test]
fn origin_moves_the_profile_and_boxing_works() {
    let f = tracks().with_origin_x(10.0).unwrap();
    let g = tracks();
    assert_eq!(f.h(12.5, 0.0), g.h(2.5, 0.0));
    let boxed: Box<dyn HeightField> = Box::new(f);
    assert_eq!(boxed.h(12.5, 0.0), g.h(2.5, 0.0));
    let c = TwoTrack::new(
        ConstantProfile { height: 1.0 },
        ConstantProfile { height: 0.0 },
        1.0,
    )
    .unwrap();
    assert_eq!(c.h(0.0, 5.0), 1.0);
}

#[test]
fn bad_track_is_rejected() {
    for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e =
            TwoTrack::new(ConstantProfile::default(), ConstantProfile::default(), t).unwrap_err();
        assert!(matches!(
            e,
            TerrainError::InvalidParameter { field: "track", .. }
        ));
    }
}
