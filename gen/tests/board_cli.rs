//! `jcservo gen --board B` states B's EMIF timing in the header
//! (`JCSERVO_EMIF_*`) and in `jcservo_regs.md`, the bundle ships every
//! document its files point to, and `jcservo cosim --board B` runs at the
//! timing that header states and refuses a shorter one by name. Expected
//! figures from SPEC §2 and the boards' tops (2 synchroniser stages on the
//! asynchronous boards, one I/O-cell register on the data bus, 10 ns pads,
//! the C6713's 6.5 ns read setup), not from the generator.

mod common;
use common::{bin, scratch, summary};

use std::path::{Path, PathBuf};

const BOARDS: [&str; 3] = ["hx8k-breakout", "hx8k-breakout-eclkout", "arty-a7-35"];

/// (EMIF clock Hz, read setup/strobe/hold, write setup/strobe/hold).
fn expected(board: &str) -> (u64, [u32; 6]) {
    match board {
        // 100 MHz EMIF: strobe > 5T + 16.5 ns = 72.1 ns, hold > 4T + 10 ns = 54.4 ns
        "hx8k-breakout" | "arty-a7-35" => (100_000_000, [2, 8, 6, 2, 2, 2]),
        // ECLKOUT, T = 11.11 ns, the SB_IO input register (n = 1) and the
        // output register (m = 1): strobe (2+1+1)T + 16.5 ns = 60.9 ns → 6,
        // hold (1+1+1)T + 10 ns = 43.3 ns → 4; writes 1/1/1
        _ => (90_000_000, [1, 6, 4, 1, 1, 1]),
    }
}

const PHASES: [&str; 6] = [
    "READ_SETUP",
    "READ_STROBE",
    "READ_HOLD",
    "WRITE_SETUP",
    "WRITE_STROBE",
    "WRITE_HOLD",
];

fn gen(board: Option<&str>, out: &Path) {
    let mut c = bin();
    c.arg("gen").arg("--out").arg(out);
    if let Some(b) = board {
        c.args(["--board", b]);
    }
    let r = c.output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}

/// The values of `JCSERVO_EMIF_*` as C evaluates them.
fn emif_in_c(dir: &Path) -> (u64, [u32; 6]) {
    let names: Vec<String> = PHASES.iter().map(|p| format!("JCSERVO_EMIF_{p}")).collect();
    let c = format!(
        "#include \"jcservo_regs.h\"\n#include <stdio.h>\n\
         int main(void) {{ printf(\"%lu %u %u %u %u %u %u\\n\", (unsigned long)JCSERVO_EMIF_CLK_HZ, {}); return 0; }}\n",
        names.join(", ")
    );
    std::fs::write(dir.join("t.c"), c).unwrap();
    let exe = dir.join("t");
    let cc = std::process::Command::new("cc")
        .args(["-std=c99", "-Wall", "-Werror", "-I"])
        .arg(dir)
        .arg("-o")
        .arg(&exe)
        .arg(dir.join("t.c"))
        .output()
        .expect("a C compiler (cc) is required for this test");
    assert!(
        cc.status.success(),
        "{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let out = std::process::Command::new(&exe).output().unwrap();
    let v: Vec<u64> = String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let mut p = [0u32; 6];
    for (i, x) in v[1..].iter().enumerate() {
        p[i] = *x as u32;
    }
    (v[0], p)
}

#[test]
fn gen_board_states_the_boards_emif_timing_in_header_and_register_doc() {
    let d = scratch("timing");
    for board in BOARDS {
        let out = d.join(board);
        gen(Some(board), &out);
        let want = expected(board);
        assert_eq!(emif_in_c(&out), want, "{board}");
        let h = std::fs::read_to_string(out.join("jcservo_regs.h")).unwrap();
        assert!(
            h.contains(&format!("#define JCSERVO_EMIF_BOARD \"{board}\"")),
            "{h}"
        );
        let md = std::fs::read_to_string(out.join("jcservo_regs.md")).unwrap();
        assert!(
            md.contains(&format!("## EMIF timing for board {board}")),
            "{md}"
        );
        for (p, v) in PHASES.iter().zip(want.1) {
            assert!(
                md.contains(&format!("| {v} | `JCSERVO_EMIF_{p}` |")),
                "{board} {p}: {md}"
            );
        }
        let cectl = h
            .lines()
            .find_map(|l| l.strip_prefix("#define JCSERVO_EMIF_CECTL "))
            .unwrap_or_else(|| panic!("{board}: no JCSERVO_EMIF_CECTL in\n{h}"));
        assert!(
            md.contains(&format!("`{}`", cectl.trim_end_matches('u'))),
            "{md}"
        );
        if board == "hx8k-breakout" {
            // read 2/8/6, write 2/2/2 packed by hand into SPRU266's CExCTL
            // layout: 0010 000010 10 0010 00 001000 0010 0 110
            assert_eq!(cectl, "0x20A20826u");
        }
        if board == "hx8k-breakout-eclkout" {
            // read 1/6/4, write 1/1/1: 0001 000001 01 0001 00 000110 0010 0 100
            assert_eq!(cectl, "0x10510624u");
        }
    }
    // without a board no figures: the core's ports are no board's timing
    let out = d.join("none");
    gen(None, &out);
    let h = std::fs::read_to_string(out.join("jcservo_regs.h")).unwrap();
    assert!(!h.contains("#define JCSERVO_EMIF_"), "{h}");
    assert!(h.contains("depends on the board top"), "{h}");
}

/// The files of `dir`, recursively.
fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut v = vec![];
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p);
        }
    }
    v
}

