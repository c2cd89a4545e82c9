//! $\tilde M = G^T M G$ by composite inertias against the pseudo-velocity Jacobians, without
//! the joint-space mass matrix.
//!
//! Let $V_i = J_i G$ be the $6 \times n_v$ Jacobian of body $i$'s spatial velocity (world
//! axes, about the reference point) with respect to the pseudo-velocities, so that
//! $\tilde M = \sum_i V_i^T I_i V_i$ (the paper's eq. (16) with the projected structural
//! matrices of (11)-(12), in spatial form). Down the tree, every velocity column $k$ of the
//! joint of body $i(k)$ adds the rank-one term $s_k\\, g_k$ ($s_k$: its Jacobian column,
//! $g_k$: row $k$ of $G$) to $V$: with $V_{k^-}$ the Jacobian just before column $k$ (the
//! parent's, plus the joint's earlier columns), splitting the pairs of columns on each path
//! into equal, earlier and later ones gives
//! $$\tilde M = \sum_k c_k\\, g_k^T g_k + g_k^T z_k + z_k^T g_k,\qquad
//!   f_k = I^c_{i(k)}\\, s_k,\quad c_k = s_k^T f_k,\quad z_k = f_k^T V_{k^-},$$
//! $I^c_i$ being the composite inertia of the subtree of body $i$: CRBA's composites, but
//! each column meets its ancestors through one $6 \times n_v$ product instead of one entry
//! of $M$ each, and no $G^T M G$ follows. Rows of length $n_v$ are kept in lane blocks, so
//! every step is a whole-block vector operation. [`MassProjection::cheaper_for`] weighs this
//! against CRBA and the projection of $M$ (docs/performance.md).

use crate::dynamics::{arr6_force, composite_inertias, dot6, motion6};
use crate::model::Model;
use crate::workspace::Workspace;

use super::Reduced;
use super::projection::{LANES, Lanes};

/// How [`reduced_dynamics`](super::reduced_dynamics) forms $\tilde M = G^T M G$.
///
/// Both give the same matrix up to rounding; they differ in cost. The default of a workspace
/// is [`MassProjection::cheaper_for`] its model; [`Workspace::set_mass_projection`]
/// overrides it.
///
/// ```
/// use appell::reduced::{MassProjection, reduced_dynamics};
/// use appell::{Inertia, JointKind, ModelBuilder, PointVelocity, Transform, Vec3, WORLD, Workspace};
///
/// // A Chaplygin sleigh: carriers x, y, heading θ, a knife edge behind the centre of mass.
/// let mut b = ModelBuilder::new();
/// b.body("x", Inertia::zero()).body("y", Inertia::zero());
/// b.body("sleigh", Inertia::diagonal(1.5, Vec3::zeros(), 0.2, 0.2, 0.2));
/// b.joint("x", JointKind::Prismatic { axis: Vec3::x() }, WORLD, "x", Transform::identity());
/// b.joint("y", JointKind::Prismatic { axis: Vec3::y() }, "x", "y", Transform::identity());
/// let yaw = JointKind::Revolute { axis: Vec3::z() };
/// b.joint("theta", yaw, "y", "sleigh", Transform::identity());
/// let edge = Vec3::new(-0.3, 0.0, 0.0);
/// b.constraint(PointVelocity::knife_edge("knife", "sleigh", edge, Vec3::y()));
/// let model = b.build()?;
/// let (q, v) = ([0.0, 0.0, 0.4], [1.0, 0.5]);
///
/// let mut ws = Workspace::new(&model);
/// assert_eq!(ws.mass_projection(), MassProjection::cheaper_for(&model));
/// let mut vdot = Vec::new();
/// for projection in [MassProjection::PseudoVelocity, MassProjection::JointSpace] {
///     ws.set_mass_projection(projection);
///     vdot.push(reduced_dynamics(&model, &mut ws, 0.0, &q, &v, None)?.clone());
/// }
/// assert!((&vdot[0] - &vdot[1]).norm() < 1e-12 * vdot[1].norm());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum MassProjection {
    /// Composite inertias against the pseudo-velocity Jacobians $V_i = J_i G$ (this
    /// module): about $2 n_v + 12$ vector operations of $n_v$ lanes per velocity column,
    /// whatever the depth of the tree. The joint-space $M$ is not formed.
    PseudoVelocity,
    /// $M$ by the composite-rigid-body algorithm ([`crba`](crate::dynamics::crba)), then
    /// $G^T M G$ through the structure of $G$: a six-vector product per non-zero entry of
    /// $M$ and $m_1 (m_1 + 2 n_v)$ vector operations. Leaves
    /// [`Workspace::mass_matrix`] current.
    JointSpace,
}

