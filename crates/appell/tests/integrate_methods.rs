//! Accuracy, order and robustness of the integrators.

#[path = "integrate_common.rs"]
mod integrate_common;

use appell::integrate::{
    Dop853, Dopri5, IntegrateError, MIN_RTOL, NonFiniteKind, OdeSystem, Radau5, Rk4, Settings,
    Stepper,
};
use integrate_common::*;
use std::convert::Infallible;

/// Integrates to `t_end` step by step, returning the final state.
fn solve<St: Stepper, S: OdeSystem>(st: &mut St, sys: &mut S, y0: &[f64], t_end: f64) -> Vec<f64>
where
    S::Error: std::fmt::Debug,
{
    st.init(sys, 0.0, y0).unwrap();
    while st.t() != t_end {
        st.step(sys, t_end).unwrap();
    }
    st.y().to_vec()
}

/// Settings that make an adaptive explicit method run with the fixed step `h`.
fn fixed(h: f64) -> Settings {
    Settings::default()
        .rtol(0.0)
        .atol(1e10)
        .initial_step(h)
        .max_step(h)
}

fn cos_decay_error<St: Stepper>(st: &mut St) -> f64 {
    let t_end = 5.0;
    let y = solve(st, &mut CosDecay, &[1.0], t_end);
    (y[0] - (-t_end.sin()).exp()).abs()
}

fn fixed_step_order(make: impl Fn(f64) -> Box<dyn FnMut() -> f64>, hs: &[f64]) -> f64 {
    let mut lx = Vec::new();
    let mut ly = Vec::new();
    for &h in hs {
        let e = make(h)();
        lx.push(h.ln());
        ly.push(e.ln());
    }
    slope(&lx, &ly)
}

#[test]
fn rk4_order_is_four() {
    let p = fixed_step_order(
        |h| {
            Box::new(move || {
                let mut st = Rk4::with_step(1, h).unwrap();
                cos_decay_error(&mut st)
            })
        },
        &[0.1, 0.05, 0.025, 0.0125],
    );
    eprintln!("RK4 measured order {p:.3}");
    assert!((p - 4.0).abs() < 0.3, "RK4 order {p}");
}

#[test]
fn dopri5_fixed_step_order_is_five() {
    let p = fixed_step_order(
        |h| {
            Box::new(move || {
                let mut st = Dopri5::new(1, fixed(h)).unwrap();
                cos_decay_error(&mut st)
            })
        },
        &[0.2, 0.1, 0.05, 0.025],
    );
    eprintln!("DOPRI5 measured order {p:.3}");
    assert!((p - 5.0).abs() < 0.3, "DOPRI5 order {p}");
}

#[test]
fn dop853_fixed_step_order_is_eight() {
    // The oscillator over 16 time units: asymptotic already at h = 1, above
    // round-off down to h = 1/4.
    let p = fixed_step_order(
        |h| {
            Box::new(move || {
                let mut st = Dop853::new(2, fixed(h)).unwrap();
                let y = solve(&mut st, &mut Oscillator(1.0), &[0.0, 1.0], 16.0);
                (y[0] - 16f64.sin()).abs()
            })
        },
        &[1.0, 0.5, 0.25],
    );
    eprintln!("DOP853 measured order {p:.3}");
    assert!((p - 8.0).abs() < 0.3, "DOP853 order {p}");
}

/// Error against tolerance for an adaptive method on the oscillator over 10 periods.
fn tolerance_scaling<St: Stepper>(make: impl Fn(f64) -> St, name: &str) -> (f64, f64) {
    let w = 1.0;
    let t_end = 20.0 * std::f64::consts::PI;
    let mut lt = Vec::new();
    let mut le = Vec::new();
    let mut ln = Vec::new();
    let mut worst: f64 = 0.0;
    for &tol in &[1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        let mut st = make(tol);
        let y = solve(&mut st, &mut Oscillator(w), &[0.0, w], t_end);
        let e = (y[0] - (w * t_end).sin())
            .abs()
            .max((y[1] - w * (w * t_end).cos()).abs());
        worst = worst.max(e / tol);
        lt.push(tol.ln());
        le.push(e.ln());
        ln.push((st.stats().accepted as f64).ln());
        eprintln!(
            "{name}: tol {tol:e} err {e:.3e} steps {}",
            st.stats().accepted
        );
    }
    let s_tol = slope(&lt, &le);
    let order = -slope(&ln, &le);
    eprintln!(
        "{name}: d log err / d log tol = {s_tol:.3}, order from steps = {order:.2}, max err/tol = {worst:.1}"
    );
    assert!(worst < 1e3, "{name}: error {worst} x tol");
    assert!(
        s_tol > 0.6 && s_tol < 1.4,
        "{name}: tolerance slope {s_tol}"
    );
    (s_tol, order)
}

