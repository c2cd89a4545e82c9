//! Evaluating height fields does not allocate.

use mta_models::terrain::{HeightField, Iso8608Class, Iso8608Spec, PaperField, TerrainConfig};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    // Per thread, so that the test harness's own threads are not counted; const-initialised,
    // so that reading it inside the allocator never allocates.
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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
    let before = ALLOCS.with(Cell::get);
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
    let after = ALLOCS.with(Cell::get);
    assert!(acc.is_finite());
    assert_eq!(after, before, "height-field evaluation allocated");
}
