//! The constraint elimination behind the pseudo-velocities: the partition of the joint
//! velocities, the LU factors of the dependent block, and the dependent rows of $G$, $g$, $w$.
//!
//! Rows with constant coefficients ([`Constraint::constant_rows`]: a driven joint, a fixed
//! coupling of joint velocities such as a locked driveline) are eliminated once per partition.
//! With their dependent columns $D_0$, the other columns $R$ and $E_0 = A_{0,D_0}^{-1}$,
//! $$u_{D_0} = P\\,u_R + E_0\\, b_0,\qquad P = -E_0 A_{0,R},$$
//! and the remaining $m_1$ rows become
//! $$A_1^\prime u_R = b_1^\prime,\qquad A_1^\prime = A_{1,R} + A_{1,D_0} P,\qquad
//!   b_1^\prime = b_1 - A_{1,D_0} E_0\\, b_0,$$
//! of which only the $m_1 \times m_1$ dependent block is factored at every evaluation. $P$ is
//! sparse (a driven joint's row of $P$ is zero, a coupling's has one entry), so forming
//! $A_1^\prime$ costs little more than gathering $A_1$.
//!
//! [`Constraint::constant_rows`]: crate::constraint::Constraint::constant_rows

use nalgebra::{DMatrix, DVector};

use crate::error::DynamicsError;
use crate::model::Model;

use super::bodies::MassProjection;
use super::projection::{LANES, Lanes, axpy};
use super::{RANK_TOL, add_combination, max_abs};

/// `pos` of a column in $D_0$ (not a column of the factored system).
const IN_D0: usize = usize::MAX;

