//! IR data types (what the printers consume) and the usage analysis. The
//! core's modules are built from rust-hdl by the parent module; board tops
//! are built by hand (`crate::board::top`) from the same types.

use std::collections::{BTreeMap, BTreeSet};

// ───────────────────────────── IR types ─────────────────────────────

/// Width and signedness of a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) struct Ty {
    /// Bits, ≥ 1.
    pub(crate) width: usize,
    /// Two's complement (`Signed<N>`) or unsigned (`Bits<N>`, `Bit`).
    pub(crate) signed: bool,
}

impl Ty {
    pub(crate) fn u(width: usize) -> Ty {
        Ty {
            width,
            signed: false,
        }
    }
}

/// What a symbol is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum SymKind {
    /// Module input port.
    In,
    /// Module output port.
    Out,
    /// Module bidirectional port (board tops only: a pad, connected to the
    /// `PACKAGE_PIN`/`IO` pin of a vendor I/O primitive, never to logic).
    InOut,
    /// `Signal<Local, _>`.
    Local,
    /// `Constant<_>` field, with its value.
    Const(u128),
    /// Register input (`reg$d`), written by the logic.
    RegD,
    /// Register output (`reg$q`) with its power-up value.
    RegQ(u128),
    /// Input port of a sub-block, written by the logic.
    StubIn,
    /// Output port of a sub-block, driven by the instance.
    StubOut,
    /// Temporary introduced by the emitter (always written before read).
    Temp,
    /// Clock input of a register or sub-block (resolved, not declared).
    ClockStub,
}

/// One named object of a module.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Sym {
    /// Legal, unique HDL name (identical in both languages).
    pub(crate) name: String,
    /// The rust-hdl name (`encoder$position`).
    pub(crate) rust: String,
    /// Type.
    pub(crate) ty: Ty,
    /// Kind.
    pub(crate) kind: SymKind,
    /// Is of rust-hdl type `Clock`.
    pub(crate) is_clock: bool,
    /// Name of the VHDL process variable used when the body reads this
    /// symbol after writing it (`None` otherwise): the symbol's own name for
    /// locals and temporaries (no signal exists), `<name>_v` otherwise.
    pub(crate) var: Option<String>,
    /// The first line of the rust-hdl field's doc (`emit/docs.rs`), printed
    /// as the symbol's comment.
    pub(crate) doc: Option<String>,
}

/// Binary operators (both operands have the result type).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BinOp {
    /// `+` modulo 2^W.
    Add,
    /// `-` modulo 2^W.
    Sub,
    /// `*` modulo 2^W.
    Mul,
    /// Bitwise and.
    And,
    /// Bitwise or.
    Or,
    /// Bitwise xor.
    Xor,
    /// `&&` (1 bit).
    LAnd,
    /// `||` (1 bit).
    LOr,
}

/// Comparisons (operands of equal type, result 1 bit).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CmpOp {
    /// `==`
    Eq,
    /// `!=`
    Ne,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
}

/// Reductions to one bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RedOp {
    /// All bits set.
    And,
    /// Any bit set.
    Or,
    /// Parity.
    Xor,
}

/// Shift direction (logical; result keeps the left operand's width).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ShiftDir {
    /// `<<`
    Left,
    /// `>>` (logical, unsigned only)
    Right,
}

/// A typed expression.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct TEx {
    /// The node.
    pub(crate) ex: Ex,
    /// Its type.
    pub(crate) ty: Ty,
}

/// Expression nodes. Invariants: operands of `Bin`/`Cmp`/`Mux` arms have the
/// node's type; `Resize` only extends; `Select` stays inside its symbol.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Ex {
    /// A symbol (index into `Module::syms`).
    Sig(usize),
    /// `ty.width` bits of a symbol starting at bit `lo`.
    Select(usize, usize),
    /// A literal (two's complement bits of `ty.width`).
    Lit(u128),
    /// Binary operator.
    Bin(BinOp, Box<TEx>, Box<TEx>),
    /// Comparison.
    Cmp(CmpOp, Box<TEx>, Box<TEx>),
    /// Bitwise not.
    Not(Box<TEx>),
    /// Two's complement negation.
    Neg(Box<TEx>),
    /// Reduction.
    Reduce(RedOp, Box<TEx>),
    /// Extension to `ty.width` (sign-extends iff the operand is signed).
    Resize(Box<TEx>),
    /// Same bits, signedness of `ty`.
    Reinterpret(Box<TEx>),
    /// Shift by a constant.
    ShiftConst(ShiftDir, Box<TEx>, usize),
    /// Shift by an unsigned value.
    Shift(ShiftDir, Box<TEx>, Box<TEx>),
    /// `c ? a : b` (c is 1 bit).
    Mux(Box<TEx>, Box<TEx>, Box<TEx>),
}

