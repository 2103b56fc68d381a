//! `jcservo_core`: the whole FPGA core (SPEC §2), wired from its blocks.
//!
//! ```text
//!  enc_a, enc_b,
//!  enc_z, probe ──► Encoder ──position, count, now, edge_time──► Sampler ──snapshots──┐
//!      ENC_CONFIG ─┘   │ index_pos, probe_pos, index/probe pulses ──► EmifRegs
//!                      │ qerr, overspeed                    │ tick, dsp_irq     │
//!                      ▼                                    ▼                   ▼
//!  emif_* ◄──────► EmifRegs ──out_en, qerr_fault, pulses──► FaultUnit ──status─►(read mux)
//!                      │ dac_code, dac_limit                │ drv_enable
//!                      ▼                                    ▼
//!                  DacControl ──────────────────────► dac_sclk, dac_sync_n, dac_sdin
//! ```
//!
//! Evaluation order inside one cycle follows the combinational paths:
//! the encoder and the sampler depend only on their own registers and on
//! core inputs / registered outputs; `EmifRegs` and `DacControl` outputs are
//! registers only (Moore); `FaultUnit`'s `drv_enable` depends on `out_en`
//! combinationally. STATUS is assembled from registered bits, so there is no
//! combinational loop through the register bank.
//!
//! Fast-forward ([`JcservoCore::advance`]): with the inputs held, the core
//! jumps in closed form to the next cycle in which an output can change; the
//! contract and which blocks still step per cycle are in the docs of
//! `advance`.
//!
//! STATUS = `quad_err`·bit0 | `wdt_trip`·bit1 | DAC busy·bit2 |
//! `overspeed`·bit3 | `fault`·bit4 | `armed`·bit5 | `wr_locked`·bit6 |
//! `index_seen`·bit7 | `probe_seen`·bit8 (`regs::STATUS_*`).
//!
//! The encoder reads ENC_CONFIG from the register bank's registered
//! outputs of the same cycle; the bank takes the encoder's registered
//! INDEX_POS, PROBE_POS and event pulses (SPEC §2.2).
//!
//! **Power-on reset** (SPEC §2.1): the core holds every block in reset for
//! its first [`regs::POR_CYCLES`] = 16 cycles, whatever `rst` does. The
//! internal reset is `rst | !por_done`; `por_done` and the 4-bit
//! `por_cnt` power up 0 (as every register), `por_cnt` counts the cycles
//! and `por_done` rises at the edge that ends cycle 15. In HDL, `rst`
//! undefined (X/U) at the first edges gives an internal reset of 1, so
//! nothing starts on an undefined reset.
//!
//! ```text
//!  cycle     0    1   ...  15   16
//!  por_done  _____________________/‾‾‾‾   internal reset = rst | !por_done
//! ```

use crate::config::{ConfigError, CoreConfig};
use crate::dac::{DacControl, DacControlIn, DacOut};
use crate::emif::{EmifRegs, EmifRegsIn, EmifRegsOut};
use crate::encoder::{Encoder, EncoderIn, EncoderOut};
use crate::fault::{FaultUnit, FaultUnitIn, FaultUnitOut};
use crate::regs;
use crate::sampler::{Sampler, SamplerIn, SamplerOut};
use crate::trace::{SigDef, Val};

mod access;
mod counts;
mod fast;
mod ports;

pub use access::{ReadAccess, ReadPhases};
pub use fast::ReadsPlan;
pub use ports::{CoreIn, CoreOut, Dir, Port, CLOCK, TOP};

// ---------------------------------------------------------------------------
// Ports (SPEC §2 contract): module `ports`
// ---------------------------------------------------------------------------

/// Internal signals of one cycle, for traces and white-box tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CoreProbe {
    /// Encoder block outputs.
    pub encoder: EncoderOut,
    /// Sampler block outputs.
    pub sampler: SamplerOut,
    /// Register bank outputs.
    pub regs: EmifRegsOut,
    /// Fault unit outputs.
    pub fault: FaultUnitOut,
    /// DAC outputs.
    pub dac: DacOut,
    /// STATUS word.
    pub status: u32,
}

// ---------------------------------------------------------------------------
// The core
// ---------------------------------------------------------------------------

