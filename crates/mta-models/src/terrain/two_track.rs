//! Two-track ground built from a left and a right longitudinal profile.

use super::error::{finite, positive};
use super::tabulated::TablePair;
use super::{HeightField, LongitudinalProfile, TabulatedProfile, TerrainError};
use std::ops::Range;

/// Ground made of two longitudinal profiles, $h_l(s)$ on the left track line
/// $y = y_c + b/2$ and $h_r(s)$ on the right one $y = y_c - b/2$, with
/// $s = x - x_0$ (track width $b$, centre line $y_c$, origin $x_0$).
///
/// # Lateral rule
///
/// Between the track lines the height is a **C¹ blend** of the two
/// profiles, and beyond them each outer profile continues unchanged:
///
/// $$u = \operatorname{clamp}\\!\left(\frac{y - (y_c - b/2)}{b}, 0, 1\right),\qquad
///   w(u) = 3u^2 - 2u^3,\qquad
///   h(x, y) = \bigl(1 - w\bigr)\\,h_r(s) + w\\,h_l(s).$$
///
/// Why a cubic blend rather than straight linear interpolation in $y$: both
/// reproduce each profile exactly on its own track line and keep the
/// height continuous, but the linear rule has a kink there, so
/// $\partial h/\partial y$ (and with it the contact normal) would jump
/// exactly where the wheels run. With $w^\prime(0) = w^\prime(1) = 0$ the lateral slope
/// is continuous everywhere and is zero on the track lines and outside
/// them; between them it is $\partial h/\partial y = (h_l - h_r)\\,w^\prime(u)/b$.
/// Outside the tracks (e.g. the wider sower wheels) a wheel therefore sees
/// the nearer track's profile, the only information available there.
///
/// A rear axle at distance $l$ behind the front one samples the same
/// profiles at $s - l$; crossed at speed $v$ this is the delay
/// $\Delta t = l/v$ of the paper's eq. (7), without any special case.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoTrack<L, R = L> {
    left: L,
    right: R,
    track: f64,
    /// $1/b$, for the blend weight.
    inv_track: f64,
    centre_y: f64,
    origin_x: f64,
    /// Both profiles' tables together when they are tables on one grid
    /// ([`tabulated`](Self::tabulated), [`tabulated_periodic`](Self::tabulated_periodic)).
    pair: Option<TablePair>,
}

impl<L: LongitudinalProfile, R: LongitudinalProfile> TwoTrack<L, R> {
    /// Left and right profiles at `track` metres apart about $y_c = 0$,
    /// with $s = x$.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] (field `track`) unless `track` is
    /// finite and positive.
    pub fn new(left: L, right: R, track: f64) -> Result<Self, TerrainError> {
        let track = positive("track", track)?;
        Ok(Self {
            left,
            right,
            track,
            inv_track: 1.0 / track,
            centre_y: 0.0,
            origin_x: 0.0,
            pair: None,
        })
    }

    /// Moves the centre line to $y = y_c$.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] (field `centre_y`) if not finite.
    pub fn with_centre_y(mut self, centre_y: f64) -> Result<Self, TerrainError> {
        self.centre_y = finite("centre_y", centre_y)?;
        Ok(self)
    }

    /// Places the profiles' $s = 0$ at $x = x_0$.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] (field `origin_x`) if not finite.
    pub fn with_origin_x(mut self, origin_x: f64) -> Result<Self, TerrainError> {
        self.origin_x = finite("origin_x", origin_x)?;
        Ok(self)
    }

    /// The left-track profile.
    pub fn left(&self) -> &L {
        &self.left
    }

    /// The right-track profile.
    pub fn right(&self) -> &R {
        &self.right
    }

    /// Track width $b$ (distance between the two track lines), metres.
    pub fn track(&self) -> f64 {
        self.track
    }

    /// Lateral position $y_c$ of the centre line, metres.
    pub fn centre_y(&self) -> f64 {
        self.centre_y
    }

    /// X position of the profiles' origin $s = 0$, metres.
    pub fn origin_x(&self) -> f64 {
        self.origin_x
    }

