//! Verilog-2005 backend.
//!
//! ```text
//! module <name> (ANSI ports: input wire / output reg);
//!     localparam   constants (only those read)
//!     reg          registers  <r>_d, <r>_q = <power-up>
//!     reg          locals, temporaries
//!     reg / wire   sub-block ports (<inst>_<port>)
//!     <child> <inst> (.port(signal), ...);
//!     always @(*) begin ... end                 -- the rust-hdl update, blocking
//!     always @(posedge <clock>) begin q <= d; end
//!     wire jc_unused = &{1'b0, ..., 1'b0};      -- bits never read (lint idiom)
//! endmodule
//! ```
//! Printing rules: every binary operation is parenthesised `(a op b)`, all
//! operands of an operation have the same width (the IR guarantees it), so
//! Verilog's context-determined sizing cannot change a result; literals are
//! sized (`8'h05`, signed `8'shfb`); extension is an explicit concatenation;
//! part-selects of signed values are wrapped in `$signed(...)`.

use super::ir::{mask, BinOp, CmpOp, Ex, Module, RedOp, ShiftDir, Stmt, SymKind, TEx, Ty, Usage};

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

struct P<'a> {
    m: &'a Module,
    out: String,
}

impl<'a> P<'a> {
    fn line(&mut self, ind: usize, s: &str) {
        for _ in 0..ind {
            self.out.push_str("    ");
        }
        self.out.push_str(s);
        self.out.push('\n');
    }

    fn name(&self, s: usize) -> &str {
        &self.m.syms[s].name
    }

    fn select(&self, s: usize, lo: usize, w: usize) -> String {
        let sw = self.m.syms[s].ty.width;
        if sw == 1 {
            self.name(s).to_string()
        } else if w == 1 {
            format!("{}[{lo}]", self.name(s))
        } else {
            format!("{}[{}:{lo}]", self.name(s), lo + w - 1)
        }
    }

    fn ex(&self, e: &TEx) -> String {
        match &e.ex {
            Ex::Sig(s) => self.name(*s).to_string(),
            Ex::Select(s, lo) => {
                let t = self.select(*s, *lo, e.ty.width);
                if e.ty.signed {
                    format!("$signed({t})")
                } else {
                    t
                }
            }
            Ex::Lit(v) => lit(*v, e.ty),
            Ex::Bin(op, a, b) => {
                let o = match op {
                    BinOp::Add => "+",
                    BinOp::Sub => "-",
                    BinOp::Mul => "*",
                    BinOp::And => "&",
                    BinOp::Or => "|",
                    BinOp::Xor => "^",
                    BinOp::LAnd => "&&",
                    BinOp::LOr => "||",
                };
                format!("({} {o} {})", self.ex(a), self.ex(b))
            }
            Ex::Cmp(op, a, b) => {
                let o = match op {
                    CmpOp::Eq => "==",
                    CmpOp::Ne => "!=",
                    CmpOp::Lt => "<",
                    CmpOp::Le => "<=",
                    CmpOp::Gt => ">",
                    CmpOp::Ge => ">=",
                };
                format!("({} {o} {})", self.ex(a), self.ex(b))
            }
            Ex::Not(a) => format!("(~{})", self.ex(a)),
            Ex::Neg(a) => format!("(-{})", self.ex(a)),
            Ex::Reduce(op, a) => {
                let o = match op {
                    RedOp::And => "&",
                    RedOp::Or => "|",
                    RedOp::Xor => "^",
                };
                format!("({o}{})", self.ex(a))
            }
            Ex::Resize(a) => {
                let k = e.ty.width - a.ty.width;
                let cat = if a.ty.signed {
                    let msb = match &a.ex {
                        Ex::Sig(s) => self.select(*s, a.ty.width - 1, 1),
                        Ex::Select(s, lo) => self.select(*s, lo + a.ty.width - 1, 1),
                        _ => unreachable!("IR: sign extension of a non-name"),
                    };
                    format!("{{{{{k}{{{msb}}}}}, {}}}", self.ex(a))
                } else {
                    format!("{{{}, {}}}", lit(0, Ty::u(k)), self.ex(a))
                };
                if e.ty.signed {
                    format!("$signed({cat})")
                } else {
                    cat
                }
            }
            Ex::Reinterpret(a) => {
                if e.ty.signed {
                    format!("$signed({})", self.ex(a))
                } else {
                    format!("$unsigned({})", self.ex(a))
                }
            }
            Ex::ShiftConst(d, a, k) => {
                let o = if *d == ShiftDir::Left { "<<" } else { ">>" };
                format!("({} {o} {k})", self.ex(a))
            }
            Ex::Shift(d, a, k) => {
                let o = if *d == ShiftDir::Left { "<<" } else { ">>" };
                format!("({} {o} {})", self.ex(a), self.ex(k))
            }
            Ex::Mux(c, a, b) => format!("({} ? {} : {})", self.ex(c), self.ex(a), self.ex(b)),
        }
    }

