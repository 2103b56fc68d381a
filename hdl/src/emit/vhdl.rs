//! VHDL-2008 backend.
//!
//! ```text
//! entity <name> is port (x : in std_logic; v : in std_logic_vector(7 downto 0); ...);
//! architecture rtl of <name> is
//!     constant / signal declarations (internals: numeric_std unsigned/signed)
//! begin
//!     <inst> : entity work.<child> port map (...);
//!     <x> <= <expr>;                  -- the flattened update: one concurrent
//!     <x> <= <a> when <c> else <b>;   -- assignment per value (super::flat)
//!     regs : process (<clock>) begin if rising_edge(<clock>) then q <= d; ...
//! end architecture rtl;
//! ```
//! Typing: ports and sub-block port signals are `std_logic` (1 bit) or
//! `std_logic_vector`; they are converted on every read (`jc_u1(x)`,
//! `unsigned(x)`, `signed(x)`) and write (`jc_sl(...)`, `std_logic_vector(...)`).
//! Every internal value is `unsigned`/`signed` — also 1-bit values, as
//! `unsigned(0 downto 0)` — so one set of operators covers all widths; a
//! comparison is a `boolean` converted with `jc_b2u`, a condition is printed as a
//! boolean. `match` becomes an `if/elsif` chain (labels are distinct
//! constants, so this is exactly the Verilog `case`).

use std::collections::BTreeSet;

use super::ir::{mask, Module, SymKind, Ty, Usage};

mod body;
mod instances;
mod pkg;
pub(crate) use pkg::PKG;

fn tmark(ty: Ty) -> &'static str {
    if ty.signed {
        "signed"
    } else {
        "unsigned"
    }
}

fn itype(ty: Ty) -> String {
    format!("{}({} downto 0)", tmark(ty), ty.width - 1)
}

fn ptype(w: usize) -> String {
    if w == 1 {
        "std_logic".into()
    } else {
        format!("std_logic_vector({} downto 0)", w - 1)
    }
}

fn is_port_typed(k: &SymKind) -> bool {
    matches!(
        k,
        SymKind::In | SymKind::Out | SymKind::StubIn | SymKind::StubOut
    )
}

/// The VHDL port direction of a port kind.
fn dir(k: &SymKind) -> &'static str {
    match k {
        SymKind::In => "in ",
        SymKind::InOut => "inout",
        _ => "out",
    }
}

/// A sized literal of type `ty`.
pub(crate) fn lit(v: u128, ty: Ty) -> String {
    let v = v & mask(ty.width);
    if ty.signed {
        let sv = if ty.width < 128 && v >> (ty.width - 1) & 1 == 1 {
            v as i128 - (1i128 << ty.width)
        } else {
            v as i128
        };
        if ty.width <= 31 {
            return format!("to_signed({sv}, {})", ty.width);
        }
    } else if ty.width <= 31 {
        return format!("to_unsigned({v}, {})", ty.width);
    }
    let bits = if ty.width.is_multiple_of(4) {
        format!("{}x\"{:0w$x}\"", ty.width, v, w = ty.width / 4)
    } else {
        format!("{}b\"{:0w$b}\"", ty.width, v, w = ty.width)
    };
    format!("{}'({bits})", tmark(ty))
}

