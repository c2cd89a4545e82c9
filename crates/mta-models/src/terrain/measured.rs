//! Measured two-track profiles in CSV: `distance,left,right` (metres).
//!
//! # File format
//!
//! A header row naming the columns `distance`, `left` and `right` (any
//! order; extra columns are ignored; surrounding spaces are trimmed; lines
//! starting with `#` are comments), then one row per station: the distance
//! along the track and the heights of the left and right tracks there, all
//! in metres. Distances must be finite and strictly increasing, with a
//! finite span (last minus first distance: `-1e308` to `1e308` overflows),
//! heights finite, and at least two rows are required. Between stations the heights
//! are linearly interpolated; beyond the first and last station they are
//! held constant (see [`SampledProfile`]).

use super::{HeightField, LongitudinalProfile, SampledProfile, TerrainError, TwoTrack};
use crate::number_text::short;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Minimum number of data rows in a profile file.
pub const MIN_ROWS: usize = 2;

/// The three columns of a two-track profile, as read from or written to
/// CSV.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TwoTrackSamples {
    /// Distance along the track, metres (strictly increasing).
    pub distance: Vec<f64>,
    /// Left-track height, metres.
    pub left: Vec<f64>,
    /// Right-track height, metres.
    pub right: Vec<f64>,
}

