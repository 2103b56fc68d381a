//! `jcservo_core` (rust-hdl): the whole FPGA core, wired from its blocks.
//! Twin of [`jcservo_model::core::JcservoCore`], whose module docs hold the
//! block diagram and the evaluation order.
//!
//! Ports are the SPEC §2 contract, names exactly the SPEC's.
//!
//! ```text
//!  enc_a, enc_b, enc_z, probe ─► encoder ─► sampler ─► snapshots ─► regs (read mux) ─► emif_ed_out/oe
//!               ENC_CONFIG (regs) ─┘  ├─ index_pos, probe_pos, index/probe pulses ─► regs
//!                                     └─ qerr/overspeed ─► fault ─► status ─┘
//!  emif_* ─► regs ─► out_en, dac_code, dac_limit, pulses ─► fault, dac ─► dac_sclk/sync_n/sdin
//! ```

use jcservo_model::config::{ConfigError, CoreConfig};
use jcservo_regs as regs;
use rust_hdl::prelude::*;

use crate::dac::DacControl;
use crate::emif::EmifRegs;
use crate::encoder::Encoder;
use crate::fault::FaultUnit;
use crate::harness::Clocked;
use crate::sampler::Sampler;

/// The FPGA core `jcservo_core`.
#[derive(LogicBlock)]
pub struct JcservoCore {
    // ---- ports (SPEC §2) ----
    /// 90 MHz clock.
    pub clk: Signal<In, Clock>,
    /// Synchronous reset, active high.
    pub rst: Signal<In, Bit>,
    /// Encoder channel A.
    pub enc_a: Signal<In, Bit>,
    /// Encoder channel B.
    pub enc_b: Signal<In, Bit>,
    /// EMIF chip enable, active low.
    pub emif_ce_n: Signal<In, Bit>,
    /// EMIF output enable, active low.
    pub emif_aoe_n: Signal<In, Bit>,
    /// EMIF read strobe, active low.
    pub emif_are_n: Signal<In, Bit>,
    /// EMIF write strobe, active low.
    pub emif_awe_n: Signal<In, Bit>,
    /// EMIF word address.
    pub emif_ea: Signal<In, Bits<5>>,
    /// EMIF write data.
    pub emif_ed_in: Signal<In, Bits<32>>,
    /// Encoder index Z (SPEC §2.2).
    pub enc_z: Signal<In, Bit>,
    /// Touch-probe / home-switch input (SPEC §2.2).
    pub probe: Signal<In, Bit>,
    /// EMIF read data.
    pub emif_ed_out: Signal<Out, Bits<32>>,
    /// EMIF read-data output enable.
    pub emif_ed_oe: Signal<Out, Bit>,
    /// DAC SPI clock.
    pub dac_sclk: Signal<Out, Bit>,
    /// DAC SPI frame sync, active low.
    pub dac_sync_n: Signal<Out, Bit>,
    /// DAC SPI data.
    pub dac_sdin: Signal<Out, Bit>,
    /// Sample-tick interrupt.
    pub dsp_irq: Signal<Out, Bit>,
    /// Servo-on to the driver.
    pub drv_enable: Signal<Out, Bit>,
    /// Charge-pump drive enable.
    pub drv_pump: Signal<Out, Bit>,
    /// DAC CLEAR, active low.
    pub dac_clr_n: Signal<Out, Bit>,
    // ---- power-on reset (SPEC §2.1) ----
    /// Power-on reset: cycles since configuration, counting until `por_done`, then frozen.
    ///
    /// The internal reset is rst | !por_done, so an undefined rst at power-up still resets.
    por_cnt: DFF<Bits<4>>,
    /// Power-on reset done: the first POR_CYCLES (16) cycles after configuration are over.
    por_done: DFF<Bit>,
    /// Last `por_cnt` of the power-on reset (POR_CYCLES − 1 = 15).
    por_last: Constant<Bits<4>>,
    /// Internal synchronous reset of every block: `rst` | !`por_done`.
    reset: Signal<Local, Bit>,
    // ---- parameters ----
    /// The CONFIG register value: the generator parameters.
    config_word: Constant<Bits<32>>,
    /// Bit mask of STATUS.QUAD_ERR.
    st_quad_err: Constant<Bits<32>>,
    /// Bit mask of STATUS.WDT_TRIP.
    st_wdt_trip: Constant<Bits<32>>,
    /// Bit mask of STATUS.DAC_BUSY.
    st_dac_busy: Constant<Bits<32>>,
    /// Bit mask of STATUS.OVERSPEED.
    st_overspeed: Constant<Bits<32>>,
    /// Bit mask of STATUS.FAULT.
    st_fault: Constant<Bits<32>>,
    /// Bit mask of STATUS.ARMED.
    st_armed: Constant<Bits<32>>,
    /// Bit mask of STATUS.WR_LOCKED.
    st_wr_locked: Constant<Bits<32>>,
    /// Bit mask of STATUS.INDEX_SEEN.
    st_index_seen: Constant<Bits<32>>,
    /// Bit mask of STATUS.PROBE_SEEN.
    st_probe_seen: Constant<Bits<32>>,
    // ---- blocks ----
    /// Encoder front end.
    pub encoder: Encoder,
    /// Sample timer, velocity and snapshots.
    pub sampler: Sampler,
    /// EMIF register bank.
    pub regs: EmifRegs,
    /// Sticky status, watchdog and fault latch.
    pub fault: FaultUnit,
    /// DAC frame sequencer and SPI master.
    pub dac: DacControl,
    // ---- combinational ----
    /// The STATUS word, assembled from the fault unit, DAC and register-bank bits.
    status: Signal<Local, Bits<32>>,
}