    fn stmts(&mut self, ind: usize, ss: &[Stmt]) {
        for s in ss {
            self.stmt(ind, s, false);
        }
    }

    fn stmt(&mut self, ind: usize, s: &Stmt, else_if: bool) {
        match s {
            Stmt::Assign(t, e) => {
                let l = format!("{} = {};", self.name(*t), self.ex(e));
                self.line(ind, &l);
            }
            Stmt::Comment(c) => self.line(ind, &format!("// {}", c.replace('\n', " "))),
            Stmt::If(c, a, b) => {
                // binary/comparison nodes already print their own parentheses
                let cs = match c.ex {
                    Ex::Bin(..) | Ex::Cmp(..) => self.ex(c),
                    _ => format!("({})", self.ex(c)),
                };
                let head = format!("{}if {cs} begin", if else_if { "end else " } else { "" });
                self.line(ind, &head);
                self.stmts(ind + 1, a);
                if b.len() == 1 && matches!(b[0], Stmt::If(..)) {
                    self.stmt(ind, &b[0], true);
                    return;
                }
                if !b.is_empty() {
                    self.line(ind, "end else begin");
                    self.stmts(ind + 1, b);
                }
                self.line(ind, "end");
            }
            Stmt::Case(t, arms) => {
                let head = format!("case ({})", self.ex(t));
                self.line(ind, &head);
                let mut has_default = false;
                let labels = arms.iter().filter(|a| a.0.is_some()).count() as u128;
                for (l, b) in arms {
                    let lab = match l {
                        Some(v) => lit(*v, t.ty),
                        None => {
                            has_default = true;
                            "default".into()
                        }
                    };
                    self.line(ind + 1, &format!("{lab}: begin"));
                    self.stmts(ind + 2, b);
                    self.line(ind + 1, "end");
                }
                let full = t.ty.width < 64 && labels >= (1u128 << t.ty.width);
                if !has_default && !full {
                    self.line(ind + 1, "default: begin");
                    self.line(ind + 1, "end");
                }
                self.line(ind, "endcase");
            }
        }
    }
}

