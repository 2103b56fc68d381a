//! Identifier legalisation shared by the Verilog and VHDL backends.
//!
//! One name is chosen per object and printed identically in both languages.
//!
//! ```text
//!   rust-hdl name      sanitise              keyword?          unique (case-insensitive)
//!   "encoder$pos"  ->  "encoder_pos"   ->    (no)        ->    "encoder_pos"
//!   "signal"       ->  "signal"        ->    "signal_k"  ->    "signal_k"
//!   "Count" after "count"                                ->    "Count_2"
//! ```
//!
//! Rules, applied in this order:
//! 1. `$`, `.`, `:`, `[`, `]` and every other character outside `[A-Za-z0-9_]`
//!    become `_`; runs of `_` collapse to one; leading and trailing `_` are
//!    removed (VHDL forbids them); an empty result becomes `sig`; a leading
//!    digit gets the prefix `n_`.
//! 2. A reserved word of Verilog-2005, SystemVerilog (Verilator parses `.v`
//!    files as SystemVerilog), VHDL-2008, or a name the backends use
//!    themselves (`ieee`, `numeric_std`, `resize`, `jcservo_pkg`, …), compared
//!    case-insensitively, gets the suffix `_k`.
//! 3. Within one scope (a module, or the set of module names) a name already
//!    taken, compared case-insensitively (VHDL is case-insensitive), gets the
//!    suffix `_2`, `_3`, … (the first free one).
//!
//! Claims are made in a fixed order (ports first, so the contract's port names
//! survive unchanged), which makes the result deterministic.

use std::collections::BTreeSet;

/// Reserved words of Verilog-2005, SystemVerilog-2017 and VHDL-2008 plus the
/// identifiers the backends and the support package use.
const RESERVED: &[&str] = &[
    // Verilog-2005
    "always",
    "and",
    "assign",
    "automatic",
    "begin",
    "buf",
    "bufif0",
    "bufif1",
    "case",
    "casex",
    "casez",
    "cell",
    "cmos",
    "config",
    "deassign",
    "default",
    "defparam",
    "design",
    "disable",
    "edge",
    "else",
    "end",
    "endcase",
    "endconfig",
    "endfunction",
    "endgenerate",
    "endmodule",
    "endprimitive",
    "endspecify",
    "endtable",
    "endtask",
    "event",
    "for",
    "force",
    "forever",
    "fork",
    "function",
    "generate",
    "genvar",
    "highz0",
    "highz1",
    "if",
    "ifnone",
    "incdir",
    "include",
    "initial",
    "inout",
    "input",
    "instance",
    "integer",
    "join",
    "large",
    "liblist",
    "library",
    "localparam",
    "macromodule",
    "medium",
    "module",
    "nand",
    "negedge",
    "nmos",
    "nor",
    "noshowcancelled",
    "not",
    "notif0",
    "notif1",
    "or",
    "output",
    "parameter",
    "pmos",
    "posedge",
    "primitive",
    "pull0",
    "pull1",
    "pulldown",
    "pullup",
    "pulsestyle_onevent",
    "pulsestyle_ondetect",
    "rcmos",
    "real",
    "realtime",
    "reg",
    "release",
    "repeat",
    "rnmos",
    "rpmos",
    "rtran",
    "rtranif0",
    "rtranif1",
    "scalared",
    "showcancelled",
    "signed",
    "small",
    "specify",
    "specparam",
    "strong0",
    "strong1",
    "supply0",
    "supply1",
    "table",
    "task",
    "time",
    "tran",
    "tranif0",
    "tranif1",
    "tri",
    "tri0",
    "tri1",
    "triand",
    "trior",
    "trireg",
    "unsigned",
    "use",
    "uwire",
    "vectored",
    "wait",
    "wand",
    "weak0",
    "weak1",
    "while",
    "wire",
    "wor",
    "xnor",
    "xor",
    // SystemVerilog additions
    "accept_on",
    "alias",
    "always_comb",
    "always_ff",
    "always_latch",
    "assert",
    "assume",
    "before",
    "bind",
    "bins",
    "binsof",
    "bit",
    "break",
    "byte",
    "chandle",
    "checker",
    "class",
    "clocking",
    "const",
    "constraint",
    "context",
    "continue",
    "cover",
    "covergroup",
    "coverpoint",
    "cross",
    "dist",
    "do",
    "endchecker",
    "endclass",
    "endclocking",
    "endgroup",
    "endinterface",
    "endpackage",
    "endprogram",
    "endproperty",
    "endsequence",
    "enum",
    "eventually",
    "expect",
    "export",
    "extends",
    "extern",
    "final",
    "first_match",
    "foreach",
    "forkjoin",
    "global",
    "iff",
    "ignore_bins",
    "illegal_bins",
    "implements",
    "implies",
    "import",
    "inside",
    "int",
    "interconnect",
    "interface",
    "intersect",
    "join_any",
    "join_none",
    "let",
    "local",
    "logic",
    "longint",
    "matches",
    "modport",
    "nettype",
    "new",
    "nexttime",
    "null",
    "package",
    "packed",
    "priority",
    "program",
    "property",
    "protected",
    "pure",
    "rand",
    "randc",
    "randcase",
    "randsequence",
    "ref",
    "reject_on",
    "restrict",
    "return",
    "s_always",
    "s_eventually",
    "s_nexttime",
    "s_until",
    "s_until_with",
    "sequence",
    "shortint",
    "shortreal",
    "soft",
    "solve",
    "static",
    "string",
    "strong",
    "struct",
    "super",
    "sync_accept_on",
    "sync_reject_on",
    "tagged",
    "this",
    "throughout",
    "timeprecision",
    "timeunit",
    "type",
    "typedef",
    "union",
    "unique",
    "unique0",
    "until",
    "until_with",
    "untyped",
    "var",
    "virtual",
    "void",
    "wait_order",
    "weak",
    "wildcard",
    "with",
    "within",
    // VHDL-2008
    "abs",
    "access",
    "after",
    "all",
    "architecture",
    "array",
    "attribute",
    "block",
    "body",
    "buffer",
    "bus",
    "component",
    "configuration",
    "constant",
    "downto",
    "elsif",
    "entity",
    "exit",
    "file",
    "fairness",
    "generic",
    "group",
    "guarded",
    "in",
    "is",
    "label",
    "linkage",
    "literal",
    "loop",
    "map",
    "mod",
    "next",
    "of",
    "on",
    "open",
    "others",
    "out",
    "port",
    "postponed",
    "procedure",
    "process",
    "impure",
    "inertial",
    "range",
    "record",
    "register",
    "reject",
    "rem",
    "report",
    "rol",
    "ror",
    "select",
    "severity",
    "shared",
    "signal",
    "sla",
    "sll",
    "sra",
    "srl",
    "subtype",
    "then",
    "to",
    "transport",
    "units",
    "variable",
    "vmode",
    "vprop",
    "vunit",
    "when",
    // names used by the backends / support package
    "ieee",
    "std",
    "work",
    "std_logic_1164",
    "numeric_std",
    "std_logic",
    "std_ulogic",
    "std_logic_vector",
    "std_ulogic_vector",
    "boolean",
    "natural",
    "positive",
    "character",
    "resize",
    "to_unsigned",
    "to_signed",
    "to_integer",
    "shift_left",
    "shift_right",
    "rising_edge",
    "falling_edge",
    "jcservo_pkg",
    "jc_u1",
    "jc_sl",
    "jc_b2u",
    "jc_sel",
    "jc_shl",
    "jc_shr",
    "jc_and_r",
    "jc_or_r",
    "jc_xor_r",
    "rtl",
    "jc_comb",
    "jc_logic",
    "jc_regs",
    "jc_unused",
    "true",
    "false",
    "tb",
    "dut",
    "tb_mem",
    "tb_i",
    "tb_f",
    "tb_l",
    "tb_v",
    "tb_c",
];

