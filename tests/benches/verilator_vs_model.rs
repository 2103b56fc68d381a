//! Verilator vs model: cycles per second on the same vectors, one run.
//!
//! Records `JCSERVO_BENCH_CYCLES` (default 2 000 000) cycles of the model
//! core under the long stimulus, then replays them
//!
//! - on the emitted core built with Verilator (`-O3`, generated C++ main;
//!   vectors pre-loaded, every output compared every cycle; the timed loop
//!   excludes loading), and
//! - on the model (`JcservoCore::step`; inputs pre-loaded, every output
//!   compared every cycle),
//!
//! and prints both rates side by side. Then the independent speed harness
//! (`speed/harness.cpp`: its own `-O3` C++ main driving the core's ports,
//! `JCSERVO_BENCH_HARNESS_CYCLES`, default 20 000 000, cycles) is built
//! against three Verilog sets:
//!
//! - the checked-in output of the generator at 65bde7a
//!   (`tests/fixtures/core_65bde7a/`, the fixed reference);
//! - the same design, 65bde7a's rust-hdl description
//!   (`tests/fixtures/design_65bde7a/`), emitted by today's generator: the
//!   two generators on the same logic, which must give the same checksum
//!   over every output of every cycle (the bench fails otherwise);
//! - today's design emitted by today's generator (the design has grown
//!   since 65bde7a: the safety contract, index, probe).
//!
//! All are built first and then run in turn three times (best run per row:
//! the machine is shared), side by side. Run: `cargo bench
//! -p jcservo-tests --bench verilator_vs_model`.

#[path = "../fixtures/design_65bde7a/mod.rs"]
mod design_65bde7a;
#[path = "speed/mod.rs"]
mod speed;

use jcservo_hdl::flow::core_io::core_in_of;
use jcservo_hdl::flow::{emitted, Bench, SimOutcome, WorkDir};
use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_tests::core_io::{emit_core, record_core, write_core};
use jcservo_tests::stimulus::{CoreStim, Stimulus};
use std::time::Instant;

