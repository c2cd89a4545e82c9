//! Pseudo-velocities and the reduced (Maggi / Gibbs–Appell) equations of a constrained tree.
//!
//! The constraints of the model stack into $A(q,t)\\,u = b(q,t)$ ($m$ rows). A partition of
//! the joint velocities into $n_v = n_u - m$ independent ones $v$ (the pseudo-velocities) and
//! $m$ dependent ones $u_d$ with an invertible block $A_d$ gives
//! $$u = G v + g,\qquad G = \begin{bmatrix} I \cr -A_d^{-1} A_i \end{bmatrix},\qquad
//!   g = \begin{bmatrix} 0 \cr A_d^{-1} b \end{bmatrix},$$
//! (rows in the partition's order), $A G = 0$, $A g = b$, and from $A \dot u = \gamma$,
//! $\dot u = G \dot v + w$ with $w = [0;\ A_d^{-1}\gamma]$: no derivative of $G$ is formed.
//! Projecting the tree's equations $M \dot u + h = \tau$ on $G$ gives the reduced equations
//! $$\tilde M \dot v = \tilde F,\qquad \tilde M = G^T M G,\qquad \tilde F = G^T(\tau - h - M w),$$
//! the paper's eqs. (16)-(17) with the structural matrices $\tilde W = W G$ of (11)-(12).
//!
//! The partition is chosen by complete pivoting on $A$ ([`choose_partition`]) or named by the
//! user ([`set_partition`]); [`reduced_dynamics`] reports through
//! [`Workspace::partition_quality`] when the dependent block becomes ill-conditioned, and
//! [`switch_partition`] re-chooses it and carries the state over.

use nalgebra::{DMatrix, DVector};

use crate::dynamics::{bias_current, cholesky_factor, cholesky_solve_packed, crba};
use crate::error::{DynamicsError, check_input};
use crate::kinematics::{update_positions, update_velocities};
use crate::model::Model;
use crate::workspace::Workspace;

/// Below this ratio of the current partition's smallest pivot to the best available one,
/// [`partition_needs_switch`] is true.
pub const SWITCH_RATIO: f64 = 0.2;

/// Relative pivot size below which rows count as linearly dependent.
pub const RANK_TOL: f64 = 1e-10;

/// Preallocated buffers of the reduced equations.
#[derive(Clone, Debug)]
pub(crate) struct Reduced {
    pub m: usize,
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    pub gamma: DVector<f64>,
    pub row_owner: Vec<usize>,
    pub indep: Vec<usize>,
    pub dep: Vec<usize>,
    /// Row-major $m \times (m + n_v + 1)$: $[A_d \\;\\; -A_i \\;\\; b]$ (columns in the
    /// partition's order) eliminated in place by [`factor`](Self::factor): the LU factors of
    /// $A_d$ (multipliers below the diagonal), then, after [`form_g`](Self::form_g), the
    /// dependent rows of $G$ and $g$ (row $r$ for `dep[r]`).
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
    /// $M G$, row-major in the buffer ($n_u$ rows of $n_v$).
    pub mg: DMatrix<f64>,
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
        let mut row_owner = Vec::with_capacity(m);
        for (i, c) in model.constraints().iter().enumerate() {
            row_owner.extend(std::iter::repeat_n(i, c.dim()));
        }
        Self {
            m,
            a: DMatrix::zeros(m, nu),
            b: DVector::zeros(m),
            gamma: DVector::zeros(m),
            row_owner,
            indep: (0..nv).collect(),
            dep: (nv..nu).collect(),
            aug: vec![0.0; m * (m + nv + 1)],
            piv: vec![0; m],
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
            mg: DMatrix::zeros(nu, nv),
            mred: DMatrix::zeros(nv, nv),
            fred: DVector::zeros(nv),
            vdot: DVector::zeros(nv),
            tmp: DVector::zeros(nu),
            quality: 1.0,
            best_quality: 1.0,
            chosen: m == 0,
        }
    }
}

/// Stacks the constraint rows $A$, $b$ on the current positions.
fn fill_constraints(model: &Model, ws: &mut Workspace, t: f64) {
    // Moved out for the constraints' shared borrow of the workspace (no allocation).
    let mut a = std::mem::replace(&mut ws.red.a, DMatrix::zeros(0, 0));
    let mut b = std::mem::replace(&mut ws.red.b, DVector::zeros(0));
    a.fill(0.0);
    let mut row = 0;
    for c in model.constraints() {
        let d = c.dim();
        c.rows(
            model,
            ws,
            t,
            a.rows_mut(row, d),
            &mut b.as_mut_slice()[row..row + d],
        );
        row += d;
    }
    ws.red.a = a;
    ws.red.b = b;
}