/// See `jcservo_model::core`: a validated config satisfies every block.
const VALIDATED: &str = "CoreConfig::validate admits only parameters every block accepts";

impl JcservoCore {
    /// The core for `cfg` (validated again here).
    pub fn new(cfg: &CoreConfig) -> Result<JcservoCore, ConfigError> {
        cfg.validate()?;
        let c = |v: u32| Constant::new(u64::from(v).into());
        Ok(JcservoCore {
            clk: Default::default(),
            rst: Default::default(),
            enc_a: Default::default(),
            enc_b: Default::default(),
            emif_ce_n: Default::default(),
            emif_aoe_n: Default::default(),
            emif_are_n: Default::default(),
            emif_awe_n: Default::default(),
            emif_ea: Default::default(),
            emif_ed_in: Default::default(),
            enc_z: Default::default(),
            probe: Default::default(),
            emif_ed_out: Default::default(),
            emif_ed_oe: Default::default(),
            dac_sclk: Default::default(),
            dac_sync_n: Default::default(),
            dac_sdin: Default::default(),
            dsp_irq: Default::default(),
            drv_enable: Default::default(),
            drv_pump: Default::default(),
            dac_clr_n: Default::default(),
            por_cnt: Default::default(),
            por_done: Default::default(),
            por_last: Constant::new(u64::from(regs::POR_CYCLES - 1).into()),
            reset: Default::default(),
            config_word: c(cfg.config_word()),
            st_quad_err: c(regs::STATUS_QUAD_ERR),
            st_wdt_trip: c(regs::STATUS_WDT_TRIP),
            st_dac_busy: c(regs::STATUS_DAC_BUSY),
            st_overspeed: c(regs::STATUS_OVERSPEED),
            st_fault: c(regs::STATUS_FAULT),
            st_armed: c(regs::STATUS_ARMED),
            st_wr_locked: c(regs::STATUS_WR_LOCKED),
            st_index_seen: c(regs::STATUS_INDEX_SEEN),
            st_probe_seen: c(regs::STATUS_PROBE_SEEN),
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
            status: Default::default(),
        })
    }
}

