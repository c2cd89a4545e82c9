//! The tractor (with the given parameters) and the sower on the paper's seedbed at 2.8 m/s,
//! the field exact (not tabulated): the assembly the right-hand-side tests evaluate.

use std::sync::Arc;

use mta_models::assembly::{Assembly, AssemblyConfig};
use mta_models::params::{SowerParams, TractorParams};
use mta_models::terrain::{HeightField, PaperField};

pub fn seedbed_assembly(tractor: TractorParams) -> (Assembly, Arc<dyn HeightField>) {
    let field: Arc<dyn HeightField> =
        Arc::new(PaperField::Seedbed.two_track(tractor.track).unwrap());
    let config = AssemblyConfig {
        tractor,
        sower: Some(SowerParams::vega_8_profi()),
        speed: 2.8,
    };
    (Assembly::build(&config, Arc::clone(&field)).unwrap(), field)
}
