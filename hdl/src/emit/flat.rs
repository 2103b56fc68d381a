//! Flattening: the sequential rust-hdl update → one assignment per value.
//!
//! Both printers consume the flattened module: its body is a list of
//! single assignments in dependency order (no `if`, no `case`, each symbol
//! written once), printed as continuous assignments (Verilog `assign` /
//! `wire x = …`, VHDL concurrent signal assignments). A continuous
//! assignment is evaluated at time 0 by every simulator, so every output is
//! defined before the first clock edge.
//!
//! ```text
//!   symbolic execution   env: symbol → its current value (a name or a literal)
//!     x = e              value of e under env; a non-trivial one is a node
//!     if c {a} else {b}  both branches from env; a symbol whose values
//!                        differ becomes the node  c ? a : b
//!     match t {…}        the same, a chain over the conditions t == label
//!   identical nodes are one node (hash-consing), 1-bit muxes of constants
//!   become and/or/not
//!   finish (finish.rs)   dead registers dropped; a node used twice (or
//!                        part-selected) is a wire named from the symbol it
//!                        is a value of, else inlined where it is used; a
//!                        driven signal whose value is a node takes that
//!                        node's assignment; pass-through wires become
//!                        plain port connections
//!   reset (reset.rs)     a register's synchronous reset (`rst ? INIT :
//!                        next`) is taken out of its next value, for the
//!                        printers' `if (rst)` in the clocked block
//! ```
//!
//! The value of each driven signal (output port, register input, sub-block
//! input) at the end of the update is exactly that of the sequential body:
//! every read sees the latest write (rust-hdl's `.next`/`.val()`), a read
//! before any write is 0 (the value a temporary is reset to).

use std::collections::BTreeMap;

use super::ir::{mask, CmpOp, Ex, Module, Stmt, Sym, SymKind, TEx, Ty};
use super::Lang;

mod finish;
mod reset;
mod simplify;

/// Symbol → current value (always a leaf: a name, a part of one, a literal).
type Env = BTreeMap<usize, TEx>;

/// `m` flattened (see the module documentation); `lang` decides which
/// pass-through wires can become port connections.
pub(crate) fn flatten(m: &Module, lang: Lang) -> Module {
    let mut f = Flat::new(m);
    let mut env = Env::new();
    f.block(&m.body, &mut env);
    let mut m = f.finish(&env, lang);
    reset::split(&mut m);
    m
}

/// Is `k` a signal the body drives that is seen outside it?
fn is_driven(k: &SymKind) -> bool {
    matches!(k, SymKind::Out | SymKind::RegD | SymKind::StubIn)
}

/// Can the body write `k` (a read before the first write is 0)?
fn is_writable(k: &SymKind) -> bool {
    is_driven(k) || matches!(k, SymKind::Local | SymKind::Temp)
}

fn is_leaf(e: &TEx) -> bool {
    matches!(e.ex, Ex::Sig(_) | Ex::Select(..) | Ex::Lit(_))
}

struct Flat {
    /// The module, symbols extended by one per node.
    m: Module,
    /// Symbols of the original module; nodes are `base..`.
    base: usize,
    /// Definition of every node.
    defs: BTreeMap<usize, TEx>,
    /// The symbol a node is a value of (none for a condition).
    hint: BTreeMap<usize, usize>,
    /// Node by definition (`{:?}`), for hash-consing.
    cons: BTreeMap<String, usize>,
    /// Source comments, by the node (or driven symbol) they precede.
    notes: BTreeMap<usize, Vec<String>>,
    pending: Vec<String>,
    /// Number of nodes when each driven symbol was last written.
    last_write: BTreeMap<usize, usize>,
}

impl Flat {
    fn new(m: &Module) -> Flat {
        Flat {
            m: m.clone(),
            base: m.syms.len(),
            defs: BTreeMap::new(),
            hint: BTreeMap::new(),
            cons: BTreeMap::new(),
            notes: BTreeMap::new(),
            pending: vec![],
            last_write: BTreeMap::new(),
        }
    }

