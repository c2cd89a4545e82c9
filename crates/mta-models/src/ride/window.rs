//! Data windows (tapers) for spectral estimation.
//!
//! The windows are the *periodic* ("DFT-even") forms used for spectral
//! analysis, identical to `scipy.signal.get_window(name, n)` with its default
//! `fftbins=True`: for a length $N$ and $n = 0,\dots,N-1$,
//!
//! $$ w_n = \sum_k (-1)^k a_k \cos\frac{2\pi k n}{N}, $$
//!
//! with $(a_0, a_1, a_2) = (0.5, 0.5, 0)$ for Hann, $(0.54, 0.46, 0)$ for
//! Hamming and $(0.42, 0.5, 0.08)$ for the (exact-coefficient, not "exact
//! Blackman") Blackman window; the rectangular window is $w_n = 1$.

use std::f64::consts::PI;

/// A data window applied to every Welch segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Window {
    /// Hann (raised cosine), $a = (0.5, 0.5)$. The default, as in `scipy.signal.welch`.
    #[default]
    Hann,
    /// Hamming, $a = (0.54, 0.46)$.
    Hamming,
    /// Blackman, $a = (0.42, 0.5, 0.08)$.
    Blackman,
    /// Rectangular (no taper), $w_n = 1$.
    Rectangular,
}

impl Window {
    /// Cosine-series coefficients $(a_0, a_1, a_2)$ of the window.
    pub fn cosine_coefficients(self) -> [f64; 3] {
        match self {
            Window::Hann => [0.5, 0.5, 0.0],
            Window::Hamming => [0.54, 0.46, 0.0],
            Window::Blackman => [0.42, 0.5, 0.08],
            Window::Rectangular => [1.0, 0.0, 0.0],
        }
    }

    /// Fills `out` with the periodic window of length `out.len()`.
    pub fn fill(self, out: &mut [f64]) {
        let n = out.len();
        let [a0, a1, a2] = self.cosine_coefficients();
        for (i, w) in out.iter_mut().enumerate() {
            let phi = 2.0 * PI * i as f64 / n as f64;
            *w = a0 - a1 * phi.cos() + a2 * (2.0 * phi).cos();
        }
    }

    /// The periodic window of length `n` as a new vector.
    ///
    /// ```
    /// use mta_models::ride::Window;
    /// let w = Window::Hann.coefficients(4);
    /// assert!((w[0] - 0.0).abs() < 1e-15 && (w[2] - 1.0).abs() < 1e-15);
    /// ```
    pub fn coefficients(self, n: usize) -> Vec<f64> {
        let mut w = vec![0.0; n];
        self.fill(&mut w);
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hann_periodic_is_symmetric_about_half() {
        let w = Window::Hann.coefficients(8);
        for i in 1..8 {
            assert!((w[i] - w[8 - i]).abs() < 1e-15);
        }
        assert!((w[4] - 1.0).abs() < 1e-15);
        let b = Window::Blackman.coefficients(16);
        assert!(b[0].abs() < 1e-15 && (b[8] - 1.0).abs() < 1e-15);
        assert!(
            Window::Rectangular
                .coefficients(3)
                .iter()
                .all(|&v| v == 1.0)
        );
        assert!((Window::Hamming.coefficients(10)[0] - 0.08).abs() < 1e-15);
    }
}
