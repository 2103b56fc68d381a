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

mod logic;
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
