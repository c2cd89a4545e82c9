//! The paper's two measured fields (Sec. 5.1), rebuilt as two-track spatial
//! harmonic profiles.
//!
//! The paper reports, for each field, the range ($\max - \min$), median and
//! standard deviation of the profile height and the two dominant harmonics
//! of its spectrum, at the working speed $v_0 = 2.8$ m/s:
//!
//! | field | range | median | std | stated harmonics |
//! |---|---|---|---|---|
//! | after ploughing ([`PaperField::Ploughed`]) | 0.135 m | 0.0503 m | 0.03 m | 0.03 m at 1.5 Hz, 0.004 m at 15.6 Hz |
//! | prepared for sowing ([`PaperField::Seedbed`]) | 0.115 m | 0.0252 m | 0.025 m | 0.02 m at 12.7 Hz, 0.004 m at 24.8 Hz |
//!
//! # Why harmonics had to be added
//!
//! A sum of sines has variance $\sum_k A_k^2/2$. The stated pairs alone give
//! a standard deviation of only 0.0214 m (ploughed) and 0.0144 m (seedbed),
//! and a range of at most $2\sum_k A_k$ = 0.068 m and 0.048 m: roughly half
//! of the variance and range is missing in both fields.
//!
//! * **The missing variance** needs one harmonic of about 0.029 m, as large
//!   as the largest stated one. Anywhere in the band the paper's spectra
//!   show, it would have been reported as a dominant harmonic, so it is
//!   placed at **0.05 Hz at 2.8 m/s, a 56 m long-wave undulation**: one
//!   cycle per 20 s record, i.e. the first bin next to DC of such a record's
//!   spectrum, where a mean-/trend-removed spectral estimate does not show
//!   a peak. Its slope ($2\pi A n \approx 0.003$) is negligible, and the
//!   tractor rides it quasi-statically, so it adds no response peak.
//! * **The missing range** (the paper's range/std ratio is 4.5–4.6, more
//!   than sines of so unequal amplitudes reach) needs two more small
//!   harmonics. They are kept **below the smaller stated amplitude (0.004
//!   m)**, so the stated pair stays the pair of dominant peaks, and they are
//!   put at **15.9 Hz and 23.44 Hz, the two largest peaks of the tractor's
//!   vertical acceleration spectrum (Fig. 11)**: a tractor body has no mode
//!   near those frequencies, so such response peaks can only be forced by
//!   ground content there (at 2.8 m/s: wavelengths 0.176 m and 0.119 m).
//!   The other Fig. 11 peaks (35.3, 42.87 Hz) are not needed for the
//!   statistics and are left out (fewest harmonics). None of the stated
//!   harmonics or their sums/differences produces 15.9 or 23.44 Hz, so
//!   without these additions Fig. 11 could not be reproduced.
//! * **The median** comes from a constant offset $h_0$ (the profile's
//!   oscillating part has a median near 0).
//!
//! Amplitude of the undulation: chosen so that the standard deviation is
//! met exactly, $A_u = \sqrt{2\sigma^2 - \sum_{k\ne u} A_k^2}$ (rounded to
//! 0.1 mm). Phases: deterministic, every harmonic has its crest at
//! $s_c = 14$ m ($t = 5$ s at 2.8 m/s), $\varphi_k = \pi/2 - 2\pi n_k s_c$,
//! so all crests coincide once and the troughs nearly coincide about 28 m
//! later, which is what produces the large range.
//!
//! ## Ploughed field (after ploughing), offset $h_0 = 0.0504$ m
//!
//! | $A_k$ (m) | $f_k$ at 2.8 m/s (Hz) | $n_k$ (1/m) | origin |
//! |---|---|---|---|
//! | 0.030 | 1.5 | 0.5357 | paper |
//! | 0.004 | 15.6 | 5.571 | paper |
//! | 0.0296 | 0.05 | 0.01786 | added: long-wave undulation (variance) |
//! | 0.0022 | 15.9 | 5.679 | added: Fig. 11 peak (range) |
//! | 0.0022 | 23.44 | 8.371 | added: Fig. 11 peak (range) |
//!
//! ## Seedbed (prepared for sowing), offset $h_0 = 0.0253$ m
//!
//! | $A_k$ (m) | $f_k$ at 2.8 m/s (Hz) | $n_k$ (1/m) | origin |
//! |---|---|---|---|
//! | 0.020 | 12.7 | 4.536 | paper |
//! | 0.004 | 24.8 | 8.857 | paper |
//! | 0.0285 | 0.05 | 0.01786 | added: long-wave undulation (variance) |
//! | 0.0032 | 15.9 | 5.679 | added: Fig. 11 peak (range) |
//! | 0.0032 | 23.44 | 8.371 | added: Fig. 11 peak (range) |
//!
//! # Left and right tracks
//!
//! The paper sets the two sides separately but gives one set of statistics.
//! The right track is the left one displaced along the track,
//! $h_r(s) = h_l(s + d)$, with $d$ half a wavelength of the field's dominant
//! stated harmonic ($d = v_0/(2 f_1)$: 0.9333 m ploughed, 0.1102 m seedbed),
//! so that harmonic is in anti-phase across the tracks and excites roll (for
//! the ploughed field at 1.5 Hz, near the tractor's 0.63 s roll period of
//! Fig. 9 a). A displacement does not change the amplitude spectrum, and the
//! statistics of both tracks stay within 1 % of each other.
//!
//! # Statistics window
//!
//! Statistics are taken over $s \in [0, 56)$ m
//! ([`STATS_LENGTH`]), the distance covered in 20 s at 2.8 m/s and one
//! full period of the undulation. All frequencies are multiples of 0.01 Hz,
//! so the whole field repeats every 280 m (100 s at 2.8 m/s); its
//! statistics over a full period are also within 5 % (tested).

