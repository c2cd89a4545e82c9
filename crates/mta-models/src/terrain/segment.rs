//! Means over segments: the quadrature rule of the defaults and the exact pieces shared by
//! the profiles (Hermite cells with cumulative integrals, `sinc`).

/// Widest panel of the default composite Gauss–Legendre rule, metres.
///
/// The 3-point rule on a panel of width $\Delta$ integrates $A\sin(ks + \varphi)$ with an
/// error of at most $\frac{(3!)^4}{7\\,(6!)^3}(k\Delta)^6 A\Delta \approx 5.0\cdot10^{-7}
/// (k\Delta)^6 A\Delta$ (the Gauss–Legendre remainder, Abramowitz & Stegun 25.4.30), so
/// the mean is off by at most $5.0\cdot10^{-7}(k\Delta)^6 A$: with $\Delta = 0.025$ m,
/// $3\cdot10^{-6} A$ for the seedbed's shortest wavelength 0.119 m, $10^{-11} A$ for ISO
/// 8608's 0.35 m.
pub const MAX_PANEL: f64 = 0.025;

/// Intervals shorter than this (metres) are taken at their midpoint: the mean differs from
/// the midpoint value by $(b - a)^2 |h^{\prime\prime}|/24$, below $10^{-12}\\,|h^{\prime\prime}|$, while
/// the difference of antiderivatives would lose digits.
pub const POINT_INTERVAL: f64 = 1e-6;

/// Nodes and weights of the 3-point Gauss–Legendre rule on $[-1, 1]$.
const GL3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// Mean of `f` over $[a, b]$ by composite 3-point Gauss–Legendre on panels of at most
/// [`MAX_PANEL`]; `f` returns a tuple of three values, each averaged.
#[inline]
pub(crate) fn gauss_legendre_mean(
    a: f64,
    b: f64,
    mut f: impl FnMut(f64) -> (f64, f64, f64),
) -> (f64, f64, f64) {
    let panels = ((b - a) / MAX_PANEL).ceil().max(1.0);
    let n = panels as usize;
    let half = 0.5 * (b - a) / panels;
    let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
    for p in 0..n {
        let c = a + (2 * p + 1) as f64 * half;
        for (x, w) in GL3 {
            let (v0, v1, v2) = f(c + x * half);
            s0 += w * v0;
            s1 += w * v1;
            s2 += w * v2;
        }
    }
    // Weights sum to 2 per panel.
    let inv = 0.5 / panels;
    (s0 * inv, s1 * inv, s2 * inv)
}

/// $\sin x / x$ (1 at 0; a Taylor series near 0, where the quotient loses digits).
#[inline]
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        let x2 = x * x;
        1.0 - x2 / 6.0 * (1.0 - x2 / 20.0)
    } else {
        x.sin() / x
    }
}

/// One cubic Hermite cell of unit width: heights $h_0, h_1$ and slopes $m_0, m_1$ per cell
/// at its ends.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HermiteCell {
    pub h0: f64,
    pub m0: f64,
    pub h1: f64,
    pub m1: f64,
}

impl HermiteCell {
    /// $\int_0^1 p = (h_0 + h_1)/2 + (m_0 - m_1)/12$.
    #[inline]
    pub fn integral(&self) -> f64 {
        0.5 * (self.h0 + self.h1) + (self.m0 - self.m1) / 12.0
    }

    /// The cell's cubic in powers of $t$.
    #[inline(always)]
    pub fn polynomial(&self) -> CellPolynomial {
        let Self { h0, m0, h1, m1 } = *self;
        let d = h1 - h0;
        let c2 = 3.0 * d - 2.0 * m0 - m1;
        let c3 = m0 + m1 - 2.0 * d;
        CellPolynomial {
            h0,
            m0,
            c2,
            c3,
            half_m0: 0.5 * m0,
            c2_third: c2 / 3.0,
            c3_quarter: 0.25 * c3,
        }
    }
}

/// A Hermite cell as $p(t) = h_0 + t\\,(m_0 + t\\,(c_2 + t\\,c_3))$, with the coefficients of
/// its antiderivative $P(t) = t\\,(h_0 + t\\,(m_0/2 + t\\,(c_2/3 + t\\,c_3/4)))$: formed once
/// per cell where a table stores them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CellPolynomial {
    pub h0: f64,
    pub m0: f64,
    pub c2: f64,
    pub c3: f64,
    pub half_m0: f64,
    pub c2_third: f64,
    pub c3_quarter: f64,
}

impl CellPolynomial {
    /// The value $p(t)$ and the antiderivative $P(t) = \int_0^t p$, $t \in [0, 1]$.
    ///
    /// In Estrin's form, $p = (h_0 + t\\,m_0) + t^2 (c_2 + t\\,c_3)$ and
    /// $P = t\\,[(h_0 + t\\,m_0/2) + t^2 (c_2/3 + t\\,c_3/4)]$: the halves are independent, so
    /// the chain after $t$ is three multiply-adds deep for $P$ instead of Horner's five, on
    /// the path from a wheel's position to its ground force.
    #[inline(always)]
    pub fn value_and_antiderivative(&self, t: f64) -> (f64, f64) {
        let t2 = t * t;
        let p = (self.h0 + t * self.m0) + t2 * (self.c2 + t * self.c3);
        let big_p = t * ((self.h0 + t * self.half_m0) + t2 * (self.c2_third + t * self.c3_quarter));
        (p, big_p)
    }
}

