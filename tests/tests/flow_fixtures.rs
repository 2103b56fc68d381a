//! The verification/synthesis flows (`jcservo_hdl::flow`) on the small
//! hand-written fixture designs in `tests/fixtures/` (a counter and a
//! registered 32-bit adder under one top), with vectors from the Rust
//! reference model in `jcservo_tests::fixture`.
//!
//! Every tool is required: a missing simulator fails the test.

use jcservo_hdl::flow::vectors::ports;
use jcservo_hdl::flow::{
    self, lint_ghdl, lint_verilator, lint_yosys, prove_equivalent, run_ghdl, run_icarus,
    run_verilator, Bench, FlowError, Mismatch, Port, SimOutcome, VectorFile, VectorWriter, Vectors,
    VhdlPortStyle, WorkDir,
};
use jcservo_tests::fixture::{self, Model};
use jcservo_tests::Rng;
use std::path::PathBuf;

// ───────────────────────────── helpers ─────────────────────────────

const CYCLES: u64 = 20_000;

/// In-memory vectors of the fixture from the reference model (step = counter step).
fn model_vectors(seed: u64, cycles: u64, step: u8) -> Vectors {
    let mut v = Vectors::new(&fixture::inputs(), &fixture::outputs()).unwrap();
    let mut m = Model::with_step(step);
    let mut rng = Rng::new(seed);
    for c in 0..cycles {
        let i = fixture::stimulus(&mut rng, c);
        let o = m.step(&i);
        v.push(&i, &o).unwrap();
    }
    v
}

fn write(wd: &WorkDir, v: &Vectors) -> VectorFile {
    v.write_hex(&wd.path().join("vectors.hex")).unwrap()
}

#[derive(Clone, Copy, Debug)]
enum Sim {
    Icarus,
    Verilator,
    Ghdl,
}

fn bench(sim: Sim, verilog: &[PathBuf]) -> Bench {
    let d = fixture::design().unwrap();
    let r = match sim {
        Sim::Icarus => Bench::icarus(verilog, &d),
        Sim::Verilator => Bench::verilator(verilog, &d),
        Sim::Ghdl => Bench::ghdl(&fixture::vhdl(), &d, VhdlPortStyle::default()),
    };
    r.unwrap_or_else(|e| panic!("{sim:?}: {e}"))
}

/// Each simulator (one build) passes the model's vectors, then reports the first of two
/// planted wrong expectations with the right cycle, port and values.
fn pass_then_catch(sim: Sim) {
    let wd = WorkDir::new(&format!("fixture-{sim:?}")).unwrap();
    let mut v = model_vectors(7, CYCLES, 1);
    let good = write(&wd, &v);
    let b = bench(sim, &fixture::verilog());
    let rep = b.run(&good).unwrap();
    assert_eq!(rep.outcome, SimOutcome::Pass { cycles: CYCLES }, "{sim:?}");

    // Plant wrong values: port `s` at cycle 12345 and (later) `wrap` at 15000.
    let (_, outs) = v.row(12_345).unwrap();
    let wrong_s = outs[2] ^ 0x0001_0000;
    v.set_output(12_345, "s", wrong_s).unwrap();
    let (_, outs) = v.row(15_000).unwrap();
    v.set_output(15_000, "wrap", outs[1] ^ 1).unwrap();
    let wd2 = WorkDir::new(&format!("fixture-{sim:?}-bad")).unwrap();
    let bad = write(&wd2, &v);
    let rep = b.run(&bad).unwrap();
    assert_eq!(
        rep.outcome,
        SimOutcome::Mismatch(Mismatch {
            cycle: 12_345,
            port: "s".into(),
            expected: format!("{wrong_s:08x}"),
            got: format!("{:08x}", outs_s(12_345)),
        }),
        "{sim:?}"
    );
    assert!(rep
        .expect_pass()
        .unwrap_err()
        .to_string()
        .contains("MISMATCH cycle=12345 port=s"));
}

/// The model's value of `s` at `cycle` (regenerated independently).
fn outs_s(cycle: usize) -> u32 {
    model_vectors(7, cycle as u64 + 1, 1).row(cycle).unwrap().1[2]
}

// ───────────────────────────── simulation ─────────────────────────────

