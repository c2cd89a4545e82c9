//! Machine-tractor assembly models on the `appell` core (work in progress).
#![deny(missing_docs)]

pub mod ride;
pub mod terrain;
