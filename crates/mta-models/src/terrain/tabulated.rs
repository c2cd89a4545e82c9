//! An expensive profile sampled once on a fine grid and interpolated.

use super::error::{finite, positive};
use super::segment::{
    CellPolynomial, CellPosition, HermiteCell, POINT_INTERVAL, cumulative, hermite_mean,
    mean_between, reciprocals,
};
use super::{LongitudinalProfile, TerrainError};

/// Largest number of grid nodes of one table (16 bytes each: 64 MiB).
pub const MAX_TABLE_NODES: usize = 1 << 22;

/// A profile tabulated on a uniform grid $s_j = s_0 + j\\,\Delta s$ with its exact heights
/// and slopes, and evaluated between the nodes by **cubic Hermite** interpolation; outside
/// the table the exact profile is evaluated (or, for a periodic table, the distance is
/// reduced to the table's period).
///
/// Every wheel samples the ground about ten times per right-hand side; a
/// [`HarmonicProfile`](super::HarmonicProfile) costs a `sin` and a `cos` per harmonic
/// there, the table one lookup whatever the number of harmonics.
///
/// # Error bound
///
/// The interpolant $p$ matches $h$ and $h^\prime$ at the nodes and is $C^1$. For $h \in C^4$ with
/// $M_4 = \max|h^{(4)}|$ the classical bounds of cubic Hermite interpolation hold on every
/// interval (Birkhoff & Priver, *Hermite interpolation errors for derivatives*, J. Math.
/// Phys. 46, 1967):
///
/// $$|h - p| \le \frac{\Delta s^4}{384} M_4,\qquad
///   |h^\prime - p^\prime| \le \frac{\sqrt 3}{216}\\,\Delta s^3 M_4,$$
///
/// ([`height_error_bound`](Self::height_error_bound),
/// [`slope_error_bound`](Self::slope_error_bound)). For a sum of harmonics
/// $M_4 \le \sum_k |A_k| (2\pi n_k)^4$
/// ([`HarmonicProfile::derivative_bound`](super::HarmonicProfile::derivative_bound));
/// [`spacing_for`](Self::spacing_for) picks the largest $\Delta s$ meeting given
/// tolerances. A profile that is only piecewise smooth (measured, linear) gains nothing
/// from a table and is not covered by the bound.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedProfile<P> {
    exact: P,
    grid: Grid,
    /// $(h_j, h^\prime_j \Delta s)$: the slope pre-scaled to the interval's parameter.
    nodes: Vec<[f64; 2]>,
    /// Integrals of the interpolant from the first node to each node, in node spacings
    /// (for the exact [`interval_mean`](LongitudinalProfile::interval_mean)).
    cumulative: Vec<f64>,
    /// Mean cell integral (the trend taken off `cumulative`).
    cell_mean: f64,
}

/// The uniform grid of a table.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Grid {
    start: f64,
    spacing: f64,
    inv_spacing: f64,
    /// Number of intervals (one node more).
    segments: usize,
    /// The same as a float (converting a usize takes half a dozen instructions without
    /// AVX-512; formed once rather than at every lookup).
    cells: f64,
    periodic: bool,
}

impl Grid {
    /// Interval index and local coordinate $t \in [0, 1)$, `None` outside the table (and for
    /// NaN).
    #[inline(always)]
    fn locate(&self, s: f64) -> Option<(usize, f64)> {
        let n = self.cells;
        let mut u = (s - self.start) * self.inv_spacing;
        if self.periodic {
            u = u.rem_euclid(n);
        }
        // `u < n` also rejects the rounding case `rem_euclid` = n (exact fallback then).
        if u >= 0.0 && u < n {
            let i = u as usize;
            Some((i, u - i as f64))
        } else {
            None
        }
    }

