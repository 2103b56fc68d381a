//! The synchronous reset, factored out of the registers' next values.
//!
//! rust-hdl blocks write their reset as the first branch of the update
//! (`if self.rst.val() { r.d.next = INIT } else { … }`), so after
//! flattening a register's next value has one of three shapes at its root:
//!
//! ```text
//!   d = rst ? INIT : next          (any width)
//!   d = (~rst) & next              (1 bit, INIT = 0; an and-chain's first term)
//!   d = rst | next                 (1 bit, INIT = 1; an or-chain's first term)
//! ```
//!
//! Each becomes `d = next` and the register's [`Reg::reset`] = (rst, INIT):
//! the printers write the clocked block as a hand-written synchronous reset
//! does,
//!
//! ```text
//!   always @(posedge clock)            process (clock) begin if rising_edge(clock) then
//!       if (rst) q <= INIT;                if rst = '1' then q <= INIT;
//!       else     q <= d;                   else q <= d; end if; …
//! ```
//!
//! which is the same register (d = rst ? INIT : next) and lets a simulator
//! evaluate `next` without the reset input: a cycle-based simulator
//! (Verilator) re-evaluates on every `eval()` all logic that depends on a
//! top-level input, and the reset reaches nearly every next value.
//!
//! Only a next value that nothing else reads is split (the wire `d` then
//! differs from rust-hdl's `d` while the reset is high), and only on the
//! module's 1-bit input named as the core's reset (`rst`, the name every
//! block's reset port shares).

use std::collections::BTreeSet;

use jcservo_model::core::CoreIn;

use crate::emit::ir::{chain, BinOp, Ex, Module, Stmt, SymKind, TEx, Usage};

/// Splits the reset off every eligible register of `m` (see the module
/// documentation).
pub(super) fn split(m: &mut Module) {
    let Some(rst) = (0..m.syms.len()).find(|&s| {
        let sym = &m.syms[s];
        sym.kind == SymKind::In && sym.name == CoreIn::NAME.rst && sym.ty.width == 1
    }) else {
        return;
    };
    let usage = Usage::of(m);
    let connected: BTreeSet<usize> = m
        .instances
        .iter()
        .flat_map(|i| i.conns.iter().map(|c| c.sym))
        .collect();
    for k in 0..m.regs.len() {
        let d = m.regs[k].d;
        if usage.is_read(d) || connected.contains(&d) {
            continue;
        }
        let mut at = m
            .body
            .iter()
            .enumerate()
            .filter(|(_, s)| matches!(s, Stmt::Assign(t, _) if *t == d))
            .map(|(i, _)| i);
        let (Some(i), None) = (at.next(), at.next()) else {
            continue;
        };
        let Stmt::Assign(_, e) = &m.body[i] else {
            unreachable!()
        };
        if let Some((init, next)) = peel(e, rst) {
            m.body[i] = Stmt::Assign(d, next);
            m.regs[k].reset = Some((rst, init));
        }
    }
}

/// `(INIT, next)` if `e` is one of the three reset shapes on `rst`.
fn peel(e: &TEx, rst: usize) -> Option<(u128, TEx)> {
    let is_rst = |x: &TEx| x.ex == Ex::Sig(rst);
    match &e.ex {
        Ex::Mux(c, a, b) if is_rst(c) => match a.ex {
            Ex::Lit(v) => Some((v, (**b).clone())),
            _ => None,
        },
        Ex::Bin(op @ (BinOp::And | BinOp::Or), _, _) if e.ty.width == 1 => {
            let mut terms = vec![];
            chain(e, *op, &mut terms);
            let (first, init) = match op {
                BinOp::And => (matches!(&terms[0].ex, Ex::Not(x) if is_rst(x)), 0),
                _ => (is_rst(terms[0]), 1),
            };
            if !first {
                return None;
            }
            let next = terms[1..]
                .iter()
                .map(|t| (*t).clone())
                .reduce(|a, b| TEx::new(Ex::Bin(*op, Box::new(a), Box::new(b)), e.ty))?;
            Some((init, next))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emit::ir::Ty;

    fn sig(s: usize) -> TEx {
        TEx::new(Ex::Sig(s), Ty::u(1))
    }
    fn bin(op: BinOp, a: TEx, b: TEx) -> TEx {
        let ty = a.ty;
        TEx::new(Ex::Bin(op, Box::new(a), Box::new(b)), ty)
    }
    fn not(a: TEx) -> TEx {
        let ty = a.ty;
        TEx::new(Ex::Not(Box::new(a)), ty)
    }

    #[test]
    fn the_three_shapes_peel_and_others_do_not() {
        let (rst, x, y) = (0, 1, 2);
        // (~rst & x) & y → 0, x & y
        let e = bin(BinOp::And, bin(BinOp::And, not(sig(rst)), sig(x)), sig(y));
        assert_eq!(peel(&e, rst), Some((0, bin(BinOp::And, sig(x), sig(y)))));
        // rst | x → 1, x
        assert_eq!(
            peel(&bin(BinOp::Or, sig(rst), sig(x)), rst),
            Some((1, sig(x)))
        );
        // rst ? 8'h5 : v → 5, v
        let v = TEx::new(Ex::Sig(x), Ty::u(8));
        let five = TEx::new(Ex::Lit(5), Ty::u(8));
        let m = TEx::new(
            Ex::Mux(Box::new(sig(rst)), Box::new(five), Box::new(v.clone())),
            Ty::u(8),
        );
        assert_eq!(peel(&m, rst), Some((5, v)));
        // the reset not first, not a literal, or another input: unchanged
        assert_eq!(peel(&bin(BinOp::And, sig(x), not(sig(rst))), rst), None);
        assert_eq!(peel(&bin(BinOp::Or, sig(x), sig(rst)), rst), None);
        let m = TEx::new(
            Ex::Mux(Box::new(sig(rst)), Box::new(sig(y)), Box::new(sig(x))),
            Ty::u(1),
        );
        assert_eq!(peel(&m, rst), None);
        assert_eq!(peel(&bin(BinOp::And, not(sig(y)), sig(x)), rst), None);
        // ~rst alone has no next value to keep
        assert_eq!(peel(&not(sig(rst)), rst), None);
    }
}
