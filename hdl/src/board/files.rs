//! The files of `DIR/top/` for a board: the top in both languages, the
//! constraints, the pin table, the build script and (iCE40 with a PLL) the
//! simulation-only PLL stand-in.
//!
//! ```text
//!   top/verilog/jcservo_top.v   top/verilog/files.f     (synthesis list: ../../verilog/* + top)
//!   top/vhdl/jcservo_top.vhd    top/vhdl/files_vhdl.txt
//!   top/jcservo.pcf | top/jcservo.xdc    top/pins.md    top/build.sh [+ top/build.tcl]
//!   top/sim/sb_pll40_core_sim.v          (SIM ONLY: never in a synthesis list)
//!   top/lint/<PRIMITIVE>.v  top/lint/lint_stubs.vhd   (LINT ONLY stubs)   top/lint.sh
//! ```
//!
//! Paths in the file lists are relative to the list's own directory.

use super::{top, Board, BusClocking, ClockGen, Family};
use crate::emit::{print_modules, Emitted, EmittedFile, Header, Lang};
use jcservo_model::core::CoreIn;

/// One generated file: path relative to `DIR/top/` and contents.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopFile {
    /// Relative path (`verilog/jcservo_top.v`).
    pub path: String,
    /// Contents.
    pub contents: String,
}

/// Everything generated for one board.
#[derive(Debug, Clone)]
pub struct TopSet {
    /// The board.
    pub board: Board,
    /// Its clock settings.
    pub clock: ClockGen,
    /// The top in Verilog (one file).
    pub verilog: Emitted,
    /// The top in VHDL (one file).
    pub vhdl: Emitted,
    /// All files of `DIR/top/`.
    pub files: Vec<TopFile>,
}

/// The VHDL lint stubs (GHDL), beside the Verilog ones in `lint/`.
pub const LINT_STUBS_VHDL: &str = "lint/lint_stubs.vhd";
/// The lint script: Verilator `-Wall` on the top with the lint stubs.
pub const LINT_SH: &str = "lint.sh";

/// The LINT ONLY stubs of `board`'s top (Verilog, VHDL) and `lint.sh`.
fn lint_files(board: &Board) -> Vec<TopFile> {
    let mut v: Vec<TopFile> = super::stubs::verilog_files(board)
        .into_iter()
        .map(|(path, contents)| TopFile { path, contents })
        .collect();
    v.push(TopFile {
        path: LINT_STUBS_VHDL.into(),
        contents: super::stubs::vhdl(board),
    });
    v.push(TopFile {
        path: LINT_SH.into(),
        contents: lint_script(),
    });
    v
}

/// `lint.sh`: Verilator `-Wall` (no waivers) on the core, the top and the
/// lint-only stubs of the vendor primitives; GHDL likewise when present.
fn lint_script() -> String {
    "#!/bin/sh\n\
     # Lint the board top as the jcservo tests do: Verilator -Wall, no waivers,\n\
     # the vendor primitives replaced by the LINT ONLY stubs in lint/ (never\n\
     # simulate or synthesise with them); then GHDL on the VHDL, if installed.\n\
     set -e\n\
     cd \"$(dirname \"$0\")\"\n\
     verilator --lint-only -Wall --top-module jcservo_top lint/*.v \\\n\
     \x20   $(sed 's|^|verilog/|' verilog/files.f)\n\
     echo \"verilator: clean\"\n\
     if command -v ghdl >/dev/null; then\n\
     \x20   w=$(mktemp -d)\n\
     \x20   ghdl -a --std=08 --workdir=\"$w\" lint/lint_stubs.vhd $(sed 's|^|vhdl/|' vhdl/files_vhdl.txt)\n\
     \x20   ghdl -e --std=08 --workdir=\"$w\" jcservo_top\n\
     \x20   rm -rf \"$w\"\n\
     \x20   echo \"ghdl: clean\"\n\
     fi\n"
        .into()
}

/// Name of the simulation-only PLL model file.
pub const SIM_PLL_FILE: &str = "sim/sb_pll40_core_sim.v";