/// The `f64` lanes of the widest vector registers this build targets (8 with AVX-512, 4 with
/// AVX, 2 otherwise): how many vector instructions one operation on a block of
/// [`LANES`] costs.
pub(crate) const VECTOR_LANES: usize = if cfg!(target_feature = "avx512f") {
    8
} else if cfg!(target_feature = "avx") {
    4
} else {
    2
};

impl MassProjection {
    /// The cheaper of the two for `model` on the vector width this build targets, by a count
    /// of vector instructions: operations on blocks of eight lanes ($n_b = \lceil n_v / 8
    /// \rceil$ blocks per row) cost $r = 8 / w$ instructions each for registers of $w$
    /// lanes (AVX-512: $w = 8$, AVX: 4, SSE2: 2), six-vector products one each.
    /// - [`PseudoVelocity`](Self::PseudoVelocity): per velocity column, $n_b (n_v + 13)$
    ///   block operations (the block of $f_k^T V$ and $c_k g_k / 2$, the $n_v$ rows of $N$,
    ///   the six of $V$), a quarter more when its one-block kernel's $n_v + 6$ rows of
    ///   $r$ registers each exceed the register file (32 with AVX-512, else 16) and spill;
    /// - [`JointSpace`](Self::JointSpace): two six-vector products per non-zero entry of $M$
    ///   at and left of the diagonal and eight per column (CRBA), then block operations:
    ///   $n_b (m_1 + n_v)(m_1 + 1)$ for $M_R Z$, $n_b n_v m_1$ for $X^T Y$, and $n_u^2 / 4$
    ///   for the fold of the constant rows ($m_0 > 0$).
    ///
    /// On the machine-tractor assembly ($n_u = 17$, $n_v = 8$, $m_1 = 5$) the counts are 357
    /// against 570 with AVX-512, where it takes [`PseudoVelocity`](Self::PseudoVelocity)
    /// (0.54 against 0.75 µs for the mass side on a Zen 4 core), and 892 against 760 with
    /// AVX, 1 785 against 1 140 with SSE2, where it takes [`JointSpace`](Self::JointSpace)
    /// (2 % and 5 % faster on a Zen 1 core; docs/performance.md). A tree with many
    /// pseudo-velocities and few constraints ($n_v \approx n_u$) takes
    /// [`JointSpace`](Self::JointSpace) on any build, its cost growing as $n_u^2$ rather
    /// than $n_u n_v^2$. The two agree to rounding, not bit for bit: fix the choice with
    /// [`Workspace::set_mass_projection`] for the same bits from builds for different
    /// targets.
    pub fn cheaper_for(model: &Model) -> Self {
        Self::cheaper_at_width(model, VECTOR_LANES)
    }

