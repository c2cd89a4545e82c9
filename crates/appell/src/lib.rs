//! Gibbs–Appell multibody dynamics (work in progress; see the crate guide once written).
#![deny(missing_docs)]

pub mod integrate;
