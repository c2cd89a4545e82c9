//! The integration driver: sampling, events, progress, stop conditions, state hooks.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::common::lift;
use super::{IntegrateError, MethodSwitch, OdeSystem, Stats, Stepper};
use std::ops::ControlFlow;

/// Which sign changes of an event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
    /// Either.
    Both,
}

/// What happens when an event is located.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventAction {
    /// Report it to the recorder and continue.
    Record,
    /// Report it and end the run at the event time.
    Stop,
}

/// A located event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventHit {
    /// Index of the event in the order of [`Simulation::event`] calls.
    pub index: usize,
    /// Located time $t^\*$ with $g(t^\*, y(t^\*)) \approx 0$ (on the far side of the
    /// crossing, within the location tolerance).
    pub t: f64,
    /// `true` for a rising crossing, `false` for a falling one.
    pub rising: bool,
}

/// Returned by the after-step hook.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HookAction {
    /// The state was not modified.
    Continue,
    /// The state was modified: the stepper is restarted ([`Stepper::reset`]) from it.
    Modified,
    /// End the run here.
    Stop,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StopReason {
    /// `t_end` was reached.
    Finished,
    /// An event with [`EventAction::Stop`] fired.
    Event {
        /// Index of the event.
        index: usize,
    },
    /// The stop condition returned `true` after a step.
    Condition,
    /// The recorder returned [`ControlFlow::Break`].
    Recorder,
    /// The after-step hook returned [`HookAction::Stop`].
    Hook,
}

/// Information passed to the progress callback after every accepted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Start time of the run.
    pub t0: f64,
    /// Current time.
    pub t: f64,
    /// Final time of the run.
    pub t_end: f64,
    /// Work so far.
    pub stats: Stats,
}

impl Progress {
    /// Fraction of the interval done, in $[0, 1]$.
    pub fn fraction(&self) -> f64 {
        if self.t_end == self.t0 {
            1.0
        } else {
            ((self.t - self.t0) / (self.t_end - self.t0)).clamp(0.0, 1.0)
        }
    }
}

/// Result of a successful run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Time where the run ended.
    pub t: f64,
    /// State at [`t`](RunSummary::t).
    pub y: Vec<f64>,
    /// Why it ended.
    pub reason: StopReason,
    /// Work counters of the stepper.
    pub stats: Stats,
    /// Number of samples passed to the recorder.
    pub samples: usize,
    /// Number of events passed to the recorder.
    pub events: usize,
    /// The change of method, if the stepper switched ([`Fallback`](super::Fallback)).
    pub switch: Option<MethodSwitch>,
}

/// Receives the output of a run.
///
/// Any `FnMut(f64, &[f64]) -> ControlFlow<()>` is a recorder of samples.
pub trait Recorder {
    /// Called for each output sample (at $t_k = t_0 + k/\text{rate}$, or after each
    /// accepted step when no rate is set). Return [`ControlFlow::Break`] to stop.
    fn sample(&mut self, t: f64, y: &[f64]) -> ControlFlow<()>;

    /// Called for each located event with the state at the event time.
    fn event(&mut self, hit: &EventHit, y: &[f64]) -> ControlFlow<()> {
        let _ = (hit, y);
        ControlFlow::Continue(())
    }
}

impl<F: FnMut(f64, &[f64]) -> ControlFlow<()>> Recorder for F {
    fn sample(&mut self, t: f64, y: &[f64]) -> ControlFlow<()> {
        self(t, y)
    }
}

/// A [`Recorder`] keeping everything in memory (states flat, row per sample).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MemoryRecorder {
    dim: usize,
    t: Vec<f64>,
    y: Vec<f64>,
    hits: Vec<EventHit>,
    hit_y: Vec<f64>,
}

