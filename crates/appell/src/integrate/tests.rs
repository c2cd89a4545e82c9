//! Unit tests of the integration layer (see also `crates/appell/tests/integrate_*.rs`):
//! stiffness detection of the explicit methods and the [`Fallback`] stepper.

use super::common::Tols;
use super::stiffness::{Detector, TEST_EVERY};
use super::*;
use std::convert::Infallible;

/// Prothero–Robinson type problem $y^\prime = -\lambda (y - \cos t)$ (HW II, IV.15). Exact
/// solution (variation of constants): $y = p(t) + (y_0 - p(0)) e^{-\lambda t}$ with
/// $p(t) = \lambda(\lambda \cos t + \sin t) / (\lambda^2 + 1)$.
struct Relax(f64);

impl Relax {
    fn exact(&self, y0: f64, t: f64) -> f64 {
        let l = self.0;
        let p = |t: f64| l * (l * t.cos() + t.sin()) / (l * l + 1.0);
        p(t) + (y0 - p(0.0)) * (-l * t).exp()
    }
}

impl OdeSystem for Relax {
    type Error = Infallible;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        d[0] = -self.0 * (y[0] - t.cos());
        Ok(())
    }
}

/// Restricted three-body problem, Arenstorf orbit (HNW I, II.0): periodic with period
/// `ARENSTORF_T`.
struct Arenstorf;
const MU: f64 = 0.012277471;
const ARENSTORF_T: f64 = 17.065_216_560_157_964;
const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.001_585_106_379_082_5];

impl OdeSystem for Arenstorf {
    type Error = Infallible;
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
        let mup = 1.0 - MU;
        let r1 = ((y[0] + MU).powi(2) + y[1] * y[1]).powf(1.5);
        let r2 = ((y[0] - mup).powi(2) + y[1] * y[1]).powf(1.5);
        d[0] = y[2];
        d[1] = y[3];
        d[2] = y[0] + 2.0 * y[3] - mup * (y[0] + MU) / r1 - MU * (y[0] - mup) / r2;
        d[3] = y[1] - 2.0 * y[2] - mup * y[1] / r1 - MU * y[1] / r2;
        Ok(())
    }
}

/// $\ddot x = -\omega^2 x$: purely imaginary eigenvalues $\pm i\omega$.
struct Oscillator(f64);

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

/// Steps `st` from `(t0, y0)` to `t_end`; the error, if any, and the accepted steps.
fn solve<St: Stepper, S: OdeSystem>(
    st: &mut St,
    sys: &mut S,
    y0: &[f64],
    t_end: f64,
) -> Result<usize, IntegrateError<S::Error>> {
    st.init(sys, 0.0, y0)?;
    while st.t() != t_end {
        st.step(sys, t_end)?;
    }
    Ok(st.stats().accepted)
}

/// Feeds the detector steps with a chosen $h\lambda$ (a 1-D "problem" with
/// $\\|f_1 - \hat f\\| / \\|y_1 - \hat y\\| = h\lambda / h$).
fn feed(d: &mut Detector, h_lambda: f64) -> bool {
    let tols = Tols::new(&Settings::default().rtol(0.0).atol(1.0), 1).unwrap();
    d.accepted(1.0, &tols, &[0.0], &[1.0], &[h_lambda], &[0.0], &[0.0])
        .is_some()
}

#[test]
fn detector_counts_as_hnw() {
    let mut d = Detector::new(Some(15), 3.25);
    // Untested steps: only every TEST_EVERY-th one is looked at while nothing is counted.
    assert!((1..TEST_EVERY).all(|_| !feed(&mut d, 1e6)));
    // 14 stiff steps (the first at the tested step), 5 non-stiff (not enough to clear),
    // 1 stiff: the 15th stiff step fires.
    assert!((0..14).all(|_| !feed(&mut d, 3.3)));
    assert!((0..5).all(|_| !feed(&mut d, 1.0)));
    assert!(feed(&mut d, 3.3));
    // 14 stiff and 6 non-stiff clear the count: 15 more stiff steps are needed, counted
    // from the next tested step (the 2 TEST_EVERY-th).
    d.clear();
    assert!((1..TEST_EVERY).all(|_| !feed(&mut d, 3.0)));
    assert!((0..14).all(|_| !feed(&mut d, 4.0)));
    assert!((0..6).all(|_| !feed(&mut d, 3.25)));
    assert!((0..14).all(|_| !feed(&mut d, 4.0)));
    assert!(feed(&mut d, 4.0));
    d.clear();
    assert!((1..2 * TEST_EVERY).all(|_| !feed(&mut d, 3.0)));
    assert!((0..14).all(|_| !feed(&mut d, 4.0)));
    assert!(feed(&mut d, 4.0));
    // Off: never fires.
    let mut off = Detector::new(None, 3.25);
    assert!((0..100).all(|_| !feed(&mut off, 1e6)));
}

