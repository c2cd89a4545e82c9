//! Measured profiles from CSV: parsing, interpolation, errors, round trip.

use mta_models::terrain::measured::read_two_track_csv;
use mta_models::terrain::{
    HeightField, LongitudinalProfile, PaperField, SampledProfile, TerrainError, TwoTrackSamples,
};
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn parse(text: &str) -> Result<TwoTrackSamples, TerrainError> {
    TwoTrackSamples::from_reader(text.as_bytes(), "mem.csv")
}

#[test]
fn reads_and_interpolates_linearly_with_constant_continuation() {
    let f = read_two_track_csv(data("terrain_ok.csv"), 1.8).unwrap();
    let l = f.left();
    assert_eq!(l.range(), (0.0, 4.0));
    assert!((l.h(0.5) - 0.01).abs() < 1e-15);
    assert!((l.h(1.75) - 0.005).abs() < 1e-15);
    assert!((l.slope(0.5) - 0.02).abs() < 1e-15);
    // Exactly on an interior station: the height is the sample, the slope
    // that of the segment to the right.
    assert_eq!(l.h(1.0), 0.02);
    assert!((l.slope(1.0) - (-0.03 / 1.5)).abs() < 1e-15);
    // Constant continuation outside the data.
    assert_eq!(l.h(-3.0), 0.0);
    assert_eq!(l.h(10.0), 0.0);
    assert_eq!(l.slope(-3.0), 0.0);
    assert_eq!(l.slope(10.0), 0.0);
    assert_eq!(f.h(0.5, 0.9), l.h(0.5));
    assert_eq!(f.h(0.5, -0.9), f.right().h(0.5));
    assert!((f.right().h(0.5) - 0.005).abs() < 1e-15);
}

#[test]
fn columns_in_any_order_spaces_comments_and_extra_columns() {
    let s = parse("# measured 2021\nright , extra, distance,left\n 1, x, 0, 2\n3,y,1,4\n").unwrap();
    assert_eq!(s.distance, vec![0.0, 1.0]);
    assert_eq!(s.left, vec![2.0, 4.0]);
    assert_eq!(s.right, vec![1.0, 3.0]);
}

#[test]
fn missing_column_names_file_and_column() {
    let e = TwoTrackSamples::read_csv(data("terrain_missing_column.csv")).unwrap_err();
    match &e {
        TerrainError::MissingColumn { path, column } => {
            assert!(path.ends_with("terrain_missing_column.csv"));
            assert_eq!(*column, "right");
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(e.to_string().contains("terrain_missing_column.csv"));
}

#[test]
fn non_numeric_cell_names_line_and_column() {
    let e = TwoTrackSamples::read_csv(data("terrain_not_a_number.csv")).unwrap_err();
    match e {
        TerrainError::NotANumber {
            path,
            line,
            column,
            index,
            value,
        } => {
            assert!(path.ends_with("terrain_not_a_number.csv"));
            assert_eq!((line, column, index, value.as_str()), (3, "left", 2, "abc"));
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn non_finite_and_empty_cells() {
    let e = parse("distance,left,right\n0,0,0\n1,0,inf\n").unwrap_err();
    assert!(matches!(
        e,
        TerrainError::NonFinite {
            line: 3,
            column: "right",
            index: 3,
            ..
        }
    ));
    let e = parse("distance,left,right\n0,0,0\n1,NaN,0\n").unwrap_err();
    assert!(matches!(
        e,
        TerrainError::NonFinite {
            line: 3,
            column: "left",
            ..
        }
    ));
    let e = parse("distance,left,right\n0,0,0\n1,,0\n").unwrap_err();
    assert!(matches!(
        e,
        TerrainError::NotANumber {
            line: 3,
            column: "left",
            ..
        }
    ));
}

#[test]
fn non_increasing_distance_is_rejected() {
    let e = TwoTrackSamples::read_csv(data("terrain_not_increasing.csv")).unwrap_err();
    match e {
        TerrainError::NotIncreasing {
            line,
            index,
            previous,
            value,
            ..
        } => {
            assert_eq!((line, index, previous, value), (4, 1, 1.0, 1.0));
        }
        other => panic!("unexpected {other:?}"),
    }
    let e = parse("distance,left,right\n1,0,0\n0.5,0,0\n").unwrap_err();
    assert!(matches!(e, TerrainError::NotIncreasing { line: 3, .. }));
}

#[test]
fn too_few_rows_and_ragged_records() {
    let e = parse("distance,left,right\n0,0,0\n").unwrap_err();
    assert!(matches!(
        e,
        TerrainError::TooFewRows {
            rows: 1,
            min: 2,
            ..
        }
    ));
    let e = parse("distance,left,right\n").unwrap_err();
    assert!(matches!(e, TerrainError::TooFewRows { rows: 0, .. }));
    let e = parse("distance,left,right\n0,0,0\n1,0\n").unwrap_err();
    match e {
        TerrainError::Csv { path, line, .. } => {
            assert_eq!(path, PathBuf::from("mem.csv"));
            assert_eq!(line, Some(3));
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn missing_file_is_an_io_error_with_the_path() {
    let e = TwoTrackSamples::read_csv("/nonexistent/terrain.csv").unwrap_err();
    assert!(
        matches!(e, TerrainError::Io { ref path, .. } if path == Path::new("/nonexistent/terrain.csv"))
    );
}

#[test]
fn write_then_read_round_trips_bit_exactly() {
    let f = PaperField::Seedbed;
    let s =
        TwoTrackSamples::sample(&f.left_profile(), &f.right_profile(), 0.0, 10.0, 0.01).unwrap();
    assert_eq!(s.distance.len(), 1001);
    assert_eq!(*s.distance.last().unwrap(), 10.0);
    let dir = std::env::temp_dir().join(format!("terrain_rt_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("profile.csv");
    s.write_csv(&path).unwrap();
    let back = TwoTrackSamples::read_csv(&path).unwrap();
    assert_eq!(back, s);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("distance,left,right\n"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sampled_profile_validation() {
    assert!(matches!(
        SampledProfile::new(vec![0.0], vec![0.0]),
        Err(TerrainError::InvalidSamples { .. })
    ));
    assert!(matches!(
        SampledProfile::new(vec![0.0, 0.0], vec![0.0, 1.0]),
        Err(TerrainError::InvalidSamples { index: 1, .. })
    ));
    assert!(matches!(
        TwoTrackSamples::sample(
            &SampledProfile::new(vec![0.0, 1.0], vec![0.0, 1.0]).unwrap(),
            &SampledProfile::new(vec![0.0, 1.0], vec![0.0, 1.0]).unwrap(),
            0.0,
            1.0,
            0.0
        ),
        Err(TerrainError::InvalidParameter { field: "step", .. })
    ));
}
