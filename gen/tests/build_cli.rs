//! `jcservo build --board hx8k-breakout` end to end (Yosys → nextpnr-ice40
//! → icepack → icetime): a bitstream at the core clock with the board's
//! pads and PLL, and a clock the design cannot make rejected by icetime's
//! figure with no `jcservo.bin` left behind; `hx8k-breakout-eclkout` meets
//! ECLKOUT with no EMIF input on a fabric path from its pad. One nextpnr
//! run each (seed 1). Missing tools (package fpga-icestorm) fail the tests
//! loudly.

mod common;
use common::{bin, scratch};

/// The iCE40 configuration synchronisation word (Lattice TN1248).
const SYNC: [u8; 4] = [0x7e, 0xaa, 0x99, 0x7e];

fn has_sync_word(bytes: &[u8]) -> bool {
    bytes.windows(4).any(|w| w == SYNC)
}

/// Runs `jcservo build` with `args`; its exit code, stdout and stderr.
fn build(args: &[&str]) -> (Option<i32>, String, String) {
    let r = bin().arg("build").args(args).output().unwrap();
    (
        r.status.code(),
        String::from_utf8_lossy(&r.stdout).into_owned(),
        String::from_utf8_lossy(&r.stderr).into_owned(),
    )
}

#[test]
fn build_writes_a_bitstream_that_meets_the_90_mhz_core_clock() {
    let d = scratch("build_ok");
    // a previous build's output (its marker, a stale bitstream), reached
    // through a symlink: replaced whole, the link kept (out_dir_cli.rs has
    // the refusals)
    let out = d.join("out");
    std::fs::create_dir_all(out.join("top/build")).unwrap();
    std::fs::write(
        out.join(".jcservo-out"),
        "# jcservo output directory\ncommand = \"build\"\n",
    )
    .unwrap();
    std::fs::write(out.join("top/build/stale.bin"), "old").unwrap();
    let link = d.join("link");
    std::os::unix::fs::symlink(&out, &link).unwrap();
    let (code, so, se) = build(&["--board", "hx8k-breakout", "--out", link.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let b = out.join("top/build");
    assert!(
        !b.join("stale.bin").exists(),
        "the previous output replaced"
    );
    let marker = std::fs::read_to_string(out.join(".jcservo-out")).unwrap();
    assert!(marker.contains("command = \"build\""), "{marker}");
    let bits = std::fs::read(b.join("jcservo.bin")).unwrap();
    assert!(has_sync_word(&bits), "no iCE40 sync word in jcservo.bin");
    // an HX8K bitstream is 135100 bytes (CRAM of the 8k device + header)
    assert!(bits.len() > 100_000, "bitstream only {} bytes", bits.len());
    let util = std::fs::read_to_string(b.join("utilisation.txt")).unwrap();
    assert!(util.contains("ICESTORM_PLL:     1/"), "{util}");
    // 53 pads: clock, 41 EMIF, 2 encoder, 7 outputs (SPEC §2, §2.1), enc_z
    // and probe (SPEC §2.2)
    assert!(util.contains("SB_IO:    53/"), "{util}");
    assert!(b.join("timing.rpt").is_file());
    assert!(!b.join("jcservo.timing-failed.bin").exists());
    assert!(so.contains("target 90.00 MHz"), "{so}");
    assert!(
        so.contains("MHz (seed 1), target"),
        "the default seed: {so}"
    );
    // the paths printed are where the files are now, not the stage
    let shown = format!("bitstream {}", b.join("jcservo.bin").display());
    assert!(so.contains(&shown), "{so}");
    // progress for each tool
    for t in ["yosys", "nextpnr-ice40", "icepack", "icetime"] {
        assert!(se.contains(&format!("{t} done in")), "{t}: {se}");
    }
}

#[test]
fn build_rejects_a_core_clock_the_design_cannot_make() {
    let d = scratch("build_fast");
    // 150 MHz: the PLL reaches it exactly (12 MHz × 50 / 4), the fabric
    // does not (about 109 MHz on the HX8K)
    let cfg = d.join("fast.toml");
    std::fs::write(&cfg, "clk_hz = 150000000\nsclk_div = 4\n").unwrap();
    let out = d.join("out");
    let (code, so, se) = build(&[
        "--board",
        "hx8k-breakout",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{so}\n{se}");
    let err = se
        .lines()
        .find(|l| l.starts_with("jcservo: error: "))
        .unwrap_or_else(|| panic!("no error line: {se}"));
    assert!(
        err.starts_with("jcservo: error: timing: icetime ")
            && err.contains(" MHz is below the 150.00 MHz core clock (clk_hz)"),
        "{err}"
    );
    let b = out.join("top/build");
    assert!(
        !b.join("jcservo.bin").exists(),
        "a bitstream that misses its clock"
    );
    let kept = std::fs::read(b.join("jcservo.timing-failed.bin")).unwrap();
    assert!(has_sync_word(&kept));
    assert!(!so.contains("bitstream "), "{so}");
    assert!(so.contains("target 150.00 MHz"), "{so}");
}

#[test]
fn the_eclkout_build_registers_the_bus_inputs_in_their_io_cells() {
    let d = scratch("build_eclkout");
    let out = d.join("out");
    let (code, so, se) = build(&[
        "--board",
        "hx8k-breakout-eclkout",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let log = std::fs::read_to_string(out.join("top/build/nextpnr.log")).unwrap();
    // every strobe and address pin is its input-only SB_IO's pad
    for (pin, cell) in [
        ("emif_ce_n", "u_io_ce_n"),
        ("emif_aoe_n", "u_io_aoe_n"),
        ("emif_are_n", "u_io_are_n"),
        ("emif_awe_n", "u_io_awe_n"),
        ("emif_ea[0]", "u_io_ea0"),
        ("emif_ea[4]", "u_io_ea4"),
    ] {
        assert!(
            log.contains(&format!("{pin} feeds SB_IO {cell}, removing")),
            "{pin}: {log}"
        );
    }
    // the post-route pad-to-flop paths: none starts at an EMIF pad (the
    // input register is inside the I/O cell), only the encoder and probe
    // inputs into their synchronisers remain
    let report = log
        .rsplit("Critical path report for cross-domain path '<async>' -> 'posedge clk':")
        .next()
        .and_then(|r| r.split("\n\n").next())
        .unwrap_or_else(|| panic!("no <async> -> clk report: {log}"));
    let source = report
        .lines()
        .find_map(|l| l.split("Source ").nth(1))
        .unwrap_or_else(|| panic!("no source: {report}"));
    assert!(!source.starts_with("emif_"), "{report}");
    assert!(!out.join("top/build/jcservo.timing-failed.bin").exists());
}
