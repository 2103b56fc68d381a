//! Minimal self-checking test benches for emitted designs.
//!
//! Vectors are recorded per cycle exactly like `Harness::step`: inputs set,
//! clock low, settle → outputs sampled → rising edge.
//!
//! ```text
//! vectors.hex: one line per cycle, 16 hex digits per field,
//!              inputs (in Vectors::inputs order) then expected outputs
//! tb:  for each line: drive inputs; #5 (clock low); compare every output;
//!      clock high; #5; clock low      → prints "PASS <n> cycles" or
//!      "MISMATCH cycle <c> port <p> expected <e> got <g>" and stops.
//! ```
//! Ports wider than 64 bits are not supported by this bench.

use super::{Emitted, PortDir, PortInfo};

/// Recorded per-cycle stimulus and expected responses.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Vectors {
    /// Input port names (HDL names, clock excluded), in field order.
    pub inputs: Vec<String>,
    /// Output port names, in field order.
    pub outputs: Vec<String>,
    /// Per cycle: (input values, expected output values).
    pub rows: Vec<(Vec<u64>, Vec<u64>)>,
}

impl Vectors {
    /// The `vectors.hex` text.
    pub fn hex(&self) -> String {
        let mut s =
            String::with_capacity(self.rows.len() * 17 * (self.inputs.len() + self.outputs.len()));
        for (i, o) in &self.rows {
            let mut first = true;
            for v in i.iter().chain(o.iter()) {
                if !first {
                    s.push(' ');
                }
                first = false;
                s.push_str(&format!("{v:016x}"));
            }
            s.push('\n');
        }
        s
    }
}

fn port<'a>(e: &'a Emitted, name: &str) -> Result<&'a PortInfo, String> {
    e.top_ports.iter().find(|p| p.name == name).ok_or_else(|| {
        format!(
            "vectors name port `{name}`, which `{}` does not have",
            e.top
        )
    })
}

fn check(e: &Emitted, v: &Vectors) -> Result<(), String> {
    for n in v.inputs.iter().chain(v.outputs.iter()) {
        let p = port(e, n)?;
        if p.width > 64 {
            return Err(format!(
                "port `{n}` is {} bits; the bench supports at most 64",
                p.width
            ));
        }
    }
    for (k, (i, o)) in v.rows.iter().enumerate() {
        if i.len() != v.inputs.len() || o.len() != v.outputs.len() {
            return Err(format!("row {k}: field count differs from the port lists"));
        }
    }
    Ok(())
}

/// Verilog test bench `tb` for Icarus (reads `vectors.hex` from the cwd).
pub fn verilog(e: &Emitted, v: &Vectors) -> Result<String, String> {
    check(e, v)?;
    let f = v.inputs.len() + v.outputs.len();
    let n = v.rows.len();
    let mut s = String::new();
    s.push_str("`timescale 1ns / 1ps\nmodule tb;\n");
    for p in &e.top_ports {
        let r = if p.width == 1 {
            String::new()
        } else {
            format!("[{}:0] ", p.width - 1)
        };
        if p.dir == PortDir::In {
            let init = if p.is_clock { " = 1'b0" } else { "" };
            s.push_str(&format!("    reg {r}{}{init};\n", p.name));
        } else {
            s.push_str(&format!("    wire {r}{};\n", p.name));
        }
    }
    s.push_str(&format!(
        "    reg [63:0] tb_mem [0:{}];\n    integer tb_i;\n\n",
        (n * f).max(1) - 1
    ));
    s.push_str(&format!("    {} dut (\n", e.top));
    let conns: Vec<String> = e
        .top_ports
        .iter()
        .map(|p| format!("        .{0}({0})", p.name))
        .collect();
    s.push_str(&conns.join(",\n"));
    s.push_str("\n    );\n\n    initial begin\n        $readmemh(\"vectors.hex\", tb_mem);\n");
    s.push_str(&format!(
        "        for (tb_i = 0; tb_i < {n}; tb_i = tb_i + 1) begin\n"
    ));
    for (k, name) in v.inputs.iter().enumerate() {
        let p = port(e, name)?;
        s.push_str(&format!(
            "            {name} = tb_mem[tb_i * {f} + {k}][{}:0];\n",
            p.width - 1
        ));
    }
    s.push_str("            #5;\n");
    for (k, name) in v.outputs.iter().enumerate() {
        let p = port(e, name)?;
        let idx = format!(
            "tb_mem[tb_i * {f} + {}][{}:0]",
            v.inputs.len() + k,
            p.width - 1
        );
        s.push_str(&format!(
            "            if ({name} !== {idx}) begin\n                $display(\"MISMATCH cycle %0d port {name} expected %h got %h\", tb_i, {idx}, {name});\n                $finish;\n            end\n"
        ));
    }
    let clk: Vec<&PortInfo> = e.top_ports.iter().filter(|p| p.is_clock).collect();
    for c in &clk {
        s.push_str(&format!("            {} = 1'b1;\n", c.name));
    }
    s.push_str("            #5;\n");
    for c in &clk {
        s.push_str(&format!("            {} = 1'b0;\n", c.name));
    }
    s.push_str(&format!(
        "        end\n        $display(\"PASS {n} cycles\");\n        $finish;\n    end\nendmodule\n"
    ));
    Ok(s)
}