    /// $[a, b]$ in cells from the first node, $(u_a, \Delta u)$ with $u_a$ reduced to the
    /// period; `None` when it reaches outside a non-periodic table.
    #[inline(always)]
    fn cells(&self, a: f64, b: f64) -> Option<(f64, f64)> {
        let n = self.cells;
        let mut ua = (a - self.start) * self.inv_spacing;
        let du = (b - a) * self.inv_spacing;
        if self.periodic {
            ua = ua.rem_euclid(n);
        } else if !(ua >= 0.0 && ua + du <= n) {
            return None;
        }
        Some((ua, du))
    }
}

impl<P: LongitudinalProfile> TabulatedProfile<P> {
    /// Tabulates `exact` on $[s_\text{start}, s_\text{end}]$ (the last node at or beyond
    /// `end`) with node spacing `spacing` metres; outside, `exact` is evaluated.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] for a non-finite `start` or `end`, `end` not
    /// above `start`, a spacing that is not finite and positive, or more than
    /// [`MAX_TABLE_NODES`] nodes (field `spacing`).
    pub fn new(exact: P, start: f64, end: f64, spacing: f64) -> Result<Self, TerrainError> {
        finite("start", start)?;
        finite("end", end)?;
        if end <= start {
            return Err(TerrainError::InvalidParameter {
                field: "end",
                value: end,
                reason: "must be greater than start",
            });
        }
        let spacing = positive("spacing", spacing)?;
        let segments = node_count((end - start) / spacing, spacing)?;
        Ok(Self::sample(exact, start, spacing, segments, false))
    }

    /// Tabulates one period $[0, L)$ of a profile that repeats with period `period`
    /// metres, $h(s + L) = h(s)$ (the caller's promise, e.g. a harmonic field whose
    /// wavenumbers are multiples of $1/L$); any distance is reduced to the period, so the
    /// table holds everywhere. The spacing is rounded down to divide $L$.
    ///
    /// # Errors
    /// [`TerrainError::InvalidParameter`] for a period or spacing that is not finite and
    /// positive, or more than [`MAX_TABLE_NODES`] nodes (field `spacing`).
    pub fn periodic(exact: P, period: f64, spacing: f64) -> Result<Self, TerrainError> {
        let period = positive("period", period)?;
        let spacing = positive("spacing", spacing)?;
        let segments = node_count(period / spacing, spacing)?;
        Ok(Self::sample(
            exact,
            0.0,
            period / segments as f64,
            segments,
            true,
        ))
    }

    fn sample(exact: P, start: f64, spacing: f64, segments: usize, periodic: bool) -> Self {
        let nodes: Vec<[f64; 2]> = (0..=segments)
            .map(|j| {
                let (h, g) = exact.h_and_slope(start + j as f64 * spacing);
                [h, g * spacing]
            })
            .collect();
        let (cumulative, cell_mean) = cumulative(segments, |i| cell(&nodes, i));
        Self {
            exact,
            grid: Grid {
                start,
                spacing,
                inv_spacing: 1.0 / spacing,
                segments,
                cells: segments as f64,
                periodic,
            },
            nodes,
            cumulative,
            cell_mean,
        }
    }

    /// The spacing $\Delta s$ for which both bounds hold with fourth-derivative bound
    /// `m4`: $\Delta s = \min\big((384\\,\varepsilon_h/M_4)^{1/4},
    /// (216\\,\varepsilon_g/(\sqrt3 M_4))^{1/3}\big)$ (`m4` = 0: no limit, `f64::INFINITY`).
    pub fn spacing_for(m4: f64, height_tolerance: f64, slope_tolerance: f64) -> f64 {
        let m4 = m4.abs();
        let by_height = (384.0 * height_tolerance / m4).powf(0.25);
        let by_slope = (216.0 * slope_tolerance / (3f64.sqrt() * m4)).cbrt();
        by_height.min(by_slope)
    }

    /// The exact profile.
    pub fn exact(&self) -> &P {
        &self.exact
    }