/// The documents a text names: words ending in `.md`, our headers
/// (`jcservo*.h`; `<stdint.h>` is the compiler's), or words starting with
/// `docs/`, trimmed of Markdown and punctuation.
fn documents_named(text: &str) -> Vec<String> {
    text.split(|c: char| c.is_whitespace() || "`()[]<>\"',;".contains(c))
        .map(|w| w.trim_end_matches(['.', ':']))
        .filter(|w| {
            w.ends_with(".md")
                || (w.ends_with(".h") && w.contains("jcservo"))
                || w.starts_with("docs/")
        })
        .filter(|w| !w.contains('*') && !w.starts_with('#'))
        .map(String::from)
        .collect()
}

#[test]
fn every_document_a_bundle_points_to_is_in_the_bundle() {
    let d = scratch("refs");
    for board in BOARDS {
        let out = d.join(board);
        gen(Some(board), &out);
        let mut checked = 0;
        for f in walk(&out) {
            let Ok(text) = std::fs::read_to_string(&f) else {
                continue;
            };
            for doc in documents_named(&text) {
                let here = f.parent().unwrap().join(&doc);
                let root = out.join(&doc);
                assert!(
                    here.is_file() || root.is_file(),
                    "{board}: {} points to {doc}, which the bundle does not contain",
                    f.strip_prefix(&out).unwrap().display()
                );
                checked += 1;
            }
        }
        // pins.md points to the header and the register document
        assert!(checked >= 2, "{board}: {checked} references");
    }
}

#[test]
fn cosim_board_runs_at_the_header_timing_and_refuses_a_shorter_one() {
    // an asynchronous board, and ECLKOUT's with its SB_IO input registers
    for board in ["hx8k-breakout", "hx8k-breakout-eclkout"] {
        cosim_board(board);
    }
}

fn cosim_board(board: &str) {
    let d = scratch(&format!("cosim-{board}"));
    let bundle = d.join("bundle");
    gen(Some(board), &bundle);
    let (_, h) = emif_in_c(&bundle);
    let out = d.join("run");
    let r = bin()
        .args(["cosim", "--board", board, "--duration", "0.02"])
        .args(["--vcd-window", "none", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s = summary(&out);
    let t = &s["dsp_timing"];
    let got = |a: &str, p: &str| t[a][p].as_u64().unwrap() as u32;
    assert_eq!(
        [
            got("emif_read", "setup"),
            got("emif_read", "strobe"),
            got("emif_read", "hold"),
            got("emif_write", "setup"),
            got("emif_write", "strobe"),
            got("emif_write", "hold"),
        ],
        h
    );
    assert_eq!(s["bus_errors"].as_array().unwrap().len(), 0, "{board}: {s}");
    // one cycle short of the header's strobe: refused, nothing written
    let short = d.join("short");
    let strobe = format!("{}/{}/{}", h[0], h[1] - 1, h[2]);
    let r = bin()
        .args(["cosim", "--board", board, "--emif-read", &strobe, "--out"])
        .arg(&short)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains(&format!(
            "jcservo: error: EMIF read strobe: board {board} needs at least {} cycles, given {}",
            h[1],
            h[1] - 1
        )),
        "{err}"
    );
    assert!(!short.exists());
}
