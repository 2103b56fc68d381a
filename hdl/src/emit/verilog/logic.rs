//! The combinational logic: one continuous assignment per value of the
//! flattened body (see [`crate::emit::flat`]).

use super::{range, sign, P};
use crate::emit::ir::{chain, BinOp, Ex, Stmt, SymKind, TEx};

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
    for s in &m.body {
        match s {
            Stmt::Comment(c) => p.line(1, &format!("// {c}")),
            Stmt::Assign(t, e) => {
                let sym = &m.syms[*t];
                let connected = m
                    .instances
                    .iter()
                    .any(|i| i.conns.iter().any(|c| c.sym == *t));
                let lhs = if sym.kind == SymKind::Local && !connected {
                    if let Some(d) = &sym.doc {
                        p.line(1, &format!("// {d}"));
                    }
                    format!("wire {}{}{}", sign(m, *t), range(sym.ty.width), sym.name)
                } else {
                    format!("assign {}", sym.name)
                };
                assignment(p, &lhs, e);
            }
            _ => unreachable!("the flattened body has assignments only"),
        }
    }
}

/// `lhs = e;`; a long one is broken: a mux chain one `cond ? value :` per
/// line, an and/or chain one operand per line.
fn assignment(p: &mut P<'_>, lhs: &str, e: &TEx) {
    let one = format!("{lhs} = {};", p.ex(e));
    if one.len() + 4 <= WIDE {
        p.line(1, &one);
        return;
    }
    match &e.ex {
        Ex::Mux(..) => {
            p.line(1, &format!("{lhs} ="));
            let mut e = e;
            while let Ex::Mux(c, a, b) = &e.ex {
                let l = format!("{} ? {} :", p.ex(c), p.ex(a));
                p.line(2, &l);
                e = b;
            }
            let l = format!("{};", p.ex(e));
            p.line(2, &l);
        }
        Ex::Bin(op @ (BinOp::And | BinOp::Or), ..) => {
            let mut terms = vec![];
            chain(e, *op, &mut terms);
            let sym = if *op == BinOp::And { "&" } else { "|" };
            p.line(1, &format!("{lhs} ="));
            for (i, t) in terms.iter().enumerate() {
                let head = if i == 0 { "  " } else { sym };
                let tail = if i + 1 == terms.len() { ";" } else { "" };
                let l = format!("{head} {}{tail}", p.ex(t));
                p.line(2, &l);
            }
        }
        _ => p.line(1, &one),
    }
}