/// Preallocated buffers of the reduced equations.
#[derive(Clone, Debug)]
pub(crate) struct Reduced {
    /// Constraint rows $m$, of which `m0` have constant coefficients.
    pub m: usize,
    pub m0: usize,
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    pub gamma: DVector<f64>,
    /// Rows of $A$ with constant coefficients, in their pivot order, then the others.
    pub r0: Vec<usize>,
    pub r1: Vec<usize>,
    /// Independent and dependent velocities, each sorted (the public view of the partition).
    pub indep: Vec<usize>,
    pub dep: Vec<usize>,
    /// Dependent columns of the constant rows ($D_0$, aligned with the columns of $E_0$'s
    /// inverse) and of the others ($D_1$, the unknowns of the factored system).
    pub d0: Vec<usize>,
    pub d1: Vec<usize>,
    /// Per velocity: its column in [`aug`](Self::aug) (`j < m1`: $D_1$, else
    /// $m_1 + $ its index in `indep`), or [`IN_D0`].
    pub pos: Vec<usize>,
    /// $E_0$, row-major $m_0 \times m_0$: $u_{D_0} = P u_R + E_0 b_0$ ($b_0$ in `r0` order).
    pub e0: Vec<f64>,
    /// Scratch of [`invert_constant_block`](Self::invert_constant_block).
    pub e0_work: Vec<f64>,
    /// The non-zeros $(c, P_{ic})$ of row $i$ of $P$ at `p_list[p_off[i]..p_off[i + 1]]`.
    pub p_off: Vec<usize>,
    pub p_list: Vec<(usize, f64)>,
    /// $E_0 b_0$ and $E_0 \gamma_0$ of the current evaluation.
    pub t0: Vec<f64>,
    pub w0: Vec<f64>,
    /// Smallest pivot of the constant block (absolute) and its largest entry.
    pub pivot0: f64,
    pub amax0: f64,
    /// Row-major $m_1 \times (m_1 + n_v + 1)$: $[A_{1,D_1}^\prime\\;\\; -A_{1,I}^\prime\\;\\; b_1^\prime]$ (row $k$
    /// from row `r1[k]` of $A$) eliminated in place by [`factor`](Self::factor): the LU
    /// factors (multipliers below the diagonal), then, after [`form_g`](Self::form_g), the
    /// rows of $[G\\;\\; g]$ of `d1`.
    pub aug: Vec<f64>,
    pub piv: Vec<usize>,
    pub work: DMatrix<f64>,
    pub work_b: DVector<f64>,
    pub rows: Vec<usize>,
    pub cols: Vec<usize>,
    pub gmat: DMatrix<f64>,
    pub gvec: DVector<f64>,
    pub w: DVector<f64>,
    pub u: DVector<f64>,
    pub udot: DVector<f64>,
    pub tau: DVector<f64>,
    /// The velocities of $R$ in the order of $M_R$: $D_1$, then the independent ones
    /// (velocity `rvel[a]` has [`pos`](Self::pos) `a`).
    pub rvel: Vec<usize>,
    /// Column $a$ of $T$ beyond its unit entry: the $(d, P_{d, a})$, $d \in D_0$, at
    /// `pt_list[pt_off[a]..pt_off[a + 1]]` ($P$ by columns).
    pub pt_off: Vec<usize>,
    pub pt_list: Vec<(usize, f64)>,
    /// The columns $a$ of $T$ with terms beyond the unit entry.
    pub coupled: Vec<usize>,
    /// The independent velocities in lane blocks (padded with 0) and the blocks' masks (1 on
    /// a velocity, 0 on the padding).
    pub ilanes: Vec<[usize; LANES]>,
    pub imask: Vec<Lanes>,
    /// The rows of $G$ in lane blocks ($n_u$ rows of length $n_v$, zero-padded), written by
    /// [`form_g`](Self::form_g).
    pub gp: Vec<Lanes>,
    /// Scratch of the projections, rows of length $n_v$ in lane blocks: $M_R Z$ ($m_1 + n_v$
    /// rows) and $M$ folded by $T$ ($n_u^2$; used only if [`coupled`](Self::coupled) is not
    /// empty) for [`MassProjection::JointSpace`]; the bodies' $V_i = J_i G$ (six rows each),
    /// the rows of $N$ ($\tilde M = N + N^T$) and one column's
    /// $\frac12 c_k g_k + f_k^T V_{k^-}$ for [`MassProjection::PseudoVelocity`].
    pub mzp: Vec<Lanes>,
    pub mf: Vec<f64>,
    pub vp: Vec<Lanes>,
    pub mp: Vec<Lanes>,
    pub yp: Vec<Lanes>,
    /// Per velocity column $k$, for the narrow passes of
    /// [`MassProjection::PseudoVelocity`]'s one-block kernel: $f_k$ and $c_k / 2$ (lane 7
    /// unused), and $y_k = f_k^T V_{k^-} + \frac12 c_k g_k$.
    pub fc: Vec<Lanes>,
    pub yc: Vec<Lanes>,
    /// Per velocity: its row of $G$ is zero whatever the state (a dependent velocity of the
    /// constant rows that $P$ leaves without terms, such as a driven joint's).
    pub gzero: Vec<bool>,
    /// How $\tilde M$ is formed.
    pub projection: MassProjection,
    pub mred: DMatrix<f64>,
    pub fred: DVector<f64>,
    pub vdot: DVector<f64>,
    pub tmp: DVector<f64>,
    pub quality: f64,
    pub best_quality: f64,
    pub chosen: bool,
}