/// Generates the top set for `board` around `core` (the core's emitted
/// Verilog and VHDL, as `emit::emit_all` returns them) at `core_hz`.
pub fn generate(
    board: &Board,
    core_hz: f64,
    core: &[Emitted],
    header: &Header,
) -> Result<TopSet, String> {
    let clock = board.validate(core_hz).map_err(|e| e.to_string())?;
    let core_v = core
        .iter()
        .find(|e| e.lang == Lang::Verilog)
        .ok_or("the core's Verilog is needed")?;
    let core_x = core
        .iter()
        .find(|e| e.lang == Lang::Vhdl)
        .ok_or("the core's VHDL is needed")?;
    let m = top::build(board, clock, &core_v.top_ports).map_err(|e| e.to_string())?;
    let mut h = header.clone();
    h.lines.push(format!("board = {}", board.name));
    h.lines
        .push(format!("clock = {}", clock_line(board, clock)));
    let verilog = print_modules(std::slice::from_ref(&m), Lang::Verilog, &h, false);
    let vhdl = print_modules(std::slice::from_ref(&m), Lang::Vhdl, &h, false);
    let mut files = vec![];
    let mut add = |path: &str, contents: String| {
        files.push(TopFile {
            path: path.into(),
            contents,
        })
    };
    let list = |core: &Emitted, top: &EmittedFile, dir: &str| -> String {
        let mut s = String::new();
        for f in &core.files {
            s.push_str(&format!("../../{dir}/{}\n", f.name));
        }
        s.push_str(&format!("{}\n", top.name));
        s
    };
    add(
        &format!("verilog/{}", verilog.files[0].name),
        verilog.files[0].contents.clone(),
    );
    add(
        "verilog/files.f",
        list(core_v, &verilog.files[0], "verilog"),
    );
    add(
        &format!("vhdl/{}", vhdl.files[0].name),
        vhdl.files[0].contents.clone(),
    );
    add("vhdl/files_vhdl.txt", list(core_x, &vhdl.files[0], "vhdl"));
    add("pins.md", pin_table(board, clock, core_hz));
    match board.family {
        Family::Ice40 => {
            add("jcservo.pcf", pcf(board));
            add("build.sh", ice40_script(board, core_hz));
            if matches!(clock, ClockGen::Ice40(_)) {
                add(SIM_PLL_FILE, SIM_PLL.to_string());
            }
        }
        Family::Xilinx7 => {
            add("jcservo.xdc", xdc(board, core_hz));
            add("build.tcl", vivado_tcl(board));
            add(
                "build.sh",
                "#!/bin/sh\n# Vivado batch build (Vivado is not part of the jcservo test machine).\n\
                 set -e\ncd \"$(dirname \"$0\")\"\nvivado -mode batch -source build.tcl\n"
                    .into(),
            );
        }
    }
    files.extend(lint_files(board));
    Ok(TopSet {
        board: board.clone(),
        clock,
        verilog,
        vhdl,
        files,
    })
}

/// One line describing the clock settings.
pub fn clock_line(board: &Board, clock: ClockGen) -> String {
    let fin = board.clock_in_hz;
    match clock {
        ClockGen::Direct => format!("{:.3} MHz straight from the clock pin", fin / 1e6),
        ClockGen::Ice40(p) => format!(
            "SB_PLL40_CORE {:.3} MHz: DIVR={} DIVF={} DIVQ={} FILTER_RANGE={} (PFD {:.3} MHz, VCO {:.3} MHz) -> {:.4} MHz",
            fin / 1e6,
            p.divr,
            p.divf,
            p.divq,
            p.filter_range,
            p.f_pfd(fin) / 1e6,
            p.f_vco(fin) / 1e6,
            p.f_out(fin) / 1e6
        ),
        ClockGen::Mmcm(m) => format!(
            "MMCME2_BASE {:.3} MHz: DIVCLK_DIVIDE={} CLKFBOUT_MULT_F={} CLKOUT0_DIVIDE_F={} (VCO {:.3} MHz) -> {:.4} MHz",
            fin / 1e6,
            m.divclk,
            m.mult,
            m.div,
            m.f_vco(fin) / 1e6,
            m.f_out(fin) / 1e6
        ),
    }
}