    /// [`cheaper_for`](Self::cheaper_for) for vector registers of `width` lanes of `f64`
    /// (clamped to 1-8), whatever this build targets: to choose for another machine.
    pub fn cheaper_at_width(model: &Model, width: usize) -> Self {
        let (nu, nv) = (model.nu(), model.nv());
        let (mut m0, mut m1) = (0, 0);
        for c in model.constraints() {
            *(if c.constant_rows() { &mut m0 } else { &mut m1 }) += c.dim();
        }
        let width = width.clamp(1, LANES);
        let (nb, r) = (Reduced::lane_blocks(nv), LANES / width);
        // The one-block kernel keeps nv + 6 rows of blocks in registers (32 with AVX-512,
        // 16 below): beyond them it spills, a quarter dearer (measured, see above).
        let registers = if width == LANES { 32 } else { 16 };
        let spills = nb == 1 && (nv + 6) * r > registers;
        let pseudo = nu * nb * (nv + 13) * r * if spills { 5 } else { 4 } / 4;
        let entries: usize = model.plan.starts.iter().map(|s| s[3] - s[0] + 1).sum();
        let fold = if m0 > 0 { nu * nu / 4 } else { 0 };
        let blocks = nb * ((m1 + nv) * (m1 + 1) + nv * m1) + fold;
        let joint = 2 * entries + 8 * nu + blocks * r;
        if pseudo <= joint {
            Self::PseudoVelocity
        } else {
            Self::JointSpace
        }
    }
}

/// $\tilde M$ into `ws.red.mred` (exactly symmetric) on the current positions, after
/// [`Reduced::form_g`] (which leaves $G$'s rows in `gp`). Overwrites the composite inertias.
pub(crate) fn project_mass_by_columns(model: &Model, ws: &mut Workspace) {
    let nv = ws.red.nv();
    if nv == 0 {
        return;
    }
    composite_inertias(model, ws);
    let jac = ws.jac.as_slice().as_chunks::<6>().0;
    let red = &mut ws.red;
    // Constant block counts give loops the compiler unrolls.
    let nb = Reduced::lane_blocks(nv);
    match nb {
        1 => red.sum_over_columns_narrow::<VECTOR_LANES>(model, jac, &ws.composite),
        2 => red.sum_over_columns(2, model, jac, &ws.composite),
        _ => red.sum_over_columns(nb, model, jac, &ws.composite),
    }
    // M~ = N + N^T, exactly symmetric.
    let n = red.mp.as_flattened();
    let st = nb * LANES;
    for (b, col) in red.mred.as_mut_slice().chunks_exact_mut(nv).enumerate() {
        for (a, x) in col.iter_mut().enumerate() {
            *x = n[a * st + b] + n[b * st + a];
        }
    }
}