impl Reduced {
    pub(crate) fn new(model: &Model) -> Self {
        let (m, nu) = (model.n_constraint_rows(), model.nu());
        let nv = nu - m;
        let (mut r0, mut r1) = (Vec::with_capacity(m), Vec::with_capacity(m));
        let mut row = 0;
        for c in model.constraints() {
            for _ in 0..c.dim() {
                let list = if c.constant_rows() { &mut r0 } else { &mut r1 };
                list.push(row);
                row += 1;
            }
        }
        let (m0, m1) = (r0.len(), r1.len());
        Self {
            m,
            m0,
            a: DMatrix::zeros(m, nu),
            b: DVector::zeros(m),
            gamma: DVector::zeros(m),
            r0,
            r1,
            indep: (0..nv).collect(),
            dep: (nv..nu).collect(),
            d0: vec![0; m0],
            d1: vec![0; m1],
            pos: vec![IN_D0; nu],
            e0: vec![0.0; m0 * m0],
            e0_work: vec![0.0; m0 * m0],
            p_off: vec![0; m0 + 1],
            p_list: Vec::with_capacity(m0 * nu),
            t0: vec![0.0; m0],
            w0: vec![0.0; m0],
            pivot0: f64::INFINITY,
            amax0: 0.0,
            aug: vec![0.0; m1 * (m1 + nv + 1)],
            piv: vec![0; m1],
            work: DMatrix::zeros(m, nu),
            work_b: DVector::zeros(m),
            rows: vec![0; m],
            cols: vec![0; nu],
            gmat: DMatrix::zeros(nu, nv),
            gvec: DVector::zeros(nu),
            w: DVector::zeros(nu),
            u: DVector::zeros(nu),
            udot: DVector::zeros(nu),
            tau: DVector::zeros(nu),
            rvel: vec![0; m1 + nv],
            pt_off: vec![0; m1 + nv + 1],
            pt_list: Vec::with_capacity(m0 * nu),
            coupled: Vec::with_capacity(m1 + nv),
            gp: vec![[0.0; LANES]; nu * Self::lane_blocks(nv)],
            mzp: vec![[0.0; LANES]; (m1 + nv) * Self::lane_blocks(nv)],
            vp: vec![[0.0; LANES]; 6 * model.n_bodies() * Self::lane_blocks(nv)],
            mp: vec![[0.0; LANES]; nv * Self::lane_blocks(nv)],
            yp: vec![[0.0; LANES]; Self::lane_blocks(nv)],
            fc: vec![[0.0; LANES]; nu],
            yc: vec![[0.0; LANES]; nu],
            gzero: vec![false; nu],
            projection: MassProjection::cheaper_for(model),
            ilanes: vec![[0; LANES]; Self::lane_blocks(nv)],
            imask: vec![[0.0; LANES]; Self::lane_blocks(nv)],
            mf: vec![0.0; if m0 > 0 { nu * nu } else { 0 }],
            mred: DMatrix::zeros(nv, nv),
            fred: DVector::zeros(nv),
            vdot: DVector::zeros(nv),
            tmp: DVector::zeros(nu),
            quality: 1.0,
            best_quality: 1.0,
            chosen: m == 0,
        }
    }

    pub(crate) fn m1(&self) -> usize {
        self.m - self.m0
    }

    pub(crate) fn nv(&self) -> usize {
        self.indep.len()
    }

    /// Row stride of [`aug`](Self::aug).
    pub(crate) fn stride(&self) -> usize {
        self.m1() + self.nv() + 1
    }

    /// Complete-pivoting elimination on a copy of $A$, the constant rows first, over the
    /// first `ncand` columns of `cols` (set by the caller: every column to choose a partition,
    /// the named dependent ones to check it). Leaves the pivot rows and columns in
    /// `rows`/`cols` and returns the smallest pivot relative to the largest entry of $A$, or
    /// an error naming the rows that could not be pivoted (redundant or conflicting). Also
    /// returns the smallest absolute pivot of the constant rows (for [`pivot0`](Self::pivot0)).
    pub(crate) fn pivot(
        &mut self,
        model: &Model,
        ncand: usize,
    ) -> Result<(f64, f64), DynamicsError> {
        let (m, m0) = (self.m, self.m0);
        self.work.copy_from(&self.a);
        self.work_b.copy_from(&self.b);
        for (r, &row) in self.rows.iter_mut().zip(self.r0.iter().chain(&self.r1)) {
            *r = row;
        }
        let scale = max_abs(self.a.as_slice()).max(f64::MIN_POSITIVE);
        let (mut min_pivot, mut min_pivot0) = (f64::INFINITY, f64::INFINITY);
        for k in 0..m {
            let rend = if k < m0 { m0 } else { m };
            let (mut pr, mut pc, mut best) = (k, k, -1.0);
            for r in k..rend {
                for c in k..ncand {
                    let x = self.work[(self.rows[r], self.cols[c])].abs();
                    if x > best {
                        (pr, pc, best) = (r, c, x);
                    }
                }
            }
            if best <= RANK_TOL * scale {
                let bscale = max_abs(self.b.as_slice()).max(1.0);
                let conflicting = (k..m).any(|r| self.work_b[self.rows[r]].abs() > 1e-9 * bscale);
                let names = self.dependency_names(model, k);
                return Err(if conflicting {
                    DynamicsError::ConflictingConstraints { constraints: names }
                } else {
                    DynamicsError::RedundantConstraints { constraints: names }
                });
            }
            min_pivot = min_pivot.min(best);
            if k < m0 {
                min_pivot0 = min_pivot0.min(best);
            }
            self.rows.swap(k, pr);
            self.cols.swap(k, pc);
            let (prow, pcol) = (self.rows[k], self.cols[k]);
            let p = self.work[(prow, pcol)];
            for r in k + 1..m {
                let row = self.rows[r];
                let f = self.work[(row, pcol)] / p;
                if f != 0.0 {
                    for c in k..self.cols.len() {
                        let col = self.cols[c];
                        self.work[(row, col)] -= f * self.work[(prow, col)];
                    }
                    self.work_b[row] -= f * self.work_b[prow];
                }
            }
        }
        Ok((if m == 0 { 1.0 } else { min_pivot / scale }, min_pivot0))
    }

