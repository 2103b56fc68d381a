//! Collection: rust-hdl's Probe walk of a block hierarchy, recorded as a
//! tree of [`RawScope`]s (one per block instance, its atoms and its code).

use rust_hdl::core::ast::Verilog;
use rust_hdl::core::atom::{Atom, AtomKind};
use rust_hdl::core::block::Block;
use rust_hdl::core::probe::Probe;
use rust_hdl::core::type_descriptor::TypeKind;

/// One atom (signal or constant) as the Probe reports it.
#[derive(Debug, Clone)]
pub(crate) struct RawAtom {
    pub(super) name: String,
    pub(super) kind: AtomKind,
    pub(super) width: usize,
    pub(super) signed: bool,
    pub(super) is_clock: bool,
    pub(super) enum_labels: Option<Vec<String>>,
    pub(super) value: String,
}

/// One rust-hdl block instance as the Probe reports it.
#[derive(Debug, Clone)]
pub(crate) struct RawScope {
    pub(super) name: String,
    pub(super) code: Verilog,
    pub(super) atoms: Vec<RawAtom>,
    pub(super) children: Vec<RawScope>,
}

#[derive(Default)]
struct Collector {
    stack: Vec<RawScope>,
    ns: Vec<String>,
    root: Option<RawScope>,
}

impl Probe for Collector {
    fn visit_start_scope(&mut self, name: &str, node: &dyn Block) {
        self.stack.push(RawScope {
            name: name.to_string(),
            code: node.hdl(),
            atoms: vec![],
            children: vec![],
        });
    }
    fn visit_start_namespace(&mut self, name: &str, _node: &dyn Block) {
        self.ns.push(name.to_string());
    }
    fn visit_atom(&mut self, name: &str, signal: &dyn Atom) {
        let desc = signal.descriptor();
        let mut full = self.ns.join("$");
        if !full.is_empty() {
            full.push('$');
        }
        full.push_str(name);
        let atom = RawAtom {
            name: full,
            kind: signal.kind(),
            width: signal.bits(),
            signed: matches!(desc.kind, TypeKind::Signed(_)),
            is_clock: desc.name == "clock",
            enum_labels: match &desc.kind {
                TypeKind::Enum(v) => Some(v.clone()),
                _ => None,
            },
            value: signal.verilog().to_string(),
        };
        if let Some(top) = self.stack.last_mut() {
            top.atoms.push(atom);
        }
    }
    fn visit_end_namespace(&mut self, _name: &str, _node: &dyn Block) {
        self.ns.pop();
    }
    fn visit_end_scope(&mut self, _name: &str, _node: &dyn Block) {
        if let Some(s) = self.stack.pop() {
            match self.stack.last_mut() {
                Some(parent) => parent.children.push(s),
                None => self.root = Some(s),
            }
        }
    }
}

/// The scope tree of `top`, instantiated as `name` (`None` if the block
/// reported no scope).
pub(crate) fn collect<B: Block>(top: &B, name: &str) -> Option<RawScope> {
    let mut c = Collector::default();
    top.accept(name, &mut c);
    c.root
}
