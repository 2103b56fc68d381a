//! The contract run of a board top through its pins (Icarus Verilog).
//!
//! ```text
//!   tb: oscillator/ECLKOUT ─▶ jcservo_top ◀─▶ emif_ed (TB drives only while writing)
//!       DSP bus-functional model with the minimum EMIF timing (`emif`), on a
//!       100 MHz EMIF clock unrelated to the core clock (asynchronous boards)
//!       or TB_DSP_OUTPUT_DELAY_NS after ECLKOUT's rising edges (synchronous
//!       boards: the top samples each change at the next edge); it sees `ed`
//!       through the pad budget t_pad and latches a read t_su before ARE
//!       rises (the budgets the timing is derived with)
//!       encoder A/B stepping, SPI frame capture on dac_*, dsp_irq ticks
//! ```
//!
//! Checks, each against SPEC §2: the core clock period is within 0.5 % of
//! `1/core_hz` (the PLL stand-in or ECLKOUT); ID reads 0x4A435356; DAC_LIMIT written and
//! read back through the inout bus; 10 forward and 3 backward quadrature
//! steps give POSITION 10 then 7 after the following ticks; with OUT_EN a
//! DAC_CODE write sends frame 0x039000 (command 0011, code 0x9000) and
//! `drv_enable_n` falls; 1200 back-to-back TICK_TIME reads across ticks
//! each read a whole snapshot, no read word changing while driven (SPEC
//! §2.1); at the end of every read hold the bus is released as the DSP
//! sees it (t_pad after the pads); `drv_pump` toggles while armed; a WATCHDOG write
//! while armed is ignored and sets STATUS.WR_LOCKED (SPEC §2.1); with
//! WATCHDOG = 2 (written before arming) and no further DAC_CODE write the
//! watchdog latches FAULT: `drv_enable_n` rises, `dac_clr_n` pulses low,
//! `drv_pump` holds 0, STATUS shows WDT_TRIP and FAULT, CONTROL reads
//! OUT_EN = 0, and a midscale frame 0x038000 goes out. The bench prints
//! `CONTRACT PASS` or `CONTRACT FAIL <what>` lines; run with `+first_fail`
//! it ends at the first failure (the bus left driven after a read hold
//! included), which is all a run expected to fail needs.

use super::emif::{EmifTiming, DSP_READ_SETUP_NS, PAD_NS};
use super::{clock_port, Board, BusClocking};

/// EMIF clock of the bus-functional model on asynchronous boards (Hz).
pub const TB_EMIF_HZ: f64 = 100e6;

/// On synchronous boards the bus-functional model changes its outputs this
/// long after ECLKOUT rises (ns). Not the C6713's output-delay figure
/// (jcservo has no data sheet for it): any delay between the input
/// register's hold and T minus its setup gives the same cycles, which is
/// what the timing derivation assumes (`emif`: sampled at the next edge).
pub const TB_DSP_OUTPUT_DELAY_NS: f64 = 1.0;

/// The test bench for `board` (core clock `core_hz`) using EMIF phases `t`.
pub fn contract_tb(board: &Board, core_hz: f64, t: EmifTiming) -> String {
    let mut s = dut(board);
    s.push_str(&bus_tasks(board.bus, t));
    s.push_str(MODELS);
    let cyc_ps = match board.bus {
        BusClocking::Asynchronous => 1e12 / TB_EMIF_HZ,
        BusClocking::Synchronous => 1e12 / board.clock_in_hz,
    };
    s.push_str(&checks(core_hz, cyc_ps, t));
    s
}

