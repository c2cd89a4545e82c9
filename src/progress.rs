//! Progress bars on stderr ([`indicatif`]) for the commands that take more than a second:
//! simulated time of a run, cases of a sweep, runs of a reproduction.
//!
//! Bars are drawn only when stderr is a terminal and `--quiet` is not given, so scripts,
//! pipes and tests see exactly the messages they saw before; nothing is ever drawn on
//! stdout (which may carry JSON).

use std::io::IsTerminal;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};

/// Whether bars are drawn: stderr is a terminal and `quiet` is off.
pub fn visible(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

/// A group of bars drawn together (hidden when not [`visible`]).
#[derive(Debug, Clone)]
pub struct Bars {
    multi: MultiProgress,
}

/// Simulated time is counted in milliseconds (bar positions are integers).
const TICKS_PER_SECOND: f64 = 1000.0;

impl Bars {
    /// Bars for a command run with `--quiet` = `quiet`.
    pub fn new(quiet: bool) -> Self {
        let target = if visible(quiet) {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        Self {
            multi: MultiProgress::with_draw_target(target),
        }
    }

    /// Bars that are never drawn.
    pub fn hidden() -> Self {
        Self::new(true)
    }

    /// A bar of `len` items (`label` before it, the message after it).
    pub fn count(&self, label: &str, len: usize) -> ProgressBar {
        let style = ProgressStyle::with_template(
            "mta: {prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, eta {eta})",
        )
        .expect("the template is valid")
        .progress_chars("=> ");
        self.multi.add(
            ProgressBar::new(len as u64)
                .with_style(style)
                .with_prefix(label.to_string()),
        )
    }

    /// A bar of simulated time, `0 ..= duration` s; advance it with [`TimeBar::set`].
    pub fn time(&self, label: &str, duration: f64) -> TimeBar {
        self.time_bar(label, duration, None)
    }

    /// [`Bars::time`] with the line `mta: {heading}` above the bar, cleared with it: what
    /// runs, shown while it runs without being left on stderr (where a failure is then the
    /// only line).
    pub fn time_with_heading(&self, heading: &str, label: &str, duration: f64) -> TimeBar {
        self.time_bar(label, duration, Some(heading))
    }

    fn time_bar(&self, label: &str, duration: f64, heading: Option<&str>) -> TimeBar {
        let bar_line = "mta: {prefix} [{bar:30}] t = {t}/{t_end} s ({elapsed}, eta {eta})";
        let template = match heading {
            Some(_) => format!("mta: {{msg}}\n{bar_line}"),
            None => bar_line.to_string(),
        };
        let style = ProgressStyle::with_template(&template)
            .expect("the template is valid")
            .with_key("t", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.2}", s.pos() as f64 / TICKS_PER_SECOND);
            })
            .with_key("t_end", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
                let len = s.len().unwrap_or(0) as f64 / TICKS_PER_SECOND;
                let _ = write!(w, "{len}");
            })
            .progress_chars("=> ");
        let ticks = (duration.max(0.0) * TICKS_PER_SECOND).round() as u64;
        let bar = ProgressBar::new(ticks)
            .with_style(style)
            .with_prefix(label.to_string())
            .with_message(heading.unwrap_or("").to_string());
        TimeBar {
            bar: self.multi.add(bar),
        }
    }

    /// Runs `f` with the bars cleared (to print a message without tearing them).
    pub fn suspend<R>(&self, f: impl FnOnce() -> R) -> R {
        self.multi.suspend(f)
    }
}

/// A bar of simulated time (see [`Bars::time`]).
#[derive(Debug, Clone)]
pub struct TimeBar {
    bar: ProgressBar,
}

impl TimeBar {
    /// `elapsed` seconds of the run's simulated time are done.
    pub fn set(&self, elapsed: f64) {
        self.bar
            .set_position((elapsed.max(0.0) * TICKS_PER_SECOND) as u64);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
