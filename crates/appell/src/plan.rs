//! Evaluation choices derived from a model once, when it is built: which short paths the
//! kinematics takes for each body (coordinate-axis revolutes, massless bodies, diagonal
//! inertias, ...), which coordinates are angles (their sines and cosines are evaluated in one
//! batch) and, for every velocity column, the ancestor columns CRBA visits, grouped by
//! the shape of their Jacobian columns. Kept in the [`Model`], so that a workspace serves every
//! model of its sizes.

use crate::joint::JointKind;
use crate::model::Model;
use crate::spatial::{Mat3, Vec3};

/// How the passes treat one body, decided once when the model is built, from what
/// does not change with the state (the model is immutable).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BodyPlan {
    /// The joint placement has no rotation: the joint frame's axes are the parent's, and
    /// the parent-to-joint product is skipped.
    pub plain_placement: bool,
    /// A revolute joint about $\pm$ a coordinate axis of its joint frame: index of the axis
    /// and whether it is the negative one. Its rotation mixes two columns of the
    /// joint-frame rotation instead of a general axis-angle product.
    pub coordinate_axis: Option<(usize, bool)>,
    /// Zero mass and zero rotational inertia: the body adds no world inertia and no
    /// inertial force. (A body of zero mass with a rotational inertia, which validation
    /// allows, is not massless here: it resists angular acceleration.)
    pub massless: bool,
    /// The inertia tensor about the centre of mass is diagonal in body axes.
    pub diagonal_inertia: bool,
    /// The centre of mass is the body-frame origin (a wheel's).
    pub com_at_origin: bool,
    /// Index into [`Plan::angles`] of the joint's first angle (its only one for a revolute,
    /// α of the Cardan angles α, β, γ otherwise); meaningless for joints without angles.
    pub angle: usize,
}

impl BodyPlan {
    fn of(b: &crate::model::Body, angle: usize) -> Self {
        let coordinate_axis = match b.joint.kind {
            JointKind::Revolute { axis } => (0..3).find_map(|a| {
                let e = Vec3::ith(a, 1.0);
                (axis == e)
                    .then_some((a, false))
                    .or((axis == -e).then_some((a, true)))
            }),
            _ => None,
        };
        let j = &b.inertia.inertia;
        Self {
            plain_placement: b.joint.placement.rotation == Mat3::identity(),
            coordinate_axis,
            massless: b.inertia.mass == 0.0 && j.iter().all(|&x| x == 0.0),
            diagonal_inertia: j == &Mat3::from_diagonal(&j.diagonal()),
            com_at_origin: b.inertia.com == Vec3::zeros(),
            angle,
        }
    }
}

/// Which half of a Jacobian column is zero whatever the configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Shape {
    /// Zero angular part: prismatic columns and the free joint's translations.
    Linear,
    /// Zero linear part: rotations about the reference point, i.e. of the first body,
    /// whose origin the reference point is.
    Angular,
    /// Both parts.
    Full,
}

impl Shape {
    /// $J_l \cdot f$ for a column $J_l$ of this shape: the same value as the full dot
    /// product, whose skipped terms are zero.
    #[inline]
    pub(crate) fn dot(self, c: &[f64; 6], f: &[f64; 6]) -> f64 {
        match self {
            Self::Linear => c[3] * f[3] + c[4] * f[4] + c[5] * f[5],
            Self::Angular => c[0] * f[0] + c[1] * f[1] + c[2] * f[2],
            Self::Full => {
                c[0] * f[0] + c[1] * f[1] + c[2] * f[2] + c[3] * f[3] + c[4] * f[4] + c[5] * f[5]
            }
        }
    }

    fn of(model: &Model, k: usize) -> Self {
        let i = model.u_body[k].0;
        let j = &model.bodies[i].joint;
        match j.kind {
            JointKind::Prismatic { .. } => Self::Linear,
            JointKind::Free if k < j.u_index + 3 => Self::Linear,
            _ if i == 0 => Self::Angular,
            _ => Self::Full,
        }
    }
}

