//! `mta urdf SCENARIO.toml [--set KEY=VALUE]... [--one-dof] [--out FILE.urdf]`: the kinematic
//! tree of the scenario's assembly (bodies, joints, masses, placements) as URDF, for viewers
//! and other dynamics libraries ([`appell::urdf::write_urdf`]).
//!
//! Only the tree is written: the constraints (driven articulation, no-side-slip axles, rolling
//! sower wheels, driveline lock), the tyres, the soil and the governor have no URDF form. The
//! front half-frame's free joint and the sower's ball hitch are written as `floating` and
//! `spherical` joints (the latter an extension that urdfdom does not read), or with
//! `--one-dof` as chains of one-DOF joints named after the coordinates, with the revolute
//! joints bounded at ±π (the form Pinocchio's fixed-base tools read). Each body with mass is
//! drawn as its inertia-equivalent box (`<visual>`; `--no-visuals` leaves them out): the model
//! has no other geometry. Without `--out` the file goes to standard output; with it, it is
//! written whole (a temporary file and a rename).

use std::path::PathBuf;
use std::sync::Arc;

use appell::urdf::{UrdfExport, write_urdf};
use mta_models::assembly::Assembly;
use mta_models::terrain::Flat;

use crate::error::CliError;

/// Arguments of `mta urdf`.
#[derive(Clone, Debug, clap::Args)]
pub struct UrdfArgs {
    /// The scenario file (`.toml`, see docs/models.md "Scenario files").
    pub scenario: PathBuf,
    /// Scenario override `path.to.key=value` (repeatable), as for `mta simulate`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Free and ball joints as chains of one-DOF joints, revolute joints bounded at ±π
    /// (for urdfdom and Pinocchio).
    #[arg(long = "one-dof")]
    pub one_dof: bool,
    /// Leave out the `<visual>` boxes (by default each body with mass is drawn as its
    /// inertia-equivalent box, so that a URDF viewer shows the mass distribution).
    #[arg(long = "no-visuals")]
    pub no_visuals: bool,
    /// Output file (default: standard output).
    #[arg(long, value_name = "FILE.urdf")]
    pub out: Option<PathBuf>,
    /// Nothing on stderr but errors (the command prints nothing else there).
    #[arg(long, short)]
    pub quiet: bool,
}

/// The URDF text of the scenario's assembly tree.
pub fn urdf_text(args: &UrdfArgs) -> Result<String, CliError> {
    let scenario = crate::scenario_cmd::load_scenario_only(
        &args.scenario,
        &args.set,
        "unknown model file type (urdf expects a scenario .toml)",
    )?;
    let path = args.scenario.clone();
    // The tree does not depend on the field (the tyres and soil that sample it are not written).
    let assembly = Assembly::build(&scenario.assembly_config(), Arc::new(Flat::new(0.0))).map_err(
        |source| CliError::Model {
            path: path.clone(),
            source,
        },
    )?;
    let name = if scenario.sower.is_some() {
        "khtz_242k_vega_8_profi"
    } else {
        "khtz_242k"
    };
    let mut options = UrdfExport::default()
        .with_robot_name(name)
        .with_inertia_boxes(!args.no_visuals);
    if args.one_dof {
        options = options
            .with_one_dof_joints(true)
            .with_revolute_limit(Some(std::f64::consts::PI));
    }
    write_urdf(&assembly.model, &options).map_err(|source| CliError::Urdf { path, source })
}

/// Runs `mta urdf`.
pub fn run(args: &UrdfArgs) -> Result<(), CliError> {
    let text = urdf_text(args)?;
    match &args.out {
        None => crate::error::print_stdout(&text),
        Some(out) => {
            if out.is_dir() {
                return Err(CliError::Argument {
                    option: "--out",
                    value: crate::error::shown(out),
                    reason: "is a directory; --out names the URDF file to write",
                });
            }
            // Named as given (not its temporary sibling), as `simulate` names its CSV.
            crate::reproduce::write_atomic(out, text.as_bytes()).map_err(|e| CliError::Io {
                path: out.clone(),
                source: e.source,
            })
        }
    }
}
