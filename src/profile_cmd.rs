//! `mta profile`: two-track ground profiles as CSV (`distance,left,right`, metres).
//!
//! * `mta profile generate --field KIND [--class C] [--seed S] [--length L] [--spacing DX]
//!   --out FILE.csv` samples a field of the terrain module ([`TerrainConfig`]: `paper-seedbed`,
//!   `paper-ploughed`, `iso8608`, `flat`) on its two track lines at `distance = j DX`,
//!   `j = 0 … round(L/DX) - 1` (one period of an ISO 8608 field with `L` its period length,
//!   the paper's 56 m statistics window by default for the others) and writes it with
//!   [`TwoTrackSamples::write_csv`].
//! * `mta profile analyse FILE.csv [--speed V] [--plot FILE.png] [--json]` reads such a file
//!   ([`TwoTrackSamples::read_csv`]; a non-uniform grid is resampled linearly onto a uniform
//!   one with the finest spacing of the file) and reports per track the range, median and
//!   standard deviation ([`ProfileStats`]), the spatial PSD (one-sided [`Periodogram`], mean
//!   removed, cycles/m, m³), its four highest amplitude peaks (cycles/m and Hz at `--speed`),
//!   and an ISO 8608 class estimate ([`iso8608_fit`], the class nearest on a log scale). With
//!   `--plot` a PNG/SVG of the profile and its PSD. `--json` prints one JSON object (see
//!   [`Analysis`]) instead of the text report.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use mta_models::ride;
use mta_models::terrain::iso8608::{N0, WAVINESS};
use mta_models::terrain::paper_fields::STATS_LENGTH;
use mta_models::terrain::{
    DEFAULT_TRACK, Iso8608Class, Iso8608Spec, LongitudinalProfile, Periodogram, ProfileStats,
    TerrainConfig, TwoTrackSamples,
};
use serde::Serialize;

use crate::plot::{Panel, Series, figure};

/// Lower edge of the band of the ISO 8608 fit, cycles/m.
pub const FIT_N_MIN: f64 = 0.011;
/// Upper edge of the band of the ISO 8608 fit, cycles/m.
pub const FIT_N_MAX: f64 = 2.83;
/// Number of spectral peaks reported per track (at most).
pub const PEAKS: usize = 4;
/// Peaks below this fraction of the largest amplitude are not reported.
pub const PEAK_FLOOR: f64 = 0.01;

/// Examples of `mta profile --help` (real commands, run from the repository root).
pub const EXAMPLES: &str = "\
Examples:
  mta profile generate --field iso8608 --class C --seed 1 --out c.csv
  mta profile generate --field paper-seedbed --out seedbed.csv
  mta profile analyse c.csv --plot c.png
  mta profile analyse seedbed.csv --speed 2.8 --json";

/// `mta profile`: generate or analyse a two-track profile CSV.
#[derive(Debug, Clone, Args)]
pub struct ProfileArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: ProfileAction,
    /// Nothing on stderr but errors (profiles take well under a second: no progress bar).
    #[arg(long, short, global = true)]
    pub quiet: bool,
}

/// The two modes of `mta profile`.
#[derive(Debug, Clone, Subcommand)]
pub enum ProfileAction {
    /// Write a two-track profile CSV `distance,left,right` sampled from a built-in field.
    #[command(after_help = "\
Examples:
  mta profile generate --field iso8608 --class C --seed 1 --out c.csv
  mta profile generate --field paper-ploughed --length 100 --spacing 0.02 --out ploughed.csv")]
    Generate(GenerateArgs),
    /// Statistics, spatial PSD and ISO 8608 class of a profile CSV.
    #[command(after_help = "\
Examples:
  mta profile analyse c.csv --plot c.png
  mta profile analyse c.csv --speed 3.5 --json")]
    Analyse(AnalyseArgs),
}

