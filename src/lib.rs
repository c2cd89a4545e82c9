//! The `mta` command-line tool as a library: the subcommands' work, separated from argument
//! parsing so that it can be tested and reused.
#![deny(missing_docs)]

pub mod classic;
pub mod csv_out;
pub mod error;
pub mod figures;
pub mod inspect;
pub mod modes_cmd;
pub mod plot;
pub mod profile_cmd;
pub mod reproduce;
pub mod scenario_cmd;
pub mod state_file;
pub mod sweep_cmd;
