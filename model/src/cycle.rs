//! One clock cycle of `jcservo_core`, behind a trait.
//!
//! Everything that drives the core cycle by cycle — the closed loops, the
//! bus-functional DSP, the equivalence tests — can take a [`CoreCycle`]
//! instead of the model itself, so the same stimulus runs on the model or
//! on an HDL simulator (Verilator, Icarus, GHDL) without change:
//!
//! ```text
//!   stimulus ──CoreIn──►  dyn CoreCycle  ──CoreOut──► checks, traces
//!                        ├ JcservoCore ("model", probe: Some)
//!                        └ simulator    ("verilator", ..., probe: None)
//! ```
//!
//! The contract is the model's step convention: [`CoreCycle::cycle`]
//! returns the outputs during the cycle for inputs `i` (a function of the
//! registers and `i`), then advances every register by one rising edge.
//! [`CoreCycle::advance`] is the fast-forward: `n` cycles with `i` held,
//! all with the same outputs (one cycle by default; the model jumps), and
//! [`CoreCycle::outputs`] tells a cycle's outputs before it runs (what a
//! closed loop reacting to outputs needs to choose how far to advance).

use crate::core::{CoreIn, CoreOut, CoreProbe, JcservoCore, ReadAccess, ReadPhases, ReadsPlan};
use crate::dac::DacFrameTx;

/// One clock cycle of a `jcservo_core` implementation (the model, or an HDL simulator).
pub trait CoreCycle {
    /// Outputs during this cycle for inputs `i`, then one rising clock edge.
    fn cycle(&mut self, i: &CoreIn) -> CoreOut;
    /// Runs `n` cycles with `i` held, `1 ≤ n ≤ max_cycles`, all showing the
    /// returned outputs (the contract of [`JcservoCore::advance`]). The
    /// default steps one cycle, so HDL backends work unchanged; the model
    /// jumps. Panics with `"advance: max_cycles must be at least 1, got 0"`
    /// for `max_cycles = 0`.
    fn advance(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        assert!(
            max_cycles >= 1,
            "advance: max_cycles must be at least 1, got {max_cycles}"
        );
        (1, self.cycle(i))
    }
    /// The outputs [`cycle`](CoreCycle::cycle) would return this cycle
    /// for `i`, without running it, where the backend can tell (the model:
    /// [`JcservoCore::outputs`]); `None` by default. A closed loop uses it
    /// to decide, before a run, whether the run's first cycle shows an
    /// output it must react to at once.
    fn outputs(&self, i: &CoreIn) -> Option<CoreOut> {
        let _ = i;
        None
    }
    /// [`advance`](CoreCycle::advance) at transaction level for the DAC
    /// ([`JcservoCore::advance_frames`]: SCLK/SDIN changes while SYNC is
    /// low are not events). Only for a caller that took the frame from
    /// [`dac_frame_start`](CoreCycle::dac_frame_start); the default is
    /// `advance`, which is always right.
    fn advance_frames(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        self.advance(i, max_cycles)
    }
    /// [`advance`](CoreCycle::advance) with the read-data exemption
    /// ([`JcservoCore::advance_reads`]: `emif_ed_out` / `emif_ed_oe` may
    /// change inside the run, the returned outputs are the last cycle's).
    /// Only for a caller that looks at the EMIF data pins in the last cycle
    /// of a run alone (a bus master latching read data); the default is
    /// `advance`, which is always right.
    fn advance_reads(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        self.advance(i, max_cycles)
    }
    /// What [`advance_reads`](CoreCycle::advance_reads) would find before
    /// running, where the backend can tell ([`JcservoCore::plan_reads`]);
    /// `None` by default. With it a caller learns the run's length
    /// ([`ReadsPlan::cycles`]) and then runs it
    /// ([`advance_reads_planned`](CoreCycle::advance_reads_planned))
    /// without the backend finding it twice.
    fn plan_reads(&self, i: &CoreIn) -> Option<ReadsPlan> {
        let _ = i;
        None
    }
    /// [`plan_reads`](CoreCycle::plan_reads) for a run that may go on
    /// through the core's internal events that change no output
    /// ([`JcservoCore::plan_counts`]: the encoder's counts, for a core
    /// that keeps no probe); by default `plan_reads`.
    fn plan_counts(&self, i: &CoreIn) -> Option<ReadsPlan> {
        self.plan_reads(i)
    }
    /// [`advance_reads`](CoreCycle::advance_reads) with the plan
    /// [`plan_reads`](CoreCycle::plan_reads) or
    /// [`plan_counts`](CoreCycle::plan_counts) gave in this state for the
    /// same `i`; by default `advance_reads`.
    fn advance_reads_planned(
        &mut self,
        i: &CoreIn,
        max_cycles: u64,
        plan: Option<ReadsPlan>,
    ) -> (u64, CoreOut) {
        let _ = plan;
        self.advance_reads(i, max_cycles)
    }
    /// The DAC frame whose first cycle this is, where the backend can tell
    /// ([`JcservoCore::dac_frame_start`]); `None` by default.
    fn dac_frame_start(&self) -> Option<DacFrameTx> {
        None
    }
    /// One whole EMIF read access in one call where the backend can prove
    /// it ([`JcservoCore::read_access`]); `None` (nothing run) by default.
    /// Only for a caller that needs no probe and looks at the EMIF data
    /// pins in the strobe's last cycle alone.
    fn read_access(&mut self, base: &CoreIn, phases: ReadPhases) -> Option<ReadAccess> {
        let _ = (base, phases);
        None
    }
    /// Short backend name for messages: "model", "verilator", ...
    fn backend(&self) -> &'static str;
    /// Internal signals of the last cycle, where the backend has them.
    fn probe(&self) -> Option<&CoreProbe> {
        None
    }
    /// Asks the backend to keep [`probe`](CoreCycle::probe) (`true`) or
    /// lets it drop the internals for speed (`false`; the model:
    /// [`JcservoCore::set_probe`]). A no-op by default.
    fn set_probe(&mut self, on: bool) {
        let _ = on;
    }
}

