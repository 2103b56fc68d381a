//! The FPGA core's physical surroundings at 90 MHz cycle resolution:
//! the encoder's A/B signals from a continuous angle, a bus-functional C6713
//! EMIF master, and an SPI receiver that decodes the DAC frames.
//!
//! Everything here is written from SPEC §2 alone (it is the "outside test
//! bench" of the contract), and drives [`jcservo_model::core::JcservoCore`].
//!
//! ```text
//!   θ(cycle) ──► QuadEncoder ──enc_a/enc_b──►┐
//!                                             │  JcservoCore  ├──dac_*──► DacReceiver ──► frames
//!   Dsp::read / write ──emif_* strobes──────►│               ├──dsp_irq, drv_enable
//! ```

use std::f64::consts::TAU;

use jcservo_model::config::{CoreConfig, COUNTS_PER_REV};
use jcservo_model::core::{CoreIn, CoreOut, JcservoCore};
use jcservo_regs as regs;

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

/// floor(θ·2¹⁸/2π), the count an ideal encoder shows at angle θ (rad).
pub fn encoder_count(theta: f64) -> i64 {
    (theta * COUNTS_PER_REV as f64 / TAU).floor() as i64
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
    /// Protocol violations (frame length, SCLK low at SYNC edges).
    pub errors: Vec<String>,
}

impl DacReceiver {
    /// Observes one cycle of the core's DAC pins.
    pub fn observe(&mut self, cycle: u64, o: &CoreOut) {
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

/// Read strobe length in cycles (SPEC: held ≥ 4).
pub const READ_STROBE: u32 = 5;
/// Cycle of the strobe (1-based) at which the DSP latches read data.
pub const READ_LATCH: u32 = 4;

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
}

impl<F: FnMut(u64) -> f64> Dsp<F> {
    /// A core built from `cfg`, held in reset for `reset_cycles` (≥ 1).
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
        };
        for _ in 0..reset_cycles.max(1) {
            d.step(CoreIn {
                rst: true,
                ..CoreIn::default()
            });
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

    /// An EMIF read: strobes low for [`READ_STROBE`] cycles, data latched
    /// in cycle [`READ_LATCH`]; one hold cycle after. Panics if the core
    /// does not drive `emif_ed_oe` from the 3rd strobe cycle on (SPEC).
    pub fn read(&mut self, addr: u8) -> u32 {
        let strobe = CoreIn {
            emif_ce_n: false,
            emif_aoe_n: false,
            emif_are_n: false,
            emif_ea: addr,
            ..CoreIn::default()
        };
        let mut val = None;
        for k in 1..=READ_STROBE {
            let o = self.step(strobe);
            if k >= 3 {
                assert!(
                    o.emif_ed_oe,
                    "read of {addr:#x}: emif_ed_oe low in strobe cycle {k}"
                );
            }
            if k == READ_LATCH {
                val = Some(o.emif_ed_out);
            }
        }
        self.idle(1);
        val.expect("latched")
    }

    /// An EMIF write: address/data set up, `emif_awe_n` low for 2 cycles,
    /// then released with one hold cycle.
    pub fn write(&mut self, addr: u8, data: u32) {
        let setup = CoreIn {
            emif_ce_n: false,
            emif_ea: addr,
            emif_ed_in: data,
            ..CoreIn::default()
        };
        self.step(setup);
        for _ in 0..2 {
            self.step(CoreIn {
                emif_awe_n: false,
                ..setup
            });
        }
        self.step(setup);
        self.idle(1);
    }
}