/// The Markdown pin table: clocking, the EMIF timing, the safety pins'
/// pull resistors, then every pin.
pub fn pin_table(board: &Board, clock: ClockGen, core_hz: f64) -> String {
    let mut s = format!("# {} pin map\n\n{}\n\n", board.name, board.title);
    s.push_str(&format!(
        "Core clock {:.3} MHz: {}.\nBus clocking: {}.\n\n",
        core_hz / 1e6,
        clock_line(board, clock),
        match board.bus {
            BusClocking::Synchronous if board.sb_io_input_registers() =>
                "synchronous (the core runs on the DSP's ECLKOUT; strobes, address and data registered in the SB_IO input registers)",
            BusClocking::Synchronous => "synchronous (the core runs on the DSP's ECLKOUT)",
            BusClocking::Asynchronous =>
                "asynchronous (strobes through 2-FF synchronisers, address and data through aligned stages)",
        }
    ));
    s.push_str(&emif_section(board, core_hz));
    s.push_str(&safety_section(board));
    s.push_str(&encoder_section(board));
    s.push_str("## Pins\n\n| port | bit | pin | on the board |\n|---|---|---|---|\n");
    for a in &board.pins {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            a.port,
            a.bit.map_or("-".to_string(), |b| b.to_string()),
            a.pin,
            board.location_of(&a.pin)
        ));
    }
    s
}

/// The EMIF timing section of `pins.md`.
fn emif_section(board: &Board, core_hz: f64) -> String {
    let e = board.emif(core_hz);
    let (t, p) = (e.timing, e.pipeline);
    let mut s = format!(
        "## EMIF timing the firmware must program\n\n\
         In EMIF clock cycles at {:.0} MHz{}. The top delays the strobes, address and \
         write data by {} core cycle(s) and the read data and its enable by {} (I/O-cell \
         registers); the figures allow {} ns of pad delay and the C6713's {} ns read setup. \
         The same figures are `JCSERVO_EMIF_*` in `../jcservo_regs.h` and a section of \
         `../jcservo_regs.md`.\n\n",
        e.emif_hz / 1e6,
        match board.bus {
            BusClocking::Asynchronous => " (enough at any slower EMIF clock)",
            BusClocking::Synchronous => " (ECLKOUT, the core clock)",
        },
        p.input_stages,
        p.output_stages,
        super::emif::PAD_NS,
        super::emif::DSP_READ_SETUP_NS,
    );
    s.push_str("| access | setup | strobe | hold |\n|---|---|---|---|\n");
    s.push_str(&format!(
        "| read | {} | {} | {} |\n| write | {} | {} | {} |\n\n",
        t.read_setup, t.read_strobe, t.read_hold, t.write_setup, t.write_strobe, t.write_hold
    ));
    s
}

/// The core's asynchronous encoder-side inputs (SPEC §2, §2.2).
fn encoder_inputs() -> [&'static str; 4] {
    let i = CoreIn::NAME;
    [i.enc_a, i.enc_b, i.enc_z, i.probe]
}

/// The encoder inputs' electrical standard section of `pins.md`.
fn encoder_section(board: &Board) -> String {
    let std = match board.family {
        Family::Ice40 => "3.3 V LVCMOS (the breakout's I/O banks at 3.3 V)",
        Family::Xilinx7 => "LVCMOS33",
    };
    let mut s = format!(
        "## Encoder and probe inputs: electrical standard\n\n\
         Every pin below is a single-ended {std} input, asynchronous to the core clock \
         (synchronised and filtered inside the core). A servo driver's A/B/Z encoder \
         outputs are RS-422 differential line drivers (e.g. the Mitsubishi MR-J2S's \
         LA/LAR, LB/LBR, LZ/LZR): bring each pair in through an RS-422 receiver powered \
         from 3.3 V (AM26LV32 class, 100 Ω termination at the receiver), never straight \
         to the pin. A touch probe or home switch is usually a 24 V PNP/NPN output or a \
         dry contact: bring it in through an optocoupler (or a divider and a Schmitt \
         buffer) to 3.3 V; the core's filter (ENC_CONFIG.FILTER) removes contact bounce \
         shorter than the filter, and ENC_CONFIG.PROBE_EDGE picks the edge.\n\n\
         | port | pin | signal |\n|---|---|---|\n"
    );
    let what = [
        "encoder A (RS-422 receiver output)",
        "encoder B (RS-422 receiver output)",
        "encoder index Z (RS-422 receiver output)",
        "probe / home switch (opto or level shifter output)",
    ];
    for (port, w) in encoder_inputs().iter().zip(what) {
        s.push_str(&format!(
            "| `{port}` | {} | {w} |\n",
            board.pin_of(port).unwrap_or("?")
        ));
    }
    s.push('\n');
    s
}

