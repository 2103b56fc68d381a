//! Verilog-2005 backend.
//!
//! ```text
//! module <name> (ANSI ports: input wire / output wire / inout wire);
//!     localparam   constants (only those read)
//!     wire <r>_d;  reg <r>_q = <power-up>       -- registers
//!     wire         sub-block ports (<inst>_<port>), named values they connect to
//!     <child> [#(.P(v), ...)] <inst> (.port(signal), .pin(bus[i]), ...);
//!     wire [..] <value> = <expr>;               -- a value two signals share
//!     assign <x> = <expr>;                      -- each driven signal x, once
//!     always @(posedge <clock>) begin
//!         q <= d;                               -- a register without reset
//!         if (rst) begin q <= <init>; … end     -- the synchronously reset ones
//!         else begin q <= d; … end
//!     end
//!     wire jc_unused = &{1'b0, ..., 1'b0};      -- bits never read (lint idiom)
//! endmodule
//! ```
//!
//! Time 0: the body is the flattened update (`emit/flat.rs`): every value
//! the logic drives (output port, register input, sub-block input) and
//! every shared intermediate is a `wire` driven by one continuous
//! assignment, in dependency order. Continuous assignments are evaluated at
//! time 0 by every simulator, so all outputs hold their power-up values
//! before the first clock edge; an `always @(*)` runs at time 0 only if
//! something wakes it, which differs between simulators and versions.
//! Signal-level dependencies are exactly those of the update (no false
//! combinational loop through a sub-block). A long mux chain is printed one
//! `cond ? value :` per line, a long and/or chain one operand per line.
//!
//! Printing rules: every binary operation is parenthesised `(a op b)`, all
//! operands of an operation have the same width (the IR guarantees it), so
//! Verilog's context-determined sizing cannot change a result; literals are
//! sized (`8'h05`, signed `8'shfb`); extension is an explicit concatenation;
//! part-selects of signed values are wrapped in `$signed(...)`.

use std::collections::BTreeSet;

use super::ir::{mask, Module, Param, SymKind, Ty, Usage};

mod expr;
mod logic;

fn range(w: usize) -> String {
    if w == 1 {
        String::new()
    } else {
        format!("[{}:0] ", w - 1)
    }
}

pub(crate) fn lit(v: u128, ty: Ty) -> String {
    let v = v & mask(ty.width);
    let s = if ty.signed { "s" } else { "" };
    if ty.width == 1 {
        format!("1'{s}b{v}")
    } else {
        format!("{}'{s}h{:x}", ty.width, v)
    }
}

/// A parameter value in Verilog syntax.
fn param(v: &Param) -> String {
    match v {
        Param::Bits(w, x) => format!("{w}'b{}", bin(*w, *x)),
        Param::Int(i) => i.to_string(),
        Param::Real(r) => r.clone(),
        Param::Str(t) => format!("\"{t}\""),
    }
}

/// `w` binary digits of `x`, MSB first.
pub(crate) fn bin(w: usize, x: u128) -> String {
    (0..w)
        .rev()
        .map(|i| if x >> i & 1 == 1 { '1' } else { '0' })
        .collect()
}

/// `signed ` for a signed symbol, else nothing.
fn sign(m: &Module, s: usize) -> &'static str {
    if m.syms[s].ty.signed {
        "signed "
    } else {
        ""
    }
}

fn decl_line(m: &Module, kw: &str, s: usize) -> String {
    let sym = &m.syms[s];
    format!("{kw} {}{}{};", sign(m, s), range(sym.ty.width), sym.name)
}

/// `(lo, hi)` of every run of bits below `w` that are clear in `read`.
fn unread_runs(read: u128, w: usize) -> Vec<(usize, usize)> {
    let mut runs = vec![];
    let mut i = 0;
    while i < w {
        if read >> i & 1 == 0 {
            let mut j = i;
            while j + 1 < w && read >> (j + 1) & 1 == 0 {
                j += 1;
            }
            runs.push((i, j));
            i = j + 1;
        } else {
            i += 1;
        }
    }
    runs
}

/// Prints one module.
pub(crate) fn print(m: &Module) -> String {
    let usage = Usage::of(m);
    let mut p = P {
        m,
        out: String::new(),
    };
    p.ports();
    p.constants(&usage);
    p.registers();
    if !m.instances.is_empty() {
        p.sub_block_wires();
        p.instances();
    }
    logic::assignments(&mut p);
    p.clocked_blocks();
    p.unused_bits(&usage);
    p.out.push('\n');
    p.line(0, &format!("endmodule // {}", m.name));
    p.out
}

