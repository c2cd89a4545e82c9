//! Pieces shared by the steppers: tolerances, norms, guarded evaluation, `hinit`.
// `!(x > 0.0)` is deliberate: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{IntegrateError, NonFiniteKind, OdeSystem, Settings, Tolerance};
use std::convert::Infallible;

/// Unit round-off of `f64`.
pub(crate) const UROUND: f64 = f64::EPSILON;

/// Tolerances expanded to one value per component, validated.
#[derive(Debug, Clone)]
pub(crate) struct Tols {
    pub rtol: Vec<f64>,
    pub atol: Vec<f64>,
}

fn expand(
    t: &Tolerance,
    n: usize,
    name: &'static str,
) -> Result<Vec<f64>, IntegrateError<Infallible>> {
    let v = match t {
        Tolerance::Scalar(x) => vec![*x; n],
        Tolerance::PerComponent(v) => {
            if v.len() != n {
                return Err(IntegrateError::DimensionMismatch {
                    what: name,
                    expected: n,
                    found: v.len(),
                });
            }
            v.clone()
        }
    };
    if let Some(bad) = v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        return Err(IntegrateError::InvalidSetting { name, value: *bad });
    }
    Ok(v)
}

impl Tols {
    pub fn new(s: &Settings, n: usize) -> Result<Self, IntegrateError<Infallible>> {
        let rtol = expand(&s.rtol, n, "rtol")?;
        let atol = expand(&s.atol, n, "atol")?;
        // Below 10 uround no step meets the tolerance in floating point (Hairer's codes stop
        // with "tolerances are too small"); 0 is pure absolute control.
        if let Some(&r) = rtol.iter().find(|&&r| r > 0.0 && r < super::MIN_RTOL) {
            return Err(IntegrateError::InvalidSetting {
                name: "rtol",
                value: r,
            });
        }
        if let Some(i) = (0..n).find(|&i| rtol[i] == 0.0 && atol[i] == 0.0) {
            return Err(IntegrateError::InvalidSetting {
                name: "atol",
                value: atol[i],
            });
        }
        Ok(Tols { rtol, atol })
    }

    /// Weight $\mathrm{sc}_i = \mathrm{atol}_i + \mathrm{rtol}_i \max(|a_i|, |b_i|)$.
    #[inline]
    pub fn sc(&self, i: usize, a: f64, b: f64) -> f64 {
        self.atol[i] + self.rtol[i] * a.abs().max(b.abs())
    }
}

/// Validates the settings common to all steppers.
pub(crate) fn check_settings(s: &Settings) -> Result<(), IntegrateError<Infallible>> {
    if !(s.max_step > 0.0) {
        return Err(IntegrateError::InvalidSetting {
            name: "max_step",
            value: s.max_step,
        });
    }
    if let Some(h) = s.initial_step
        && !(h.is_finite() && h > 0.0)
    {
        return Err(IntegrateError::InvalidSetting {
            name: "initial_step",
            value: h,
        });
    }
    if s.max_steps == 0 {
        return Err(IntegrateError::InvalidSetting {
            name: "max_steps",
            value: 0.0,
        });
    }
    if s.stiff_detection == Some(0) {
        return Err(IntegrateError::InvalidSetting {
            name: "stiff_detection",
            value: 0.0,
        });
    }
    if !(s.safety > 0.0 && s.safety <= 1.0) {
        return Err(IntegrateError::InvalidSetting {
            name: "safety",
            value: s.safety,
        });
    }
    Ok(())
}

/// Converts a construction error to any system error type.
pub(crate) fn lift<E: std::error::Error + 'static>(
    e: IntegrateError<Infallible>,
) -> IntegrateError<E> {
    e.map_system(|never| match never {})
}

/// Outcome of a guarded right-hand-side evaluation.
pub(crate) enum EvalFail<E: std::error::Error + 'static> {
    /// A component of the derivative is not finite.
    NonFinite { component: usize, t_eval: f64 },
    /// The system failed.
    System { source: E, t_eval: f64 },
}

impl<E: std::error::Error + 'static> EvalFail<E> {
    /// Turns the failure into the public error with the last good point.
    pub fn into_error(self, t: f64, y: &[f64]) -> IntegrateError<E> {
        match self {
            EvalFail::NonFinite { component, t_eval } => IntegrateError::NonFinite {
                kind: NonFiniteKind::Derivative,
                component,
                t_eval,
                t,
                y: y.to_vec(),
            },
            EvalFail::System { source, t_eval } => IntegrateError::System {
                source,
                t_eval,
                t,
                y: y.to_vec(),
            },
        }
    }
}

