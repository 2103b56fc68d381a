//! The FPGA core's physical surroundings at 90 MHz cycle resolution:
//! the encoder's A/B signals from a continuous angle, an SPI receiver that
//! decodes the DAC frames, and a stepped test rig ([`Dsp`]) that drives the
//! core's EMIF with the co-simulation's bus-functional master
//! ([`EmifMaster`]).
//!
//! Everything here is written from SPEC §2 alone (it is the "outside test
//! bench" of the contract), and drives [`jcservo_model::core::JcservoCore`].
//!
//! ```text
//!   θ(cycle) ──► QuadEncoder ──enc_a/enc_b──►┐
//!                                             │  JcservoCore  ├──dac_*──► DacReceiver ──► frames
//!   Dsp::read / write ──EmifMaster─emif_*───►│               ├──dsp_irq, drv_enable
//! ```

use jcservo_dsp::bus::Bus;
use jcservo_model::config::CoreConfig;
use jcservo_model::core::{CoreIn, CoreOut, JcservoCore};
use jcservo_regs as regs;

use crate::closed_loop::encoder_count;
use crate::cosim::bus::{EmifMaster, EmifRig};
use crate::cosim::config::EmifTiming;

// ---------------------------------------------------------------------------
// Encoder
// ---------------------------------------------------------------------------

/// Ideal ×4 quadrature: count n = floor(θ·2¹⁸/2π); (A, B) follows
/// 00 → 10 → 11 → 01 (A leads B) as n increases (SPEC counting direction).
pub fn quadrature(theta: f64) -> (bool, bool) {
    let n = encoder_count(theta);
    const GRAY: [(bool, bool); 4] = [(false, false), (true, false), (true, true), (false, true)];
    GRAY[n.rem_euclid(4) as usize]
}

// ---------------------------------------------------------------------------
// DAC SPI receiver
// ---------------------------------------------------------------------------

/// One decoded 24-bit DAC frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DacFrame {
    /// Cycle at which `dac_sync_n` rose (frame complete).
    pub cycle: u64,
    /// Command nibble (bits 19:16).
    pub cmd: u8,
    /// Data word (bits 15:0).
    pub data: u16,
    /// The four leading don't-care bits (SPEC: 0).
    pub lead: u8,
}

impl DacFrame {
    /// Output voltage of a write-and-update frame on the ±10 V range.
    pub fn volts(&self) -> f64 {
        (f64::from(self.data) - f64::from(regs::DAC_MIDSCALE)) * regs::DAC_LSB_V
    }
}

/// An SPI slave like the AD5761R: samples SDIN on SCLK falling edges while
/// SYNC is low; a frame is exactly 24 bits. Protocol violations are recorded.
#[derive(Clone, Debug, Default)]
pub struct DacReceiver {
    last_sclk: bool,
    last_sync_n: bool,
    started: bool,
    bits: u32,
    nbits: u32,
    /// Complete frames in order.
    pub frames: Vec<DacFrame>,
    /// Protocol violations (frames longer than 24 bits, SCLK low at SYNC
    /// edges).
    pub errors: Vec<String>,
    /// Frames whose SYNC rose before their 24th falling SCLK edge: the
    /// AD5761R ignores them (the core aborts a data frame when the drive
    /// disarms, SPEC §2.1).
    pub aborted: u64,
}

impl DacReceiver {
    /// Observes one cycle of the core's DAC pins.
    #[inline]
    pub fn observe(&mut self, cycle: u64, o: &CoreOut) {
        // unchanged SCLK and SYNC: no edge, nothing to record
        if self.started && o.dac_sclk == self.last_sclk && o.dac_sync_n == self.last_sync_n {
            return;
        }
        if !self.started {
            self.started = true;
            self.last_sclk = o.dac_sclk;
            self.last_sync_n = o.dac_sync_n;
            return;
        }
        if self.last_sync_n && !o.dac_sync_n {
            self.bits = 0;
            self.nbits = 0;
            if !o.dac_sclk {
                self.errors
                    .push(format!("cycle {cycle}: SYNC fell with SCLK low"));
            }
        }
        if !o.dac_sync_n && self.last_sclk && !o.dac_sclk {
            self.bits = (self.bits << 1) | o.dac_sdin as u32;
            self.nbits += 1;
        }
        if !self.last_sync_n && o.dac_sync_n {
            if self.nbits == regs::DAC_FRAME_BITS {
                self.frames.push(DacFrame {
                    cycle,
                    cmd: ((self.bits >> 16) & 0xF) as u8,
                    data: (self.bits & 0xFFFF) as u16,
                    lead: (self.bits >> 20) as u8,
                });
            } else if self.nbits < regs::DAC_FRAME_BITS {
                self.aborted += 1;
            } else {
                self.errors
                    .push(format!("cycle {cycle}: frame of {} bits", self.nbits));
            }
        }
        self.last_sclk = o.dac_sclk;
        self.last_sync_n = o.dac_sync_n;
    }
}

// ---------------------------------------------------------------------------
// Bus-functional DSP
// ---------------------------------------------------------------------------