#[test]
fn icarus_passes_and_catches_wrong_expectation() {
    pass_then_catch(Sim::Icarus);
}

#[test]
fn verilator_passes_and_catches_wrong_expectation() {
    pass_then_catch(Sim::Verilator);
}

#[test]
fn ghdl_passes_and_catches_wrong_expectation() {
    pass_then_catch(Sim::Ghdl);
}

/// A mutated design (counter step 2 instead of 1, edited into the text) is
/// caught by the vectors at the first cycle where a step-2 model differs.
#[test]
fn vectors_catch_mutated_counter() {
    let wd = WorkDir::new("fixture-mutant-sim").unwrap();
    let src = std::fs::read_to_string(fixture::dir().join("counter.v")).unwrap();
    let mutated = src.replace("count + 8'd1", "count + 8'd2");
    assert_ne!(src, mutated, "mutation site present");
    let mutant = wd.write("counter.v", &mutated).unwrap();
    let files = vec![
        mutant,
        fixture::dir().join("adder.v"),
        fixture::dir().join("fixture_top.v"),
    ];
    let good = model_vectors(11, 4_000, 1);
    let bad = model_vectors(11, 4_000, 2);
    let first = (0..good.len())
        .find(|&c| good.row(c).unwrap().1[..2] != bad.row(c).unwrap().1[..2])
        .unwrap();
    let (_, good_o) = good.row(first).unwrap();
    let (_, bad_o) = bad.row(first).unwrap();
    let port = if good_o[0] != bad_o[0] { "q" } else { "wrap" };
    let vf = write(&wd, &good);
    let rep = run_icarus(&files, &fixture::design().unwrap(), &vf).unwrap();
    match rep.outcome {
        SimOutcome::Mismatch(m) => {
            assert_eq!((m.cycle, m.port.as_str()), (first as u64, port));
            assert_eq!(
                m.got_value(),
                Some(if port == "q" { bad_o[0] } else { bad_o[1] } as u64)
            );
        }
        other => panic!("mutant not caught: {other:?}"),
    }
}

/// A vector file whose line count differs from the bench's count of checked
/// cycles cannot pass: a malformed (short) line is an error, not a pass.
#[test]
fn malformed_vector_line_is_an_error() {
    let wd = WorkDir::new("fixture-malformed").unwrap();
    let v = model_vectors(3, 100, 1);
    let vf = write(&wd, &v);
    let mut text = std::fs::read_to_string(&vf.path).unwrap();
    text.push_str("0 1 00000000\n");
    std::fs::write(&vf.path, text).unwrap();
    let d = fixture::design().unwrap();
    let vf = VectorFile { cycles: 101, ..vf };
    let e = run_icarus(&fixture::verilog(), &d, &vf).unwrap_err();
    assert!(
        e.to_string()
            .contains("JCSERVO_TB_ERROR bad vector line 101"),
        "{e}"
    );
    let e = run_ghdl(&fixture::vhdl(), &d, VhdlPortStyle::default(), &vf).unwrap_err();
    assert!(
        e.to_string()
            .contains("JCSERVO_TB_ERROR bad vector line 101"),
        "{e}"
    );
    let e = run_verilator(&fixture::verilog(), &d, &vf).unwrap_err();
    assert!(
        e.to_string()
            .contains("JCSERVO_TB_ERROR bad vector line 101"),
        "{e}"
    );
}

// ───────────────────────────── lint ─────────────────────────────

#[test]
fn fixtures_lint_clean() {
    lint_verilator(&fixture::verilog(), "fixture_top").unwrap();
    lint_yosys(&fixture::verilog(), "fixture_top").unwrap();
    lint_ghdl(&fixture::vhdl(), "fixture_top").unwrap();
}

#[test]
fn lint_catches_latch() {
    let latchy = vec![fixture::dir().join("latchy.v")];
    let e = lint_yosys(&latchy, "latchy").unwrap_err();
    assert!(matches!(e, FlowError::Lint { .. }), "{e}");
    assert!(e.to_string().contains("proc_dlatch"), "{e}");
    let e = lint_verilator(&latchy, "latchy").unwrap_err();
    assert!(e.to_string().contains("LATCH"), "{e}");
}