    fn is_node(&self, s: usize) -> bool {
        s >= self.base
    }

    fn block(&mut self, ss: &[Stmt], env: &mut Env) {
        for s in ss {
            match s {
                Stmt::Assign(t, e) => self.assign(*t, e, env),
                Stmt::If(c, a, b) => self.if_stmt(c, a, b, env),
                Stmt::Case(t, arms) => self.case(t, arms, env),
                Stmt::Comment(c) => self.pending.push(c.replace('\n', " ")),
            }
        }
    }

    fn assign(&mut self, t: usize, e: &TEx, env: &mut Env) {
        let v = self.ev(e, env);
        let v = self.leafy(v, Some(t));
        if !self.pending.is_empty() {
            let key = match v.ex {
                Ex::Sig(n) if self.is_node(n) => n,
                _ => t,
            };
            let p = std::mem::take(&mut self.pending);
            self.notes.entry(key).or_default().extend(p);
        }
        self.last_write.insert(t, self.m.syms.len() - self.base);
        env.insert(t, v);
    }

    fn if_stmt(&mut self, c: &TEx, a: &[Stmt], b: &[Stmt], env: &mut Env) {
        let mut c = self.ev(c, env);
        let (mut a, mut b) = (a, b);
        while let Ex::Not(x) = c.ex {
            c = *x;
            (a, b) = (b, a);
        }
        let c = self.leafy(c, None);
        let (mut ea, mut eb) = (env.clone(), env.clone());
        self.block(a, &mut ea);
        self.block(b, &mut eb);
        match c.ex {
            Ex::Lit(v) => *env = if v & 1 == 1 { ea } else { eb },
            _ => self.merge(env, &[(c, ea)], eb),
        }
    }

    /// A `match` as a chain over `t == label`; the default arm (or, with
    /// none, the values before the `match`) is the last `else`.
    fn case(&mut self, t: &TEx, arms: &[(Option<u128>, Vec<Stmt>)], env: &mut Env) {
        let tv = self.ev(t, env);
        let tv = self.leafy(tv, None);
        let mut labelled = vec![];
        let mut default = None;
        for (l, body) in arms {
            let mut e = env.clone();
            self.block(body, &mut e);
            match l {
                Some(v) => labelled.push((*v, e)),
                None if default.is_none() => default = Some(e),
                None => {}
            }
        }
        let full = tv.ty.width < 64 && labelled.len() as u128 >= 1u128 << tv.ty.width;
        let default = match default {
            Some(d) => d,
            None if full => labelled.pop().expect("a full case has arms").1,
            None => env.clone(),
        };
        let mut conds = vec![];
        for (v, e) in labelled {
            let cmp = TEx::new(
                Ex::Cmp(
                    CmpOp::Eq,
                    Box::new(tv.clone()),
                    Box::new(TEx::lit(v, tv.ty)),
                ),
                Ty::u(1),
            );
            let c = self.mk(cmp);
            conds.push((c, e));
        }
        self.merge(env, &conds, default);
    }

    /// `env` := for every symbol, `c1 ? v1 : c2 ? v2 : … : dflt` of its
    /// values in the branch environments.
    fn merge(&mut self, env: &mut Env, arms: &[(TEx, Env)], dflt: Env) {
        let mut keys: Vec<usize> = dflt.keys().copied().collect();
        for (_, e) in arms {
            keys.extend(e.keys().copied());
        }
        keys.sort_unstable();
        keys.dedup();
        let mut out = Env::new();
        for k in keys {
            let ty_k = self.m.syms[k].ty;
            let zero = || TEx::lit(0, ty_k);
            let mut v = dflt.get(&k).cloned().unwrap_or_else(zero);
            for (c, e) in arms.iter().rev() {
                let a = e.get(&k).cloned().unwrap_or_else(zero);
                let ty = a.ty;
                v = self.mk(TEx::new(
                    Ex::Mux(Box::new(c.clone()), Box::new(a), Box::new(v)),
                    ty,
                ));
            }
            if let Ex::Sig(n) = v.ex {
                if self.is_node(n) {
                    self.hint.entry(n).or_insert(k);
                }
            }
            out.insert(k, v);
        }
        *env = out;
    }