impl Reduced {
    /// Complete-pivoting elimination on a copy of $A$: the best dependent columns, the
    /// smallest pivot relative to the largest entry, or the rows that could not be pivoted.
    fn best_partition(&mut self, model: &Model) -> Result<f64, DynamicsError> {
        let (m, nu) = (self.m, self.a.ncols());
        self.work.copy_from(&self.a);
        self.work_b.copy_from(&self.b);
        for (i, r) in self.rows.iter_mut().enumerate() {
            *r = i;
        }
        for (j, c) in self.cols.iter_mut().enumerate() {
            *c = j;
        }
        let scale = self
            .a
            .iter()
            .fold(0.0f64, |s, x| s.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        let mut min_pivot = f64::INFINITY;
        for k in 0..m {
            let (mut pr, mut pc, mut best) = (k, k, -1.0);
            for r in k..m {
                for c in k..nu {
                    let x = self.work[(self.rows[r], self.cols[c])].abs();
                    if x > best {
                        (pr, pc, best) = (r, c, x);
                    }
                }
            }
            if best <= RANK_TOL * scale {
                let bscale = self.b.iter().fold(0.0f64, |s, x| s.max(x.abs())).max(1.0);
                let conflicting = (k..m).any(|r| self.work_b[self.rows[r]].abs() > 1e-9 * bscale);
                let names = self.dependency_names(model, k);
                return Err(if conflicting {
                    DynamicsError::ConflictingConstraints { constraints: names }
                } else {
                    DynamicsError::RedundantConstraints { constraints: names }
                });
            }
            min_pivot = min_pivot.min(best);
            self.rows.swap(k, pr);
            self.cols.swap(k, pc);
            let (prow, pcol) = (self.rows[k], self.cols[k]);
            let p = self.work[(prow, pcol)];
            for r in k + 1..m {
                let row = self.rows[r];
                let f = self.work[(row, pcol)] / p;
                if f != 0.0 {
                    for c in k..nu {
                        let col = self.cols[c];
                        self.work[(row, col)] -= f * self.work[(prow, col)];
                    }
                    self.work_b[row] -= f * self.work_b[prow];
                }
            }
        }
        Ok(if m == 0 { 1.0 } else { min_pivot / scale })
    }

    /// Error path of [`best_partition`](Self::best_partition), after `k` pivots: the names
    /// of the constraints whose rows take part in the linear dependencies, i.e. each
    /// unpivoted row together with the pivoted rows it is a combination of. Replays the
    /// elimination on $A$ while tracking the row combinations (allocates; errors only).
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
        let mut names: Vec<String> = Vec::new();
        for (r, _) in involved.iter().enumerate().filter(|(_, f)| **f) {
            let name = model.constraints()[self.row_owner[r]].name();
            if !names.iter().any(|n| n == name) {
                names.push(name.to_string());
            }
        }
        names
    }

    fn set_from_cols(&mut self) {
        let (m, nu) = (self.m, self.a.ncols());
        let mut dep: Vec<usize> = self.cols[..m].to_vec();
        dep.sort_unstable();
        let mut indep: Vec<usize> = (0..nu).filter(|c| !dep.contains(c)).collect();
        indep.sort_unstable();
        self.dep.copy_from_slice(&dep);
        self.indep.copy_from_slice(&indep);
    }

    /// Row stride of [`aug`](Self::aug).
    fn stride(&self) -> usize {
        self.m + self.indep.len() + 1
    }

