//! The state of a model: time, coordinates and independent velocities.

/// Time, coordinates `q` and independent velocities `v`. Without constraints `v` is the
/// joint-velocity vector `u`; with velocity constraints it holds the pseudo-velocities.
#[derive(Clone, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Coordinates.
    pub q: Vec<f64>,
    /// Independent velocities.
    pub v: Vec<f64>,
}

impl State {
    /// The neutral state at $t = 0$: every coordinate zero (length [`Model::nq`]) and every
    /// independent velocity zero (length [`Model::nv`], which is [`Model::nu`] without
    /// constraints). Without constraints, and with constraints whose right-hand sides $b$ are
    /// zero there, it is at rest; a constraint that prescribes motion ($u = G v + g$ with
    /// $g \neq 0$, such as a [`DrivenJoint`](crate::DrivenJoint) moving at $t = 0$) moves
    /// the dependent velocities.
    ///
    /// [`Model::nq`]: crate::Model::nq
    /// [`Model::nv`]: crate::Model::nv
    /// [`Model::nu`]: crate::Model::nu
    pub fn neutral(model: &crate::Model) -> Self {
        Self {
            t: 0.0,
            q: vec![0.0; model.nq()],
            v: vec![0.0; model.nv()],
        }
    }
}