/// Options of `mta profile generate`.
#[derive(Debug, Clone, Args)]
pub struct GenerateArgs {
    /// The field: paper-seedbed, paper-ploughed, iso8608 or flat.
    #[arg(long, value_name = "KIND")]
    pub field: String,
    /// ISO 8608 class A ... H (iso8608 only) [default: C].
    #[arg(long, value_name = "C")]
    pub class: Option<String>,
    /// Seed of the ISO 8608 phases (iso8608 only) [default: 0].
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        value_parser = crate::error::whole_number::<u64>
    )]
    pub seed: Option<u64>,
    /// Length sampled, m (iso8608: also its period) [default: 250 for iso8608, else 56].
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub length: Option<f64>,
    /// Sample spacing, m.
    #[arg(
        long,
        value_name = "DX",
        default_value_t = 0.01,
        allow_negative_numbers = true
    )]
    pub spacing: f64,
    /// The CSV file to write.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
}

/// Options of `mta profile analyse`.
#[derive(Debug, Clone, Args)]
pub struct AnalyseArgs {
    /// The profile CSV (`distance,left,right`, metres).
    pub file: PathBuf,
    /// Speed at which spatial frequencies are also given in Hz, m/s.
    #[arg(
        long,
        value_name = "V",
        default_value_t = 2.8,
        allow_negative_numbers = true
    )]
    pub speed: f64,
    /// Also draw the profile and its PSD (PNG or SVG by the extension).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Print one JSON object instead of the text report.
    #[arg(long)]
    pub json: bool,
}