/// VHDL-2008 test bench entity `tb` for GHDL (reads `vectors.hex`).
pub fn vhdl(e: &Emitted, v: &Vectors) -> Result<String, String> {
    check(e, v)?;
    let mut s = String::new();
    s.push_str("library ieee;\nuse ieee.std_logic_1164.all;\nuse std.textio.all;\n\nentity tb is\nend entity tb;\n\narchitecture sim of tb is\n");
    for p in &e.top_ports {
        let t = if p.width == 1 {
            "std_logic".to_string()
        } else {
            format!("std_logic_vector({} downto 0)", p.width - 1)
        };
        let init = if p.is_clock { " := '0'" } else { "" };
        s.push_str(&format!("    signal {} : {t}{init};\n", p.name));
    }
    s.push_str(&format!(
        "begin\n    dut : entity work.{}\n        port map (\n",
        e.top
    ));
    let conns: Vec<String> = e
        .top_ports
        .iter()
        .map(|p| format!("            {0} => {0}", p.name))
        .collect();
    s.push_str(&conns.join(",\n"));
    s.push_str("\n        );\n\n    stim : process\n        file tb_f : text open read_mode is \"vectors.hex\";\n        variable tb_l : line;\n        variable tb_v : std_logic_vector(63 downto 0);\n        variable tb_c : natural := 0;\n    begin\n        while not endfile(tb_f) loop\n            readline(tb_f, tb_l);\n");
    for name in &v.inputs {
        let p = port(e, name)?;
        let rhs = if p.width == 1 {
            "tb_v(0)".to_string()
        } else {
            format!("tb_v({} downto 0)", p.width - 1)
        };
        s.push_str(&format!(
            "            hread(tb_l, tb_v);\n            {name} <= {rhs};\n"
        ));
    }
    s.push_str("            wait for 5 ns;\n");
    for name in &v.outputs {
        let p = port(e, name)?;
        let (rhs, got) = if p.width == 1 {
            ("tb_v(0)".to_string(), format!("std_logic'image({name})"))
        } else {
            (
                format!("tb_v({} downto 0)", p.width - 1),
                format!("to_hstring({name})"),
            )
        };
        let exp = if p.width == 1 {
            "std_logic'image(tb_v(0))".to_string()
        } else {
            format!("to_hstring({rhs})")
        };
        s.push_str(&format!(
            "            hread(tb_l, tb_v);\n            if {name} /= {rhs} then\n                report \"MISMATCH cycle \" & integer'image(tb_c) & \" port {name} expected \" & {exp} & \" got \" & {got} severity failure;\n            end if;\n"
        ));
    }
    let clk: Vec<&PortInfo> = e.top_ports.iter().filter(|p| p.is_clock).collect();
    for c in &clk {
        s.push_str(&format!("            {} <= '1';\n", c.name));
    }
    s.push_str("            wait for 5 ns;\n");
    for c in &clk {
        s.push_str(&format!("            {} <= '0';\n", c.name));
    }
    s.push_str("            tb_c := tb_c + 1;\n        end loop;\n        report \"PASS \" & integer'image(tb_c) & \" cycles\";\n        std.env.finish;\n    end process stim;\nend architecture sim;\n");
    Ok(s)
}