/// Prints one entity + architecture.
pub(crate) fn print(m: &Module) -> String {
    let usage = Usage::of(m);
    let mut p = P {
        m,
        out: String::new(),
    };
    p.entity();
    p.line(0, &format!("architecture rtl of {} is", m.name));
    p.constants(&usage);
    p.registers();
    p.local_signals(&usage);
    if !m.instances.is_empty() {
        p.sub_block_signals();
        p.components();
    }
    p.line(0, "begin");
    p.instances();
    if !m.body.is_empty() {
        p.out.push('\n');
        p.line(
            1,
            "-- Combinational logic (the rust-hdl update), one concurrent assignment per value",
        );
        p.assignments();
    }
    p.reg_processes();
    p.line(0, "end architecture rtl;");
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

    /// The context clause and the entity with its ports.
    fn entity(&mut self) {
        let m = self.m;
        self.line(0, "library ieee;");
        self.line(0, "use ieee.std_logic_1164.all;");
        self.line(0, "use ieee.numeric_std.all;");
        self.line(0, "use work.jcservo_pkg.all;");
        self.out.push('\n');
        let ports: Vec<usize> = m.ports().collect();
        self.line(0, &format!("entity {} is", m.name));
        if !ports.is_empty() {
            self.line(1, "port (");
            let lines: Vec<(String, Option<&str>)> = ports
                .iter()
                .enumerate()
                .map(|(i, &s)| {
                    let sym = &m.syms[s];
                    let semi = if i + 1 < ports.len() { ";" } else { "" };
                    let t = format!(
                        "{} : {} {}{semi}",
                        sym.name,
                        dir(&sym.kind),
                        ptype(sym.ty.width)
                    );
                    (t, sym.doc.as_deref())
                })
                .collect();
            for l in super::with_comments(&lines, "--") {
                self.line(2, &l);
            }
            self.line(1, ");");
        }
        self.line(0, &format!("end entity {};", m.name));
        self.out.push('\n');
    }

    /// The constants the body reads.
    fn constants(&mut self, usage: &Usage) {
        let m = self.m;
        let consts: Vec<usize> = (0..m.syms.len())
            .filter(|&s| matches!(m.syms[s].kind, SymKind::Const(_)) && usage.is_read(s))
            .collect();
        if consts.is_empty() {
            return;
        }
        self.line(1, "-- Constants (rust-hdl Constant fields)");
        let lines: Vec<(String, Option<&str>)> = consts
            .iter()
            .map(|&s| {
                let SymKind::Const(v) = m.syms[s].kind else {
                    unreachable!()
                };
                let l = format!(
                    "constant {} : {} := {};",
                    m.syms[s].name,
                    itype(m.syms[s].ty),
                    lit(v, m.syms[s].ty)
                );
                (l, m.syms[s].doc.as_deref())
            })
            .collect();
        for l in super::with_comments(&lines, "--") {
            self.line(1, &l);
        }
    }

    /// `d` and `q` (with its power-up value) of every register, then the
    /// synchroniser stages' `ASYNC_REG` attributes.
    fn registers(&mut self) {
        let m = self.m;
        if m.regs.is_empty() {
            return;
        }
        self.line(
            1,
            "-- Registers (rust-hdl DFF: d = next value out of reset, q = value; power-up = type default)",
        );
        for r in &m.regs {
            let d = &m.syms[r.d];
            let q = &m.syms[r.q];
            let SymKind::RegQ(init) = q.kind else {
                unreachable!()
            };
            if let Some(doc) = &q.doc {
                self.line(1, &format!("-- {doc}"));
            }
            self.line(1, &format!("signal {} : {};", d.name, itype(d.ty)));
            self.line(
                1,
                &format!(
                    "signal {} : {} := {};",
                    q.name,
                    itype(q.ty),
                    lit(init, q.ty)
                ),
            );
        }
        self.sync_attributes();
    }

    fn sync_attributes(&mut self) {
        let m = self.m;
        let syncs: Vec<&str> = m
            .regs
            .iter()
            .filter(|r| r.sync)
            .map(|r| m.syms[r.q].name.as_str())
            .collect();
        if syncs.is_empty() {
            return;
        }
        self.line(
            1,
            "-- Synchroniser stages of asynchronous inputs (metastability flops):",
        );
        self.line(
            1,
            "-- ASYNC_REG keeps the stages together, no logic between them.",
        );
        self.line(1, "attribute ASYNC_REG : string;");
        for q in syncs {
            self.line(
                1,
                &format!("attribute ASYNC_REG of {q} : signal is \"TRUE\";"),
            );
        }
    }

    /// The locals the body uses that are not process variables.
    fn local_signals(&mut self, usage: &Usage) {
        let m = self.m;
        let locals: Vec<usize> = (0..m.syms.len())
            .filter(|&s| {
                m.syms[s].kind == SymKind::Local
                    && m.syms[s].var.is_none()
                    && (usage.written.contains(&s) || usage.is_read(s))
            })
            .collect();
        if locals.is_empty() {
            return;
        }
        self.line(1, "-- Local signals");
        for s in locals {
            if let Some(d) = &m.syms[s].doc {
                self.line(1, &format!("-- {d}"));
            }
            self.line(
                1,
                &format!("signal {} : {};", m.syms[s].name, itype(m.syms[s].ty)),
            );
        }
    }

    /// One signal per sub-block port symbol, in connection order.
    fn sub_block_signals(&mut self) {
        let m = self.m;
        self.line(1, "-- Sub-block ports");
        let mut declared = BTreeSet::new();
        for inst in &m.instances {
            for c in &inst.conns {
                let sym = &m.syms[c.sym];
                if matches!(sym.kind, SymKind::StubIn | SymKind::StubOut) && declared.insert(c.sym)
                {
                    self.line(
                        1,
                        &format!("signal {} : {};", sym.name, ptype(sym.ty.width)),
                    );
                }
            }
        }
    }

    /// `jc_regs`, `jc_regs_2`, …: one clocked process per clock.
    fn reg_processes(&mut self) {
        let m = self.m;
        let clocks = m.clocks();
        for (i, ck) in clocks.iter().enumerate() {
            self.out.push('\n');
            let label = if i == 0 {
                "jc_regs".to_string()
            } else {
                format!("jc_regs_{}", i + 1)
            };
            self.line(1, &format!("{label} : process ({})", m.syms[*ck].name));
            self.line(1, "begin");
            self.line(2, &format!("if rising_edge({}) then", m.syms[*ck].name));
            let c = m.clocked(*ck);
            for r in &c.plain {
                self.line(3, &format!("{} <= {};", m.syms[r.q].name, m.syms[r.d].name));
            }
            for (rst, reset) in &c.reset {
                self.line(3, &format!("if {} = '1' then", m.syms[*rst].name));
                for (r, init) in reset {
                    let q = &m.syms[r.q];
                    self.line(4, &format!("{} <= {};", q.name, lit(*init, q.ty)));
                }
                self.line(3, "else");
                for (r, _) in reset {
                    self.line(4, &format!("{} <= {};", m.syms[r.q].name, m.syms[r.d].name));
                }
                self.line(3, "end if;");
            }
            self.line(2, "end if;");
            self.line(1, &format!("end process {label};"));
        }
    }
}
