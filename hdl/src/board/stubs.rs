//! LINT ONLY: port-exact black-box stand-ins for the vendor primitives the
//! board tops instantiate, so Verilator, Yosys and GHDL can check a top
//! without the vendor libraries. Never simulate or synthesise with them
//! (the simulation uses Yosys's `SB_IO` model and the sim-only PLL in
//! [`super::files::SIM_PLL`]; synthesis maps the real primitives).
//!
//! Rules: `SB_IO` has the ports the board's top connects: `INPUT_CLK`
//! only on a board whose SB_IOs register their inputs
//! ([`Board::sb_io_input_registers`]), so that Verilator `-Wall` sees no
//! unconnected stub port on any board.

use super::Board;

/// One Verilog lint stub: module name, parameter list text, ports
/// (direction, name).
type Stub = (
    &'static str,
    &'static str,
    &'static [(&'static str, &'static str)],
);

/// `SB_IO`, `SB_GB_IO`, `SB_PLL40_CORE`, `IOBUF`, `BUFG` and `MMCME2_BASE`.
const STUBS: [Stub; 6] = [
    (
        "SB_IO",
        "parameter [5:0] PIN_TYPE = 6'b000000, parameter [0:0] PULLUP = 1'b0",
        &[
            ("inout", "PACKAGE_PIN"),
            ("input", "OUTPUT_CLK"),
            ("input", "OUTPUT_ENABLE"),
            ("input", "D_OUT_0"),
            ("output", "D_IN_0"),
        ],
    ),
    (
        "SB_GB_IO",
        "parameter [5:0] PIN_TYPE = 6'b000000",
        &[("input", "PACKAGE_PIN"), ("output", "GLOBAL_BUFFER_OUTPUT")],
    ),
    (
        "SB_PLL40_CORE",
        "parameter FEEDBACK_PATH = \"SIMPLE\", parameter [3:0] DIVR = 4'b0000, \
         parameter [6:0] DIVF = 7'b0000000, parameter [2:0] DIVQ = 3'b000, \
         parameter [2:0] FILTER_RANGE = 3'b000",
        &[
            ("input", "REFERENCECLK"),
            ("output", "PLLOUTGLOBAL"),
            ("output", "LOCK"),
            ("input", "BYPASS"),
            ("input", "RESETB"),
        ],
    ),
    (
        "IOBUF",
        "",
        &[
            ("inout", "IO"),
            ("input", "I"),
            ("input", "T"),
            ("output", "O"),
        ],
    ),
    ("BUFG", "", &[("input", "I"), ("output", "O")]),
    (
        "MMCME2_BASE",
        "parameter real CLKIN1_PERIOD = 10.0, parameter integer DIVCLK_DIVIDE = 1, \
         parameter real CLKFBOUT_MULT_F = 5.0, parameter real CLKOUT0_DIVIDE_F = 1.0",
        &[
            ("input", "CLKIN1"),
            ("input", "CLKFBIN"),
            ("output", "CLKFBOUT"),
            ("output", "CLKOUT0"),
            ("output", "LOCKED"),
            ("input", "PWRDWN"),
            ("input", "RST"),
        ],
    ),
];

/// The SB_IO input-register clock, on boards that use it.
const SB_IO_INPUT_CLK: (&str, &str) = ("input", "INPUT_CLK");

/// Verilog lint stubs for `board`'s top, one file per primitive
/// (`lint/<NAME>.v`: the file is named after its module), lint-clean
/// without waivers: outputs tied to 0, inputs and bit-vector parameters
/// read by the `unused` idiom. Yosys sees them as `(* blackbox *)`.
pub fn verilog_files(board: &Board) -> Vec<(String, String)> {
    STUBS
        .iter()
        .map(|(name, params, ports)| {
            let mut ports = ports.to_vec();
            if *name == "SB_IO" && board.sb_io_input_registers() {
                ports.push(SB_IO_INPUT_CLK);
            }
            (format!("lint/{name}.v"), verilog_stub(name, params, &ports))
        })
        .collect()
}

/// A 1-bit expression reading parameter declaration `p` (bit vector:
/// itself; string, real, integer: a comparison).
fn param_use(p: &str) -> String {
    let w: Vec<&str> = p.split_whitespace().collect();
    match w.as_slice() {
        ["parameter", r, n, ..] if r.starts_with('[') => n.to_string(),
        ["parameter", "real", n, ..] => format!("({n} > 0.0)"),
        ["parameter", "integer", n, ..] => format!("({n} > 0)"),
        ["parameter", n, ..] => format!("({n} != \"\")"),
        _ => unreachable!("a parameter declaration: {p}"),
    }
}

