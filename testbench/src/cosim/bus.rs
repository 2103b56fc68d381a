//! The bus-functional C6713 EMIF master ([`EmifMaster`]): the firmware's
//! [`Bus`] on the core's pins, one access as three phases of held inputs.
//! It drives any rig that runs the core with held inputs ([`EmifRig`]):
//! the co-simulation's [`World`](super::world::World) and the stepped test rig
//! [`crate::fpga::Dsp`].
//!
//! ```text
//!  read   CE,AOE low, EA ─ setup ─┬─ ARE low ─ strobe ─┬─ hold ─┐   data latched in the
//!                                 │                    │        │   last strobe cycle
//!  write  CE low, EA, ED ─ setup ─┴─ AWE low ─ strobe ─┴─ hold ─┘
//! ```
//!
//! In the `World` each phase is run with
//! [`World::advance`](super::world::World::advance): per cycle without
//! fast-forward, else in runs of cycles with unchanged outputs (the
//! register bank steps the cycles in which it samples a strobe edge and
//! rests while the strobe is held). The outputs of a run are those of its
//! last cycle too, so a read latches the data and checks `emif_ed_oe` in
//! the last strobe cycle either way. A write records a bus error when the
//! core still drives the data pins (`emif_ed_oe`) in its first cycle.
//! A rig that can prove a whole read needs no phase of its own runs it in
//! one call instead ([`EmifRig::read_access`]; same cycles, same data).

use jcservo_dsp::bus::Bus;
use jcservo_dsp::emif::EmifCycles;
use jcservo_model::core::{CoreIn, CoreOut};

use super::config::EmifTiming;

/// A rig the master drives: the core's bus inputs held for a number of
/// cycles.
pub trait EmifRig {
    /// The next cycle to run.
    fn cycle(&self) -> u64;
    /// Up to `max` (≥ 1) cycles with the bus inputs `i` held: the cycles
    /// run and the outputs of the last.
    fn advance(&mut self, i: CoreIn, max: u64) -> (u64, CoreOut);
    /// A read latched data the core did not drive (`emif_ed_oe` low).
    fn bus_error(&mut self, e: String);
    /// A whole read access with the address-phase inputs `base` and the
    /// shape `t`, run at once where the rig can (the co-simulation's
    /// [`World`](super::world::World) when nothing else happens during
    /// it): the outputs of the strobe's last cycle. `None` (the default):
    /// nothing ran, the master runs the three phases.
    fn read_access(&mut self, base: CoreIn, t: EmifTiming) -> Option<CoreOut> {
        let _ = (base, t);
        None
    }
}

/// One completed EMIF access.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BusOp {
    /// Cycle the access started.
    pub cycle: u64,
    /// Write?
    pub write: bool,
    /// Word address.
    pub addr: u8,
    /// Value read or written.
    pub value: u32,
}

/// The bus-functional EMIF master: the firmware's [`Bus`] on the core's pins.
pub struct EmifMaster<'a, P: EmifRig> {
    rig: &'a mut P,
    read: EmifTiming,
    write: EmifTiming,
    log: Option<Vec<BusOp>>,
}

impl<'a, P: EmifRig> EmifMaster<'a, P> {
    /// A master on `rig` with the read and write shapes; it keeps no log.
    pub fn new(rig: &'a mut P, read: EmifTiming, write: EmifTiming) -> Self {
        Self {
            rig,
            read,
            write,
            log: None,
        }
    }

    /// The same master, recording every access from now on
    /// ([`take_log`](Self::take_log)).
    pub fn logged(self) -> Self {
        Self {
            log: Some(Vec::new()),
            ..self
        }
    }

    /// The rig.
    pub fn rig(&self) -> &P {
        self.rig
    }

    /// The rig, to run it between accesses.
    pub fn rig_mut(&mut self) -> &mut P {
        self.rig
    }

    /// The accesses recorded, in bus order (empty unless [`logged`](Self::logged)).
    pub fn take_log(&mut self) -> Vec<BusOp> {
        self.log.take().unwrap_or_default()
    }

    fn record(&mut self, op: BusOp) {
        if let Some(l) = self.log.as_mut() {
            l.push(op);
        }
    }
}