    /// LU factorization with partial pivoting of $A_d$, by elimination on the rows of
    /// $[A_d\\;\\; -A_i\\;\\; b]$ (which also runs the forward substitution of $G$ and $g$);
    /// the smallest pivot relative to the largest entry of $A$, or `None` when singular.
    fn factor(&mut self) -> Option<f64> {
        let m = self.m;
        if m == 0 {
            return Some(1.0);
        }
        let st = self.stride();
        let a = self.a.as_slice();
        for (r, row) in self.aug.chunks_exact_mut(st).enumerate() {
            let (ad, rest) = row.split_at_mut(m);
            for (x, &col) in ad.iter_mut().zip(&self.dep) {
                *x = a[col * m + r];
            }
            for (x, &col) in rest.iter_mut().zip(&self.indep) {
                *x = -a[col * m + r];
            }
            rest[st - m - 1] = self.b[r];
        }
        let scale = max_abs(a).max(f64::MIN_POSITIVE);
        let aug = &mut self.aug;
        let mut min_pivot = f64::INFINITY;
        for k in 0..m {
            let mut p = k;
            for r in k + 1..m {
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
                // Rows of a driven joint or a driveline lock are mostly zero: nothing to do
                // (up to the sign of zero entries).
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

    /// Solves $A_d x = y$ in place (y of length m) with the factors of
    /// [`factor`](Self::factor).
    fn solve(&self, y: &mut [f64]) {
        let (m, st) = (self.m, self.stride());
        let lu = &self.aug;
        for (k, &p) in self.piv.iter().enumerate() {
            y.swap(k, p);
        }
        for i in 0..m {
            let mut s = y[i];
            for (l, yk) in lu[i * st..i * st + i].iter().zip(&y[..i]) {
                s -= l * yk;
            }
            y[i] = s;
        }
        for i in (0..m).rev() {
            let row = &lu[i * st..i * st + m];
            let mut s = y[i];
            for (u, yk) in row[i + 1..].iter().zip(&y[i + 1..m]) {
                s -= u * yk;
            }
            y[i] = s / row[i];
        }
    }

    /// Forms $G$ and $g$ from the factorization: back substitution on the right-hand sides
    /// of [`aug`](Self::aug), scattered into `gmat`, `gvec`.
    fn form_g(&mut self) {
        let (m, nv, st) = (self.m, self.indep.len(), self.stride());
        for i in (0..m).rev() {
            let (head, tail) = self.aug.split_at_mut((i + 1) * st);
            let (u, x) = head[i * st..].split_at_mut(m);
            // x -= sum_{k > i} u_ik x_k, k ascending.
            add_combination(x, m - i - 1, |t| {
                (&tail[t * st + m..t * st + st], -u[i + 1 + t])
            });
            let d = u[i];
            for xi in x.iter_mut() {
                *xi /= d;
            }
        }
        self.gmat.fill(0.0);
        self.gvec.fill(0.0);
        let nu = self.gmat.nrows();
        let g = self.gmat.as_mut_slice();
        for (j, &col) in self.indep.iter().enumerate() {
            g[j * nu + col] = 1.0;
        }
        for (r, &d) in self.dep.iter().enumerate() {
            let row = &self.aug[r * st + m..r * st + st];
            for (j, &x) in row[..nv].iter().enumerate() {
                g[j * nu + d] = x;
            }
            self.gvec[d] = row[nv];
        }
    }
}

/// The dependent rows of $[G\\;\\; g]$ in [`Reduced::aug`] (row $r$: velocity `dep[r]`'s row
/// of $G$, then its entry of $g$), after [`Reduced::form_g`]; `m` rows of stride `st`.
fn g_rows(aug: &[f64], m: usize, st: usize) -> impl Iterator<Item = &[f64]> {
    aug.chunks_exact(st.max(1)).map(move |row| &row[m..])
}

/// $\max_i |x_i|$ (0 when empty), four lanes at a time.
fn max_abs(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for (a, v) in acc.iter_mut().zip(c) {
            *a = a.max(v.abs());
        }
    }
    let tail = chunks
        .remainder()
        .iter()
        .fold(0.0f64, |s, v| s.max(v.abs()));
    acc.iter().fold(tail, |s, &a| s.max(a))
}

/// `x[i] += c_0 v_0[i] + c_1 v_1[i] + ...` for the `n` terms `term(t)` = $(v_t, c_t)$, added
/// in turn: four entries of `x` at a time stay in registers while the terms stream by
/// (one pass over `x` instead of one per term). Terms with $c_t = 0$ are skipped ($G$ and
/// the factors of $A_d$ are sparse), which changes at most the sign of a zero.
#[inline]
fn add_combination<'a>(x: &mut [f64], n: usize, term: impl Fn(usize) -> (&'a [f64], f64)) {
    let mut blocks = x.chunks_exact_mut(4);
    let mut i0 = 0;
    for blk in &mut blocks {
        let mut acc = [blk[0], blk[1], blk[2], blk[3]];
        for t in 0..n {
            let (v, c) = term(t);
            if c == 0.0 {
                continue;
            }
            let v = &v[i0..i0 + 4];
            for (a, vi) in acc.iter_mut().zip(v) {
                *a += vi * c;
            }
        }
        blk.copy_from_slice(&acc);
        i0 += 4;
    }
    for (l, xi) in blocks.into_remainder().iter_mut().enumerate() {
        let mut s = *xi;
        for t in 0..n {
            let (v, c) = term(t);
            if c != 0.0 {
                s += v[i0 + l] * c;
            }
        }
        *xi = s;
    }
}