fn verilog_stub(name: &str, params: &str, ports: &[(&str, &str)]) -> String {
    let mut s = String::from(
        "// LINT ONLY -- black-box stand-in for a vendor primitive; never simulate or synthesise.\n",
    );
    s.push_str(crate::emit::TIMESCALE);
    s.push_str("`default_nettype none\n\n(* blackbox *)\n");
    if params.is_empty() {
        s.push_str(&format!("module {name} (\n"));
    } else {
        s.push_str(&format!("module {name} #({params}) (\n"));
    }
    let decl: Vec<String> = ports
        .iter()
        .map(|(d, p)| format!("    {d:<6} wire {p}"))
        .collect();
    s.push_str(&decl.join(",\n"));
    s.push_str("\n);\n");
    let mut read: Vec<String> = vec![];
    for (d, p) in ports {
        if *d == "output" {
            s.push_str(&format!("    assign {p} = 1'b0;\n"));
        } else {
            read.push(p.to_string());
        }
    }
    read.extend(params.split(", ").filter(|p| !p.is_empty()).map(param_use));
    s.push_str(&format!(
        "    wire unused = &{{1'b0, {}, 1'b0}};\n",
        read.join(", ")
    ));
    s.push_str("endmodule\n\n`default_nettype wire\n");
    s
}

/// VHDL lint stubs for `board`'s top (entities with empty architectures)
/// of the same primitives, for GHDL elaboration.
pub fn vhdl(board: &Board) -> String {
    let input_clk = if board.sb_io_input_registers() {
        ";\n          INPUT_CLK : in std_logic := '0'"
    } else {
        ""
    };
    format!(
        r#"-- LINT ONLY -- black-box stand-ins for vendor primitives; never simulate or synthesise.
library ieee;
use ieee.std_logic_1164.all;
entity SB_IO is
    generic (PIN_TYPE : std_logic_vector(5 downto 0) := "000000"; PULLUP : std_logic := '0');
    port (PACKAGE_PIN : inout std_logic; OUTPUT_CLK : in std_logic := '0'; OUTPUT_ENABLE : in std_logic;
          D_OUT_0 : in std_logic; D_IN_0 : out std_logic{input_clk});
end entity SB_IO;
architecture stub of SB_IO is
begin
    D_IN_0 <= '0';
end architecture stub;

library ieee;
use ieee.std_logic_1164.all;
entity SB_GB_IO is
    generic (PIN_TYPE : std_logic_vector(5 downto 0) := "000000");
    port (PACKAGE_PIN : in std_logic; GLOBAL_BUFFER_OUTPUT : out std_logic);
end entity SB_GB_IO;
architecture stub of SB_GB_IO is
begin
    GLOBAL_BUFFER_OUTPUT <= '0';
end architecture stub;

library ieee;
use ieee.std_logic_1164.all;
entity SB_PLL40_CORE is
    generic (FEEDBACK_PATH : string := "SIMPLE"; DIVR : std_logic_vector(3 downto 0) := "0000";
             DIVF : std_logic_vector(6 downto 0) := "0000000"; DIVQ : std_logic_vector(2 downto 0) := "000";
             FILTER_RANGE : std_logic_vector(2 downto 0) := "000");
    port (REFERENCECLK : in std_logic; PLLOUTGLOBAL : out std_logic; LOCK : out std_logic;
          BYPASS : in std_logic; RESETB : in std_logic);
end entity SB_PLL40_CORE;
architecture stub of SB_PLL40_CORE is
begin
    PLLOUTGLOBAL <= '0';
    LOCK <= '0';
end architecture stub;

library ieee;
use ieee.std_logic_1164.all;
entity IOBUF is
    port (IO : inout std_logic; I : in std_logic; T : in std_logic; O : out std_logic);
end entity IOBUF;
architecture stub of IOBUF is
begin
    O <= '0';
end architecture stub;

library ieee;
use ieee.std_logic_1164.all;
entity BUFG is
    port (I : in std_logic; O : out std_logic);
end entity BUFG;
architecture stub of BUFG is
begin
    O <= '0';
end architecture stub;

library ieee;
use ieee.std_logic_1164.all;
entity MMCME2_BASE is
    generic (CLKIN1_PERIOD : real := 10.0; DIVCLK_DIVIDE : integer := 1;
             CLKFBOUT_MULT_F : real := 5.0; CLKOUT0_DIVIDE_F : real := 1.0);
    port (CLKIN1 : in std_logic; CLKFBIN : in std_logic; CLKFBOUT : out std_logic; CLKOUT0 : out std_logic;
          LOCKED : out std_logic; PWRDWN : in std_logic; RST : in std_logic);
end entity MMCME2_BASE;
architecture stub of MMCME2_BASE is
begin
    CLKFBOUT <= '0';
    CLKOUT0 <= '0';
    LOCKED <= '0';
end architecture stub;
"#
    )
}
