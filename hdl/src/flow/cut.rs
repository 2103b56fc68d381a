//! Cutting a Verilog module at its instances, for compositional proofs.
//!
//! ```text
//!   u_est (.position(est_position), .done(est_done))        (gold or gate)
//!      ↓ cut
//!   u_est (.position(u_est__position), .done(u_est__done))
//!   wire [31:0] u_est__position;  assign u_est__position = est_position;
//!   wire        u_est__done;      assign est_done = u_est__done;
//! ```
//!
//! Every instance of a sub-module is connected through wires named
//! `<instance>__<port>`, the same in our Verilog and in GHDL's netlist
//! (both keep the VHDL/Verilog instance names). With the sub-modules as
//! black boxes and Yosys' `expose -evert`, those wires become the module's
//! ports: a sub-module's outputs are free inputs shared by both designs,
//! and what each design feeds a sub-module is an output the proof compares.
//! Proving every module this way, each with its sub-modules cut, proves the
//! whole hierarchy.
//!
//! Both texts put one port per line (`.port(expr),`, the last `.port(expr));`
//! or `.port(expr)` then `);`), which is all this parser accepts.

use std::collections::BTreeMap;

/// A port of a module header: (direction is output, width, name).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct HeaderPort {
    pub(crate) output: bool,
    pub(crate) width: u32,
    pub(crate) name: String,
}

/// Module headers by module name.
pub(crate) type Headers = BTreeMap<String, Vec<HeaderPort>>;

/// `[w-1:0] ` for a vector, nothing for one bit.
fn range(width: u32) -> String {
    if width > 1 {
        format!("[{}:0] ", width - 1)
    } else {
        String::new()
    }
}

/// The module headers in `text`, by module name (ANSI-style headers as both
/// our emitter and GHDL write them).
pub(crate) fn headers(text: &str) -> Headers {
    // without the `//` comments (our emitter comments every port)
    let code: String = text
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = BTreeMap::new();
    let mut rest = code.as_str();
    while let Some(k) = find_module(rest) {
        let after = &rest[k + "module".len()..];
        let name: String = after
            .trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let end = after.find(");").unwrap_or(after.len());
        out.insert(name, header_ports(&after[..end]));
        rest = &after[end..];
    }
    out
}

/// The byte offset of the next `module` keyword at a line start.
fn find_module(text: &str) -> Option<usize> {
    let mut off = 0;
    for line in text.split_inclusive('\n') {
        if line.starts_with("module ") || line.trim_end() == "module" {
            return Some(off);
        }
        off += line.len();
    }
    None
}

fn header_ports(h: &str) -> Vec<HeaderPort> {
    let mut ports = vec![];
    for decl in h.split([',', '(', '\n']) {
        let words: Vec<&str> = decl.split_whitespace().collect();
        let Some(dir) = words.first() else { continue };
        if *dir != "input" && *dir != "output" {
            continue;
        }
        let width = words
            .iter()
            .find_map(|w| w.strip_prefix('[').and_then(|w| w.split(':').next()))
            .and_then(|msb| msb.parse::<u32>().ok())
            .map_or(1, |msb| msb + 1);
        let name = words.last().unwrap().trim_end_matches(')').to_string();
        ports.push(HeaderPort {
            output: *dir == "output",
            width,
            name,
        });
    }
    ports
}

/// The text of module `name` in `text` (from `module` to `endmodule`).
pub(crate) fn module_text<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    let mut off = 0;
    for line in text.split_inclusive('\n') {
        let l = line.trim_end();
        if l == format!("module {name}") || l.starts_with(&format!("module {name} ")) {
            let tail = &text[off..];
            let end = tail.find("\nendmodule")? + "\nendmodule".len();
            return Some(&tail[..end]);
        }
        off += line.len();
    }
    None
}