/// Errors of `mta profile`: one line naming the file or the option.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProfileError {
    /// A command-line value is out of range or unknown.
    #[error("{option} {value}: {reason}")]
    Argument {
        /// The option.
        option: &'static str,
        /// The value given.
        value: String,
        /// What is wrong.
        reason: String,
    },
    /// Building, reading or writing a profile failed.
    #[error("{0}")]
    Terrain(#[from] mta_models::terrain::TerrainError),
    /// The picture could not be drawn.
    #[error("{0}")]
    Plot(#[from] crate::plot::PlotError),
    /// A file could not be written.
    #[error("{}: {source}", crate::error::shown(path))]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

fn argument(option: &'static str, value: impl ToString, reason: impl Into<String>) -> ProfileError {
    ProfileError::Argument {
        option,
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// Runs `mta profile`.
pub fn run(args: &ProfileArgs) -> Result<(), ProfileError> {
    match &args.action {
        ProfileAction::Generate(g) => {
            let samples = generate(g)?;
            samples.write_csv(&g.out)?;
            Ok(())
        }
        ProfileAction::Analyse(a) => {
            if !(a.speed.is_finite() && a.speed > 0.0) {
                return Err(argument("--speed", a.speed, "must be a positive number"));
            }
            let samples = TwoTrackSamples::read_csv(&a.file)?;
            let analysis = analyse(&samples, a.speed, &a.file.display().to_string())?;
            if let Some(p) = &a.plot {
                plot(&analysis, p)?;
            }
            let text = if a.json {
                serde_json::to_string(&analysis).expect("analyses serialize") + "\n"
            } else {
                report(&analysis)
            };
            // A closed pipe (`| head`) is not an error.
            let _ = std::io::Write::write_all(&mut std::io::stdout().lock(), text.as_bytes());
            Ok(())
        }
    }
}

/// Samples the field asked for (see the module documentation).
pub fn generate(g: &GenerateArgs) -> Result<TwoTrackSamples, ProfileError> {
    let kind = g.field.as_str();
    let iso = kind == "iso8608";
    if !iso {
        if let Some(c) = &g.class {
            return Err(argument("--class", c, "applies to --field iso8608 only"));
        }
        if let Some(s) = g.seed {
            return Err(argument("--seed", s, "applies to --field iso8608 only"));
        }
    }
    let length = g.length.unwrap_or(if iso {
        Iso8608Spec::DEFAULT_LENGTH
    } else {
        STATS_LENGTH
    });
    if !(length.is_finite() && length > 0.0) {
        return Err(argument("--length", length, "must be a positive number"));
    }
    if !(g.spacing.is_finite() && g.spacing > 0.0) {
        return Err(argument(
            "--spacing",
            g.spacing,
            "must be a positive number",
        ));
    }
    let n = (length / g.spacing).round();
    if !(2.0..=1e8).contains(&n) {
        return Err(argument(
            "--spacing",
            g.spacing,
            format!("gives {n} samples over {length} m (2 to 1e8 allowed)"),
        ));
    }
    let track = DEFAULT_TRACK;
    let config = match kind {
        "paper-seedbed" => TerrainConfig::PaperSeedbed { track },
        "paper-ploughed" => TerrainConfig::PaperPloughed { track },
        "flat" => TerrainConfig::Flat { height: 0.0 },
        "iso8608" => {
            let class = g.class.clone().unwrap_or_else(|| "C".into());
            Iso8608Class::parse_field(&class, "class")
                .map_err(|_| argument("--class", &class, "expected a class letter A ... H"))?;
            TerrainConfig::Iso8608 {
                class,
                seed: g.seed.unwrap_or(0),
                length,
                n_min: Iso8608Spec::DEFAULT_N_MIN,
                n_max: Iso8608Spec::DEFAULT_N_MAX,
                correlation: 0.0,
                spacing: None,
                track,
            }
        }
        _ => {
            return Err(argument(
                "--field",
                kind,
                "unknown field (expected paper-seedbed, paper-ploughed, iso8608 or flat)",
            ));
        }
    };
    let field = config.build()?;
    let n = n as usize;
    Ok(TwoTrackSamples::sample_field(
        field.as_ref(),
        track,
        0.0,
        0.0,
        (n - 1) as f64 * g.spacing,
        g.spacing,
    )?)
}

/// A spectral peak of a track.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpatialPeak {
    /// Spatial frequency, cycles/m.
    pub n: f64,
    /// Temporal frequency at the analysis speed, Hz.
    pub f: f64,
    /// Amplitude of the harmonic (single-sided amplitude spectrum), m.
    pub amplitude: f64,
}

/// ISO 8608 fit of one track or of both.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Iso8608Fit {
    /// Fitted $G_d(n_0)$, m³.
    pub gd_n0: f64,
    /// The class whose geometric-mean $G_d(n_0)$ is nearest on a log scale.
    pub class: String,
}

/// Statistics and spectrum of one track.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackAnalysis {
    /// Range, median, mean, standard deviation, m.
    pub stats: ProfileStats,
    /// The highest amplitude peaks (local maxima of the amplitude spectrum above DC, at
    /// least [`PEAK_FLOOR`] of the largest amplitude), in frequency order.
    pub peaks: Vec<SpatialPeak>,
    /// ISO 8608 fit of this track.
    pub iso8608: Option<Iso8608Fit>,
    /// One-sided PSD, m³ (at [`Analysis::psd_frequency`]).
    pub psd: Vec<f64>,
}

/// What `mta profile analyse` reports (its `--json` object).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    /// The file analysed.
    pub file: String,
    /// Number of samples per track.
    pub samples: usize,
    /// Sample spacing, m.
    pub spacing: f64,
    /// Distance covered, m.
    pub length: f64,
    /// Whether the file's grid was non-uniform and resampled.
    pub resampled: bool,
    /// Speed used for the Hz frequencies, m/s.
    pub speed: f64,
    /// Left track.
    pub left: TrackAnalysis,
    /// Right track.
    pub right: TrackAnalysis,
    /// ISO 8608 fit of both tracks together (geometric mean of the two).
    pub iso8608: Option<Iso8608Fit>,
    /// PSD bin frequencies, cycles/m.
    pub psd_frequency: Vec<f64>,
    /// The distance grid, m (for the plot; not serialized).
    #[serde(skip)]
    pub distance: Vec<f64>,
    /// The left and right heights on the grid, m (for the plot; not serialized).
    #[serde(skip)]
    pub heights: (Vec<f64>, Vec<f64>),
}

/// The class whose $G_d(n_0)$ is nearest to `gd_n0` on a log scale.
pub fn nearest_class(gd_n0: f64) -> Iso8608Class {
    Iso8608Class::ALL
        .into_iter()
        .min_by(|a, b| {
            let da = (gd_n0.ln() - a.gd_n0().ln()).abs();
            let db = (gd_n0.ln() - b.gd_n0().ln()).abs();
            da.total_cmp(&db)
        })
        .expect("eight classes")
}