/// Is `name` (any case) reserved in Verilog, SystemVerilog, VHDL or by the
/// backends?
pub fn is_reserved(name: &str) -> bool {
    let l = name.to_ascii_lowercase();
    RESERVED.contains(&l.as_str())
}

/// Rule 1 and 2: a legal identifier for both languages (not yet unique).
pub fn legalise(raw: &str) -> String {
    let mut out = String::with_capacity(raw.len());
    for c in raw.chars() {
        let c = if c.is_ascii_alphanumeric() { c } else { '_' };
        if c == '_' && (out.is_empty() || out.ends_with('_')) {
            continue;
        }
        out.push(c);
    }
    while out.ends_with('_') {
        out.pop();
    }
    if out.is_empty() {
        out.push_str("sig");
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "n_");
    }
    if is_reserved(&out) {
        out.push_str("_k");
    }
    out
}

/// A scope of identifiers, unique case-insensitively.
#[derive(Debug, Default, Clone)]
pub struct Namer {
    taken: BTreeSet<String>,
}

impl Namer {
    /// An empty scope.
    pub fn new() -> Self {
        Self::default()
    }

    /// Claims a legal, unique name as close to `raw` as the rules allow.
    pub fn claim(&mut self, raw: &str) -> String {
        let base = legalise(raw);
        let mut cand = base.clone();
        let mut n = 2;
        while self.taken.contains(&cand.to_ascii_lowercase()) {
            cand = format!("{base}_{n}");
            n += 1;
        }
        self.taken.insert(cand.to_ascii_lowercase());
        cand
    }

    /// Is `name` (any case) already claimed?
    pub fn is_taken(&self, name: &str) -> bool {
        self.taken.contains(&name.to_ascii_lowercase())
    }
}
