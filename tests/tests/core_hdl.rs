//! The emitted HDL proven for the whole core: the model's I/O under long stimulus
//! (`jcservo_tests::stimulus`) is replayed on the emitted core in Verilator
//! (2 million cycles), Icarus (Verilog) and GHDL (VHDL) (its first 500 000)
//! — all must pass every output on every cycle; the emitted core lints clean; the VHDL
//! is formally equivalent to the Verilog. Mutated cores: `core_mutants.rs`.

use jcservo_hdl::flow::{self, emitted, Bench, SimOutcome, VhdlPortStyle, WorkDir};
use jcservo_model::config::CoreConfig;
use jcservo_tests::core_io::{emit_core, record_core, write_core};
use std::time::Instant;

/// Vector length of the long run on Verilator: at least 2
/// million; the environment variable `JCSERVO_CORE_CYCLES` may set another
/// length for local experiments (a bad value fails the test with a clear
/// message).
fn long_cycles() -> u64 {
    match std::env::var("JCSERVO_CORE_CYCLES") {
        Ok(s) => match s.parse::<u64>() {
            Ok(n) if n > 0 => n,
            _ => panic!("JCSERVO_CORE_CYCLES=`{s}`: expected a positive integer"),
        },
        Err(_) => 2_000_000,
    }
}

/// The two event-driven simulators (Icarus ≈ 17 k, GHDL ≈ 14 k cycles/s on
/// the core with its LLVM back end, 5 k with mcode) replay the first 500 000 cycles of the same stimulus: every
/// stimulus feature (reset, EMIF traffic, encoder motion with glitches and
/// illegal transitions, DAC frames, faults) appears many times in them, and
/// the CI budget holds. Verilator replays the whole long run.
const SLOW_SIM_CYCLES: u64 = 500_000;

#[test]
fn core_long_vectors_pass_on_icarus_verilator_and_ghdl() {
    let cfg = CoreConfig::default();
    let (v, x) = emit_core(&cfg).unwrap();
    let d = emitted::design_ports(&v).unwrap();
    assert_eq!(
        d,
        emitted::design_ports(&x).unwrap(),
        "both languages have the same ports"
    );
    let wd = WorkDir::new("core-long").unwrap();
    let (vf, xf) = write_core(&v, &x, wd.path()).unwrap();
    let t0 = Instant::now();
    let cycles = long_cycles();
    let short = cycles.min(SLOW_SIM_CYCLES);
    let vec = record_core(&wd.path().join("core.hex"), &d, &cfg, cycles, 2026).unwrap();
    let vec_short = record_core(&wd.path().join("core_short.hex"), &d, &cfg, short, 2026).unwrap();
    println!(
        "recorded {} + {} cycles in {:.1} s",
        vec.cycles,
        vec_short.cycles,
        t0.elapsed().as_secs_f64()
    );
    assert_eq!((vec.cycles, vec_short.cycles), (cycles, short));
    let runs = [
        (Bench::icarus(&vf, &d).unwrap(), &vec_short, short),
        (Bench::verilator(&vf, &d).unwrap(), &vec, cycles),
        (
            Bench::ghdl(&xf, &d, VhdlPortStyle::default()).unwrap(),
            &vec_short,
            short,
        ),
    ];
    // the two cores run two simulators at a time
    let reports: Vec<_> = std::thread::scope(|s| {
        let h: Vec<_> = runs
            .iter()
            .map(|(b, v, n)| s.spawn(move || (b.run(v), *n)))
            .collect();
        h.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (r, n) in reports {
        let r = r.unwrap();
        println!(
            "{}: {:?} (build {:.1} s, run {:.1} s{})",
            r.simulator,
            r.outcome,
            r.build_seconds,
            r.run_seconds,
            r.loop_seconds
                .map_or(String::new(), |l| format!(", loop {l:.2} s"))
        );
        assert_eq!(r.outcome, SimOutcome::Pass { cycles: n }, "{}", r.simulator);
    }
}

#[test]
fn core_lints_clean() {
    let (v, x) = emit_core(&CoreConfig::default()).unwrap();
    let wd = WorkDir::new("core-lint").unwrap();
    let (vf, xf) = write_core(&v, &x, wd.path()).unwrap();
    flow::lint_verilator(&vf, &v.top).unwrap();
    flow::lint_yosys(&vf, &v.top).unwrap();
    flow::lint_ghdl(&xf, &x.top).unwrap();
}

#[test]
fn core_vhdl_formally_equals_verilog() {
    let (v, x) = emit_core(&CoreConfig::default()).unwrap();
    let wd = WorkDir::new("core-formal").unwrap();
    let (vf, xf) = write_core(&v, &x, wd.path()).unwrap();
    let r = flow::prove_equivalent(&vf, &xf, &v.top).unwrap();
    println!("{r}");
}

// The mutants (a dropped parenthesis, a wrong reset value, swapped A/B, an
// off-by-one sample divider) are in `core_mutants.rs`.