impl MemoryRecorder {
    /// An empty recorder for states of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        MemoryRecorder {
            dim,
            ..Default::default()
        }
    }

    /// An empty recorder with room for `samples` samples.
    pub fn with_capacity(dim: usize, samples: usize) -> Self {
        MemoryRecorder {
            dim,
            t: Vec::with_capacity(samples),
            y: Vec::with_capacity(samples * dim),
            ..Default::default()
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether no sample was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Sample `i` as `(t, y)`. Panics if `i >= len()`.
    pub fn sample(&self, i: usize) -> (f64, &[f64]) {
        (self.t[i], &self.y[i * self.dim..(i + 1) * self.dim])
    }

    /// All sample times.
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// All sample states, flat (row `i` is `states()[i*dim..(i+1)*dim]`).
    pub fn states(&self) -> &[f64] {
        &self.y
    }

    /// Located events in order.
    pub fn events(&self) -> &[EventHit] {
        &self.hits
    }

    /// State at event `i`. Panics if out of range.
    pub fn event_state(&self, i: usize) -> &[f64] {
        &self.hit_y[i * self.dim..(i + 1) * self.dim]
    }

    /// Removes everything recorded.
    pub fn clear(&mut self) {
        self.t.clear();
        self.y.clear();
        self.hits.clear();
        self.hit_y.clear();
    }
}

impl Recorder for MemoryRecorder {
    fn sample(&mut self, t: f64, y: &[f64]) -> ControlFlow<()> {
        self.t.push(t);
        self.y.extend_from_slice(y);
        ControlFlow::Continue(())
    }

    fn event(&mut self, hit: &EventHit, y: &[f64]) -> ControlFlow<()> {
        self.hits.push(*hit);
        self.hit_y.extend_from_slice(y);
        ControlFlow::Continue(())
    }
}

type EventFn<'a> = Box<dyn FnMut(f64, &[f64]) -> f64 + 'a>;
type ProgressFn<'a> = Box<dyn FnMut(&Progress) + 'a>;
type StopFn<'a> = Box<dyn FnMut(f64, &[f64]) -> bool + 'a>;
type HookFn<'a> = Box<dyn FnMut(f64, &mut [f64]) -> HookAction + 'a>;

struct EventSpec<'a> {
    g: EventFn<'a>,
    direction: Direction,
    action: EventAction,
    g_prev: f64,
    g_new: f64,
}

/// Configuration of a run: output rate, events, callbacks. Reusable for several runs.
///
/// Output samples are taken at $t_k = t_0 + k/\text{rate}$ (computed as
/// `t0 + (k as f64) / rate`, so no rounding error accumulates) from the stepper's dense
/// output; the step size is never forced onto the sample grid.
///
/// Events are zero crossings of user functions $g(t, y)$, checked after each accepted
/// step and located on the dense output by the Illinois variant of regula falsi to
/// the tolerance [`event_tolerance`](Simulation::event_tolerance) in time.
#[derive(Default)]
pub struct Simulation<'a> {
    rate: Option<f64>,
    events: Vec<EventSpec<'a>>,
    event_tol: Option<f64>,
    progress: Option<ProgressFn<'a>>,
    stop_when: Option<StopFn<'a>>,
    after_step: Option<HookFn<'a>>,
}

impl std::fmt::Debug for Simulation<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("rate", &self.rate)
            .field("events", &self.events.len())
            .field("event_tol", &self.event_tol)
            .finish_non_exhaustive()
    }
}

/// Default event location tolerance in time.
const DEFAULT_EVENT_TOL: f64 = 1e-12;

impl<'a> Simulation<'a> {
    /// A run that records every accepted step and has no events or callbacks.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records samples at a fixed rate (samples per unit time, > 0) instead of at
    /// every step.
    pub fn sample_rate(mut self, rate: f64) -> Self {
        self.rate = Some(rate);
        self
    }

    /// Adds an event function $g(t, y)$.
    pub fn event(
        mut self,
        g: impl FnMut(f64, &[f64]) -> f64 + 'a,
        direction: Direction,
        action: EventAction,
    ) -> Self {
        self.events.push(EventSpec {
            g: Box::new(g),
            direction,
            action,
            g_prev: 0.0,
            g_new: 0.0,
        });
        self
    }

    /// Location tolerance of events in time (default $10^{-12}$, never below the
    /// floating-point resolution at $t$).
    pub fn event_tolerance(mut self, tol: f64) -> Self {
        self.event_tol = Some(tol);
        self
    }

    /// Sets a callback invoked after every accepted step.
    pub fn progress(mut self, f: impl FnMut(&Progress) + 'a) -> Self {
        self.progress = Some(Box::new(f));
        self
    }

