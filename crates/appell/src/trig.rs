//! Sines and cosines of many angles at once: the joint angles of a positions pass.
//!
//! [`sin_cos`] evaluates lanes of four in plain arrays, with no branch inside a lane, so that
//! LLVM vectorises it for whatever target it compiles to (SSE2, AVX2, AVX-512); no
//! `mul_add`, which the baseline x86-64 target turns into a library call. Per lane:
//!
//! 1. Reduction by $\pi/2$: $k = \mathrm{round}(x\\,\tfrac{2}{\pi})$ (the $1.5 \cdot 2^{52}$
//!    trick, whose low bits are also $k \bmod 4$), then $r = x - k P_1 - k P_2 - k P_3 - k P_4$
//!    with the Cody–Waite split $\pi/2 = P_1 + P_2 + P_3 + P_4 + \delta$: $P_1$, $P_2$, $P_3$
//!    are consecutive 33-bit slices of $\pi/2$ (trailing zero bits, so that $k P_j$ is exact
//!    for $|k| < 2^{20}$), $P_4$ the rest rounded to a double, $|\delta| < 2^{-159}$. The
//!    differences are formed exactly (two-sum), and $r$ comes out as an unevaluated sum
//!    $r + y$ with a relative error below $2^{-75}$ for every double of the fast range (none
//!    is closer than $2^{-60.5}$ to a non-zero multiple of $\pi/2$;
//!    `tests/data/trig_reference.py` searches all $k$). Three parts with a rounded $P_3$,
//!    the usual medium-range split, leave an absolute error near $2^{-103}$: 1.06 ulp at
//!    $x = 826882.894\ldots$, where $|r| \approx 2^{-51}$.
//! 2. Minimax polynomials on $[-\pi/4, \pi/4]$ (the coefficients of fdlibm's `__kernel_sin`
//!    and `__kernel_cos`, Sun Microsystems 1993, as in FreeBSD's `msun/src/k_sin.c`,
//!    `k_cos.c`: $|\sin r / r - s(r)| < 2^{-58}$, $|\cos r - c(r)| < 2^{-58}$), with the
//!    tail $y$ entering to first order and $1 - r^2/2$ formed with its rounding error.
//! 3. The quadrant $k \bmod 4$ picks $\pm\sin r$, $\pm\cos r$ by bit masks.
//!
//! Accuracy: within 1 ulp of the correctly rounded values on the fast range
//! $|x| \le 2^{20}$ (tested against 256-bit references; the largest error found, with mpmath
//! over those points and 30,000 random ones, is 0.75 ulp, near $|r| = \pi/4$). Outside it, and for infinities and
//! NaN, the lane falls back to [`f64::sin_cos`] (NaN for both).
//!
//! Why not [`f64::sin_cos`] (measured on the tractor + sower assembly's right-hand side, whose
//! positions pass needs 14 sines and cosines: 8 revolute angles, the Cardan angles of the
//! free joint and of a spherical joint; baseline x86-64 target, so SSE2, two lanes a vector):
//! glibc's `sincos` took 6 % of the right-hand side's time (perf) and 68.6 instructions a
//! call; a block of four lanes here takes 146 (callgrind), and 14 angles back to back take
//! 131 ns instead of 247 ns. Per right-hand side: 54,734 → 54,316 instructions; the time
//! share of the positions pass with its sines and cosines 10.9 % → 10.2 % (perf, 4 × 200,000
//! right-hand sides each), 8.8 % once the stall that the libm calls had hidden was removed
//! (`kinematics::turn_columns`).

/// End of the fast range: $|k| \le 2^{20} \cdot 2/\pi < 2^{20}$ keeps $k P_1$, $k P_2$, $k P_3$
/// exact.
const FAST_MAX: f64 = 1_048_576.0;
/// $2/\pi$ rounded to a double.
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// $1.5 \cdot 2^{52}$: adding it rounds a value of magnitude below $2^{51}$ to an integer
/// (to nearest, ties to even), which then sits in the low mantissa bits.
const ROUND: f64 = 6_755_399_441_055_744.0;
// pi/2 = P1 + P2 + P3 + P4 + O(2^-159); P1, P2, P3 are successive 33-bit truncations, P4 the
// rest rounded (computed with mpmath; the same values as fdlibm's pio2_1, pio2_2, pio2_3,
// pio2_3t).
const P1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000);
const P2: f64 = f64::from_bits(0x3dd0_b461_1a60_0000);
const P3: f64 = f64::from_bits(0x3ba3_198a_2e00_0000);
const P4: f64 = f64::from_bits(0x397b_839a_2520_49c1);
// sin r = r + r^3 (S1 + S2 r^2 + ... + S6 r^10) on [-pi/4, pi/4]: fdlibm k_sin.c, S1..S6.
// (The digits as published, so that the source can be checked; they round to the same
// doubles as fdlibm's.)
#[allow(clippy::excessive_precision)]
const S: [f64; 6] = [
    -1.666_666_666_666_663_243_48e-1,
    8.333_333_333_322_489_461_24e-3,
    -1.984_126_982_985_794_931_34e-4,
    2.755_731_370_707_006_767_89e-6,
    -2.505_076_025_340_686_341_95e-8,
    1.589_690_995_211_550_102_21e-10,
];
// cos r = 1 - r^2/2 + r^4 (C1 + C2 r^2 + ... + C6 r^10) on [-pi/4, pi/4]: fdlibm k_cos.c.
#[allow(clippy::excessive_precision)]
const C: [f64; 6] = [
    4.166_666_666_666_660_190_37e-2,
    -1.388_888_888_887_410_957_49e-3,
    2.480_158_728_947_672_941_78e-5,
    -2.755_731_435_139_066_330_35e-7,
    2.087_572_321_298_174_827_90e-9,
    -1.135_964_755_778_819_482_65e-11,
];

