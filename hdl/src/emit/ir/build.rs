//! Building: one collected scope (children first) → one typed [`Module`].
//! Ports, constants and locals become symbols; `DFF` children become
//! inlined registers, other children instances; the body is lowered; clocks
//! are resolved; symbols read after being written get VHDL variables; an
//! identical module already built is shared instead of added.

use std::collections::BTreeMap;

use rust_hdl::core::ast::{Verilog, VerilogBlock};
use rust_hdl::core::atom::AtomKind;

use super::collect::{RawAtom, RawScope};
use super::lower::Lower;
use super::{parse_vlit, Conn, Instance, Module, Reg, Stmt, Sym, SymKind, TEx, Ty, Usage};
use crate::emit::names::Namer;
use crate::emit::EmitError;

/// The modules of one emitted hierarchy.
pub(crate) struct Design {
    /// Modules in compile order (leaves first, top last).
    pub(crate) modules: Vec<Module>,
    /// Module (without its path) rendered as text → its name, for sharing.
    keys: BTreeMap<String, String>,
    /// Module names.
    namer: Namer,
}

/// Builds the modules of the hierarchy under `root`, its top named
/// `top_name`.
pub(crate) fn build_design(root: &RawScope, top_name: &str) -> Result<Design, EmitError> {
    let mut d = Design {
        modules: vec![],
        keys: BTreeMap::new(),
        namer: Namer::new(),
    };
    if is_dff(root) {
        return Err(EmitError::Unsupported {
            block: top_name.to_string(),
            what: "the top block is a bare DFF".into(),
        });
    }
    build_module(&mut d, root, top_name, top_name)?;
    Ok(d)
}

/// Is the DFF field `name` a synchroniser stage? The naming rule: `sync`
/// followed by one or more digits (`sync1`, `sync2`, …; not `sync`, the
/// DAC's frame strobe).
fn is_sync_field(name: &str) -> bool {
    name.strip_prefix("sync")
        .is_some_and(|k| !k.is_empty() && k.chars().all(|c| c.is_ascii_digit()))
}

fn is_dff(s: &RawScope) -> bool {
    if let Verilog::Custom(code) = &s.code {
        let names: Vec<_> = s.atoms.iter().map(|a| a.name.as_str()).collect();
        s.children.is_empty()
            && names == ["d", "q", "clock"]
            && code.contains("always @(posedge clock)")
            && code.contains("q <= d;")
    } else {
        false
    }
}

fn dff_init(s: &RawScope) -> u128 {
    // DFF's custom text is "initial begin\n   q = <literal>;\nend ..."
    if let Verilog::Custom(code) = &s.code {
        if let Some(pos) = code.find("q = ") {
            let rest = &code[pos + 4..];
            if let Some(end) = rest.find(';') {
                if let Some((_, v)) = parse_vlit(rest[..end].trim()) {
                    return v;
                }
            }
        }
    }
    0
}

fn unsup(path: &str, what: String) -> EmitError {
    EmitError::Unsupported {
        block: path.to_string(),
        what,
    }
}

/// The block's `#[hdl_gen]` update (empty for a leaf without one), or why
/// its code cannot be emitted.
fn scope_code(scope: &RawScope, path: &str) -> Result<VerilogBlock, EmitError> {
    match &scope.code {
        Verilog::Combinatorial(b) => Ok(b.clone()),
        Verilog::Empty if scope.children.is_empty() => Ok(vec![]),
        Verilog::Empty => Err(unsup(
            path,
            "a composite block without #[hdl_gen] update".into(),
        )),
        Verilog::Custom(_) => Err(unsup(
            path,
            "custom Verilog (Verilog::Custom) other than rust-hdl's DFF".into(),
        )),
        Verilog::Blackbox(b) => Err(unsup(path, format!("black box `{}`", b.name))),
        Verilog::Wrapper(_) => Err(unsup(path, "wrapped Verilog (Verilog::Wrapper)".into())),
    }
}