    /// The same ground with both profiles tabulated
    /// ([`TabulatedProfile::new`]) for $x$ in `x` (`spacing` metres between nodes; the exact
    /// profiles outside): for runs whose wheels stay in a known stretch.
    ///
    /// The two tables share their grid, so the field also keeps them paired, each cell's two
    /// cubics side by side (128 bytes per cell, on top of the tables' 24 bytes per node
    /// each): a [`segment_mean`](HeightField::segment_mean) locates its ends once for both
    /// tracks (the same values, bit for bit).
    ///
    /// # Errors
    /// As [`TabulatedProfile::new`].
    pub fn tabulated(
        &self,
        x: Range<f64>,
        spacing: f64,
    ) -> Result<TwoTrack<TabulatedProfile<L>, TabulatedProfile<R>>, TerrainError>
    where
        L: Clone,
        R: Clone,
    {
        let (s0, s1) = (x.start - self.origin_x, x.end - self.origin_x);
        self.with_tables(
            TabulatedProfile::new(self.left.clone(), s0, s1, spacing)?,
            TabulatedProfile::new(self.right.clone(), s0, s1, spacing)?,
        )
    }

    /// The same ground with both profiles tabulated over one period
    /// ([`TabulatedProfile::periodic`]); both must repeat with `period` metres. Paired as in
    /// [`tabulated`](Self::tabulated).
    ///
    /// # Errors
    /// As [`TabulatedProfile::periodic`].
    pub fn tabulated_periodic(
        &self,
        period: f64,
        spacing: f64,
    ) -> Result<TwoTrack<TabulatedProfile<L>, TabulatedProfile<R>>, TerrainError>
    where
        L: Clone,
        R: Clone,
    {
        self.with_tables(
            TabulatedProfile::periodic(self.left.clone(), period, spacing)?,
            TabulatedProfile::periodic(self.right.clone(), period, spacing)?,
        )
    }

    /// This geometry with two tables, paired when they share their grid.
    fn with_tables<L2, R2>(
        &self,
        left: TabulatedProfile<L2>,
        right: TabulatedProfile<R2>,
    ) -> Result<TwoTrack<TabulatedProfile<L2>, TabulatedProfile<R2>>, TerrainError>
    where
        L2: LongitudinalProfile,
        R2: LongitudinalProfile,
    {
        let mut field = self.with_profiles(left, right)?;
        field.pair = TablePair::new(&field.left, &field.right);
        Ok(field)
    }

    /// This geometry (track, centre line, origin) with other profiles.
    fn with_profiles<L2, R2>(&self, left: L2, right: R2) -> Result<TwoTrack<L2, R2>, TerrainError>
    where
        L2: LongitudinalProfile,
        R2: LongitudinalProfile,
    {
        TwoTrack::new(left, right, self.track)?
            .with_centre_y(self.centre_y)?
            .with_origin_x(self.origin_x)
    }

    /// Blend weight of the left profile and its derivative with respect to
    /// $y$.
    #[inline]
    fn weight(&self, y: f64) -> (f64, f64) {
        let u = (y - (self.centre_y - 0.5 * self.track)) * self.inv_track;
        if u <= 0.0 {
            (0.0, 0.0)
        } else if u >= 1.0 {
            (1.0, 0.0)
        } else {
            (
                u * u * (3.0 - 2.0 * u),
                6.0 * u * (1.0 - u) * self.inv_track,
            )
        }
    }
}

