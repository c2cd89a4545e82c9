//! Terrain: the bearing surface the wheels roll on.
//!
//! Every wheel of the machine-tractor assembly — the tractor's four and the
//! sower's two — asks a [`HeightField`] for the ground height $h(x, y)$ and
//! slope $(\partial h/\partial x, \partial h/\partial y)$ at its own contact
//! point (world frame: X forward, Y left, Z up, metres).
//!
//! # Building blocks
//!
//! * [`Flat`]: constant height.
//! * [`TwoTrack`]: a left and a right [`LongitudinalProfile`] $h_l(s)$,
//!   $h_r(s)$ on two track lines, C¹-blended in between and continued
//!   outside.
//! * Profiles: [`HarmonicProfile`] (sums of sines, the paper's eq. (20)
//!   in space), [`SampledProfile`] (measured, linear interpolation, e.g. from
//!   CSV via [`TwoTrackSamples`]), [`PeriodicSampledProfile`] (random
//!   [`iso8608`] tracks), [`TabulatedProfile`] (an expensive smooth profile sampled once
//!   on a fine grid over the stretch a run covers, with a stated error bound).
//! * [`PaperField`]: the paper's two fields (Sec. 5.1) with their
//!   statistics.
//! * [`TerrainConfig`]: a serde configuration naming the kind (`flat`,
//!   `paper-seedbed`, `paper-ploughed`, `iso8608`, `csv`) and building a
//!   `Box<dyn HeightField>`.
//!
//! # Time series become spatial profiles
//!
//! The paper gives each wheel a time series (eq. (20))
//! $$h_{ij}(t) = \sum_{k} A_{ijk}\sin(\omega_{ijk} t + \varphi_{ijk}),$$
//! and lets the rear wheels see the front wheels' series delayed by
//! $\Delta t = l/v$ (eq. (7)). Here a harmonic of frequency $f_k$ observed at
//! the nominal speed $v_0$ becomes a spatial harmonic of $n_k = f_k/v_0$
//! cycles per metre, $h(s) = \sum_k A_k \sin(2\pi n_k s + \varphi_k)$. A
//! wheel at $x(t)$ sees $h(x(t))$: at speed $v$ the frequencies become
//! $n_k v$, and a rear wheel $l$ behind sees the same signal $l/v$ later.
//! (The paper prints the rear-wheel series as $h_l(t + \Delta t)$; read with
//! the time origin at the rear axle's crossing, that is the same statement:
//! the rear wheel meets each bump $\Delta t$ after the front wheel.)
//!
//! # Example
//!
//! ```
//! use mta_models::terrain::{HeightField, PaperField, TerrainConfig};
//!
//! // The seedbed with tracks 1.86 m apart.
//! let ground = PaperField::Seedbed.two_track(1.86).unwrap();
//! // The left wheels at speed v, the rear one l behind the front one: heights in time.
//! let (x0, l, v) = (10.0, 2.86, 2.8);
//! let front = |t: f64| ground.h(x0 + v * t, 0.93);
//! let rear = |t: f64| ground.h(x0 - l + v * t, 0.93);
//! let t = 1.3;
//! // The rear wheel sees what the front one saw, l/v seconds later (eq. (7)) ...
//! assert!((rear(t + l / v) - front(t)).abs() < 1e-12);
//! // ... and at the same instant a different height.
//! assert!((rear(t) - front(t)).abs() > 1e-3);
//!
//! // Statistics close to the paper's (range 0.115 m, median 0.0252 m, std 0.025 m).
//! let st = PaperField::Seedbed.statistics().left;
//! assert!((st.std / 0.025 - 1.0).abs() < 0.05);
//!
//! // The same from a configuration (e.g. JSON or TOML).
//! let cfg: TerrainConfig =
//!     serde_json::from_str(r#"{"kind": "iso8608", "class": "C", "seed": 1}"#).unwrap();
//! let field = cfg.build().unwrap();
//! let n = field.normal(3.0, -0.93);
//! assert!((n.norm() - 1.0).abs() < 1e-12 && n.z > 0.0);
//! ```
//!
//! # References
//!
//! * ISO 8608:2016, *Mechanical vibration — Road surface profiles —
//!   Reporting of measured data* (classes, $G_d(n_0)$, $n_0 = 0.1$
//!   cycles/m, $w = 2$).
//! * Galych, Antoshchenkov et al., Eastern-European Journal of Enterprise
//!   Technologies, 2021 (DOI 10.15587/1729-4061.2021.225117): eqs. (7),
//!   (20), Sec. 5.1.

mod config;
mod error;
mod flat;
mod harmonic;
mod height_field;
pub mod iso8608;
pub mod measured;
pub mod paper_fields;
mod profile;
mod sampled;
pub mod segment;
pub mod stats;
mod tabulated;
mod two_track;

pub use config::{DEFAULT_TRACK, TerrainConfig};
pub use error::TerrainError;
pub use flat::Flat;
pub use harmonic::{HarmonicProfile, SpatialHarmonic, TimeHarmonic};
pub use height_field::HeightField;
pub use iso8608::{Iso8608Class, Iso8608Spec};
pub use measured::TwoTrackSamples;
pub use paper_fields::{FieldHarmonic, FieldStatistics, FieldTargets, PaperField};
pub use profile::{ConstantProfile, LongitudinalProfile};
pub use sampled::{PeriodicSampledProfile, SampledProfile};
pub use stats::{Periodogram, ProfileStats};
pub use tabulated::{MAX_TABLE_NODES, TabulatedProfile};
pub use two_track::TwoTrack;
