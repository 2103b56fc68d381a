//! Lowering of rust-hdl's untyped AST to typed IR statements (the typing
//! rules are in the parent module's documentation).
//!
//! * this file: the lowering context and statements (assignments, `if`,
//!   `match`, loops, conditions);
//! * the [`fit`] module fits values to types (literals, unification,
//!   resizing, narrowing, selects, shifts);
//! * the [`expr`] module lowers expressions, the [`binary`] module binary
//!   operators.

mod binary;
mod expr;
mod fit;

use std::collections::BTreeMap;

use rust_hdl::core::ast::{
    VerilogBlock, VerilogBlockOrConditional, VerilogConditional, VerilogExpression as VE,
    VerilogLoop, VerilogMatch, VerilogOp, VerilogOpUnary, VerilogStatement as VS,
};

use super::{mask, parse_vlit, BinOp, CmpOp, Ex, RedOp, ShiftDir, Stmt, Sym, SymKind, TEx, Ty};
use crate::emit::names::Namer;
use crate::emit::EmitError;

// ───────────────────────────── lowering ─────────────────────────────

/// A lowered expression before it meets a context: either typed, or an
/// integer literal that takes its width from the other operand.
#[derive(Debug, Clone)]
enum Val {
    S(TEx),
    Int(i128),
}

/// A shift amount: a constant or an unsigned value.
enum Amount {
    Const(usize),
    Value(TEx),
}

/// `x << at`, of `x`'s type.
fn shl(x: TEx, at: &Amount) -> TEx {
    let ty = x.ty;
    match at {
        Amount::Const(k) => TEx::new(Ex::ShiftConst(ShiftDir::Left, Box::new(x), *k), ty),
        Amount::Value(a) => TEx::new(
            Ex::Shift(ShiftDir::Left, Box::new(x), Box::new(a.clone())),
            ty,
        ),
    }
}

/// `(base & !(mask << at)) | (value << at)`: the bits of `base` under
/// `mask`, moved to `at`, replaced by `value` (all three of `base`'s type).
fn overwrite(base: TEx, mask: TEx, value: TEx, at: &Amount) -> TEx {
    let ty = base.ty;
    let m = shl(mask, at);
    let v = shl(value, at);
    let keep = TEx::new(
        Ex::Bin(
            BinOp::And,
            Box::new(base),
            Box::new(TEx::new(Ex::Not(Box::new(m)), ty)),
        ),
        ty,
    );
    TEx::new(Ex::Bin(BinOp::Or, Box::new(keep), Box::new(v)), ty)
}

pub(super) struct Lower<'a> {
    pub(super) path: &'a str,
    pub(super) syms: &'a mut Vec<Sym>,
    pub(super) by_rust: &'a BTreeMap<String, usize>,
    pub(super) enums: &'a BTreeMap<String, (u128, usize)>,
    pub(super) namer: &'a mut Namer,
    pub(super) pending: Vec<Stmt>,
    pub(super) temps: Vec<usize>,
    pub(super) loops: Vec<(String, i128)>,
    pub(super) clock_src: BTreeMap<usize, usize>,
}

/// Rust-like rendering of a rust-hdl expression, fully parenthesised, for
/// error messages.
pub(crate) fn show(e: &VE) -> String {
    match e {
        VE::Signal(s) => s.replace('$', "."),
        VE::Literal(l) => l.to_string(),
        VE::Cast(x, b) => format!("bit_cast::<{b}>({})", show(x)),
        VE::Signed(x) => format!("signed_cast({})", show(x)),
        VE::Unsigned(x) => format!("unsigned_cast({})", show(x)),
        VE::Paren(x) => format!("({})", show(x)),
        VE::Binary(a, op, b) => format!("({} {} {})", show(a), op_str(op), show(b)),
        VE::Unary(op, x) => match op {
            VerilogOpUnary::Not => format!("!{}", show(x)),
            VerilogOpUnary::Neg => format!("-{}", show(x)),
            VerilogOpUnary::All => format!("{}.all()", show(x)),
            VerilogOpUnary::Any => format!("{}.any()", show(x)),
            VerilogOpUnary::Xor => format!("{}.xor()", show(x)),
        },
        VE::Index(x, i) => format!("{}.get_bit({})", show(x), show(i)),
        VE::Slice(x, w, o) => format!("{}.get_bits::<{w}>({})", show(x), show(o)),
        VE::IndexReplace(x, i, v) => format!("{}.replace_bit({}, {})", show(x), show(i), show(v)),
    }
}

fn op_str(op: &VerilogOp) -> &'static str {
    match op {
        VerilogOp::Add => "+",
        VerilogOp::Sub => "-",
        VerilogOp::Mul => "*",
        VerilogOp::LogicalAnd => "&&",
        VerilogOp::LogicalOr => "||",
        VerilogOp::BitXor => "^",
        VerilogOp::BitAnd => "&",
        VerilogOp::BitOr => "|",
        VerilogOp::Shl => "<<",
        VerilogOp::Shr => ">>",
        VerilogOp::Eq => "==",
        VerilogOp::Lt => "<",
        VerilogOp::Le => "<=",
        VerilogOp::Ne => "!=",
        VerilogOp::Ge => ">=",
        VerilogOp::Gt => ">",
    }
}