/// Cycle-accurate model of `jcservo_core`: [`step`](Self::step) is the
/// bit-exact reference, [`advance`](Self::advance) the event-driven path
/// (fast-forward over cycles in which no output changes, module `fast`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JcservoCore {
    config_word: u32,
    encoder: Encoder,
    sampler: Sampler,
    regs: EmifRegs,
    fault: FaultUnit,
    dac: DacControl,
    probe: CoreProbe,
    probe_on: bool,
    /// Power-on reset: cycles since configuration (0..=15, then frozen).
    por_cnt: u32,
    /// Power-on reset done (the internal reset follows `rst` alone).
    por_done: bool,
}

/// Every block re-checks its own parameters; a validated [`CoreConfig`]
/// satisfies them all, so a failure here is a bug in `CoreConfig::validate`.
const VALIDATED: &str = "CoreConfig::validate admits only parameters every block accepts";

impl JcservoCore {
    /// A core built with `cfg` (validated again here). Power-up state:
    /// every register 0, so the power-on reset holds the first 16 cycles.
    pub fn new(cfg: &CoreConfig) -> Result<JcservoCore, ConfigError> {
        cfg.validate()?;
        Ok(JcservoCore {
            config_word: cfg.config_word(),
            encoder: Encoder::new(cfg.filter_len).expect(VALIDATED),
            sampler: Sampler::new(
                cfg.sample_div,
                cfg.irq_cycles,
                cfg.standstill_periods,
                u32::from(cfg.vel_count_bits),
            )
            .expect(VALIDATED),
            regs: EmifRegs::with_filter_len(cfg.filter_len),
            fault: FaultUnit::with_pump(cfg.pump_half_period).expect(VALIDATED),
            dac: DacControl::new(cfg.sclk_div, cfg.dac_ctrl_word).expect(VALIDATED),
            probe: CoreProbe::default(),
            probe_on: true,
            por_cnt: 0,
            por_done: false,
        })
    }

    /// Forces the encoder's `now` timestamp register to `now` before the
    /// next [`step`](Self::step) (see [`Encoder::force_now`]): a test force
    /// to cross the 32-bit wrap of `now`, EDGE_TIME and TICK_TIME.
    pub fn force_now(&mut self, now: u32) {
        self.encoder.force_now(now);
    }

    /// Internal signals of the last stepped cycle (the last cycle run,
    /// unless [`set_probe`](Self::set_probe) turned the probe off).
    pub fn probe(&self) -> &CoreProbe {
        &self.probe
    }

    /// The internal reset this cycle: `rst`, or the power-on reset running.
    pub fn reset_now(&self, i: &CoreIn) -> bool {
        i.rst || !self.por_done
    }

    /// The power-on reset's counter at this edge.
    fn step_por(&mut self) {
        if !self.por_done {
            self.por_done = self.por_cnt + 1 >= regs::POR_CYCLES;
            self.por_cnt = if self.por_done { 0 } else { self.por_cnt + 1 };
        }
    }

    /// Outputs during this cycle, then one rising clock edge.
    pub fn step(&mut self, i: &CoreIn) -> CoreOut {
        let rst = self.reset_now(i);
        self.step_por();
        let r = self.regs.outputs();
        let e = self.encoder.step(&encoder_in(rst, i, &r));
        let s = self.sampler.step(&SamplerIn {
            rst,
            position: e.position,
            count: e.count,
            edge_time: e.edge_time,
            now: e.now,
            vel_mode: r.vel_mode,
        });
        let fi = fault_in(rst, &e, &r, &s);
        let di = dac_in(rst, &r, self.fault.arm_next(&fi));
        let f = self.fault.step(&fi);
        let d = self.dac.step(&di);
        let status = status_word(&r, &f, &d);
        self.regs.step(&self.regs_in(rst, i, &e, &s, &f, &d));
        self.probe = CoreProbe {
            encoder: e,
            sampler: s,
            regs: r,
            fault: f,
            dac: d,
            status,
        };
        core_out(&r, &s, &f, &d)
    }

