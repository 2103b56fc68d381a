//! The disturbance clock ([`DisturbanceClock`]): the disturbance held over
//! sub-steps of a fixed number of cycles at its value at the sub-step
//! midpoint, and the mean of the held values since the last row.
//!
//! ```text
//!  d ▲      held = d((c + sub/2)/f) from each sub-step c on
//!    │   ┌────┐    ┌────┐
//!    │───┘    └────┘    └───   sub-steps at next, next + sub, …; each books its value for the mean
//!    └───┴────┴────┴────┴───► cycle
//! ```
//!
//! Without a disturbance the held value stays 0 and a sub-step changes
//! nothing: it is no event for the rig, and [`skip_to`](DisturbanceClock::skip_to)
//! books the ones a run of cycles jumped over.

use crate::disturbance::Disturbance;

/// The disturbance, sampled per sub-step.
#[derive(Debug, Clone)]
pub(crate) struct DisturbanceClock {
    dist: Disturbance,
    /// Sub-step length, cycles (≥ 1).
    sub: u64,
    /// Cycle of the next sub-step.
    next: u64,
    /// The value held now, V.
    held: f64,
    sum: f64,
    n: u32,
    clock_hz: f64,
}

impl DisturbanceClock {
    /// `dist` held over sub-steps of `sub` cycles (at least 1) of a clock
    /// at `clock_hz`; the first sub-step is at cycle 0.
    pub(crate) fn new(dist: Disturbance, sub: u64, clock_hz: f64) -> Self {
        Self {
            dist,
            sub: sub.max(1),
            next: 0,
            held: 0.0,
            sum: 0.0,
            n: 0,
            clock_hz,
        }
    }

    /// Whether there is a disturbance (its sub-steps are events).
    pub(crate) fn active(&self) -> bool {
        self.dist != Disturbance::None
    }

    /// The value held now, V.
    pub(crate) fn held(&self) -> f64 {
        self.held
    }

    /// Cycle of the next sub-step.
    pub(crate) fn next(&self) -> u64 {
        self.next
    }

    /// The next cycle at which the plant's input changes by the
    /// disturbance: the next sub-step, or never without one.
    pub(crate) fn horizon(&self) -> u64 {
        if self.active() {
            self.next
        } else {
            u64::MAX
        }
    }

    /// The sub-step due in cycle `c` (`c ≥ next`): its value booked for
    /// the mean; whether the held value may have changed (there is a
    /// disturbance).
    pub(crate) fn substep(&mut self, c: u64) -> bool {
        let changed = self.active();
        if changed {
            let mid = (c as f64 + 0.5 * self.sub as f64) / self.clock_hz;
            self.held = self.dist.at(mid);
        }
        self.sum += self.held;
        self.n += 1;
        self.next = c + self.sub;
        changed
    }

    /// Books the sub-steps before `end` that a run of cycles skipped (only
    /// without a disturbance, where the held value stays 0).
    pub(crate) fn skip_to(&mut self, end: u64) {
        while self.next < end {
            self.sum += self.held;
            self.n += 1;
            self.next += self.sub;
        }
    }

    /// Mean held value since the last call, V (the held value with no
    /// sub-step since).
    pub(crate) fn take_mean(&mut self) -> f64 {
        let m = if self.n == 0 {
            self.held
        } else {
            self.sum / f64::from(self.n)
        };
        self.sum = 0.0;
        self.n = 0;
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substeps_hold_the_midpoint_value_and_book_the_mean() {
        let d = Disturbance::Sine {
            amp: 1.0,
            omega: 0.1,
            phase: 0.0,
        };
        let mut clk = DisturbanceClock::new(d.clone(), 4, 1.0);
        assert!(clk.active());
        assert_eq!(clk.horizon(), 0);
        assert!(clk.substep(0));
        assert_eq!(clk.held(), d.at(2.0));
        assert_eq!(clk.next(), 4);
        assert_eq!(clk.take_mean(), d.at(2.0));
        assert_eq!(clk.take_mean(), clk.held(), "no sub-step: the held value");
    }

    #[test]
    fn without_a_disturbance_skipped_substeps_book_zeros() {
        let mut clk = DisturbanceClock::new(Disturbance::None, 0, 1.0);
        assert_eq!(clk.horizon(), u64::MAX);
        assert!(!clk.substep(0));
        clk.skip_to(10); // sub-steps at 1..=9 (length clamped to 1)
        assert_eq!(clk.next(), 10);
        assert_eq!(clk.take_mean(), 0.0);
    }
}