/// `module` (one module's text) with every instance of a module in `subs`
/// connected through `<instance>__<port>` wires, and the modules it
/// instantiates. Errors name the instance.
pub(crate) fn cut(module: &str, subs: &Headers) -> Result<(String, Vec<String>), String> {
    let mut types: Vec<String> = vec![];
    let lines: Vec<&str> = module.lines().collect();
    let mut out = String::new();
    let mut added = String::new();
    let mut i = 0;
    while i < lines.len() {
        let words: Vec<&str> = lines[i].split_whitespace().collect();
        let inst = match words.as_slice() {
            [m, inst, "("] if subs.contains_key(*m) => Some((*m, *inst)),
            _ => None,
        };
        let Some((m, inst)) = inst else {
            if lines[i].trim() == "endmodule" {
                out += &added;
            }
            out += lines[i];
            out += "\n";
            i += 1;
            continue;
        };
        if !types.iter().any(|t| t == m) {
            types.push(m.to_string());
        }
        out += lines[i];
        out += "\n";
        i += 1;
        let mut conns = vec![];
        loop {
            let l = lines.get(i).ok_or(format!("instance {inst}: no `);`"))?;
            i += 1;
            let t = l.trim();
            if t == ");" {
                break;
            }
            let last = t.ends_with("));");
            let body = t.trim_end_matches(';').trim_end_matches(',');
            let body = if last { &body[..body.len() - 1] } else { body };
            let (port, expr) = body
                .strip_prefix('.')
                .and_then(|b| b.split_once('('))
                .and_then(|(p, e)| e.strip_suffix(')').map(|e| (p, e)))
                .ok_or(format!("instance {inst}: cannot read `{t}`"))?;
            conns.push((port.to_string(), expr.to_string()));
            if last {
                break;
            }
        }
        let ports = &subs[m];
        for (k, (port, expr)) in conns.iter().enumerate() {
            let p = ports
                .iter()
                .find(|p| p.name == *port)
                .ok_or(format!("instance {inst}: {m} has no port {port}"))?;
            let wire = format!("{inst}__{port}");
            let sep = if k + 1 == conns.len() { "" } else { "," };
            out += &format!("    .{port}({wire}){sep}\n");
            added += &format!("  wire {}{wire};\n", range(p.width));
            // an open port (`.q()`) stays open: its wire is only a port
            if !expr.trim().is_empty() {
                added += &if p.output {
                    format!("  assign {expr} = {wire};\n")
                } else {
                    format!("  assign {wire} = {expr};\n")
                };
            }
        }
        out += "  );\n";
    }
    Ok((out, types))
}

/// Empty (black-box) modules with `subs`' headers, for `read_verilog -lib`.
pub(crate) fn stubs(subs: &Headers) -> String {
    let mut s = String::new();
    for (m, ports) in subs {
        let decls: Vec<String> = ports
            .iter()
            .map(|p| {
                let dir = if p.output { "output" } else { "input" };
                format!("{dir} {}{}", range(p.width), p.name)
            })
            .collect();
        s += &format!("module {m}({});\nendmodule\n", decls.join(", "));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const GATE: &str = "module sub\n  (input  clock,\n   input  [31:0] a,\n   output [7:0] q);\n  assign q = a[7:0];\nendmodule\n\nmodule top\n  (input  clock,\n   output [7:0] y);\n  wire [7:0] u_q;\n  sub u (\n    .clock(clock),\n    .a(32'b0),\n    .q(u_q));\n  assign y = u_q;\nendmodule\n";

    #[test]
    fn headers_read_both_styles() {
        // with the emitter's port comments (one holding a `,`, a `(` and `);`)
        let ours = "module sub (\n    input  wire clock,      // Clock.\n    input  wire [31:0] a,   // A word, (any);\n    output wire [7:0] q     // The output q.\n);\nendmodule\n";
        assert_eq!(headers(ours), headers(GATE).into_iter().take(1).collect());
        let h = headers(GATE);
        assert_eq!(
            h["sub"][1],
            HeaderPort {
                output: false,
                width: 32,
                name: "a".into()
            }
        );
        assert_eq!(h["top"].len(), 2);
    }

    #[test]
    fn an_instance_is_cut_at_every_port() {
        let subs: BTreeMap<_, _> = headers(GATE)
            .into_iter()
            .filter(|(m, _)| m == "sub")
            .collect();
        let top = module_text(GATE, "top").unwrap();
        let (c, types) = cut(top, &subs).unwrap();
        assert_eq!(types, ["sub"]);
        for want in [
            "    .a(u__a),\n",
            "    .q(u__q)\n  );\n",
            "  wire [31:0] u__a;\n  assign u__a = 32'b0;\n",
            "  wire [7:0] u__q;\n  assign u_q = u__q;\n",
            "  wire u__clock;\n  assign u__clock = clock;\n",
        ] {
            assert!(c.contains(want), "{want:?} missing in\n{c}");
        }
        assert!(c.trim_end().ends_with("endmodule"));
        let bad = top.replace(".q(u_q));", ".z(u_q));");
        assert_eq!(
            cut(&bad, &subs).unwrap_err(),
            "instance u: sub has no port z"
        );
    }
}