    /// The register bank's inputs this cycle: the bus from `i`, the
    /// snapshots and STATUS from the other blocks' outputs `s`, `f`, `d`.
    fn regs_in(
        &self,
        rst: bool,
        i: &CoreIn,
        e: &EncoderOut,
        s: &SamplerOut,
        f: &FaultUnitOut,
        d: &DacOut,
    ) -> EmifRegsIn {
        EmifRegsIn {
            rst,
            emif_ce_n: i.emif_ce_n,
            emif_aoe_n: i.emif_aoe_n,
            emif_are_n: i.emif_are_n,
            emif_awe_n: i.emif_awe_n,
            emif_ea: i.emif_ea,
            emif_ed_in: i.emif_ed_in,
            status: status_word(&self.regs.outputs(), f, d),
            position: s.snap_position,
            velocity: s.snap_velocity.to_bits() as u32,
            sample_count: s.snap_sample_count,
            quad_errors: f.quad_errors,
            edge_time: s.snap_edge_time,
            tick_time: s.snap_tick_time,
            config_word: self.config_word,
            fault: f.fault,
            armed: f.armed,
            index_pos: e.index_pos,
            probe_pos: e.probe_pos,
            index_event: e.index_event,
            index_latched: e.index_latched,
            probe_event: e.probe_event,
        }
    }
}

/// The encoder's inputs this cycle: the encoder pins of `i`, ENC_CONFIG
/// from the register bank's outputs `r`.
fn encoder_in(rst: bool, i: &CoreIn, r: &EmifRegsOut) -> EncoderIn {
    EncoderIn {
        rst,
        enc_a: i.enc_a,
        enc_b: i.enc_b,
        enc_z: i.enc_z,
        probe: i.probe,
        cfg: r.enc_config,
    }
}

/// The DAC control's inputs this cycle: the register bank's outputs and
/// the fault unit's `arm_next`.
fn dac_in(rst: bool, r: &EmifRegsOut, arm_next: bool) -> DacControlIn {
    DacControlIn {
        rst,
        dac_code: r.dac_code,
        dac_code_wr: r.dac_code_wr,
        dac_limit: r.dac_limit,
        enable: arm_next,
        dac_init: r.dac_init,
    }
}

/// The fault unit's inputs this cycle, from the encoder's, the sampler's
/// and the register bank's outputs.
fn fault_in(rst: bool, e: &EncoderOut, r: &EmifRegsOut, s: &SamplerOut) -> FaultUnitIn {
    FaultUnitIn {
        rst,
        tick: s.tick,
        out_en: r.out_en,
        qerr_fault: r.qerr_fault,
        qerr: e.qerr,
        overspeed: e.overspeed,
        dac_code_wr: r.dac_code_wr,
        clear: r.clear,
        control_wr: r.control_wr,
        watchdog: r.watchdog,
    }
}

/// The core's outputs, from the blocks' outputs of the same cycle.
fn core_out(r: &EmifRegsOut, s: &SamplerOut, f: &FaultUnitOut, d: &DacOut) -> CoreOut {
    CoreOut {
        emif_ed_out: r.emif_ed_out,
        emif_ed_oe: r.emif_ed_oe,
        dac_sclk: d.dac_sclk,
        dac_sync_n: d.dac_sync_n,
        dac_sdin: d.dac_sdin,
        dsp_irq: s.dsp_irq,
        drv_enable: f.drv_enable,
        drv_pump: f.drv_pump,
        dac_clr_n: f.dac_clr_n,
    }
}

/// The STATUS register from the register bank's, the fault unit's and the
/// DAC's outputs.
pub fn status_word(r: &EmifRegsOut, f: &FaultUnitOut, d: &DacOut) -> u32 {
    let b = |on: bool, mask: u32| if on { mask } else { 0 };
    b(f.quad_err, regs::STATUS_QUAD_ERR)
        | b(f.wdt_trip, regs::STATUS_WDT_TRIP)
        | b(d.busy, regs::STATUS_DAC_BUSY)
        | b(f.overspeed_sticky, regs::STATUS_OVERSPEED)
        | b(f.fault, regs::STATUS_FAULT)
        | b(f.drv_enable, regs::STATUS_ARMED)
        | b(r.wr_locked, regs::STATUS_WR_LOCKED)
        | b(r.index_seen, regs::STATUS_INDEX_SEEN)
        | b(r.probe_seen, regs::STATUS_PROBE_SEEN)
}

// ---------------------------------------------------------------------------
// VCD trace columns
// ---------------------------------------------------------------------------

/// Top scope of a core trace: the ports live here, block internals in one
/// sub-scope per block.
///
/// ```text
/// jcservo_core   clk, rst, enc_a, enc_b, emif_*, dac_*, dsp_irq, drv_enable
/// ├ encoder      position, index_event, index_pos, probe_event, probe_pos,
/// │              now, edge_time, edge_pulse, qerr, overspeed
/// ├ sampler      tick, snap_position, snap_velocity, snap_sample_count
/// ├ regs         out_en, vel_mode, qerr_fault, dac_code, dac_code_wr, watchdog
/// ├ fault        status, quad_errors, fault, armed
/// └ dac          busy
/// ```
pub const TRACE_TOP: &str = TOP;