impl Reduced {
    /// [`sum_over_columns`](Self::sum_over_columns) for $n_v \le$ [`LANES`] with the rows
    /// in registers, `W` lanes of every row at a time (lanes `W p .. W p + W` in pass $p$),
    /// `W` being one vector register's lanes ([`VECTOR_LANES`]). In one pass (`W` =
    /// [`LANES`]) the body's $V$ and the rows of $N$ stay in registers while its columns are
    /// added, $n_v + 6$ registers. In narrower passes, which have 16 registers, that would
    /// spill: $f_k$, $c_k$ are formed once beforehand, and each pass runs down the tree for
    /// the $y_k = f_k^T V_{k^-} + \frac12 c_k g_k$ (the six rows of $V$ in registers), then
    /// over the columns for $N = \sum_k g_k^T y_k$ (the rows of $N$ in registers). Every
    /// lane sees the same operations in the same order whatever `W`: the result does not
    /// depend on it.
    fn sum_over_columns_narrow<const W: usize>(
        &mut self,
        model: &Model,
        jac: &[[f64; 6]],
        composite: &[crate::spatial::SpatialInertia],
    ) {
        let nv = self.nv();
        debug_assert!(nv <= LANES && LANES.is_multiple_of(W));
        let passes = nv.div_ceil(W);
        if passes == 1 {
            return self.sum_over_columns_fused::<W>(model, jac, composite);
        }
        for (i, body) in model.bodies.iter().enumerate() {
            for k in moving_columns(body, &self.gzero) {
                let (f, c) = column_terms(&jac[k], &composite[i]);
                self.fc[k] = [f[0], f[1], f[2], f[3], f[4], f[5], 0.5 * c, 0.0];
            }
        }
        for pass in 0..passes {
            let lo = pass * W;
            let lanes = |x: &Lanes| -> [f64; W] { std::array::from_fn(|l| x[lo + l]) };
            let (gp, gzero, fc) = (&self.gp, &self.gzero, &self.fc);
            let vp = self.vp.as_chunks_mut::<6>().0;
            for (i, body) in model.bodies.iter().enumerate() {
                let mut v: [[f64; W]; 6] = match body.parent {
                    Some(p) => std::array::from_fn(|r| lanes(&vp[p.0][r])),
                    None => [[0.0; W]; 6],
                };
                for k in moving_columns(body, gzero) {
                    let (s, t) = (&jac[k], &fc[k]);
                    let g = lanes(&gp[k]);
                    let mut y = scaled_sum(&[0.0; W], t[6], &g);
                    for (vr, &fr) in v.iter().zip(t) {
                        y = scaled_sum(&y, fr, vr);
                    }
                    self.yc[k][lo..lo + W].copy_from_slice(&y);
                    v = std::array::from_fn(|r| scaled_sum(&v[r], s[r], &g));
                }
                for (dst, src) in vp[i].iter_mut().zip(&v) {
                    dst[lo..lo + W].copy_from_slice(src);
                }
            }
            // N += g_k^T y_k in the same order of k as above (every row, even for a unit g:
            // indexed by constants alone, N stays in registers).
            let mut n = [[0.0; W]; LANES];
            for body in &model.bodies {
                for k in moving_columns(body, gzero) {
                    let (gk, y) = (&gp[k], lanes(&self.yc[k]));
                    n = std::array::from_fn(|a| scaled_sum(&n[a], gk[a], &y));
                }
            }
            for (dst, src) in self.mp[..nv].iter_mut().zip(&n) {
                dst[lo..lo + W].copy_from_slice(src);
            }
        }
    }

    /// The one-pass case of [`sum_over_columns_narrow`](Self::sum_over_columns_narrow).
    #[inline(always)]
    fn sum_over_columns_fused<const W: usize>(
        &mut self,
        model: &Model,
        jac: &[[f64; 6]],
        composite: &[crate::spatial::SpatialInertia],
    ) {
        let nv = self.nv();
        let lanes = |x: &Lanes| -> [f64; W] { std::array::from_fn(|l| x[l]) };
        let (gp, gzero) = (&self.gp, &self.gzero);
        let vp = self.vp.as_chunks_mut::<6>().0;
        // N in registers: all LANES rows (those beyond nv stay zero, as g's padding is).
        let mut n = [[0.0; W]; LANES];
        for (i, body) in model.bodies.iter().enumerate() {
            let mut v: [[f64; W]; 6] = match body.parent {
                Some(p) => std::array::from_fn(|r| lanes(&vp[p.0][r])),
                None => [[0.0; W]; 6],
            };
            for k in moving_columns(body, gzero) {
                let s = &jac[k];
                let (f, c) = column_terms(s, &composite[i]);
                let gk: &Lanes = &gp[k];
                let g = lanes(gk);
                // y = f^T V_{k-} + c/2 g; N += g^T y.
                let mut y = scaled_sum(&[0.0; W], 0.5 * c, &g);
                for (vr, &fr) in v.iter().zip(&f) {
                    y = scaled_sum(&y, fr, vr);
                }
                n = std::array::from_fn(|a| scaled_sum(&n[a], gk[a], &y));
                v = std::array::from_fn(|r| scaled_sum(&v[r], s[r], &g));
            }
            for (dst, src) in vp[i].iter_mut().zip(&v) {
                dst[..W].copy_from_slice(src);
            }
        }
        for (dst, src) in self.mp[..nv].iter_mut().zip(&n) {
            dst[..W].copy_from_slice(src);
        }
    }