    /// Error path of [`pivot`](Self::pivot), after `k` pivots: the names of the constraints
    /// whose rows take part in the linear dependencies, i.e. each unpivoted row together with
    /// the pivoted rows it is a combination of. Replays the elimination on $A$ while tracking
    /// the row combinations (allocates; errors only).
    fn dependency_names(&self, model: &Model, k: usize) -> Vec<String> {
        let (m, nu) = (self.m, self.a.ncols());
        let mut w = self.a.clone();
        let mut comb = DMatrix::<f64>::identity(m, m);
        for i in 0..k {
            let (prow, pcol) = (self.rows[i], self.cols[i]);
            let p = w[(prow, pcol)];
            for &row in &self.rows[i + 1..m] {
                let f = w[(row, pcol)] / p;
                if f != 0.0 {
                    for c in 0..nu {
                        w[(row, c)] -= f * w[(prow, c)];
                    }
                    for c in 0..m {
                        comb[(row, c)] -= f * comb[(prow, c)];
                    }
                }
            }
        }
        let mut involved = vec![false; m];
        for &row in &self.rows[k..m] {
            let big = (0..m).fold(0.0f64, |s, c| s.max(comb[(row, c)].abs()));
            for (c, flag) in involved.iter_mut().enumerate() {
                if comb[(row, c)].abs() > 1e-8 * big {
                    *flag = true;
                }
            }
        }
        // The owners from the model (a workspace serves every model of its row layout).
        let owners = model
            .constraints()
            .iter()
            .flat_map(|c| std::iter::repeat_n(c.name(), c.dim()));
        let mut names: Vec<String> = Vec::new();
        for (name, _) in owners.zip(&involved).filter(|(_, f)| **f) {
            if !names.iter().any(|n| n == name) {
                names.push(name.to_string());
            }
        }
        names
    }

    /// Adopts the pivots of [`pivot`](Self::pivot) as the partition: $D_0$, $D_1$, the
    /// independent velocities, $E_0$ and $P$ from the constant rows of the current $A$.
    pub(crate) fn adopt_pivots(&mut self) -> Result<(), DynamicsError> {
        let (m, m0, nu) = (self.m, self.m0, self.a.ncols());
        let m1 = m - m0;
        self.r0.copy_from_slice(&self.rows[..m0]);
        self.r1.copy_from_slice(&self.rows[m0..m]);
        self.d0.copy_from_slice(&self.cols[..m0]);
        self.d1.copy_from_slice(&self.cols[m0..m]);
        self.dep.copy_from_slice(&self.cols[..m]);
        self.dep.sort_unstable();
        self.indep.copy_from_slice(&self.cols[m..]);
        self.indep.sort_unstable();
        self.pos.fill(IN_D0);
        for (j, &c) in self.d1.iter().enumerate() {
            self.pos[c] = j;
        }
        for (j, &c) in self.indep.iter().enumerate() {
            self.pos[c] = m1 + j;
        }
        self.invert_constant_block()?;
        let a = self.a.as_slice();
        self.amax0 = (0..nu)
            .flat_map(|c| self.r0.iter().map(move |&r| a[c * m + r].abs()))
            .fold(0.0, f64::max);
        // P = -E0 A0_R, kept sparse.
        self.p_list.clear();
        for i in 0..m0 {
            self.p_off[i] = self.p_list.len();
            for c in (0..nu).filter(|&c| self.pos[c] != IN_D0) {
                let p: f64 = -(0..m0)
                    .map(|k| self.e0[i * m0 + k] * a[c * m + self.r0[k]])
                    .sum::<f64>();
                if p != 0.0 {
                    self.p_list.push((c, p));
                }
            }
        }
        self.p_off[m0] = self.p_list.len();
        self.gzero.fill(false);
        for (i, &d) in self.d0.iter().enumerate() {
            self.gzero[d] = self.p_off[i + 1] == self.p_off[i];
        }
        // T by columns, for the projection.
        self.rvel[..m1].copy_from_slice(&self.d1);
        self.rvel[m1..].copy_from_slice(&self.indep);
        self.pt_list.clear();
        for a in 0..self.rvel.len() {
            self.pt_off[a] = self.pt_list.len();
            for (i, &d) in self.d0.iter().enumerate() {
                let terms = &self.p_list[self.p_off[i]..self.p_off[i + 1]];
                if let Some(&(_, p)) = terms.iter().find(|t| t.0 == self.rvel[a]) {
                    self.pt_list.push((d, p));
                }
            }
        }
        self.pt_off[self.rvel.len()] = self.pt_list.len();
        self.coupled.clear();
        for a in 0..self.rvel.len() {
            if self.pt_off[a + 1] > self.pt_off[a] {
                self.coupled.push(a);
            }
        }
        self.set_lanes();
        self.set_fixed_entries();
        Ok(())
    }

