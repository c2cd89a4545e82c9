//! `mta reproduce`: the paper's figures 9-13 from the shipped models, with the paper's values
//! beside ours.
//!
//! Two runs feed the five figures: the tractor alone (Fig. 9-11) and the assembly with the
//! sower (Fig. 12-13), both at 2.8 m/s on the paper's field after ploughing. That field is the
//! one whose dominant harmonic (1.5 Hz at 2.8 m/s, a 0.67 s period) matches the 0.63-0.66 s
//! periods of the paper's roll and pitch and whose 15.6 Hz harmonic matches its first spectral
//! peak; the seedbed's harmonics (12.7, 24.8 Hz) match neither (see docs/reproduction.md).
//!
//! Each figure yields a CSV of its curves, a picture and a table of metrics
//! `{"<metric>": {"paper": number or null, "ours": number, "unit": "..."}}`; the assembly's
//! metrics (figures 12 and 13) also carry `"ensemble": {"runs", "median", "min", "max"}`,
//! their spread over runs that differ only in the integrator's tolerance ([`add_ensemble`]).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mta_models::assembly::{Assembly, AssemblyConfig};
use mta_models::output;
use mta_models::params::{SowerParams, TractorParams};
use mta_models::ride::oscillation::{amplitude, zero_crossing_period};
use mta_models::ride::psd::{Psd, WelchSettings, welch};
use mta_models::ride::stats::mean;
use mta_models::run::{RunOptions, run};
use mta_models::terrain::{HeightField, PaperField};
use serde::Serialize;

use crate::progress::Bars;

/// The paper's figures reproduced here.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Figure {
    /// Tractor frame angles and CoM velocity projections.
    Fig09,
    /// Wheel spin speeds and dynamic radii.
    Fig10,
    /// PSD of the tractor's vertical CoM acceleration.
    Fig11,
    /// Sower frame angles and velocities.
    Fig12,
    /// PSD of the sower's vertical CoM acceleration.
    Fig13,
}

impl Figure {
    /// All five, in order.
    pub const ALL: [Figure; 5] = [
        Figure::Fig09,
        Figure::Fig10,
        Figure::Fig11,
        Figure::Fig12,
        Figure::Fig13,
    ];
    /// `fig09` ... `fig13`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fig09 => "fig09",
            Self::Fig10 => "fig10",
            Self::Fig11 => "fig11",
            Self::Fig12 => "fig12",
            Self::Fig13 => "fig13",
        }
    }
    /// The paper's caption, shortened.
    pub fn caption(self) -> &'static str {
        match self {
            Self::Fig09 => {
                "Tractor frame: angles of orientation and velocity projections of the centre of mass"
            }
            Self::Fig10 => "Tractor wheels: spin speeds and dynamic radii",
            Self::Fig11 => "Spectral density of the tractor's vertical centre-of-mass acceleration",
            Self::Fig12 => {
                "Sower frame: angles of orientation and velocity projections of the centre of mass"
            }
            Self::Fig13 => "Spectral density of the sower's vertical centre-of-mass acceleration",
        }
    }
    /// Whether the figure comes from the run with the sower.
    pub fn needs_sower(self) -> bool {
        matches!(self, Self::Fig12 | Self::Fig13)
    }
}

/// One metric: the paper's value (if it gives one), ours and the unit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metric {
    /// The paper's value.
    pub paper: Option<f64>,
    /// Ours.
    pub ours: f64,
    /// Unit.
    pub unit: &'static str,
    /// Over the ensemble of runs that differ only in the integrator's tolerance, if it was
    /// run ([`add_ensemble`]; the assembly's figures 12 and 13).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ensemble: Option<Spread>,
}

/// The spread of a metric over an ensemble of runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    /// Runs with a finite value (the nominal one included).
    pub runs: usize,
    /// Median (of an even count, the mean of the middle two).
    pub median: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl Spread {
    /// Of the finite entries of `values`; `None` if there are none.
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = match n {
            0 => return None,
            _ if n % 2 == 1 => v[n / 2],
            _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
        };
        Some(Self {
            runs: n,
            median,
            min: v[0],
            max: v[n - 1],
        })
    }
}

