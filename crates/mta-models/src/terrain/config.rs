//! Serde-readable choice of ground and the constructor of its height field.

use super::error::{finite, positive};
use super::{
    Flat, HeightField, Iso8608Class, Iso8608Spec, PaperField, TerrainError, TwoTrackSamples,
};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Default track width of the two-track fields, metres: the KhTZ-242K class
/// estimate of about 1.86 m (MODELS.md, section 3). Set it to the vehicle's
/// track so the wheels run on the track lines.
pub const DEFAULT_TRACK: f64 = 1.86;

fn default_track() -> f64 {
    DEFAULT_TRACK
}
fn default_length() -> f64 {
    Iso8608Spec::DEFAULT_LENGTH
}
fn default_n_min() -> f64 {
    Iso8608Spec::DEFAULT_N_MIN
}
fn default_n_max() -> f64 {
    Iso8608Spec::DEFAULT_N_MAX
}

/// The kind of ground to build, tagged by `kind` with kebab-case names.
///
/// Field names are snake_case; every field except `class` (for
/// `iso8608`) and `path` (for `csv`) has a default. Unknown fields are
/// rejected. In TOML:
///
/// ```toml
/// [terrain]
/// kind = "iso8608"
/// class = "C"
/// seed = 7
/// length = 250.0
/// ```
///
/// | `kind` | fields (default) |
/// |---|---|
/// | `flat` | `height` (0) |
/// | `paper-seedbed` | `track` (1.86) |
/// | `paper-ploughed` | `track` (1.86) |
/// | `iso8608` | `class` (required, `A`..`H`), `seed` (0), `length` (250 m), `n_min` (0.011 cycles/m), `n_max` (2.83 cycles/m), `correlation` (0), `spacing` (auto), `track` (1.86) |
/// | `csv` | `path` (required, file `distance,left,right`), `track` (1.86) |
///
/// All two-track kinds put the track lines at $y = \pm$`track`/2 and use
/// $s = x$.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
#[non_exhaustive]
pub enum TerrainConfig {
    /// Horizontal ground ([`Flat`]).
    Flat {
        /// Ground height, metres.
        #[serde(default)]
        height: f64,
    },
    /// The paper's field prepared for sowing ([`PaperField::Seedbed`]).
    PaperSeedbed {
        /// Track width, metres.
        #[serde(default = "default_track")]
        track: f64,
    },
    /// The paper's field after ploughing ([`PaperField::Ploughed`]).
    PaperPloughed {
        /// Track width, metres.
        #[serde(default = "default_track")]
        track: f64,
    },
    /// A random ISO 8608 two-track profile ([`Iso8608Spec`]).
    Iso8608 {
        /// Class letter `A` ... `H` (case-insensitive).
        class: String,
        /// Seed of the phase generator.
        #[serde(default)]
        seed: u64,
        /// Period length, metres.
        #[serde(default = "default_length")]
        length: f64,
        /// Lower band edge, cycles/m.
        #[serde(default = "default_n_min")]
        n_min: f64,
        /// Upper band edge, cycles/m.
        #[serde(default = "default_n_max")]
        n_max: f64,
        /// Left–right correlation in $[0, 1]$.
        #[serde(default)]
        correlation: f64,
        /// Grid spacing, metres (`None`: automatic).
        #[serde(default)]
        spacing: Option<f64>,
        /// Track width, metres.
        #[serde(default = "default_track")]
        track: f64,
    },
    /// A measured profile from CSV ([`TwoTrackSamples`]).
    Csv {
        /// The file.
        path: PathBuf,
        /// Track width, metres.
        #[serde(default = "default_track")]
        track: f64,
    },
}

impl Default for TerrainConfig {
    fn default() -> Self {
        Self::Flat { height: 0.0 }
    }
}

