//! Scenario files: one TOML file says what to simulate — the run, the field, the tractor
//! and (optionally) the sower — starting from the presets.
//!
//! ```toml
//! [run]
//! speed = 2.8          # m/s
//! duration = 20.0      # s
//!
//! [field]
//! kind = "paper-seedbed"
//!
//! [tractor]
//! preset = "KhTZ-242K"
//! articulation_angle = 0.1      # rad, constant ψ
//! tyre.stiffness = 500e3        # N/m
//!
//! [sower]
//! preset = "Vega-8 Profi"
//! ```
//!
//! # How a file is resolved
//!
//! 1. The file is parsed as a TOML table; every `--set path.to.key=value` override is written
//!    into it (the value parsed as a TOML value — number, boolean, quoted string, array,
//!    inline table — or else taken as a bare string). An inline table merges into the table
//!    at its key as the dotted overrides of its values would (`run={speed=3}` is
//!    `run.speed=3`); any other value replaces the one at its key.
//! 2. Each section starts from a reference table: `tractor` and `sower` from their preset's
//!    serialized form ([`TractorParams`], [`SowerParams`]), `run` from [`RunSection::default`],
//!    `field` from the defaults of its `kind` (with `track` defaulting to the tractor's
//!    track). The file's table is deep-merged over it: every key must exist in the reference
//!    and have its type (an integer is accepted for a number). A table whose `model` tag
//!    changes (`tractor.tyre.rolling.model = "smooth"`) replaces the preset's table whole.
//! 3. The merged tables are deserialized into the typed parameters and checked physically
//!    (positive masses, stiffnesses, radii, durations; finite values; a monotone skid
//!    polynomial; |ψ| < 30°; ...).
//! 4. The field is built (a relative CSV `path` is taken relative to the scenario file).
//!
//! Every error is a [`ScenarioError`] naming the file and the key. The result, a
//! [`ResolvedScenario`], holds the typed parameters and the resolved table of every value
//! used ([`ResolvedScenario::resolved_toml`], [`ResolvedScenario::to_json`]); loading the
//! resolved TOML again gives the same scenario.
//!
//! The sections: `run` ([`RunSection`]), `field` ([`TerrainConfig`], tagged by `kind`),
//! `tractor` (`preset`, default `"KhTZ-242K"`, and any [`TractorParams`] key), `sower`
//! (absent: the tractor alone; else `enabled` (default true), `preset`, default
//! `"Vega-8 Profi"`, and any [`SowerParams`] key). An override hitches no sower by itself:
//! `--set sower.KEY=VALUE` on a scenario without a hitched sower (no `[sower]`, or
//! `enabled = false` in the file) is [`ScenarioError::SowerNotHitched`] unless the overrides
//! also set `sower.enabled` (`true` hitches the preset sower with their values). The key
//! reference is in `docs/models.md`, section "Scenario files".

mod error;
pub mod headline;
mod merge;
mod validate;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use appell::ModelError;
use appell::simulation::Method;
use serde::{Deserialize, Serialize};
use toml::{Table, Value};

pub use error::{Origin, ScenarioError};
pub use validate::{MAX_ARTICULATION, MAX_SPEED};

use crate::assembly::{Assembly, AssemblyConfig};
use crate::params::{SowerParams, TractorParams};
use crate::run::RunOptions;
use crate::terrain::{HeightField, Iso8608Spec, TerrainConfig, TerrainError};
use merge::{Ctx, Merged, join};

/// Name of the tractor preset.
pub const TRACTOR_PRESET: &str = "KhTZ-242K";
/// Name of the sower preset.
pub const SOWER_PRESET: &str = "Vega-8 Profi";
/// Working speed of the paper, m/s (the default of `run.speed`).
pub const DEFAULT_SPEED: f64 = 2.8;
/// Upper bound of the default `run.settle`, s.
pub const DEFAULT_SETTLE: f64 = 2.0;