/// Chooses the independent velocities by complete pivoting on $A(q, t)$ (largest pivots
/// become dependent). Errors name redundant or conflicting constraints.
pub fn choose_partition(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
) -> Result<(), DynamicsError> {
    update_positions(model, ws, q)?;
    fill_constraints(model, ws, t);
    let red = &mut ws.red;
    red.best_quality = red.best_partition(model)?;
    red.set_from_cols();
    red.quality = red.factor().ok_or(DynamicsError::SingularPartition)?;
    red.chosen = true;
    Ok(())
}

/// Names the independent velocities (by [`Model::u_names`]); the others become dependent.
/// Errors when the names are unknown, their number is not $n_v$, or $A_d$ is singular at `q`.
pub fn set_partition(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    independent: &[&str],
) -> Result<(), DynamicsError> {
    let mut idx = Vec::with_capacity(independent.len());
    for name in independent {
        idx.push(
            model
                .u_index(name)
                .ok_or_else(|| DynamicsError::UnknownVelocity {
                    name: name.to_string(),
                })?,
        );
    }
    idx.sort_unstable();
    idx.dedup();
    if idx.len() != model.nv() {
        return Err(DynamicsError::Dimension {
            what: "independent velocities",
            expected: model.nv(),
            got: idx.len(),
        });
    }
    update_positions(model, ws, q)?;
    fill_constraints(model, ws, t);
    let red = &mut ws.red;
    red.indep.copy_from_slice(&idx);
    let dep: Vec<usize> = (0..model.nu()).filter(|c| !idx.contains(c)).collect();
    red.dep.copy_from_slice(&dep);
    red.quality = red.factor().ok_or(DynamicsError::SingularPartition)?;
    red.best_quality = red.quality;
    red.chosen = true;
    Ok(())
}

/// The joint velocities $u = G(q,t) v + g(q,t)$ of pseudo-velocities `v` (readable as
/// [`Workspace::u_full`]); leaves $A$, $b$, $G$, $g$ and the positions current. Chooses a
/// partition first if none was chosen.
pub fn velocities_from_pseudo(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    v: &[f64],
) -> Result<(), DynamicsError> {
    check_input("v", v, model.nv())?;
    if ws.red.chosen {
        update_positions(model, ws, q)?;
        if ws.red.m > 0 {
            fill_constraints(model, ws, t);
        }
    } else {
        choose_partition(model, ws, t, q)?;
    }
    let red = &mut ws.red;
    if red.m == 0 {
        red.u.copy_from_slice(v);
        return Ok(());
    }
    red.quality = red.factor().ok_or(DynamicsError::SingularPartition)?;
    red.form_g();
    let nv = red.indep.len();
    for (&col, &vj) in red.indep.iter().zip(v) {
        red.u[col] = vj;
    }
    for (row, &d) in g_rows(&red.aug, red.m, red.stride()).zip(&red.dep) {
        let mut s = row[nv];
        for (g, vj) in row[..nv].iter().zip(v) {
            s += g * vj;
        }
        red.u[d] = s;
    }
    Ok(())
}

/// The reduced equations' right-hand side: pseudo-accelerations $\dot v = \tilde M^{-1}\tilde F$
/// at time `t`, coordinates `q`, pseudo-velocities `v` and joint forces `tau` (`None`: zero),
/// with every force element of the model applied.
///
/// Pipeline: positions → $A, b$ → $G, g$ → $u = G v + g$ → velocities → $\gamma$, $w$ →
/// force elements → $M$ (CRBA), $h$ (RNEA) → $\tilde M$, $\tilde F$ → Cholesky solve. Also
/// leaves $\dot u = G\dot v + w$ ([`Workspace::udot_full`]). Without constraints $G = I$ and
/// this is forward dynamics by CRBA. Allocation-free.
pub fn reduced_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    t: f64,
    q: &[f64],
    v: &[f64],
    tau: Option<&[f64]>,
) -> Result<&'w DVector<f64>, DynamicsError> {
    if let Some(tau) = tau {
        check_input("tau", tau, model.nu())?;
    }
    velocities_from_pseudo(model, ws, t, q, v)?;
    let u = std::mem::replace(&mut ws.red.u, DVector::zeros(0));
    let result = reduced_with_u(model, ws, t, q, u.as_slice(), tau);
    ws.red.u = u;
    result?;
    Ok(&ws.red.vdot)
}