/// The bench's pins, the board's oscillator (or ECLKOUT), the top under
/// test and the `fail` task.
fn dut(board: &Board) -> String {
    let half_ps = (0.5e12 / board.clock_in_hz).round() as u64;
    format!(
        r#"`timescale 1ps / 1ps
`default_nettype none
module tb;
    reg clk_in = 1'b0;
    always #({half_ps}) clk_in = ~clk_in;
    reg enc_a = 1'b0, enc_b = 1'b0, enc_z = 1'b0, probe = 1'b0;
    reg ce_n = 1'b1, aoe_n = 1'b1, are_n = 1'b1, awe_n = 1'b1;
    reg [4:0] ea = 5'd0;
    reg [31:0] dsp_d = 32'd0;
    reg dsp_drive = 1'b0;
    wire [31:0] ed;
    assign ed = dsp_drive ? dsp_d : 32'bz;
    wire dac_sclk, dac_sync_n, dac_sdin, dsp_irq, drv_enable_n, drv_pump, dac_clr_n;
    jcservo_top dut (
        .{clk}(clk_in), .enc_a(enc_a), .enc_b(enc_b), .enc_z(enc_z), .probe(probe),
        .emif_ce_n(ce_n), .emif_aoe_n(aoe_n), .emif_are_n(are_n), .emif_awe_n(awe_n),
        .emif_ea(ea), .emif_ed(ed),
        .dac_sclk(dac_sclk), .dac_sync_n(dac_sync_n), .dac_sdin(dac_sdin),
        .dsp_irq(dsp_irq), .drv_enable_n(drv_enable_n), .drv_pump(drv_pump),
        .dac_clr_n(dac_clr_n)
    );
    integer fails = 0;
    task fail(input [8*48-1:0] what, input [31:0] got, input [31:0] want);
        begin
            $display("CONTRACT FAIL %0s: got %h want %h", what, got, want);
            fails = fails + 1;
            if ($test$plusargs("first_fail")) $finish;
        end
    endtask
"#,
        clk = clock_port(board.bus),
    )
}

/// The DSP's bus cycles: `cyc` (one EMIF clock), `wr` and `rd` with the
/// phases of `t`; the DSP sees the bus `PAD_NS` after the pads (`ed_pad`)
/// and latches a read word that has been stable there `DSP_READ_SETUP_NS`
/// before ARE rises (`ed_latch`: both inertial, so a word that changed
/// within the window is not latched).
fn bus_tasks(bus: BusClocking, t: EmifTiming) -> String {
    let cyc = match bus {
        BusClocking::Asynchronous => format!("#({})", (1e12 / TB_EMIF_HZ).round() as u64),
        BusClocking::Synchronous => format!(
            "begin @(posedge clk_in); #({}); end",
            (TB_DSP_OUTPUT_DELAY_NS * 1e3).round() as u64
        ),
    };
    let pad_ps = (PAD_NS * 1e3).round() as u64;
    let latch_ps = ((PAD_NS + DSP_READ_SETUP_NS) * 1e3).round() as u64;
    format!(
        r#"    wire [31:0] ed_pad, ed_latch;
    assign #({pad_ps}) ed_pad = ed;
    assign #({latch_ps}) ed_latch = ed;
    integer busy = 0;
    task cyc(input integer n);
        integer k;
        begin
            for (k = 0; k < n; k = k + 1) {cyc};
        end
    endtask
    task wr(input [4:0] a, input [31:0] d);
        begin
            ea = a; dsp_d = d; dsp_drive = 1'b1; ce_n = 1'b0;
            cyc({ws});
            awe_n = 1'b0;
            cyc({wt});
            awe_n = 1'b1;
            cyc({wh});
            ce_n = 1'b1; dsp_drive = 1'b0;
            cyc(2);
        end
    endtask
    // SPEC §2.1: once the FPGA drives a read's word it does not change
    // until it releases the bus: sampled every bus cycle of the strobe,
    // `torn` counts changes of a fully driven word (no z/x bit)
    reg rd_seen = 1'b0;
    reg [31:0] rd_first = 32'd0;
    integer torn = 0;
    task rd(input [4:0] a, output [31:0] d);
        integer k;
        begin
            ea = a; ce_n = 1'b0; aoe_n = 1'b0;
            cyc({rs});
            rd_seen = 1'b0;
            are_n = 1'b0;
            for (k = 0; k < {rt}; k = k + 1) begin
                cyc(1);
                if (^ed !== 1'bx) begin
                    if (!rd_seen) begin rd_first = ed; rd_seen = 1'b1; end
                    else if (ed !== rd_first) torn = torn + 1;
                end
            end
            d = ed_latch;
            are_n = 1'b1;
            cyc({rh});
            if (ed_pad !== 32'bz) begin
                busy = busy + 1;
                if ($test$plusargs("first_fail")) fail("bus driven after the read hold", busy, 0);
            end
            aoe_n = 1'b1; ce_n = 1'b1;
            cyc(2);
        end
    endtask
"#,
        ws = t.write_setup,
        wt = t.write_strobe,
        wh = t.write_hold,
        rs = t.read_setup,
        rt = t.read_strobe,
        rh = t.read_hold,
    )
}

/// The encoder stepping task and the DAC frame capture.
const MODELS: &str = r#"    // Quadrature: (A,B) 00 -> 10 -> 11 -> 01 -> 00 counts +1 per step.
    reg [1:0] q = 2'b00;
    task step(input fwd);
        begin
            case ({q, fwd})
                3'b001: q = 2'b10; 3'b101: q = 2'b11; 3'b111: q = 2'b01; 3'b011: q = 2'b00;
                3'b000: q = 2'b01; 3'b010: q = 2'b11; 3'b110: q = 2'b10; 3'b100: q = 2'b00;
            endcase
            enc_a = q[1]; enc_b = q[0];
            #2000000;
        end
    endtask
    // DAC frames: 24 bits sampled on SCLK falling edges while SYNC_N is low.
    reg [23:0] sh = 24'd0, last_frame = 24'd0;
    integer nb = 0, frames = 0;
    reg in_frame = 1'b0;
    always @(negedge dac_sync_n) begin nb = 0; in_frame = 1'b1; end
    always @(negedge dac_sclk) if (!dac_sync_n) begin sh = {sh[22:0], dac_sdin}; nb = nb + 1; end
    always @(posedge dac_sync_n) if (in_frame) begin
        if (nb != 24) fail("frame length", nb, 24);
        last_frame = sh; frames = frames + 1; in_frame = 1'b0;
    end
    // drv_pump edges and dac_clr_n pulses, counted
    integer pump_edges = 0, clr_pulses = 0;
    always @(posedge drv_pump) pump_edges = pump_edges + 1;
    always @(negedge dac_clr_n) clr_pulses = clr_pulses + 1;
    reg [31:0] v, tc_first;
    integer i, f0;
    realtime tc0, tc1;
"#;

/// The checks, in order, the bus released after every read hold, then
/// `CONTRACT PASS` (the core clock period is checked against `core_hz`).
fn checks(core_hz: f64, cyc_ps: f64, t: EmifTiming) -> String {
    format!(
        "    initial begin\n{}{}{}        if (busy != 0) fail(\"bus driven after the read hold\", busy, 0);\n        \
         if (fails == 0) $display(\"CONTRACT PASS frames=%0d\", frames);\n        \
         $finish;\n    end\nendmodule\n`default_nettype wire\n",
        clock_id_and_counts(core_hz),
        whole_reads(core_hz, cyc_ps, t),
        arming_and_faults()
    )
}