fn check_width(a: &RawAtom, path: &str) -> Result<(), EmitError> {
    if a.width == 0 || a.width > 128 {
        Err(unsup(
            path,
            format!(
                "signal `{}` has width {} (supported 1..=128)",
                a.name, a.width
            ),
        ))
    } else {
        Ok(())
    }
}

/// The symbols of a module under construction.
struct Table<'p> {
    /// rust-hdl path of the block (for errors).
    path: &'p str,
    syms: Vec<Sym>,
    /// rust-hdl name → symbol.
    by_rust: BTreeMap<String, usize>,
    /// Enum label (`Type$Variant`) → (value, width).
    enums: BTreeMap<String, (u128, usize)>,
    /// Names of the module's symbols and labels.
    namer: Namer,
}

/// An inlined register before its clock is resolved.
struct RawReg {
    field: String,
    d: usize,
    q: usize,
    clock_stub: usize,
}

/// A sub-block instance before its clock is resolved: label, module and
/// (child port, parent symbol) connections.
struct RawInst {
    label: String,
    module: String,
    conns: Vec<(String, usize)>,
}

impl<'p> Table<'p> {
    fn new(path: &'p str) -> Self {
        Table {
            path,
            syms: vec![],
            by_rust: BTreeMap::new(),
            enums: BTreeMap::new(),
            namer: Namer::new(),
        }
    }

    /// Records the labels of `a` if it is of an enum type.
    fn add_enum(&mut self, a: &RawAtom) {
        if let Some(labels) = &a.enum_labels {
            for (i, l) in labels.iter().enumerate() {
                self.enums
                    .insert(l.replace("::", "$"), (i as u128, a.width));
            }
        }
    }

    /// Adds a symbol of `a`'s type (a clock stub gets no name).
    fn push(&mut self, rust: String, a: &RawAtom, kind: SymKind) -> usize {
        let name = if kind == SymKind::ClockStub {
            String::new()
        } else {
            self.namer.claim(&rust)
        };
        self.by_rust.insert(rust.clone(), self.syms.len());
        self.syms.push(Sym {
            name,
            rust,
            ty: Ty {
                width: a.width,
                signed: a.signed,
            },
            kind,
            is_clock: a.is_clock,
            var: None,
            doc: None,
        });
        self.syms.len() - 1
    }

    /// The block's own atoms: ports first (their names are the contract),
    /// then constants, then locals.
    fn declare_atoms(&mut self, scope: &RawScope) -> Result<(), EmitError> {
        for pass in 0..3 {
            for a in &scope.atoms {
                let Some(kind) = self.atom_kind(pass, a)? else {
                    continue;
                };
                check_width(a, self.path)?;
                self.add_enum(a);
                self.push(a.name.clone(), a, kind);
            }
        }
        Ok(())
    }

    /// The symbol kind of `a` if it is declared in `pass` (0 ports,
    /// 1 constants, 2 locals).
    fn atom_kind(&self, pass: usize, a: &RawAtom) -> Result<Option<SymKind>, EmitError> {
        Ok(Some(match (pass, a.kind) {
            (0, AtomKind::InputParameter) => SymKind::In,
            (0, AtomKind::OutputParameter) => SymKind::Out,
            (0, AtomKind::InOutParameter) | (0, AtomKind::OutputPassthrough) => {
                return Err(unsup(
                    self.path,
                    format!("port `{}`: inout ports are not supported", a.name),
                ))
            }
            (1, AtomKind::Constant) => {
                let v = parse_vlit(&a.value).ok_or_else(|| {
                    unsup(
                        self.path,
                        format!("constant `{}` value `{}`", a.name, a.value),
                    )
                })?;
                SymKind::Const(v.1)
            }
            (2, AtomKind::LocalSignal) => SymKind::Local,
            _ => return Ok(None),
        }))
    }