/// The tractor preset called `name` (case-insensitive).
pub fn tractor_preset(name: &str) -> Option<(&'static str, TractorParams)> {
    name.eq_ignore_ascii_case(TRACTOR_PRESET)
        .then(|| (TRACTOR_PRESET, TractorParams::khtz_242k()))
}

/// The sower preset called `name` (case-insensitive).
pub fn sower_preset(name: &str) -> Option<(&'static str, SowerParams)> {
    name.eq_ignore_ascii_case(SOWER_PRESET)
        .then(|| (SOWER_PRESET, SowerParams::vega_8_profi()))
}

/// The `run` section: working speed and numerical settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// Working speed, m/s: the governor's target and the initial speed.
    pub speed: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Output samples per second, Hz.
    pub sample_rate: f64,
    /// Integration method (`dopri5`, `dop853`, `radau5`, `rk4`, `auto`: DOPRI5 that continues
    /// with Radau IIA if it detects stiffness).
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step, s.
    pub max_step: f64,
    /// Start-up time left out of the headline figures, s. Absent in a file: the resolved
    /// value is `min(2 s, duration / 4)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle: Option<f64>,
}

impl Default for RunSection {
    fn default() -> Self {
        let r = RunOptions::default();
        Self {
            speed: DEFAULT_SPEED,
            duration: r.duration,
            sample_rate: r.sample_rate,
            method: r.method,
            rtol: r.rtol,
            atol: r.atol,
            max_step: r.max_step,
            settle: None,
        }
    }
}

impl RunSection {
    /// The settling time: `settle`, or `min(2 s, duration / 4)` when absent.
    pub fn settle(&self) -> f64 {
        self.settle
            .unwrap_or_else(|| DEFAULT_SETTLE.min(0.25 * self.duration))
    }
    /// The numerical options of [`crate::run::run`].
    pub fn options(&self) -> RunOptions {
        RunOptions {
            duration: self.duration,
            sample_rate: self.sample_rate,
            method: self.method,
            rtol: self.rtol,
            atol: self.atol,
            max_step: self.max_step,
        }
    }
}

/// A scenario as written: the four sections as TOML tables, before presets and checks.
///
/// Unknown top-level sections are rejected (`deny_unknown_fields`); the sections' keys are
/// checked when [resolving](Scenario::resolve).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// `[run]`.
    #[serde(default)]
    pub run: Table,
    /// `[field]` (absent: flat ground).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<Table>,
    /// `[tractor]`.
    #[serde(default)]
    pub tractor: Table,
    /// `[sower]` (absent: the tractor alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sower: Option<Table>,
}

/// A scenario with every value resolved, typed and checked, and its field built.
#[derive(Clone, Debug)]
pub struct ResolvedScenario {
    /// The scenario file (as given).
    pub source: PathBuf,
    /// The run section, `settle` resolved.
    pub run: RunSection,
    /// The field (a CSV `path` made absolute).
    pub field: TerrainConfig,
    /// The tractor preset's name.
    pub tractor_preset: &'static str,
    /// The tractor.
    pub tractor: TractorParams,
    /// The sower preset's name, if a sower is hitched.
    pub sower_preset: Option<&'static str>,
    /// The sower, if hitched.
    pub sower: Option<SowerParams>,
    /// The built field.
    pub terrain: Arc<dyn HeightField>,
    table: Table,
}