fn main() {
    if let Err(e) = run() {
        eprintln!("verilator_vs_model: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let cycles: u64 = match std::env::var("JCSERVO_BENCH_CYCLES") {
        Ok(s) => s
            .parse()
            .map_err(|_| format!("JCSERVO_BENCH_CYCLES=`{s}`: expected a positive integer"))?,
        Err(_) => 2_000_000,
    };
    if cycles == 0 {
        return Err("JCSERVO_BENCH_CYCLES must be at least 1".into());
    }
    let cfg = CoreConfig::default();
    let seed = 2026;
    let (v, x) = emit_core(&cfg)?;
    let d = emitted::design_ports(&v)?;
    let wd = WorkDir::new("bench-verilator-vs-model")?;
    let (vf, _) = write_core(&v, &x, wd.path())?;
    let vec = record_core(&wd.path().join("core.hex"), &d, &cfg, cycles, seed)?;

    // ── Verilator
    let bench = Bench::verilator(&vf, &d)?;
    let r = bench.run(&vec)?;
    if r.outcome != (SimOutcome::Pass { cycles }) {
        return Err(format!("verilator did not pass: {:?}", r.outcome).into());
    }
    let v_loop = r.loop_seconds.ok_or("verilator loop time missing")?;

    // ── model, same vectors (inputs and expected outputs pre-loaded)
    let mut ins: Vec<CoreStim> = Vec::with_capacity(cycles as usize);
    let mut exp: Vec<u32> = Vec::with_capacity(cycles as usize * d.outputs.len());
    vec.for_each_row(|_, i, o| {
        let s = core_in_of(&d, i).expect("the emitted ports are the model's");
        ins.push(s);
        exp.extend_from_slice(o);
    })?;
    let names: Vec<&str> = d.outputs.iter().map(|p| p.name.as_str()).collect();
    let mut m = JcservoCore::new(&cfg)?;
    let t0 = Instant::now();
    for (c, s) in ins.iter().enumerate() {
        let o = m.step(s);
        let e = &exp[c * names.len()..(c + 1) * names.len()];
        for (k, n) in names.iter().enumerate() {
            if o.value(n) != Some(e[k]) {
                return Err(format!("model replay mismatch at cycle {c} port {n}").into());
            }
        }
    }
    let m_secs = t0.elapsed().as_secs_f64();
    // keep the stimulus generator's own cost visible too
    let t1 = Instant::now();
    let n = Stimulus::new(seed, jcservo_tests::core_io::stim_config(&cfg))
        .take(cycles as usize)
        .count();
    let g_secs = t1.elapsed().as_secs_f64();

    println!("verilator_vs_model: {cycles} cycles of jcservo_core, same vectors, every output checked every cycle");
    println!("  {:<28} {:>14} {:>10}", "engine", "cycles/s", "seconds");
    println!(
        "  {:<28} {:>14.0} {:>10.3}",
        "Verilator 5 (-O3, C++ main)",
        cycles as f64 / v_loop,
        v_loop
    );
    println!(
        "  {:<28} {:>14.0} {:>10.3}",
        "model (JcservoCore::step)",
        cycles as f64 / m_secs,
        m_secs
    );
    println!(
        "  {:<28} {:>14.0} {:>10.3}",
        "(stimulus generator only)",
        n as f64 / g_secs,
        g_secs
    );
    println!(
        "  Verilator build {:.1} s, vector load+run {:.1} s",
        r.build_seconds, r.run_seconds
    );
    harness_table(&vf, wd.path())
}

/// The independent harness on the 65bde7a reference, on the 65bde7a design
/// emitted today, on today's Verilog (and on `JCSERVO_BENCH_COMPARE`'s): all built first, then run in turn
/// three times, each row's best run kept (the machine is shared).
fn harness_table(
    today: &[std::path::PathBuf],
    dir: &std::path::Path,
) -> Result<(), Box<dyn std::error::Error>> {
    let cycles: u64 = match std::env::var("JCSERVO_BENCH_HARNESS_CYCLES") {
        Ok(s) => s.parse().map_err(|_| {
            format!("JCSERVO_BENCH_HARNESS_CYCLES=`{s}`: expected a positive integer")
        })?,
        Err(_) => 20_000_000,
    };
    let mut rows = vec![
        (
            "65bde7a design, its generator (fixture)".to_string(),
            speed::build(&dir.join("h65"), &speed::reference_files()?)?,
        ),
        (
            "65bde7a design, generator today".to_string(),
            speed::build(
                &dir.join("h65now"),
                &speed::same_design_today(&dir.join("v65now"))?,
            )?,
        ),
    ];
    // JCSERVO_BENCH_COMPARE=<dir with files.f>: one more row (e.g. another
    // generator version's `jcservo gen` output)
    if let Ok(d) = std::env::var("JCSERVO_BENCH_COMPARE") {
        let b = speed::build(&dir.join("hcmp"), &speed::files_in(d.as_ref())?)?;
        rows.push((d, b));
    }
    rows.push((
        "design today, generator today".to_string(),
        speed::build(&dir.join("hnow"), today)?,
    ));
    let mut best = vec![0.0f64; rows.len()];
    let mut sums = vec![String::new(); rows.len()];
    for _ in 0..3 {
        for (k, (_, b)) in rows.iter().enumerate() {
            let r = b.run(cycles)?;
            best[k] = best[k].max(r.rate);
            sums[k] = r.checksum;
        }
    }
    // the same design through both generators: the same outputs every cycle
    if sums[0] != sums[1] {
        return Err(format!(
            "the 65bde7a design's outputs differ between the generators: checksum {} (fixture) vs {} (today)",
            sums[0], sums[1]
        )
        .into());
    }
    println!(
        "independent Verilator -O3 harness, {cycles} cycles driving the core's ports (best of 3):"
    );
    println!(
        "  {:<42} {:>12} {:>14} {:>9}",
        "emitted Verilog", "M cycles/s", "instructions", "build s"
    );
    for ((name, b), r) in rows.iter().zip(&best) {
        println!(
            "  {:<42} {:>12.2} {:>14} {:>9.1}",
            name,
            r / 1e6,
            b.instructions,
            b.build_s
        );
    }
    println!("  (instructions: Verilator --stats, one evaluation's fast critical path)");
    println!(
        "  generator today / 65bde7a on the same design: {:.2}x (outputs identical, checksum {})",
        best[1] / best[0],
        sums[0]
    );
    let last = rows.len() - 1;
    println!(
        "  design today / 65bde7a fixture: {:.2}x (today's design has {:.2}x the 65bde7a design's instructions, same generator)",
        best[last] / best[0],
        rows[last].1.instructions as f64 / rows[1].1.instructions as f64
    );
    let mut rec =
        jcservo_testbench::bench_record::Record::new("jcservo-tests", "verilator_vs_model");
    for ((name, b), r) in rows.iter().zip(&best) {
        rec.row(serde_json::json!({
            "harness": "independent Verilator -O3, best of 3",
            "emitted_verilog": name,
            "cycles": cycles,
            "cycles_per_s": r,
            "verilator_instructions": b.instructions,
            "build_s": b.build_s,
        }));
    }
    rec.write()?;
    Ok(())
}