/// Lanes per block.
const LANES: usize = 4;

/// `sin[i], cos[i] = x[i].sin_cos()` for every `i`, to within 1 ulp of the correctly
/// rounded values (see the module documentation). The three slices have one length.
pub(crate) fn sin_cos(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    assert!(x.len() == sin.len() && x.len() == cos.len());
    let mut xs = x.chunks_exact(LANES);
    let mut ss = sin.chunks_exact_mut(LANES);
    let mut cs = cos.chunks_exact_mut(LANES);
    for ((x, s), c) in (&mut xs).zip(&mut ss).zip(&mut cs) {
        let (bs, bc) = block(x.try_into().expect("a block"));
        s.copy_from_slice(&bs);
        c.copy_from_slice(&bc);
    }
    let rest = xs.remainder();
    if !rest.is_empty() {
        let mut lanes = [0.0; LANES];
        lanes[..rest.len()].copy_from_slice(rest);
        let (bs, bc) = block(&lanes);
        ss.into_remainder().copy_from_slice(&bs[..rest.len()]);
        cs.into_remainder().copy_from_slice(&bc[..rest.len()]);
    }
}

/// One block of lanes: the fast path for all, then [`f64::sin_cos`] for the lanes outside
/// the fast range (rare: one predictable branch per block).
#[inline]
fn block(x: &[f64; LANES]) -> ([f64; LANES], [f64; LANES]) {
    let (mut s, mut c) = ([0.0; LANES], [0.0; LANES]);
    for i in 0..LANES {
        (s[i], c[i]) = lane(x[i]);
    }
    // `|` rather than `any`, which would branch per lane.
    if x.iter().fold(false, |slow, &v| slow | !in_fast_range(v)) {
        for i in 0..LANES {
            if !in_fast_range(x[i]) {
                (s[i], c[i]) = x[i].sin_cos();
            }
        }
    }
    (s, c)
}

/// $|x| \le 2^{20}$ (false for NaN).
#[inline(always)]
fn in_fast_range(x: f64) -> bool {
    x.abs() <= FAST_MAX
}

