//! The height-field abstraction every wheel samples.

use nalgebra::Vector3;
use std::sync::Arc;

/// A ground surface $z = h(x, y)$ in the world frame (X forward, Y left,
/// Z up, metres).
///
/// Every wheel of the assembly — the tractor's `fl fr rl rr` and the sower's
/// `sl sr` — evaluates the field at **its own** contact point, so delays
/// between axles and differences between the tractor's and the sower's
/// tracks follow from geometry alone.
///
/// Implementations must be cheap, deterministic and allocation-free in
/// [`h`](Self::h) and [`gradient`](Self::gradient), and must return finite
/// values for every finite input (outside a profile's data the continuation
/// rule of that profile applies). The trait is object safe; use
/// `Box<dyn HeightField>` when the kind of ground is chosen at run time.
pub trait HeightField: Send + Sync + std::fmt::Debug {
    /// Ground height $h(x, y)$ in metres.
    fn h(&self, x: f64, y: f64) -> f64;

    /// Gradient $\left(\partial h/\partial x,\ \partial h/\partial y\right)$
    /// (dimensionless slopes).
    fn gradient(&self, x: f64, y: f64) -> (f64, f64);

    /// Height and gradient together (implementations may share work).
    fn h_and_gradient(&self, x: f64, y: f64) -> (f64, (f64, f64)) {
        (self.h(x, y), self.gradient(x, y))
    }

    /// Mean height and gradient over the points $(x + o\\,d_x,\ y + o\\,d_y)$ for the
    /// offsets $o$ in `offsets` along the direction `d` (e.g. a tyre's contact patch or an
    /// opener's footprint along its travel); `(0, (0, 0))` for no offsets. One call for all
    /// points: behind a `dyn HeightField` the samples are then statically dispatched.
    fn mean_h_and_gradient(
        &self,
        x: f64,
        y: f64,
        d: (f64, f64),
        offsets: &[f64],
    ) -> (f64, (f64, f64)) {
        if offsets.is_empty() {
            return (0.0, (0.0, 0.0));
        }
        let (mut h, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for &o in offsets {
            let (hk, (gxk, gyk)) = self.h_and_gradient(x + o * d.0, y + o * d.1);
            h += hk;
            gx += gxk;
            gy += gyk;
        }
        let w = 1.0 / offsets.len() as f64;
        (w * h, (w * gx, w * gy))
    }

    /// Unit upward surface normal
    /// $\mathbf n = (-h_x, -h_y, 1)/\sqrt{1 + h_x^2 + h_y^2}$.
    fn normal(&self, x: f64, y: f64) -> Vector3<f64> {
        let (gx, gy) = self.gradient(x, y);
        let n = Vector3::new(-gx, -gy, 1.0);
        n / n.norm()
    }
}

impl<T: HeightField + ?Sized> HeightField for Box<T> {
    fn h(&self, x: f64, y: f64) -> f64 {
        (**self).h(x, y)
    }
    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        (**self).gradient(x, y)
    }
    fn h_and_gradient(&self, x: f64, y: f64) -> (f64, (f64, f64)) {
        (**self).h_and_gradient(x, y)
    }
    fn mean_h_and_gradient(
        &self,
        x: f64,
        y: f64,
        d: (f64, f64),
        offsets: &[f64],
    ) -> (f64, (f64, f64)) {
        (**self).mean_h_and_gradient(x, y, d, offsets)
    }
}

impl<T: HeightField + ?Sized> HeightField for Arc<T> {
    fn h(&self, x: f64, y: f64) -> f64 {
        (**self).h(x, y)
    }
    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        (**self).gradient(x, y)
    }
    fn h_and_gradient(&self, x: f64, y: f64) -> (f64, (f64, f64)) {
        (**self).h_and_gradient(x, y)
    }
    fn mean_h_and_gradient(
        &self,
        x: f64,
        y: f64,
        d: (f64, f64),
        offsets: &[f64],
    ) -> (f64, (f64, f64)) {
        (**self).mean_h_and_gradient(x, y, d, offsets)
    }
}

impl<T: HeightField + ?Sized> HeightField for &T {
    fn h(&self, x: f64, y: f64) -> f64 {
        (**self).h(x, y)
    }
    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        (**self).gradient(x, y)
    }
    fn h_and_gradient(&self, x: f64, y: f64) -> (f64, (f64, f64)) {
        (**self).h_and_gradient(x, y)
    }
    fn mean_h_and_gradient(
        &self,
        x: f64,
        y: f64,
        d: (f64, f64),
        offsets: &[f64],
    ) -> (f64, (f64, f64)) {
        (**self).mean_h_and_gradient(x, y, d, offsets)
    }
}
