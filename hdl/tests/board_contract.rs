//! The generated board top passes a contract run through its pins
//! in Icarus Verilog, for both bus-clocking variants: the inout bus read and
//! write, encoder counting, a DAC frame and the watchdog (checks in
//! `jcservo_hdl::board::tb`, each from SPEC §2). SB_IO is Yosys's iCE40 cell
//! model; SB_PLL40_CORE the simulation-only stand-in. Needs iverilog and
//! yosys (the data directory); a missing tool fails the test.

use std::path::{Path, PathBuf};
use std::process::Command;

use jcservo_hdl::board::{self, emif, files, tb};
use jcservo_hdl::emit::{Header, Lang};
use jcservo_hdl::flow::bitstream::ice40_sb_io_model;
use jcservo_hdl::flow::core_io;
use jcservo_model::config::CoreConfig;

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("board_contract")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(d: &Path, name: &str, text: &str) -> PathBuf {
    let p = d.join(name);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs the contract bench of `board_name` to its end; returns the
/// simulator output.
fn contract(label: &str, board_name: &str, timing: emif::EmifTiming) -> String {
    run_contract(label, board_name, timing, false)
}

/// The contract bench up to its first failure (`+first_fail`).
fn contract_to_first_fail(label: &str, board_name: &str, timing: emif::EmifTiming) -> String {
    run_contract(label, board_name, timing, true)
}

fn run_contract(
    label: &str,
    board_name: &str,
    timing: emif::EmifTiming,
    first_fail: bool,
) -> String {
    let cfg = CoreConfig::default();
    let b = board::by_name(board_name).unwrap();
    let h = Header::jcservo(vec![]);
    let core = core_io::emit_core_all(&cfg, &h).unwrap();
    let set = files::generate(&b, f64::from(cfg.clk_hz), &core, &h).unwrap();
    let d = dir(label);
    let mut srcs = vec![];
    for f in &core.iter().find(|e| e.lang == Lang::Verilog).unwrap().files {
        srcs.push(write(&d, &f.name, &f.contents));
    }
    for f in &set.files {
        // the LINT ONLY stubs (lint/) are never simulated
        if f.path.ends_with(".v") && !f.path.starts_with("lint/") {
            srcs.push(write(&d, &f.path, &f.contents));
        }
    }
    srcs.push(write(&d, "sb_io_model.v", &ice40_sb_io_model().unwrap()));
    let bench = tb::contract_tb(&b, f64::from(cfg.clk_hz), timing);
    srcs.push(write(&d, "tb.v", &bench));
    let out = Command::new("iverilog")
        .current_dir(&d)
        .args([
            "-g2005",
            "-DNO_ICE40_DEFAULT_ASSIGNMENTS",
            "-o",
            "sim.vvp",
            "-s",
            "tb",
        ])
        .args(&srcs)
        .output()
        .expect("iverilog is required (Debian package iverilog)");
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "iverilog failed:\n{log}");
    let run = Command::new("vvp")
        .current_dir(&d)
        .args(["-n", "sim.vvp"])
        .args(first_fail.then_some("+first_fail"))
        .output()
        .expect("vvp is required (Debian package iverilog)");
    format!(
        "{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    )
}

/// The timing the board states for its firmware (`Board::emif`).
fn stated(board_name: &str) -> emif::EmifTiming {
    let b = board::by_name(board_name).unwrap();
    b.emif(f64::from(CoreConfig::default().clk_hz)).timing
}

#[test]
fn async_board_top_passes_the_contract_run_in_icarus() {
    // the bench's EMIF clock is the one the board's timing is stated for
    let b = board::by_name("hx8k-breakout").unwrap();
    assert_eq!(b.emif(90e6).emif_hz, tb::TB_EMIF_HZ);
    let out = contract("async", "hx8k-breakout", stated("hx8k-breakout"));
    assert!(
        out.contains("CONTRACT PASS") && !out.contains("CONTRACT FAIL"),
        "{out}"
    );
}

#[test]
fn eclkout_board_top_passes_the_contract_run_in_icarus() {
    let t = stated("hx8k-breakout-eclkout");
    let out = contract("eclkout", "hx8k-breakout-eclkout", t);
    assert!(
        out.contains("CONTRACT PASS") && !out.contains("CONTRACT FAIL"),
        "{out}"
    );
}

#[test]
fn a_too_short_read_strobe_fails_the_async_contract_run() {
    // The bench can fail: ARE through 2 synchroniser flops (the first one
    // samples it at the next core edge), the data from the core's 3rd
    // strobe cycle, one I/O-cell register: at least 4 core cycles (44.4 ns)
    // from ARE's fall to data on the pads even at the best phase, so a
    // 4-cycle strobe of the 100 MHz EMIF (40 ns) latches the pads before
    // the FPGA drives them.
    let mut t = stated("hx8k-breakout");
    t.read_strobe = 4;
    let out = contract_to_first_fail("short", "hx8k-breakout", t);
    assert!(out.contains("CONTRACT FAIL ID"), "{out}");
}

#[test]
fn a_read_strobe_one_cycle_shorter_than_stated_fails_the_eclkout_contract_run() {
    // ECLKOUT board: ARE through the SB_IO input register (n = 1), the data
    // from the core's 3rd strobe cycle, one SB_IO output register (m = 1);
    // the bench's DSP latches the word it has seen stable through t_pad
    // for t_su before ARE rises. Stated: (2+1+1)T + 16.5 ns = 5.49 T → 6;
    // 5 cycles latch the pads before the FPGA drives them.
    let mut t = stated("hx8k-breakout-eclkout");
    assert_eq!(t.read_strobe, 6);
    t.read_strobe -= 1;
    let out = contract_to_first_fail("eclkout_short_strobe", "hx8k-breakout-eclkout", t);
    assert!(out.contains("CONTRACT FAIL ID"), "{out}");
}

#[test]
fn a_read_hold_one_cycle_shorter_than_stated_fails_the_eclkout_contract_run() {
    // Stated: (1+1+1)T + 10 ns = 3.9 T → 4; at 3 the FPGA still drives the
    // bus (as the DSP sees it, t_pad after the pads) when the hold ends.
    let mut t = stated("hx8k-breakout-eclkout");
    assert_eq!(t.read_hold, 4);
    t.read_hold -= 1;
    let out = contract_to_first_fail("eclkout_short_hold", "hx8k-breakout-eclkout", t);
    assert!(
        out.contains("CONTRACT FAIL bus driven after the read hold"),
        "{out}"
    );
}