fn reduced_with_u(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    u: &[f64],
    tau: Option<&[f64]>,
) -> Result<(), DynamicsError> {
    update_velocities(model, ws, u)?;
    let m = ws.red.m;
    if m > 0 {
        let mut gamma = std::mem::replace(&mut ws.red.gamma, DVector::zeros(0));
        let mut row = 0;
        for c in model.constraints() {
            let d = c.dim();
            c.gamma(model, ws, t, u, &mut gamma.as_mut_slice()[row..row + d]);
            row += d;
        }
        let red = &mut ws.red;
        red.w.fill(0.0);
        let mut y = std::mem::replace(&mut red.tmp, DVector::zeros(0));
        let y_m = &mut y.as_mut_slice()[..m];
        y_m.copy_from_slice(gamma.as_slice());
        red.solve(y_m);
        for (&x, &d) in y_m.iter().zip(&red.dep) {
            red.w[d] = x;
        }
        red.tmp = y;
        red.gamma = gamma;
    }
    // Applied loads.
    ws.clear_external_forces();
    let mut tau_all = std::mem::replace(&mut ws.red.tau, DVector::zeros(0));
    match tau {
        Some(x) => tau_all.copy_from_slice(x),
        None => tau_all.fill(0.0),
    }
    for f in model.force_elements() {
        if let Err(fault) = f.apply(model, ws, t, q, u, tau_all.as_mut_slice()) {
            ws.red.tau = tau_all;
            return Err(DynamicsError::ForceElement {
                element: f.name().to_string(),
                fault,
            });
        }
    }
    let bad = tau_all.iter().copied().find(|x| !x.is_finite());
    let bad_ext = ws
        .ext
        .iter()
        .flat_map(|f| f.angular.iter().chain(f.linear.iter()))
        .copied()
        .find(|x| !x.is_finite());
    if let Some(value) = bad.or(bad_ext) {
        ws.red.tau = tau_all;
        let element = model
            .force_elements()
            .first()
            .map_or_else(String::new, |f| f.name().to_string());
        return Err(DynamicsError::ForceElement {
            element,
            fault: crate::force::ForceFault::NonFinite { value },
        });
    }
    crba(model, ws);
    bias_current(model, ws);
    let red = &mut ws.red;
    // tmp = tau - h - M w
    for k in 0..tau_all.len() {
        red.tmp[k] = tau_all[k] - ws.h[k];
    }
    red.tau = tau_all;
    let nu = ws.mass.nrows();
    if m == 0 {
        ws.chol.copy_from(&ws.mass);
        cholesky_factor(ws.chol.as_mut_slice(), nu)
            .ok_or(DynamicsError::MassMatrixNotPositiveDefinite)?;
        red.vdot.copy_from(&red.tmp);
        cholesky_solve_packed(ws.chol.as_slice(), nu, red.vdot.as_mut_slice());
        red.udot.copy_from(&red.vdot);
        return Ok(());
    }
    // tmp -= M w; w is zero but on the dependent velocities.
    let ms = ws.mass.as_slice();
    let (dep, w) = (&red.dep, &red.w);
    add_combination(red.tmp.as_mut_slice(), dep.len(), |r| {
        (&ms[dep[r] * nu..dep[r] * nu + nu], -w[dep[r]])
    });
    project(&ws.mass, red);
    red.vdot.copy_from(&red.fred);
    // Factor the reduced mass matrix in the leading nv * nv of `chol` (mred stays readable).
    let nv = red.mred.nrows();
    let fac = &mut ws.chol.as_mut_slice()[..nv * nv];
    fac.copy_from_slice(red.mred.as_slice());
    cholesky_factor(fac, nv).ok_or(DynamicsError::ReducedMassNotPositiveDefinite)?;
    cholesky_solve_packed(fac, nv, red.vdot.as_mut_slice());
    // udot = G vdot + w: unit rows of G for the independent velocities, w zero there.
    for (&col, &x) in red.indep.iter().zip(red.vdot.iter()) {
        red.udot[col] = x;
    }
    for (row, &d) in g_rows(&red.aug, red.m, red.stride()).zip(&red.dep) {
        let mut s = red.w[d];
        for (g, x) in row[..nv].iter().zip(red.vdot.iter()) {
            s += g * x;
        }
        red.udot[d] = s;
    }
    Ok(())
}