/// The rig's read: the strobes low together for 5 cycles (SPEC: held ≥ 4),
/// the data latched in the last, then one cycle with the strobe released.
pub const READ: EmifTiming = EmifTiming {
    setup: 0,
    strobe: 5,
    hold: 1,
};
/// The rig's write: address and data set up one cycle, `emif_awe_n` low
/// for 2, then released for 2.
pub const WRITE: EmifTiming = EmifTiming {
    setup: 1,
    strobe: 2,
    hold: 2,
};

/// The read strobe cycle (1-based) from which the core must drive the
/// read data (SPEC).
const READ_DRIVEN_FROM: u32 = 3;

/// A per-cycle observer: (absolute cycle, inputs, outputs, core).
pub type CycleHook = Box<dyn FnMut(u64, &CoreIn, &CoreOut, &JcservoCore)>;

/// The core, its encoder input and DAC receiver, driven cycle by cycle by
/// a bus-functional C6713.
pub struct Dsp<F: FnMut(u64) -> f64> {
    /// The core under test.
    pub core: JcservoCore,
    /// Angle (rad) as a function of the absolute cycle number.
    pub theta: F,
    /// Decoded DAC frames.
    pub dac: DacReceiver,
    /// Absolute cycle number of the next step.
    pub cycle: u64,
    /// Outputs of the last cycle.
    pub last: CoreOut,
    /// Absolute cycles at which `dsp_irq` rose.
    pub irqs: Vec<u64>,
    /// Raw encoder override: `Some((a, b))` replaces the angle's quadrature.
    pub force_ab: Option<(bool, bool)>,
    /// Optional per-cycle observer (for traces).
    pub on_cycle: Option<CycleHook>,
    /// Cycles the read strobe has been low so far.
    read_strobe: u32,
}

impl<F: FnMut(u64) -> f64> Dsp<F> {
    /// A core built from `cfg`, held in reset for `reset_cycles` (≥ 1),
    /// then idle until its power-on reset is over (SPEC §2.1: 16 cycles).
    pub fn new(cfg: &CoreConfig, theta: F, reset_cycles: u32) -> Self {
        let mut d = Dsp {
            core: JcservoCore::new(cfg).expect("valid config"),
            theta,
            dac: DacReceiver::default(),
            cycle: 0,
            last: CoreOut::default(),
            irqs: Vec::new(),
            force_ab: None,
            on_cycle: None,
            read_strobe: 0,
        };
        for _ in 0..reset_cycles.max(1) {
            d.step(CoreIn {
                rst: true,
                ..CoreIn::default()
            });
        }
        while d.cycle < u64::from(jcservo_model::regs::POR_CYCLES) {
            d.step(CoreIn::default());
        }
        d
    }

    /// One cycle with the given bus/reset inputs; encoder from θ.
    pub fn step(&mut self, mut i: CoreIn) -> CoreOut {
        let (a, b) = self
            .force_ab
            .unwrap_or_else(|| quadrature((self.theta)(self.cycle)));
        i.enc_a = a;
        i.enc_b = b;
        let o = self.core.step(&i);
        if o.dsp_irq && !self.last.dsp_irq {
            self.irqs.push(self.cycle);
        }
        self.dac.observe(self.cycle, &o);
        if let Some(f) = self.on_cycle.as_mut() {
            f(self.cycle, &i, &o, &self.core);
        }
        self.last = o;
        self.cycle += 1;
        o
    }

    /// `n` idle bus cycles.
    pub fn idle(&mut self, n: u64) {
        for _ in 0..n {
            self.step(CoreIn::default());
        }
    }

    /// Idles until `dsp_irq` rises (at most `limit` cycles); returns its cycle.
    pub fn wait_irq(&mut self, limit: u64) -> Option<u64> {
        let n = self.irqs.len();
        for _ in 0..limit {
            self.idle(1);
            if self.irqs.len() > n {
                return self.irqs.last().copied();
            }
        }
        None
    }

    /// An EMIF read ([`READ`]). Panics if the core does not drive
    /// `emif_ed_oe` from the 3rd strobe cycle on (SPEC).
    pub fn read(&mut self, addr: u8) -> u32 {
        EmifMaster::new(self, READ, WRITE).read(addr)
    }

    /// An EMIF write ([`WRITE`]).
    pub fn write(&mut self, addr: u8, data: u32) {
        EmifMaster::new(self, READ, WRITE).write(addr, data);
    }
}

/// One cycle per call; checks the read data's drive cycle by cycle.
impl<F: FnMut(u64) -> f64> EmifRig for Dsp<F> {
    fn cycle(&self) -> u64 {
        self.cycle
    }

    fn advance(&mut self, i: CoreIn, _max: u64) -> (u64, CoreOut) {
        let strobe = !i.emif_ce_n && !i.emif_aoe_n && !i.emif_are_n;
        self.read_strobe = if strobe { self.read_strobe + 1 } else { 0 };
        let o = self.step(i);
        if self.read_strobe >= READ_DRIVEN_FROM {
            assert!(
                o.emif_ed_oe,
                "read of {:#x}: emif_ed_oe low in strobe cycle {}",
                i.emif_ea, self.read_strobe
            );
        }
        (1, o)
    }

    fn bus_error(&mut self, e: String) {
        panic!("{e}");
    }
}
