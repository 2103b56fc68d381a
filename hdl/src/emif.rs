//! `EmifRegs` in rust-hdl: the C6713 EMIF slave and register bank.
//!
//! Twin of `jcservo_model::emif::EmifRegs` (same ports, same cycle
//! behaviour); the timing diagrams and the exact read/write rules are in the
//! model's module docs. Register layout from `jcservo_regs`.

use rust_hdl::prelude::*;

use crate::harness::Clocked;

/// EMIF slave and register bank.
#[derive(LogicBlock)]
pub struct EmifRegs {
    // ---- ports ----
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous reset, active high.
    pub rst: Signal<In, Bit>,
    /// Chip enable, active low.
    pub emif_ce_n: Signal<In, Bit>,
    /// Output enable, active low.
    pub emif_aoe_n: Signal<In, Bit>,
    /// Read enable, active low.
    pub emif_are_n: Signal<In, Bit>,
    /// Write enable, active low.
    pub emif_awe_n: Signal<In, Bit>,
    /// Word address.
    pub emif_ea: Signal<In, Bits<5>>,
    /// Write data.
    pub emif_ed_in: Signal<In, Bits<32>>,
    /// STATUS word.
    pub status: Signal<In, Bits<32>>,
    /// POSITION snapshot.
    pub position: Signal<In, Bits<32>>,
    /// VELOCITY snapshot.
    pub velocity: Signal<In, Bits<32>>,
    /// SAMPLE_COUNT snapshot.
    pub sample_count: Signal<In, Bits<32>>,
    /// QUAD_ERRORS counter.
    pub quad_errors: Signal<In, Bits<32>>,
    /// EDGE_TIME snapshot.
    pub edge_time: Signal<In, Bits<32>>,
    /// TICK_TIME snapshot.
    pub tick_time: Signal<In, Bits<32>>,
    /// CONFIG word.
    pub config_word: Signal<In, Bits<32>>,
    /// STATUS.FAULT (latched; clears OUT_EN).
    pub fault: Signal<In, Bit>,
    /// STATUS.ARMED (locks the safety settings).
    pub armed: Signal<In, Bit>,
    /// INDEX_POS (the encoder's latch).
    pub index_pos: Signal<In, Bits<32>>,
    /// PROBE_POS (the encoder's latch).
    pub probe_pos: Signal<In, Bits<32>>,
    /// Pulse: an index event (sets INDEX_SEEN).
    pub index_event: Signal<In, Bit>,
    /// Pulse: the armed index event was latched (clears INDEX_ARM).
    pub index_latched: Signal<In, Bit>,
    /// Pulse: a probe event (sets PROBE_SEEN).
    pub probe_event: Signal<In, Bit>,
    /// Read data.
    pub emif_ed_out: Signal<Out, Bits<32>>,
    /// Read data output enable.
    pub emif_ed_oe: Signal<Out, Bit>,
    /// CONTROL.OUT_EN.
    pub out_en: Signal<Out, Bit>,
    /// CONTROL.VEL_MODE.
    pub vel_mode: Signal<Out, Bit>,
    /// CONTROL.QERR_FAULT.
    pub qerr_fault: Signal<Out, Bit>,
    /// DAC_CODE.
    pub dac_code: Signal<Out, Bits<16>>,
    /// DAC_LIMIT.
    pub dac_limit: Signal<Out, Bits<16>>,
    /// WATCHDOG.
    pub watchdog: Signal<Out, Bits<32>>,
    /// Pulse: DAC_CODE written.
    pub dac_code_wr: Signal<Out, Bit>,
    /// Pulse: CONTROL written with CLEAR = 1.
    pub clear: Signal<Out, Bit>,
    /// Pulse: CONTROL written.
    pub control_wr: Signal<Out, Bit>,
    /// Pulse: CONTROL written with DAC_INIT = 1 while not armed.
    pub dac_init: Signal<Out, Bit>,
    /// STATUS.WR_LOCKED (sticky).
    pub wr_locked: Signal<Out, Bit>,
    /// ENC_CONFIG.DIR_INVERT.
    pub dir_invert: Signal<Out, Bit>,
    /// ENC_CONFIG.INDEX_ARM.
    pub index_arm: Signal<Out, Bit>,
    /// ENC_CONFIG.INDEX_ZERO.
    pub index_zero: Signal<Out, Bit>,
    /// ENC_CONFIG.INDEX_GATE.
    pub index_gate: Signal<Out, Bit>,
    /// ENC_CONFIG.PROBE_EDGE.
    pub probe_edge: Signal<Out, Bit>,
    /// ENC_CONFIG.FILTER.
    pub enc_filter: Signal<Out, Bits<4>>,
    /// STATUS.INDEX_SEEN (sticky).
    pub index_seen: Signal<Out, Bit>,
    /// STATUS.PROBE_SEEN (sticky).
    pub probe_seen: Signal<Out, Bit>,
    // ---- registers ----
    /// Read strobe (CE, AOE and ARE low) sampled at the last edge.
    s_rd: DFF<Bit>,
    /// Write strobe (CE and AWE low) sampled at the last edge.
    s_wr: DFF<Bit>,
    /// Word address `emif_ea` sampled at the last edge.
    s_ea: DFF<Bits<5>>,
    /// Write data `emif_ed_in` sampled at the last edge (what a commit stores).
    s_ed: DFF<Bits<32>>,
    /// Read data output enable (`emif_ed_oe`): the read strobe was driven last cycle.
    oe_r: DFF<Bit>,
    /// Read data on the bus (`emif_ed_out`); 0 when not driving.
    data_r: DFF<Bits<32>>,
    /// Word address of the word on `emif_ed_out` (held while the address is unchanged).
    rd_ea: DFF<Bits<5>>,
    /// CONTROL.OUT_EN (cleared by a latched STATUS.FAULT).
    out_en_r: DFF<Bit>,
    /// CONTROL.VEL_MODE (0 M-method, 1 M/T).
    vel_mode_r: DFF<Bit>,
    /// CONTROL.QERR_FAULT: an illegal transition latches a fault (locked while ARMED).
    qerr_fault_r: DFF<Bit>,
    /// DAC_CODE, offset binary (reset midscale 0x8000).
    dac_code_r: DFF<Bits<16>>,
    /// DAC_LIMIT: max |code − 0x8000| (locked while ARMED).
    dac_limit_r: DFF<Bits<16>>,
    /// WATCHDOG: sample periods without a DAC_CODE write before FAULT; 0 disables.
    watchdog_r: DFF<Bits<32>>,
    /// A DAC_CODE write committed (the `dac_code_wr` pulse).
    dac_code_wr_r: DFF<Bit>,
    /// A CONTROL write with CLEAR = 1 committed (the `clear` pulse).
    clear_r: DFF<Bit>,
    /// A CONTROL write committed (the `control_wr` pulse).
    control_wr_r: DFF<Bit>,
    /// A CONTROL write with DAC_INIT = 1 committed while not ARMED (`dac_init`).
    dac_init_r: DFF<Bit>,
    /// STATUS.WR_LOCKED: a write to a locked setting was ignored (sticky until CLEAR).
    wr_locked_r: DFF<Bit>,
    /// ENC_CONFIG.DIR_INVERT (locked while ARMED).
    dir_invert_r: DFF<Bit>,
    /// ENC_CONFIG.INDEX_ARM: latch the next index event; clears itself after it.
    index_arm_r: DFF<Bit>,
    /// ENC_CONFIG.INDEX_ZERO: with INDEX_ARM, POSITION becomes 0 at the index.
    index_zero_r: DFF<Bit>,
    /// ENC_CONFIG.INDEX_GATE: qualify the index with A = B = 1 (locked while ARMED).
    index_gate_r: DFF<Bit>,
    /// ENC_CONFIG.PROBE_EDGE: 0 rising, 1 falling (locked while ARMED).
    probe_edge_r: DFF<Bit>,
    /// ENC_CONFIG.FILTER: encoder filter length in cycles, 1..=15 (locked while ARMED).
    filter_r: DFF<Bits<4>>,
    /// STATUS.INDEX_SEEN: an index event happened (sticky until CLEAR).
    index_seen_r: DFF<Bit>,
    /// STATUS.PROBE_SEEN: a probe event happened (sticky until CLEAR).
    probe_seen_r: DFF<Bit>,
    /// `s_ea` addresses ID (one-hot address decode, registered beside `s_ea`).
    ///
    /// Each `sel_x` equals (`s_ea` == `a_x`).
    sel_id: DFF<Bit>,
    /// `s_ea` addresses CONFIG.
    sel_config: DFF<Bit>,
    /// `s_ea` addresses CONTROL.
    sel_control: DFF<Bit>,
    /// `s_ea` addresses STATUS.
    sel_status: DFF<Bit>,
    /// `s_ea` addresses POSITION.
    sel_position: DFF<Bit>,
    /// `s_ea` addresses VELOCITY.
    sel_velocity: DFF<Bit>,
    /// `s_ea` addresses SAMPLE_COUNT.
    sel_sample_count: DFF<Bit>,
    /// `s_ea` addresses QUAD_ERRORS.
    sel_quad_errors: DFF<Bit>,
    /// `s_ea` addresses DAC_CODE.
    sel_dac_code: DFF<Bit>,
    /// `s_ea` addresses DAC_LIMIT.
    sel_dac_limit: DFF<Bit>,
    /// `s_ea` addresses WATCHDOG.
    sel_watchdog: DFF<Bit>,
    /// `s_ea` addresses EDGE_TIME.
    sel_edge_time: DFF<Bit>,
    /// `s_ea` addresses TICK_TIME.
    sel_tick_time: DFF<Bit>,
    /// `s_ea` addresses INDEX_POS.
    sel_index_pos: DFF<Bit>,
    /// `s_ea` addresses PROBE_POS.
    sel_probe_pos: DFF<Bit>,
    /// `s_ea` addresses ENC_CONFIG.
    sel_enc_config: DFF<Bit>,
    // ---- locals ----
    /// Read strobe this cycle: CE, AOE and ARE all low.
    rd: Signal<Local, Bit>,
    /// Drive the read data: the read strobe is low this cycle and the last.
    drive: Signal<Local, Bit>,
    /// A write commits: the sampled write strobe has ended (AWE high again).
    commit: Signal<Local, Bit>,
    /// Read data of the addressed register (AND-OR of the one-hot decode; 0 if unmapped).
    rdata: Signal<Local, Bits<32>>,
    /// CONTROL as read: OUT_EN, VEL_MODE, QERR_FAULT (CLEAR and DAC_INIT read 0).
    control_rd: Signal<Local, Bits<32>>,
    /// The word on the bus is kept: driven last cycle at the same address.
    holds: Signal<Local, Bit>,
    /// This commit writes a setting locked while ARMED (sets STATUS.WR_LOCKED).
    locked: Signal<Local, Bit>,
    /// The written word has CONTROL.CLEAR set.
    wr_clear: Signal<Local, Bit>,
    /// The written word has CONTROL.QERR_FAULT set.
    wr_qerr_fault: Signal<Local, Bit>,
    /// The written word has CONTROL.DAC_INIT set.
    wr_dac_init: Signal<Local, Bit>,
    /// ENC_CONFIG as read: FILTER in bits 11:8 and the flag bits.
    enc_rd: Signal<Local, Bits<32>>,
    /// The written ENC_CONFIG.FILTER (a written 0 is stored as 1).
    wr_filter: Signal<Local, Bits<4>>,
    /// The written word has ENC_CONFIG.DIR_INVERT set.
    wr_dir: Signal<Local, Bit>,
    /// The written word has ENC_CONFIG.INDEX_GATE set.
    wr_gate: Signal<Local, Bit>,
    /// The written word has ENC_CONFIG.PROBE_EDGE set.
    wr_edge: Signal<Local, Bit>,
    /// A CONTROL write with CLEAR = 1 commits: clears the sticky WR_LOCKED and SEEN bits.
    clearing: Signal<Local, Bit>,
    // ---- constants (register layout) ----
    /// Word address of ID.
    a_id: Constant<Bits<5>>,
    /// Word address of CONFIG.
    a_config: Constant<Bits<5>>,
    /// Word address of CONTROL.
    a_control: Constant<Bits<5>>,
    /// Word address of STATUS.
    a_status: Constant<Bits<5>>,
    /// Word address of POSITION.
    a_position: Constant<Bits<5>>,
    /// Word address of VELOCITY.
    a_velocity: Constant<Bits<5>>,
    /// Word address of SAMPLE_COUNT.
    a_sample_count: Constant<Bits<5>>,
    /// Word address of QUAD_ERRORS.
    a_quad_errors: Constant<Bits<5>>,
    /// Word address of DAC_CODE.
    a_dac_code: Constant<Bits<5>>,
    /// Word address of DAC_LIMIT.
    a_dac_limit: Constant<Bits<5>>,
    /// Word address of WATCHDOG.
    a_watchdog: Constant<Bits<5>>,
    /// Word address of EDGE_TIME.
    a_edge_time: Constant<Bits<5>>,
    /// Word address of TICK_TIME.
    a_tick_time: Constant<Bits<5>>,
    /// Word address of INDEX_POS.
    a_index_pos: Constant<Bits<5>>,
    /// Word address of PROBE_POS.
    a_probe_pos: Constant<Bits<5>>,
    /// Word address of ENC_CONFIG.
    a_enc_config: Constant<Bits<5>>,
    /// Bit mask of ENC_CONFIG.DIR_INVERT.
    m_dir_invert: Constant<Bits<32>>,
    /// Bit mask of ENC_CONFIG.INDEX_ARM.
    m_index_arm: Constant<Bits<32>>,
    /// Bit mask of ENC_CONFIG.INDEX_ZERO.
    m_index_zero: Constant<Bits<32>>,
    /// Bit mask of ENC_CONFIG.INDEX_GATE.
    m_index_gate: Constant<Bits<32>>,
    /// Bit mask of ENC_CONFIG.PROBE_EDGE.
    m_probe_edge: Constant<Bits<32>>,
    /// Reset value of ENC_CONFIG.FILTER: the generator's filter length.
    filter_reset: Constant<Bits<4>>,
    /// The ID register value, 0x4A435356 ("JCSV").
    id_value: Constant<Bits<32>>,
    /// Bit mask of CONTROL.OUT_EN.
    m_out_en: Constant<Bits<32>>,
    /// Bit mask of CONTROL.VEL_MODE.
    m_vel_mode: Constant<Bits<32>>,
    /// Bit mask of CONTROL.QERR_FAULT.
    m_qerr_fault: Constant<Bits<32>>,
    /// Bit mask of CONTROL.CLEAR.
    m_clear: Constant<Bits<32>>,
    /// Bit mask of CONTROL.DAC_INIT.
    m_dac_init: Constant<Bits<32>>,
    /// Reset value of DAC_CODE: midscale, 0x8000.
    midscale: Constant<Bits<16>>,
    /// Reset value of DAC_LIMIT (18022, the code span of 5.5 V).
    limit_reset: Constant<Bits<16>>,
    /// Reset value of WATCHDOG: 8 sample periods.
    watchdog_reset: Constant<Bits<32>>,
}