/// Prints one module.
pub fn print(m: &Module) -> String {
    let usage = Usage::of(m);
    let mut p = P {
        m,
        out: String::new(),
    };
    // Ports.
    let ports: Vec<usize> = m.ports().collect();
    p.line(0, &format!("module {} (", m.name));
    for (i, &s) in ports.iter().enumerate() {
        let sym = &m.syms[s];
        let dir = if sym.kind == SymKind::In {
            "input  wire"
        } else {
            "output reg "
        };
        let sg = if sym.ty.signed { "signed " } else { "" };
        let comma = if i + 1 < ports.len() { "," } else { "" };
        p.line(
            1,
            &format!("{dir} {sg}{}{}{comma}", range(sym.ty.width), sym.name),
        );
    }
    p.line(0, ");");
    let decl = |kind: &dyn Fn(&SymKind) -> bool| -> Vec<usize> {
        (0..m.syms.len())
            .filter(|&i| kind(&m.syms[i].kind))
            .collect()
    };
    let sg = |s: usize| if m.syms[s].ty.signed { "signed " } else { "" };
    // Constants.
    let consts: Vec<usize> = decl(&|k| matches!(k, SymKind::Const(_)))
        .into_iter()
        .filter(|&s| usage.is_read(s))
        .collect();
    if !consts.is_empty() {
        p.out.push('\n');
        p.line(1, "// Constants (rust-hdl Constant fields)");
        for s in consts {
            let SymKind::Const(v) = m.syms[s].kind else {
                unreachable!()
            };
            let l = format!(
                "localparam {}{}{} = {};",
                sg(s),
                range(m.syms[s].ty.width),
                m.syms[s].name,
                lit(v, m.syms[s].ty)
            );
            p.line(1, &l);
        }
    }
    // Registers.
    if !m.regs.is_empty() {
        p.out.push('\n');
        p.line(
            1,
            "// Registers (rust-hdl DFF: d = next value, q = value; power-up = type default)",
        );
        for r in &m.regs {
            let d = &m.syms[r.d];
            let q = &m.syms[r.q];
            let SymKind::RegQ(init) = q.kind else {
                unreachable!()
            };
            p.line(
                1,
                &format!("reg {}{}{};", sg(r.d), range(d.ty.width), d.name),
            );
            p.line(
                1,
                &format!(
                    "reg {}{}{} = {};",
                    sg(r.q),
                    range(q.ty.width),
                    q.name,
                    lit(init, q.ty)
                ),
            );
        }
    }
    let locals: Vec<usize> = decl(&|k| matches!(k, SymKind::Local))
        .into_iter()
        .filter(|&s| usage.written.contains(&s) || usage.is_read(s))
        .collect();
    if !locals.is_empty() {
        p.out.push('\n');
        p.line(1, "// Local signals");
        for s in locals {
            p.line(
                1,
                &format!(
                    "reg {}{}{};",
                    sg(s),
                    range(m.syms[s].ty.width),
                    m.syms[s].name
                ),
            );
        }
    }
    if !m.temps.is_empty() {
        p.out.push('\n');
        p.line(1, "// Temporaries (values that are part-selected)");
        for &s in &m.temps {
            p.line(
                1,
                &format!(
                    "reg {}{}{};",
                    sg(s),
                    range(m.syms[s].ty.width),
                    m.syms[s].name
                ),
            );
        }
    }
    if !m.instances.is_empty() {
        p.out.push('\n');
        p.line(1, "// Sub-block ports");
        for inst in &m.instances {
            for (_, s) in &inst.conns {
                let sym = &m.syms[*s];
                match sym.kind {
                    SymKind::StubIn => p.line(
                        1,
                        &format!("reg {}{}{};", sg(*s), range(sym.ty.width), sym.name),
                    ),
                    SymKind::StubOut => p.line(
                        1,
                        &format!("wire {}{}{};", sg(*s), range(sym.ty.width), sym.name),
                    ),
                    _ => {}
                }
            }
        }
        p.out.push('\n');
        p.line(1, "// Sub-block instances");
        for inst in &m.instances {
            p.line(1, &format!("{} {} (", inst.module, inst.label));
            for (i, (port, s)) in inst.conns.iter().enumerate() {
                let comma = if i + 1 < inst.conns.len() { "," } else { "" };
                p.line(2, &format!(".{port}({}){comma}", m.syms[*s].name));
            }
            p.line(1, ");");
        }
    }
    if !m.body.is_empty() {
        p.out.push('\n');
        p.line(1, "// Combinational logic (the rust-hdl update function)");
        p.line(1, "always @(*) begin");
        p.stmts(2, &m.body);
        p.line(1, "end");
    }
    let mut clocks: Vec<usize> = m.regs.iter().map(|r| r.clock).collect();
    clocks.sort();
    clocks.dedup();
    for ck in clocks {
        p.out.push('\n');
        p.line(1, &format!("always @(posedge {}) begin", m.syms[ck].name));
        for r in m.regs.iter().filter(|r| r.clock == ck) {
            p.line(2, &format!("{} <= {};", m.syms[r.q].name, m.syms[r.d].name));
        }
        p.line(1, "end");
    }
    // Unused bits (lint idiom).
    let mut unused = vec![];
    for s in 0..m.syms.len() {
        let sym = &m.syms[s];
        let relevant = match sym.kind {
            SymKind::In => {
                !m.regs.iter().any(|r| r.clock == s)
                    && !m.instances.iter().any(|i| i.conns.iter().any(|c| c.1 == s))
            }
            SymKind::StubOut | SymKind::RegQ(_) | SymKind::Temp => true,
            SymKind::Local => usage.written.contains(&s),
            _ => false,
        };
        if !relevant {
            continue;
        }
        let read = usage.read.get(&s).copied().unwrap_or(0);
        let w = sym.ty.width;
        let mut i = 0;
        while i < w {
            if read >> i & 1 == 0 {
                let mut j = i;
                while j + 1 < w && read >> (j + 1) & 1 == 0 {
                    j += 1;
                }
                unused.push(if i == 0 && j == w - 1 {
                    sym.name.clone()
                } else {
                    p.select(s, i, j - i + 1)
                });
                i = j + 1;
            } else {
                i += 1;
            }
        }
    }
    if !unused.is_empty() {
        p.out.push('\n');
        p.line(
            1,
            "// Bits the logic never reads (lint idiom; removed by synthesis)",
        );
        p.line(
            1,
            &format!("wire jc_unused = &{{1'b0, {}, 1'b0}};", unused.join(", ")),
        );
    }
    p.out.push('\n');
    p.line(0, &format!("endmodule // {}", m.name));
    p.out
}