/// Metrics of one figure by name.
pub type Metrics = BTreeMap<&'static str, Metric>;

/// Errors of the reproduction.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReproduceError {
    /// The model could not be built.
    #[error("building the model: {0}")]
    Model(#[from] appell::ModelError),
    /// The terrain could not be built.
    #[error("building the field: {0}")]
    Terrain(#[from] mta_models::terrain::TerrainError),
    /// The initial state could not be formed.
    #[error("initial state: {0}")]
    Dynamics(#[from] appell::DynamicsError),
    /// The simulation failed.
    #[error("simulation: {0}")]
    Simulation(#[from] mta_models::run::RunError),
    /// A ride-analysis step failed (e.g. a signal too short for the PSD).
    #[error("analysis: {0}")]
    Ride(#[from] mta_models::ride::RideError),
    /// Interrupted (SIGINT/SIGTERM, [`crate::interrupt`]) during the `run` run at time `t`;
    /// every file written before is complete.
    #[error("interrupted at t = {t} s of the {run} run; the files written so far are complete")]
    Interrupted {
        /// Time of the last sample, s.
        t: f64,
        /// Which run (`tractor`, `assembly`), or `animation` while `assembly.gif` is drawn.
        run: &'static str,
    },
    /// A file could not be written.
    #[error("{}: {source}", crate::error::shown(path))]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// A case: what is simulated for a group of figures.
#[derive(Clone, Debug)]
pub struct Case {
    /// The assembly.
    pub config: AssemblyConfig,
    /// The field.
    pub field: PaperField,
    /// Numerical settings.
    pub options: RunOptions,
    /// Initial part left out of the amplitude, period and spectral analysis, s.
    pub transient: f64,
}

impl Case {
    /// The shipped defaults: `sower` selects the assembly (Fig. 12-13) or the tractor alone.
    pub fn paper(sower: bool, duration: f64) -> Self {
        Self {
            config: AssemblyConfig {
                tractor: TractorParams::khtz_242k(),
                sower: sower.then(SowerParams::vega_8_profi),
                speed: 2.8,
            },
            field: PaperField::Ploughed,
            options: RunOptions {
                duration,
                sample_rate: 200.0,
                ..RunOptions::default()
            },
            transient: (duration / 5.0).min(5.0),
        }
    }
}

impl Case {
    /// The same case with the integrator's relative tolerance scaled by `factor`: a
    /// different sequence of steps, the same equations.
    pub fn with_rtol_factor(&self, factor: f64) -> Self {
        let mut c = self.clone();
        c.options.rtol *= factor;
        c
    }
    /// `assembly` with the sower, else `tractor`.
    pub fn name(&self) -> &'static str {
        if self.config.sower.is_some() {
            "assembly"
        } else {
            "tractor"
        }
    }
}

/// A recorded run: the output columns over time.
#[derive(Clone, Debug)]
pub struct Record {
    /// Column names (after `t`).
    pub columns: Vec<String>,
    /// Sample times.
    pub t: Vec<f64>,
    /// One vector per column.
    pub data: Vec<Vec<f64>>,
    /// Sample rate, Hz.
    pub sample_rate: f64,
    /// Samples of the transient.
    pub skip: usize,
    /// The field the run crossed.
    pub terrain: Arc<dyn HeightField>,
    /// Track width of the field's two profiles, m.
    pub track: f64,
}

impl Record {
    /// A column by name (panics on a name the output does not have: names are fixed here).
    pub fn col(&self, name: &str) -> &[f64] {
        let k = self
            .columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        &self.data[k]
    }
    /// The steady part of a column.
    pub fn steady(&self, name: &str) -> &[f64] {
        &self.col(name)[self.skip..]
    }
}

/// Runs a case.
pub fn run_case(case: &Case) -> Result<Record, ReproduceError> {
    run_case_observed(case, |_| {})
}

/// Runs a case, calling `on_time(t - t0)` at every sample (for a progress bar). Stops with
/// [`ReproduceError::Interrupted`] at the first sample after an interruption.
pub fn run_case_observed(
    case: &Case,
    mut on_time: impl FnMut(f64),
) -> Result<Record, ReproduceError> {
    // Tabulated over the stretch the run covers, as `mta simulate` builds its fields.
    let stretch = mta_models::scenario::run_stretch(&case.config, case.options.duration);
    let terrain: Arc<dyn HeightField> = Arc::new(
        case.field
            .two_track_tabulated(case.config.tractor.track, stretch)?,
    );
    let assembly = Assembly::build(&case.config, Arc::clone(&terrain))?;
    let state = assembly.initial_state(terrain.as_ref())?;
    let mut columns = output::columns(&assembly);
    columns.remove(0);
    let mut t = Vec::new();
    let mut data = vec![Vec::new(); columns.len()];
    let mut interrupted = false;
    run(&assembly, &state, &case.options, |time, values| {
        t.push(time);
        for (d, v) in data.iter_mut().zip(values) {
            d.push(*v);
        }
        on_time(time - state.t);
        interrupted = crate::interrupt::requested();
        if interrupted {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })?;
    if interrupted {
        return Err(ReproduceError::Interrupted {
            t: t.last().copied().unwrap_or(state.t),
            run: case.name(),
        });
    }
    let skip = ((case.transient * case.options.sample_rate).round() as usize)
        .min(t.len().saturating_sub(1));
    Ok(Record {
        columns,
        t,
        data,
        sample_rate: case.options.sample_rate,
        skip,
        terrain,
        track: case.config.tractor.track,
    })
}

/// PSD settings of the figures: Hann window, 1024-sample segments (0.2 Hz resolution at
/// 200 Hz), 50 % overlap, mean removed.
pub fn psd_settings(sample_rate: f64, n: usize) -> WelchSettings {
    WelchSettings::new(sample_rate).with_segment_length(1024.min(n))
}

/// The PSD of a column's steady part.
pub fn psd_of(record: &Record, name: &str) -> Result<Psd, ReproduceError> {
    let x = record.steady(name);
    Ok(welch(x, &psd_settings(record.sample_rate, x.len()))?)
}

fn m(paper: Option<f64>, ours: f64, unit: &'static str) -> Metric {
    Metric {
        paper,
        ours,
        unit,
        ensemble: None,
    }
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |a, b| a.max(b.abs()))
}

fn range(x: &[f64]) -> (f64, f64) {
    x.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

const PAPER_PEAKS_TRACTOR: [(f64, f64); 4] =
    [(15.9, 2.188), (23.44, 0.386), (35.3, 0.144), (42.87, 0.24)];
const PAPER_PEAKS_SOWER: [(f64, f64); 4] =
    [(15.9, 0.539), (23.44, 0.107), (35.3, 0.031), (42.87, 0.059)];

fn peak_metrics(
    out: &mut Metrics,
    psd: &Psd,
    paper: &[(f64, f64); 4],
) -> Result<(), ReproduceError> {
    let peaks = psd.highest_peaks(4, 10.0)?;
    const F: [&str; 4] = ["peak_1_freq", "peak_2_freq", "peak_3_freq", "peak_4_freq"];
    const D: [&str; 4] = [
        "peak_1_density",
        "peak_2_density",
        "peak_3_density",
        "peak_4_density",
    ];
    for k in 0..4 {
        let (f, d) = peaks
            .get(k)
            .map_or((f64::NAN, f64::NAN), |p| (p.frequency, p.height));
        out.insert(F[k], m(Some(paper[k].0), f, "Hz"));
        out.insert(D[k], m(Some(paper[k].1), d, "(m/s^2)^2/Hz"));
    }
    Ok(())
}

/// The metrics of a figure from its run.
pub fn metrics(figure: Figure, r: &Record) -> Result<Metrics, ReproduceError> {
    let mut out = Metrics::new();
    let fs = r.sample_rate;
    let osc = |name: &str| -> Result<(f64, f64), ReproduceError> {
        let x = r.steady(name);
        Ok((amplitude(x)?, zero_crossing_period(x, fs)?))
    };
    match figure {
        Figure::Fig09 => {
            let (ra, rp) = osc("tractor.roll")?;
            let (pa, pp) = osc("tractor.pitch")?;
            out.insert("roll_amplitude", m(Some(0.07), ra, "rad"));
            out.insert("roll_period", m(Some(0.63), rp, "s"));
            out.insert("pitch_amplitude", m(Some(0.03), pa, "rad"));
            out.insert("pitch_period", m(Some(0.66), pp, "s"));
            out.insert(
                "yaw_max_abs",
                m(Some(0.0), max_abs(r.col("tractor.yaw")), "rad"),
            );
            out.insert(
                "vx_mean",
                m(Some(2.8), mean(r.steady("tractor.vx"))?, "m/s"),
            );
            out.insert(
                "vy_amplitude",
                m(Some(0.41), amplitude(r.steady("tractor.vy"))?, "m/s"),
            );
            out.insert(
                "vz_amplitude",
                m(Some(4.4), amplitude(r.steady("tractor.vz"))?, "m/s"),
            );
        }
        Figure::Fig10 => {
            let wheels = ["fl", "fr", "rl", "rr"];
            let mut means = 0.0;
            let mut ranges = 0.0;
            let (mut rd_lo, mut rd_hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for w in wheels {
                let om = r.steady(&format!("wheel.{w}.omega"));
                means += mean(om)? / 4.0;
                let (lo, hi) = range(om);
                ranges += (hi - lo) / 4.0;
                let (a, b) = range(r.steady(&format!("wheel.{w}.rd")));
                rd_lo = rd_lo.min(a);
                rd_hi = rd_hi.max(b);
            }
            out.insert("omega_mean", m(Some(4.15), means, "rad/s"));
            out.insert("omega_range", m(Some(0.625), ranges, "rad/s"));
            out.insert("rd_min", m(Some(0.68), rd_lo, "m"));
            out.insert("rd_max", m(Some(0.75), rd_hi, "m"));
        }
        Figure::Fig11 => peak_metrics(&mut out, &psd_of(r, "tractor.az")?, &PAPER_PEAKS_TRACTOR)?,
        Figure::Fig12 => {
            let (ra, rp) = osc("sower.roll")?;
            out.insert("roll_amplitude", m(Some(0.03), ra, "rad"));
            out.insert("roll_period", m(Some(0.63), rp, "s"));
            out.insert("vx_mean", m(Some(2.8), mean(r.steady("sower.vx"))?, "m/s"));
            out.insert(
                "vz_amplitude",
                m(None, amplitude(r.steady("sower.vz"))?, "m/s"),
            );
            out.insert(
                "tractor_vz_amplitude",
                m(None, amplitude(r.steady("tractor.vz"))?, "m/s"),
            );
        }
        Figure::Fig13 => {
            peak_metrics(&mut out, &psd_of(r, "sower.az")?, &PAPER_PEAKS_SOWER)?;
            // The sower's density relative to the tractor's at the sower's peak frequencies.
            let sower = psd_of(r, "sower.az")?;
            let tractor = psd_of(r, "tractor.az")?;
            let peaks = sower.highest_peaks(4, 10.0)?;
            let ratio = peaks
                .iter()
                .map(|p| {
                    let k = p.index;
                    sower.density[k] / tractor.density[k]
                })
                .fold(0.0, f64::max);
            out.insert("max_density_ratio_to_tractor", m(Some(0.25), ratio, "1"));
        }
    }
    Ok(out)
}

/// The columns a figure's CSV holds and the values, as (header, columns).
pub fn figure_table(
    figure: Figure,
    r: &Record,
) -> Result<(Vec<String>, Vec<Vec<f64>>), ReproduceError> {
    let series = |names: &[String]| -> (Vec<String>, Vec<Vec<f64>>) {
        let mut h = vec!["t".to_string()];
        let mut c = vec![r.t.clone()];
        for n in names {
            h.push(n.clone());
            c.push(r.col(n).to_vec());
        }
        (h, c)
    };
    let names =
        |body: &str, q: &[&str]| q.iter().map(|x| format!("{body}.{x}")).collect::<Vec<_>>();
    Ok(match figure {
        Figure::Fig09 => series(&names(
            "tractor",
            &["roll", "pitch", "yaw", "vx", "vy", "vz"],
        )),
        Figure::Fig12 => series(&names("sower", &["roll", "pitch", "yaw", "vx", "vy", "vz"])),
        Figure::Fig10 => {
            let mut n = Vec::new();
            for w in ["fl", "fr", "rl", "rr"] {
                n.push(format!("wheel.{w}.omega"));
            }
            for w in ["fl", "fr", "rl", "rr"] {
                n.push(format!("wheel.{w}.rd"));
            }
            series(&n)
        }
        Figure::Fig11 | Figure::Fig13 => {
            let body = if figure == Figure::Fig11 {
                "tractor"
            } else {
                "sower"
            };
            let p = psd_of(r, &format!("{body}.az"))?;
            (
                vec!["f".to_string(), format!("{body}.az.psd")],
                vec![p.frequencies.clone(), p.density.clone()],
            )
        }
    })
}

/// Writes a figure's CSV.
pub fn write_csv(path: &Path, header: &[String], cols: &[Vec<f64>]) -> Result<(), ReproduceError> {
    let mut text = header.join(",");
    text.push('\n');
    let n = cols.first().map_or(0, |c| c.len());
    for i in 0..n {
        for (k, c) in cols.iter().enumerate() {
            if k > 0 {
                text.push(',');
            }
            let _ = write!(text, "{}", c[i]);
        }
        text.push('\n');
    }
    Ok(write_atomic(path, text.as_bytes())?)
}

/// Writes a file through a temporary sibling `NAME.EXT.tmp` and a rename, so that a reader
/// never sees half a file. The error names the file that failed: the temporary one while it
/// is written, `path` if the rename fails; either way the temporary file is removed.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("mta-doc-atomic-{}", std::process::id()));
/// std::fs::create_dir_all(dir.join("a.json")).unwrap();
/// // A directory at the destination: the rename fails, and no `a.json.tmp` stays behind.
/// let e = mta::reproduce::write_atomic(&dir.join("a.json"), b"{}").unwrap_err();
/// assert_eq!(e.path, dir.join("a.json"));
/// assert!(!dir.join("a.json.tmp").exists());
/// mta::reproduce::write_atomic(&dir.join("b.json"), b"{}").unwrap();
/// assert_eq!(std::fs::read(dir.join("b.json")).unwrap(), b"{}");
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), AtomicWriteError> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    let at = |p: &Path| {
        let p = p.to_path_buf();
        move |source| AtomicWriteError { path: p, source }
    };
    let mut f = std::fs::File::create(&tmp).map_err(at(&tmp))?;
    if let Err(source) = f.write_all(bytes).and_then(|()| f.sync_all()) {
        // A half-written temporary file is no result.
        drop(f);
        let _ = std::fs::remove_file(&tmp);
        return Err(at(&tmp)(source));
    }
    drop(f);
    std::fs::rename(&tmp, path).map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        at(path)(source)
    })
}

/// The error of [`write_atomic`].
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", crate::error::shown(path))]
pub struct AtomicWriteError {
    /// The file the failing operation was on (the temporary file, or the destination of the
    /// rename).
    pub path: PathBuf,
    /// The I/O error.
    pub source: std::io::Error,
}

impl From<AtomicWriteError> for ReproduceError {
    fn from(e: AtomicWriteError) -> Self {
        ReproduceError::Io {
            path: e.path,
            source: e.source,
        }
    }
}

/// The table a figure prints: quantity, paper, ours, difference.
pub fn table(figure: Figure, metrics: &Metrics) -> String {
    let mut s = format!("{} — {}\n", figure.name(), figure.caption());
    let _ = writeln!(
        s,
        "{:<30} {:>12} {:>12} {:>12}  unit",
        "quantity", "paper", "ours", "difference"
    );
    for (name, mt) in metrics {
        let paper = mt.paper.map_or("—".to_string(), |p| format!("{p:.4}"));
        let diff = mt.paper.map_or("—".to_string(), |p| {
            if p != 0.0 {
                format!("{:+.1} %", 100.0 * (mt.ours - p) / p.abs())
            } else {
                format!("{:+.2e}", mt.ours - p)
            }
        });
        let _ = writeln!(
            s,
            "{name:<30} {paper:>12} {:>12.4} {diff:>12}  {}",
            mt.ours, mt.unit
        );
    }
    s
}

/// Everything `mta reproduce` produced.
#[derive(Clone, Debug)]
pub struct Reproduction {
    /// Metrics per figure.
    pub metrics: BTreeMap<Figure, Metrics>,
}

impl Reproduction {
    /// `metrics.json`: `{"fig09": {"<metric>": {"paper", "ours", "unit"}}, ...}`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut root = serde_json::Map::new();
        for (fig, ms) in &self.metrics {
            root.insert(
                fig.name().to_string(),
                serde_json::to_value(ms).expect("metrics serialize"),
            );
        }
        serde_json::Value::Object(root)
    }
}

/// Length of the shipped reproduction runs, s.
pub const DEFAULT_DURATION: f64 = 25.0;

/// Runs the figures `figures` with runs of `duration` seconds into `out`: per figure its CSV
/// and picture; `on_figure` is called with each figure's printed table.
pub fn reproduce_figures(
    out: &Path,
    figures: &[Figure],
    duration: f64,
    on_figure: impl FnMut(Figure, &str),
) -> Result<Reproduction, ReproduceError> {
    reproduce_figures_with(out, figures, duration, &Bars::hidden(), on_figure)
}

/// The `main` of the examples `fig09` ... `fig13`: runs `figure` for the duration given as
/// the first argument (default [`DEFAULT_DURATION`]) into `out/`, prints its table, and exits
/// with status 2 and one line on an error.
pub fn example_main(figure: Figure) {
    let duration = std::env::args()
        .nth(1)
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(DEFAULT_DURATION);
    let printed = reproduce_figures(Path::new("out"), &[figure], duration, |_, table| {
        println!("{table}")
    });
    if let Err(e) = printed {
        eprintln!("{}: {e}", figure.name());
        std::process::exit(2);
    }
}

/// [`reproduce_figures`] with progress bars: one for the figures, one for each run.
pub fn reproduce_figures_with(
    out: &Path,
    figures: &[Figure],
    duration: f64,
    bars: &Bars,
    mut on_figure: impl FnMut(Figure, &str),
) -> Result<Reproduction, ReproduceError> {
    std::fs::create_dir_all(out).map_err(|source| ReproduceError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let overall = bars.count("figures", figures.len());
    let mut records: BTreeMap<bool, Record> = BTreeMap::new();
    let mut all = BTreeMap::new();
    for &fig in figures {
        let sower = fig.needs_sower();
        let r = match records.entry(sower) {
            std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::btree_map::Entry::Vacant(e) => {
                e.insert(run_with_bar(&Case::paper(sower, duration), bars)?)
            }
        };
        let r = &*r;
        let ms = metrics(fig, r)?;
        let (header, cols) = figure_table(fig, r)?;
        write_csv(&out.join(format!("{}.csv", fig.name())), &header, &cols)?;
        let picture = out.join(format!("{}.png", fig.name()));
        via_tmp(&picture, |tmp| crate::figures::draw(fig, r, tmp))?;
        bars.suspend(|| on_figure(fig, &table(fig, &ms)));
        all.insert(fig, ms);
        overall.inc(1);
    }
    overall.finish_and_clear();
    Ok(Reproduction { metrics: all })
}

/// Runs in the ensemble of `mta reproduce` besides the nominal one.
pub const DEFAULT_ENSEMBLE: usize = 8;

/// The factors of the integrator's relative tolerance in an ensemble of `n` runs:
/// $1 + 10^{-6}$, $1 - 10^{-6}$, $1 + 2 \cdot 10^{-6}$, $1 - 2 \cdot 10^{-6}$, ...
pub fn ensemble_factors(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let k = (i / 2 + 1) as f64 * 1e-6;
            if i % 2 == 0 { 1.0 + k } else { 1.0 - k }
        })
        .collect()
}