mod new;

impl Default for EmifRegs {
    fn default() -> Self {
        Self::new()
    }
}

impl Clocked for EmifRegs {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}

impl Logic for EmifRegs {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self,
            clock,
            s_rd,
            s_wr,
            s_ea,
            s_ed,
            oe_r,
            data_r,
            rd_ea,
            out_en_r,
            vel_mode_r,
            qerr_fault_r,
            dac_code_r,
            dac_limit_r,
            watchdog_r,
            dac_code_wr_r,
            clear_r,
            control_wr_r,
            dac_init_r,
            wr_locked_r,
            sel_id,
            sel_config,
            sel_control,
            sel_status,
            sel_position,
            sel_velocity,
            sel_sample_count,
            sel_quad_errors,
            sel_dac_code,
            sel_dac_limit,
            sel_watchdog,
            sel_edge_time,
            sel_tick_time,
            dir_invert_r,
            index_arm_r,
            index_zero_r,
            index_gate_r,
            probe_edge_r,
            filter_r,
            index_seen_r,
            probe_seen_r,
            sel_index_pos,
            sel_probe_pos,
            sel_enc_config
        );
        // ---- outputs: registers only ----
        self.emif_ed_out.next = self.data_r.q.val();
        self.emif_ed_oe.next = self.oe_r.q.val();
        self.out_en.next = self.out_en_r.q.val();
        self.vel_mode.next = self.vel_mode_r.q.val();
        self.qerr_fault.next = self.qerr_fault_r.q.val();
        self.dac_code.next = self.dac_code_r.q.val();
        self.dac_limit.next = self.dac_limit_r.q.val();
        self.watchdog.next = self.watchdog_r.q.val();
        self.dac_code_wr.next = self.dac_code_wr_r.q.val();
        self.clear.next = self.clear_r.q.val();
        self.control_wr.next = self.control_wr_r.q.val();
        self.dac_init.next = self.dac_init_r.q.val();
        self.wr_locked.next = self.wr_locked_r.q.val();
        self.dir_invert.next = self.dir_invert_r.q.val();
        self.index_arm.next = self.index_arm_r.q.val();
        self.index_zero.next = self.index_zero_r.q.val();
        self.index_gate.next = self.index_gate_r.q.val();
        self.probe_edge.next = self.probe_edge_r.q.val();
        self.enc_filter.next = self.filter_r.q.val();
        self.index_seen.next = self.index_seen_r.q.val();
        self.probe_seen.next = self.probe_seen_r.q.val();
        // ---- read path ----
        self.rd.next = !self.emif_ce_n.val() & !self.emif_aoe_n.val() & !self.emif_are_n.val();
        self.drive.next = self.s_rd.q.val() & self.rd.val();
        self.control_rd.next = 0.into();
        if self.out_en_r.q.val() {
            self.control_rd.next = self.control_rd.val() | self.m_out_en.val();
        }
        if self.vel_mode_r.q.val() {
            self.control_rd.next = self.control_rd.val() | self.m_vel_mode.val();
        }
        if self.qerr_fault_r.q.val() {
            self.control_rd.next = self.control_rd.val() | self.m_qerr_fault.val();
        }
        self.enc_rd.next = bit_cast::<32, 4>(self.filter_r.q.val()) << 8;
        if self.dir_invert_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_dir_invert.val();
        }
        if self.index_arm_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_index_arm.val();
        }
        if self.index_zero_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_index_zero.val();
        }
        if self.index_gate_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_index_gate.val();
        }
        if self.probe_edge_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_probe_edge.val();
        }
        // an AND-OR of the registered one-hot decode (at most one sel_x is
        // set; none for an unmapped address: 0)
        self.rdata.next = 0.into();
        if self.sel_id.q.val() {
            self.rdata.next = self.rdata.val() | self.id_value.val();
        }
        if self.sel_config.q.val() {
            self.rdata.next = self.rdata.val() | self.config_word.val();
        }
        if self.sel_control.q.val() {
            self.rdata.next = self.rdata.val() | self.control_rd.val();
        }
        if self.sel_status.q.val() {
            self.rdata.next = self.rdata.val() | self.status.val();
        }
        if self.sel_position.q.val() {
            self.rdata.next = self.rdata.val() | self.position.val();
        }
        if self.sel_velocity.q.val() {
            self.rdata.next = self.rdata.val() | self.velocity.val();
        }
        if self.sel_sample_count.q.val() {
            self.rdata.next = self.rdata.val() | self.sample_count.val();
        }
        if self.sel_quad_errors.q.val() {
            self.rdata.next = self.rdata.val() | self.quad_errors.val();
        }
        if self.sel_dac_code.q.val() {
            self.rdata.next = self.rdata.val() | bit_cast::<32, 16>(self.dac_code_r.q.val());
        }
        if self.sel_dac_limit.q.val() {
            self.rdata.next = self.rdata.val() | bit_cast::<32, 16>(self.dac_limit_r.q.val());
        }
        if self.sel_watchdog.q.val() {
            self.rdata.next = self.rdata.val() | self.watchdog_r.q.val();
        }
        if self.sel_edge_time.q.val() {
            self.rdata.next = self.rdata.val() | self.edge_time.val();
        }
        if self.sel_tick_time.q.val() {
            self.rdata.next = self.rdata.val() | self.tick_time.val();
        }
        if self.sel_index_pos.q.val() {
            self.rdata.next = self.rdata.val() | self.index_pos.val();
        }
        if self.sel_probe_pos.q.val() {
            self.rdata.next = self.rdata.val() | self.probe_pos.val();
        }
        if self.sel_enc_config.q.val() {
            self.rdata.next = self.rdata.val() | self.enc_rd.val();
        }
        // ---- write path ----
        // a latched fault clears OUT_EN; OUT_EN rises only in a CONTROL
        // write with OUT_EN = 1, CLEAR = 0 and no fault; while armed the
        // safety settings are locked (model docs)
        self.commit.next = self.s_wr.q.val() & self.emif_awe_n.val();
        self.wr_clear.next = (self.s_ed.q.val() & self.m_clear.val()).any();
        self.wr_qerr_fault.next = (self.s_ed.q.val() & self.m_qerr_fault.val()).any();
        self.wr_dac_init.next = (self.s_ed.q.val() & self.m_dac_init.val()).any();
        self.dac_code_wr_r.d.next = false;
        self.clear_r.d.next = false;
        self.control_wr_r.d.next = false;
        self.dac_init_r.d.next = false;
        self.locked.next = false;
        if self.fault.val() {
            self.out_en_r.d.next = false;
        }
        // ENC_CONFIG: a written FILTER of 0 is stored as 1; INDEX_ARM
        // clears the cycle after its event unless a write commits now
        if self.s_ed.q.val().get_bits::<4>(8).any() {
            self.wr_filter.next = self.s_ed.q.val().get_bits::<4>(8);
        } else {
            self.wr_filter.next = 1.into();
        }
        self.wr_dir.next = (self.s_ed.q.val() & self.m_dir_invert.val()).any();
        self.wr_gate.next = (self.s_ed.q.val() & self.m_index_gate.val()).any();
        self.wr_edge.next = (self.s_ed.q.val() & self.m_probe_edge.val()).any();
        if self.index_latched.val() {
            self.index_arm_r.d.next = false;
        }
        if self.commit.val() {
            if self.sel_control.q.val() {
                self.out_en_r.d.next = (self.s_ed.q.val() & self.m_out_en.val()).any()
                    & !self.fault.val()
                    & (self.out_en_r.q.val() | !self.wr_clear.val());
                self.vel_mode_r.d.next = (self.s_ed.q.val() & self.m_vel_mode.val()).any();
                if self.armed.val() {
                    self.locked.next = (self.wr_qerr_fault.val() ^ self.qerr_fault_r.q.val())
                        | self.wr_dac_init.val();
                } else {
                    self.qerr_fault_r.d.next = self.wr_qerr_fault.val();
                    self.dac_init_r.d.next = self.wr_dac_init.val();
                }
                self.clear_r.d.next = self.wr_clear.val();
                self.control_wr_r.d.next = true;
            } else if self.sel_dac_code.q.val() {
                self.dac_code_r.d.next = self.s_ed.q.val().get_bits::<16>(0);
                self.dac_code_wr_r.d.next = true;
            } else if self.sel_dac_limit.q.val() {
                if self.armed.val() {
                    self.locked.next = true;
                } else {
                    self.dac_limit_r.d.next = self.s_ed.q.val().get_bits::<16>(0);
                }
            } else if self.sel_watchdog.q.val() {
                if self.armed.val() {
                    self.locked.next = true;
                } else {
                    self.watchdog_r.d.next = self.s_ed.q.val();
                }
            } else if self.sel_enc_config.q.val() {
                self.index_arm_r.d.next = (self.s_ed.q.val() & self.m_index_arm.val()).any();
                self.index_zero_r.d.next = (self.s_ed.q.val() & self.m_index_zero.val()).any();
                if self.armed.val() {
                    self.locked.next = (self.wr_dir.val() ^ self.dir_invert_r.q.val())
                        | (self.wr_gate.val() ^ self.index_gate_r.q.val())
                        | (self.wr_edge.val() ^ self.probe_edge_r.q.val())
                        | (self.wr_filter.val() != self.filter_r.q.val());
                } else {
                    self.dir_invert_r.d.next = self.wr_dir.val();
                    self.index_gate_r.d.next = self.wr_gate.val();
                    self.probe_edge_r.d.next = self.wr_edge.val();
                    self.filter_r.d.next = self.wr_filter.val();
                }
            }
        }
        // WR_LOCKED, INDEX_SEEN, PROBE_SEEN: sticky, cleared by a CLEAR
        // write (its own lock, an event at the same edge, sets them again)
        self.clearing.next = self.commit.val() & self.sel_control.q.val() & self.wr_clear.val();
        self.wr_locked_r.d.next =
            (self.wr_locked_r.q.val() & !self.clearing.val()) | self.locked.val();
        self.index_seen_r.d.next =
            (self.index_seen_r.q.val() & !self.clearing.val()) | self.index_event.val();
        self.probe_seen_r.d.next =
            (self.probe_seen_r.q.val() & !self.clearing.val()) | self.probe_event.val();
        // the word on the bus is loaded in the first driven cycle (or when
        // the sampled address changes) and held until the strobe ends
        self.oe_r.d.next = self.drive.val();
        self.holds.next = self.oe_r.q.val() & (self.rd_ea.q.val() == self.s_ea.q.val());
        if self.drive.val() {
            self.rd_ea.d.next = self.s_ea.q.val();
            if self.holds.val() {
                self.data_r.d.next = self.data_r.q.val();
            } else {
                self.data_r.d.next = self.rdata.val();
            }
        } else {
            self.data_r.d.next = 0.into();
        }
        self.s_rd.d.next = self.rd.val();
        self.s_wr.d.next = !self.emif_ce_n.val() & !self.emif_awe_n.val();
        self.s_ea.d.next = self.emif_ea.val();
        self.sel_id.d.next = self.emif_ea.val() == self.a_id.val();
        self.sel_config.d.next = self.emif_ea.val() == self.a_config.val();
        self.sel_control.d.next = self.emif_ea.val() == self.a_control.val();
        self.sel_status.d.next = self.emif_ea.val() == self.a_status.val();
        self.sel_position.d.next = self.emif_ea.val() == self.a_position.val();
        self.sel_velocity.d.next = self.emif_ea.val() == self.a_velocity.val();
        self.sel_sample_count.d.next = self.emif_ea.val() == self.a_sample_count.val();
        self.sel_quad_errors.d.next = self.emif_ea.val() == self.a_quad_errors.val();
        self.sel_dac_code.d.next = self.emif_ea.val() == self.a_dac_code.val();
        self.sel_dac_limit.d.next = self.emif_ea.val() == self.a_dac_limit.val();
        self.sel_watchdog.d.next = self.emif_ea.val() == self.a_watchdog.val();
        self.sel_edge_time.d.next = self.emif_ea.val() == self.a_edge_time.val();
        self.sel_tick_time.d.next = self.emif_ea.val() == self.a_tick_time.val();
        self.sel_index_pos.d.next = self.emif_ea.val() == self.a_index_pos.val();
        self.sel_probe_pos.d.next = self.emif_ea.val() == self.a_probe_pos.val();
        self.sel_enc_config.d.next = self.emif_ea.val() == self.a_enc_config.val();
        self.s_ed.d.next = self.emif_ed_in.val();
        // ---- synchronous reset ----
        if self.rst.val() {
            self.s_rd.d.next = false;
            self.s_wr.d.next = false;
            self.s_ea.d.next = 0.into();
            self.sel_id.d.next = !self.a_id.val().any();
            self.sel_config.d.next = !self.a_config.val().any();
            self.sel_control.d.next = !self.a_control.val().any();
            self.sel_status.d.next = !self.a_status.val().any();
            self.sel_position.d.next = !self.a_position.val().any();
            self.sel_velocity.d.next = !self.a_velocity.val().any();
            self.sel_sample_count.d.next = !self.a_sample_count.val().any();
            self.sel_quad_errors.d.next = !self.a_quad_errors.val().any();
            self.sel_dac_code.d.next = !self.a_dac_code.val().any();
            self.sel_dac_limit.d.next = !self.a_dac_limit.val().any();
            self.sel_watchdog.d.next = !self.a_watchdog.val().any();
            self.sel_edge_time.d.next = !self.a_edge_time.val().any();
            self.sel_tick_time.d.next = !self.a_tick_time.val().any();
            self.sel_index_pos.d.next = !self.a_index_pos.val().any();
            self.sel_probe_pos.d.next = !self.a_probe_pos.val().any();
            self.sel_enc_config.d.next = !self.a_enc_config.val().any();
            self.s_ed.d.next = 0.into();
            self.oe_r.d.next = false;
            self.data_r.d.next = 0.into();
            self.out_en_r.d.next = false;
            self.vel_mode_r.d.next = false;
            self.qerr_fault_r.d.next = false;
            self.dac_code_r.d.next = self.midscale.val();
            self.dac_limit_r.d.next = self.limit_reset.val();
            self.watchdog_r.d.next = self.watchdog_reset.val();
            self.dac_code_wr_r.d.next = false;
            self.clear_r.d.next = false;
            self.control_wr_r.d.next = false;
            self.dac_init_r.d.next = false;
            self.wr_locked_r.d.next = false;
            self.dir_invert_r.d.next = false;
            self.index_arm_r.d.next = false;
            self.index_zero_r.d.next = false;
            self.index_gate_r.d.next = false;
            self.probe_edge_r.d.next = false;
            self.filter_r.d.next = self.filter_reset.val();
            self.index_seen_r.d.next = false;
            self.probe_seen_r.d.next = false;
            self.rd_ea.d.next = 0.into();
        }
    }
}