/// Evaluation choices for a model, made once when the model is built (kept in the model, so
/// that a workspace serves any model of its sizes).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Plan {
    /// One per body, in body order.
    pub bodies: Vec<BodyPlan>,
    /// The coordinates that are angles, joint by joint in body order: a revolute joint's
    /// angle, the Cardan angles of a spherical joint ($q_{0..3}$) and of a free joint
    /// ($q_{3..6}$); not displacements or the free joint's position. Indices into $q$.
    pub angles: Vec<usize>,
    /// For velocity column $k$, the columns $l < k$ that move body $i(k)$ (its own joint's
    /// earlier columns and those of its ancestors), i.e. the non-zero entries left of the
    /// diagonal in row $k$ of $M$: `ancestors[starts[k][s]..starts[k][s + 1]]` for the
    /// columns of [`Shape`] `s` (linear, angular, full), ascending within each.
    pub ancestors: Vec<usize>,
    /// Offsets into [`ancestors`](Self::ancestors), four per column.
    pub starts: Vec<[usize; 4]>,
    /// The [`Shape`] of every column.
    pub shapes: Vec<Shape>,
    /// The children of body $i$ at `children[child_starts[i]..child_starts[i + 1]]`.
    pub children: Vec<usize>,
    pub child_starts: Vec<usize>,
    /// The constraint rows with constant coefficients, ascending: the row layout a
    /// workspace's reduced buffers are made for. Filled by the builder as it adds the
    /// constraints (after the rest of the plan).
    pub constant_rows: Vec<usize>,
}

impl Plan {
    pub(crate) fn new(model: &Model) -> Self {
        let mut ancestors = Vec::new();
        let mut starts = Vec::with_capacity(model.nu());
        let mut cols = Vec::new();
        for k in 0..model.nu() {
            cols.clear();
            let mut body = Some(model.u_body[k]);
            while let Some(b) = body {
                let j = &model.bodies[b.0].joint;
                cols.extend((j.u_index..j.u_index + j.nu()).filter(|&l| l < k));
                body = model.bodies[b.0].parent;
            }
            cols.sort_unstable_by_key(|&l| (Shape::of(model, l), l));
            let mut st = [ancestors.len(); 4];
            for (g, shape) in [Shape::Linear, Shape::Angular, Shape::Full]
                .iter()
                .enumerate()
            {
                let n = cols
                    .iter()
                    .filter(|&&l| Shape::of(model, l) == *shape)
                    .count();
                st[g + 1] = st[g] + n;
            }
            ancestors.extend_from_slice(&cols);
            starts.push(st);
        }
        let mut angles = Vec::new();
        let bodies = model
            .bodies
            .iter()
            .map(|b| {
                let (first, j) = (angles.len(), &b.joint);
                match j.kind {
                    JointKind::Revolute { .. } => angles.push(j.q_index),
                    JointKind::Spherical => angles.extend(j.q_index..j.q_index + 3),
                    JointKind::Free => angles.extend(j.q_index + 3..j.q_index + 6),
                    JointKind::Fixed | JointKind::Prismatic { .. } => {}
                }
                BodyPlan::of(b, first)
            })
            .collect();
        let mut children = Vec::with_capacity(model.bodies.len());
        let mut child_starts = Vec::with_capacity(model.bodies.len() + 1);
        for i in 0..model.bodies.len() {
            child_starts.push(children.len());
            children.extend(
                (i + 1..model.bodies.len())
                    .filter(|&c| model.bodies[c].parent.map(|p| p.0) == Some(i)),
            );
        }
        child_starts.push(children.len());
        Self {
            bodies,
            angles,
            ancestors,
            starts,
            shapes: (0..model.nu()).map(|k| Shape::of(model, k)).collect(),
            children,
            child_starts,
            constant_rows: Vec::new(),
        }
    }

    /// The children of body `i`, ascending.
    #[inline]
    pub(crate) fn children_of(&self, i: usize) -> &[usize] {
        &self.children[self.child_starts[i]..self.child_starts[i + 1]]
    }

    /// The columns $l < k$ that move the body of column $k$, by [`Shape`]: linear,
    /// angular, full.
    #[inline]
    pub(crate) fn ancestors_of(&self, k: usize) -> [&[usize]; 3] {
        let s = self.starts[k];
        let a = &self.ancestors[s[0]..s[3]];
        let (lin, rest) = a.split_at(s[1] - s[0]);
        let (ang, full) = rest.split_at(s[2] - s[1]);
        [lin, ang, full]
    }
}