/// $\tilde M = G^T M G$ (into `mred`, via `mg` = $M G$) and $\tilde F = G^T$ `tmp` (into
/// `fred`), using the structure of $G$: its row of an independent velocity is a unit row,
/// only the $m$ dependent rows (in [`Reduced::aug`]) are dense. Costs $O(n_u n_v (1 + m))$
/// instead of the dense $O(n_u^2 n_v)$, on contiguous columns of $M$ and rows of $M G$, and
/// allocates nothing (a dense `gemm` of this size packs through a heap buffer).
fn project(mass: &DMatrix<f64>, red: &mut Reduced) {
    let nu = mass.nrows();
    let (m, nv, st) = (red.m, red.indep.len(), red.stride());
    if nv == 0 {
        return;
    }
    let (ms, gd) = (mass.as_slice(), &red.aug[m..]);
    let (dep, indep) = (&red.dep, &red.indep);
    // M G, row-major (row i: n_v entries): (M G)_ij = M_{i,c_j} + sum_r M_{i,d_r} G_{d_r,j},
    // with M_{i,k} = M_{k,i} read down column i (M is exactly symmetric) and G's dependent
    // rows contiguous, so each row is one combination of G's rows.
    let mg = red.mg.as_mut_slice();
    for (i, row) in mg.chunks_exact_mut(nv).enumerate() {
        let mcol = &ms[i * nu..i * nu + nu];
        for (x, &cj) in row.iter_mut().zip(indep) {
            *x = mcol[cj];
        }
        add_combination(row, dep.len(), |r| (&gd[r * st..r * st + nv], mcol[dep[r]]));
    }
    // G^T (M G) by rows: row i is (M G)'s row c_i plus its dependent rows weighted by
    // G_{d_r,i}; the lower triangle is kept and mirrored, so the result is exactly symmetric.
    let mr = red.mred.as_mut_slice();
    for (i, &ci) in indep.iter().enumerate() {
        let row = &mut mr[i * nv..i * nv + nv];
        row.copy_from_slice(&mg[ci * nv..ci * nv + nv]);
        add_combination(row, dep.len(), |r| {
            (&mg[dep[r] * nv..dep[r] * nv + nv], gd[r * st + i])
        });
    }
    // Stored column-major, row i above is column i; its entries j <= i are the original
    // lower-triangle sums: mirror them over the others.
    for i in 0..nv {
        for j in 0..i {
            mr[j * nv + i] = mr[i * nv + j];
        }
    }
    let tmp = red.tmp.as_slice();
    for (i, &ci) in indep.iter().enumerate() {
        let mut f = tmp[ci];
        for (r, &d) in dep.iter().enumerate() {
            f += gd[r * st + i] * tmp[d];
        }
        red.fred[i] = f;
    }
}

/// Whether the current partition's dependent block has become ill-conditioned: its smallest
/// pivot is below [`SWITCH_RATIO`] of the best partition's at the current $A$ (from the last
/// [`reduced_dynamics`] or [`velocities_from_pseudo`]). Costs one complete-pivoting
/// elimination; call it once per accepted step, not per evaluation.
pub fn partition_needs_switch(model: &Model, ws: &mut Workspace) -> Result<bool, DynamicsError> {
    let red = &mut ws.red;
    if red.m == 0 {
        return Ok(false);
    }
    let best = red.best_partition(model)?;
    red.best_quality = best;
    Ok(red.quality < SWITCH_RATIO * best)
}

/// Re-chooses the partition at $(t, q)$ and maps the pseudo-velocities: `v` (old partition)
/// is replaced by the independent components of $u = G_{old} v + g_{old}$ under the new one.
pub fn switch_partition(
    model: &Model,
    ws: &mut Workspace,
    t: f64,
    q: &[f64],
    v: &mut [f64],
) -> Result<(), DynamicsError> {
    velocities_from_pseudo(model, ws, t, q, v)?;
    let u = ws.red.u.clone();
    choose_partition(model, ws, t, q)?;
    for (j, &col) in ws.red.indep.iter().enumerate() {
        v[j] = u[col];
    }
    Ok(())
}

/// Pseudo-velocities for given joint velocities $u$ under the current partition: the
/// independent components (the dependent ones are implied by the constraints).
pub fn pseudo_from_velocities(ws: &Workspace, u: &[f64], v: &mut [f64]) {
    for (j, &col) in ws.red.indep.iter().enumerate() {
        v[j] = u[col];
    }
}