    /// Ends the run after the first accepted step where `f(t, y)` is `true`.
    pub fn stop_when(mut self, f: impl FnMut(f64, &[f64]) -> bool + 'a) -> Self {
        self.stop_when = Some(Box::new(f));
        self
    }

    /// Sets a hook called after each accepted step (after its samples and events)
    /// with a copy of the state it may modify; return [`HookAction::Modified`] to
    /// restart the stepper from the modified state.
    pub fn after_step(mut self, f: impl FnMut(f64, &mut [f64]) -> HookAction + 'a) -> Self {
        self.after_step = Some(Box::new(f));
        self
    }

    /// Integrates `sys` from $(t_0, y_0)$ to $t_\text{end}$ (which may lie before
    /// $t_0$) with `stepper`, feeding `rec`.
    ///
    /// Buffers are allocated once per run; the loop over steps does not allocate
    /// (beyond what the recorder and callbacks do).
    #[allow(clippy::too_many_arguments)]
    pub fn run<St: Stepper, S: OdeSystem, R: Recorder + ?Sized>(
        &mut self,
        stepper: &mut St,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        rec: &mut R,
    ) -> Result<RunSummary, IntegrateError<S::Error>> {
        let n = stepper.dim();
        if sys.dim() != n {
            return Err(IntegrateError::DimensionMismatch {
                what: "system",
                expected: n,
                found: sys.dim(),
            });
        }
        if !t_end.is_finite() {
            return Err(IntegrateError::InvalidSetting {
                name: "t_end",
                value: t_end,
            });
        }
        if let Some(r) = self.rate
            && !(r.is_finite() && r > 0.0)
        {
            return Err(lift(IntegrateError::InvalidSetting {
                name: "sample_rate",
                value: r,
            }));
        }
        stepper.init(sys, t0, y0)?;
        let dir = if t_end >= t0 { 1.0 } else { -1.0 };
        let base_tol = self.event_tol.unwrap_or(DEFAULT_EVENT_TOL);
        let mut buf = vec![0.0; n];
        let mut hits: Vec<(EventHit, EventAction)> = Vec::with_capacity(self.events.len());
        let mut summary = RunSummary {
            t: t0,
            y: Vec::new(),
            reason: StopReason::Finished,
            stats: Stats::default(),
            samples: 0,
            events: 0,
            switch: None,
        };
        let mut k: u64 = 0;
        let rate = self.rate;
        let sample_time = |k: u64| match rate {
            Some(r) => t0 + dir * (k as f64 / r),
            None => t0,
        };
        // Initial sample and event values.
        summary.samples += 1;
        if rec.sample(t0, y0).is_break() {
            return Ok(finish(summary, t0, y0, StopReason::Recorder, stepper));
        }
        k += 1;
        for e in &mut self.events {
            e.g_prev = (e.g)(t0, y0);
        }
        while stepper.t() != t_end {
            stepper.step(sys, t_end)?;
            let (ta, tb) = (stepper.t_prev(), stepper.t());
            let at_end = tb == t_end;
            // Events in (ta, tb].
            hits.clear();
            let tol = base_tol.max(4.0 * f64::EPSILON * ta.abs().max(tb.abs()));
            for (index, e) in self.events.iter_mut().enumerate() {
                let g1 = (e.g)(tb, stepper.y());
                e.g_new = g1;
                let g0 = e.g_prev;
                if g0 == 0.0 || !g0.is_finite() || !g1.is_finite() {
                    continue;
                }
                let crossed = g1 == 0.0 || (g0 < 0.0) != (g1 < 0.0);
                let rising = g0 < 0.0;
                let wanted = match e.direction {
                    Direction::Both => true,
                    Direction::Rising => rising,
                    Direction::Falling => !rising,
                };
                if crossed && wanted {
                    let t_root = locate(&mut e.g, stepper, ta, g0, tb, g1, tol, &mut buf);
                    hits.push((
                        EventHit {
                            index,
                            t: t_root,
                            rising,
                        },
                        e.action,
                    ));
                }
            }
            hits.sort_unstable_by(|a, b| {
                (dir * a.0.t)
                    .partial_cmp(&(dir * b.0.t))
                    .unwrap_or(std::cmp::Ordering::Equal)
                    .then(a.0.index.cmp(&b.0.index))
            });
            let stop_at = hits.iter().position(|h| h.1 == EventAction::Stop);
            if let Some(p) = stop_at {
                hits.truncate(p + 1);
            }
            let t_limit = match stop_at {
                Some(p) => hits[p].0.t,
                None => tb,
            };
            // Samples and events in chronological order.
            let mut hi = 0;
            let mut step_sample = true;
            loop {
                let ts = match rate {
                    Some(_) => sample_time(k),
                    None if step_sample => tb,
                    None => f64::NAN,
                };
                let sample_due = ts.is_finite()
                    && (dir * (ts - t_limit) <= 0.0
                        || (at_end
                            && stop_at.is_none()
                            && dir * (ts - tb) <= 4.0 * f64::EPSILON * tb.abs().max(1.0)));
                let hit_first = hi < hits.len() && (!sample_due || dir * (hits[hi].0.t - ts) < 0.0);
                if hit_first {
                    let (hit, action) = hits[hi];
                    hi += 1;
                    stepper.dense(hit.t, &mut buf);
                    summary.events += 1;
                    if rec.event(&hit, &buf).is_break() {
                        return Ok(finish(summary, hit.t, &buf, StopReason::Recorder, stepper));
                    }
                    if action == EventAction::Stop {
                        return Ok(finish(
                            summary,
                            hit.t,
                            &buf,
                            StopReason::Event { index: hit.index },
                            stepper,
                        ));
                    }
                } else if sample_due {
                    if ts == tb {
                        buf.copy_from_slice(stepper.y());
                    } else {
                        stepper.dense(ts, &mut buf);
                    }
                    summary.samples += 1;
                    k += 1;
                    step_sample = false;
                    if rec.sample(ts, &buf).is_break() {
                        return Ok(finish(summary, ts, &buf, StopReason::Recorder, stepper));
                    }
                } else {
                    break;
                }
            }
            for e in &mut self.events {
                e.g_prev = e.g_new;
            }
            if let Some(f) = &mut self.progress {
                f(&Progress {
                    t0,
                    t: tb,
                    t_end,
                    stats: stepper.stats(),
                });
            }
            if let Some(f) = &mut self.stop_when
                && f(tb, stepper.y())
            {
                return Ok(finish(
                    summary,
                    tb,
                    stepper.y(),
                    StopReason::Condition,
                    stepper,
                ));
            }
            if let Some(f) = &mut self.after_step {
                buf.copy_from_slice(stepper.y());
                match f(tb, &mut buf) {
                    HookAction::Continue => {}
                    HookAction::Stop => {
                        return Ok(finish(summary, tb, &buf, StopReason::Hook, stepper));
                    }
                    HookAction::Modified => {
                        stepper.reset(sys, tb, &buf)?;
                        for e in &mut self.events {
                            e.g_prev = (e.g)(tb, &buf);
                        }
                    }
                }
            }
        }
        Ok(finish(
            summary,
            stepper.t(),
            stepper.y(),
            StopReason::Finished,
            stepper,
        ))
    }
}

fn finish<St: Stepper>(
    mut s: RunSummary,
    t: f64,
    y: &[f64],
    reason: StopReason,
    stepper: &St,
) -> RunSummary {
    s.t = t;
    s.y = y.to_vec();
    s.reason = reason;
    s.stats = stepper.stats();
    s.switch = stepper.switch();
    s
}

/// Illinois regula falsi on the dense output: `g(a) = ga` and `g(b) = gb` have
/// opposite signs (or `gb == 0`). Returns a time on `b`'s side of the root, within
/// `tol` of it.
#[allow(clippy::too_many_arguments)]
fn locate<St: Stepper>(
    g: &mut EventFn<'_>,
    stepper: &St,
    a: f64,
    ga: f64,
    b: f64,
    gb: f64,
    tol: f64,
    buf: &mut [f64],
) -> f64 {
    if gb == 0.0 {
        return b;
    }
    let (mut a, mut fa, mut b, mut fb) = (a, ga, b, gb);
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= tol {
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        if !(c > lo && c < hi) {
            c = 0.5 * (a + b);
        }
        stepper.dense(c, buf);
        let fc = g(c, buf);
        if fc == 0.0 {
            return c;
        }
        if (fc < 0.0) == (fb < 0.0) {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
    }
    b
}
