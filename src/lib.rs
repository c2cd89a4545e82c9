//! The `mta` command-line tool as a library: the subcommands' work, separated from argument
//! parsing so that it can be tested and reused.
//!
//! `mta` (the binary in `src/main.rs`) runs the workspace's models: `mta inspect` (the
//! dynamics of a URDF tree at one state, as JSON), `mta simulate` (a URDF tree under gravity,
//! or a scenario file of the machine-tractor assembly, to CSV), `mta reproduce` (the paper's
//! figures 9–13 with a report), and the examples of the classical nonholonomic systems. The
//! modules below hold that work; the dynamics itself is in [`appell`] and the models in
//! [`mta_models`].
//!
//! # Quick start
//!
//! The Chaplygin sleigh of [`classic`], in the speeds of the SymPy reference
//! (`u1` forward speed of the centre of mass, `u3` yaw rate), for ten seconds: the
//! constraint holds to rounding, and the sleigh ends moving straight ahead.
//!
//! ```
//! use appell::simulation::SimOptions;
//! use mta::classic::chaplygin_sleigh;
//!
//! let sleigh = chaplygin_sleigh(1.5, 0.2, 0.3)?; // m, Izz, knife edge 0.3 m behind the CoM
//! assert_eq!(sleigh.header(), "t,x,y,theta,u1,u2,u3,energy");
//! let mut last = Vec::new();
//! let worst = sleigh.run(&[0.0; 3], &[0.5, 2.0], 10.0, &SimOptions::default(), |_t, row| {
//!     last = row.to_vec();
//! })?;
//! assert!(worst < 1e-12); // max |A u - b| over the run
//! let (u1, u3) = (last[3], last[5]);
//! assert!(u1 > 0.0 && u3.abs() < 0.05 * u1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Modules
//!
//! | module | what it does |
//! |---|---|
//! | [`inspect`] | `mta inspect`: mass matrix, bias, gravity, forward dynamics, energy and every link's $W_C$, $W_\omega$ at one state, in the JSON of the Pinocchio fixtures |
//! | [`state_file`] | the state file of `mta inspect` and `mta simulate` (values keyed by joint name) |
//! | [`csv_out`] | streaming CSV of a simulation, shortest round-trip numbers, a flush per row |
//! | [`scenario_cmd`] | `mta simulate SCENARIO.toml`: a scenario of the assembly to `timeseries.csv` and `summary.json` |
//! | [`sweep_cmd`] | `mta sweep`: the cartesian product of parameter lists, in parallel, resumable, to `summary.csv` |
//! | [`modes_cmd`] | `mta modes`: natural frequencies, damping ratios and mode shapes of a scenario's assembly |
//! | [`profile_cmd`] | `mta profile`: ground profiles generated to CSV or analysed (statistics, PSD, ISO 8608 class) |
//! | [`classic`] | the rolling disc, the Chaplygin sleigh and the articulated cart in the conventions of the SymPy references |
//! | [`reproduce`], [`figures`], [`plot`] | `mta reproduce`: the runs, metrics, CSVs, pictures and report of the paper's figures 9–13 |
//! | [`error`] | one readable line per failure, naming the file and the culprit |
//! | [`interrupt`] | SIGINT/SIGTERM as a flag checked at every sample: nothing written is lost, exit status 130 |
//! | [`progress`] | progress bars on stderr, only on a terminal and without `--quiet` |
//!
//! See `README.md` of the repository for the commands and `docs/` for the theory, the models,
//! the validation and the reproduction.
#![deny(missing_docs)]

pub mod classic;
pub mod csv_out;
pub mod error;
pub mod figures;
pub mod inspect;
pub mod interrupt;
pub mod modes_cmd;
pub mod plot;
pub mod profile_cmd;
pub mod progress;
pub mod reproduce;
pub mod scenario_cmd;
pub mod state_file;
pub mod sweep_cmd;
pub mod urdf_cmd;
