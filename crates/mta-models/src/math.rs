//! Small numerical kernels shared by the force elements.

/// $\tanh x$ as [`f64::tanh`] to within an ulp or two, cheaper where the force elements take
/// it: for $|x| \ge 1$ as $1 - 2/(e^{2|x|} + 1)$ (glibc's formula, with one `exp` instead of
/// `expm1`), and exactly $\pm 1$ beyond 19.1, where $2/(e^{2|x|} + 1)$ is below half an ulp
/// of 1, without a call (at 2.8 m/s the soil's draft takes it at 14, the tyres' rolling
/// resistance at 28).
#[inline]
pub(crate) fn tanh(x: f64) -> f64 {
    let a = x.abs();
    if a > 19.1 {
        1f64.copysign(x)
    } else if a >= 1.0 {
        (1.0 - 2.0 / ((2.0 * a).exp() + 1.0)).copysign(x)
    } else {
        x.tanh()
    }
}

#[cfg(test)]
mod tests {
    use super::tanh;

    #[test]
    fn tanh_matches_the_library_to_rounding() {
        let mut worst = 0.0f64;
        for j in -30_000..=30_000 {
            let x = j as f64 * 1e-3 + 1.234e-5;
            let (mine, std) = (tanh(x), x.tanh());
            if x.abs() > 19.1 {
                assert_eq!(mine, std, "{x}");
            }
            worst = worst.max(((mine - std) / std).abs());
        }
        assert!(worst <= 4.0 * f64::EPSILON, "{worst:e}");
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
    }
}