    /// A `DFF` child as `<field>$d`, `<field>$q` and its clock stub.
    fn inline_register(&mut self, c: &RawScope) -> Result<RawReg, EmitError> {
        let da = &c.atoms[0];
        check_width(da, self.path)?;
        let d = self.push(format!("{}$d", c.name), da, SymKind::RegD);
        let q = self.push(
            format!("{}$q", c.name),
            &c.atoms[1],
            SymKind::RegQ(dff_init(c)),
        );
        let clock_stub = self.push(format!("{}$clock", c.name), &c.atoms[2], SymKind::ClockStub);
        Ok(RawReg {
            field: c.name.clone(),
            d,
            q,
            clock_stub,
        })
    }

    /// The child block `c`, built as its own module (named `<hint>_<field>`
    /// unless shared), instantiated as `u_<field>` with one symbol per port.
    fn instantiate(
        &mut self,
        d: &mut Design,
        c: &RawScope,
        hint: &str,
    ) -> Result<RawInst, EmitError> {
        let child_hint = format!("{hint}_{}", c.name);
        let child_path = format!("{}.{}", self.path, c.name);
        let module = build_module(d, c, &child_hint, &child_path)?;
        let label = self.namer.claim(&format!("u_{}", c.name));
        let child = d.modules.iter().find(|m| m.name == module);
        let mut conns = vec![];
        for a in &c.atoms {
            let kind = match a.kind {
                AtomKind::InputParameter if a.is_clock => SymKind::ClockStub,
                AtomKind::InputParameter => SymKind::StubIn,
                AtomKind::OutputParameter => SymKind::StubOut,
                _ => continue,
            };
            check_width(a, self.path)?;
            let s = self.push(format!("{}${}", c.name, a.name), a, kind);
            let child_port = child
                .and_then(|m| {
                    m.ports()
                        .find(|&p| m.syms[p].rust == a.name)
                        .map(|p| m.syms[p].name.clone())
                })
                .unwrap_or_else(|| a.name.clone());
            conns.push((child_port, s));
        }
        Ok(RawInst {
            label,
            module,
            conns,
        })
    }
}

/// The lowered body, the temporaries and clock stub → clock input.
struct Lowered {
    body: Vec<Stmt>,
    temps: Vec<usize>,
    clock_src: BTreeMap<usize, usize>,
}

/// Lowers `code`; the temporaries are reset at the top of the body so no
/// path leaves them "held" (no latch).
fn lower_body(t: &mut Table<'_>, code: &VerilogBlock) -> Result<Lowered, EmitError> {
    let mut lw = Lower {
        path: t.path,
        syms: &mut t.syms,
        by_rust: &t.by_rust,
        enums: &t.enums,
        namer: &mut t.namer,
        pending: vec![],
        temps: vec![],
        loops: vec![],
        clock_src: BTreeMap::new(),
    };
    let mut body = lw.block(code, true)?;
    let temps = std::mem::take(&mut lw.temps);
    let clock_src = std::mem::take(&mut lw.clock_src);
    let mut pre: Vec<Stmt> = temps
        .iter()
        .map(|&s| Stmt::Assign(s, TEx::lit(0, t.syms[s].ty)))
        .collect();
    pre.append(&mut body);
    Ok(Lowered {
        body: pre,
        temps,
        clock_src,
    })
}

/// Resolves clock stubs to the clock inputs the body assigns them from.
struct Clocks<'a> {
    path: &'a str,
    syms: &'a [Sym],
    src: &'a BTreeMap<usize, usize>,
}