    /// `e` itself if it is a leaf, else (a reference to) its node; `hint`
    /// is the symbol the value is assigned to.
    fn leafy(&mut self, e: TEx, hint: Option<usize>) -> TEx {
        let e = if is_leaf(&e) { e } else { self.intern(e) };
        if let (Ex::Sig(n), Some(h)) = (&e.ex, hint) {
            if self.is_node(*n) {
                self.hint.entry(*n).or_insert(h);
            }
        }
        e
    }

    /// The node defined as `e` (a new one unless an identical one exists).
    fn intern(&mut self, e: TEx) -> TEx {
        let key = format!("{e:?}");
        let ty = e.ty;
        let n = match self.cons.get(&key) {
            Some(&n) => n,
            None => {
                let n = self.m.syms.len();
                self.m.syms.push(Sym {
                    name: String::new(),
                    rust: String::new(),
                    ty,
                    kind: SymKind::Local,
                    is_clock: false,
                    var: None,
                    doc: None,
                });
                self.defs.insert(n, e);
                self.cons.insert(key, n);
                n
            }
        };
        TEx::new(Ex::Sig(n), ty)
    }

    /// The current value of symbol `s`.
    fn read(&self, s: usize, env: &Env) -> TEx {
        let sym = &self.m.syms[s];
        match env.get(&s) {
            Some(v) => v.clone(),
            None if is_writable(&sym.kind) => TEx::lit(0, sym.ty),
            None => TEx::new(Ex::Sig(s), sym.ty),
        }
    }

    /// `ty.width` bits from bit `lo` of the leaf `v`.
    fn select_of(&self, v: TEx, lo: usize, ty: Ty) -> TEx {
        let ex = match v.ex {
            Ex::Sig(x) if lo == 0 && self.m.syms[x].ty == ty => Ex::Sig(x),
            Ex::Sig(x) => Ex::Select(x, lo),
            Ex::Select(x, lo2) if lo + lo2 == 0 && self.m.syms[x].ty == ty => Ex::Sig(x),
            Ex::Select(x, lo2) => Ex::Select(x, lo + lo2),
            Ex::Lit(c) => Ex::Lit(c >> lo & mask(ty.width)),
            _ => unreachable!("environment values are leaves"),
        };
        TEx::new(ex, ty)
    }

    /// `e` with every symbol replaced by its current value; every compound
    /// value is a node (identical ones are one node), so logic that two
    /// signals share is found and named once.
    fn ev(&mut self, e: &TEx, env: &Env) -> TEx {
        let ex = match &e.ex {
            Ex::Sig(s) => return self.read(*s, env),
            Ex::Select(s, lo) => return self.select_of(self.read(*s, env), *lo, e.ty),
            Ex::Lit(v) => Ex::Lit(*v),
            Ex::Bin(op, x, y) => Ex::Bin(*op, self.evb(x, env), self.evb(y, env)),
            Ex::Cmp(op, x, y) => Ex::Cmp(*op, self.evb(x, env), self.evb(y, env)),
            Ex::Not(x) => Ex::Not(self.evb(x, env)),
            Ex::Neg(x) => Ex::Neg(self.evb(x, env)),
            Ex::Reduce(op, x) => Ex::Reduce(*op, self.evb(x, env)),
            Ex::Resize(x) => Ex::Resize(self.evb(x, env)),
            Ex::Reinterpret(x) => Ex::Reinterpret(self.evb(x, env)),
            Ex::ShiftConst(d, x, k) => Ex::ShiftConst(*d, self.evb(x, env), *k),
            Ex::Shift(d, x, k) => Ex::Shift(*d, self.evb(x, env), self.evb(k, env)),
            Ex::Mux(c, x, y) => Ex::Mux(self.evb(c, env), self.evb(x, env), self.evb(y, env)),
        };
        self.mk(TEx::new(ex, e.ty))
    }