    /// $N$ with $\tilde M = N + N^T$ into [`mp`](Self::mp), rows of $n_b$ lane blocks: the
    /// same operations in the same order as
    /// [`sum_over_columns_narrow`](Self::sum_over_columns_narrow), through memory.
    #[inline(always)]
    fn sum_over_columns(
        &mut self,
        nb: usize,
        model: &Model,
        jac: &[[f64; 6]],
        composite: &[crate::spatial::SpatialInertia],
    ) {
        let nv = self.nv();
        let (gp, gzero) = (&self.gp, &self.gzero);
        let (vp, mp, yp) = (&mut self.vp, &mut self.mp, &mut self.yp);
        mp.fill([0.0; LANES]);
        let w = 6 * nb;
        for (i, body) in model.bodies.iter().enumerate() {
            let (done, rest) = vp.split_at_mut(i * w);
            let v = &mut rest[..w];
            match body.parent {
                Some(p) => v.copy_from_slice(&done[p.0 * w..p.0 * w + w]),
                None => v.fill([0.0; LANES]),
            }
            for k in moving_columns(body, gzero) {
                let s = &jac[k];
                let (f, c) = column_terms(s, &composite[i]);
                let g = &gp[k * nb..k * nb + nb];
                for (bb, y) in yp.iter_mut().enumerate() {
                    *y = scaled_sum(&[0.0; LANES], 0.5 * c, &g[bb]);
                    for (r, &fr) in f.iter().enumerate() {
                        *y = scaled_sum(y, fr, &v[r * nb + bb]);
                    }
                }
                for (row, &ga) in mp.chunks_exact_mut(nb).zip(g.as_flattened()).take(nv) {
                    for (out, y) in row.iter_mut().zip(yp.iter()) {
                        *out = scaled_sum(out, ga, y);
                    }
                }
                for (r, &sr) in s.iter().enumerate() {
                    for (vb, gb) in v[r * nb..r * nb + nb].iter_mut().zip(g) {
                        *vb = scaled_sum(vb, sr, gb);
                    }
                }
            }
        }
    }
}

/// `a + c x`, lane by lane, as a value.
#[inline(always)]
fn scaled_sum<const W: usize>(a: &[f64; W], c: f64, x: &[f64; W]) -> [f64; W] {
    std::array::from_fn(|l| a[l] + c * x[l])
}

/// The velocity columns of `body`'s joint whose row of $G$ is not identically zero.
#[inline(always)]
fn moving_columns<'a>(
    body: &crate::model::Body,
    gzero: &'a [bool],
) -> impl Iterator<Item = usize> + 'a {
    let j = &body.joint;
    (j.u_index..j.u_index + j.nu()).filter(move |&k| !gzero[k])
}