/// The block internals of a core trace: (scope, name, width), in the
/// order of [`trace_values`] after the ports.
const INTERNALS: [(&str, &str, u32); 25] = [
    ("encoder", "position", 32),
    ("encoder", "index_event", 1),
    ("encoder", "index_pos", 32),
    ("encoder", "probe_event", 1),
    ("encoder", "probe_pos", 32),
    ("encoder", "now", 32),
    ("encoder", "edge_time", 32),
    ("encoder", "edge_pulse", 1),
    ("encoder", "qerr", 1),
    ("encoder", "overspeed", 1),
    ("sampler", "tick", 1),
    ("sampler", "snap_position", 32),
    ("sampler", "snap_velocity", 32),
    ("sampler", "snap_sample_count", 32),
    ("regs", "out_en", 1),
    ("regs", "vel_mode", 1),
    ("regs", "qerr_fault", 1),
    ("regs", "dac_code", 16),
    ("regs", "dac_code_wr", 1),
    ("regs", "watchdog", 32),
    ("fault", "status", 32),
    ("fault", "quad_errors", 32),
    ("fault", "fault", 1),
    ("fault", "armed", 1),
    ("dac", "busy", 1),
];

/// Number of signals in [`TRACE_SIGNALS`].
pub const TRACE_LEN: usize = CoreIn::LEN + CoreOut::LEN + INTERNALS.len();

/// The signals of a core VCD trace (top scope [`TRACE_TOP`]): every port
/// ([`CoreIn::PORTS`], then [`CoreOut::PORTS`], in the top scope) and the
/// key internal state of each block, in the order of [`trace_values`].
pub const TRACE_SIGNALS: &[SigDef] = &trace_signals();

/// [`TRACE_SIGNALS`], built from the port tables and [`INTERNALS`].
const fn trace_signals() -> [SigDef; TRACE_LEN] {
    let mut v = [const { SigDef::wire("", "", 0) }; TRACE_LEN];
    let mut k = 0;
    while k < TRACE_LEN {
        let s = if k < CoreIn::LEN {
            let p = CoreIn::PORTS[k];
            SigDef::wire("", p.name, p.width)
        } else if k < CoreIn::LEN + CoreOut::LEN {
            let p = CoreOut::PORTS[k - CoreIn::LEN];
            SigDef::wire("", p.name, p.width)
        } else {
            let (scope, name, width) = INTERNALS[k - CoreIn::LEN - CoreOut::LEN];
            SigDef::wire(scope, name, width)
        };
        // the placeholder holds borrowed strings only: nothing to drop
        std::mem::forget(std::mem::replace(&mut v[k], s));
        k += 1;
    }
    v
}

/// One row of a core trace ([`TRACE_SIGNALS`] order) for a stepped cycle.
pub fn trace_values(i: &CoreIn, o: &CoreOut, p: &CoreProbe) -> [Val; TRACE_LEN] {
    let b = |v: bool| Val::Bits(u64::from(v));
    let w = |v: u32| Val::Bits(u64::from(v));
    let internals = [
        w(p.encoder.position),
        b(p.encoder.index_event),
        w(p.encoder.index_pos),
        b(p.encoder.probe_event),
        w(p.encoder.probe_pos),
        w(p.encoder.now),
        w(p.encoder.edge_time),
        b(p.encoder.edge_pulse),
        b(p.encoder.qerr),
        b(p.encoder.overspeed),
        b(p.sampler.tick),
        w(p.sampler.snap_position),
        w(p.sampler.snap_velocity.to_bits() as u32),
        w(p.sampler.snap_sample_count),
        b(p.regs.out_en),
        b(p.regs.vel_mode),
        b(p.regs.qerr_fault),
        w(u32::from(p.regs.dac_code)),
        b(p.regs.dac_code_wr),
        w(p.regs.watchdog),
        w(p.status),
        w(p.fault.quad_errors),
        b(p.fault.fault),
        b(p.fault.armed),
        b(p.dac.busy),
    ];
    let mut row = [Val::Bits(0); TRACE_LEN];
    let ports = i.values().into_iter().chain(o.values()).map(w);
    for (r, v) in row.iter_mut().zip(ports.chain(internals)) {
        *r = v;
    }
    row
}
