//! Test problems shared by the integration tests.
#![allow(dead_code)]

use appell::integrate::OdeSystem;
use std::convert::Infallible;

/// $y' = -y \cos t$, $y(0) = 1$: $y = e^{-\sin t}$.
pub struct CosDecay;
impl OdeSystem for CosDecay {
    type Error = Infallible;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        d[0] = -y[0] * t.cos();
        Ok(())
    }
}

/// Harmonic oscillator $x'' = -\omega^2 x$ with $x(0) = 0$, $x'(0) = \omega$: $x = \sin \omega t$.
pub struct Oscillator(pub f64);
impl OdeSystem for Oscillator {
    type Error = Infallible;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        d[0] = y[1];
        d[1] = -self.0 * self.0 * y[0];
        Ok(())
    }
}

/// Chain of `m` unit masses and springs (fixed ends), dimension 2m.
pub struct Chain(pub usize);
impl OdeSystem for Chain {
    type Error = Infallible;
    fn dim(&self) -> usize {
        2 * self.0
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        let m = self.0;
        for i in 0..m {
            let left = if i == 0 { 0.0 } else { y[i - 1] };
            let right = if i + 1 == m { 0.0 } else { y[i + 1] };
            d[i] = y[m + i];
            d[m + i] = left - 2.0 * y[i] + right;
        }
        Ok(())
    }
}

/// Restricted three-body problem (Arenstorf orbit), HNW I, II.0.
pub struct Arenstorf;
pub const AREN_MU: f64 = 0.012277471;
pub const AREN_T: f64 = 17.065216560157964;
pub const AREN_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.0015851063790824];
impl OdeSystem for Arenstorf {
    type Error = Infallible;
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        let mu = AREN_MU;
        let mup = 1.0 - mu;
        let r1 = ((y[0] + mu).powi(2) + y[1] * y[1]).powf(1.5);
        let r2 = ((y[0] - mup).powi(2) + y[1] * y[1]).powf(1.5);
        d[0] = y[2];
        d[1] = y[3];
        d[2] = y[0] + 2.0 * y[3] - mup * (y[0] + mu) / r1 - mu * (y[0] - mup) / r2;
        d[3] = y[1] - 2.0 * y[2] - mup * y[1] / r1 - mu * y[1] / r2;
        Ok(())
    }
}

/// Van der Pol oscillator $x'' = \mu (1 - x^2) x' - x$ in first-order form.
pub struct VanDerPol(pub f64);
impl OdeSystem for VanDerPol {
    type Error = Infallible;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        d[0] = y[1];
        d[1] = self.0 * (1.0 - y[0] * y[0]) * y[1] - y[0];
        Ok(())
    }
}

/// Robertson's chemical kinetics (stiff).
pub struct Robertson;
impl OdeSystem for Robertson {
    type Error = Infallible;
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        d[2] = 3e7 * y[1] * y[1];
        d[1] = -d[0] - d[2];
        Ok(())
    }
}

/// Falling body $h'' = -g$.
pub struct Ball;
impl OdeSystem for Ball {
    type Error = Infallible;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        d[0] = y[1];
        d[1] = -9.81;
        Ok(())
    }
}

/// Least-squares slope of `ys` against `xs`.
pub fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let mut sxy = 0.0;
    let mut sxx = 0.0;
    for (x, y) in xs.iter().zip(ys) {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx) * (x - mx);
    }
    sxy / sxx
}
