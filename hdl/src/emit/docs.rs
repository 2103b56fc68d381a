//! Field docs: the first line of each field's `///` doc in a rust-hdl
//! block's struct, read from its source text, for the comments the
//! printers put on every port, register, constant and named wire.
//!
//! ```text
//!   #[derive(LogicBlock)]
//!   pub struct FaultUnit {
//!       /// Sample tick pulse.            → tick:    "Sample tick pulse."
//!       pub tick: Signal<In, Bit>,
//!       // ---- registers ----            (a plain comment: no doc)
//!       /// STATUS.FAULT: latched fault.   → fault_r: "STATUS.FAULT: latched fault."
//!       ///                                  (further lines: not printed)
//!       /// More explanation.
//!       fault_r: DFF<Bit>,
//!   }
//! ```
//!
//! The docs stay where a Rust reader looks for them (and `cargo doc` shows
//! them); the emitter takes them from the file the block catalogue
//! (`crate::blocks`) names, so they are written once.

use std::collections::BTreeMap;

/// Field name → the first line of its doc.
pub type FieldDocs = BTreeMap<String, String>;

/// The docs of the fields of `pub struct <ty>` in `source`. An error names
/// what is missing (the struct, its closing brace).
pub fn field_docs(source: &str, ty: &str) -> Result<FieldDocs, String> {
    let open = format!("pub struct {ty} {{");
    let start = source
        .lines()
        .position(|l| l.trim_end() == open)
        .ok_or_else(|| format!("no `{open}` line"))?;
    let mut docs = FieldDocs::new();
    let mut first: Option<String> = None;
    let mut in_doc = false;
    for line in source.lines().skip(start + 1) {
        if line.starts_with('}') {
            return Ok(docs);
        }
        let t = line.trim();
        if let Some(d) = t.strip_prefix("///") {
            // the first line of a doc block; an empty `///` ends its summary
            if !in_doc {
                first = Some(ascii(d.trim()));
            }
            in_doc = true;
        } else if t.starts_with("//") || t.starts_with("#[") || t.is_empty() {
            if t.starts_with("//") {
                first = None;
            }
            in_doc = false;
        } else {
            let name = t.trim_start_matches("pub ").split(':').next().unwrap_or("");
            if let Some(d) = first.take().filter(|d| !d.is_empty()) {
                docs.insert(name.trim().to_string(), d);
            }
            in_doc = false;
        }
    }
    Err(format!(
        "`{open}` has no closing `}}` at the start of a line"
    ))
}

/// `s` in ASCII, for HDL comments (VHDL allows only Latin-1 in a comment;
/// some tools read files as ASCII): the symbols the docs use spelt out, any
/// other non-ASCII character as `?`.
pub fn ascii(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        let r = match c {
            '−' | '—' | '–' => "-",
            '≠' => "!=",
            '≥' => ">=",
            '≤' => "<=",
            '×' => "x",
            '±' => "+/-",
            '→' | '►' | '▶' => "->",
            '←' | '◄' | '◀' => "<-",
            'Δ' => "delta ",
            '§' => "sec. ",
            'µ' | 'μ' => "u",
            '¹' => "^1",
            '²' => "^2",
            '⁴' => "^4",
            '⁶' => "^6",
            '…' => "...",
            c if c.is_ascii() => {
                out.push(c);
                continue;
            }
            _ => "?",
        };
        out.push_str(r);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_lines_of_field_docs() {
        let src = "\
/// The block.
#[derive(LogicBlock)]
pub struct Blk {
    // ---- ports ----
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// STATUS.FAULT: latched.
    ///
    /// More text.
    fault_r: DFF<Bit>,
    // a plain comment is not a doc
    plain: DFF<Bit>,
    /// Two words.
    #[allow(dead_code)]
    pub two: Constant<Bits<4>>,
}
pub struct Other {
    /// Not this one.
    pub x: Signal<In, Bit>,
}
";
        let d = field_docs(src, "Blk").unwrap();
        assert_eq!(d.len(), 3, "{d:?}");
        assert_eq!(d["clock"], "Clock.");
        assert_eq!(d["fault_r"], "STATUS.FAULT: latched.");
        assert_eq!(d["two"], "Two words.");
        assert!(!d.contains_key("plain") && !d.contains_key("x"));
        assert_eq!(
            field_docs(src, "Nope").unwrap_err(),
            "no `pub struct Nope {` line"
        );
        let open = "pub struct Blk {\n    /// A.\n    pub a: Signal<In, Bit>,\n";
        assert!(field_docs(open, "Blk").unwrap_err().contains("no closing"));
    }

    #[test]
    fn docs_are_ascii() {
        assert_eq!(
            ascii("WATCHDOG − 1 ≠ 0, ≥ 2 × 2²"),
            "WATCHDOG - 1 != 0, >= 2 x 2^2"
        );
        assert_eq!(ascii("SPEC §2.1 → Δt ☃"), "SPEC sec. 2.1 -> delta t ?");
    }
}