    /// Node spacing $\Delta s$, metres.
    pub fn spacing(&self) -> f64 {
        self.grid.spacing
    }

    /// The tabulated range $[s_0, s_0 + N\Delta s]$, metres (for a periodic table: one
    /// period starting at 0).
    pub fn range(&self) -> (f64, f64) {
        let g = &self.grid;
        (g.start, g.start + g.segments as f64 * g.spacing)
    }

    /// Whether distances are reduced to the period (see [`periodic`](Self::periodic)).
    pub fn is_periodic(&self) -> bool {
        self.grid.periodic
    }

    /// The bound $\Delta s^4 M_4/384$ on the height error, metres.
    pub fn height_error_bound(&self, m4: f64) -> f64 {
        self.grid.spacing.powi(4) / 384.0 * m4.abs()
    }

    /// The bound $\sqrt3\\,\Delta s^3 M_4/216$ on the slope error.
    pub fn slope_error_bound(&self, m4: f64) -> f64 {
        3f64.sqrt() / 216.0 * self.grid.spacing.powi(3) * m4.abs()
    }

    #[cold]
    #[inline(never)]
    fn exact_h_and_slope(&self, s: f64) -> (f64, f64) {
        self.exact.h_and_slope(s)
    }

    /// The Hermite cubic on interval `i` at `t`: height and slope.
    #[inline(always)]
    fn interpolate(&self, i: usize, t: f64) -> (f64, f64) {
        let [h0, m0] = self.nodes[i];
        let [h1, m1] = self.nodes[i + 1];
        let d = h1 - h0;
        let c2 = 3.0 * d - 2.0 * m0 - m1;
        let c3 = m0 + m1 - 2.0 * d;
        let h = h0 + t * (m0 + t * (c2 + t * c3));
        let g = (m0 + t * (2.0 * c2 + t * 3.0 * c3)) * self.grid.inv_spacing;
        (h, g)
    }
}

/// Interval `i` of the table as a Hermite cell.
#[inline(always)]
fn cell(nodes: &[[f64; 2]], i: usize) -> HermiteCell {
    let [h0, m0] = nodes[i];
    let [h1, m1] = nodes[i + 1];
    HermiteCell { h0, m0, h1, m1 }
}

/// Number of intervals covering `ratio` spacings (at least one), within
/// [`MAX_TABLE_NODES`].
fn node_count(ratio: f64, spacing: f64) -> Result<usize, TerrainError> {
    let segments = ratio.ceil().max(1.0);
    if segments >= MAX_TABLE_NODES as f64 {
        return Err(TerrainError::InvalidParameter {
            field: "spacing",
            value: spacing,
            reason: "table too large for this range (more than 2^22 nodes)",
        });
    }
    Ok(segments as usize)
}

impl<P: LongitudinalProfile> LongitudinalProfile for TabulatedProfile<P> {
    fn h(&self, s: f64) -> f64 {
        self.h_and_slope(s).0
    }

    fn slope(&self, s: f64) -> f64 {
        self.h_and_slope(s).1
    }

    /// Inlined into the callers' sampling loops (the lookup is a few flops); the exact
    /// profile outside the table stays out of line.
    #[inline(always)]
    fn h_and_slope(&self, s: f64) -> (f64, f64) {
        match self.grid.locate(s) {
            Some((i, t)) => self.interpolate(i, t),
            None => self.exact_h_and_slope(s),
        }
    }

