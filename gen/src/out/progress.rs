//! A progress bar on stderr for long runs, and nothing for short ones.
//!
//! ```text
//!  Progress::new("simulating", steps)
//!     stderr is a terminal and steps > MIN_STEPS ──► indicatif bar:
//!         simulating ████████░░░░  62% 00:00:07 eta 4s
//!     otherwise ──► no-op (nothing is drawn, set_fraction does nothing)
//! ```
//!
//! # Rules
//! * The bar is drawn only when stderr is a terminal (never into a pipe,
//!   a log or a test's captured output) and the run has more than
//!   [`MIN_STEPS`] steps; a shorter run ends before a bar would help.
//! * [`Progress::set_fraction`] takes the fraction done; values below 0 or
//!   above 1 are clamped, NaN is ignored.
//! * [`Progress::items`] counts items (experiments' runs) instead, on a
//!   terminal whenever there is at least one; it is shared by reference
//!   between worker threads.
//! * The bar is cleared when the `Progress` is finished or dropped, so an
//!   error message is not left behind a half-drawn bar.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Runs of at most this many steps get no bar.
pub(crate) const MIN_STEPS: usize = 20_000;

/// Resolution of the bar: positions per full run.
const TICKS: u64 = 1000;

/// Whether a run of `steps` steps gets a bar when stderr `is_terminal`.
pub(crate) fn shown(is_terminal: bool, steps: usize) -> bool {
    is_terminal && steps > MIN_STEPS
}

/// A progress bar labelled with what is running, or a no-op.
pub(crate) struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar labelled `label` for a run of `steps` steps, drawn on stderr
    /// when [`shown`] says so.
    pub(crate) fn new(label: &str, steps: usize) -> Progress {
        if shown(std::io::stderr().is_terminal(), steps) {
            Progress::on(label, ProgressDrawTarget::stderr())
        } else {
            Progress { bar: None }
        }
    }

    /// No bar at all.
    pub(crate) fn hidden() -> Progress {
        Progress { bar: None }
    }

    /// A bar over `n` items (experiments, runs) labelled `label`, drawn on
    /// stderr when it is a terminal and `n` ≥ 1; [`Progress::inc`] moves it.
    pub(crate) fn items(label: &str, n: usize) -> Progress {
        if !(std::io::stderr().is_terminal() && n >= 1) {
            return Progress { bar: None };
        }
        let pb = ProgressBar::with_draw_target(Some(n as u64), ProgressDrawTarget::stderr());
        if let Ok(st) =
            ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed_precise} eta {eta}")
        {
            pb.set_style(st);
        }
        pb.set_message(label.to_string());
        Progress { bar: Some(pb) }
    }

    /// One more item done (a bar from [`Progress::items`]), with `what`
    /// shown as its message.
    pub(crate) fn inc(&self, what: &str) {
        if let Some(pb) = &self.bar {
            pb.set_message(what.to_string());
            pb.inc(1);
        }
    }

    /// A bar drawn on `target`.
    fn on(label: &str, target: ProgressDrawTarget) -> Progress {
        let pb = ProgressBar::with_draw_target(Some(TICKS), target);
        if let Ok(st) =
            ProgressStyle::with_template("{msg} {bar:40} {percent:>3}% {elapsed_precise} eta {eta}")
        {
            pb.set_style(st);
        }
        pb.set_message(label.to_string());
        Progress { bar: Some(pb) }
    }

    /// Moves the bar to `fraction` of the run (clamped to [0, 1]).
    pub(crate) fn set_fraction(&self, fraction: f64) {
        if let (Some(pb), false) = (&self.bar, fraction.is_nan()) {
            pb.set_position((fraction.clamp(0.0, 1.0) * TICKS as f64) as u64);
        }
    }

    /// Clears the bar (the same as dropping it).
    pub(crate) fn finish(self) {}
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(pb) = &self.bar {
            pb.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_long_runs_on_a_terminal_get_a_bar() {
        assert!(!shown(false, 1_000_000));
        assert!(!shown(true, 20_000));
        assert!(shown(true, 20_001));
        assert!(!shown(false, 0));
    }

    #[test]
    fn fraction_is_clamped_and_nan_ignored() {
        let p = Progress::on("simulating", ProgressDrawTarget::hidden());
        assert!(p.bar.is_some());
        let pos = |p: &Progress| p.bar.as_ref().unwrap().position();
        p.set_fraction(0.25);
        assert_eq!(pos(&p), 250);
        p.set_fraction(f64::NAN);
        assert_eq!(pos(&p), 250);
        p.set_fraction(3.0);
        assert_eq!(pos(&p), 1000);
        p.set_fraction(-1.0);
        assert_eq!(pos(&p), 0);
        assert_eq!(p.bar.as_ref().unwrap().message(), "simulating");
        p.finish();
    }

    #[test]
    fn a_hidden_progress_does_nothing() {
        // a short run never gets a bar, terminal or not
        let p = Progress::new("simulating", 10);
        assert!(p.bar.is_none());
        p.set_fraction(0.5);
        p.finish();
    }
}
