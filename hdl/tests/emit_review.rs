//! What a reviewer greps for in the generated HDL, over every
//! file `jcservo gen` writes for the core and for every board top, in both
//! languages:
//!
//! - no lint waiver (`lint_off`, `translate_off` outside the simulation
//!   models, Verilator/GHDL "off" pragmas);
//! - no meaningless identifier: no name with a component `h<digits>` or
//!   `lt<digits>` (`h47_q`, `lt47`), none of the old function prefixes;
//! - no function body written twice, no assignment written twice;
//! - every `default_nettype none` file names its `timescale` the same way.

use jcservo_hdl::board::{self, files, BOARD_NAMES};
use jcservo_hdl::emit::Header;
use jcservo_hdl::flow::core_io;
use jcservo_model::config::CoreConfig;
use std::collections::BTreeMap;

/// (file name, contents) of everything emitted: the core in both
/// languages, every board's top set.
fn all_files() -> Vec<(String, String)> {
    let cfg = CoreConfig::default();
    let h = Header::jcservo(vec![]);
    let core = core_io::emit_core_all(&cfg, &h).unwrap();
    let mut out: Vec<(String, String)> = core
        .iter()
        .flat_map(|e| e.files.iter().map(|f| (f.name.clone(), f.contents.clone())))
        .collect();
    for name in BOARD_NAMES {
        let b = board::by_name(name).unwrap();
        let set = files::generate(&b, f64::from(cfg.clk_hz), &core, &h).unwrap();
        for f in set.files {
            out.push((format!("{name}/{}", f.path), f.contents));
        }
    }
    out
}

fn is_hdl(name: &str) -> bool {
    name.ends_with(".v") || name.ends_with(".vhd")
}

