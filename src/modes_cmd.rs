//! `mta modes SCENARIO.toml [--set KEY=VALUE]... [--json]`: the small-oscillation modes of the
//! scenario's assembly standing on flat ground at zero speed
//! ([`mta_models::modes::assembly_modes`]; the scenario's field and speed are not used).
//!
//! The table lists each mode's natural frequency $f = |\lambda|/2\pi$, period $1/f$, damping
//! ratio $\zeta = -\operatorname{Re}\lambda/|\lambda|$ and its dominant coordinates (shape
//! components of at least 0.1, the largest being 1). `--json` prints
//! `{"modes": [{"frequency_hz", "damping_ratio", "eigenvalue", "shape": {name: value}}],
//! "real_eigenvalues", "equilibrium", "residual", "rolling_regularised"}`, modes by
//! increasing frequency.

use std::fmt::Write as _;
use std::path::PathBuf;

use mta_models::modes::{ModalAnalysis, ModesError, assembly_modes, coordinate_label};
use mta_models::scenario::ResolvedScenario;

use crate::error::CliError;

/// Arguments of `mta modes`.
#[derive(Clone, Debug, clap::Args)]
pub struct ModesArgs {
    /// The scenario file (`.toml`, see docs/models.md "Scenario files").
    pub scenario: PathBuf,
    /// Scenario override `path.to.key=value` (repeatable), as for `mta simulate`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Nothing on stderr but errors (the analysis takes well under a second: no progress
    /// bar).
    #[arg(long, short)]
    pub quiet: bool,
}

/// The analysis of a scenario.
#[derive(Clone, Debug)]
pub struct ModesReport {
    /// The resolved scenario.
    pub scenario: ResolvedScenario,
    /// The modes.
    pub analysis: ModalAnalysis,
    /// Whether a constant rolling resistance was linearised in its smooth form.
    pub rolling_regularised: bool,
}

/// Loads the scenario and computes its modes.
pub fn analyse(args: &ModesArgs) -> Result<ModesReport, CliError> {
    let scenario = crate::scenario_cmd::load_scenario_only(
        &args.scenario,
        &args.set,
        "unknown model file type (modes expects a scenario .toml)",
    )?;
    let path = args.scenario.clone();
    let (analysis, rolling_regularised) =
        assembly_modes(&scenario.assembly_config()).map_err(|e| match e {
            ModesError::Model(source) => CliError::Model { path, source },
            ModesError::Dynamics(source) => CliError::Dynamics { path, source },
            other => CliError::Io {
                path,
                source: std::io::Error::other(other.to_string()),
            },
        })?;
    Ok(ModesReport {
        scenario,
        analysis,
        rolling_regularised,
    })
}

/// The report as JSON.
pub fn to_json(r: &ModesReport) -> serde_json::Value {
    let a = &r.analysis;
    let modes: Vec<serde_json::Value> = a
        .modes
        .iter()
        .map(|m| {
            let shape: serde_json::Map<String, serde_json::Value> = m
                .shape
                .iter()
                .map(|(n, x)| (n.clone(), serde_json::json!(x)))
                .collect();
            serde_json::json!({
                "frequency_hz": m.frequency_hz,
                "damping_ratio": m.damping_ratio,
                "eigenvalue": m.eigenvalue,
                "shape": shape,
            })
        })
        .collect();
    let equilibrium: serde_json::Map<String, serde_json::Value> = a
        .coordinates
        .iter()
        .zip(&a.equilibrium)
        .map(|(n, x)| (coordinate_label(n), serde_json::json!(x)))
        .collect();
    serde_json::json!({
        "source": r.scenario.source.display().to_string(),
        "modes": modes,
        "real_eigenvalues": a.real_eigenvalues,
        "equilibrium": equilibrium,
        "residual": a.residual,
        "rolling_regularised": r.rolling_regularised,
    })
}

/// The report as a table.
pub fn to_table(r: &ModesReport) -> String {
    let s = &r.scenario;
    let what = match s.sower_preset {
        Some(sower) => format!("{} + {sower}", s.tractor_preset),
        None => s.tractor_preset.to_string(),
    };
    let mut out = format!(
        "{}: {what} at rest on flat ground, psi = {} rad\n",
        s.source.display(),
        s.tractor.articulation_angle
    );
    if r.rolling_regularised {
        out.push_str(
            "(constant rolling resistance linearised in its smooth form mu tanh(v/slip_speed))\n",
        );
    }
    out.push_str("mode  frequency/Hz  period/s  damping  dominant coordinates\n");
    for (k, m) in r.analysis.modes.iter().enumerate() {
        let dominant: Vec<String> = m
            .dominant(0.1)
            .iter()
            .map(|(n, x)| format!("{n} {x:+.2}"))
            .collect();
        let _ = writeln!(
            out,
            "{:>4}  {:>12.4}  {:>8.4}  {:>7.4}  {}",
            k + 1,
            m.frequency_hz,
            1.0 / m.frequency_hz,
            m.damping_ratio,
            dominant.join(", ")
        );
    }
    let _ = writeln!(
        out,
        "{} overdamped motions (real eigenvalues, 1/s): {}",
        r.analysis.real_eigenvalues.len(),
        r.analysis
            .real_eigenvalues
            .iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    out
}

/// Runs `mta modes` and prints the table or the JSON (a closed pipe ends the output
/// quietly).
pub fn run(args: &ModesArgs) -> Result<(), CliError> {
    let r = analyse(args)?;
    let text = if args.json {
        serde_json::to_string_pretty(&to_json(&r)).expect("reports serialize") + "\n"
    } else {
        to_table(&r)
    };
    crate::error::print_stdout(&text)
}
