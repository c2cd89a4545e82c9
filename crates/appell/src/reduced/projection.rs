//! The projection $\tilde M = G^T M G$, $\tilde F = G^T f$ through the two stages of the
//! elimination.
//!
//! $G$ factors as $G = T Z$: the constant rows give the fixed, sparse
//! $T$ ($n_u \times (m_1 + n_v)$: the unit columns of the velocities $R = D_1 \cup I$ and the
//! rows of $P$ on $D_0$), the factored rows give $Z = \begin{bmatrix} X \cr I\end{bmatrix}$ with
//! $X$ the $m_1 \times n_v$ rows of $G$ on $D_1$. Hence
//! $$\tilde M = Z^T M_R Z = X^T Y + B,\qquad
//!   \begin{bmatrix} Y \cr B\end{bmatrix} = M_R Z,\qquad M_R = T^T M T,$$
//! $M_R$ gathered from $M$ (plus $P$'s few terms). At $n_u = 17$, $m_1 = 5$, $n_v = 8$ this is
//! $m_1 (m_1 + 2 n_v) = 105$ row updates of length $n_v$ against the $n_u$-long columns of
//! $M G$ and $G^T (M G)$ (about 1 800 products). Rows of length $n_v$ are kept in blocks of
//! [`LANES`] (zero-padded), so that every update is one fixed-size vector operation whatever
//! $n_v$: at these sizes loops of run-time length cost more than their arithmetic.

use nalgebra::DMatrix;

use super::Reduced;

/// Width of the blocks that rows of length $n_v$ are kept in.
pub(crate) const LANES: usize = 8;

/// A block of a row.
pub(crate) type Lanes = [f64; LANES];

/// `acc += c x`, lane by lane.
#[inline(always)]
fn axpy(acc: &mut Lanes, c: f64, x: &Lanes) {
    for (a, &v) in acc.iter_mut().zip(x) {
        *a += c * v;
    }
}

/// `src[idx[l]] mask[l]` for the eight lanes: a block formed in registers (written lane by
/// lane into memory and read back whole, it would wait for a failed store forward).
#[inline(always)]
fn gather(src: &[f64], idx: &[usize; LANES], mask: &Lanes) -> Lanes {
    std::array::from_fn(|l| src[idx[l]] * mask[l])
}

impl Reduced {
    /// Blocks per row of length $n_v$.
    pub(crate) fn lane_blocks(nv: usize) -> usize {
        nv.div_ceil(LANES)
    }

    /// The lane blocks of the independent velocities (indices padded with 0, masks 1 on the
    /// velocities and 0 on the padding), after the partition changed.
    pub(crate) fn set_lanes(&mut self) {
        for (bb, (idx, mask)) in self.ilanes.iter_mut().zip(&mut self.imask).enumerate() {
            for l in 0..LANES {
                let j = bb * LANES + l;
                (idx[l], mask[l]) = match self.indep.get(j) {
                    Some(&c) => (c, 1.0),
                    None => (0, 0.0),
                };
            }
        }
    }

