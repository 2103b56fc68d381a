//! Backward slices of a module body, one per driven signal.
//!
//! The Verilog backend prints the combinational body as one function per
//! signal the body drives (output port, register input, sub-block input),
//! each fed to a continuous assignment (see [`super::verilog`]). A function
//! holds only the statements its signal depends on, so a simulator or a
//! linter sees the same signal-level dependencies as in the rust-hdl update
//! function — no false combinational loop through a sub-block.
//!
//! ```text
//!   deps(x)   = symbols read by every assignment to x, plus those read by
//!               the conditions (if / case) that enclose such an assignment
//!   keep(t)   = written symbols reachable from t through deps (t included)
//!   slice(t)  = the body with every assignment to a symbol outside keep(t)
//!               removed, then empty if / case statements removed
//! ```
//!
//! The slice keeps *every* assignment to each kept symbol, in the original
//! order, so each kept symbol goes through exactly the sequence of values it
//! has in the full body: the value of `t` at the end of the slice equals its
//! value at the end of the body.

use std::collections::{BTreeMap, BTreeSet};

use super::ir::{Ex, Module, Stmt, TEx};

/// Symbols read by an expression.
fn reads(e: &TEx, out: &mut BTreeSet<usize>) {
    match &e.ex {
        Ex::Sig(s) | Ex::Select(s, _) => {
            out.insert(*s);
        }
        Ex::Lit(_) => {}
        Ex::Bin(_, a, b) | Ex::Cmp(_, a, b) | Ex::Shift(_, a, b) => {
            reads(a, out);
            reads(b, out);
        }
        Ex::Not(a)
        | Ex::Neg(a)
        | Ex::Reduce(_, a)
        | Ex::Resize(a)
        | Ex::Reinterpret(a)
        | Ex::ShiftConst(_, a, _) => reads(a, out),
        Ex::Mux(c, a, b) => {
            reads(c, out);
            reads(a, out);
            reads(b, out);
        }
    }
}

fn collect_deps(ss: &[Stmt], ctx: &BTreeSet<usize>, deps: &mut BTreeMap<usize, BTreeSet<usize>>) {
    for s in ss {
        match s {
            Stmt::Assign(t, e) => {
                let d = deps.entry(*t).or_default();
                d.extend(ctx.iter().copied());
                reads(e, d);
            }
            Stmt::If(c, a, b) => {
                let mut inner = ctx.clone();
                reads(c, &mut inner);
                collect_deps(a, &inner, deps);
                collect_deps(b, &inner, deps);
            }
            Stmt::Case(c, arms) => {
                let mut inner = ctx.clone();
                reads(c, &mut inner);
                for (_, b) in arms {
                    collect_deps(b, &inner, deps);
                }
            }
            Stmt::Comment(_) => {}
        }
    }
}

/// The slices of one module body.
pub(crate) struct Slices {
    deps: BTreeMap<usize, BTreeSet<usize>>,
}

impl Slices {
    /// Analyses `m`'s body.
    pub(crate) fn of(m: &Module) -> Slices {
        let mut deps = BTreeMap::new();
        collect_deps(&m.body, &BTreeSet::new(), &mut deps);
        Slices { deps }
    }

    /// Written symbols `t` depends on, `t` included (`keep(t)`).
    pub(crate) fn keep(&self, t: usize) -> BTreeSet<usize> {
        let mut keep = BTreeSet::new();
        let mut work = vec![t];
        while let Some(s) = work.pop() {
            if let Some(d) = self.deps.get(&s) {
                if keep.insert(s) {
                    work.extend(d.iter().copied().filter(|x| !keep.contains(x)));
                }
            }
        }
        keep
    }

    /// Symbols read by the slice `slice(t)` (kept symbols included).
    pub(crate) fn read_by(&self, keep: &BTreeSet<usize>) -> BTreeSet<usize> {
        let mut r = BTreeSet::new();
        for s in keep {
            if let Some(d) = self.deps.get(s) {
                r.extend(d.iter().copied());
            }
        }
        r
    }
}

/// `ss` with only the assignments to symbols in `keep` (and the control
/// statements and comments around them).
pub(crate) fn slice(ss: &[Stmt], keep: &BTreeSet<usize>) -> Vec<Stmt> {
    let mut out: Vec<Stmt> = vec![];
    let mut comments: Vec<Stmt> = vec![];
    for s in ss {
        let kept = match s {
            Stmt::Assign(t, _) => keep.contains(t).then(|| s.clone()),
            Stmt::If(c, a, b) => {
                let (a, b) = (slice(a, keep), slice(b, keep));
                (!a.is_empty() || !b.is_empty()).then(|| Stmt::If(c.clone(), a, b))
            }
            Stmt::Case(c, arms) => {
                let arms: Vec<_> = arms.iter().map(|(l, b)| (*l, slice(b, keep))).collect();
                arms.iter()
                    .any(|a| !a.1.is_empty())
                    .then(|| Stmt::Case(c.clone(), arms))
            }
            Stmt::Comment(_) => {
                comments.push(s.clone());
                continue;
            }
        };
        // A comment survives when the statement it precedes does.
        if let Some(k) = kept {
            out.append(&mut comments);
            out.push(k);
        } else {
            comments.clear();
        }
    }
    out
}