use super::{
    HarmonicProfile, ProfileStats, TabulatedProfile, TerrainError, TimeHarmonic, TwoTrack, stats,
};
use std::f64::consts::{FRAC_PI_2, TAU};
use std::ops::Range;

/// Nominal working speed of the paper's experiments, m/s.
pub const NOMINAL_SPEED: f64 = 2.8;

/// Length over which [`PaperField::statistics`] is evaluated, metres (20 s
/// at [`NOMINAL_SPEED`]).
pub const STATS_LENGTH: f64 = 56.0;

/// Period of both fields, metres (100 s at [`NOMINAL_SPEED`]).
pub const PERIOD: f64 = 280.0;

/// Distance at which every harmonic of a field has its crest, metres.
pub const CREST_DISTANCE: f64 = 14.0;

/// Height error allowed to [`PaperField::two_track_tabulated`], metres (1 nm: a tyre force
/// error of 0.5 mN at 450 kN/m).
pub const TABLE_HEIGHT_TOLERANCE: f64 = 1e-9;

/// Slope error allowed to [`PaperField::two_track_tabulated`] (a tilt of the contact normal
/// by 1 µrad).
pub const TABLE_SLOPE_TOLERANCE: f64 = 1e-6;

/// Samples per metre used by [`PaperField::statistics`].
const SAMPLES_PER_METRE: f64 = 1000.0;

/// One harmonic of a paper field, at [`NOMINAL_SPEED`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldHarmonic {
    /// Amplitude, metres.
    pub amplitude: f64,
    /// Frequency at 2.8 m/s, Hz.
    pub frequency: f64,
    /// `true` if the paper states this harmonic, `false` if it was added
    /// here to meet the statistics.
    pub stated: bool,
}

const fn hk(amplitude: f64, frequency: f64, stated: bool) -> FieldHarmonic {
    FieldHarmonic {
        amplitude,
        frequency,
        stated,
    }
}

const PLOUGHED: [FieldHarmonic; 5] = [
    hk(0.030, 1.5, true),
    hk(0.004, 15.6, true),
    hk(0.0296, 0.05, false),
    hk(0.0022, 15.9, false),
    hk(0.0022, 23.44, false),
];

const SEEDBED: [FieldHarmonic; 5] = [
    hk(0.020, 12.7, true),
    hk(0.004, 24.8, true),
    hk(0.0285, 0.05, false),
    hk(0.0032, 15.9, false),
    hk(0.0032, 23.44, false),
];

/// Range, median and standard deviation reported by the paper.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FieldTargets {
    /// Range $\max h - \min h$, metres.
    pub range: f64,
    /// Median of $h$, metres.
    pub median: f64,
    /// Standard deviation of $h$, metres.
    pub std: f64,
}

/// Statistics of both tracks of a rebuilt field over [`STATS_LENGTH`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FieldStatistics {
    /// Left track.
    pub left: ProfileStats,
    /// Right track.
    pub right: ProfileStats,
}

/// The two fields of the paper's Sec. 5.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PaperField {
    /// The field after ploughing (Figs. 5–6).
    Ploughed,
    /// The field prepared for sowing (Figs. 7–8).
    Seedbed,
}

impl PaperField {
    /// Both fields.
    pub const ALL: [Self; 2] = [Self::Ploughed, Self::Seedbed];