/// Fits $G_d(n_0)$ to a one-sided displacement PSD $G_k$ at $n_k$ with the waviness fixed
/// at $w = 2$, over the bins in $[0.011, 2.83]$ cycles/m: the weighted least-squares fit of
/// $G_k \approx G_d(n_0)\\,u_k$, $u_k = (n_k/n_0)^{-2}$, with weights $1/u_k$ (relative
/// errors), $G_d(n_0) = \sum_k G_k / \sum_k u_k$ — the class line holding the profile's
/// variance in the band. Exact for a profile generated from the class line; insensitive to
/// bins holding only rounding noise. `None` if no bin lies in the band or the PSD there is
/// zero.
pub fn iso8608_fit(frequency: &[f64], psd: &[f64]) -> Option<f64> {
    let (mut g, mut u) = (0.0, 0.0);
    for (&n, &p) in frequency.iter().zip(psd) {
        if n > 0.0 && (FIT_N_MIN..=FIT_N_MAX).contains(&n) {
            g += p;
            u += (n / N0).powf(-WAVINESS);
        }
    }
    (u > 0.0 && g > 0.0).then(|| g / u)
}

fn fit(gd: Option<f64>) -> Option<Iso8608Fit> {
    gd.filter(|g| g.is_finite() && *g > 0.0)
        .map(|gd_n0| Iso8608Fit {
            gd_n0,
            class: nearest_class(gd_n0).to_string(),
        })
}

fn track(h: &[f64], dx: f64, speed: f64) -> Option<(TrackAnalysis, Vec<f64>)> {
    let stats = ProfileStats::from_samples(h)?;
    let p = Periodogram::new(h, dx);
    let f_min = p.resolution() * 0.5;
    let a_max = p.amplitude.iter().skip(1).fold(0.0f64, |m, &a| m.max(a));
    let peaks = ride::highest_peaks(&p.frequency, &p.amplitude, PEAKS, f_min)
        .unwrap_or_default()
        .into_iter()
        .filter(|pk| pk.height >= PEAK_FLOOR * a_max)
        .map(|pk| SpatialPeak {
            n: pk.frequency,
            f: pk.frequency * speed,
            amplitude: pk.height,
        })
        .collect();
    let gd = iso8608_fit(&p.frequency, &p.psd);
    Some((
        TrackAnalysis {
            stats,
            peaks,
            iso8608: fit(gd),
            psd: p.psd,
        },
        p.frequency,
    ))
}

/// Analyses a profile (see the module documentation); `file` names it in the report.
pub fn analyse(s: &TwoTrackSamples, speed: f64, file: &str) -> Result<Analysis, ProfileError> {
    let n = s.distance.len();
    if n < 2 || s.left.len() != n || s.right.len() != n {
        return Err(argument(
            "FILE",
            file,
            "needs at least two rows of distance, left and right",
        ));
    }
    let (d0, d1) = (s.distance[0], s.distance[n - 1]);
    let dx = (d1 - d0) / (n - 1) as f64;
    // Finite distances can still span more than f64 holds (-1e308 to 1e308).
    if !(dx.is_finite() && dx > 0.0) {
        return Err(argument(
            "FILE",
            file,
            format!(
                "distances from {d0:e} to {d1:e}: the span (last - first distance) or the spacing is not finite and positive"
            ),
        ));
    }
    let uniform = s
        .distance
        .windows(2)
        .all(|w| ((w[1] - w[0]) - dx).abs() <= 1e-6 * dx);
    let (distance, left, right, dx) = if uniform {
        (s.distance.clone(), s.left.clone(), s.right.clone(), dx)
    } else {
        // The finest spacing of the file (at most 1e7 samples).
        let finest = s
            .distance
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let m = (((d1 - d0) / finest).round() as usize).clamp(n - 1, 10_000_000) + 1;
        let dx = (d1 - d0) / (m - 1) as f64;
        let (l, r) = s.clone().into_profiles()?;
        let grid: Vec<f64> = (0..m).map(|j| d0 + j as f64 * dx).collect();
        let left = grid.iter().map(|&x| l.h(x)).collect();
        let right = grid.iter().map(|&x| r.h(x)).collect();
        (grid, left, right, dx)
    };
    let bad = || {
        argument(
            "FILE",
            file,
            "heights must be finite (and at least two rows)",
        )
    };
    let (l, freq) = track(&left, dx, speed).ok_or_else(bad)?;
    let (r, _) = track(&right, dx, speed).ok_or_else(bad)?;
    // Finite heights can still overflow in their squares (±1e300): no inf or null reported.
    let overflows = |t: &TrackAnalysis| {
        let s = &t.stats;
        ![s.range, s.mean, s.std].iter().all(|x| x.is_finite())
            || !t.psd.iter().all(|p| p.is_finite())
    };
    if overflows(&l) || overflows(&r) {
        return Err(argument(
            "FILE",
            file,
            "heights too large: their range, standard deviation or spectral density overflows",
        ));
    }
    let both = match (&l.iso8608, &r.iso8608) {
        (Some(a), Some(b)) => Some((a.gd_n0 * b.gd_n0).sqrt()),
        _ => None,
    };
    Ok(Analysis {
        file: file.to_string(),
        samples: distance.len(),
        spacing: dx,
        length: d1 - d0,
        resampled: !uniform,
        speed,
        left: l,
        right: r,
        iso8608: fit(both),
        psd_frequency: freq,
        distance,
        heights: (left, right),
    })
}