impl Logic for JcservoCore {
    #[hdl_gen]
    fn update(&mut self) {
        clock!(self, clk, encoder, sampler, regs, fault, dac);
        dff_setup!(self, clk, por_cnt, por_done);
        // ---- power-on reset: the first 16 cycles, whatever rst does ----
        self.reset.next = self.rst.val() | !self.por_done.q.val();
        if !self.por_done.q.val() {
            self.por_cnt.d.next = self.por_cnt.q.val() + 1;
            self.por_done.d.next = self.por_cnt.q.val() == self.por_last.val();
        }
        // ---- encoder ----
        self.encoder.rst.next = self.reset.val();
        self.encoder.enc_a.next = self.enc_a.val();
        self.encoder.enc_b.next = self.enc_b.val();
        self.encoder.enc_z.next = self.enc_z.val();
        self.encoder.probe.next = self.probe.val();
        self.encoder.dir_invert.next = self.regs.dir_invert.val();
        self.encoder.index_arm.next = self.regs.index_arm.val();
        self.encoder.index_zero.next = self.regs.index_zero.val();
        self.encoder.index_gate.next = self.regs.index_gate.val();
        self.encoder.probe_edge.next = self.regs.probe_edge.val();
        self.encoder.filter.next = self.regs.enc_filter.val();
        // ---- sampler ----
        self.sampler.rst.next = self.reset.val();
        self.sampler.position.next = self.encoder.position.val();
        self.sampler.count.next = self.encoder.count.val();
        self.sampler.edge_time.next = self.encoder.edge_time.val();
        self.sampler.now.next = self.encoder.now.val();
        self.sampler.vel_mode.next = self.regs.vel_mode.val();
        // ---- fault unit ----
        self.fault.rst.next = self.reset.val();
        self.fault.tick.next = self.sampler.tick.val();
        self.fault.out_en.next = self.regs.out_en.val();
        self.fault.qerr_fault.next = self.regs.qerr_fault.val();
        self.fault.qerr.next = self.encoder.qerr.val();
        self.fault.overspeed.next = self.encoder.overspeed.val();
        self.fault.dac_code_wr.next = self.regs.dac_code_wr.val();
        self.fault.clear.next = self.regs.clear.val();
        self.fault.control_wr.next = self.regs.control_wr.val();
        self.fault.watchdog.next = self.regs.watchdog.val();
        // ---- DAC ----
        self.dac.rst.next = self.reset.val();
        self.dac.dac_code.next = self.regs.dac_code.val();
        self.dac.dac_code_wr.next = self.regs.dac_code_wr.val();
        self.dac.dac_limit.next = self.regs.dac_limit.val();
        self.dac.enable.next = self.fault.arm_next.val();
        self.dac.dac_init.next = self.regs.dac_init.val();
        // ---- STATUS ----
        self.status.next = 0.into();
        if self.fault.quad_err.val() {
            self.status.next = self.status.val() | self.st_quad_err.val();
        }
        if self.fault.wdt_trip.val() {
            self.status.next = self.status.val() | self.st_wdt_trip.val();
        }
        if self.dac.busy.val() {
            self.status.next = self.status.val() | self.st_dac_busy.val();
        }
        if self.fault.overspeed_sticky.val() {
            self.status.next = self.status.val() | self.st_overspeed.val();
        }
        if self.fault.fault.val() {
            self.status.next = self.status.val() | self.st_fault.val();
        }
        if self.fault.drv_enable.val() {
            self.status.next = self.status.val() | self.st_armed.val();
        }
        if self.regs.wr_locked.val() {
            self.status.next = self.status.val() | self.st_wr_locked.val();
        }
        if self.regs.index_seen.val() {
            self.status.next = self.status.val() | self.st_index_seen.val();
        }
        if self.regs.probe_seen.val() {
            self.status.next = self.status.val() | self.st_probe_seen.val();
        }
        // ---- register bank ----
        self.regs.rst.next = self.reset.val();
        self.regs.emif_ce_n.next = self.emif_ce_n.val();
        self.regs.emif_aoe_n.next = self.emif_aoe_n.val();
        self.regs.emif_are_n.next = self.emif_are_n.val();
        self.regs.emif_awe_n.next = self.emif_awe_n.val();
        self.regs.emif_ea.next = self.emif_ea.val();
        self.regs.emif_ed_in.next = self.emif_ed_in.val();
        self.regs.status.next = self.status.val();
        self.regs.position.next = self.sampler.snap_position.val();
        self.regs.velocity.next = self.sampler.snap_velocity.val();
        self.regs.sample_count.next = self.sampler.snap_sample_count.val();
        self.regs.quad_errors.next = self.fault.quad_errors.val();
        self.regs.edge_time.next = self.sampler.snap_edge_time.val();
        self.regs.tick_time.next = self.sampler.snap_tick_time.val();
        self.regs.config_word.next = self.config_word.val();
        self.regs.fault.next = self.fault.fault.val();
        self.regs.armed.next = self.fault.armed.val();
        self.regs.index_pos.next = self.encoder.index_pos.val();
        self.regs.probe_pos.next = self.encoder.probe_pos.val();
        self.regs.index_event.next = self.encoder.index_event.val();
        self.regs.index_latched.next = self.encoder.index_latched.val();
        self.regs.probe_event.next = self.encoder.probe_event.val();
        // ---- outputs ----
        self.emif_ed_out.next = self.regs.emif_ed_out.val();
        self.emif_ed_oe.next = self.regs.emif_ed_oe.val();
        self.dac_sclk.next = self.dac.dac_sclk.val();
        self.dac_sync_n.next = self.dac.dac_sync_n.val();
        self.dac_sdin.next = self.dac.dac_sdin.val();
        self.dsp_irq.next = self.sampler.dsp_irq.val();
        self.drv_enable.next = self.fault.drv_enable.val();
        self.drv_pump.next = self.fault.drv_pump.val();
        self.dac_clr_n.next = self.fault.dac_clr_n.val();
    }
}

impl Clocked for JcservoCore {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clk
    }
}
