//! Removal of a trend from a segment before windowing.
//!
//! Matches `scipy.signal.detrend`: `Constant` subtracts the mean and `Linear`
//! subtracts the least-squares straight line $\hat x_n = \alpha + \beta n$.

/// Trend removed from every Welch segment before the window is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Detrend {
    /// Leave the segment as it is.
    None,
    /// Subtract the segment mean (the `scipy.signal.welch` default).
    #[default]
    Constant,
    /// Subtract the least-squares line through the segment.
    Linear,
}

impl Detrend {
    /// Removes the trend from `x` in place.
    pub fn apply(self, x: &mut [f64]) {
        let n = x.len();
        if n == 0 {
            return;
        }
        match self {
            Detrend::None => {}
            Detrend::Constant => {
                let m = x.iter().sum::<f64>() / n as f64;
                x.iter_mut().for_each(|v| *v -= m);
            }
            Detrend::Linear => {
                // Centred abscissa makes the normal equations diagonal.
                let c = (n as f64 - 1.0) / 2.0;
                let m = x.iter().sum::<f64>() / n as f64;
                let (mut sxy, mut sxx) = (0.0, 0.0);
                for (i, v) in x.iter().enumerate() {
                    let t = i as f64 - c;
                    sxy += t * (v - m);
                    sxx += t * t;
                }
                let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
                for (i, v) in x.iter_mut().enumerate() {
                    *v -= m + slope * (i as f64 - c);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_removes_a_line() {
        let mut x: Vec<f64> = (0..10).map(|i| 3.0 - 0.5 * i as f64).collect();
        Detrend::Linear.apply(&mut x);
        assert!(x.iter().all(|v| v.abs() < 1e-14));
        let mut y = vec![2.0, 4.0];
        Detrend::Constant.apply(&mut y);
        assert_eq!(y, vec![-1.0, 1.0]);
        let mut z = vec![5.0];
        Detrend::Linear.apply(&mut z);
        assert_eq!(z, vec![0.0]);
    }
}
