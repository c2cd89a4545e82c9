//! The height-field abstraction every wheel samples.

use nalgebra::Vector3;
use std::sync::Arc;

use super::segment::{POINT_INTERVAL, gauss_legendre_mean};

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

    /// Mean height and mean gradient over the segment of points
    /// $(x + s\\,d_x,\ y + s\\,d_y)$, $s \in [-\ell, \ell]$, $\ell$ = `half_length`, along the
    /// horizontal unit vector `d` (a tyre's contact patch, an opener's footprint): the
    /// continuous moving average, which passes a harmonic of wavenumber $k$ along the segment
    /// with the factor $\operatorname{sinc}(k\ell)$ (a set of points would pass fully the
    /// wavelengths equal to their spacing). The values at $(x, y)$ for a segment shorter than
    /// [`POINT_INTERVAL`](super::segment::POINT_INTERVAL).
    ///
    /// The default is composite 3-point Gauss–Legendre on panels of at most
    /// [`MAX_PANEL`](super::segment::MAX_PANEL), accurate for any smooth field (error stated
    /// there); [`Flat`](super::Flat) and [`TwoTrack`](super::TwoTrack) override it with the
    /// profiles' exact means. Allocation-free.
    fn segment_mean(&self, x: f64, y: f64, d: (f64, f64), half_length: f64) -> (f64, (f64, f64)) {
        if half_length.is_nan() || 2.0 * half_length < POINT_INTERVAL {
            return self.h_and_gradient(x, y);
        }
        let (h, gx, gy) = gauss_legendre_mean(-half_length, half_length, |s| {
            let (h, (gx, gy)) = self.h_and_gradient(x + s * d.0, y + s * d.1);
            (h, gx, gy)
        });
        (h, (gx, gy))
    }

    /// Unit upward surface normal
    /// $\mathbf n = (-h_x, -h_y, 1)/\sqrt{1 + h_x^2 + h_y^2}$.
    fn normal(&self, x: f64, y: f64) -> Vector3<f64> {
        let (gx, gy) = self.gradient(x, y);
        let n = Vector3::new(-gx, -gy, 1.0);
        n / n.norm()
    }
}

/// `HeightField` for a pointer to one: every method forwarded, so that a field behind a `Box`,
/// an `Arc` or a reference keeps its own (possibly exact, faster) overrides.
macro_rules! forward_height_field {
    ($($ptr:ty),*) => {$(
        impl<T: HeightField + ?Sized> HeightField for $ptr {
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
            fn segment_mean(
                &self,
                x: f64,
                y: f64,
                d: (f64, f64),
                half_length: f64,
            ) -> (f64, (f64, f64)) {
                (**self).segment_mean(x, y, d, half_length)
            }
        }
    )*};
}

forward_height_field!(Box<T>, Arc<T>, &T);