impl<P: EmifRig> EmifMaster<'_, P> {
    /// The read and write shapes of the next accesses.
    pub fn shapes(&self) -> (EmifTiming, EmifTiming) {
        (self.read, self.write)
    }
}

/// The master's shapes for a CExCTL word: what the EMIF does with it (a
/// setup or strobe of 0 lasts 1 cycle; the turnaround follows a read's
/// hold).
pub fn shapes_of_cectl(w: u32) -> (EmifTiming, EmifTiming) {
    let c = EmifCycles::from_cectl(w);
    let read = EmifTiming {
        setup: c.read_setup.max(1),
        strobe: c.read_strobe.max(1),
        hold: c.read_hold + c.turnaround,
    };
    let write = EmifTiming {
        setup: c.write_setup.max(1),
        strobe: c.write_strobe.max(1),
        hold: c.write_hold,
    };
    (read, write)
}

impl<P: EmifRig> Bus for EmifMaster<'_, P> {
    fn set_cectl(&mut self, cectl: u32) {
        (self.read, self.write) = shapes_of_cectl(cectl);
    }

    fn read(&mut self, addr: u8) -> u32 {
        let t = self.read;
        let start = self.rig.cycle();
        let base = CoreIn {
            emif_ce_n: false,
            emif_aoe_n: false,
            emif_ea: addr,
            ..CoreIn::default()
        };
        let latched = match self.rig.read_access(base, t) {
            Some(o) => Some(o),
            None => read_phases(self.rig, base, t),
        };
        let mut val = 0;
        if let Some(o) = latched {
            if !o.emif_ed_oe {
                let c = start + u64::from(t.setup + t.strobe) - 1;
                self.rig.bus_error(format!(
                    "cycle {c}: read of {addr:#04x}: emif_ed_oe low when the DSP latched the data"
                ));
            }
            val = o.emif_ed_out;
        }
        self.record(BusOp {
            cycle: start,
            write: false,
            addr,
            value: val,
        });
        val
    }

    fn write(&mut self, addr: u8, value: u32) {
        let t = self.write;
        let start = self.rig.cycle();
        let base = CoreIn {
            emif_ce_n: false,
            emif_ea: addr,
            emif_ed_in: value,
            ..CoreIn::default()
        };
        // the DSP drives the data pins from the access's first cycle: the
        // FPGA must have released them by then (the last read's hold)
        let strobe = CoreIn {
            emif_awe_n: false,
            ..base
        };
        let first = if t.setup > 0 { base } else { strobe };
        if let Some(o) = hold(self.rig, first, 1) {
            if o.emif_ed_oe {
                self.rig.bus_error(format!(
                    "cycle {start}: write to {addr:#04x}: the FPGA still drives emif_ed                      (emif_ed_oe high) in the write's first cycle: the read hold before it is too short"
                ));
            }
        }
        if t.setup > 0 {
            hold(self.rig, base, t.setup - 1);
            hold(self.rig, strobe, t.strobe);
        } else {
            hold(self.rig, strobe, t.strobe.saturating_sub(1));
        }
        hold(self.rig, base, t.hold);
        self.record(BusOp {
            cycle: start,
            write: true,
            addr,
            value,
        });
    }
}

/// A read access as its three phases from the address-phase inputs
/// `base`: the outputs of the strobe's last cycle (`None` without one).
fn read_phases<P: EmifRig>(rig: &mut P, base: CoreIn, t: EmifTiming) -> Option<CoreOut> {
    hold(rig, base, t.setup);
    let strobe = CoreIn {
        emif_are_n: false,
        ..base
    };
    let o = hold(rig, strobe, t.strobe);
    hold(rig, base, t.hold);
    o
}

/// `cycles` cycles with the bus inputs `i` held; the outputs of the last
/// one (`None` for 0 cycles).
fn hold<P: EmifRig>(rig: &mut P, i: CoreIn, cycles: u32) -> Option<CoreOut> {
    let end = rig.cycle() + u64::from(cycles);
    let mut o = None;
    while rig.cycle() < end {
        o = Some(rig.advance(i, end - rig.cycle()).1);
    }
    o
}