impl CoreCycle for JcservoCore {
    fn cycle(&mut self, i: &CoreIn) -> CoreOut {
        self.step(i)
    }

    fn advance(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        JcservoCore::advance(self, i, max_cycles)
    }

    fn outputs(&self, i: &CoreIn) -> Option<CoreOut> {
        Some(JcservoCore::outputs(self, i))
    }

    fn advance_frames(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        JcservoCore::advance_frames(self, i, max_cycles)
    }

    fn advance_reads(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        JcservoCore::advance_reads(self, i, max_cycles)
    }

    fn plan_reads(&self, i: &CoreIn) -> Option<ReadsPlan> {
        JcservoCore::plan_reads(self, i)
    }
    fn plan_counts(&self, i: &CoreIn) -> Option<ReadsPlan> {
        JcservoCore::plan_counts(self, i)
    }

    fn advance_reads_planned(
        &mut self,
        i: &CoreIn,
        max_cycles: u64,
        plan: Option<ReadsPlan>,
    ) -> (u64, CoreOut) {
        JcservoCore::advance_reads_planned(self, i, max_cycles, plan)
    }

    fn dac_frame_start(&self) -> Option<DacFrameTx> {
        JcservoCore::dac_frame_start(self)
    }

    fn read_access(&mut self, base: &CoreIn, phases: ReadPhases) -> Option<ReadAccess> {
        JcservoCore::read_access(self, base, phases)
    }

    fn backend(&self) -> &'static str {
        "model"
    }

    fn probe(&self) -> Option<&CoreProbe> {
        self.probe_kept().then(|| JcservoCore::probe(self))
    }

    fn set_probe(&mut self, on: bool) {
        JcservoCore::set_probe(self, on);
    }
}

/// The forwarding impl of [`CoreCycle`] for a pointer to a core: every
/// method, so that no wrapper falls back to a trait default (a borrowed core
/// once lacked `outputs` and so lost fast-forward).
macro_rules! forward_core_cycle {
    ($(#[$doc:meta])* $ptr:ty) => {
        $(#[$doc])*
        impl<T: CoreCycle + ?Sized> CoreCycle for $ptr {
            fn cycle(&mut self, i: &CoreIn) -> CoreOut {
                (**self).cycle(i)
            }

            fn advance(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
                (**self).advance(i, max_cycles)
            }

            fn outputs(&self, i: &CoreIn) -> Option<CoreOut> {
                (**self).outputs(i)
            }

            fn advance_frames(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
                (**self).advance_frames(i, max_cycles)
            }

            fn advance_reads(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
                (**self).advance_reads(i, max_cycles)
            }

            fn plan_reads(&self, i: &CoreIn) -> Option<ReadsPlan> {
                (**self).plan_reads(i)
            }
            fn plan_counts(&self, i: &CoreIn) -> Option<ReadsPlan> {
                (**self).plan_counts(i)
            }

            fn advance_reads_planned(
                &mut self,
                i: &CoreIn,
                max_cycles: u64,
                plan: Option<ReadsPlan>,
            ) -> (u64, CoreOut) {
                (**self).advance_reads_planned(i, max_cycles, plan)
            }

            fn dac_frame_start(&self) -> Option<DacFrameTx> {
                (**self).dac_frame_start()
            }

            fn read_access(&mut self, base: &CoreIn, phases: ReadPhases) -> Option<ReadAccess> {
                (**self).read_access(base, phases)
            }

            fn backend(&self) -> &'static str {
                (**self).backend()
            }

            fn probe(&self) -> Option<&CoreProbe> {
                (**self).probe()
            }

            fn set_probe(&mut self, on: bool) {
                (**self).set_probe(on);
            }
        }
    };
}

forward_core_cycle!(Box<T>);
forward_core_cycle!(
    /// A borrowed core is a core: a loop that takes its core by value can run
    /// on `&mut core`, and the caller keeps the core (its counters, a lock-step
    /// comparison's result) after the loop.
    &mut T
);