impl TEx {
    pub(crate) fn new(ex: Ex, ty: Ty) -> TEx {
        TEx { ex, ty }
    }
    pub(crate) fn lit(v: u128, ty: Ty) -> TEx {
        TEx::new(Ex::Lit(v & mask(ty.width)), ty)
    }
    /// Is this a (part of a) symbol, printable with a part-select?
    pub(crate) fn is_name(&self) -> bool {
        matches!(self.ex, Ex::Sig(_) | Ex::Select(..))
    }
}

/// Statements of the combinational body (sequential semantics: a read sees
/// the latest write, exactly like rust-hdl's `.next`/`.val()` on locals and
/// outputs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Stmt {
    /// `sym = expr` (types equal).
    Assign(usize, TEx),
    /// if / else.
    If(TEx, Vec<Stmt>, Vec<Stmt>),
    /// Case on a symbol; `None` label = default.
    Case(TEx, Vec<(Option<u128>, Vec<Stmt>)>),
    /// A comment carried over from the Rust source.
    Comment(String),
}

/// A register (an inlined rust-hdl `DFF`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Reg {
    /// The `d` symbol.
    pub(crate) d: usize,
    /// The `q` symbol.
    pub(crate) q: usize,
    /// The clock port symbol.
    pub(crate) clock: usize,
    /// A synchroniser stage for an asynchronous input (rust-hdl field named
    /// `sync<k>`): printed with `(* async_reg = "true" *)` in Verilog and
    /// the `ASYNC_REG` attribute in VHDL, so synthesis keeps the stages
    /// together and timing tools treat them as metastability flops.
    pub(crate) sync: bool,
    /// Synchronous reset factored out of the next value (`flat/reset.rs`):
    /// while this 1-bit input is high the register loads the literal, and
    /// `d` holds the next value otherwise. `None`: `q` loads `d`.
    pub(crate) reset: Option<(usize, u128)>,
}

/// A sub-block instance.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Instance {
    /// Instance label.
    pub(crate) label: String,
    /// Module (entity) name.
    pub(crate) module: String,
    /// Port connections, in the child's port order.
    pub(crate) conns: Vec<Conn>,
    /// Parameters (Verilog `#(...)`, VHDL `generic map`); empty for the
    /// modules this emitter generates (they have none).
    pub(crate) params: Vec<(String, Param)>,
    /// `Some(ports)` for a vendor primitive that is not generated here (a
    /// black box): VHDL instantiates it through a component declaration
    /// built from these ports and the parameters' types.
    pub(crate) black_box: Option<Vec<BlackBoxPort>>,
}

/// One port connection of an [`Instance`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Conn {
    /// The child's port name.
    pub(crate) port: String,
    /// The parent symbol.
    pub(crate) sym: usize,
    /// `Some(i)`: only bit `i` of the symbol (a 1-bit child port).
    pub(crate) bit: Option<usize>,
}

impl Conn {
    /// A connection of a whole symbol.
    pub(crate) fn whole(port: &str, sym: usize) -> Conn {
        Conn {
            port: port.to_string(),
            sym,
            bit: None,
        }
    }
}

/// An instance parameter value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Param {
    /// A bit vector (`6'b101001` / `"101001"`; width 1: `1'b0` / `'0'`).
    Bits(usize, u128),
    /// An integer.
    Int(i64),
    /// A real number, printed as given (e.g. `10.0`).
    Real(String),
    /// A string.
    Str(String),
}

/// A port of a black-box primitive (for the VHDL component declaration).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct BlackBoxPort {
    /// Port name, as the vendor spells it.
    pub(crate) name: String,
    /// Direction: `SymKind::In`, `SymKind::Out` or `SymKind::InOut`.
    pub(crate) dir: SymKind,
    /// Width in bits.
    pub(crate) width: usize,
}

/// One generated module/entity.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Module {
    /// Module/entity name.
    pub(crate) name: String,
    /// rust-hdl path of the first instance (`jcservo_core.encoder`).
    pub(crate) path: String,
    /// Paths of further instances that share this module.
    pub(crate) also: Vec<String>,
    /// Every symbol; ports first, in Probe order.
    pub(crate) syms: Vec<Sym>,
    /// Registers.
    pub(crate) regs: Vec<Reg>,
    /// Sub-block instances.
    pub(crate) instances: Vec<Instance>,
    /// Temporaries (reset to 0 at the top of the body).
    pub(crate) temps: Vec<usize>,
    /// The combinational body.
    pub(crate) body: Vec<Stmt>,
}