/// The code of a file: comments removed.
fn code(name: &str, text: &str) -> String {
    let mark = if name.ends_with(".vhd") { "--" } else { "//" };
    text.lines()
        .map(|l| l.split(mark).next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Identifiers of `code` (literal bases such as the `h` of `8'h1f` and the
/// `x` of `x"1f"` excluded).
fn identifiers(code: &str) -> Vec<String> {
    let mut out = vec![];
    let b = code.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_alphabetic() || c == b'_' {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            let literal = s > 0 && (b[s - 1] == b'\'' || b[s - 1].is_ascii_digit());
            let vhdl_lit = i < b.len() && b[i] == b'"' && i - s == 1;
            if !literal && !vhdl_lit {
                out.push(code[s..i].to_string());
            }
        } else {
            i += 1;
        }
    }
    out
}

fn meaningless(id: &str) -> bool {
    id.split('_').any(|p| {
        let digits = |s: &str| !s.is_empty() && s.bytes().all(|c| c.is_ascii_digit());
        p.strip_prefix('h').is_some_and(digits) || p.strip_prefix("lt").is_some_and(digits)
    })
}

#[test]
fn no_lint_waivers_anywhere() {
    for (name, text) in all_files().iter().filter(|f| is_hdl(&f.0)) {
        let t = text.to_ascii_lowercase();
        assert!(!t.contains("lint_off"), "{name}: lint waiver");
        assert!(!t.contains("lint_on"), "{name}: lint waiver");
        assert!(!t.contains("synopsys"), "{name}: tool pragma");
        let sim_model = name.contains("/sim/");
        assert!(
            sim_model || !t.contains("translate_off"),
            "{name}: translate_off outside a simulation model"
        );
    }
}

#[test]
fn identifiers_say_what_they_are() {
    for (name, text) in all_files().iter().filter(|f| is_hdl(&f.0)) {
        for id in identifiers(&code(name, text)) {
            assert!(!meaningless(&id), "{name}: identifier `{id}`");
            assert!(
                !id.starts_with("fn_"),
                "{name}: function-style identifier `{id}`"
            );
        }
    }
}

#[test]
fn no_function_body_or_assignment_appears_twice() {
    let mut bodies: BTreeMap<String, String> = BTreeMap::new();
    for (name, text) in all_files().iter().filter(|f| is_hdl(&f.0)) {
        let code = code(name, text);
        let lower = code.to_ascii_lowercase();
        // Verilog `function … endfunction`, VHDL `function … end function`
        let (open, close) = if name.ends_with(".v") {
            ("function ", "endfunction")
        } else {
            ("function ", "end function")
        };
        let mut rest = lower.as_str();
        while let Some(s) = rest.find(open) {
            let Some(e) = rest[s..].find(close) else {
                break;
            };
            let f = &rest[s..s + e];
            // the body: from the first `begin` on (the header names it)
            if let Some(b) = f.find("begin") {
                let body: String = f[b..].split_whitespace().collect::<Vec<_>>().join(" ");
                if let Some(first) = bodies.insert(body.clone(), name.clone()) {
                    panic!("{name}: function body also in {first}: {body}");
                }
            }
            rest = &rest[s + e + close.len()..];
        }
        // no right-hand side of 40 characters or more assigned twice (in
        // the generated modules; the support package is the helpers)
        if name.ends_with("jcservo_pkg.vhd") {
            continue;
        }
        let mut rhs: BTreeMap<String, usize> = BTreeMap::new();
        for stmt in code.split(';') {
            let stmt = stmt.split_whitespace().collect::<Vec<_>>().join(" ");
            let r = stmt.split_once(" = ").or_else(|| stmt.split_once(" <= "));
            if let Some((_, r)) = r {
                if r.len() >= 40 {
                    *rhs.entry(r.to_string()).or_default() += 1;
                }
            }
        }
        for (r, n) in rhs {
            assert!(n == 1, "{name}: `{r}` assigned {n} times");
        }
    }
}

#[test]
fn the_combinational_logic_is_continuous_assignments() {
    for (name, text) in all_files().iter().filter(|f| f.0.ends_with(".v")) {
        let code = code(name, text);
        assert!(!code.contains("function"), "{name}: a function");
        assert!(!code.contains("always @(*)"), "{name}: always @(*)");
    }
}

/// The emitted modules (core and board tops), not the vendor stubs, the
/// simulation models or the VHDL support package.
fn is_generated(name: &str) -> bool {
    let base = name.rsplit('/').next().unwrap_or(name);
    is_hdl(name) && (base.starts_with("jcservo_core") || base.starts_with("jcservo_top"))
}

#[test]
fn every_port_register_and_constant_carries_its_doc() {
    let mut checked = 0;
    for (name, text) in all_files().iter().filter(|f| is_generated(&f.0)) {
        let vhdl = name.ends_with(".vhd");
        let prefix = if vhdl { "-- " } else { "// " };
        let lines: Vec<&str> = text.lines().collect();
        let commented = |k: usize| {
            let (l, above) = (lines[k], lines[k - 1].trim_start());
            l.split_once(prefix)
                .is_some_and(|(_, c)| c.trim().len() > 3)
                || above
                    .strip_prefix(prefix)
                    .is_some_and(|c| c.trim().len() > 3)
        };
        // the port list: from the module / port header to its closing `);`
        let open = lines
            .iter()
            .position(|l| l.starts_with("module ") || l.trim() == "port (")
            .unwrap_or_else(|| panic!("{name}: no port list"));
        let mut k = open + 1;
        while !lines[k].trim_start().starts_with(");") {
            assert!(
                commented(k),
                "{name}:{}: a port without its doc: {}",
                k + 1,
                lines[k]
            );
            checked += 1;
            k += 1;
        }
        for (k, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            let decl = if vhdl {
                t.starts_with("constant ")
                    || (t.starts_with("signal ") && t.contains("_q : ") && t.contains(":="))
            } else {
                t.starts_with("reg ")
                    || t.starts_with("(* async_reg")
                    || t.starts_with("localparam ")
            };
            if decl {
                // a register's comment is above its `_d` declaration
                let ok = commented(k) || (k > 1 && (commented(k - 1)));
                assert!(ok, "{name}:{}: no doc for {l}", k + 1);
                checked += 1;
            }
        }
    }
    // 20+ ports in the core alone, 18 registers in the fault unit alone
    assert!(checked > 500, "only {checked} declarations checked");
}

#[test]
fn timescale_is_consistent() {
    let mut seen = BTreeMap::new();
    for (name, text) in all_files().iter().filter(|f| f.0.ends_with(".v")) {
        let ts: Vec<&str> = text
            .lines()
            .filter(|l| l.trim_start().starts_with("`timescale"))
            .collect();
        assert_eq!(ts.len(), 1, "{name}: one `timescale");
        seen.insert(ts[0].trim().to_string(), name.clone());
    }
    assert_eq!(seen.len(), 1, "one timescale everywhere: {seen:?}");
}

#[test]
fn the_identifier_scan_finds_what_it_looks_for() {
    let ids = identifiers("wire h47_q = (lt47 & 8'h1f == x\"1f\");");
    assert_eq!(ids, ["wire", "h47_q", "lt47"]);
    assert!(meaningless("h47_q") && meaningless("lt47") && meaningless("a_h2"));
    assert!(!meaningless("half_is_46") && !meaningless("hit") && !meaningless("shreg"));
}