    /// $\tilde M$ into [`mred`](Self::mred) (exactly symmetric), after
    /// [`form_g`](Self::form_g); leaves $X$ in lane blocks for
    /// [`project_force`](Self::project_force).
    pub(crate) fn project_mass(&mut self, mass: &DMatrix<f64>) {
        let nu = mass.nrows();
        let (nv, m1, st) = (self.nv(), self.m1(), self.stride());
        if nv == 0 {
            return;
        }
        let nb = Self::lane_blocks(nv);
        let (pt_off, pt) = (&self.pt_off, &self.pt_list);
        let terms = |a: usize| &pt[pt_off[a]..pt_off[a + 1]];
        // M_R = T^T M T is M_F at the velocities of R, M_F being M with the columns, then
        // the rows, of the coupled velocities c_a added p times those of their d in D0
        // (which are not in R: untouched).
        let ms = if self.coupled.is_empty() {
            mass.as_slice()
        } else {
            let mf = &mut self.mf[..nu * nu];
            let ms = mass.as_slice();
            mf.copy_from_slice(ms);
            // The folded columns from M itself, not from the copy just stored (whose reads
            // would wait for the copy's stores to retire).
            for &a in &self.coupled {
                let ca = self.rvel[a];
                for (k, x) in mf[ca * nu..ca * nu + nu].iter_mut().enumerate() {
                    *x = terms(a)
                        .iter()
                        .fold(ms[ca * nu + k], |s, &(d, p)| s + p * ms[d * nu + k]);
                }
            }
            for &a in &self.coupled {
                let ca = self.rvel[a];
                for &(d, p) in terms(a) {
                    for c in 0..nu {
                        mf[c * nu + ca] += p * mf[c * nu + d];
                    }
                }
            }
            &self.mf[..nu * nu]
        };
        // X, the rows of G on D1, in blocks.
        for (xl, row) in self.xp.chunks_exact_mut(nb).zip(self.aug.chunks_exact(st)) {
            let x = &row[m1..m1 + nv];
            let (full, tail) = x.as_chunks::<LANES>();
            for (blk, chunk) in xl.iter_mut().zip(full) {
                *blk = *chunk;
            }
            if let Some(last) = xl.get_mut(full.len()) {
                // The zero-padded block of a row whose length is not a multiple of LANES.
                *last = [0.0; LANES];
                last[..tail.len()].copy_from_slice(tail);
            }
        }
        // Row r of M_R Z = M_R[r, I] + sum_l M_R[r, D1_l] X_l (M_F is symmetric: its row c_r
        // is its column c_r).
        for (mz, &cr) in self.mzp.chunks_exact_mut(nb).zip(&self.rvel) {
            let col = &ms[cr * nu..cr * nu + nu];
            for (bb, out) in mz.iter_mut().enumerate() {
                let mut acc = gather(col, &self.ilanes[bb], &self.imask[bb]);
                for (l, &c) in self.d1.iter().enumerate() {
                    axpy(&mut acc, col[c], &self.xp[l * nb + bb]);
                }
                *out = acc;
            }
        }
        // M~ row a = B_a + sum_k X_ka Y_k (Y: the first m1 rows of M_R Z, B the others);
        // the lower triangle mirrored (exact symmetry).
        let (y, b) = self.mzp.split_at(m1 * nb);
        let mred = self.mred.as_mut_slice();
        for (a, (out, ba)) in mred
            .chunks_exact_mut(nv)
            .zip(b.chunks_exact(nb))
            .enumerate()
        {
            for (bb, (o, &init)) in out.chunks_mut(LANES).zip(ba).enumerate() {
                let mut acc = init;
                for k in 0..m1 {
                    axpy(
                        &mut acc,
                        self.xp[k * nb + a / LANES][a % LANES],
                        &y[k * nb + bb],
                    );
                }
                copy_prefix(o, &acc);
            }
        }
        for j in 0..nv {
            for i in j + 1..nv {
                mred[i * nv + j] = mred[j * nv + i];
            }
        }
    }

    /// $\tilde F = G^T f$ for $f$ = [`tmp`](Self::tmp) into [`fred`](Self::fred), after
    /// [`project_mass`](Self::project_mass): $Z^T T^T f = f_F[I] + \sum_k f_F[D_{1,k}] X_k$,
    /// $f_F$ being $f$ folded by $T$ as $M$ is.
    pub(crate) fn project_force(&mut self) {
        let nv = self.nv();
        if nv == 0 {
            return;
        }
        let nb = Self::lane_blocks(nv);
        let f = if self.coupled.is_empty() {
            self.tmp.as_slice()
        } else {
            let nu = self.tmp.len();
            let ff = &mut self.ff[..nu];
            ff.copy_from_slice(self.tmp.as_slice());
            for &a in &self.coupled {
                let ca = self.rvel[a];
                for &(d, p) in &self.pt_list[self.pt_off[a]..self.pt_off[a + 1]] {
                    ff[ca] += p * ff[d];
                }
            }
            &self.ff[..nu]
        };
        for (bb, o) in self.fred.as_mut_slice().chunks_mut(LANES).enumerate() {
            let mut acc = gather(f, &self.ilanes[bb], &self.imask[bb]);
            for (k, &c) in self.d1.iter().enumerate() {
                axpy(&mut acc, f[c], &self.xp[k * nb + bb]);
            }
            copy_prefix(o, &acc);
        }
    }
}

/// The first `min(dst.len(), src.len())` entries of `src` into `dst`, element by element (a
/// `copy_from_slice` of run-time length calls `memcpy`).
#[inline(always)]
fn copy_prefix(dst: &mut [f64], src: &[f64]) {
    for (d, &x) in dst.iter_mut().zip(src) {
        *d = x;
    }
}
