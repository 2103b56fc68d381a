//! `jcservo gen` end to end: files appear atomically, bad configs are
//! rejected with the parameter named and nothing is written.

mod common;
use common::{bin, scratch};

#[test]
fn gen_writes_register_docs_and_header() {
    let d = scratch("ok");
    let out = d.join("out");
    let r = bin().args(["gen", "--out"]).arg(&out).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let h = std::fs::read_to_string(out.join("jcservo_regs.h")).unwrap();
    assert!(
        h.contains("#define JCSERVO_DAC_LIMIT_RESET 0x00004666u"),
        "18022 = 0x4666"
    );
    assert!(
        h.contains("#define JCSERVO_REG(base, NAME)"),
        "the accessor"
    );
    let rdl = std::fs::read_to_string(out.join("jcservo.rdl")).unwrap();
    assert!(rdl.contains("addrmap jcservo_core {"), "{rdl}");
    // HDL in both languages with compile-order file lists, top last.
    let vlist = std::fs::read_to_string(out.join("verilog/files.f")).unwrap();
    assert_eq!(vlist.lines().last(), Some("jcservo_core.v"));
    for f in vlist.lines() {
        let text = std::fs::read_to_string(out.join("verilog").join(f)).unwrap();
        assert!(!text.contains('$'), "{f}: `$` in generated Verilog");
        assert_eq!(
            text.matches("\nmodule ").count() + text.starts_with("module ") as usize,
            1,
            "{f}: one module per file"
        );
    }
    let hlist = std::fs::read_to_string(out.join("vhdl/files_vhdl.txt")).unwrap();
    assert_eq!(hlist.lines().last(), Some("jcservo_core.vhd"));
    let top = std::fs::read_to_string(out.join("verilog/jcservo_core.v")).unwrap();
    for port in [
        "clk",
        "rst",
        "enc_a",
        "enc_b",
        "emif_ce_n",
        "emif_aoe_n",
        "emif_are_n",
        "emif_awe_n",
        "emif_ea",
        "emif_ed_in",
        "emif_ed_out",
        "emif_ed_oe",
        "dac_sclk",
        "dac_sync_n",
        "dac_sdin",
        "dsp_irq",
        "drv_enable",
        "drv_pump",
        "dac_clr_n",
    ] {
        // a port line: `input  wire [4:0] emif_ea,  // comment`
        let declared = top.lines().any(|l| {
            let code = l.split("//").next().unwrap();
            let last = code.split_whitespace().last().unwrap_or("");
            (code.contains("input ") || code.contains("output "))
                && last.trim_end_matches(',') == port
        });
        assert!(declared, "port {port} missing");
    }
    let md = std::fs::read_to_string(out.join("jcservo_regs.md")).unwrap();
    assert!(md.contains("| 0x0A | WATCHDOG | RW | 0x00000008 |"));
    // Deterministic: a second run produces byte-identical files.
    let out2 = d.join("out2");
    assert!(bin()
        .args(["gen", "--out"])
        .arg(&out2)
        .status()
        .unwrap()
        .success());
    assert_eq!(
        h,
        std::fs::read_to_string(out2.join("jcservo_regs.h")).unwrap()
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_config_is_rejected_and_nothing_is_written() {
    let d = scratch("bad");
    let cases = [
        (
            "sample_div = 0\n",
            "sample_div must be a power of two in 256..=1048576, got 0",
        ),
        (
            "sclk_div = 3\n",
            "sclk_div must be even and in 2..=254, got 3",
        ),
        ("filter_len = 99\n", "filter_len must be in 0..=15, got 99"),
        ("bogus = 1\n", "unknown field `bogus`"),
    ];
    for (i, (toml, msg)) in cases.iter().enumerate() {
        let cfg = d.join(format!("c{i}.toml"));
        std::fs::write(&cfg, toml).unwrap();
        let out = d.join(format!("out{i}"));
        let r = bin()
            .args(["gen", "--out"])
            .arg(&out)
            .arg("--config")
            .arg(&cfg)
            .output()
            .unwrap();
        assert!(!r.status.success());
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(msg), "expected {msg:?} in {err:?}");
        assert!(!out.exists(), "nothing may be written on error");
    }
    // Only the config files remain: no staging directories left behind.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), cases.len(), "{left:?}");
    let r = bin()
        .args(["gen", "--out"])
        .arg(d.join("x"))
        .args(["--config", "/nonexistent.toml"])
        .output()
        .unwrap();
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--config /nonexistent.toml"));
    std::fs::remove_dir_all(&d).unwrap();
}

/// `jcservo synth --seeds N` outside 1..=32 is refused before any tool
/// runs, with the option and its rule named.
#[test]
fn synth_seeds_out_of_range_is_rejected() {
    for bad in ["0", "33"] {
        let r = bin().args(["synth", "--seeds", bad]).output().unwrap();
        assert!(!r.status.success());
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(
            err.trim(),
            format!(
                "jcservo: error: --seeds: invalid argument `seeds`: must be between 1 and 32 (got {bad})"
            )
        );
    }
}

#[test]
fn gen_board_adds_the_top_directory() {
    let d = scratch("board");
    let out = d.join("out");
    let r = bin()
        .args(["gen", "--board", "hx8k-breakout", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in [
        "top/verilog/jcservo_top.v",
        "top/vhdl/jcservo_top.vhd",
        "top/jcservo.pcf",
        "top/pins.md",
        "top/build.sh",
        "top/sim/sb_pll40_core_sim.v",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // The synthesis list resolves to the core's files, top last, and never
    // names the simulation-only PLL.
    let list = std::fs::read_to_string(out.join("top/verilog/files.f")).unwrap();
    assert_eq!(list.lines().last(), Some("jcservo_top.v"));
    assert!(!list.contains("sim"), "{list}");
    for f in list.lines() {
        assert!(out.join("top/verilog").join(f).is_file(), "{f}");
    }
    // 53 pins: clock, 2 encoder, 4 strobes, 5 address, 32 data, 7 outputs
    // (3 DAC, dsp_irq, drv_enable_n, drv_pump, dac_clr_n; SPEC §2, §2.1),
    // enc_z and probe (SPEC §2.2).
    let pcf = std::fs::read_to_string(out.join("top/jcservo.pcf")).unwrap();
    assert_eq!(pcf.lines().filter(|l| l.starts_with("set_io ")).count(), 53);
    for pin in ["drv_enable_n", "drv_pump", "dac_clr_n", "enc_z", "probe"] {
        assert!(pcf.contains(&format!("set_io {pin} ")), "{pin} has a pin");
    }
    assert!(
        !pcf.contains("set_io drv_enable "),
        "no active-high drive enable on the board"
    );
    assert!(
        pcf.contains("set_io clk_osc J3\n"),
        "12 MHz oscillator on J3"
    );
}

#[test]
fn gen_unknown_board_is_rejected_with_the_choices() {
    let d = scratch("noboard");
    let out = d.join("out");
    let r = bin()
        .args(["gen", "--board", "icestick", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!r.status.success());
    assert_eq!(
        String::from_utf8_lossy(&r.stderr).trim(),
        "jcservo: error: --board: unknown board `icestick`; choices: hx8k-breakout, hx8k-breakout-eclkout, arty-a7-35"
    );
    assert!(!out.exists(), "nothing written");
}