fn ty_str(t: Ty) -> String {
    if t.signed {
        format!("Signed<{}>", t.width)
    } else {
        format!("Bits<{}>", t.width)
    }
}

impl<'a> Lower<'a> {
    fn err(&self, e: &VE, reason: impl Into<String>) -> EmitError {
        EmitError::Untypable {
            block: self.path.to_string(),
            expr: show(e),
            reason: reason.into(),
        }
    }

    fn temp(&mut self, e: TEx) -> TEx {
        let name = self.namer.claim("tmp");
        let id = self.syms.len();
        self.syms.push(Sym {
            name: name.clone(),
            rust: name.clone(),
            ty: e.ty,
            kind: SymKind::Temp,
            is_clock: false,
            var: Some(name),
            doc: None,
        });
        self.temps.push(id);
        let ty = e.ty;
        self.pending.push(Stmt::Assign(id, e));
        TEx::new(Ex::Sig(id), ty)
    }

    // ── statements ──

    pub(super) fn block(&mut self, b: &VerilogBlock, top: bool) -> Result<Vec<Stmt>, EmitError> {
        let mut out = vec![];
        for s in b {
            out.extend(self.stmt(s, top)?);
        }
        Ok(out)
    }

    fn target(&self, name: &str, whole: &VE) -> Result<usize, EmitError> {
        let n = name.strip_suffix("$next").unwrap_or(name);
        let s = *self.by_rust.get(n).ok_or_else(|| {
            self.err(
                whole,
                format!("assignment to unknown signal `{}`", n.replace('$', ".")),
            )
        })?;
        match self.syms[s].kind {
            SymKind::Out | SymKind::Local | SymKind::RegD | SymKind::StubIn | SymKind::ClockStub => Ok(s),
            _ => Err(self.err(
                whole,
                format!(
                    "`{}` cannot be assigned (it is an input, a constant or a register/sub-block output)",
                    n.replace('$', ".")
                ),
            )),
        }
    }

    fn stmt(&mut self, s: &VS, top: bool) -> Result<Vec<Stmt>, EmitError> {
        let saved = std::mem::take(&mut self.pending);
        let r = self.stmt_inner(s, top);
        let mut pre = std::mem::replace(&mut self.pending, saved);
        let st = r?;
        pre.extend(st);
        Ok(pre)
    }

    fn stmt_inner(&mut self, s: &VS, top: bool) -> Result<Vec<Stmt>, EmitError> {
        match s {
            VS::Assignment(lhs, rhs) => self.assignment(lhs, rhs, top),
            VS::SliceAssignment {
                base,
                width,
                offset,
                replacement,
            } => self.slice_assignment(base, *width, offset, replacement),
            VS::If(c) => self.if_stmt(c),
            VS::Match(m) => self.match_stmt(m),
            VS::Loop(l) => self.loop_stmt(l, top),
            VS::Comment(c) => Ok(vec![Stmt::Comment(c.clone())]),
            VS::Macro(b) => self.block(b, top),
            VS::Link(_) => Err(EmitError::Unsupported {
                block: self.path.to_string(),
                what: "`join`/`link` connections (assign sub-block ports in update instead)".into(),
            }),
        }
    }

    /// `lhs.next = rhs`.
    fn assignment(&mut self, lhs: &VE, rhs: &VE, top: bool) -> Result<Vec<Stmt>, EmitError> {
        let VE::Signal(name) = lhs else {
            return Err(self.err(lhs, "assignment target is not a signal"));
        };
        let t = self.target(name, lhs)?;
        if self.syms[t].is_clock {
            return self.clock_assignment(t, name, rhs, top);
        }
        let ty = self.syms[t].ty;
        let v = self.expr(rhs)?;
        let e = self.fit_assign(v, ty, rhs)?;
        Ok(vec![Stmt::Assign(t, e)])
    }

    /// `<clock stub>.next = <clock input>.val()`, unconditional: recorded as
    /// the stub's clock, no statement.
    fn clock_assignment(
        &mut self,
        t: usize,
        name: &str,
        rhs: &VE,
        top: bool,
    ) -> Result<Vec<Stmt>, EmitError> {
        let src = match rhs {
            VE::Signal(r) => self.by_rust.get(r.as_str()).copied(),
            _ => None,
        };
        match src {
            Some(src)
                if top
                    && self.syms[src].kind == SymKind::In
                    && self.syms[src].is_clock
                    && self.syms[t].kind == SymKind::ClockStub =>
            {
                self.clock_src.insert(t, src);
                Ok(vec![])
            }
            _ => Err(self.err(
                rhs,
                format!(
                    "clock `{}` must be assigned unconditionally from a clock input (gated or derived clocks are not supported)",
                    name.replace('$', ".")
                ),
            )),
        }
    }