    /// Exact for the interpolant: the difference of its antiderivative (the cumulative
    /// integral at the nodes, each cell's $\Delta s\\,[(h_i + h_{i+1})/2 + \Delta s\\,(h^\prime_i -
    /// h^\prime_{i+1})/12]$, plus the Hermite cubic's antiderivative inside the cell) over
    /// the length. An interval reaching outside a non-periodic table takes the exact
    /// profile's mean.
    fn interval_mean(&self, a: f64, b: f64) -> (f64, f64) {
        if (b - a).is_nan() || b - a < POINT_INTERVAL {
            return self.h_and_slope(0.5 * (a + b));
        }
        let Some((ua, du)) = self.grid.cells(a, b) else {
            return self.exact.interval_mean(a, b);
        };
        let (inv_len, inv_du) = reciprocals(b - a, self.grid.spacing);
        let (h, ha, hb) = hermite_mean(ua, du, inv_du, &self.cumulative, self.cell_mean, |i| {
            cell(&self.nodes, i)
        });
        (h, (hb - ha) * inv_len)
    }
}

/// Two tables on the same grid stored together, per cell the coefficients of both tracks'
/// cubics ([`CellPolynomial`], formed once here rather than on every evaluation) and
/// their detrended cumulative integrals at the cell's start, as `[left, right]` pairs: the
/// interval means of both tracks of a [`TwoTrack`](super::TwoTrack) from one location of the
/// interval's ends and one memory access per end, the two tracks' arithmetic side by side.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TablePair {
    grid: Grid,
    /// $h_0, m_0, c_2, c_3, m_0/2, c_2/3, c_3/4, C$ of each cell, `[left, right]`.
    cells: Vec<[[f64; 2]; 8]>,
    /// The cumulative integrals over the whole table.
    total: [f64; 2],
    cell_mean: [f64; 2],
}

impl TablePair {
    /// The pair, `None` unless both tables share their grid.
    pub(crate) fn new<L, R>(
        left: &TabulatedProfile<L>,
        right: &TabulatedProfile<R>,
    ) -> Option<Self> {
        let pack = |p: &CellPolynomial, c: f64| {
            [
                p.h0,
                p.m0,
                p.c2,
                p.c3,
                p.half_m0,
                p.c2_third,
                p.c3_quarter,
                c,
            ]
        };
        (left.grid == right.grid).then(|| {
            let n = left.grid.segments;
            Self {
                grid: left.grid,
                cells: (0..n)
                    .map(|i| {
                        let l = pack(&cell(&left.nodes, i).polynomial(), left.cumulative[i]);
                        let r = pack(&cell(&right.nodes, i).polynomial(), right.cumulative[i]);
                        std::array::from_fn(|j| [l[j], r[j]])
                    })
                    .collect(),
                total: [left.cumulative[n], right.cumulative[n]],
                cell_mean: [left.cell_mean, right.cell_mean],
            }
        })
    }

    /// Both tables' [`interval_mean`](LongitudinalProfile::interval_mean)s over $[a, b]$
    /// (left, right), equal to theirs; `None` where those take the midpoint or the exact
    /// profile.
    #[inline(always)]
    pub(crate) fn interval_means(&self, a: f64, b: f64) -> Option<[(f64, f64); 2]> {
        if (b - a).is_nan() || b - a < POINT_INTERVAL {
            return None;
        }
        let (ua, du) = self.grid.cells(a, b)?;
        let (inv_len, inv_du) = reciprocals(b - a, self.grid.spacing);
        let (fa, fb) = (self.antiderivatives(ua), self.antiderivatives(ua + du));
        let [(hl, hal, hbl), (hr, har, hbr)] =
            [0, 1].map(|k| mean_between(fa[k], fb[k], inv_du, self.cell_mean[k]));
        Some([(hl, (hbl - hal) * inv_len), (hr, (hbr - har) * inv_len)])
    }

    /// Both tables' values and detrended antiderivatives at $u$ cells.
    #[inline(always)]
    fn antiderivatives(&self, u: f64) -> [(f64, f64); 2] {
        let at = CellPosition::of(u, self.grid.segments, self.grid.cells);
        let c = &self.cells[at.i];
        [self.antiderivative(at, c, 0), self.antiderivative(at, c, 1)]
    }