    /// The entries of $G$, $g$ and $w$ that a partition fixes: zero, but the unit entries of
    /// the independent velocities' rows of $G$ ([`form_g`](Self::form_g) and
    /// [`form_w`](Self::form_w) then write only the dependent rows).
    fn set_fixed_entries(&mut self) {
        let nu = self.gmat.nrows();
        let g = self.gmat.as_mut_slice();
        g.fill(0.0);
        for (j, &col) in self.indep.iter().enumerate() {
            g[j * nu + col] = 1.0;
        }
        let nb = Self::lane_blocks(self.nv());
        self.gp.fill([0.0; LANES]);
        for (j, &col) in self.indep.iter().enumerate() {
            self.gp[col * nb + j / LANES][j % LANES] = 1.0;
        }
        self.gvec.as_mut_slice().fill(0.0);
        self.w.as_mut_slice().fill(0.0);
    }

    /// $E_0 = A_{0,D_0}^{-1}$ (rows `r0`, columns `d0`) by Gauss–Jordan elimination with
    /// partial pivoting (once per partition).
    fn invert_constant_block(&mut self) -> Result<(), DynamicsError> {
        let m0 = self.m0;
        let blk = &mut self.e0_work;
        for (x, v) in blk.iter_mut().enumerate() {
            *v = self.a[(self.r0[x / m0], self.d0[x % m0])];
        }
        let inv = &mut self.e0;
        inv.fill(0.0);
        for i in 0..m0 {
            inv[i * m0 + i] = 1.0;
        }
        for k in 0..m0 {
            let p = (k..m0)
                .max_by(|&x, &y| blk[x * m0 + k].abs().total_cmp(&blk[y * m0 + k].abs()))
                .unwrap_or(k);
            if blk[p * m0 + k] == 0.0 {
                return Err(DynamicsError::SingularPartition);
            }
            for c in 0..m0 {
                blk.swap(k * m0 + c, p * m0 + c);
                inv.swap(k * m0 + c, p * m0 + c);
            }
            let d = blk[k * m0 + k];
            for c in 0..m0 {
                blk[k * m0 + c] /= d;
                inv[k * m0 + c] /= d;
            }
            for r in (0..m0).filter(|&r| r != k) {
                let f = blk[r * m0 + k];
                if f != 0.0 {
                    for c in 0..m0 {
                        blk[r * m0 + c] -= f * blk[k * m0 + c];
                        inv[r * m0 + c] -= f * inv[k * m0 + c];
                    }
                }
            }
        }
        // Rows of E0 are indexed by d0, its columns by r0: u_{d0[i]} = sum_k E0[i][k] b0[k].
        Ok(())
    }

