//! Evaluating height fields does not allocate.

use mta_models::terrain::{HeightField, Iso8608Class, Iso8608Spec, PaperField, TerrainConfig};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;

#[test]
fn evaluation_is_allocation_free() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/terrain_ok.csv");
    let fields: Vec<Box<dyn HeightField>> = vec![
        TerrainConfig::Flat { height: 0.1 }.build().unwrap(),
        Box::new(PaperField::Ploughed.two_track(1.86).unwrap()),
        Box::new(PaperField::Seedbed.two_track(1.86).unwrap()),
        Box::new(
            Iso8608Spec::new(Iso8608Class::C, 1)
                .two_track(1.86)
                .unwrap(),
        ),
        Box::new(mta_models::terrain::measured::read_two_track_csv(path, 1.86).unwrap()),
    ];
    let before = counting_alloc::allocations();
    let mut acc = 0.0;
    for f in &fields {
        for j in 0..1000 {
            let (x, y) = (j as f64 * 0.07 - 5.0, (j % 13) as f64 * 0.3 - 2.0);
            acc += f.h(x, y);
            let (gx, gy) = f.gradient(x, y);
            let (h, _) = f.h_and_gradient(x, y);
            acc += gx + gy + h + f.normal(x, y).z;
        }
    }
    let after = counting_alloc::allocations();
    assert!(acc.is_finite());
    assert_eq!(after, before, "height-field evaluation allocated");
}
