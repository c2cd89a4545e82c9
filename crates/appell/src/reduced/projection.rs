//! The projection of the joint-space $M$, $\tilde M = G^T M G$, through the two stages of the
//! elimination ([`MassProjection::JointSpace`](super::MassProjection::JointSpace)), and
//! $\tilde F = G^T f$.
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
pub(crate) fn axpy(acc: &mut Lanes, c: f64, x: &Lanes) {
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

    /// $\tilde M$ into [`mred`](Self::mred) (exactly symmetric) from $M$, after
    /// [`form_g`](Self::form_g) (the rows of $X$ are those of [`gp`](Self::gp) on $D_1$).
    pub(crate) fn project_mass(&mut self, mass: &DMatrix<f64>) {
        let nu = mass.nrows();
        let (nv, m1) = (self.nv(), self.m1());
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
        // Row r of M_R Z = M_R[r, I] + sum_l M_R[r, D1_l] X_l (M_F is symmetric: its row c_r
        // is its column c_r).
        for (mz, &cr) in self.mzp.chunks_exact_mut(nb).zip(&self.rvel) {
            let col = &ms[cr * nu..cr * nu + nu];
            for (bb, out) in mz.iter_mut().enumerate() {
                let mut acc = gather(col, &self.ilanes[bb], &self.imask[bb]);
                for &c in &self.d1 {
                    axpy(&mut acc, col[c], &self.gp[c * nb + bb]);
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
                for (k, &d) in self.d1.iter().enumerate() {
                    axpy(
                        &mut acc,
                        self.gp[d * nb + a / LANES][a % LANES],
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
    /// [`form_g`](Self::form_g): $\sum_k f_k G_{k,:}$ over the rows of $G$ in lane blocks.
    pub(crate) fn project_force(&mut self) {
        let nv = self.nv();
        if nv == 0 {
            return;
        }
        let nb = Self::lane_blocks(nv);
        let f = self.tmp.as_slice();
        for (bb, o) in self.fred.as_mut_slice().chunks_mut(LANES).enumerate() {
            let mut acc = [0.0; LANES];
            for (k, &fk) in f.iter().enumerate() {
                axpy(&mut acc, fk, &self.gp[k * nb + bb]);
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