/// $a + b$ as the rounded sum and its exact error (Knuth's two-sum; no ordering needed).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// [`two_sum`] for $|a| \ge |b|$ (Dekker's fast two-sum).
#[inline(always)]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// The fast path for one lane (meaningless outside the fast range, but free of traps).
#[inline(always)]
fn lane(x: f64) -> (f64, f64) {
    let t = x * TWO_OVER_PI + ROUND;
    let quadrant = t.to_bits() & 3;
    let k = t - ROUND;
    // x - k P1 is exact (k P1 is, and the difference needs no more bits than x); the
    // exact k P2 and k P3 are subtracted with their rounding errors kept, which with k P4
    // form the tail, far below |mid| (at most ulp(mid) + 2^-83, and |mid| > 2^-61; zero
    // for k = 0).
    let (hi, lo) = two_sum(x - k * P1, -(k * P2));
    let (mid, lo2) = two_sum(hi, -(k * P3));
    // (Written as a negation so that x = -0 keeps its sign through the sum: -0 + -0.)
    let (r, y) = fast_two_sum(mid, -(k * P4 - (lo2 + lo)));

    let z = r * r;
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let v = z * r;
    let ps = S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])));
    // sin(r + y) = sin r + y cos r + O(y^2), with cos r = w to the precision y needs.
    // The sign is r's (sin is odd and increasing here); the copy only turns sin(-0) into -0.
    let sr = (r + (v * (S[0] + z * ps) + y * w)).copysign(r);
    let pc = C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5]))));
    // (1 - w) - hz is the rounding error of w (1 - w is exact); -r y is the tail's term.
    let cr = w + (((1.0 - w) - hz) + (z * z * pc - r * y));

    // Quadrant q: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s).
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (sr.to_bits(), cr.to_bits());
    let first = (sb & !swap) | (cb & swap);
    let second = (cb & !swap) | (sb & swap);
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = ((quadrant + 1) & 2) << 62;
    (
        f64::from_bits(first ^ sin_sign),
        f64::from_bits(second ^ cos_sign),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Distance in ulps: the number of doubles from `a` to `b` (the two zeros count as one).
    fn ulps(a: f64, b: f64) -> u64 {
        let key = |v: f64| {
            let b = v.to_bits() as i64;
            if b < 0 { i64::MIN - b } else { b }
        };
        key(a).abs_diff(key(b))
    }

    fn one(x: f64) -> (f64, f64) {
        let (mut s, mut c) = ([0.0], [0.0]);
        sin_cos(&[x], &mut s, &mut c);
        (s[0], c[0])
    }

    /// Against correctly rounded references (mpmath, `tests/data/trig_reference.py`) at the
    /// points where a reduction goes wrong first: zeros, subnormals, tiny arguments, the
    /// boundaries n pi/4, the doubles closest to k pi/2 up to 2^20, and around 1e5.
    #[test]
    fn within_one_ulp_of_correctly_rounded() {
        let data = include_str!("../tests/data/trig_reference.txt");
        let rows: Vec<[f64; 3]> = data
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| {
                let mut f = l
                    .split_whitespace()
                    .map(|h| f64::from_bits(u64::from_str_radix(h, 16).expect("hex")));
                [(); 3].map(|_| f.next().expect("three columns"))
            })
            .collect();
        assert!(rows.len() > 500);
        // Through the batch, in blocks and a remainder, as the positions pass calls it.
        let x: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let (mut s, mut c) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        sin_cos(&x, &mut s, &mut c);
        let mut exact = 0;
        for (i, r) in rows.iter().enumerate() {
            let (ds, dc) = (ulps(s[i], r[1]), ulps(c[i], r[2]));
            assert!(
                ds <= 1 && dc <= 1,
                "x = {:e} ({:#x}): sin {:e} vs {:e} ({ds} ulp), cos {:e} vs {:e} ({dc} ulp)",
                r[0],
                r[0].to_bits(),
                s[i],
                r[1],
                c[i],
                r[2]
            );
            // Signs of zero count: sin(-0) = -0.
            if r[1] == 0.0 {
                assert_eq!(s[i].to_bits(), r[1].to_bits());
            }
            exact += usize::from(ds == 0) + usize::from(dc == 0);
        }
        // Mostly correctly rounded (96 % measured; the worst error, found with mpmath, is
        // 0.75 ulp near |r| = pi/4): a kernel off by one ulp everywhere would pass above.
        assert!(
            exact * 10 > 9 * 2 * rows.len(),
            "{exact} of {}",
            2 * rows.len()
        );
    }

    #[test]
    fn non_finite_and_large_fall_back_to_std() {
        let x = [
            f64::NAN,
            f64::INFINITY,
            0.5,
            f64::NEG_INFINITY,
            1e22,
            -3.0e6,
            2.0,
            1e300,
        ];
        let (mut s, mut c) = ([0.0; 8], [0.0; 8]);
        sin_cos(&x, &mut s, &mut c);
        for i in [0, 1, 3] {
            assert!(s[i].is_nan() && c[i].is_nan());
        }
        for i in [4, 5, 7] {
            assert_eq!((s[i], c[i]), x[i].sin_cos());
        }
        // The fast lanes of a block with fallbacks are the fast path's.
        assert_eq!((s[2], c[2]), one(0.5));
        assert_eq!((s[6], c[6]), one(2.0));
    }

    proptest! {
        /// Against std on the fast range, lengths 0..=11 (blocks and remainders). Both are
        /// faithful (error below 1 ulp of the true value: glibc's libm documents it for sin
        /// and cos, and the error budget of this module stays well below it), so each is
        /// one of the two doubles around the true value: they may differ by 1 ulp, no more.
        #[test]
        fn agrees_with_std(x in prop::collection::vec(
            prop_oneof![-10.0..10.0f64, -FAST_MAX..=FAST_MAX, -1e-3..1e-3f64], 0..12)
        ) {
            let (mut s, mut c) = (vec![0.0; x.len()], vec![0.0; x.len()]);
            sin_cos(&x, &mut s, &mut c);
            for (i, &x) in x.iter().enumerate() {
                let (ws, wc) = x.sin_cos();
                prop_assert!(ulps(s[i], ws) <= 1 && ulps(c[i], wc) <= 1, "x = {x:e}");
            }
        }
    }
}