    /// $y = E_0 x_0$ with $x_0$ the entries of `x` on the constant rows.
    fn apply_e0(e0: &[f64], r0: &[usize], x: &[f64], y: &mut [f64]) {
        let m0 = r0.len();
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = (0..m0).map(|k| e0[i * m0 + k] * x[r0[k]]).sum();
        }
    }

    /// Forms $[A_{1,D_1}^\prime\\; -A_{1,I}^\prime\\; b_1^\prime]$ from the current $A$, $b$ and factors it
    /// (LU with partial pivoting, which also runs the forward substitution of $G$ and $g$);
    /// the smallest pivot relative to the largest entry of $A$, or `None` when singular.
    pub(crate) fn factor(&mut self) -> Option<f64> {
        let (m, m0) = (self.m, self.m0);
        let (m1, st) = (self.m1(), self.stride());
        let a = self.a.as_slice();
        Self::apply_e0(&self.e0, &self.r0, self.b.as_slice(), &mut self.t0);
        // max |A|, from the constant rows' (fixed) and the entries gathered below.
        let mut amax = self.amax0;
        if m1 == 0 {
            let scale = amax.max(f64::MIN_POSITIVE);
            return Some(if m0 == 0 { 1.0 } else { self.pivot0 / scale });
        }
        for (row, &r) in self.aug.chunks_exact_mut(st).zip(&self.r1) {
            let (ad, rest) = row.split_at_mut(m1);
            for (x, &col) in ad.iter_mut().zip(&self.d1) {
                let v = a[col * m + r];
                amax = amax.max(v.abs());
                *x = v;
            }
            for (x, &col) in rest.iter_mut().zip(&self.indep) {
                let v = a[col * m + r];
                amax = amax.max(v.abs());
                *x = -v;
            }
            let mut br = self.b[r];
            for (i, &c0) in self.d0.iter().enumerate() {
                let c = a[c0 * m + r];
                amax = amax.max(c.abs());
                if c != 0.0 {
                    br -= c * self.t0[i];
                    for &(col, p) in &self.p_list[self.p_off[i]..self.p_off[i + 1]] {
                        let j = self.pos[col];
                        row[j] += if j < m1 { c * p } else { -c * p };
                    }
                }
            }
            row[st - 1] = br;
        }
        let scale = amax.max(f64::MIN_POSITIVE);
        let aug = &mut self.aug;
        let mut min_pivot = self.pivot0;
        for k in 0..m1 {
            let mut p = k;
            for r in k + 1..m1 {
                if aug[r * st + k].abs() > aug[p * st + k].abs() {
                    p = r;
                }
            }
            self.piv[k] = p;
            if p != k {
                let (lo, hi) = aug.split_at_mut(p * st);
                lo[k * st..k * st + st].swap_with_slice(&mut hi[..st]);
            }
            let d = aug[k * st + k];
            if d.abs() <= RANK_TOL * scale {
                return None;
            }
            min_pivot = min_pivot.min(d.abs());
            let (top, bottom) = aug.split_at_mut((k + 1) * st);
            let pivot = &top[k * st + k + 1..];
            for row in bottom.chunks_exact_mut(st) {
                let f = row[k] / d;
                row[k] = f;
                // Sparse rows (a knife edge touches a few velocities): nothing to do (up to
                // the sign of zero entries).
                if f == 0.0 {
                    continue;
                }
                for (x, y) in row[k + 1..].iter_mut().zip(pivot) {
                    *x -= f * y;
                }
            }
        }
        Some(min_pivot / scale)
    }

    /// Solves $A_{1,D_1}^\prime x = y$ in place (`y` of length $m_1$) with the factors of
    /// [`factor`](Self::factor).
    fn solve(&self, y: &mut [f64]) {
        let (m1, st) = (self.m1(), self.stride());
        let lu = &self.aug;
        for (k, &p) in self.piv.iter().enumerate() {
            y.swap(k, p);
        }
        for i in 0..m1 {
            let mut s = y[i];
            for (l, yk) in lu[i * st..i * st + i].iter().zip(&y[..i]) {
                s -= l * yk;
            }
            y[i] = s;
        }
        for i in (0..m1).rev() {
            let row = &lu[i * st..i * st + m1];
            let mut s = y[i];
            for (u, yk) in row[i + 1..].iter().zip(&y[i + 1..m1]) {
                s -= u * yk;
            }
            // The reciprocal depends on the factors alone: no division on the chain.
            y[i] = s * (1.0 / row[i]);
        }
    }

    /// Forms $G$ and $g$ ([`gmat`](Self::gmat), [`gvec`](Self::gvec)): back substitution on
    /// the right-hand sides of [`aug`](Self::aug) for the rows of $D_1$, then $P$ applied for
    /// the rows of $D_0$ (the independent velocities' unit rows are set once per partition).
    pub(crate) fn form_g(&mut self) {
        let (m1, nv, st) = (self.m1(), self.nv(), self.stride());
        for i in (0..m1).rev() {
            let (head, tail) = self.aug.split_at_mut((i + 1) * st);
            let (u, x) = head[i * st..].split_at_mut(m1);
            // x -= sum_{k > i} u_ik x_k, k ascending.
            add_combination(x, m1 - i - 1, |t| {
                (&tail[t * st + m1..t * st + st], -u[i + 1 + t])
            });
            // One division: the row is short and the divisions were on the critical path.
            let r = 1.0 / u[i];
            for xi in x.iter_mut() {
                *xi *= r;
            }
        }
        let nu = self.gmat.nrows();
        let g = self.gmat.as_mut_slice();
        let gv = self.gvec.as_mut_slice();
        // The rows of the independent velocities (unit rows, g zero) are set once per
        // partition (`set_fixed_entries`): only the dependent rows change.
        for (row, &d) in self.aug.chunks_exact(st).zip(&self.d1) {
            for (j, &x) in row[m1..m1 + nv].iter().enumerate() {
                g[j * nu + d] = x;
            }
            gv[d] = row[st - 1];
        }
        // The rows of D0: P applied to the rows of R (the unit rows of the independent
        // velocities and the rows of D1 just written).
        for (i, &d) in self.d0.iter().enumerate() {
            let terms = &self.p_list[self.p_off[i]..self.p_off[i + 1]];
            gv[d] = terms
                .iter()
                .fold(self.t0[i], |s, &(col, p)| s + p * gv[col]);
            for gc in g.chunks_exact_mut(nu) {
                gc[d] = terms.iter().fold(0.0, |s, &(col, p)| s + p * gc[col]);
            }
        }
        // The same rows in lane blocks: D1's from the eliminated rows (their padding stays
        // zero), D0's from P.
        let nb = Self::lane_blocks(nv);
        for (row, &d) in self.aug.chunks_exact(st).zip(&self.d1) {
            let (full, tail) = row[m1..m1 + nv].as_chunks::<LANES>();
            let blocks = &mut self.gp[d * nb..d * nb + nb];
            for (blk, chunk) in blocks.iter_mut().zip(full) {
                *blk = *chunk;
            }
            if let Some(last) = blocks.last_mut().filter(|_| !tail.is_empty()) {
                for (x, &t) in last.iter_mut().zip(tail) {
                    *x = t;
                }
            }
        }
        for (i, &d) in self.d0.iter().enumerate() {
            for bb in 0..nb {
                let mut acc = [0.0; LANES];
                for &(col, p) in &self.p_list[self.p_off[i]..self.p_off[i + 1]] {
                    axpy(&mut acc, p, &self.gp[col * nb + bb]);
                }
                self.gp[d * nb + bb] = acc;
            }
        }
    }

    /// $w$ from the current $\gamma$ ([`gamma`](Self::gamma)): $\dot u = G\dot v + w$, zero
    /// on the independent velocities. `y` is scratch of length $\ge m_1$.
    pub(crate) fn form_w(&mut self, y: &mut [f64]) {
        let (m, m1) = (self.m, self.m1());
        let a = self.a.as_slice();
        Self::apply_e0(&self.e0, &self.r0, self.gamma.as_slice(), &mut self.w0);
        let y = &mut y[..m1];
        for (yk, &r) in y.iter_mut().zip(&self.r1) {
            let mut s = self.gamma[r];
            for (&c0, w0) in self.d0.iter().zip(&self.w0) {
                s -= a[c0 * m + r] * w0;
            }
            *yk = s;
        }
        self.solve(y);
        // w is zero on the independent velocities (set once per partition).
        for (&x, &d) in y.iter().zip(&self.d1) {
            self.w[d] = x;
        }
        for (i, &d) in self.d0.iter().enumerate() {
            let mut s = self.w0[i];
            for &(col, p) in &self.p_list[self.p_off[i]..self.p_off[i + 1]] {
                let j = self.pos[col];
                if j < m1 {
                    s += p * y[j];
                }
            }
            self.w[d] = s;
        }
    }
}
