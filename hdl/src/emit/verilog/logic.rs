//! The combinational logic: one continuous assignment per value of the
//! flattened body (see [`crate::emit::flat`]) but the register next values
//! the clocked block assigns ([`super::clocked_next`]).

use super::{range, sign, P};
use crate::emit::ir::{BinOp, Ex, Stmt, SymKind, TEx};

/// Longest single-line assignment; a longer mux chain is printed one
/// condition per line.
const WIDE: usize = 100;

/// Prints the assignments: `wire x = …;` for a named intermediate value,
/// `assign x = …;` for a port, register input or sub-block input.
pub(super) fn assignments(p: &mut P<'_>) {
    let m = p.m;
    if m.body.is_empty() {
        return;
    }
    p.out.push('\n');
    p.line(
        1,
        "// Combinational logic (the rust-hdl update), one continuous assignment per",
    );
    p.line(
        1,
        "// value: evaluated at time 0 by every simulator, so every output is defined",
    );
    p.line(1, "// before the first clock edge.");
    let mut comments = vec![];
    for s in &m.body {
        match s {
            Stmt::Comment(c) => comments.push(c),
            // with its comments, in the clocked block
            Stmt::Assign(t, _) if p.next.contains_key(t) => comments.clear(),
            Stmt::Assign(t, e) => {
                for c in comments.drain(..) {
                    p.line(1, &format!("// {c}"));
                }
                let sym = &m.syms[*t];
                let connected = m
                    .instances
                    .iter()
                    .any(|i| i.conns.iter().any(|c| c.sym == *t));
                let lhs = if sym.kind == SymKind::Local && !connected {
                    format!("wire {}{}{}", sign(m, *t), range(sym.ty.width), sym.name)
                } else {
                    format!("assign {}", sym.name)
                };
                assignment(p, 1, &lhs, "=", e);
            }
            _ => unreachable!("the flattened body has assignments only"),
        }
    }
}

/// `lhs op e;` (`op` is `=` or `<=`) at indent `ind`; a long one is
/// broken: a mux chain one `cond ? value :` per line, an and/or chain one
/// operand per line.
pub(super) fn assignment(p: &mut P<'_>, ind: usize, lhs: &str, op: &str, e: &TEx) {
    let one = format!("{lhs} {op} {};", p.ex(e));
    if one.len() + 4 * ind <= WIDE {
        p.line(ind, &one);
        return;
    }
    match &e.ex {
        Ex::Mux(..) => {
            p.line(ind, &format!("{lhs} {op}"));
            let mut e = e;
            while let Ex::Mux(c, a, b) = &e.ex {
                let l = format!("{} ? {} :", p.ex(c), p.ex(a));
                p.line(ind + 1, &l);
                e = b;
            }
            let l = format!("{};", p.ex(e));
            p.line(ind + 1, &l);
        }
        Ex::Bin(bop @ (BinOp::And | BinOp::Or), ..) => {
            let mut terms = vec![];
            chain(e, *bop, &mut terms);
            let sym = if *bop == BinOp::And { "&" } else { "|" };
            p.line(ind, &format!("{lhs} {op}"));
            for (i, t) in terms.iter().enumerate() {
                let head = if i == 0 { "  " } else { sym };
                let tail = if i + 1 == terms.len() { ";" } else { "" };
                let l = format!("{head} {}{tail}", p.ex(t));
                p.line(ind + 1, &l);
            }
        }
        _ => p.line(ind, &one),
    }
}

/// The operands of the `op` chain `e` (`(a op b) op c` → a, b, c).
fn chain<'a>(e: &'a TEx, op: BinOp, out: &mut Vec<&'a TEx>) {
    match &e.ex {
        Ex::Bin(o, a, b) if *o == op => {
            chain(a, op, out);
            chain(b, op, out);
        }
        _ => out.push(e),
    }
}