/// The safety pins' pull resistors section of `pins.md`.
fn safety_section(board: &Board) -> String {
    let mut s = String::from(
        "## Safety pins: external pull resistors\n\n\
         While the FPGA configures (or with a blank flash) its pins float or are pulled up \
         weakly; these resistors hold the drive off until the core drives the pin.\n\n\
         | port | pin | resistor | why |\n|---|---|---|---|\n",
    );
    for p in super::safety::safety_pins(board) {
        s.push_str(&format!(
            "| `{}` | {} | {} ≤ {} | {} |\n",
            p.port,
            board.pin_of(p.port).unwrap_or("?"),
            p.pull.as_str(),
            super::safety::ohms_text(p.max_ohms),
            p.why
        ));
    }
    s.push('\n');
    s
}

fn pcf(board: &Board) -> String {
    let mut s = format!(
        "# {} pin constraints (nextpnr-ice40 / icetime)\n",
        board.name
    );
    for a in &board.pins {
        s.push_str(&format!("set_io {} {}\n", a.signal(), a.pin));
    }
    s
}

fn xdc(board: &Board, core_hz: f64) -> String {
    let mut s = format!(
        "# {} constraints (Vivado). Untested here: Vivado is not available on the\n\
         # jcservo test machine; the top is checked with Yosys synth_xilinx and lint.\n\n\
         # Pins and I/O standard.\n",
        board.name
    );
    for a in &board.pins {
        s.push_str(&format!(
            "set_property -dict {{ PACKAGE_PIN {} IOSTANDARD {} }} [get_ports {{ {} }}]\n",
            a.pin,
            board.io_standard,
            a.signal()
        ));
    }
    s.push_str(&xdc_timing(board, core_hz));
    s
}

/// The clock, input, output and I/O-cell constraints of the XDC.
fn xdc_timing(board: &Board, core_hz: f64) -> String {
    use super::emif::{DSP_READ_SETUP_NS, PAD_NS};
    let cp = super::clock_port(board.bus);
    let t_ns = 1e9 / core_hz;
    format!(
        "\n# Clock: the oscillator; Vivado derives the MMCM output ({mhz:.3} MHz, clk_core).\n\
         create_clock -name clk_in -period {pin:.3} [get_ports {{ {cp} }}]\n\
         set clk_core [get_clocks -of_objects [get_pins u_mmcm/CLKOUT0]]\n\
         \n\
         # EMIF inputs: asynchronous to the core clock. The strobes enter 2-FF\n\
         # synchronisers (ASYNC_REG), address and write data two aligned stages; the\n\
         # firmware's EMIF timing allows {pad} ns from a pin to its first stage, so bound\n\
         # that path (data path only: no clock relation to time against).\n\
         set_max_delay -datapath_only -from [get_ports {{ emif_ce_n emif_aoe_n emif_are_n emif_awe_n emif_ea[*] emif_ed[*] }}] {pad:.3}\n\
         \n\
         # Encoder A/B/Z and probe: asynchronous, synchronised and filtered inside the core.\n\
         set_false_path -from [get_ports {{ {enc} }}]\n\
         \n\
         # Read data and its enable: the firmware's read strobe allows {pad} ns from the\n\
         # core clock edge to valid data at the pin ({su} ns C6713 read setup counted in\n\
         # the strobe), i.e. an output delay of T - {pad} ns = {od:.3} ns on the {t:.3} ns clock.\n\
         set_output_delay -clock $clk_core -max {od:.3} [get_ports {{ emif_ed[*] }}]\n\
         set_output_delay -clock $clk_core -min 0.000 [get_ports {{ emif_ed[*] }}]\n\
         \n\
         # Read data and its enable in I/O-cell registers: one I register and one T\n\
         # register per pin (ed_o_q, ed_t_q), packed into the OLOGIC of each IOB.\n\
         set_property IOB TRUE [get_ports {{ emif_ed[*] }}]\n\
         \n\
         # DAC SPI, interrupt and enable: slow or level outputs, no timing relation.\n\
         set_false_path -to [get_ports {{ dac_* dsp_irq drv_* }}]\n",
        mhz = core_hz / 1e6,
        enc = encoder_inputs().join(" "),
        pin = 1e9 / board.clock_in_hz,
        pad = PAD_NS,
        su = DSP_READ_SETUP_NS,
        od = t_ns - PAD_NS,
        t = t_ns,
    )
}

