//! The 32-bit `now` / EDGE_TIME / TICK_TIME wrap at core level:
//! model ≡ rust-hdl on every output, every cycle, across many wraps.
//!
//! Reaching 2³² cycles is out of reach, so both cores' `now` register is
//! forced (`force_now`) to 2³² − L every [`force_every`] cycles, L random
//! in 1..4 sample periods, under the full random stimulus (encoder motion,
//! EMIF traffic and abuse, M and M/T, resets). From the model's internals
//! the test counts what crossed the wrap without a reset in between: `now`
//! itself, counted edges (EDGE_TIME), ticks (TICK_TIME), and M/T velocity
//! windows whose edges straddle it; each must occur many times.
//!
//! The emitted HDL crosses the wrap too
//! ([`now_wrap_replays_on_icarus_verilator_and_ghdl`]): the same forces
//! edited into the encoder of both languages as simulation-only logic,
//! replayed against the model's vectors on all three simulators (a force
//! one count off fails at the first TICK_TIME read after it).

use jcservo_hdl::emit::{Emitted, Lang};
use jcservo_hdl::flow::core_io::CoreVectorWriter;
use jcservo_hdl::flow::{emitted, Bench, SimOutcome, VhdlPortStyle, WorkDir};
use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_tests::core_io::{emit_core, stim_config, write_core};
use jcservo_tests::stimulus::Stimulus;
use jcservo_tests::twins::Twins;
use jcservo_tests::Rng;

/// Cycles between two forces: at least 5 000 and 5 sample periods (the
/// force leads the wrap by up to 4).
fn force_every(cfg: &CoreConfig) -> usize {
    5_000.max(5 * cfg.sample_div as usize)
}

/// [now wraps, EDGE_TIME wraps, TICK_TIME wraps, M/T ticks straddling the wrap].
fn run(cfg: &CoreConfig, seed: u64, cycles: usize) -> Result<[u32; 4], String> {
    let mut t = Twins::new(cfg)?;
    let mut rng = Rng::new(seed ^ 0x5752_4150);
    let s_div = u64::from(cfg.sample_div);
    let mut seen = [0u32; 4];
    let (mut prev_now, mut prev_edge, mut prev_tick) = (0u32, 0u32, 0u32);
    let mut prev_snap_edge = 0u32;
    let mut wrapped_since_rst = false;
    for (c, i) in Stimulus::new(seed, stim_config(cfg))
        .take(cycles)
        .enumerate()
    {
        if c > 0 && c % force_every(cfg) == 0 {
            let lead = 1 + rng.below(4 * s_div) as u32;
            t.force_now(0u32.wrapping_sub(lead));
        }
        t.step(&i).map_err(|(port, a, b)| {
            format!("seed {seed}: cycle {c}: port {port}: model {a:#x}, rust-hdl {b:#x}")
        })?;
        let p = t.model.probe();
        let (now, edge, snap) = (p.encoder.now, p.encoder.edge_time, &p.sampler);
        if i.rst {
            wrapped_since_rst = false;
        } else {
            if prev_now == u32::MAX && now == 0 {
                seen[0] += 1;
                wrapped_since_rst = true;
            }
            if edge != prev_edge && edge < prev_edge && prev_edge > u32::MAX / 2 {
                seen[1] += 1;
            }
            if snap.tick {
                if snap.snap_tick_time < prev_tick && prev_tick > u32::MAX / 2 {
                    seen[2] += 1;
                }
                // an M/T reading whose interval straddles 2^32: edge to
                // edge (EDGE_TIME_k - EDGE_TIME_k-1) or edge to tick
                let big = |x: u32| x > u32::MAX / 2;
                let straddles = (big(prev_snap_edge) && !big(snap.snap_edge_time))
                    || (big(snap.snap_edge_time) && !big(snap.snap_tick_time));
                if wrapped_since_rst && p.regs.vel_mode && straddles {
                    seen[3] += 1;
                }
                prev_snap_edge = snap.snap_edge_time;
                prev_tick = snap.snap_tick_time;
            }
        }
        (prev_now, prev_edge) = (now, edge);
    }
    Ok(seen)
}

fn small_cfg() -> CoreConfig {
    CoreConfig {
        sample_div: 256,
        standstill_periods: 32,
        irq_cycles: 8,
        ..CoreConfig::default()
    }
}

