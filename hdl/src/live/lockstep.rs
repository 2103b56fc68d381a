//! [`LockStep`]: two cores behind one [`CoreCycle`], stepped side by side
//! on the same inputs, the first output difference kept.
//!
//! ```text
//!                 ┌──► reference.cycle(i) ──► o_ref ─┐
//!   CoreIn i ─────┤                                  ├─ first o_ref ≠ o_dut → Difference
//!                 └──► dut.cycle(i)       ──► o_dut ─┴──► returned (drives the loop)
//! ```
//!
//! Where [`first_difference`](super::first_difference) needs the stimulus
//! up front, a closed loop computes each cycle's inputs from the previous
//! outputs, so the comparison has to ride inside the loop: put a
//! `LockStep` where the core goes.
//!
//! # Rules
//! * The device under test drives: `cycle` returns the **dut's** outputs,
//!   so the loop is the one the DUT closes; the reference only watches.
//! * Both cores see every cycle, also after a difference; only the first
//!   difference is kept (cycle = 0-based index of the `cycle` call, signal
//!   = the first differing port in [`CoreOut::PORTS`]
//!   order, `a` = the reference, `b` = the DUT).
//! * `advance` is the trait's default (one cycle): both cores must see
//!   every cycle to be compared.
//! * `backend()` and `probe()` are the DUT's.

use super::Difference;
use jcservo_model::core::{CoreIn, CoreOut, CoreProbe};
use jcservo_model::cycle::CoreCycle;

/// A reference core and a device under test in lock step (see the [module
/// docs](self)).
#[derive(Debug)]
pub struct LockStep<R: CoreCycle, D: CoreCycle> {
    reference: R,
    dut: D,
    cycles: u64,
    first: Option<Difference>,
}

impl<R: CoreCycle, D: CoreCycle> LockStep<R, D> {
    /// `dut` checked against `reference` on every cycle.
    pub fn new(reference: R, dut: D) -> Self {
        LockStep {
            reference,
            dut,
            cycles: 0,
            first: None,
        }
    }

    /// The first difference seen, if any.
    pub fn difference(&self) -> Option<&Difference> {
        self.first.as_ref()
    }

    /// Cycles compared so far.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    /// The reference core.
    pub fn reference(&self) -> &R {
        &self.reference
    }

    /// The device under test.
    pub fn dut(&self) -> &D {
        &self.dut
    }

    /// The device under test, mutably (e.g. to switch its trace).
    pub fn dut_mut(&mut self) -> &mut D {
        &mut self.dut
    }

    /// The two cores, reference first.
    pub fn into_parts(self) -> (R, D) {
        (self.reference, self.dut)
    }
}

impl<R: CoreCycle, D: CoreCycle> CoreCycle for LockStep<R, D> {
    fn cycle(&mut self, i: &CoreIn) -> CoreOut {
        let a = self.reference.cycle(i);
        let b = self.dut.cycle(i);
        if a != b && self.first.is_none() {
            self.first = Difference::between(
                self.cycles,
                self.reference.backend(),
                &a,
                self.dut.backend(),
                &b,
            );
        }
        self.cycles += 1;
        b
    }

    fn backend(&self) -> &'static str {
        self.dut.backend()
    }

    fn probe(&self) -> Option<&CoreProbe> {
        self.dut.probe()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::live::first_difference;
    use jcservo_model::config::CoreConfig;
    use jcservo_model::core::JcservoCore;

    /// The model with `dac_sdin` inverted from cycle `from` on.
    struct Flip {
        core: JcservoCore,
        n: u64,
        from: u64,
    }

    impl CoreCycle for Flip {
        fn cycle(&mut self, i: &CoreIn) -> CoreOut {
            let mut o = self.core.step(i);
            if self.n >= self.from {
                o.dac_sdin = !o.dac_sdin;
            }
            self.n += 1;
            o
        }
        fn backend(&self) -> &'static str {
            "flip"
        }
    }

    fn stim(n: u32) -> Vec<CoreIn> {
        (0..n)
            .map(|k| CoreIn {
                rst: k < 3,
                emif_ed_in: k,
                ..CoreIn::default()
            })
            .collect()
    }

    fn model() -> JcservoCore {
        JcservoCore::new(&CoreConfig::default()).unwrap()
    }

    #[test]
    fn equal_cores_agree_and_the_dut_drives() {
        let mut ls = LockStep::new(model(), model());
        let mut alone = model();
        for i in stim(2_000) {
            assert_eq!(ls.cycle(&i), alone.step(&i));
        }
        assert_eq!((ls.difference(), ls.cycles()), (None, 2_000));
        assert_eq!(ls.backend(), "model");
        assert!(ls.probe().is_some(), "the dut's probe");
    }

    /// The kept difference is the one `first_difference` finds on the same
    /// stimulus (an independent comparison), and the DUT's outputs are
    /// returned also after it.
    #[test]
    fn first_difference_matches_the_offline_comparison() {
        let s = stim(5_000);
        let flip = |from| Flip {
            core: model(),
            n: 0,
            from,
        };
        let want = first_difference(&mut model(), &mut flip(1234), s.iter().copied()).unwrap();
        let mut ls = LockStep::new(model(), flip(1234));
        let mut dut = flip(1234);
        for i in &s {
            assert_eq!(ls.cycle(i), dut.cycle(i), "returns the dut's outputs");
        }
        let d = ls.difference().unwrap();
        assert_eq!(d, &want);
        assert_eq!((d.cycle, d.signal), (1234, "dac_sdin"));
        assert_eq!((d.a_backend, d.b_backend), ("model", "flip"));
        assert_eq!(d.a ^ d.b, 1);
        assert_eq!(ls.cycles(), 5_000, "both ran on after the difference");
        assert_eq!(ls.backend(), "flip");
        assert!(ls.probe().is_none());
    }
}