/// Checks the stiff error of `method` on $\lambda = 10^5$: fired early (the solution is
/// smooth after the initial layer of width $10^{-5}$, so every step is stability
/// limited), at $h\lambda$ beyond the boundary, with the exact solution as last state.
fn assert_detects_stiff<St: Stepper>(mut st: St, boundary: f64) {
    let mut sys = Relax(1e5);
    let err = solve(&mut st, &mut sys, &[0.0], 10.0).expect_err("stiff");
    let msg = err.to_string();
    println!("{msg}; {:?}", st.stats());
    match &err {
        IntegrateError::Stiff {
            method,
            t,
            h,
            h_lambda,
            boundary: b,
            steps,
            y,
        } => {
            assert_eq!(*method, st.name());
            assert_eq!(*b, boundary);
            assert_eq!(*steps, 15);
            assert!(
                *h_lambda > boundary && *h_lambda < 3.0 * boundary,
                "{h_lambda}"
            );
            // h·λ is the step times the one eigenvalue −1e5.
            assert!(
                (h * 1e5 - h_lambda).abs() < 1e-6 * h_lambda,
                "{h} {h_lambda}"
            );
            assert!(*t > 0.0 && *t < 0.1, "{t}");
            assert_eq!(*t, st.t(), "the stiff step is not taken");
            assert!((y[0] - sys.exact(0.0, *t)).abs() < 1e-5, "{y:?}");
        }
        other => panic!("expected Stiff, got {other:?}"),
    }
    // Bounded work: the transient (~20 steps) and the 15 counted ones, with some slack
    // for rejections at the stability limit.
    assert!(st.stats().accepted < 100, "{:?}", st.stats());
    assert!(!msg.contains('\n') && msg.contains("stiff") && msg.contains("radau5"));
    assert!(msg.contains(st.name()) && msg.contains("t = "), "{msg}");
}

#[test]
fn dopri5_detects_a_stiff_problem() {
    assert_detects_stiff(Dopri5::new(1, Settings::default()).unwrap(), 3.25);
}

#[test]
fn dop853_detects_a_stiff_problem() {
    assert_detects_stiff(Dop853::new(1, Settings::default()).unwrap(), 6.1);
}

#[test]
fn detection_off_keeps_grinding() {
    // Without the test DOPRI5 crawls at h ≈ 3.3e-5 until its step budget is spent.
    let s = Settings::default().stiff_detection(None).max_steps(2_000);
    let mut st = Dopri5::new(1, s).unwrap();
    match solve(&mut st, &mut Relax(1e5), &[0.0], 10.0) {
        Err(IntegrateError::TooManySteps { t, .. }) => assert!(t < 0.1, "{t}"),
        other => panic!("expected TooManySteps, got {other:?}"),
    }
    let zero = Dopri5::new(1, Settings::default().stiff_detection(Some(0)));
    assert!(matches!(
        zero,
        Err(IntegrateError::InvalidSetting {
            name: "stiff_detection",
            ..
        })
    ));
}

/// No false positives: the Arenstorf orbit (at a tight and a loose tolerance, where the
/// step is limited by accuracy), a long run of the harmonic oscillator (eigenvalues on
/// the imaginary axis) and the moderately stiff $\lambda = 10$ decay.
#[test]
fn no_stiffness_on_non_stiff_problems() {
    for tol in [1e-10, 1e-6, 1e-3] {
        let s = Settings::default().rtol(tol).atol(tol);
        let n5 = solve(
            &mut Dopri5::new(4, s.clone()).unwrap(),
            &mut Arenstorf,
            &ARENSTORF_Y0,
            ARENSTORF_T,
        )
        .expect("dopri5 Arenstorf");
        let n8 = solve(
            &mut Dop853::new(4, s.clone()).unwrap(),
            &mut Arenstorf,
            &ARENSTORF_Y0,
            ARENSTORF_T,
        )
        .expect("dop853 Arenstorf");
        println!("Arenstorf tol {tol:e}: dopri5 {n5} steps, dop853 {n8}");
        for w in [1.0, 50.0] {
            let t_end = 200.0 * std::f64::consts::TAU / w;
            solve(
                &mut Dopri5::new(2, s.clone()).unwrap(),
                &mut Oscillator(w),
                &[1.0, 0.0],
                t_end,
            )
            .expect("dopri5 oscillator");
            solve(
                &mut Dop853::new(2, s.clone()).unwrap(),
                &mut Oscillator(w),
                &[1.0, 0.0],
                t_end,
            )
            .expect("dop853 oscillator");
        }
        solve(
            &mut Dopri5::new(1, s.clone()).unwrap(),
            &mut Relax(10.0),
            &[0.0],
            10.0,
        )
        .expect("dopri5 lambda = 10");
        solve(
            &mut Dop853::new(1, s).unwrap(),
            &mut Relax(10.0),
            &[0.0],
            10.0,
        )
        .expect("dop853 lambda = 10");
    }
}