#[test]
fn dopri5_meets_rtol_scaling() {
    let (_, p) = tolerance_scaling(
        |tol| Dopri5::new(2, Settings::default().rtol(tol).atol(tol)).unwrap(),
        "DOPRI5",
    );
    assert!((p - 5.0).abs() < 1.0, "order from step counts {p}");
}

#[test]
fn dop853_meets_rtol_scaling() {
    let (_, p) = tolerance_scaling(
        |tol| Dop853::new(2, Settings::default().rtol(tol).atol(tol)).unwrap(),
        "DOP853",
    );
    assert!((p - 8.0).abs() < 1.5, "order from step counts {p}");
}

#[test]
fn radau5_meets_rtol_scaling() {
    let (_, p) = tolerance_scaling(
        |tol| Radau5::new(2, Settings::default().rtol(tol).atol(tol)).unwrap(),
        "RADAU5",
    );
    assert!((p - 5.0).abs() < 1.5, "order from step counts {p}");
}

/// Max error of the dense output at 997 points against the exact oscillator.
fn dense_error<St: Stepper>(st: &mut St) -> f64 {
    let w = 2.0;
    let sys = &mut Oscillator(w);
    let t_end = 10.0;
    st.init(sys, 0.0, &[0.0, w]).unwrap();
    let mut out = [0.0; 2];
    let mut worst: f64 = 0.0;
    let mut k = 1;
    while st.t() != t_end {
        st.step(sys, t_end).unwrap();
        loop {
            let t = k as f64 * t_end / 997.0;
            if t > st.t() {
                break;
            }
            st.dense(t, &mut out);
            worst = worst.max((out[0] - (w * t).sin()).abs());
            k += 1;
        }
    }
    worst
}

#[test]
fn dense_output_between_steps() {
    let tol = 1e-9;
    let s = Settings::default().rtol(tol).atol(tol);
    let e5 = dense_error(&mut Dopri5::new(2, s.clone()).unwrap());
    let e8 = dense_error(&mut Dop853::new(2, s.clone()).unwrap());
    let er = dense_error(&mut Radau5::new(2, s.clone()).unwrap());
    let e4 = dense_error(&mut Rk4::with_step(2, 1e-3).unwrap());
    eprintln!("dense errors: DOPRI5 {e5:.2e} DOP853 {e8:.2e} RADAU5 {er:.2e} RK4 {e4:.2e}");
    assert!(e5 < 1e-6, "DOPRI5 dense {e5}");
    assert!(e8 < 1e-7, "DOP853 dense {e8}");
    assert!(er < 1e-5, "RADAU5 dense {er}");
    assert!(e4 < 1e-9, "RK4 dense {e4}");
    // Without its extra stages DOP853 falls back to Hermite: still continuous, coarser.
    let eh = dense_error(&mut Dop853::new(2, s).unwrap().with_dense_output(false));
    assert!(eh < 1e-2 && eh > e8, "DOP853 Hermite dense {eh}");
}