    /// `base.next = base.val().replace_bits::<width>(offset, replacement)`
    /// (rust-hdl's slice assignment).
    fn slice_assignment(
        &mut self,
        base: &VE,
        width: usize,
        offset: &VE,
        replacement: &VE,
    ) -> Result<Vec<Stmt>, EmitError> {
        let VE::Signal(name) = base else {
            return Err(self.err(base, "slice assignment target is not a signal"));
        };
        let t = self.target(name, base)?;
        let ty = self.syms[t].ty;
        let cur = TEx::new(Ex::Sig(t), ty);
        let repl = match self.expr(replacement)? {
            Val::Int(v) => self.fit_int(v, Ty::u(width), replacement)?,
            Val::S(x) => x,
        };
        if repl.ty.width != width {
            return Err(self.err(
                replacement,
                format!("replacement is {} bits, slice is {width}", repl.ty.width),
            ));
        }
        let repl = self.resize_to(repl, ty.width, ty.signed);
        let m = self.resize_to(TEx::lit(mask(width), Ty::u(width)), ty.width, ty.signed);
        let at = match self.expr(offset)? {
            Val::Int(o) => {
                Amount::Const(usize::try_from(o).map_err(|_| self.err(offset, "negative offset"))?)
            }
            Val::S(o) => Amount::Value(o),
        };
        Ok(vec![Stmt::Assign(t, overwrite(cur, m, repl, &at))])
    }

    fn if_stmt(&mut self, c: &VerilogConditional) -> Result<Vec<Stmt>, EmitError> {
        let cond = self.cond(&c.test)?;
        let then = self.block(&c.then, false)?;
        let els = match &c.otherwise {
            VerilogBlockOrConditional::Block(b) => self.block(b, false)?,
            VerilogBlockOrConditional::Conditional(s) => self.stmt(s, false)?,
            VerilogBlockOrConditional::None => vec![],
        };
        Ok(vec![Stmt::If(cond, then, els)])
    }

    /// `match` on a symbol (an expression is stored in a temporary first).
    fn match_stmt(&mut self, m: &VerilogMatch) -> Result<Vec<Stmt>, EmitError> {
        let v = self.expr(&m.test)?;
        let Val::S(mut test) = v else {
            return Err(self.err(&m.test, "match on an untyped literal"));
        };
        if !matches!(test.ex, Ex::Sig(_)) {
            test = self.temp(test);
        }
        let mut arms = vec![];
        for c in &m.cases {
            let label = self.case_label(&c.condition, test.ty, &m.test)?;
            let b = self.block(&c.block, false)?;
            arms.push((label, b));
        }
        Ok(vec![Stmt::Case(test, arms)])
    }

    /// A `for` loop over a constant range, unrolled.
    fn loop_stmt(&mut self, l: &VerilogLoop, top: bool) -> Result<Vec<Stmt>, EmitError> {
        let from = l.from.as_usize() as i128;
        let to = l.to.as_usize() as i128;
        let mut out = vec![];
        for i in from..to {
            self.loops.push((l.index.clone(), i));
            let r = self.block(&l.block, top);
            self.loops.pop();
            out.extend(r?);
        }
        Ok(out)
    }

    fn case_label(&self, cond: &str, ty: Ty, test: &VE) -> Result<Option<u128>, EmitError> {
        if cond == "default" {
            return Ok(None);
        }
        let c = cond.replace('_', "");
        let c = c.trim();
        if let Some(&(v, w)) = self.enums.get(cond) {
            if w != ty.width {
                return Err(self.err(
                    test,
                    format!(
                        "enum label `{cond}` is {w} bits, the matched value {}",
                        ty.width
                    ),
                ));
            }
            return Ok(Some(v));
        }
        let digits_end = c
            .find(['u', 'i'])
            .filter(|_| !c.starts_with("0x"))
            .unwrap_or(c.len());
        let (body, _) = c.split_at(digits_end);
        let parsed = if let Some(h) = body.strip_prefix("0x") {
            let h = h.trim_end_matches(|ch: char| !ch.is_ascii_hexdigit());
            u128::from_str_radix(h, 16).ok()
        } else if let Some(b) = body.strip_prefix("0b") {
            u128::from_str_radix(b, 2).ok()
        } else if let Some(o) = body.strip_prefix("0o") {
            u128::from_str_radix(o, 8).ok()
        } else {
            body.parse::<u128>().ok()
        };
        match parsed {
            Some(v) if v <= mask(ty.width) => Ok(Some(v)),
            Some(v) => Err(self.err(test, format!("match label {v} does not fit {}", ty_str(ty)))),
            None => Err(self.err(
                test,
                format!("match label `{cond}` is not a literal or an enum variant"),
            )),
        }
    }

    fn cond(&mut self, e: &VE) -> Result<TEx, EmitError> {
        match self.expr(e)? {
            Val::S(x) if x.ty.width == 1 => Ok(x),
            Val::S(x) => Err(self.err(e, format!("condition is {}, not a bit", ty_str(x.ty)))),
            Val::Int(_) => Err(self.err(e, "condition is an untyped literal")),
        }
    }
}