impl ResolvedScenario {
    /// The assembly to build.
    pub fn assembly_config(&self) -> AssemblyConfig {
        AssemblyConfig {
            tractor: self.tractor,
            sower: self.sower,
            speed: self.run.speed,
        }
    }
    /// The numerical options of the run.
    pub fn run_options(&self) -> RunOptions {
        self.run.options()
    }
    /// The settling time, s.
    pub fn settle(&self) -> f64 {
        self.run.settle()
    }
    /// Builds the assembly on the scenario's field.
    pub fn assembly(&self) -> Result<Assembly, ModelError> {
        Assembly::build(&self.assembly_config(), Arc::clone(&self.terrain))
    }
    /// Every value used, as a TOML table (sections `run`, `field`, `tractor`, `sower`).
    pub fn table(&self) -> &Table {
        &self.table
    }
    /// [`table`](Self::table) as TOML text (loadable as a scenario).
    pub fn resolved_toml(&self) -> String {
        toml::to_string(&self.table).expect("resolved tables serialize")
    }
    /// [`table`](Self::table) as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(&self.table).expect("resolved tables serialize")
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ScenarioError + '_ {
    move |source| ScenarioError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn table_of<T: Serialize>(v: &T) -> Table {
    match Value::try_from(v).expect("parameters serialize") {
        Value::Table(t) => t,
        _ => unreachable!("structs serialize as tables"),
    }
}

impl Scenario {
    /// Parses scenario text (`file` names it in errors).
    pub fn parse(text: &str, file: &Path) -> Result<Self, ScenarioError> {
        Self::from_table(Self::parse_table(text, file)?, file)
    }

    fn parse_table(text: &str, file: &Path) -> Result<Table, ScenarioError> {
        text.parse::<Table>().map_err(|e| {
            let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
            ScenarioError::Syntax {
                file: file.to_path_buf(),
                line,
                column,
                message: merge::one_line(e.message()),
            }
        })
    }

    /// Splits a whole scenario table into its sections.
    fn from_table(table: Table, file: &Path) -> Result<Self, ScenarioError> {
        let overridden = BTreeSet::new();
        Self::split(
            table,
            &Ctx {
                file,
                overridden: &overridden,
            },
        )
    }

    fn split(table: Table, ctx: &Ctx<'_>) -> Result<Self, ScenarioError> {
        let mut s = Scenario::default();
        for (k, v) in table {
            let t = match v {
                Value::Table(t) => t,
                other => {
                    return Err(
                        if matches!(k.as_str(), "run" | "field" | "tractor" | "sower") {
                            ctx.wrong_type(k, "a table", &other)
                        } else {
                            ctx.unknown(k)
                        },
                    );
                }
            };
            match k.as_str() {
                "run" => s.run = t,
                "field" => s.field = Some(t),
                "tractor" => s.tractor = t,
                "sower" => s.sower = Some(t),
                _ => return Err(ctx.unknown(k)),
            }
        }
        Ok(s)
    }

    /// Reads, overrides and resolves the scenario file `path`. `overrides` are
    /// `path.to.key=value` strings (as given to `--set`), applied in order.
    pub fn load(
        path: impl AsRef<Path>,
        overrides: &[impl AsRef<str>],
    ) -> Result<ResolvedScenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(io_err(path))?;
        let base = path.parent().unwrap_or(Path::new(""));
        Self::load_str(&text, path, base, overrides)
    }

    /// As [`load`](Self::load) for scenario text; `file` names it in errors and `base` is
    /// the directory relative CSV paths are resolved against.
    pub fn load_str(
        text: &str,
        file: &Path,
        base: &Path,
        overrides: &[impl AsRef<str>],
    ) -> Result<ResolvedScenario, ScenarioError> {
        let mut table = Self::parse_table(text, file)?;
        let parsed = overrides
            .iter()
            .map(|o| merge::parse_override(o.as_ref()))
            .collect::<Result<Vec<_>, _>>()?;
        let sower_in_file = table.get("sower").cloned();
        let overridden = merge::apply_overrides(file, &mut table, &parsed)?;
        check_sower_overrides(file, sower_in_file.as_ref(), &table, &parsed)?;
        let ctx = Ctx {
            file,
            overridden: &overridden,
        };
        Self::split(table, &ctx)?.resolve_with(&ctx, base)
    }

    /// Resolves this scenario (no overrides); `file` names it in errors and `base` is the
    /// directory relative CSV paths are resolved against.
    pub fn resolve(&self, file: &Path, base: &Path) -> Result<ResolvedScenario, ScenarioError> {
        let overridden = BTreeSet::new();
        self.resolve_with(
            &Ctx {
                file,
                overridden: &overridden,
            },
            base,
        )
    }