#[test]
fn arenstorf_orbit_closes_with_dop853() {
    let mut st = Dop853::new(4, Settings::default().rtol(1e-10).atol(1e-10)).unwrap();
    let y = solve(&mut st, &mut Arenstorf, &AREN_Y0, AREN_T);
    let d = y
        .iter()
        .zip(AREN_Y0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!("Arenstorf closing error {d:.3e} with {:?}", st.stats());
    assert!(d < 1e-6, "closing error {d}");
}

#[test]
fn arenstorf_orbit_with_dopri5_and_radau() {
    let mut st = Dopri5::new(4, Settings::default().rtol(1e-10).atol(1e-10)).unwrap();
    let y = solve(&mut st, &mut Arenstorf, &AREN_Y0, AREN_T);
    assert!((y[0] - AREN_Y0[0]).abs() < 1e-5, "DOPRI5 {y:?}");
    let mut st = Radau5::new(4, Settings::default().rtol(1e-10).atol(1e-10)).unwrap();
    let y = solve(&mut st, &mut Arenstorf, &AREN_Y0, AREN_T);
    assert!((y[0] - AREN_Y0[0]).abs() < 1e-4, "RADAU5 {y:?}");
}

#[test]
fn stiff_van_der_pol_radau_vs_dopri5() {
    let mu = 1000.0;
    let t_end = 3000.0;
    let s = Settings::default().rtol(1e-6).atol(1e-6);
    let mut st = Radau5::new(2, s.clone()).unwrap();
    let y = solve(&mut st, &mut VanDerPol(mu), &[2.0, 0.0], t_end);
    let stats = st.stats();
    eprintln!("RADAU5 Van der Pol mu=1000: {stats:?}, y = {y:?}");
    assert!(stats.accepted < 5_000, "{stats:?}");
    // Relaxation oscillation of period ~ (3 - 2 ln 2) mu = 1614: x(3000) ~ -1.5.
    assert!((y[0] + 1.51).abs() < 0.02, "{y:?}");
    // The explicit method cannot do it in 20 times as many steps.
    // (Stiffness detection off: this checks that it cannot, not that it notices.)
    let mut ex = Dopri5::new(
        2,
        s.clone()
            .max_steps(20 * stats.accepted)
            .stiff_detection(None),
    )
    .unwrap();
    let sys = &mut VanDerPol(mu);
    ex.init(sys, 0.0, &[2.0, 0.0]).unwrap();
    let r = loop {
        match ex.step(sys, t_end) {
            Ok(()) if ex.t() == t_end => break Ok(()),
            Ok(()) => {}
            Err(e) => break Err(e),
        }
    };
    match r {
        Err(IntegrateError::TooManySteps { t, y, .. }) => {
            eprintln!("DOPRI5 stopped at t = {t} after {:?}", ex.stats());
            assert!(t < t_end && y.len() == 2);
        }
        other => panic!("expected TooManySteps, got {other:?}"),
    }
    // With the stiffness test on (the default), DOPRI5 says so early instead.
    let mut ex = Dopri5::new(2, s).unwrap();
    ex.init(sys, 0.0, &[2.0, 0.0]).unwrap();
    let r = loop {
        match ex.step(sys, t_end) {
            Ok(()) if ex.t() == t_end => break Ok(()),
            Ok(()) => {}
            Err(e) => break Err(e),
        }
    };
    match r {
        Err(IntegrateError::Stiff { t, .. }) => assert!(t < 0.1, "stiff at t = {t}"),
        other => panic!("expected Stiff, got {other:?}"),
    }
}

#[test]
fn stiff_robertson_radau() {
    let s = Settings::default().rtol(1e-6).atol(vec![1e-8, 1e-12, 1e-8]);
    let mut st = Radau5::new(3, s).unwrap();
    let y = solve(&mut st, &mut Robertson, &[1.0, 0.0, 0.0], 1e5);
    let stats = st.stats();
    eprintln!("RADAU5 Robertson to 1e5: {stats:?}, y = {y:?}");
    assert!(stats.accepted < 1_000, "{stats:?}");
    assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-8);
    // Reference (HNW II): y1(1e5) ~ 0.01786, y3 ~ 0.98214.
    assert!((y[0] - 0.0178).abs() < 2e-4, "{y:?}");
}

/// Right-hand side that fails after t = 1.
struct Breaks {
    nan: bool,
}
#[derive(Debug, thiserror::Error)]
#[error("singular orientation")]
struct Singular;
impl OdeSystem for Breaks {
    type Error = Singular;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Singular> {
        if t > 1.0 {
            if self.nan {
                d[0] = f64::NAN;
                d[1] = 0.0;
                return Ok(());
            }
            return Err(Singular);
        }
        d[0] = y[1];
        d[1] = -y[0];
        Ok(())
    }
}

fn run_until_error<St: Stepper>(st: &mut St, sys: &mut Breaks) -> IntegrateError<Singular> {
    st.init(sys, 0.0, &[0.0, 1.0]).unwrap();
    loop {
        if let Err(e) = st.step(sys, 5.0) {
            return e;
        }
        assert!(st.t() < 5.0, "{} passed the singularity", st.name());
    }
}

#[test]
fn non_finite_derivative_is_a_typed_error() {
    let s = Settings::default();
    let errs = [
        run_until_error(
            &mut Dopri5::new(2, s.clone()).unwrap(),
            &mut Breaks { nan: true },
        ),
        run_until_error(
            &mut Dop853::new(2, s.clone()).unwrap(),
            &mut Breaks { nan: true },
        ),
        run_until_error(
            &mut Rk4::with_step(2, 0.01).unwrap(),
            &mut Breaks { nan: true },
        ),
        run_until_error(
            &mut Radau5::new(2, s.clone()).unwrap(),
            &mut Breaks { nan: true },
        ),
    ];
    for e in errs {
        eprintln!("{e}");
        match &e {
            IntegrateError::NonFinite {
                kind,
                component,
                t,
                y,
                t_eval,
            } => {
                assert_eq!(*kind, NonFiniteKind::Derivative);
                assert_eq!(*component, 0);
                assert!(
                    *t <= 1.0 && *t > 0.9 && *t_eval > 1.0,
                    "t = {t}, t_eval = {t_eval}"
                );
                assert_eq!(y.len(), 2);
                assert!((y[0] - t.sin()).abs() < 1e-3);
            }
            // Radau may also run into step underflow at the wall, but never a panic.
            IntegrateError::StepSizeUnderflow { t, .. } => assert!(*t <= 1.0 && *t > 0.9),
            other => panic!("unexpected {other:?}"),
        }
        assert!(e.time().is_some() && e.last_state().is_some());
    }
}