/// Evaluates $f(t, y)$, counts it, and checks the result for finiteness.
#[inline]
pub(crate) fn eval<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    dydt: &mut [f64],
    counter: &mut usize,
) -> Result<(), EvalFail<S::Error>> {
    *counter += 1;
    sys.rhs(t, y, dydt)
        .map_err(|source| EvalFail::System { source, t_eval: t })?;
    match dydt.iter().position(|v| !v.is_finite()) {
        Some(component) => Err(EvalFail::NonFinite {
            component,
            t_eval: t,
        }),
        None => Ok(()),
    }
}

/// Checks an initial or reset state for finiteness and length.
pub(crate) fn check_state<E: std::error::Error + 'static>(
    t: f64,
    y: &[f64],
    n: usize,
) -> Result<(), IntegrateError<E>> {
    if y.len() != n {
        return Err(IntegrateError::DimensionMismatch {
            what: "y0",
            expected: n,
            found: y.len(),
        });
    }
    if !t.is_finite() {
        return Err(IntegrateError::InvalidSetting {
            name: "t0",
            value: t,
        });
    }
    if let Some(component) = y.iter().position(|v| !v.is_finite()) {
        return Err(IntegrateError::NonFinite {
            kind: NonFiniteKind::State,
            component,
            t_eval: t,
            t,
            y: y.to_vec(),
        });
    }
    Ok(())
}

/// Checks a step bound.
pub(crate) fn check_bound<E: std::error::Error + 'static>(
    t_bound: f64,
) -> Result<(), IntegrateError<E>> {
    if t_bound.is_finite() {
        Ok(())
    } else {
        Err(IntegrateError::InvalidSetting {
            name: "t_bound",
            value: t_bound,
        })
    }
}

/// Initial step size selection (Hairer–Nørsett–Wanner I, II.4, and the `hinit`
/// routine of their codes), for a method of order `order`.
///
/// `f0 = f(t0, y0)`; `y1`, `f1` are scratch. Returns the magnitude of the step.
#[allow(clippy::too_many_arguments)]
pub(crate) fn hinit<S: OdeSystem>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    f0: &[f64],
    dir: f64,
    order: f64,
    h_max: f64,
    tols: &Tols,
    y1: &mut [f64],
    f1: &mut [f64],
    counter: &mut usize,
) -> Result<f64, EvalFail<S::Error>> {
    let n = y0.len();
    let nf = n.max(1) as f64;
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for i in 0..n {
        let sk = tols.sc(i, y0[i], y0[i]);
        dnf += (f0[i] / sk).powi(2);
        dny += (y0[i] / sk).powi(2);
    }
    dnf /= nf;
    dny /= nf;
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        0.01 * (dny / dnf).sqrt()
    };
    h = h.min(h_max);
    for i in 0..n {
        y1[i] = y0[i] + dir * h * f0[i];
    }
    // A failing trial evaluation just means the guess was too bold.
    let der2 = match eval(sys, t0 + dir * h, y1, f1, counter) {
        Ok(()) => {
            let mut s = 0.0;
            for i in 0..n {
                let sk = tols.sc(i, y0[i], y0[i]);
                s += ((f1[i] - f0[i]) / sk).powi(2);
            }
            (s / nf).sqrt() / h
        }
        Err(EvalFail::NonFinite { .. }) => f64::INFINITY,
        Err(e @ EvalFail::System { .. }) => return Err(e),
    };
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / order)
    };
    Ok((100.0 * h)
        .min(h1)
        .min(h_max)
        .max(1e-14 * t0.abs().max(1.0)))
}

/// Smallest admissible step magnitude at time `t`.
#[inline]
pub(crate) fn h_min(t: f64) -> f64 {
    10.0 * UROUND * t.abs().max(1e-300)
}

/// Clamps a step to end exactly at `t_bound` when it would pass it or end very near it.
/// Returns the signed step and whether it lands on the bound.
#[inline]
pub(crate) fn clamp_step(t: f64, h_abs: f64, dir: f64, t_bound: f64) -> (f64, bool) {
    let rest = (t_bound - t) * dir;
    if 1.01 * h_abs >= rest {
        (t_bound - t, true)
    } else {
        (dir * h_abs, false)
    }
}