    fn resolve_with(&self, ctx: &Ctx<'_>, base: &Path) -> Result<ResolvedScenario, ScenarioError> {
        // Tractor.
        let mut user = self.tractor.clone();
        let (tractor_preset, preset) = preset_of(
            ctx,
            "tractor",
            &mut user,
            TRACTOR_PRESET,
            tractor_preset,
            "\"KhTZ-242K\"",
        )?;
        let tractor: TractorParams = section(ctx, "tractor", &table_of(&preset), &user, &[])?;
        validate::tractor(ctx, &tractor)?;

        // Sower.
        let (sower_preset, sower) = match &self.sower {
            None => (None, None),
            Some(t) => {
                let mut user = t.clone();
                let enabled = match user.remove("enabled") {
                    None => true,
                    Some(Value::Boolean(b)) => b,
                    Some(other) => {
                        return Err(ctx.wrong_type("sower.enabled".into(), "a boolean", &other));
                    }
                };
                let (name, preset) = preset_of(
                    ctx,
                    "sower",
                    &mut user,
                    SOWER_PRESET,
                    sower_preset,
                    "\"Vega-8 Profi\"",
                )?;
                let s: SowerParams = section(ctx, "sower", &table_of(&preset), &user, &[])?;
                validate::sower(ctx, &s)?;
                if enabled {
                    (Some(name), Some(s))
                } else {
                    (None, None)
                }
            }
        };

        // Run.
        let mut run: RunSection = section(
            ctx,
            "run",
            &table_of(&RunSection::default()),
            &self.run,
            &["run.settle"],
        )?;
        validate::run(ctx, &run)?;
        run.settle = Some(run.settle());

        // Field.
        let field = field(ctx, self.field.as_ref(), tractor.track, base)?;
        let stretch = run_stretch(
            &AssemblyConfig {
                tractor,
                sower,
                speed: run.speed,
            },
            run.duration,
        );
        let terrain: Arc<dyn HeightField> = Arc::from(
            field
                .build_for(Path::new(""), stretch)
                .map_err(|e| terrain_error(ctx, &field, e))?,
        );
        // Recorded as used: the ISO 8608 grid's spacing as generated, not as asked.
        let field = field
            .resolved()
            .map_err(|e| terrain_error(ctx, &field, e))?;

        let mut table = Table::new();
        table.insert("run".into(), Value::Table(table_of(&run)));
        table.insert("field".into(), Value::Table(table_of(&field)));
        let mut t = Table::new();
        t.insert("preset".into(), Value::String(tractor_preset.into()));
        t.extend(table_of(&tractor));
        table.insert("tractor".into(), Value::Table(t));
        let mut s = Table::new();
        s.insert("enabled".into(), Value::Boolean(sower.is_some()));
        if let (Some(name), Some(p)) = (sower_preset, &sower) {
            s.insert("preset".into(), Value::String(name.into()));
            s.extend(table_of(p));
        }
        table.insert("sower".into(), Value::Table(s));

        Ok(ResolvedScenario {
            source: ctx.file.to_path_buf(),
            run,
            field,
            tractor_preset,
            tractor,
            sower_preset,
            sower,
            terrain,
            table,
        })
    }
}