#[test]
fn now_edge_and_tick_time_wrap_equal_in_model_and_rust_hdl() {
    // (config, seed, cycles, at least [EDGE_TIME, TICK_TIME, M/T] crossings);
    // the minimum crossings, and `now` wrapping at ≥ half the forces, are
    // the guard of the run lengths: each run must still cross the wrap
    // that often
    let runs = [
        (small_cfg(), 11, 150_000, [10, 10, 5]),
        (CoreConfig::default(), 12, 300_000, [3, 3, 1]),
    ];
    // the two runs are independent: one thread each
    let seen: Vec<_> = std::thread::scope(|s| {
        let h: Vec<_> = runs
            .iter()
            .map(|(cfg, seed, cycles, _)| s.spawn(move || run(cfg, *seed, *cycles)))
            .collect();
        h.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for ((cfg, _, cycles, min), seen) in runs.into_iter().zip(seen) {
        let seen = seen.unwrap();
        eprintln!(
            "sample_div {}: [now, EDGE_TIME, TICK_TIME, M/T straddling] wraps {seen:?}",
            cfg.sample_div
        );
        let forces = (cycles / force_every(&cfg)) as u32;
        assert!(
            seen[0] >= forces / 2,
            "now wrapped {} times of {forces} forces",
            seen[0]
        );
        for ((n, m), what) in
            seen[1..]
                .iter()
                .zip(min)
                .zip(["EDGE_TIME", "TICK_TIME", "M/T windows"])
        {
            assert!(*n >= m, "{what} across the wrap: {n} < {m}");
        }
    }
}

/// `files`' encoder module (`*_encoder`) with the forces: the `now`
/// register loads the forced value at the rising edge that ends the cycle
/// before the forced one (so the forced cycle shows it, as after the
/// model's `force_now`), counted by a simulation-only cycle counter.
/// Verilog and VHDL, the same edit.
fn with_forces(e: &mut Emitted, forces: &[(usize, u32)]) {
    let f = e
        .files
        .iter_mut()
        .find(|f| f.module.ends_with("_encoder"))
        .expect("the encoder module");
    let t = &mut f.contents;
    let load = "now_r_q <= now_r_d;";
    assert_eq!(t.matches(load).count(), 1, "one `{load}` in {}", f.module);
    // the declarations go before the clocked block (Verilog) or the
    // architecture's `begin` (VHDL); the cycle counter counts every edge,
    // in reset too
    let (decl, edge, count) = match e.lang {
        Lang::Verilog => {
            let arms: String = forces
                .iter()
                .map(|(c, n)| format!("            {}: force_now_d = 32'h{n:08x};\n", c - 1))
                .collect();
            (
                format!(
                    "    // test force (tests/tests/core_wrap.rs), simulation only\n    integer force_cycle = 0;\n    \
                     function [31:0] force_now_d;\n        input integer c;\n        input [31:0] d;\n    begin\n        \
                     case (c)\n{arms}            default: force_now_d = d;\n        endcase\n    end\n    endfunction\n\n"
                ),
                "    always @(posedge clock) begin\n",
                "        force_cycle <= force_cycle + 1;\n",
            )
        }
        Lang::Vhdl => {
            let arms: String = forces
                .iter()
                .map(|(c, n)| {
                    format!(
                        "            when {} => return unsigned'(32x\"{n:08x}\");\n",
                        c - 1
                    )
                })
                .collect();
            (
                format!(
                    "    -- test force (tests/tests/core_wrap.rs), simulation only\n    signal force_cycle : natural := 0;\n    \
                     function force_now_d(c : natural; d : unsigned(31 downto 0)) return unsigned is\n    begin\n        \
                     case c is\n{arms}            when others => return d;\n        end case;\n    end function;\n"
                ),
                "        if rising_edge(clock) then\n",
                "            force_cycle <= force_cycle + 1;\n",
            )
        }
    };
    *t = t.replace(load, "now_r_q <= force_now_d(force_cycle, now_r_d);");
    assert_eq!(
        t.matches(edge).count(),
        1,
        "one clocked block in {}",
        f.module
    );
    let at = t.find(edge).unwrap() + edge.len();
    t.insert_str(at, count);
    let at = match e.lang {
        Lang::Verilog => t.find(edge).unwrap(),
        // the architecture's declarative part ends at its first `begin` line
        Lang::Vhdl => t
            .find("architecture ")
            .and_then(|a| t[a..].find("begin\n").map(|k| a + k))
            .expect("the architecture"),
    };
    t.insert_str(at, &decl);
}

/// The emitted HDL across the wrap on Icarus, Verilator (Verilog) and GHDL
/// (VHDL): the same forces edited into the encoder ([`with_forces`]),
/// against the model's recorded vectors with those forces.
#[test]
fn now_wrap_replays_on_icarus_verilator_and_ghdl() {
    let cfg = small_cfg();
    let cycles = 60_000usize;
    let mut rng = Rng::new(21);
    let every = force_every(&cfg);
    let forces: Vec<(usize, u32)> = (1..cycles / every)
        .map(|k| (k * every, 0u32.wrapping_sub(1 + rng.below(4 * 256) as u32)))
        .collect();
    let (mut v, mut x) = emit_core(&cfg).unwrap();
    let d = emitted::design_ports(&v).unwrap();
    with_forces(&mut v, &forces);
    with_forces(&mut x, &forces);
    let wd = WorkDir::new("core-wrap-hdl").unwrap();
    let (vf, xf) = write_core(&v, &x, wd.path()).unwrap();
    let mut w = CoreVectorWriter::create(&wd.path().join("wrap.hex"), &d).unwrap();
    let mut m = JcservoCore::new(&cfg).unwrap();
    let mut wraps = 0;
    let mut prev_now = 0u32;
    let mut next = forces.iter().peekable();
    for (c, i) in Stimulus::new(21, stim_config(&cfg))
        .take(cycles)
        .enumerate()
    {
        if let Some(&(_, n)) = next.next_if(|(fc, _)| *fc == c) {
            m.force_now(n);
        }
        let o = m.step(&i);
        let now = m.probe().encoder.now;
        wraps += (!i.rst && prev_now == u32::MAX && now == 0) as u32;
        prev_now = now;
        w.push(&i, &o).unwrap();
    }
    let vec = w.finish().unwrap();
    assert!(
        wraps as usize >= forces.len() / 2,
        "{wraps} wraps of {}",
        forces.len()
    );
    let benches = [
        Bench::icarus(&vf, &d),
        Bench::verilator(&vf, &d),
        Bench::ghdl(&xf, &d, VhdlPortStyle::default()),
    ];
    let reports: Vec<_> = std::thread::scope(|s| {
        let h: Vec<_> = benches
            .into_iter()
            .map(|b| s.spawn(|| b.unwrap().run(&vec).unwrap()))
            .collect();
        h.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for r in reports {
        eprintln!(
            "{}: {:?}, {wraps} wraps of {} forces",
            r.simulator,
            r.outcome,
            forces.len()
        );
        assert_eq!(
            r.outcome,
            SimOutcome::Pass {
                cycles: cycles as u64
            },
            "{}",
            r.simulator
        );
    }
}