/// Adds to the metrics of `rep`'s figures of the assembly (12 and 13) their [`Spread`] over
/// the nominal run and `runs` more whose relative tolerance is scaled by
/// [`ensemble_factors`]: a different sequence of steps, the same equations. The assembly on
/// the ploughed field passes rounding-level differences on from one wheel landing to the
/// next (docs/reproduction.md, "How reproducible these spectral numbers are"), so a single
/// run's spectral metrics hold to tens of percent; the ensemble says how far. The runs go in
/// parallel; an interruption stops them ([`ReproduceError::Interrupted`]).
pub fn add_ensemble(
    rep: &mut Reproduction,
    duration: f64,
    runs: usize,
    bars: &Bars,
) -> Result<(), ReproduceError> {
    use rayon::prelude::*;
    let figures: Vec<Figure> = rep
        .metrics
        .keys()
        .copied()
        .filter(|f| f.needs_sower())
        .collect();
    if runs == 0 || figures.is_empty() {
        return Ok(());
    }
    let nominal = Case::paper(true, duration);
    let bar = bars.count("ensemble runs", runs);
    let per_run: Vec<BTreeMap<Figure, Metrics>> = ensemble_factors(runs)
        .par_iter()
        .map(|&factor| {
            let r = run_case(&nominal.with_rtol_factor(factor))?;
            let ms = figures
                .iter()
                .map(|&fig| Ok((fig, metrics(fig, &r)?)))
                .collect::<Result<BTreeMap<_, _>, ReproduceError>>();
            bar.inc(1);
            ms
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();
    for fig in figures {
        let ms = rep.metrics.get_mut(&fig).expect("a figure of rep");
        for (name, mt) in ms.iter_mut() {
            let others = per_run
                .iter()
                .filter_map(|r| Some(r.get(&fig)?.get(name)?.ours));
            let values: Vec<f64> = std::iter::once(mt.ours).chain(others).collect();
            mt.ensemble = Spread::of(&values);
        }
    }
    Ok(())
}

/// The ensemble's spreads as a printed table (empty without an ensemble).
pub fn ensemble_table(rep: &Reproduction) -> String {
    let mut s = String::new();
    for (fig, ms) in &rep.metrics {
        let rows: Vec<_> = ms
            .iter()
            .filter_map(|(n, m)| Some((n, m.ensemble?, m.unit)))
            .collect();
        if let Some((_, first, _)) = rows.first() {
            let _ = writeln!(
                s,
                "{} — over {} runs (relative tolerance × 1 ± k·1e-6)",
                fig.name(),
                first.runs
            );
            let _ = writeln!(
                s,
                "{:<30} {:>12} {:>12} {:>12}  unit",
                "quantity", "median", "min", "max"
            );
            for (name, e, unit) in rows {
                let _ = writeln!(
                    s,
                    "{name:<30} {:>12.4} {:>12.4} {:>12.4}  {unit}",
                    e.median, e.min, e.max
                );
            }
            s.push('\n');
        }
    }
    s
}

/// Runs `case` with a bar of its simulated time.
fn run_with_bar(case: &Case, bars: &Bars) -> Result<Record, ReproduceError> {
    let bar = bars.time(&format!("{} run", case.name()), case.options.duration);
    let r = run_case_observed(case, |t| bar.set(t));
    bar.finish();
    r
}

/// Writes `path` through `write(tmp)` to a sibling `NAME.tmp.EXT` (same format by the
/// extension) and a rename, so that an interrupted run leaves no half-drawn picture.
fn via_tmp(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), ReproduceError>,
) -> Result<(), ReproduceError> {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("file");
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let tmp = path.with_file_name(format!("{stem}.tmp.{ext}"));
    if let Err(e) = write(&tmp) {
        // Best effort: what is left is a part of a file, never a result.
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|source| ReproduceError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// All five figures into `out` (see [`reproduce_figures`]), then `metrics.json` and
/// `report.md`, both written atomically.
pub fn reproduce(
    out: &Path,
    figures: &[Figure],
    duration: f64,
    ensemble: usize,
    on_figure: impl FnMut(Figure, &str),
) -> Result<Reproduction, ReproduceError> {
    reproduce_with(out, figures, duration, ensemble, &Bars::hidden(), on_figure)
}

/// [`reproduce`] with progress bars (see [`reproduce_figures_with`]). Every file is written
/// through a temporary sibling and a rename: an interruption
/// ([`ReproduceError::Interrupted`]) leaves complete files only.
pub fn reproduce_with(
    out: &Path,
    figures: &[Figure],
    duration: f64,
    ensemble: usize,
    bars: &Bars,
    on_figure: impl FnMut(Figure, &str),
) -> Result<Reproduction, ReproduceError> {
    let mut rep = reproduce_figures_with(out, figures, duration, bars, on_figure)?;
    add_ensemble(&mut rep, duration, ensemble, bars)?;
    let run = run_with_bar(&Case::paper(true, duration.min(10.0)), bars)?;
    via_tmp(&out.join("assembly.gif"), |tmp| {
        crate::figures::animate(&run, tmp)
    })?;
    // A signal after the last frame: the figures and the GIF are complete, the summary is not.
    if crate::interrupt::requested() {
        return Err(ReproduceError::Interrupted {
            t: run.t.last().copied().unwrap_or(0.0),
            run: "animation",
        });
    }
    let json = serde_json::to_string_pretty(&rep.to_json()).expect("json");
    let path = out.join("metrics.json");
    write_atomic(&path, json.as_bytes())?;
    let path = out.join("report.md");
    write_atomic(&path, report_markdown(&rep, duration).as_bytes())?;
    Ok(rep)
}

/// The report: per figure its picture and table.
pub fn report_markdown(rep: &Reproduction, duration: f64) -> String {
    let mut s = String::from("# Reproduction of figures 9-13\n\n");
    let _ = writeln!(
        s,
        "Galych, Antoshchenkov et al. (2021), DOI 10.15587/1729-4061.2021.225117. Runs of {duration} s at 2.8 m/s on the \
         field after ploughing, sampled at 200 Hz; the first part (a fifth, at most 5 s) is left out of amplitudes, \
         periods and spectra. Densities are one-sided Welch PSDs in (m/s²)²/Hz (the paper does not state its unit). \
         Generated by `mta reproduce`; the discussion is in docs/reproduction.md.\n"
    );
    for (fig, ms) in &rep.metrics {
        let _ = writeln!(
            s,
            "## {} — {}\n\n![{}]({}.png)\n",
            fig.name(),
            fig.caption(),
            fig.name(),
            fig.name()
        );
        let runs = ms.values().find_map(|m| m.ensemble).map(|e| e.runs);
        match runs {
            None => {
                let _ = writeln!(s, "| quantity | paper | ours | unit |\n|---|---|---|---|");
            }
            Some(n) => {
                let _ = writeln!(
                    s,
                    "| quantity | paper | ours | median over {n} runs [min, max] | unit |\n\
                     |---|---|---|---|---|"
                );
            }
        }
        for (name, mt) in ms {
            let paper = mt.paper.map_or("—".to_string(), |p| format!("{p}"));
            let spread = match (runs, mt.ensemble) {
                (None, _) => String::new(),
                (Some(_), Some(e)) => {
                    format!(" {:.4} [{:.4}, {:.4}] |", e.median, e.min, e.max)
                }
                (Some(_), None) => " — |".to_string(),
            };
            let _ = writeln!(
                s,
                "| {name} | {paper} | {:.4} |{spread} {} |",
                mt.ours, mt.unit
            );
        }
        s.push('\n');
    }
    s
}