/// An override of a sower key hitches no sower by itself: on a scenario whose sower is not
/// hitched (`in_file`, the file's `sower` before the overrides: absent, or a table with
/// `enabled = false`), overrides of sower keys (`table`, after them) without one of
/// `sower.enabled` are [`ScenarioError::SowerNotHitched`], naming the first such key. Were
/// they accepted, `--set sower.frame.mass=3000` on a tractor-alone scenario would hitch the
/// preset sower (a present `[sower]` means hitched), and on a file with `enabled = false` it
/// would change nothing. `--set sower.enabled=true` (with or without other sower keys)
/// hitches the sower, `--set sower.enabled=false` leaves it off.
fn check_sower_overrides(
    file: &Path,
    in_file: Option<&Value>,
    table: &Table,
    overrides: &[(Vec<String>, Value)],
) -> Result<(), ScenarioError> {
    let disabled = match in_file {
        None => false,
        Some(Value::Table(t)) if t.get("enabled") == Some(&Value::Boolean(false)) => true,
        Some(_) => return Ok(()),
    };
    // A `sower` that is not a table is reported as such by `split`.
    if !matches!(table.get("sower"), Some(Value::Table(_))) {
        return Ok(());
    }
    let keys = merge::override_keys(overrides);
    if keys.iter().any(|k| k == "sower.enabled") {
        return Ok(());
    }
    match keys
        .into_iter()
        .find(|k| k == "sower" || k.starts_with("sower."))
    {
        Some(key) => Err(ScenarioError::SowerNotHitched {
            file: file.to_path_buf(),
            key: merge::escape_control(&key),
            disabled,
        }),
        None => Ok(()),
    }
}

