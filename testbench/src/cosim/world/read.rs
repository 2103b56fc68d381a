//! The [`EmifRig`] side of the [`World`]: bus phases as runs of the rig,
//! and a whole read access as one core call when nothing else happens
//! during it ([`World::read_access`](EmifRig::read_access)).
//!
//! ```text
//!  phases:  setup ── strobe ── hold      3 runs (the master's default)
//!  fused:   ───────── one call ───────   no rig event inside, no output the rig reacts to,
//!                                        the core proves it (CoreCycle::read_access)
//! ```
//!
//! The fused access does what the three runs would: the receiver, the
//! driver and the interrupt see the access's first cycle (the outputs but
//! `emif_ed_*` are constant over it), the disturbance sub-steps skipped
//! without a disturbance are booked per phase, and the master latches the
//! strobe's last cycle.

use jcservo_model::core::{CoreIn, CoreOut, ReadPhases};
use jcservo_model::cycle::CoreCycle;

use super::super::bus::EmifRig;
use super::super::config::EmifTiming;
use super::World;

impl<C: CoreCycle> EmifRig for World<C> {
    fn cycle(&self) -> u64 {
        self.cycle
    }

    fn advance(&mut self, i: CoreIn, max: u64) -> (u64, CoreOut) {
        World::advance(self, i, max)
    }

    fn bus_error(&mut self, e: String) {
        self.bus_errors.push(e);
    }

    fn read_access(&mut self, base: CoreIn, t: EmifTiming) -> Option<CoreOut> {
        let c = self.cycle;
        let p = ReadPhases {
            setup: u64::from(t.setup),
            strobe: u64::from(t.strobe),
            hold: u64::from(t.hold),
        };
        let total = p.setup + p.strobe + p.hold;
        // only where nothing looks at single cycles, and with no own step
        // of the rig due now (a run would take it first)
        if !self.fast
            || self.probe_on
            || self.hook.is_some()
            || self.frame.is_some()
            || c >= self.dist.next()
            || self.out.settling()
        {
            return None;
        }
        let pins = self.motion.pins(c);
        let mut i = base;
        (i.enc_a, i.enc_b, i.enc_z, i.probe) = (pins.a, pins.b, pins.z, pins.probe);
        self.edges.observe(c, (i.enc_a, i.enc_b));
        if self.next_event() < c + total || self.core.dac_frame_start().is_some() {
            return None;
        }
        let o = self.core.outputs(&i)?;
        if self.reacts_to(&o) {
            return None;
        }
        let a = self.core.read_access(&i, p)?;
        self.core_calls += 1;
        self.receive(c, total, &i, &a.last, None);
        self.react(c, &i, &a.last);
        let mut end = c;
        for len in [p.setup, p.strobe, p.hold] {
            end += len;
            if len > 1 {
                self.dist.skip_to(end);
            }
        }
        self.last = a.last;
        self.cycle += total;
        Some(a.latched)
    }
}
