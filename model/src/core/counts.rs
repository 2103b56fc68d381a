//! Runs through the encoder's own events ([`JcservoCore::plan_counts`]).
//!
//! An encoder count changes no output of the core: the position, the
//! count, the edge time and the edge pulse go to the sampler, which takes
//! them only at a capture (its own event), and to no other block. So
//! while every block but the encoder and the register bank is at rest
//! (its next event with this cycle's inputs lies beyond the run), and the
//! bank only settles ([`EmifRegs::settles`](crate::emif::EmifRegs::settles)),
//! the run goes on through the encoder's events: the encoder runs alone
//! ([`Encoder::run_alone`](crate::encoder::Encoder::run_alone)), stepped at
//! each of its events; the bank steps alone with its inputs of the first
//! cycle; the others jump. It stops before a cycle in which the encoder
//! shows what the others see (a qerr, overspeed, index or probe pulse, a
//! latch), and at the others' next event, whose cycle is stepped whole.
//!
//! ```text
//!  A/B change   N+2 cycles   count   pulse    ...   next A/B change (the caller's bound)
//!  plan_reads:  ─ run (jump, step) ─┼─ step ─┼─ run ──┤            3 calls
//!  plan_counts: ─────────── one call ─────────────────┤            encoder stepped alone twice
//! ```
//!
//! The state after it is bit-identical to stepping every cycle; the
//! outputs are those of [`advance_reads`](JcservoCore::advance_reads)
//! (all constant but `emif_ed_*`, returned for the last cycle). For a
//! core that keeps no probe ([`set_probe`](JcservoCore::set_probe)).

use super::{encoder_in, CoreIn, CoreOut, JcservoCore, ReadsPlan};
use crate::emif::EmifRegsIn;

impl JcservoCore {
    /// [`plan_reads`](Self::plan_reads) for a run that may go on through
    /// the encoder's own events (module docs) when the core keeps no
    /// probe: [`advance_reads_planned`](Self::advance_reads_planned) with
    /// it runs at least the cycles [`ReadsPlan::cycles`] says, and up to
    /// the next event of the other blocks. With the probe kept, the plan
    /// of `plan_reads`.
    pub fn plan_counts(&self, i: &CoreIn) -> Option<ReadsPlan> {
        self.plan_with(i, true)
    }

    /// The run of a counts plan: `len` cycles (more than the plan's own
    /// bound, at most `others`, the other blocks' next event), fewer if
    /// the encoder shows what the others see first.
    pub(super) fn run_counts(
        &mut self,
        i: &CoreIn,
        len: u64,
        others: u64,
        ri: EmifRegsIn,
    ) -> (u64, CoreOut) {
        // the others' event is in the run's last cycle: that cycle is stepped
        let whole_last = len == others;
        let alone = if whole_last { len - 1 } else { len };
        let o0 = self.outputs(i);
        let ei = encoder_in(false, i, &self.regs.outputs());
        let n = self.encoder.run_alone(&ei, alone);
        let r = self.bank_alone(&ri, n);
        self.jump_others(n, false);
        if whole_last && n == alone {
            return (len, self.step(i));
        }
        let o = CoreOut {
            emif_ed_out: r.emif_ed_out,
            emif_ed_oe: r.emif_ed_oe,
            ..o0
        };
        (n, o)
    }

    /// `n` cycles of the register bank alone with `ri` held (it settles:
    /// at most two edges to its fixed point); its outputs in the last.
    fn bank_alone(&mut self, ri: &EmifRegsIn, n: u64) -> crate::emif::EmifRegsOut {
        let mut k = 0;
        while k + 1 < n && self.regs.next_event(ri) == 1 {
            self.regs.step(ri);
            k += 1;
        }
        let r = self.regs.outputs();
        if n > 0 && self.regs.next_event(ri) == 1 {
            self.regs.step(ri);
        }
        r
    }
}