impl TerrainConfig {
    /// The `kind` tag of this configuration.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Flat { .. } => "flat",
            Self::PaperSeedbed { .. } => "paper-seedbed",
            Self::PaperPloughed { .. } => "paper-ploughed",
            Self::Iso8608 { .. } => "iso8608",
            Self::Csv { .. } => "csv",
        }
    }

    /// Track width of the two-track kinds, `None` for `flat`.
    pub fn track(&self) -> Option<f64> {
        match self {
            Self::Flat { .. } => None,
            Self::PaperSeedbed { track }
            | Self::PaperPloughed { track }
            | Self::Iso8608 { track, .. }
            | Self::Csv { track, .. } => Some(*track),
        }
    }

    /// The ISO 8608 specification of an `iso8608` configuration (`None` for the other kinds).
    ///
    /// # Errors
    /// [`TerrainError::UnknownClass`] for a class other than `A` ... `H`.
    pub fn iso8608_spec(&self) -> Option<Result<Iso8608Spec, TerrainError>> {
        let Self::Iso8608 {
            class,
            seed,
            length,
            n_min,
            n_max,
            correlation,
            spacing,
            ..
        } = self
        else {
            return None;
        };
        Some(
            Iso8608Class::parse_field(class, "class").map(|class| Iso8608Spec {
                class,
                length: *length,
                n_min: *n_min,
                n_max: *n_max,
                seed: *seed,
                correlation: *correlation,
                spacing: *spacing,
            }),
        )
    }

    /// The configuration with every value that a build derives made explicit: for `iso8608`
    /// the grid spacing actually used ([`Iso8608Spec::grid_spacing`]), which builds the same
    /// field again; the other kinds unchanged.
    ///
    /// # Errors
    /// As [`build`](Self::build) for `iso8608`.
    pub fn resolved(&self) -> Result<Self, TerrainError> {
        let mut out = self.clone();
        if let (Some(spec), Self::Iso8608 { spacing, .. }) = (self.iso8608_spec(), &mut out) {
            *spacing = Some(spec?.grid_spacing()?);
        }
        Ok(out)
    }

    /// Builds the height field; a relative CSV `path` is taken relative to
    /// the current directory.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] or [`TerrainError::UnknownClass`]
    /// naming the offending field, or the CSV errors of
    /// [`TwoTrackSamples::read_csv`].
    pub fn build(&self) -> Result<Box<dyn HeightField>, TerrainError> {
        self.build_relative_to(Path::new(""))
    }

    /// Builds the height field; a relative CSV `path` is resolved against
    /// `base` (e.g. the directory of the configuration file).
    ///
    /// # Errors
    /// As [`build`](Self::build).
    pub fn build_relative_to(&self, base: &Path) -> Result<Box<dyn HeightField>, TerrainError> {
        self.build_with(base, None)
    }

    /// Builds the height field for a run whose wheels and working bodies stay at $x$ in
    /// `x` (metres): the paper's harmonic fields are tabulated there
    /// ([`PaperField::two_track_tabulated`]: heights within 1 nm, slopes within 1e-6 of
    /// the exact field, the exact field outside), the other kinds are built as by
    /// [`build_relative_to`](Self::build_relative_to) (their profiles are already cheap
    /// tables or constants).
    ///
    /// # Errors
    /// As [`build`](Self::build), and [`TerrainError::InvalidParameter`] (fields `start`,
    /// `end`) for a range that is not finite and increasing.
    pub fn build_for(
        &self,
        base: &Path,
        x: Range<f64>,
    ) -> Result<Box<dyn HeightField>, TerrainError> {
        self.build_with(base, Some(x))
    }

    fn build_with(
        &self,
        base: &Path,
        x: Option<Range<f64>>,
    ) -> Result<Box<dyn HeightField>, TerrainError> {
        let paper = |field: PaperField, track: f64| -> Result<Box<dyn HeightField>, _> {
            let track = positive("track", track)?;
            Ok(match &x {
                Some(x) => Box::new(field.two_track_tabulated(track, x.clone())?),
                None => Box::new(field.two_track(track)?),
            })
        };
        Ok(match self {
            Self::Flat { height } => Box::new(Flat::new(finite("height", *height)?)),
            Self::PaperSeedbed { track } => paper(PaperField::Seedbed, *track)?,
            Self::PaperPloughed { track } => paper(PaperField::Ploughed, *track)?,
            Self::Iso8608 { track, .. } => {
                let spec = self.iso8608_spec().expect("an iso8608 field")?;
                let track = positive("track", *track)?;
                Box::new(spec.two_track(track)?)
            }
            Self::Csv { path, track } => {
                let track = positive("track", *track)?;
                let full = if path.is_relative() {
                    base.join(path)
                } else {
                    path.clone()
                };
                Box::new(TwoTrackSamples::read_csv(&full)?.into_two_track(track)?)
            }
        })
    }
}
