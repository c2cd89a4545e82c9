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
    /// The state at rest in the neutral configuration of a model without constraints.
    pub fn neutral(model: &crate::Model) -> Self {
        Self {
            t: 0.0,
            q: vec![0.0; model.nq()],
            v: vec![0.0; model.nu()],
        }
    }
}
