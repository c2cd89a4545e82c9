//! Machine-tractor assembly models on the `appell` core: the articulated tractor KhTZ-242K,
//! the trailed sower Vega-8 Profi, the wheel and tyre, the field surface, the soil, the drive,
//! and the ride analysis of the results.
#![deny(missing_docs)]

pub mod assembly;
pub mod drive;
pub mod modes;
pub mod output;
pub mod params;
pub mod ride;
pub mod run;
pub mod scenario;
pub mod soil;
pub mod terrain;
pub mod tyre;