#[test]
fn lint_catches_undriven_output() {
    let wd = WorkDir::new("fixture-undriven").unwrap();
    let src = std::fs::read_to_string(fixture::dir().join("counter.v")).unwrap();
    let f = wd
        .write(
            "counter.v",
            &src.replace("    assign wrap = en & (count == 8'd255);\n", ""),
        )
        .unwrap();
    let e = lint_yosys(std::slice::from_ref(&f), "counter").unwrap_err();
    assert!(
        e.to_string().to_lowercase().contains("undriven") || e.to_string().contains("check"),
        "{e}"
    );
    assert!(lint_verilator(&[f], "counter").is_err());
}

/// The Yosys lint rejects what the project never writes: an asynchronous
/// reset (the resets are synchronous) and any Yosys warning (here a literal
/// that does not fit its width), not only `check -assert` findings.
#[test]
fn lint_catches_async_reset_and_yosys_warning() {
    let wd = WorkDir::new("fixture-yosys-strict").unwrap();
    let af = wd
        .write(
            "af.v",
            "module af(input wire clk, input wire rst, input wire d, output reg q);\n\
             always @(posedge clk or posedge rst) if (rst) q <= 1'b0; else q <= d;\nendmodule\n",
        )
        .unwrap();
    let e = lint_yosys(&[af], "af").unwrap_err().to_string();
    assert!(e.contains("$adff"), "{e}");
    let wl = wd
        .write(
            "wl.v",
            "module wl(input wire [3:0] d, output wire [3:0] q);\n\
             assign q = d + 4'd20;\nendmodule\n",
        )
        .unwrap();
    let e = lint_yosys(&[wl], "wl").unwrap_err().to_string();
    assert!(e.contains("Literal has a width of 4 bit"), "{e}");
}

// ───────────────────────────── formal ─────────────────────────────

#[test]
fn formal_proves_fixture_languages_equivalent() {
    let r = prove_equivalent(&fixture::verilog(), &fixture::vhdl(), "fixture_top").unwrap();
    println!("{r}");
}

#[test]
fn formal_catches_off_by_one_constant() {
    let wd = WorkDir::new("fixture-mutant-formal").unwrap();
    let src = std::fs::read_to_string(fixture::dir().join("counter.v")).unwrap();
    let m = wd
        .write(
            "counter.v",
            &src.replace("count == 8'd255", "count == 8'd254"),
        )
        .unwrap();
    let files = vec![
        m,
        fixture::dir().join("adder.v"),
        fixture::dir().join("fixture_top.v"),
    ];
    let e = prove_equivalent(&files, &fixture::vhdl(), "fixture_top").unwrap_err();
    assert!(matches!(e, FlowError::NotEquivalent { .. }), "{e}");
}

#[test]
fn formal_catches_wrong_width() {
    let wd = WorkDir::new("fixture-mutant-width").unwrap();
    let src = std::fs::read_to_string(fixture::dir().join("adder.v")).unwrap();
    // off-by-one width: the sum output loses its top bit
    let m = wd
        .write(
            "adder.v",
            &src.replace("assign s = sum_r[31:0];", "assign s = {1'b0, sum_r[30:0]};"),
        )
        .unwrap();
    let files = vec![
        fixture::dir().join("counter.v"),
        m,
        fixture::dir().join("fixture_top.v"),
    ];
    let e = prove_equivalent(&files, &fixture::vhdl(), "fixture_top").unwrap_err();
    assert!(matches!(e, FlowError::NotEquivalent { .. }), "{e}");
}

// ───────────────────────────── synthesis ─────────────────────────────

/// The fixture has 8 + 33 = 41 flip-flops by construction; synthesis must
/// keep all of them and nextpnr must report an Fmax.
#[test]
fn synth_counts_fixture_flip_flops() {
    let r = flow::synth_report(&fixture::verilog(), "fixture_top").unwrap();
    println!("{r}");
    assert_eq!(r.ice40_ffs, 41, "{r}");
    assert_eq!(r.xilinx_ffs, 41, "{r}");
    assert!(
        r.ice40_luts > 0 && r.ice40_carry > 0 && r.fmax_mhz > 0.0,
        "{r}"
    );
    assert_eq!(r.ice40_ram, 0);
}