impl TwoTrackSamples {
    /// Reads a profile file.
    ///
    /// # Errors
    /// [`TerrainError::Io`] if the file cannot be opened, otherwise the
    /// errors of [`from_reader`](Self::from_reader).
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Self, TerrainError> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|source| TerrainError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_reader(file, path)
    }

    /// Parses CSV text from `reader`; `path` only labels errors.
    ///
    /// # Errors
    /// [`TerrainError::MissingColumn`], [`TerrainError::NotANumber`],
    /// [`TerrainError::NonFinite`], [`TerrainError::NotIncreasing`],
    /// [`TerrainError::TooFewRows`] or [`TerrainError::Csv`] (also for a
    /// distance span that is not finite), each naming the file and, where it
    /// applies, the line and column.
    pub fn from_reader(reader: impl Read, path: impl AsRef<Path>) -> Result<Self, TerrainError> {
        let path: PathBuf = path.as_ref().to_path_buf();
        let csv_err = |e: csv::Error, path: &PathBuf| TerrainError::Csv {
            path: path.clone(),
            line: e.position().map(|p| p.line()),
            message: e.to_string(),
        };
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(reader);
        let header = rdr.headers().map_err(|e| csv_err(e, &path))?.clone();
        let find = |name: &'static str| {
            header
                .iter()
                .position(|h| h.eq_ignore_ascii_case(name))
                .ok_or_else(|| TerrainError::MissingColumn {
                    path: path.clone(),
                    column: name,
                })
        };
        let cols = [find("distance")?, find("left")?, find("right")?];
        let names = ["distance", "left", "right"];
        let mut out = Self::default();
        let mut first_line = 0;
        let mut record = csv::StringRecord::new();
        loop {
            match rdr.read_record(&mut record) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => return Err(csv_err(e, &path)),
            }
            let line = record.position().map_or(0, |p| p.line());
            let mut vals = [0.0; 3];
            for (k, (&c, &name)) in cols.iter().zip(&names).enumerate() {
                let text = record.get(c).unwrap_or("");
                let v: f64 = text.parse().map_err(|_| TerrainError::NotANumber {
                    path: path.clone(),
                    line,
                    column: name,
                    index: c + 1,
                    value: text.to_owned(),
                })?;
                if !v.is_finite() {
                    return Err(TerrainError::NonFinite {
                        path: path.clone(),
                        line,
                        column: name,
                        index: c + 1,
                        value: v,
                    });
                }
                vals[k] = v;
            }
            if let Some(&prev) = out.distance.last()
                && vals[0] <= prev
            {
                return Err(TerrainError::NotIncreasing {
                    path: path.clone(),
                    line,
                    index: cols[0] + 1,
                    previous: prev,
                    value: vals[0],
                });
            }
            if let Some(&first) = out.distance.first()
                && !(vals[0] - first).is_finite()
            {
                return Err(TerrainError::Csv {
                    path: path.clone(),
                    line: Some(line),
                    message: format!(
                        "column {} (`distance`): the span from {} (line {first_line}) to {} is not finite (it overflows f64)",
                        cols[0] + 1,
                        short(first),
                        short(vals[0])
                    ),
                });
            }
            if out.distance.is_empty() {
                first_line = line;
            }
            out.distance.push(vals[0]);
            out.left.push(vals[1]);
            out.right.push(vals[2]);
        }
        if out.distance.len() < MIN_ROWS {
            return Err(TerrainError::TooFewRows {
                path,
                rows: out.distance.len(),
                min: MIN_ROWS,
            });
        }
        Ok(out)
    }

    /// Samples two profiles at $s_j = s_0 + j\\,\Delta s$ for all
    /// $s_j \le s_0 + L$ (`start`, `length`, `step` in metres).
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] for a non-finite `start`, a
    /// negative or non-finite `length`, a non-positive `step`, or more than
    /// $10^8$ samples.
    pub fn sample<L: LongitudinalProfile + ?Sized, R: LongitudinalProfile + ?Sized>(
        left: &L,
        right: &R,
        start: f64,
        length: f64,
        step: f64,
    ) -> Result<Self, TerrainError> {
        super::error::finite("start", start)?;
        if !(length.is_finite() && length >= 0.0) {
            return Err(TerrainError::InvalidParameter {
                field: "length",
                value: length,
                reason: "must be finite and >= 0",
            });
        }
        super::error::positive("step", step)?;
        let count = (length / step * (1.0 + 1e-12)).floor() + 1.0;
        if count > 1e8 {
            return Err(TerrainError::InvalidParameter {
                field: "step",
                value: step,
                reason: "too small for the length (more than 1e8 samples)",
            });
        }
        let count = count as usize;
        let mut out = Self {
            distance: Vec::with_capacity(count),
            left: Vec::with_capacity(count),
            right: Vec::with_capacity(count),
        };
        for j in 0..count {
            let s = start + j as f64 * step;
            out.distance.push(s);
            out.left.push(left.h(s));
            out.right.push(right.h(s));
        }
        Ok(out)
    }

    /// Samples both tracks of a [`TwoTrack`] in its own distance $s$ (see
    /// [`sample`](Self::sample)).
    ///
    /// # Errors
    /// As [`sample`](Self::sample).
    pub fn sample_two_track<L: LongitudinalProfile, R: LongitudinalProfile>(
        field: &TwoTrack<L, R>,
        start: f64,
        length: f64,
        step: f64,
    ) -> Result<Self, TerrainError> {
        Self::sample(field.left(), field.right(), start, length, step)
    }

    /// Samples any height field along the two track lines
    /// $y = y_c \pm b/2$ (left: $+$), at $x_j = x_0 + j\\,\Delta x$ for all
    /// $x_j \le x_0 + L$; the `distance` column holds $x_j$. Works for a
    /// `Box<dyn HeightField>` built from a [`TerrainConfig`](super::TerrainConfig).
    ///
    /// # Errors
    /// As [`sample`](Self::sample), plus [`TerrainError::InvalidParameter`]
    /// for a non-positive `track` or a non-finite `centre_y`.
    pub fn sample_field<F: HeightField + ?Sized>(
        field: &F,
        track: f64,
        centre_y: f64,
        start: f64,
        length: f64,
        step: f64,
    ) -> Result<Self, TerrainError> {
        let half = 0.5 * super::error::positive("track", track)?;
        let yc = super::error::finite("centre_y", centre_y)?;
        let left = Line {
            field,
            y: yc + half,
        };
        let right = Line {
            field,
            y: yc - half,
        };
        Self::sample(&left, &right, start, length, step)
    }

    /// Writes `distance,left,right` CSV (header included, full `f64`
    /// round-trip precision) to `writer`; `path` only labels errors.
    ///
    /// # Errors
    /// [`TerrainError::Io`] or [`TerrainError::Csv`].
    pub fn to_writer(
        &self,
        writer: impl Write,
        path: impl AsRef<Path>,
    ) -> Result<(), TerrainError> {
        let path = path.as_ref();
        let mut w = csv::Writer::from_writer(writer);
        let to_err = |e: csv::Error| match e.into_kind() {
            csv::ErrorKind::Io(source) => TerrainError::Io {
                path: path.to_path_buf(),
                source,
            },
            other => TerrainError::Csv {
                path: path.to_path_buf(),
                line: None,
                message: format!("{other:?}"),
            },
        };
        w.write_record(["distance", "left", "right"])
            .map_err(to_err)?;
        let n = self
            .distance
            .len()
            .min(self.left.len())
            .min(self.right.len());
        for j in 0..n {
            w.write_record([
                self.distance[j].to_string(),
                self.left[j].to_string(),
                self.right[j].to_string(),
            ])
            .map_err(to_err)?;
        }
        w.flush().map_err(|source| TerrainError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Writes the profile to the file `path` (created or truncated).
    ///
    /// # Errors
    /// [`TerrainError::Io`] or [`TerrainError::Csv`].
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), TerrainError> {
        let path = path.as_ref();
        let file = std::fs::File::create(path).map_err(|source| TerrainError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        self.to_writer(std::io::BufWriter::new(file), path)
    }

    /// The left and right tracks as interpolated profiles.
    ///
    /// # Errors
    /// [`TerrainError::InvalidSamples`] if the columns are inconsistent
    /// (only possible for hand-built values).
    pub fn into_profiles(self) -> Result<(SampledProfile, SampledProfile), TerrainError> {
        let left = SampledProfile::new(self.distance.clone(), self.left)?;
        let right = SampledProfile::new(self.distance, self.right)?;
        Ok((left, right))
    }

    /// A two-track height field with the given track width (metres).
    ///
    /// # Errors
    /// As [`into_profiles`](Self::into_profiles) and [`TwoTrack::new`].
    pub fn into_two_track(
        self,
        track: f64,
    ) -> Result<TwoTrack<SampledProfile, SampledProfile>, TerrainError> {
        let (l, r) = self.into_profiles()?;
        TwoTrack::new(l, r, track)
    }
}

/// Reads a profile file into a two-track height field (linear
/// interpolation, constant continuation outside the data).
///
/// # Errors
/// As [`TwoTrackSamples::read_csv`] and [`TwoTrack::new`].
pub fn read_two_track_csv(
    path: impl AsRef<Path>,
    track: f64,
) -> Result<TwoTrack<SampledProfile, SampledProfile>, TerrainError> {
    TwoTrackSamples::read_csv(path)?.into_two_track(track)
}

/// A height field seen along the line $y = $ const, as a profile in $x$.
struct Line<'a, F: ?Sized> {
    field: &'a F,
    y: f64,
}

impl<F: HeightField + ?Sized> std::fmt::Debug for Line<'_, F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Line")
            .field("y", &self.y)
            .finish_non_exhaustive()
    }
}

impl<F: HeightField + ?Sized> LongitudinalProfile for Line<'_, F> {
    fn h(&self, s: f64) -> f64 {
        self.field.h(s, self.y)
    }
    fn slope(&self, s: f64) -> f64 {
        self.field.gradient(s, self.y).0
    }
}