/// Takes `preset` out of a section's user table and looks it up.
fn preset_of<P>(
    ctx: &Ctx<'_>,
    section: &str,
    user: &mut Table,
    default: &str,
    lookup: impl Fn(&str) -> Option<(&'static str, P)>,
    expected_names: &'static str,
) -> Result<(&'static str, P), ScenarioError> {
    let key = join(section, "preset");
    let name = match user.remove("preset") {
        None => default.to_string(),
        Some(Value::String(s)) => s,
        Some(other) => return Err(ctx.wrong_type(key, "a string", &other)),
    };
    lookup(&name).ok_or_else(|| ScenarioError::UnknownPreset {
        file: ctx.file.to_path_buf(),
        origin: ctx.origin(&key),
        key,
        value: merge::escape_control(&name),
        expected: expected_names,
    })
}

/// Merges `user` over `reference` and deserializes the result, naming the key at fault.
fn section<T: serde::de::DeserializeOwned>(
    ctx: &Ctx<'_>,
    prefix: &str,
    reference: &Table,
    user: &Table,
    optional: &[&str],
) -> Result<T, ScenarioError> {
    let merged: Merged = merge::merge(ctx, prefix, reference, user, optional)?;
    merge::typed(ctx, prefix, reference, &merged)
}

/// The stretch of ground, $x$ in metres, that a run of `duration` seconds of the assembly
/// `config` samples with its wheels and openers: their span at the start (design frame =
/// world frame at $t = 0$), extended forward by 1.25 times speed × duration (the governor's
/// overshoot and skid) and by 2 m either way. Tables of the field cover it
/// ([`TerrainConfig::build_for`],
/// [`PaperField::two_track_tabulated`](crate::terrain::PaperField::two_track_tabulated)); a
/// machine that leaves it (e.g. on a circle) samples the exact field there, only more slowly.
pub fn run_stretch(config: &AssemblyConfig, duration: f64) -> std::ops::Range<f64> {
    const MARGIN: f64 = 2.0;
    const TRAVEL: f64 = 1.25;
    let tractor = &config.tractor;
    let patch = 0.5 * tractor.tyre.patch_length;
    let (mut lo, mut hi) = (-tractor.rear_axle - patch, tractor.front_axle + patch);
    if let Some(s) = &config.sower {
        let patch = 0.5 * s.tyre.patch_length;
        let foot = 0.5 * s.soil.footprint;
        lo = lo.min(s.wheel_x - patch).min(s.opener_x - foot);
        hi = hi.max(s.wheel_x + patch).max(s.opener_x + foot);
    }
    lo - MARGIN..hi + TRAVEL * config.speed.abs() * duration + MARGIN
}

const FIELD_KINDS: [&str; 5] = ["flat", "paper-seedbed", "paper-ploughed", "iso8608", "csv"];

/// The field: reference of its kind (track defaulting to the tractor's), the user's keys
/// over it, required keys checked, a relative CSV path resolved against `base`.
fn field(
    ctx: &Ctx<'_>,
    user: Option<&Table>,
    track: f64,
    base: &Path,
) -> Result<TerrainConfig, ScenarioError> {
    let Some(user) = user else {
        return Ok(TerrainConfig::Flat { height: 0.0 });
    };
    let kind = match user.get("kind") {
        None => {
            return Err(ScenarioError::Missing {
                file: ctx.file.to_path_buf(),
                key: "field.kind".into(),
                reason: "one of flat, paper-seedbed, paper-ploughed, iso8608, csv",
                origin: Origin::File,
            });
        }
        Some(Value::String(s)) => s.clone(),
        Some(other) => return Err(ctx.wrong_type("field.kind".into(), "a string", other)),
    };
    if !FIELD_KINDS.contains(&kind.as_str()) {
        return Err(ScenarioError::UnknownFieldKind {
            file: ctx.file.to_path_buf(),
            value: merge::escape_control(&kind),
            origin: ctx.origin("field.kind"),
        });
    }
    let reference = match kind.as_str() {
        "flat" => TerrainConfig::Flat { height: 0.0 },
        "paper-seedbed" => TerrainConfig::PaperSeedbed { track },
        "paper-ploughed" => TerrainConfig::PaperPloughed { track },
        "iso8608" => TerrainConfig::Iso8608 {
            class: "C".into(),
            seed: 0,
            length: Iso8608Spec::DEFAULT_LENGTH,
            n_min: Iso8608Spec::DEFAULT_N_MIN,
            n_max: Iso8608Spec::DEFAULT_N_MAX,
            correlation: 0.0,
            spacing: None,
            track,
        },
        _ => TerrainConfig::Csv {
            path: PathBuf::new(),
            track,
        },
    };
    let required: &[(&str, &str)] = match kind.as_str() {
        "iso8608" => &[(
            "class",
            "the ISO 8608 class, A ... H, which field.kind = iso8608 needs",
        )],
        "csv" => &[(
            "path",
            "the profile file, columns distance,left,right, which field.kind = csv needs",
        )],
        _ => &[],
    };
    for (k, reason) in required {
        if !user.contains_key(*k) {
            return Err(ScenarioError::Missing {
                file: ctx.file.to_path_buf(),
                key: join("field", k),
                reason,
                origin: ctx.origin("field.kind"),
            });
        }
    }
    let reference = table_of(&reference);
    let mut cfg: TerrainConfig = section(ctx, "field", &reference, user, &["field.spacing"])?;
    if let TerrainConfig::Csv { path, .. } = &mut cfg {
        if path.is_relative() {
            *path = base.join(&*path);
        }
        if let Ok(abs) = std::path::absolute(&*path) {
            *path = abs;
        }
    }
    if let TerrainConfig::Iso8608 { class, .. } = &mut cfg {
        *class = class.to_ascii_uppercase();
    }
    Ok(cfg)
}

fn terrain_error(ctx: &Ctx<'_>, cfg: &TerrainConfig, source: TerrainError) -> ScenarioError {
    // The ISO 8608 band and grid bound each other (n_min < n_max, a harmonic in the band, the
    // grid's size): when the key named was not changed by `--set` but one of these was, that
    // one broke the bound.
    const ISO_GRID: [&str; 4] = [
        "field.length",
        "field.n_min",
        "field.n_max",
        "field.spacing",
    ];
    let key = match &source {
        TerrainError::InvalidParameter { field, .. } => {
            let key = join("field", field);
            let changed: Vec<&str> = ISO_GRID
                .into_iter()
                .filter(|k| ctx.origin(k) == Origin::Override)
                .collect();
            match changed[..] {
                [one] if ISO_GRID.contains(&key.as_str()) && ctx.origin(&key) == Origin::File => {
                    one.to_string()
                }
                _ => key,
            }
        }
        TerrainError::UnknownClass { .. } => "field.class".into(),
        _ if matches!(cfg, TerrainConfig::Csv { .. }) => "field.path".into(),
        _ => "field".into(),
    };
    ScenarioError::Terrain {
        file: ctx.file.to_path_buf(),
        origin: ctx.origin(&key),
        key,
        source: Box::new(source),
    }
}
