//! The DAC's output voltage ([`DacOutput`]): it changes only when a
//! write-and-update frame completes, at once or, with a settling time
//! τ > 0, as a staircase toward the new code's voltage.
//!
//! ```text
//!  v ▲        update(c, to)
//!    │ to ┄┄┄┄┄┄┄┄┄┄┄┄┄┄┌──┬──┬──┬─ … ─┬── to (step 20)
//!    │          ┌──┬──┘  step k: v = to + (from − to)·e^{−(k − ½)/4}, every τ/4 cycles
//!    │ from ────┘
//!    └──────────┴─────────────────────────────► cycle
//! ```

/// Settling steps to the final value.
const SETTLE_STEPS: u32 = 20;

/// A staircase in flight.
#[derive(Debug, Clone, Copy)]
struct Settle {
    from: f64,
    to: f64,
    start: u64,
    step: u64,
    k: u32,
}

impl Settle {
    /// Cycle of the next step.
    fn next(&self) -> u64 {
        self.start + u64::from(self.k) * self.step
    }
}

/// The DAC output, V.
#[derive(Debug, Clone, Default)]
pub(crate) struct DacOutput {
    v: f64,
    settle: Option<Settle>,
    tau: u64,
}

impl DacOutput {
    /// The output now, V.
    pub(crate) fn volts(&self) -> f64 {
        self.v
    }

    /// The settling time constant, cycles (0: the output steps).
    pub(crate) fn set_settling(&mut self, tau_cycles: u64) {
        self.tau = tau_cycles;
    }

    /// Whether a staircase is in flight.
    pub(crate) fn settling(&self) -> bool {
        self.settle.is_some()
    }

    /// Cycle of the next settling step, if one is in flight.
    pub(crate) fn next_step(&self) -> Option<u64> {
        self.settle.as_ref().map(Settle::next)
    }

    /// A write-and-update frame for `to` V completed in cycle `c`; whether
    /// the output changed now (no settling) or starts a staircase.
    pub(crate) fn update(&mut self, c: u64, to: f64) -> bool {
        if self.tau == 0 {
            self.v = to;
            return true;
        }
        self.settle = Some(Settle {
            from: self.v,
            to,
            start: c,
            step: (self.tau / 4).max(1),
            k: 0,
        });
        false
    }

    /// The settling step due in cycle `c`, if any: whether the output
    /// changed.
    pub(crate) fn step_due(&mut self, c: u64) -> bool {
        let Some(s) = self.settle.as_mut() else {
            return false;
        };
        if c < s.next() {
            return false;
        }
        s.k += 1;
        let x = (f64::from(s.k) - 0.5) / 4.0; // step midpoint in τ
        if s.k >= SETTLE_STEPS {
            self.v = s.to;
            self.settle = None;
        } else {
            self.v = s.to + (s.from - s.to) * (-x).exp();
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_settling_an_update_steps() {
        let mut d = DacOutput::default();
        assert!(d.update(10, 2.5));
        assert_eq!(d.volts(), 2.5);
        assert!(!d.settling());
        assert!(!d.step_due(11));
    }

    #[test]
    fn with_settling_a_staircase_of_twenty_steps_ends_at_the_code() {
        let mut d = DacOutput::default();
        d.set_settling(40); // steps of 10 cycles
        assert!(!d.update(100, 1.0));
        assert_eq!(d.volts(), 0.0);
        assert_eq!(d.next_step(), Some(100));
        assert!(d.step_due(100));
        assert!((d.volts() - (1.0 - (-0.125f64).exp())).abs() < 1e-15);
        assert_eq!(d.next_step(), Some(110));
        assert!(!d.step_due(109));
        let mut prev = d.volts();
        for k in 1..SETTLE_STEPS {
            assert!(d.step_due(100 + u64::from(k) * 10));
            assert!(d.volts() > prev);
            prev = d.volts();
        }
        assert_eq!(d.volts(), 1.0);
        assert_eq!(d.next_step(), None);
    }
}