/// The core clock's period, ID, DAC_LIMIT read back, POSITION after steps.
fn clock_id_and_counts(core_hz: f64) -> String {
    format!(
        r#"        #15000000;
        @(posedge dut.u_core.clk) tc0 = $realtime;
        repeat (900) @(posedge dut.u_core.clk);
        tc1 = $realtime;
        // Core clock within 0.5 % of the configured one.
        if ((tc1 - tc0) / 900.0 < {tmin} || (tc1 - tc0) / 900.0 > {tmax})
            fail("core clock period (ps)", (tc1 - tc0) / 900.0, {tnom});
        #5000000;
        rd(5'h00, v);
        if (v !== 32'h4A435356) fail("ID", v, 32'h4A435356);
        wr(5'h09, 32'h00001234);
        rd(5'h09, v);
        if (v !== 32'h00001234) fail("DAC_LIMIT read back", v, 32'h1234);
        wr(5'h09, 32'd18022);
        for (i = 0; i < 10; i = i + 1) step(1'b1);
        @(posedge dsp_irq); @(posedge dsp_irq); #1000000;
        rd(5'h04, v);
        if (v !== 32'd10) fail("POSITION after 10 steps", v, 10);
        for (i = 0; i < 3; i = i + 1) step(1'b0);
        @(posedge dsp_irq); @(posedge dsp_irq); #1000000;
        rd(5'h04, v);
        if (v !== 32'd7) fail("POSITION after 3 back", v, 7);
"#,
        tnom = (1e12 / core_hz).round() as u64,
        tmin = (1e12 / core_hz / 1.005).floor() as u64,
        tmax = (1e12 / core_hz * 1.005).ceil() as u64,
    )
}

/// A tick at every offset inside a read strobe: every TICK_TIME read is a
/// whole snapshot and no word changes while driven; the safety outputs
/// disarmed.
fn whole_reads(core_hz: f64, cyc_ps: f64, t: EmifTiming) -> String {
    let sdiv = jcservo_model::config::CoreConfig::default().sample_div;
    // a read started `j` bus cycles (j = 0..=rt + 6) before the next tick's
    // strobe position: the tick lands at every offset of the strobe and
    // of the board's synchroniser stages
    let period_ps = (f64::from(sdiv) * 1e12 / core_hz).round() as u64;
    let setup_ps = (f64::from(t.read_setup) * cyc_ps).round() as u64;
    let offsets = t.read_strobe + 6;
    format!(
        r#"        // a tick at every offset inside a read strobe: every TICK_TIME read
        // is a whole snapshot (a multiple of the sample period from the
        // first) and no word changes while driven
        rd(5'h0C, tc_first);
        for (i = 0; i < {offsets}; i = i + 1) begin
            @(posedge dsp_irq);
            #({period_ps} - {lead0} - i * {cyc});
            rd(5'h0C, v);
            if ((v - tc_first) % 32'd{sdiv} != 0) fail("TICK_TIME read whole", v, tc_first);
        end
        if (v == tc_first) fail("reads spanned ticks", v, tc_first + {sdiv});
        if (torn != 0) fail("read words changed while driven", torn, 0);
        if (drv_enable_n !== 1'b1) fail("drv_enable_n disarmed", drv_enable_n, 1);
        if (dac_clr_n !== 1'b1 || drv_pump !== 1'b0) fail("dac_clr_n, drv_pump disarmed", {{dac_clr_n, drv_pump}}, 2);
"#,
        lead0 = setup_ps,
        cyc = cyc_ps.round() as u64,
    )
}

/// Arming, a DAC frame, the WATCHDOG lock, the pump, then the watchdog's
/// fault: drive off, one CLEAR pulse, OUT_EN cleared, midscale.
fn arming_and_faults() -> &'static str {
    r#"        wr(5'h0A, 32'd2);
        wr(5'h02, 32'h00000001);
        f0 = frames;
        wr(5'h08, 32'h00009000);
        #5000000;
        if (frames <= f0) fail("no DAC frame after DAC_CODE", frames, f0 + 1);
        if (last_frame !== 24'h039000) fail("DAC frame", last_frame, 24'h039000);
        if (drv_enable_n !== 1'b0) fail("drv_enable_n armed", drv_enable_n, 0);
        rd(5'h03, v);
        if (v[5] !== 1'b1) fail("STATUS.ARMED", v, 32'h20);
        wr(5'h0A, 32'd7);
        rd(5'h0A, v);
        if (v !== 32'd2) fail("WATCHDOG locked while armed", v, 2);
        rd(5'h03, v);
        if (v[6] !== 1'b1) fail("STATUS.WR_LOCKED", v, 32'h60);
        for (i = 0; i < 4; i = i + 1) @(posedge dsp_irq);
        #5000000;
        if (pump_edges < 2) fail("drv_pump toggling while armed", pump_edges, 2);
        if (drv_enable_n !== 1'b1) fail("drv_enable_n after watchdog", drv_enable_n, 1);
        if (clr_pulses !== 1) fail("dac_clr_n pulses at the fault", clr_pulses, 1);
        if (drv_pump !== 1'b0) fail("drv_pump after the fault", drv_pump, 0);
        rd(5'h03, v);
        if (v[1] !== 1'b1 || v[4] !== 1'b1) fail("STATUS WDT_TRIP|FAULT", v, 32'h12);
        rd(5'h02, v);
        if (v[0] !== 1'b0) fail("CONTROL.OUT_EN cleared by the fault", v, 0);
        if (last_frame !== 24'h038000) fail("midscale frame", last_frame, 24'h038000);
        if (frames < 3) fail("frames (control, midscale, code, ...)", frames, 3);
"#
}