/// The integrals from the first node to every node less their trend, $C_i = \int_0^i p -
/// i\\,\bar c$, and the mean cell integral $\bar c$, for `n` cells: without the trend (a
/// field's offset) the entries stay of the size of the oscillation's integral, so that
/// differencing them over a short interval loses few digits.
pub(crate) fn cumulative(n: usize, cell: impl Fn(usize) -> HermiteCell) -> (Vec<f64>, f64) {
    let mut c = Vec::with_capacity(n + 1);
    let mut acc = 0.0;
    c.push(acc);
    for i in 0..n {
        acc += cell(i).integral();
        c.push(acc);
    }
    let mean = acc / n as f64;
    for (i, ci) in c.iter_mut().enumerate() {
        *ci -= i as f64 * mean;
    }
    (c, mean)
}

/// $1/(b - a)$ and $1/\Delta u = \Delta s/(b - a)$ for an interval of length `len` on cells
/// of width `spacing`, from one division: a mean's two quotients (the antiderivative's
/// difference over the cells, the end values' over the length) then cost a multiplication
/// each, and the one division runs while the cells are fetched instead of after them.
#[inline(always)]
pub(crate) fn reciprocals(len: f64, spacing: f64) -> (f64, f64) {
    let inv_len = 1.0 / len;
    (inv_len, spacing * inv_len)
}

/// The mean of the piecewise Hermite function over $[u_a, u_a + \Delta u]$ (in cells),
/// $u_a \ge 0$, `inv_du` = $1/\Delta u$, and its values at both ends, from [`cumulative`]'s
/// `cum` and `mean`.
#[inline(always)]
pub(crate) fn hermite_mean(
    ua: f64,
    du: f64,
    inv_du: f64,
    cum: &[f64],
    mean: f64,
    cell: impl Fn(usize) -> HermiteCell,
) -> (f64, f64, f64) {
    let a = hermite_antiderivative(ua, cum, mean, &cell);
    let b = hermite_antiderivative(ua + du, cum, mean, &cell);
    mean_between(a, b, inv_du, mean)
}

/// Value and detrended antiderivative $F(u) = \int_0^u p - u\\,\bar c$ of the piecewise
/// Hermite function with detrended cumulative integrals `cum` ($n$ = `cum.len() - 1` cells
/// of unit width) at $u \ge 0$ (see [`CellPosition`]).
#[inline(always)]
fn hermite_antiderivative(
    u: f64,
    cum: &[f64],
    mean: f64,
    cell: &impl Fn(usize) -> HermiteCell,
) -> (f64, f64) {
    let n = cum.len() - 1;
    let at = CellPosition::of(u, n, n as f64);
    at.antiderivative(&cell(at.i).polynomial(), cum[at.i], cum[n], mean)
}

/// The mean over $\Delta u$ cells (`inv_du` = $1/\Delta u$) from the values and detrended
/// antiderivatives `a`, `b` at its ends (mean cell integral `mean`), with those values.
#[inline(always)]
pub(crate) fn mean_between(
    a: (f64, f64),
    b: (f64, f64),
    inv_du: f64,
    mean: f64,
) -> (f64, f64, f64) {
    ((b.1 - a.1) * inv_du + mean, a.0, b.0)
}

/// Where $u \ge 0$ falls on $n$ cells of unit width repeating beyond $n$ (a periodic table;
/// the caller keeps $u \le n$ otherwise): whole periods, cell index $i < n$ and local
/// coordinate $t$.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CellPosition {
    pub periods: f64,
    pub i: usize,
    pub t: f64,
}

impl CellPosition {
    /// The position of `u` on `n` cells (`nf`: `n` as a float, which the caller may keep).
    #[inline(always)]
    pub fn of(u: f64, n: usize, nf: f64) -> Self {
        // Inside the first period (always so for a stretch table) `floor(u / n)` is 0:
        // skipped, the division and the floor (a libm call without SSE4.1) with it.
        // The remainder is u itself there, not u - 0 n: two flops off the index's chain.
        let (periods, r) = if u < nf {
            (0.0, u)
        } else {
            // The remainder is exact (fmod), so it lies in [0, n) however large u is; u -
            // floor(u / n) n would lose every digit beyond about 2^52 / n periods and could
            // fall outside the table. Below that both give the same bits.
            let r = u % nf;
            (((u - r) / nf).round(), r)
        };
        // Through i64, not usize: converting between f64 and u64 takes a dozen instructions
        // without AVX-512, between f64 and i64 one (tables have at most 2^22 cells); NaN
        // gives 0.
        let i = (r as i64).clamp(0, n as i64 - 1);
        Self {
            periods,
            i: i as usize,
            t: r - i as f64,
        }
    }

    /// Value and detrended antiderivative $F(u) = \int_0^u p - u\\,\bar c$ of the piecewise
    /// Hermite function here, from the cell `cell` under it and the detrended cumulative
    /// integrals `cum_i` at its start and `cum_n` over one period.
    #[inline(always)]
    pub fn antiderivative(
        self,
        cell: &CellPolynomial,
        cum_i: f64,
        cum_n: f64,
        mean: f64,
    ) -> (f64, f64) {
        let (p, big_p) = cell.value_and_antiderivative(self.t);
        (p, self.periods * cum_n + cum_i + (big_p - self.t * mean))
    }
}