impl Clocks<'_> {
    fn of(&self, stub: usize, what: &str) -> Result<usize, EmitError> {
        self.src.get(&stub).copied().ok_or_else(|| {
            unsup(
                self.path,
                format!(
                    "{what} `{}` has no clock: expected an unconditional `{}.next = <clock input>.val()` (dff_setup!)",
                    self.syms[stub].rust.trim_end_matches("$clock"),
                    self.syms[stub].rust.replace('$', ".")
                ),
            )
        })
    }

    fn regs(&self, raw: &[RawReg]) -> Result<Vec<Reg>, EmitError> {
        raw.iter()
            .map(|r| {
                Ok(Reg {
                    d: r.d,
                    q: r.q,
                    clock: self.of(r.clock_stub, "register")?,
                    sync: is_sync_field(&r.field),
                    reset: None,
                })
            })
            .collect()
    }

    fn instances(&self, raw: Vec<RawInst>) -> Result<Vec<Instance>, EmitError> {
        raw.into_iter()
            .map(|i| {
                let conns = i
                    .conns
                    .iter()
                    .map(|(p, s)| {
                        let s = if self.syms[*s].kind == SymKind::ClockStub {
                            self.of(*s, "sub-block clock")?
                        } else {
                            *s
                        };
                        Ok(Conn::whole(p, s))
                    })
                    .collect::<Result<_, EmitError>>()?;
                Ok(Instance {
                    label: i.label,
                    module: i.module,
                    conns,
                    params: vec![],
                    black_box: None,
                })
            })
            .collect()
    }
}

fn build_module(
    d: &mut Design,
    scope: &RawScope,
    hint: &str,
    path: &str,
) -> Result<String, EmitError> {
    let code = scope_code(scope, path)?;
    let mut t = Table::new(path);
    t.declare_atoms(scope)?;
    // Children: registers inlined, other blocks instantiated.
    let mut regs = vec![];
    let mut insts = vec![];
    for c in &scope.children {
        for a in &c.atoms {
            t.add_enum(a);
        }
        if is_dff(c) {
            regs.push(t.inline_register(c)?);
        } else {
            insts.push(t.instantiate(d, c, hint)?);
        }
    }
    let low = lower_body(&mut t, &code)?;
    let clocks = Clocks {
        path,
        syms: &t.syms,
        src: &low.clock_src,
    };
    let regs = clocks.regs(&regs)?;
    let instances = clocks.instances(insts)?;
    let Table {
        syms, mut namer, ..
    } = t;
    let mut m = Module {
        name: String::new(),
        path: path.to_string(),
        also: vec![],
        syms,
        regs,
        instances,
        temps: low.temps,
        body: low.body,
    };
    add_vhdl_vars(&mut m, &mut namer);
    Ok(share_or_add(d, m, hint))
}

/// VHDL process variables for the symbols the body reads after writing.
/// A local lives only in the body: in VHDL it is just a variable of the
/// same name. Anything also seen outside (ports, register inputs, sub-block
/// inputs) keeps its signal plus a `<name>_v` variable.
fn add_vhdl_vars(m: &mut Module, namer: &mut Namer) {
    let usage = Usage::of(m);
    for i in 0..m.syms.len() {
        if m.syms[i].kind == SymKind::Temp || !usage.written.contains(&i) || !usage.is_read(i) {
            continue;
        }
        m.syms[i].var = Some(if m.syms[i].kind == SymKind::Local {
            m.syms[i].name.clone()
        } else {
            namer.claim(&format!("{}_v", m.syms[i].name))
        });
    }
}

/// The name of the module identical to `m` (its path aside) if one was
/// built already (`m`'s path is then recorded as a further instance of
/// it), else the name under which `m` is added.
fn share_or_add(d: &mut Design, mut m: Module, hint: &str) -> String {
    let mut keyed = m.clone();
    keyed.path.clear();
    let key = format!("{keyed:?}");
    if let Some(name) = d.keys.get(&key) {
        let name = name.clone();
        if let Some(first) = d.modules.iter_mut().find(|x| x.name == name) {
            first.also.push(m.path);
        }
        return name;
    }
    let name = d.namer.claim(hint);
    m.name = name.clone();
    d.keys.insert(key, name.clone());
    d.modules.push(m);
    name
}