fn vivado_tcl(board: &Board) -> String {
    format!(
        "# Vivado batch build for {name}: vivado -mode batch -source build.tcl\n\
         # Untested here (Vivado is not installed on the jcservo test machine).\n\
         set here [file dirname [info script]]\n\
         foreach f [split [string trim [read [open $here/verilog/files.f]]] \"\\n\"] {{\n\
         \x20   read_verilog $here/verilog/$f\n\
         }}\n\
         read_xdc $here/jcservo.xdc\n\
         # keep one T register per pin: equal registers merged could not all sit in IOBs\n\
         synth_design -top {top} -part {part} -keep_equivalent_registers\n\
         opt_design\nplace_design\nroute_design\n\
         report_utilization -file $here/utilisation.rpt\n\
         report_timing_summary -file $here/timing.rpt\n\
         write_bitstream -force $here/jcservo.bit\n",
        name = board.name,
        top = top::TOP_NAME,
        part = board.device
    )
}

fn ice40_script(board: &Board, core_hz: f64) -> String {
    format!(
        "#!/bin/sh\n# {name}: Yosys -> nextpnr-ice40 -> icepack -> icetime (package fpga-icestorm).\n\
         # `jcservo build --board {name} --out DIR` runs the same steps and checks the timing.\n\
         set -e\ncd \"$(dirname \"$0\")\"\n\
         yosys -q -p \"read_verilog -noautowire $(sed 's|^|verilog/|' verilog/files.f | tr '\\n' ' '); synth_ice40 -top {top} -json jcservo.json\"\n\
         nextpnr-ice40 --{dev} --package {pkg} --json jcservo.json --pcf jcservo.pcf --asc jcservo.asc --freq {mhz} --seed 1\n\
         icepack jcservo.asc jcservo.bin\n\
         icetime -d {dev} -P {pkg} -p jcservo.pcf -t -r timing.rpt jcservo.asc\n",
        name = board.name,
        top = top::TOP_NAME,
        dev = board.device,
        pkg = board.package,
        mhz = (core_hz / 1e6).round()
    )
}

/// The simulation-only behavioural `SB_PLL40_CORE` (see [`SIM_PLL_FILE`]).
pub const SIM_PLL: &str = r#"// SIM ONLY -- behavioural stand-in for the iCE40 SB_PLL40_CORE. NOT FOR SYNTHESIS:
// it is in no synthesis file list (synth_ice40 maps the real primitive).
// Yosys ships SB_PLL40_CORE as a black box, so a simulation needs this model.
// It measures the REFERENCECLK period and makes PLLOUTCORE = PLLOUTGLOBAL at
// f_ref * (DIVF+1) / ((DIVR+1) * 2^DIVQ) (SIMPLE feedback), and raises LOCK
// LOCK_REF_CYCLES reference cycles after RESETB went high.
`timescale 1ps / 1ps
`default_nettype none
module SB_PLL40_CORE (
    input  wire REFERENCECLK,
    output reg  PLLOUTCORE = 1'b0,
    output wire PLLOUTGLOBAL,
    output reg  LOCK = 1'b0,
    input  wire BYPASS,
    input  wire RESETB
);
    parameter FEEDBACK_PATH = "SIMPLE";
    parameter [3:0] DIVR = 4'b0000;
    parameter [6:0] DIVF = 7'b0000000;
    parameter [2:0] DIVQ = 3'b001;
    parameter [2:0] FILTER_RANGE = 3'b001;
    parameter integer LOCK_REF_CYCLES = 24;
    realtime t_last = 0.0;
    realtime t_ref = 0.0;
    integer n_ref = 0;
    always @(posedge REFERENCECLK) begin
        if (t_last > 0.0) t_ref = $realtime - t_last;
        t_last = $realtime;
        if (!RESETB) begin
            n_ref = 0;
            LOCK <= 1'b0;
        end else if (n_ref < LOCK_REF_CYCLES) begin
            n_ref = n_ref + 1;
        end else begin
            LOCK <= 1'b1;
        end
    end
    realtime half = 0.0;
    initial begin
        wait (t_ref > 0.0);
        forever begin
            half = t_ref * (DIVR + 1) * (1 << DIVQ) / (DIVF + 1) / 2.0;
            #(half) PLLOUTCORE = ~PLLOUTCORE;
        end
    end
    assign PLLOUTGLOBAL = PLLOUTCORE;
    wire unused_sim = &{1'b0, BYPASS, 1'b0};
endmodule
`default_nettype wire
"#;