    fn evb(&mut self, e: &TEx, env: &Env) -> Box<TEx> {
        Box::new(self.ev(e, env))
    }

    /// `e` (operands already leaves) simplified, as a leaf.
    fn mk(&mut self, e: TEx) -> TEx {
        let e = self.simplify(e);
        self.leafy(e, None)
    }

    /// The definition of a node, or `e` itself.
    fn peek<'a>(&'a self, e: &'a TEx) -> &'a TEx {
        match e.ex {
            Ex::Sig(n) if self.is_node(n) => &self.defs[&n],
            _ => e,
        }
    }
}

/// Calls `f` on every symbol `e` reads; `named` is true where the printers
/// need a name (the base of a part-select, a sign-extended operand).
pub(crate) fn visit(e: &TEx, f: &mut impl FnMut(usize, bool)) {
    match &e.ex {
        Ex::Sig(s) => f(*s, false),
        Ex::Select(s, _) => f(*s, true),
        Ex::Lit(_) => {}
        Ex::Bin(_, a, b) | Ex::Cmp(_, a, b) | Ex::Shift(_, a, b) => {
            visit(a, f);
            visit(b, f);
        }
        Ex::Resize(a) if a.ty.signed => match a.ex {
            Ex::Sig(s) => f(s, true),
            _ => visit(a, f),
        },
        Ex::Not(a)
        | Ex::Neg(a)
        | Ex::Reduce(_, a)
        | Ex::Resize(a)
        | Ex::Reinterpret(a)
        | Ex::ShiftConst(_, a, _) => visit(a, f),
        Ex::Mux(c, a, b) => {
            visit(c, f);
            visit(a, f);
            visit(b, f);
        }
    }
}

/// `e` with every symbol reference rewritten by `f` (which returns the
/// replacement of `Sig(s)`, or `None` to keep it).
pub(crate) fn rewrite(e: &TEx, f: &mut impl FnMut(usize) -> Option<TEx>) -> TEx {
    let mut b = |x: &TEx| Box::new(rewrite(x, f));
    let ex = match &e.ex {
        Ex::Sig(s) => return f(*s).unwrap_or_else(|| e.clone()),
        Ex::Select(s, lo) => match f(*s) {
            None => e.ex.clone(),
            Some(TEx { ex: Ex::Sig(x), .. }) => Ex::Select(x, *lo),
            Some(TEx {
                ex: Ex::Select(x, lo2),
                ..
            }) => Ex::Select(x, lo + lo2),
            Some(TEx { ex: Ex::Lit(c), .. }) => Ex::Lit(c >> lo & mask(e.ty.width)),
            Some(_) => unreachable!("a part-selected value is a name"),
        },
        Ex::Lit(v) => Ex::Lit(*v),
        Ex::Bin(op, x, y) => Ex::Bin(*op, b(x), b(y)),
        Ex::Cmp(op, x, y) => Ex::Cmp(*op, b(x), b(y)),
        Ex::Not(x) => Ex::Not(b(x)),
        Ex::Neg(x) => Ex::Neg(b(x)),
        Ex::Reduce(op, x) => Ex::Reduce(*op, b(x)),
        Ex::Resize(x) => Ex::Resize(b(x)),
        Ex::Reinterpret(x) => Ex::Reinterpret(b(x)),
        Ex::ShiftConst(d, x, k) => Ex::ShiftConst(*d, b(x), *k),
        Ex::Shift(d, x, k) => Ex::Shift(*d, b(x), b(k)),
        Ex::Mux(c, x, y) => Ex::Mux(b(c), b(x), b(y)),
    };
    TEx::new(ex, e.ty)
}