/// Samples of a driver run with the default DOPRI5 → RADAU5 fallback.
fn auto_run<S: OdeSystem>(
    sys: &mut S,
    y0: &[f64],
    t_end: f64,
    s: &Settings,
) -> (MemoryRecorder, RunSummary)
where
    S::Error: std::fmt::Debug,
{
    let n = y0.len();
    let mut st = Fallback::new(
        Dopri5::new(n, s.clone()).unwrap(),
        Radau5::new(n, s.clone()).unwrap(),
    )
    .unwrap();
    let mut rec = MemoryRecorder::new(n);
    let sum = Simulation::new()
        .sample_rate(100.0)
        .run(&mut st, sys, 0.0, y0, t_end, &mut rec)
        .unwrap();
    (rec, sum)
}

/// On the stiff problem the fallback switches once, early, and its samples lie on the
/// grid $k/100$ without gaps or repeats; they agree with the exact solution, and with
/// RADAU5 alone, to the tolerance. (The largest step is bounded as in the assembly's runs:
/// the collocation dense output of RADAU5 is of order 3 only, and at its own step of 0.26
/// it would be off by 2.5e-5 between the step points, which are accurate to 2e-9.)
#[test]
fn fallback_switches_on_a_stiff_problem() {
    let s = Settings::default().rtol(1e-8).atol(1e-10).max_step(0.01);
    let mut sys = Relax(1e5);
    let (rec, sum) = auto_run(&mut sys, &[0.0], 2.0, &s);
    let sw = sum.switch.expect("a switch");
    println!("{sw}; {:?}", sum.stats);
    assert_eq!((sw.from, sw.to), ("DOPRI5", "RADAU5"));
    assert!(sw.t > 0.0 && sw.t < 0.1, "{sw:?}");
    assert!(
        sw.to_string().starts_with("stiff at t = ")
            && sw.to_string().ends_with("switched from dopri5 to radau5")
    );
    assert_eq!(rec.len(), 201);
    for (k, &t) in rec.times().iter().enumerate() {
        assert_eq!(t, k as f64 / 100.0, "sample {k}");
    }
    let mut radau = Radau5::new(1, s.clone()).unwrap();
    let mut alone = MemoryRecorder::new(1);
    Simulation::new()
        .sample_rate(100.0)
        .run(&mut radau, &mut sys, 0.0, &[0.0], 2.0, &mut alone)
        .unwrap();
    assert_eq!(alone.times(), rec.times());
    for k in 0..rec.len() {
        let (t, y) = rec.sample(k);
        let exact = sys.exact(0.0, t);
        assert!((y[0] - exact).abs() < 1e-6, "t = {t}: {} vs {exact}", y[0]);
        assert!((y[0] - alone.sample(k).1[0]).abs() < 1e-6, "t = {t}");
    }
    // Far less work than DOPRI5 would need (2 / 3.3e-5 = 6e4 steps).
    assert!(sum.stats.accepted < 1_000, "{:?}", sum.stats);
    assert!(sum.stats.jacobians > 0);
}

/// On a non-stiff problem the fallback is DOPRI5, bit for bit.
#[test]
fn fallback_is_dopri5_when_not_stiff() {
    let s = Settings::default().rtol(1e-9).atol(1e-9);
    let (rec, sum) = auto_run(&mut Arenstorf, &ARENSTORF_Y0, ARENSTORF_T, &s);
    assert_eq!(sum.switch, None);
    let mut d5 = Dopri5::new(4, s).unwrap();
    let mut alone = MemoryRecorder::new(4);
    let sum5 = Simulation::new()
        .sample_rate(100.0)
        .run(
            &mut d5,
            &mut Arenstorf,
            0.0,
            &ARENSTORF_Y0,
            ARENSTORF_T,
            &mut alone,
        )
        .unwrap();
    assert_eq!(rec, alone);
    assert_eq!(sum, sum5);
}

#[test]
fn fallback_rejects_mismatched_dimensions() {
    let s = Settings::default();
    let r = Fallback::new(
        Dopri5::new(2, s.clone()).unwrap(),
        Radau5::new(3, s).unwrap(),
    );
    assert!(matches!(
        r,
        Err(IntegrateError::DimensionMismatch {
            expected: 2,
            found: 3,
            ..
        })
    ));
}