#[test]
fn system_error_propagates_with_state() {
    let e = run_until_error(
        &mut Dopri5::new(2, Settings::default()).unwrap(),
        &mut Breaks { nan: false },
    );
    match e {
        IntegrateError::System { t, t_eval, y, .. } => {
            assert!(t <= 1.0 && t_eval > 1.0 && y.len() == 2);
        }
        other => panic!("unexpected {other:?}"),
    }
    let e = run_until_error(
        &mut Radau5::new(2, Settings::default()).unwrap(),
        &mut Breaks { nan: false },
    );
    assert!(matches!(e, IntegrateError::System { .. }), "{e:?}");
    assert!(std::error::Error::source(&e).is_some());
}

#[test]
fn bad_inputs_are_errors() {
    assert!(Dopri5::new(2, Settings::default().rtol(-1.0)).is_err());
    assert!(Dopri5::new(2, Settings::default().atol(vec![1.0])).is_err());
    assert!(Rk4::new(2, Settings::default()).is_err());
    let mut st = Dop853::new(2, Settings::default()).unwrap();
    let sys = &mut Oscillator(1.0);
    assert!(matches!(
        st.step(sys, 1.0),
        Err(IntegrateError::NotInitialized)
    ));
    assert!(st.init(sys, 0.0, &[1.0]).is_err());
    assert!(matches!(
        st.init(sys, 0.0, &[f64::NAN, 0.0]),
        Err(IntegrateError::NonFinite {
            kind: NonFiniteKind::State,
            ..
        })
    ));
}

/// The settings every constructor refuses, named: a relative tolerance below
/// [`MIN_RTOL`] (but 0 is pure absolute control), no step allowed, and for [`Rk4`] the same
/// tolerance rules as for the adaptive methods and a missing step that says so.
#[test]
fn unusable_settings_are_refused_alike() {
    fn invalid(r: Result<(), IntegrateError<Infallible>>) -> (&'static str, f64) {
        match r {
            Err(IntegrateError::InvalidSetting { name, value }) => (name, value),
            other => panic!("expected InvalidSetting, got {other:?}"),
        }
    }
    let fixed = || Settings::default().initial_step(1e-2);
    let build = |s: Settings| -> [Result<(), IntegrateError<Infallible>>; 4] {
        [
            Dopri5::new(2, s.clone()).map(drop),
            Dop853::new(2, s.clone()).map(drop),
            Radau5::new(2, s.clone()).map(drop),
            Rk4::new(2, s).map(drop),
        ]
    };
    for r in build(fixed().rtol(1e-20).atol(1e-23)) {
        assert_eq!(invalid(r), ("rtol", 1e-20));
    }
    for r in build(fixed().rtol(vec![1e-6, MIN_RTOL / 2.0])) {
        assert_eq!(invalid(r), ("rtol", MIN_RTOL / 2.0));
    }
    for r in build(fixed().max_steps(0)) {
        assert_eq!(invalid(r), ("max_steps", 0.0));
    }
    for r in build(fixed().rtol(MIN_RTOL).atol(1e-20)) {
        assert!(r.is_ok(), "{r:?}");
    }
    for r in build(fixed().rtol(0.0).atol(1e-8)) {
        assert!(r.is_ok(), "{r:?}");
    }
    // Rk4 validates the tolerances it does not use.
    assert_eq!(
        invalid(Rk4::new(2, fixed().rtol(-1.0)).map(drop)),
        ("rtol", -1.0)
    );
    let (name, value) = invalid(Rk4::new(2, fixed().atol(f64::NAN)).map(drop));
    assert!(name == "atol" && value.is_nan());
    assert!(matches!(
        Rk4::new(2, fixed().rtol(vec![1e-6; 5])),
        Err(IntegrateError::DimensionMismatch {
            what: "rtol",
            expected: 2,
            found: 5
        })
    ));
    let missing = Rk4::new(2, Settings::default()).unwrap_err();
    assert!(matches!(
        missing,
        IntegrateError::MissingSetting {
            name: "initial_step"
        }
    ));
    assert_eq!(missing.to_string(), "missing setting initial_step");
}

#[test]
fn backward_integration() {
    let mut st = Dop853::new(1, Settings::default().rtol(1e-10).atol(1e-12)).unwrap();
    let sys = &mut CosDecay;
    let t0 = 3.0;
    st.init(sys, t0, &[(-t0.sin()).exp()]).unwrap();
    while st.t() != 0.0 {
        st.step(sys, 0.0).unwrap();
    }
    assert!((st.y()[0] - 1.0).abs() < 1e-8, "{:?}", st.y());
}
