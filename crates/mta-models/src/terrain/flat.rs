//! Flat ground.

use super::HeightField;

/// Horizontal ground at a constant height: $h(x, y) = h_0$, zero gradient.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Flat {
    /// The ground height $h_0$ in metres.
    pub height: f64,
}

impl Flat {
    /// Flat ground at height `height` (metres).
    pub const fn new(height: f64) -> Self {
        Self { height }
    }
}

impl HeightField for Flat {
    fn h(&self, _x: f64, _y: f64) -> f64 {
        self.height
    }
    fn gradient(&self, _x: f64, _y: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn segment_mean(&self, _x: f64, _y: f64, _d: (f64, f64), _l: f64) -> (f64, (f64, f64)) {
        (self.height, (0.0, 0.0))
    }
}