impl Module {
    /// Indices of the ports, in order.
    pub(crate) fn ports(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.syms.len()).filter(|&i| {
            matches!(
                self.syms[i].kind,
                SymKind::In | SymKind::Out | SymKind::InOut
            )
        })
    }

    /// The clocks of the registers, each once, in symbol order (one clocked
    /// block each).
    pub(crate) fn clocks(&self) -> Vec<usize> {
        let mut clocks: Vec<usize> = self.regs.iter().map(|r| r.clock).collect();
        clocks.sort();
        clocks.dedup();
        clocks
    }

    /// The registers clocked by `ck` ([`Reg::reset`]): those without a
    /// reset, then per reset input those with one and their reset values.
    pub(crate) fn clocked(&self, ck: usize) -> Clocked<'_> {
        let regs: Vec<&Reg> = self.regs.iter().filter(|r| r.clock == ck).collect();
        let plain = regs.iter().copied().filter(|r| r.reset.is_none()).collect();
        let mut rsts: Vec<usize> = regs.iter().filter_map(|r| r.reset.map(|x| x.0)).collect();
        rsts.sort();
        rsts.dedup();
        let reset = rsts
            .into_iter()
            .map(|rst| {
                let of = regs
                    .iter()
                    .filter_map(|r| r.reset.filter(|x| x.0 == rst).map(|x| (*r, x.1)))
                    .collect();
                (rst, of)
            })
            .collect();
        Clocked { plain, reset }
    }
}

/// The registers of one clock, as the printers write its clocked block.
pub(crate) struct Clocked<'a> {
    /// Loaded with `d` on every edge.
    pub(crate) plain: Vec<&'a Reg>,
    /// Per reset input: its registers with their reset values.
    pub(crate) reset: Vec<(usize, Vec<(&'a Reg, u128)>)>,
}

/// The operands of the `op` chain `e` (`(a op b) op c` → a, b, c).
pub(crate) fn chain<'a>(e: &'a TEx, op: BinOp, out: &mut Vec<&'a TEx>) {
    match &e.ex {
        Ex::Bin(o, a, b) if *o == op => {
            chain(a, op, out);
            chain(b, op, out);
        }
        _ => out.push(e),
    }
}

pub(crate) fn mask(w: usize) -> u128 {
    if w >= 128 {
        u128::MAX
    } else {
        (1u128 << w) - 1
    }
}

// ───────────────────────────── usage analysis ─────────────────────────────

/// Which symbols / bits the body reads and which it writes.
#[derive(Debug, Default)]
pub(crate) struct Usage {
    /// Symbols written by the body.
    pub(crate) written: BTreeSet<usize>,
    /// Per symbol, read bit mask (bit i set = bit i read).
    pub(crate) read: BTreeMap<usize, u128>,
}

impl Usage {
    /// Analyse a module body.
    pub(crate) fn of(m: &Module) -> Usage {
        let mut u = Usage::default();
        for s in &m.body {
            u.stmt(m, s);
        }
        u
    }
    fn stmt(&mut self, m: &Module, s: &Stmt) {
        match s {
            Stmt::Assign(t, e) => {
                self.written.insert(*t);
                self.ex(m, e);
            }
            Stmt::If(c, a, b) => {
                self.ex(m, c);
                a.iter().chain(b.iter()).for_each(|s| self.stmt(m, s));
            }
            Stmt::Case(c, arms) => {
                self.ex(m, c);
                for (_, b) in arms {
                    b.iter().for_each(|s| self.stmt(m, s));
                }
            }
            Stmt::Comment(_) => {}
        }
    }
    fn ex(&mut self, m: &Module, e: &TEx) {
        match &e.ex {
            Ex::Sig(s) => *self.read.entry(*s).or_default() |= mask(m.syms[*s].ty.width),
            Ex::Select(s, lo) => *self.read.entry(*s).or_default() |= mask(e.ty.width) << lo,
            Ex::Lit(_) => {}
            Ex::Bin(_, a, b) | Ex::Cmp(_, a, b) | Ex::Shift(_, a, b) => {
                self.ex(m, a);
                self.ex(m, b);
            }
            Ex::Not(a)
            | Ex::Neg(a)
            | Ex::Reduce(_, a)
            | Ex::Resize(a)
            | Ex::Reinterpret(a)
            | Ex::ShiftConst(_, a, _) => self.ex(m, a),
            Ex::Mux(c, a, b) => {
                self.ex(m, c);
                self.ex(m, a);
                self.ex(m, b);
            }
        }
    }
    /// Is `s` read anywhere in the body?
    pub(crate) fn is_read(&self, s: usize) -> bool {
        self.read.get(&s).copied().unwrap_or(0) != 0
    }
}