/// Three nextpnr seeds on the fixture: one run per seed in seed order, the
/// design's Fmax is the worst seed's, min ≤ median ≤ max, and the report
/// prints the spread and every seed (Fmax is printed, not asserted).
#[test]
fn synth_seeds_report_min_median_max() {
    let r = flow::synth_report_seeds(&fixture::verilog(), "fixture_top", 3).unwrap();
    println!("{r}");
    let seeds: Vec<u32> = r.seeds.iter().map(|s| s.seed).collect();
    assert_eq!(seeds, vec![1, 2, 3]);
    let (lo, med, hi) = r.fmax_spread().unwrap();
    let worst = r
        .seeds
        .iter()
        .map(|s| s.fmax_mhz)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(r.fmax_mhz, worst);
    assert_eq!(lo, worst);
    assert!(lo <= med && med <= hi, "{r}");
    let text = r.to_string();
    assert!(text.contains("Fmax over seeds 1..3    min "), "{text}");
    for k in 1..=3 {
        assert!(text.contains(&format!("      seed  {k}  ")), "{text}");
    }
}

/// The seed count is validated before any tool runs, with the exact message.
#[test]
fn synth_seeds_argument_is_checked() {
    use jcservo_hdl::flow::pnr::{check_seeds, MAX_SEEDS};
    for bad in [0, MAX_SEEDS + 1] {
        let e = flow::synth_report_seeds(&fixture::verilog(), "fixture_top", bad).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("invalid argument `seeds`: must be between 1 and 32 (got {bad})")
        );
    }
    assert!(check_seeds(1).is_ok() && check_seeds(32).is_ok());
}

/// Median of an even count is the mean of the middle two (hand-computed).
#[test]
fn seed_spread_statistics() {
    use jcservo_hdl::flow::pnr::min_median_max;
    assert_eq!(min_median_max(&[]), None);
    assert_eq!(min_median_max(&[5.0]), Some((5.0, 5.0, 5.0)));
    assert_eq!(
        min_median_max(&[130.0, 110.0, 120.0]),
        Some((110.0, 120.0, 130.0))
    );
    assert_eq!(min_median_max(&[4.0, 1.0, 3.0, 2.0]), Some((1.0, 2.5, 4.0)));
    let log = "Info: Device utilisation:\nInfo: \t         ICESTORM_LC:  2529/ 7680    32%\n";
    assert_eq!(jcservo_hdl::flow::pnr::parse_lcs(log), Some((2529, 7680)));
    assert_eq!(jcservo_hdl::flow::pnr::parse_lcs("nothing"), None);
}

// ───────────────────────────── vectors and errors ─────────────────────────────

#[test]
fn vector_file_format_is_exact() {
    let wd = WorkDir::new("fixture-format").unwrap();
    let ins = ports(&[("rst", 1), ("x", 5), ("d", 32)]).unwrap();
    let outs = ports(&[("y", 8), ("z", 13)]).unwrap();
    let mut w = VectorWriter::create(&wd.path().join("v.hex"), &ins, &outs).unwrap();
    w.push(&[1, 0x1f, 0xdead_beef], &[0x3f, 0x1abc]).unwrap();
    w.push(&[0, 0, 0], &[0, 0]).unwrap();
    let f = w.finish().unwrap();
    assert_eq!(f.cycles, 2);
    let text = std::fs::read_to_string(&f.path).unwrap();
    // widths 1,5,32,8,13 → 1,2,8,2,4 hex digits
    assert_eq!(text, "1 1f deadbeef 3f 1abc\n0 00 00000000 00 0000\n");
    let mut rows = Vec::new();
    f.for_each_row(|c, i, o| rows.push((c, i.to_vec(), o.to_vec())))
        .unwrap();
    assert_eq!(rows[0], (0, vec![1, 0x1f, 0xdead_beef], vec![0x3f, 0x1abc]));
    assert_eq!(rows[1], (1, vec![0, 0, 0], vec![0, 0]));
}