/// The text report of an analysis.
pub fn report(a: &Analysis) -> String {
    let mut s = format!(
        "{}: {} samples every {:.6} m over {:.3} m{}\n\n",
        a.file,
        a.samples,
        a.spacing,
        a.length,
        if a.resampled {
            " (resampled onto a uniform grid)"
        } else {
            ""
        }
    );
    s.push_str("track  range, m  median, m  std, m    mean, m   G_d(n0), m^3  class\n");
    for (name, t) in [("left", &a.left), ("right", &a.right)] {
        let (gd, class) = t
            .iso8608
            .as_ref()
            .map_or(("-".to_string(), "-".to_string()), |f| {
                (format!("{:.4e}", f.gd_n0), f.class.clone())
            });
        s.push_str(&format!(
            "{name:<6} {:<9.5} {:<10.5} {:<9.5} {:<9.5} {gd:<13} {class}\n",
            t.stats.range, t.stats.median, t.stats.std, t.stats.mean
        ));
    }
    s.push_str(&format!(
        "\nspectral peaks (amplitude spectrum; Hz at {} m/s):\n",
        a.speed
    ));
    for (name, t) in [("left", &a.left), ("right", &a.right)] {
        let peaks: Vec<String> = t
            .peaks
            .iter()
            .map(|p| format!("{:.4} m at {:.4} c/m ({:.2} Hz)", p.amplitude, p.n, p.f))
            .collect();
        s.push_str(&format!("  {name:<6} {}\n", peaks.join(", ")));
    }
    match &a.iso8608 {
        Some(f) => s.push_str(&format!(
            "\nISO 8608 (w = 2, {FIT_N_MIN}-{FIT_N_MAX} cycles/m): G_d(n0) = {:.4e} m^3, class {}\n",
            f.gd_n0, f.class
        )),
        None => s.push_str("\nISO 8608: no spectral content in 0.011-2.83 cycles/m\n"),
    }
    s
}

/// Draws the profile (both tracks) and its PSD (log scale, DC left out) into `path`.
pub fn plot(a: &Analysis, path: &Path) -> Result<(), ProfileError> {
    let psd_series = |label: &str, psd: &[f64]| Series {
        label: label.into(),
        x: a.psd_frequency.iter().skip(1).copied().collect(),
        y: psd.iter().skip(1).copied().collect(),
    };
    let panels = [
        Panel {
            title: "profile".into(),
            x_label: "distance, m".into(),
            y_label: "h, m".into(),
            series: vec![
                Series {
                    label: "left".into(),
                    x: a.distance.clone(),
                    y: a.heights.0.clone(),
                },
                Series {
                    label: "right".into(),
                    x: a.distance.clone(),
                    y: a.heights.1.clone(),
                },
            ],
            log_y: false,
        },
        Panel {
            title: "spatial PSD (periodogram)".into(),
            x_label: "n, cycles/m".into(),
            y_label: "G_d, m^3".into(),
            series: vec![
                psd_series("left", &a.left.psd),
                psd_series("right", &a.right.psd),
            ],
            log_y: true,
        },
    ];
    let title = match &a.iso8608 {
        Some(f) => format!("{} (ISO 8608 class {})", a.file, f.class),
        None => a.file.clone(),
    };
    Ok(figure(path, &title, &panels, (1000, 800))?)
}