impl<L: LongitudinalProfile, R: LongitudinalProfile> HeightField for TwoTrack<L, R> {
    fn h(&self, x: f64, y: f64) -> f64 {
        let s = x - self.origin_x;
        let (w, _) = self.weight(y);
        if w == 0.0 {
            self.right.h(s)
        } else if w == 1.0 {
            self.left.h(s)
        } else {
            (1.0 - w) * self.right.h(s) + w * self.left.h(s)
        }
    }

    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        self.h_and_gradient(x, y).1
    }

    fn h_and_gradient(&self, x: f64, y: f64) -> (f64, (f64, f64)) {
        let s = x - self.origin_x;
        let (w, dw) = self.weight(y);
        if w == 0.0 {
            let (h, g) = self.right.h_and_slope(s);
            (h, (g, 0.0))
        } else if w == 1.0 {
            let (h, g) = self.left.h_and_slope(s);
            (h, (g, 0.0))
        } else {
            let (hl, gl) = self.left.h_and_slope(s);
            let (hr, gr) = self.right.h_and_slope(s);
            (
                (1.0 - w) * hr + w * hl,
                ((1.0 - w) * gr + w * gl, (hl - hr) * dw),
            )
        }
    }

    /// The blend, at the segment's centre $y$, of the two profiles' exact
    /// [`interval_mean`](LongitudinalProfile::interval_mean)s over
    /// $s \in [x - x_0 - |d_x|\ell,\ x - x_0 + |d_x|\ell]$.
    ///
    /// Exact whenever the blend weight $w$ is constant along the segment: $d_y = 0$ (a
    /// segment along the tracks), or the whole segment on one side beyond a track line. Along
    /// a segment with $d_y \ne 0$ inside the band the weight varies by at most
    /// $|w^\prime|\\,|d_y|\\,\ell \le \frac{3}{2b}|d_y|\\,\ell$ ($w$ is the cubic blend, not
    /// linear in $y$), so the mean height is off by at most
    /// $\frac{3}{2b}|d_y|\\,\ell\\,\max|h_l - h_r|$, the mean slope along $x$ likewise with
    /// $\max|h_l^\prime - h_r^\prime|$, the lateral slope by at most
    /// $\frac{6}{b^2}|d_y|\\,\ell\\,\max|h_l - h_r|$ ($|w^{\prime\prime}| \le 6/b^2$); for a
    /// tyre yawed by 2° ($|d_y| = 0.035$), $\ell = 0.1$ m, $b = 1.86$ m: $3\cdot10^{-3}$
    /// of the tracks' difference.
    fn segment_mean(&self, x: f64, y: f64, d: (f64, f64), half_length: f64) -> (f64, (f64, f64)) {
        let s = x - self.origin_x;
        let e = d.0.abs() * half_length;
        let (w, dw) = self.weight(y);
        let (a, b) = (s - e, s + e);
        let [left, right] = match self.pair.as_ref().and_then(|p| p.interval_means(a, b)) {
            Some(both) => both,
            // Only the profiles that the blend weighs.
            None => [
                if w > 0.0 {
                    self.left.interval_mean(a, b)
                } else {
                    (0.0, 0.0)
                },
                if w < 1.0 {
                    self.right.interval_mean(a, b)
                } else {
                    (0.0, 0.0)
                },
            ],
        };
        if w == 0.0 {
            (right.0, (right.1, 0.0))
        } else if w == 1.0 {
            (left.0, (left.1, 0.0))
        } else {
            let ((hl, gl), (hr, gr)) = (left, right);
            (
                (1.0 - w) * hr + w * hl,
                ((1.0 - w) * gr + w * gl, (hl - hr) * dw),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::PaperField;
    use super::super::paper_fields::PERIOD;
    use super::*;

    /// The paired tables change no segment mean: bit for bit those of the same profiles
    /// without the pair, on and between the tracks and beyond them, inside and outside a
    /// stretch table.
    #[test]
    fn paired_segment_means_equal_the_profiles() {
        let exact = PaperField::Seedbed.two_track(1.86).unwrap();
        for paired in [
            exact.tabulated(-5.0..60.0, 0.004).unwrap(),
            exact.tabulated_periodic(PERIOD, 0.004).unwrap(),
        ] {
            assert!(paired.pair.is_some());
            let plain = TwoTrack::new(paired.left().clone(), paired.right().clone(), 1.86).unwrap();
            for j in 0..4000 {
                let x = -10.0 + 80.0 * (j as f64 * 0.618_033_988_75).fract();
                let y = -2.0 + 4.0 * (j as f64 * 0.754_877_666_2).fract();
                let d = (0.9994, 0.035);
                for half in [0.0, 0.1, 0.5] {
                    assert_eq!(
                        paired.segment_mean(x, y, d, half),
                        plain.segment_mean(x, y, d, half),
                        "{x} {y} {half}"
                    );
                }
            }
        }
    }
}