#[test]
fn packed_vectors_round_trip_across_word_boundaries() {
    // 1 + 32 + 32 + 8 + 1 + 32 + 1 = 107 bits: columns straddle u64 words.
    let v = model_vectors(5, 500, 1);
    let mut m = Model::new();
    let mut rng = Rng::new(5);
    for c in 0..500u64 {
        let i = fixture::stimulus(&mut rng, c);
        let o = m.step(&i);
        assert_eq!(
            v.row(c as usize).unwrap(),
            (i.to_vec(), o.to_vec()),
            "cycle {c}"
        );
    }
    assert_eq!(v.len(), 500);
    assert!(v.row(500).is_none());
}

#[test]
fn bad_ports_and_values_are_clear_errors() {
    let e = Port::new("wide", 33).unwrap_err().to_string();
    assert!(e.contains("port `wide`") && e.contains("1..=32"), "{e}");
    let e = Port::new("none", 0).unwrap_err().to_string();
    assert!(e.contains("width 0 out of range 1..=32"), "{e}");
    let e = Port::new("a$b", 1).unwrap_err().to_string();
    assert!(e.contains("not a plain identifier"), "{e}");
    let mut v = Vectors::new(&fixture::inputs(), &fixture::outputs()).unwrap();
    let e = v
        .push(&[2, 0, 0, 0], &[0, 0, 0, 0])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("port `rst`") && e.contains("does not fit in 1 bits"),
        "{e}"
    );
    let e = v.push(&[0, 0, 0], &[0, 0, 0, 0]).unwrap_err().to_string();
    assert!(e.contains("3 values for 4 ports"), "{e}");
    let e = jcservo_hdl::flow::tb::DesignPorts::new(
        "t",
        "clk",
        ports(&[("A", 1)]).unwrap(),
        ports(&[("a", 1)]).unwrap(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("duplicate port name"), "{e}");
}

#[test]
fn missing_tool_is_an_error_not_a_skip() {
    let e = flow::require_tool("jcservo-no-such-simulator").unwrap_err();
    assert!(matches!(e, FlowError::ToolMissing { .. }));
    assert!(
        e.to_string()
            .contains("`jcservo-no-such-simulator` not found on PATH"),
        "{e}"
    );
}

/// Parsers of tool output, on hand-written excerpts in the tools' formats:
/// the *last* timing report counts (nextpnr prints a pre-route estimate
/// first), the smallest clock wins, stat counts come from the last module.
#[test]
fn synthesis_log_parsers() {
    use jcservo_hdl::flow::pnr::{parse_critical_path, parse_fmax};
    use jcservo_hdl::flow::synth::parse_stat;
    let log = "Info: Max frequency for clock 'clk$glb': 150.00 MHz (PASS at 90.00 MHz)\n\
               Info: Routing..\n\
               Info: Critical path report for clock 'clk$glb' (posedge -> posedge):\n\
               Info:  0.5  0.5  Source u_a.cnt_q_SB_DFF_Q_DFFLC.O\n\
               Info:  0.5 10.1  Setup u_b.sum_q_SB_DFFESR_Q_DFFLC.I0\n\
               Info: 4.0 ns logic, 6.1 ns routing\n\
               Info: Critical path report for cross-domain path 'posedge clk' -> '<async>':\n\
               Info:  0.5  0.5  Source u_z.x_SB_LUT4_O_LC.O\n\
               Info: 1.0 ns logic, 2.0 ns routing\n\
               Info: Max frequency for clock 'clk$glb': 99.01 MHz (PASS at 90.00 MHz)\n\
               Info: Max frequency for clock 'slow': 95.50 MHz (PASS at 90.00 MHz)\n\
               Info:\n";
    assert_eq!(parse_fmax(log), Some(95.5));
    assert_eq!(parse_fmax("no timing here"), None);
    assert_eq!(
        parse_critical_path(log),
        Some((
            "u_a.cnt_q".into(),
            "u_b.sum_q".into(),
            "4.0 ns logic, 6.1 ns routing".into()
        ))
    );
    let stat = "=== sub ===\n   Number of cells: 3\n     SB_LUT4 3\n\n=== top ===\n\n   Number of cells:  9\n     SB_CARRY 2\n     SB_DFFESR 4\n     SB_DFF 1\n     SB_LUT4 2\n";
    let c = parse_stat(stat);
    assert_eq!(c.get("SB_LUT4"), Some(&2));
    assert_eq!(c.get("SB_DFFESR"), Some(&4));
    assert_eq!(c.len(), 4);
}
