//! One whole EMIF read access in one call ([`JcservoCore::read_access`]).
//!
//! A read is three phases of held bus inputs (address, strobe, hold). In
//! them the register bank only samples the pins and loads its read data
//! (it [`settles`](crate::emif::EmifRegs::settles): no write commits, no
//! pulse), which changes `emif_ed_*` alone — outputs no other block sees.
//! So when every other block is at rest for the whole access (its next
//! event with this cycle's inputs lies beyond it: those inputs stay
//! constant, the bank's registers they see do not move), the access is
//! the bank stepped through its phases (at most two cycles each to its
//! fixed point) and one jump of the others over all of it:
//!
//! ```text
//!  phases    setup ─┬─ strobe (ARE low) ─┬─ hold
//!  bank      steps  │  steps   outputs ◄─┘  steps      (the master latches in the strobe's last cycle)
//!  others    ────────────── jump(setup + strobe + hold) ──────────────
//! ```
//!
//! The state after it is bit-identical to stepping every cycle (the probe
//! aside: the call is for a core that keeps none).

use super::{CoreIn, CoreOut, JcservoCore};
use crate::emif::{EmifRegsIn, EmifRegsOut};

/// The phase lengths of one EMIF read access, cycles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadPhases {
    /// Address phase: CE and AOE low, ARE high.
    pub setup: u64,
    /// Strobe phase: ARE low too (at least 1 cycle).
    pub strobe: u64,
    /// Hold phase: as the address phase.
    pub hold: u64,
}

/// What one read access showed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadAccess {
    /// The outputs of the strobe's last cycle (where the master latches).
    pub latched: CoreOut,
    /// The outputs of the access's last cycle.
    pub last: CoreOut,
}

impl JcservoCore {
    /// The read access from this cycle with the address-phase inputs
    /// `base` (CE and AOE low, ARE and AWE high, the encoder pins held
    /// throughout) and the strobe phase's (`base` with ARE low), run in
    /// one call where the core can prove it (module docs): no probe kept
    /// ([`set_probe`](Self::set_probe)), no reset, every block but the
    /// register bank at rest for all `setup + strobe + hold` cycles and the
    /// bank settling. Otherwise `None`, and nothing ran: the caller runs
    /// the phases itself.
    pub fn read_access(&mut self, base: &CoreIn, p: ReadPhases) -> Option<ReadAccess> {
        let total = p.setup + p.strobe + p.hold;
        if self.probe_on || p.strobe == 0 || !base.emif_awe_n || !base.emif_are_n {
            return None;
        }
        let (ne, ri) = self.next_event_others(base, false)?;
        if total >= ne || !self.regs.settles(&ri) {
            return None;
        }
        let o0 = self.outputs(base);
        let strobe = EmifRegsIn {
            emif_are_n: false,
            ..ri
        };
        self.bank_phase(&ri, p.setup);
        let r = self.bank_phase(&strobe, p.strobe).expect("a strobe cycle");
        let end = self.bank_phase(&ri, p.hold).unwrap_or(r);
        self.jump(base, total, false);
        let with = |r: EmifRegsOut| CoreOut {
            emif_ed_out: r.emif_ed_out,
            emif_ed_oe: r.emif_ed_oe,
            ..o0
        };
        Some(ReadAccess {
            latched: with(r),
            last: with(end),
        })
    }

    /// `len` cycles of the register bank alone with `ri` held (it settles:
    /// the first edge clears every pulse and no write can start, so it
    /// settles in the later phases too); its outputs in the last of them
    /// (`None` for none). At its fixed point the rest repeat that cycle.
    fn bank_phase(&mut self, ri: &EmifRegsIn, len: u64) -> Option<EmifRegsOut> {
        debug_assert!(len == 0 || self.regs.settles(ri));
        let mut out = None;
        for _ in 0..len {
            if self.regs.next_event(ri) != 1 {
                return Some(self.regs.outputs());
            }
            out = Some(self.regs.step(ri));
        }
        out
    }
}
