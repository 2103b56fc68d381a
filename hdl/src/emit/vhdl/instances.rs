//! VHDL instances: component declarations of black-box primitives and the
//! instantiations with their generic and port maps.

use std::collections::BTreeMap;

use super::{dir, ptype, P};
use crate::emit::ir::Param;
use crate::emit::verilog::bin;

/// A parameter value in VHDL syntax.
fn param(v: &Param) -> String {
    match v {
        Param::Bits(1, x) => format!("'{}'", x & 1),
        Param::Bits(w, x) => format!("\"{}\"", bin(*w, *x)),
        Param::Int(i) => i.to_string(),
        Param::Real(r) => r.clone(),
        Param::Str(t) => format!("\"{t}\""),
    }
}

/// The VHDL type of a generic holding `v`.
fn param_type(v: &Param) -> String {
    match v {
        Param::Bits(w, _) => ptype(*w),
        Param::Int(_) => "integer".into(),
        Param::Real(_) => "real".into(),
        Param::Str(_) => "string".into(),
    }
}

impl P<'_> {
    /// Component declarations of the black-box primitives instantiated in
    /// the module (one per primitive, generics typed from the first
    /// instance). Every instance of a primitive must declare the same
    /// ports: one component serves them all.
    pub(super) fn components(&mut self) {
        let m = self.m;
        let mut done = BTreeMap::new();
        for inst in &m.instances {
            let Some(ports) = &inst.black_box else {
                continue;
            };
            if let Some(first) = done.get(&inst.module) {
                assert_eq!(
                    first, ports,
                    "{}: black box {} declared with other ports than its first instance",
                    inst.label, inst.module
                );
                continue;
            }
            done.insert(inst.module.clone(), ports.clone());
            self.line(
                1,
                "-- Vendor primitive (black box: the vendor library provides it)",
            );
            self.line(1, &format!("component {} is", inst.module));
            if !inst.params.is_empty() {
                self.line(2, "generic (");
                for (i, (name, v)) in inst.params.iter().enumerate() {
                    let semi = if i + 1 < inst.params.len() { ";" } else { "" };
                    self.line(3, &format!("{name} : {}{semi}", param_type(v)));
                }
                self.line(2, ");");
            }
            self.line(2, "port (");
            for (i, bp) in ports.iter().enumerate() {
                let semi = if i + 1 < ports.len() { ";" } else { "" };
                self.line(
                    3,
                    &format!("{} : {} {}{semi}", bp.name, dir(&bp.dir), ptype(bp.width)),
                );
            }
            self.line(2, ");");
            self.line(1, "end component;");
        }
    }

    /// Every instance: a black box through its component, a generated
    /// module as `entity work.<module>`.
    pub(super) fn instances(&mut self) {
        let m = self.m;
        for inst in &m.instances {
            if inst.black_box.is_some() {
                self.line(1, &format!("{} : {}", inst.label, inst.module));
            } else {
                self.line(1, &format!("{} : entity work.{}", inst.label, inst.module));
            }
            if !inst.params.is_empty() {
                self.line(2, "generic map (");
                for (i, (name, v)) in inst.params.iter().enumerate() {
                    let comma = if i + 1 < inst.params.len() { "," } else { "" };
                    self.line(3, &format!("{name} => {}{comma}", param(v)));
                }
                self.line(2, ")");
            }
            self.line(2, "port map (");
            for (i, c) in inst.conns.iter().enumerate() {
                let comma = if i + 1 < inst.conns.len() { "," } else { "" };
                let sig = match c.bit {
                    Some(b) if m.syms[c.sym].ty.width > 1 => format!("{}({b})", m.syms[c.sym].name),
                    _ => m.syms[c.sym].name.clone(),
                };
                self.line(3, &format!("{} => {sig}{comma}", c.port));
            }
            self.line(2, ");");
            self.out.push('\n');
        }
    }
}