/// $f_k = I^c s_k$ and $c_k = s_k^T f_k$ for a Jacobian column $s_k$.
#[inline(always)]
fn column_terms(s: &[f64; 6], composite: &crate::spatial::SpatialInertia) -> ([f64; 6], f64) {
    let f = arr6_force(&composite.mul_motion(&motion6(s)));
    (f, dot6(s, &f))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduced::reduced_dynamics;
    use crate::{Inertia, JointKind, ModelBuilder, PointVelocity, Transform, Vec3, WORLD};

    /// A sleigh (knife edge) carrying a branched arm: $n_u = 9$, one row, $n_v = 8$.
    fn sleigh_with_arm() -> Model {
        let mut b = ModelBuilder::new();
        b.body("x", Inertia::zero()).body("y", Inertia::zero());
        b.body(
            "sleigh",
            Inertia::diagonal(1.5, Vec3::new(0.1, 0.0, 0.0), 0.2, 0.3, 0.4),
        );
        let prismatic = |axis| JointKind::Prismatic { axis };
        b.joint("x", prismatic(Vec3::x()), WORLD, "x", Transform::identity());
        b.joint("y", prismatic(Vec3::y()), "x", "y", Transform::identity());
        let yaw = JointKind::Revolute { axis: Vec3::z() };
        b.joint("theta", yaw, "y", "sleigh", Transform::identity());
        let axes = [
            Vec3::new(0.3, 0.8, 0.1),
            Vec3::x(),
            Vec3::new(-0.5, 0.2, 0.9),
            Vec3::y(),
            Vec3::new(0.6, -0.6, 0.4),
            Vec3::z(),
        ];
        let parents = ["sleigh", "a0", "a1", "a0", "a3", "a4"];
        for (i, (axis, parent)) in axes.iter().zip(parents).enumerate() {
            let name = format!("a{i}");
            let com = Vec3::new(0.2, 0.05 * i as f64, -0.1);
            b.body(
                &name,
                Inertia::diagonal(1.0 + i as f64, com, 0.05, 0.07, 0.09),
            );
            let place = Transform::from_xyz_rpy(
                Vec3::new(0.3, -0.1 * i as f64, 0.2),
                Vec3::new(0.1 * i as f64, -0.2, 0.3),
            );
            let joint = JointKind::Revolute {
                axis: axis.normalize(),
            };
            b.joint(format!("j{i}"), joint, parent, &name, place);
        }
        let edge = Vec3::new(-0.3, 0.0, 0.0);
        b.constraint(PointVelocity::knife_edge(
            "knife",
            "sleigh",
            edge,
            Vec3::y(),
        ));
        b.build().expect("model")
    }

    /// The one-block kernel's rows of $N$ with `W` lanes per pass.
    fn rows_of_n<const W: usize>(model: &Model, ws: &mut Workspace) -> Vec<Lanes> {
        composite_inertias(model, ws);
        let jac = ws.jac.as_slice().as_chunks::<6>().0;
        ws.red.mp.fill([0.0; LANES]);
        ws.red.fc.fill([f64::NAN; LANES]);
        ws.red
            .sum_over_columns_narrow::<W>(model, jac, &ws.composite);
        ws.red.mp[..ws.red.nv()].to_vec()
    }

    #[test]
    fn the_column_kernel_gives_the_same_bits_at_every_width() {
        let model = sleigh_with_arm();
        assert_eq!(model.nv(), 8);
        let q: Vec<f64> = (0..model.nq())
            .map(|i| 0.7 * (i as f64 + 1.0).sin())
            .collect();
        let v: Vec<f64> = (0..model.nv()).map(|i| (0.3 * i as f64).cos()).collect();
        let mut ws = Workspace::new(&model);
        ws.set_mass_projection(MassProjection::PseudoVelocity);
        reduced_dynamics(&model, &mut ws, 0.0, &q, &v, None).expect("rhs");
        let wide = rows_of_n::<8>(&model, &mut ws);
        assert!(wide.iter().flatten().all(|x| x.is_finite()));
        assert!(wide.iter().flatten().any(|&x| x != 0.0));
        // Bitwise: the same operations on every lane whatever the width.
        assert_eq!(rows_of_n::<4>(&model, &mut ws), wide);
        assert_eq!(rows_of_n::<2>(&model, &mut ws), wide);
        assert_eq!(rows_of_n::<1>(&model, &mut ws), wide);
        // And N + N^T is the projected joint-space mass matrix.
        let mred = ws.reduced_mass_matrix().clone();
        ws.set_mass_projection(MassProjection::JointSpace);
        reduced_dynamics(&model, &mut ws, 0.0, &q, &v, None).expect("rhs");
        let err = (&mred - ws.reduced_mass_matrix()).abs().max();
        assert!(err < 1e-12 * ws.reduced_mass_matrix().abs().max(), "{err}");
    }
}
