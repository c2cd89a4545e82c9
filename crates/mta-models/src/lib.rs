//! Machine-tractor assembly models on the [`appell`] multibody core: the articulated tractor
//! KhTZ-242K, the trailed sower Vega-8 Profi, the wheel and tyre, the field surface, the soil,
//! the drive, and the ride analysis of the results.
//!
//! The crate turns the description of Galych, Antoshchenkov et al. (EEJET 2021, DOI
//! 10.15587/1729-4061.2021.225117) into an [`appell::Model`]: two half-frames on a driven
//! articulation hinge and an oscillation pin, four wheels on tyres, optionally the sower on a
//! pin hitch with two support wheels and soil on its openers, nonholonomic no-side-slip
//! conditions at the axles, and a speed governor. Every preset value carries its source. The
//! models, their parameters and their provenance are described in `docs/models.md` of the
//! repository; the reproduction of the paper's figures 9–13 in `docs/reproduction.md`.
//!
//! # Quick start
//!
//! The tractor with the sower, from the presets, on the paper's field after ploughing at
//! 2.8 m/s: one second of motion, then the tractor's roll read from the output columns.
//!
//! ```
//! use std::ops::ControlFlow;
//! use std::sync::Arc;
//!
//! use mta_models::assembly::{Assembly, AssemblyConfig};
//! use mta_models::params::{SowerParams, TractorParams};
//! use mta_models::run::{RunOptions, run};
//! use mta_models::terrain::{HeightField, PaperField};
//! use mta_models::output;
//!
//! let tractor = TractorParams::khtz_242k();
//! let field: Arc<dyn HeightField> = Arc::new(PaperField::Ploughed.two_track(tractor.track)?);
//! let config = AssemblyConfig { tractor, sower: Some(SowerParams::vega_8_profi()), speed: 2.8 };
//! let assembly = Assembly::build(&config, Arc::clone(&field))?;
//! let start = assembly.initial_state(&*field)?; // standing on the field, rolling at 2.8 m/s
//!
//! // Output columns: `t`, then `front.x`, …, `sower.az`, `wheel.fl.omega`, … (see `output`).
//! let columns = output::columns(&assembly);
//! let roll = columns.iter().position(|c| c == "tractor.roll").unwrap() - 1; // rows omit `t`
//! let options = RunOptions { duration: 1.0, sample_rate: 100.0, ..RunOptions::default() };
//! let mut rolls = Vec::new();
//! run(&assembly, &start, &options, |_t, row| {
//!     rolls.push(row[roll]);
//!     ControlFlow::Continue(())
//! })?;
//! assert_eq!(rolls.len(), 101);
//! assert!(rolls.iter().all(|r| r.abs() < 0.2)); // rad
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The same run from a scenario file is `mta simulate scenarios/assembly-ploughed.toml` (see
//! [`scenario`]); the whole reproduction of the paper's figures is `mta reproduce`.
//!
//! # Concepts and modules
//!
//! | module | what it holds |
//! |---|---|
//! | [`params`] | [`TractorParams`](params::TractorParams), [`SowerParams`](params::SowerParams) and the presets [`khtz_242k`](params::TractorParams::khtz_242k), [`vega_8_profi`](params::SowerParams::vega_8_profi); geometry in one design frame ($x$ forward, $y$ left, $z$ up); the source of every preset value in [`PROVENANCE`](params::PROVENANCE) |
//! | [`tyre`] | the wheel on its tyre as an [`appell::ForceElement`]: radial spring-damper with lift-off, contact-patch averaging, rolling resistance (2)–(4), the skid polynomial (6), optionally the Magic Formula for side forces (Pacejka 2012) |
//! | [`terrain`] | the [`HeightField`](terrain::HeightField) trait ($h(x, y)$ and its gradient), the paper's fields ([`PaperField`](terrain::PaperField)), ISO 8608 random profiles, measured CSV profiles, two-track fields, profile statistics |
//! | [`soil`] | the soil's reaction on the sower's openers (vertical spring-damper on the depth, draft) |
//! | [`drive`] | the speed governor: wheel torques that hold the working speed, with the reaction on the half-frames |
//! | [`assembly`] | [`Assembly::build`](assembly::Assembly::build): the `appell` model of the tractor (and sower) on a field, and its [initial state](assembly::Assembly::initial_state) |
//! | [`output`] | the time-history columns (positions, angles, velocities, accelerations of each body; spin, dynamic radius, forces and slip of each wheel) and their values at one sample |
//! | [`run`] | [`run`](run::run): simulating an assembly with [`RunOptions`](run::RunOptions), one output row per sample |
//! | [`scenario`] | TOML scenario files: presets plus overrides, validated with the key and the file of each error, resolved to an assembly, a field and run options |
//! | [`modes`] | small-oscillation modes about the static equilibrium at rest: equilibrium, linearisation by central differences, eigen-modes with their shapes |
//! | [`ride`] | ride analysis of the signals: Welch PSD, peaks, oscillation period and amplitude, ISO 2631-1 frequency weighting and exposure |
//!
//! Units are SI (m, kg, s, rad, N); angles of the body frames are Cardan angles
//! $R = R_z(\gamma) R_y(\beta) R_x(\alpha)$ (roll α, pitch β, yaw γ). World frame: $X$ forward
//! along the field, $Y$ left, $Z$ up.
//!
//! # Allocation
//!
//! Building an assembly, a field or a scenario allocates; evaluating the model does not: the
//! tyres, the soil, the governor and the height fields allocate nothing per right-hand side
//! (`tests/assembly_alloc.rs`, `tests/terrain_alloc.rs`), so a run allocates only for its
//! output. The ride analysis works on whole signals and allocates its results.
//!
//! # References
//!
//! * I. Galych, R. Antoshchenkov, V. Antoshchenkov et al., Estimating the dynamics of a
//!   machine-tractor assembly considering the effect of the supporting surface profile,
//!   *Eastern-European Journal of Enterprise Technologies* 1/7 (109), 2021,
//!   DOI [10.15587/1729-4061.2021.225117](https://doi.org/10.15587/1729-4061.2021.225117)
//!   (CC BY 4.0).
//! * H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., Butterworth-Heinemann, 2012 (the
//!   Magic Formula).
//! * ISO 8608:2016, Mechanical vibration — Road surface profiles — Reporting of measured data
//!   (the random field classes).
//! * ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
//!   whole-body vibration — Part 1: General requirements (frequency weighting, exposure).
//! * P. D. Welch, The use of fast Fourier transform for the estimation of power spectra,
//!   *IEEE Trans. Audio Electroacoust.* 15 (1967) 70–73.
//! * R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer, 2008; P. Appell (1899) and
//!   G. A. Maggi (1896): the equations of the `appell` core.
#![deny(missing_docs)]

pub mod assembly;
pub mod drive;
mod frames;
mod math;
pub mod modes;
mod number_text;
pub mod output;
pub mod params;
pub mod ride;
pub mod run;
pub mod scenario;
pub mod soil;
pub mod terrain;
pub mod tyre;
