//! The combinational body as one function per driven signal, each feeding
//! one continuous assignment (see the parent module's documentation).

use std::collections::BTreeSet;

use super::{range, P};
use crate::emit::ir::{Module, SymKind, Usage};
use crate::emit::slice::{slice, Slices};

/// The first prefix `<base>_`, `<base>2_`, `<base>3_`, … that no symbol of
/// `m` starts with (case-insensitively), so the names made with it hide and
/// clash with nothing.
fn free_prefix(m: &Module, base: &str) -> String {
    (1..)
        .map(|k| {
            if k == 1 {
                format!("{base}_")
            } else {
                format!("{base}{k}_")
            }
        })
        .find(|p| {
            !m.syms
                .iter()
                .any(|s| s.name.to_ascii_lowercase().starts_with(p.as_str()))
        })
        .expect("some prefix is free")
}

/// Is `s` a local or a temporary (it exists only inside the functions)?
fn is_inner(m: &Module, s: usize) -> bool {
    matches!(m.syms[s].kind, SymKind::Local | SymKind::Temp)
}

/// Does the body drive any signal seen outside it?
pub(super) fn drives_any(m: &Module, usage: &Usage) -> bool {
    usage.written.iter().any(|&s| !is_inner(m, s))
}

/// The function of one driven signal: the symbols it keeps (its slice
/// writes them), its inputs and its variables.
struct Function {
    keep: BTreeSet<usize>,
    /// Module-level values the slice reads (ports, register outputs,
    /// sub-block outputs); constants are the module's localparams.
    args: Vec<usize>,
    /// Function-local variables: what the slice writes, plus locals it
    /// reads without writing.
    vars: Vec<usize>,
}

impl Function {
    fn of(m: &Module, slices: &Slices, t: usize) -> Function {
        let keep = slices.keep(t);
        let read = slices.read_by(&keep);
        let args = read
            .iter()
            .copied()
            .filter(|s| {
                !keep.contains(s)
                    && !is_inner(m, *s)
                    && !matches!(m.syms[*s].kind, SymKind::Const(_))
            })
            .collect();
        let vars = keep
            .iter()
            .copied()
            .chain(
                read.iter()
                    .copied()
                    .filter(|&s| !keep.contains(&s) && is_inner(m, s)),
            )
            .collect();
        Function { keep, args, vars }
    }
}

/// Prints the functions and continuous assignments of every driven signal.
pub(super) fn logic_functions(p: &mut P<'_>, usage: &Usage) {
    let m = p.m;
    let slices = Slices::of(m);
    let vp = free_prefix(m, "v");
    let fp = free_prefix(m, "fn");
    p.out.push('\n');
    p.line(
        1,
        "// Combinational logic (the rust-hdl update function), one function per",
    );
    p.line(
        1,
        "// driven signal holding the statements it depends on, each feeding a",
    );
    p.line(
        1,
        "// continuous assignment: evaluated at time 0 by every simulator, so every",
    );
    p.line(1, "// output is defined before the first clock edge.");
    for &t in usage.written.iter().filter(|&&s| !is_inner(m, s)) {
        let f = Function::of(m, &slices, t);
        function(p, t, &f, &vp, &fp);
    }
}

/// Prints `fn_<t>` (names prefixed `fp`, its variables `vp`) and the
/// continuous assignment of `t`.
fn function(p: &mut P<'_>, t: usize, f: &Function, vp: &str, fp: &str) {
    let m = p.m;
    let fdecl = |kw: &str, s: usize| {
        let sym = &m.syms[s];
        let sg = if sym.ty.signed { "signed " } else { "" };
        format!("{kw} {sg}{}{vp}{};", range(sym.ty.width), sym.name)
    };
    let tname = &m.syms[t].name;
    p.out.push('\n');
    p.line(1, "/* verilator lint_off UNUSED */");
    p.line(
        1,
        &format!("function {}{fp}{tname};", range(m.syms[t].ty.width)),
    );
    if f.args.is_empty() {
        p.line(2, "input jc_none;");
    }
    for &s in &f.args {
        p.line(2, &fdecl("input", s));
    }
    for &s in &f.vars {
        p.line(2, &fdecl("reg", s));
    }
    p.line(1, "begin");
    p.prefix = vp.to_string();
    p.stmts(2, &slice(&m.body, &f.keep));
    p.line(2, &format!("{fp}{tname} = {vp}{tname};"));
    p.prefix.clear();
    p.line(1, "end");
    p.line(1, "endfunction");
    p.line(1, "/* verilator lint_on UNUSED */");
    let call: Vec<&str> = if f.args.is_empty() {
        vec!["1'b0"]
    } else {
        f.args.iter().map(|&s| m.syms[s].name.as_str()).collect()
    };
    p.line(
        1,
        &format!("assign {tname} = {fp}{tname}({});", call.join(", ")),
    );
}