struct P<'a> {
    m: &'a Module,
    out: String,
}

impl P<'_> {
    fn line(&mut self, ind: usize, s: &str) {
        for _ in 0..ind {
            self.out.push_str("    ");
        }
        self.out.push_str(s);
        self.out.push('\n');
    }

    /// The module header with its ANSI port list.
    fn ports(&mut self) {
        let m = self.m;
        let ports: Vec<usize> = m.ports().collect();
        self.line(0, &format!("module {} (", m.name));
        let lines: Vec<(String, Option<&str>)> = ports
            .iter()
            .enumerate()
            .map(|(i, &s)| {
                let sym = &m.syms[s];
                let dir = match sym.kind {
                    SymKind::In => "input  wire",
                    SymKind::InOut => "inout  wire",
                    _ => "output wire",
                };
                let comma = if i + 1 < ports.len() { "," } else { "" };
                let t = format!(
                    "{dir} {}{}{}{comma}",
                    sign(m, s),
                    range(sym.ty.width),
                    sym.name
                );
                (t, sym.doc.as_deref())
            })
            .collect();
        for l in super::with_comments(&lines, "//") {
            self.line(1, &l);
        }
        self.line(0, ");");
    }

    /// The constants the body reads, as localparams.
    fn constants(&mut self, usage: &Usage) {
        let m = self.m;
        let consts: Vec<usize> = (0..m.syms.len())
            .filter(|&s| matches!(m.syms[s].kind, SymKind::Const(_)) && usage.is_read(s))
            .collect();
        if consts.is_empty() {
            return;
        }
        self.out.push('\n');
        self.line(1, "// Constants (rust-hdl Constant fields)");
        let lines: Vec<(String, Option<&str>)> = consts
            .iter()
            .map(|&s| {
                let SymKind::Const(v) = m.syms[s].kind else {
                    unreachable!()
                };
                let l = format!(
                    "localparam {}{}{} = {};",
                    sign(m, s),
                    range(m.syms[s].ty.width),
                    m.syms[s].name,
                    lit(v, m.syms[s].ty)
                );
                (l, m.syms[s].doc.as_deref())
            })
            .collect();
        for l in super::with_comments(&lines, "//") {
            self.line(1, &l);
        }
    }

    /// `wire <r>_d; reg <r>_q = <power-up>;` per register; the first
    /// synchroniser stage is preceded by a comment.
    fn registers(&mut self) {
        let m = self.m;
        if m.regs.is_empty() {
            return;
        }
        self.out.push('\n');
        self.line(
            1,
            "// Registers (rust-hdl DFF: d = next value out of reset, q = value; power-up = type default)",
        );
        let first_sync = m.regs.iter().position(|r| r.sync);
        for (i, r) in m.regs.iter().enumerate() {
            let q = &m.syms[r.q];
            let SymKind::RegQ(init) = q.kind else {
                unreachable!()
            };
            if let Some(d) = &q.doc {
                self.line(1, &format!("// {d}"));
            }
            self.line(1, &decl_line(m, "wire", r.d));
            if first_sync == Some(i) {
                self.line(
                    1,
                    "// Synchroniser stage of an asynchronous input (metastability flop):",
                );
                self.line(
                    1,
                    "// async_reg keeps the stages together, no logic between them.",
                );
            }
            let attr = if r.sync {
                "(* async_reg = \"true\" *) "
            } else {
                ""
            };
            self.line(
                1,
                &format!(
                    "{attr}reg {}{}{} = {};",
                    sign(m, r.q),
                    range(q.ty.width),
                    q.name,
                    lit(init, q.ty)
                ),
            );
        }
    }

    /// One wire per sub-block port symbol, in connection order.
    fn sub_block_wires(&mut self) {
        let m = self.m;
        self.out.push('\n');
        self.line(1, "// Sub-block ports");
        let mut declared = BTreeSet::new();
        for inst in &m.instances {
            for c in &inst.conns {
                // a named value connected to a port is declared before the
                // instance (and assigned with the logic)
                if matches!(
                    m.syms[c.sym].kind,
                    SymKind::StubIn | SymKind::StubOut | SymKind::Local
                ) && declared.insert(c.sym)
                {
                    self.line(1, &decl_line(m, "wire", c.sym));
                }
            }
        }
    }

    fn instances(&mut self) {
        let m = self.m;
        self.out.push('\n');
        self.line(1, "// Sub-block instances");
        for inst in &m.instances {
            if inst.params.is_empty() {
                self.line(1, &format!("{} {} (", inst.module, inst.label));
            } else {
                self.line(1, &format!("{} #(", inst.module));
                for (i, (name, v)) in inst.params.iter().enumerate() {
                    let comma = if i + 1 < inst.params.len() { "," } else { "" };
                    self.line(2, &format!(".{name}({}){comma}", param(v)));
                }
                self.line(1, &format!(") {} (", inst.label));
            }
            for (i, c) in inst.conns.iter().enumerate() {
                let comma = if i + 1 < inst.conns.len() { "," } else { "" };
                let sig = match c.bit {
                    Some(b) => self.select(c.sym, b, 1),
                    None => m.syms[c.sym].name.clone(),
                };
                self.line(2, &format!(".{}({sig}){comma}", c.port));
            }
            self.line(1, ");");
        }
    }

    /// `always @(posedge <clock>)` per clock: `q <= d` for the registers
    /// without a reset, then `if (rst) … else …` per reset input for the
    /// others (`flat/reset.rs`).
    fn clocked_blocks(&mut self) {
        let m = self.m;
        let clocks = m.clocks();
        for ck in clocks {
            self.out.push('\n');
            self.line(1, &format!("always @(posedge {}) begin", m.syms[ck].name));
            let c = m.clocked(ck);
            for r in &c.plain {
                self.line(2, &format!("{} <= {};", m.syms[r.q].name, m.syms[r.d].name));
            }
            for (rst, reset) in &c.reset {
                self.line(2, &format!("if ({}) begin", m.syms[*rst].name));
                for (r, init) in reset {
                    let q = &m.syms[r.q];
                    self.line(3, &format!("{} <= {};", q.name, lit(*init, q.ty)));
                }
                self.line(2, "end else begin");
                for (r, _) in reset {
                    self.line(3, &format!("{} <= {};", m.syms[r.q].name, m.syms[r.d].name));
                }
                self.line(2, "end");
            }
            self.line(1, "end");
        }
    }

    /// `wire jc_unused = &{1'b0, …, 1'b0};` over the bits the logic never
    /// reads (lint idiom).
    fn unused_bits(&mut self, usage: &Usage) {
        let unused = self.unused_names(usage);
        if unused.is_empty() {
            return;
        }
        self.out.push('\n');
        self.line(
            1,
            "// Bits the logic never reads (lint idiom; removed by synthesis)",
        );
        self.line(
            1,
            &format!("wire jc_unused = &{{1'b0, {}, 1'b0}};", unused.join(", ")),
        );
    }

    /// The unread inputs, register outputs and sub-block outputs (or their
    /// unread bit ranges), except those used structurally.
    fn unused_names(&self, usage: &Usage) -> Vec<String> {
        let m = self.m;
        let is_clock = |s: usize| m.regs.iter().any(|r| r.clock == s);
        // the synchronous reset the clocked block reads (flat/reset.rs)
        let is_reset = |s: usize| m.regs.iter().any(|r| r.reset.is_some_and(|x| x.0 == s));
        let conns = |s: usize| {
            m.instances
                .iter()
                .flat_map(|i| i.conns.iter())
                .filter(|c| c.sym == s)
                .count()
        };
        let mut unused = vec![];
        for s in 0..m.syms.len() {
            let sym = &m.syms[s];
            let relevant = match sym.kind {
                SymKind::In => !is_clock(s) && !is_reset(s) && conns(s) == 0,
                // A sub-block output that feeds another instance or clocks a
                // register is used structurally.
                SymKind::StubOut => !is_clock(s) && conns(s) < 2,
                // a register that feeds an instance is read there
                SymKind::RegQ(_) => conns(s) == 0,
                // a named intermediate value (part-selected only in part)
                SymKind::Local => usage.written.contains(&s) && conns(s) == 0,
                _ => false,
            };
            if !relevant {
                continue;
            }
            let read = usage.read.get(&s).copied().unwrap_or(0);
            let w = sym.ty.width;
            for (i, j) in unread_runs(read, w) {
                unused.push(if i == 0 && j == w - 1 {
                    sym.name.clone()
                } else {
                    self.select(s, i, j - i + 1)
                });
            }
        }
        unused
    }
}