    /// Short name (`paper-ploughed`, `paper-seedbed`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Ploughed => "paper-ploughed",
            Self::Seedbed => "paper-seedbed",
        }
    }

    /// The paper's range, median and standard deviation.
    pub fn targets(self) -> FieldTargets {
        match self {
            Self::Ploughed => FieldTargets {
                range: 0.135,
                median: 0.0503,
                std: 0.03,
            },
            Self::Seedbed => FieldTargets {
                range: 0.115,
                median: 0.0252,
                std: 0.025,
            },
        }
    }

    /// All harmonics of the rebuilt field, stated ones first (see the
    /// module tables).
    pub fn harmonics(self) -> &'static [FieldHarmonic] {
        match self {
            Self::Ploughed => &PLOUGHED,
            Self::Seedbed => &SEEDBED,
        }
    }

    /// The constant offset $h_0$ that sets the median, metres.
    pub fn offset(self) -> f64 {
        match self {
            Self::Ploughed => 0.0504,
            Self::Seedbed => 0.0253,
        }
    }

    /// Displacement $d$ of the right track relative to the left one:
    /// $h_r(s) = h_l(s + d)$, metres.
    pub fn right_shift(self) -> f64 {
        NOMINAL_SPEED / (2.0 * self.harmonics()[0].frequency)
    }

    /// The harmonics as eq. (20) time-domain terms for a wheel on the left
    /// track crossing $s = 0$ at $t = 0$ at 2.8 m/s.
    pub fn time_harmonics(self) -> Vec<TimeHarmonic> {
        self.harmonics()
            .iter()
            .map(|h| TimeHarmonic {
                amplitude: h.amplitude,
                frequency: h.frequency,
                phase: (FRAC_PI_2 - TAU * h.frequency / NOMINAL_SPEED * CREST_DISTANCE)
                    .rem_euclid(TAU),
            })
            .collect()
    }

    /// The left-track profile.
    pub fn left_profile(self) -> HarmonicProfile {
        HarmonicProfile::from_time_harmonics(self.offset(), &self.time_harmonics(), NOMINAL_SPEED)
            .expect("built-in field constants are finite")
    }

    /// The right-track profile, $h_r(s) = h_l(s + d)$.
    pub fn right_profile(self) -> HarmonicProfile {
        self.left_profile().advanced_by(self.right_shift())
    }

    /// The field as a two-track height field with tracks `track` metres
    /// apart about $y = 0$, $s = x$.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] (field `track`).
    pub fn two_track(self, track: f64) -> Result<TwoTrack<HarmonicProfile>, TerrainError> {
        TwoTrack::new(self.left_profile(), self.right_profile(), track)
    }

    /// Node spacing of [`two_track_tabulated`](Self::two_track_tabulated): the largest
    /// meeting [`TABLE_HEIGHT_TOLERANCE`] and [`TABLE_SLOPE_TOLERANCE`] by the bounds of
    /// [`TabulatedProfile`] (about 1.15 mm on the seedbed, 1.7 mm after ploughing; the
    /// slope bound decides).
    pub fn table_spacing(self) -> f64 {
        TabulatedProfile::<HarmonicProfile>::spacing_for(
            self.left_profile().derivative_bound(4),
            TABLE_HEIGHT_TOLERANCE,
            TABLE_SLOPE_TOLERANCE,
        )
    }

    /// The field of [`two_track`](Self::two_track) with both profiles tabulated
    /// ([`TabulatedProfile`], spacing [`table_spacing`](Self::table_spacing)) for $x$ in
    /// `x`, the stretch a run's wheels and openers cover: heights within
    /// [`TABLE_HEIGHT_TOLERANCE`] and slopes within [`TABLE_SLOPE_TOLERANCE`] of the exact
    /// field there, the exact field outside. A stretch of a [`PERIOD`] or more is
    /// tabulated over one period instead, which then holds everywhere.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] for a bad `track` or a range that is not finite
    /// and increasing (fields `track`, `start`, `end`).
    pub fn two_track_tabulated(
        self,
        track: f64,
        x: Range<f64>,
    ) -> Result<TwoTrack<TabulatedProfile<HarmonicProfile>>, TerrainError> {
        let exact = self.two_track(track)?;
        let spacing = self.table_spacing();
        if x.end - x.start >= PERIOD {
            exact.tabulated_periodic(PERIOD, spacing)
        } else {
            exact.tabulated(x, spacing)
        }
    }

    /// Statistics of both tracks over $s \in [0, 56)$ m ([`STATS_LENGTH`]),
    /// sampled every millimetre.
    pub fn statistics(self) -> FieldStatistics {
        self.statistics_over(0.0, STATS_LENGTH)
            .expect("the built-in window is valid")
    }

    /// Statistics of both tracks over $[s_0, s_0 + L)$ sampled every
    /// millimetre.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] for a non-finite `start` or a
    /// `length` that is not in $(0, 10^6]$ m.
    pub fn statistics_over(self, start: f64, length: f64) -> Result<FieldStatistics, TerrainError> {
        super::error::finite("start", start)?;
        if !(length.is_finite() && length > 0.0 && length <= 1e6) {
            return Err(TerrainError::InvalidParameter {
                field: "length",
                value: length,
                reason: "must lie in (0, 1e6] m",
            });
        }
        let n = ((length * SAMPLES_PER_METRE).ceil() as usize).max(2);
        let of = |p: &HarmonicProfile| {
            ProfileStats::from_samples(&stats::sample_profile(p, start, length, n))
                .expect("harmonic profiles are finite for finite s")
        };
        Ok(FieldStatistics {
            left: of(&self.left_profile()),
            right: of(&self.right_profile()),
        })
    }
}