    /// Track `k`'s value and detrended antiderivative at `at` in cell `c` (a function, not a
    /// closure: inlined for sure).
    #[inline(always)]
    fn antiderivative(&self, at: CellPosition, c: &[[f64; 2]; 8], k: usize) -> (f64, f64) {
        let p = CellPolynomial {
            h0: c[0][k],
            m0: c[1][k],
            c2: c[2][k],
            c3: c[3][k],
            half_m0: c[4][k],
            c2_third: c[5][k],
            c3_quarter: c[6][k],
        };
        at.antiderivative(&p, c[7][k], self.total[k], self.cell_mean[k])
    }
}

#[cfg(test)]
mod tests {
    use super::super::PaperField;
    use super::super::paper_fields::PERIOD;
    use super::*;

    /// The pair gives both tables' means bit for bit, inside a stretch, across a period's
    /// wrap, over more than a period, and declines where a table takes its fallbacks.
    #[test]
    fn pair_means_equal_the_tables_means() {
        let check = |l: &TabulatedProfile<_>, r: &TabulatedProfile<_>, a: f64, b: f64| {
            let pair = TablePair::new(l, r).expect("one grid");
            match pair.interval_means(a, b) {
                Some(m) => assert_eq!(m, [l.interval_mean(a, b), r.interval_mean(a, b)]),
                None => {
                    let (s0, s1) = l.range();
                    assert!(b - a < POINT_INTERVAL || (!l.is_periodic() && (a < s0 || b > s1)));
                }
            }
        };
        let stretch = PaperField::Seedbed.two_track(1.86).unwrap();
        let table = stretch.tabulated(-5.0..60.0, 0.004).unwrap();
        let periodic = stretch.tabulated_periodic(PERIOD, 0.004).unwrap();
        let mut fallbacks = 0;
        for j in 0..5000 {
            let a = -10.0 + 80.0 * (j as f64 * 0.618_033_988_75).fract();
            let len = [0.0, 1e-7, 0.15, 0.2, 1.0, 1.3 * PERIOD][j % 6];
            for t in [&table, &periodic] {
                check(t.left(), t.right(), a, a + len);
            }
            if table.left().grid.cells(a, a + len).is_none() {
                fallbacks += 1;
            }
        }
        assert!(fallbacks > 0);
        // The wrap of the periodic table.
        for j in 0..100 {
            let a = PERIOD - 0.3 + 0.005 * j as f64;
            check(periodic.left(), periodic.right(), a, a + 0.2);
        }
        // Different grids: no pair.
        let other = stretch.tabulated(-5.0..60.0, 0.005).unwrap();
        assert!(TablePair::new(table.left(), other.right()).is_none());
    }

    /// Means over intervals of 1e20 m and more on a periodic table (a contact patch given an
    /// absurd length) stay finite and inside the profile's range instead of indexing outside
    /// the table: far beyond the first period the position within the period has lost its
    /// digits (found by `--set tractor.tyre.patch_length=1e24` on the ploughed field).
    #[test]
    fn means_over_huge_intervals_stay_in_the_table() {
        for field in [PaperField::Ploughed, PaperField::Seedbed] {
            let periodic = field
                .two_track(1.86)
                .unwrap()
                .tabulated_periodic(PERIOD, 0.004)
                .unwrap();
            let pair = TablePair::new(periodic.left(), periodic.right()).expect("one grid");
            let bound = 1.0; // |h| is a few centimetres on both fields
            for j in 0..400 {
                let len = 10f64.powf(18.0 + 0.033 * j as f64);
                for a in [-0.5 * len + 3.1, -0.45 * len, -3.7, 0.0, 12.5] {
                    let means = pair.interval_means(a, a + len).expect("periodic table");
                    let single = periodic.left().interval_mean(a, a + len);
                    for (h, g) in means.into_iter().chain([single]) {
                        assert!(h.is_finite() && h.abs() < bound, "{len} {a}: {h}");
                        assert!(g.is_finite(), "{len} {a}: {g}");
                    }
                }
            }
        }
    }
}
