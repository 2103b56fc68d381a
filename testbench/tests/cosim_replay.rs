//! HDL in the loop by replay (`cosim::replay`): the thesis loop (JCTOC,
//! k = 1024) co-simulated on the model for 2.2 ms — the reset, the
//! firmware's start-up frames, 24 sample periods, the start of the move —
//! recorded from cycle 0 with a [`Recorder`] next to a [`Waves`] (both in
//! one [`Hooks`]), then replayed on the emitted Verilog under Icarus and on
//! the emitted VHDL under GHDL.
//!
//! Ground truths, independent of the code under test:
//! * the simulator's own VCD, read with the `vcd` crate: the DUT's output
//!   ports in it, cycle by cycle, equal the recorded model outputs (a
//!   comparison done here, not by the bench); its clock has one rising edge
//!   per cycle; its `dsp_irq` and `dac_sync_n` rising edges are the rig's
//!   interrupt count and the DAC receiver's frame count;
//! * a mutated Verilog (a wrong reset value) fails, and the cycle and port
//!   the report names are the first difference found in the mutant's own
//!   VCD against the recording.
//!
//! A missing simulator fails the test with the Debian package to install.

use std::collections::HashMap;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use jcservo_hdl::emit::Lang;
use jcservo_hdl::flow::core_io::{core_header, emit_core};
use jcservo_hdl::flow::{flow_root, SimOutcome, Simulator, WorkDir};
use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_testbench::closed_loop::{LawConfig, LoopConfig};
use jcservo_testbench::cosim::config::CosimConfig;
use jcservo_testbench::cosim::motion::Motion;
use jcservo_testbench::cosim::replay::{
    core_design, replay, replay_emitted, RecordedWindow, Recorder, ReplayReport, GENERATOR,
};
use jcservo_testbench::cosim::run::{self, CosimStats};
use jcservo_testbench::cosim::waves::Waves;
use jcservo_testbench::cosim::world::{Hooks, World};
use jcservo_testbench::disturbance::Disturbance;
use vcd::{Command, IdCode, Value};

/// The co-simulated time, s.
const DURATION: f64 = 2.2e-3;

struct Recorded {
    rec: RecordedWindow,
    stats: CosimStats,
    /// The model's outputs, per cycle, in the design's output order.
    outs: Vec<Vec<u32>>,
}

fn cosim_cfg() -> CosimConfig {
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    lp.duration = DURATION;
    CosimConfig::new(lp)
}

/// The recorded window, made once per test binary.
fn recorded() -> &'static Recorded {
    static R: OnceLock<Recorded> = OnceLock::new();
    R.get_or_init(|| {
        let cfg = cosim_cfg();
        let dir = flow_root().join("cosim-replay");
        std::fs::create_dir_all(&dir).unwrap();
        let d = core_design(&cfg.core).unwrap();
        let rec = Recorder::new(&dir.join("cosim.hex"), &d, u64::MAX).unwrap();
        let clk = f64::from(cfg.core.clk_hz);
        let waves = Waves::new(&dir.join("cosim.vcd"), (0, u64::MAX), clk, true).unwrap();
        let hooks = Hooks(vec![Box::new(rec.clone()), Box::new(waves.clone())]);
        let core = JcservoCore::new(&cfg.core).unwrap();
        let (run, _) = run::run(&cfg, core, Some(Box::new(hooks)), &mut |_| {}).unwrap();
        let w = rec.finish().unwrap();
        let info = waves.finish().unwrap();
        assert_eq!(w.cycles(), run.stats.cycles, "the recorder saw every cycle");
        assert_eq!(info.cycles, run.stats.cycles, "so did the waves, beside it");
        assert_eq!(info.first_cycle, Some(0));
        let mut outs = Vec::with_capacity(w.cycles() as usize);
        w.vectors.for_each_row(|_, _, o| outs.push(o.to_vec())).unwrap();
        println!(
            "recorded {} cycles ({:.3} ms): {} interrupts, {} DAC frames ({} data, largest |code − 0x8000| {}), {} B of vectors",
            w.cycles(),
            w.cycles() as f64 / clk * 1e3,
            run.stats.irqs,
            run.stats.frames,
            run.stats.data_frames,
            run.stats.max_code_offset,
            std::fs::metadata(&w.vectors.path).unwrap().len()
        );
        Recorded {
            rec: w,
            stats: run.stats,
            outs,
        }
    })
}

/// What the test reads from a simulator's VCD.
struct SimWaves {
    /// Variables under the DUT's scope (all levels).
    dut_vars: usize,
    /// Scopes below the DUT (its sub-blocks).
    dut_subscopes: usize,
    /// Rising edges of the DUT's clock.
    clock_rises: u64,
    /// Per output port: rising edges (1-bit ports).
    rises: HashMap<String, u64>,
    /// First cycle and port (output order) where the DUT's outputs in the
    /// VCD differ from the recording, and the VCD's value.
    first_diff: Option<(u64, String, u64)>,
}

fn count(items: &[vcd::ScopeItem]) -> (usize, usize) {
    let (mut v, mut s) = (0, 0);
    for it in items {
        match it {
            vcd::ScopeItem::Var(_) => v += 1,
            vcd::ScopeItem::Scope(sc) => {
                let (a, b) = count(&sc.items);
                v += a;
                s += b + 1;
            }
            _ => {}
        }
    }
    (v, s)
}

fn bits(v: &vcd::Vector) -> Option<u64> {
    v.iter().try_fold(0u64, |acc, b| match b {
        Value::V0 => Some(acc << 1),
        Value::V1 => Some((acc << 1) | 1),
        _ => None,
    })
}

/// Streams `path`: the DUT's ports (`scope/dut/<port>`), compared per cycle
/// with the recording. Cycle n spans bench time [2n, 2n+2) ns; its outputs
/// are the values in effect at the end of time 2n ns (the bench compares at
/// 2n + 1 ns, before the rising edge of that instant).
fn read_sim_vcd(path: &Path, r: &Recorded) -> SimWaves {
    let mut p = vcd::Parser::new(BufReader::new(File::open(path).unwrap()));
    let h = p.parse_header().unwrap();
    let (n, unit) = h.timescale.expect("timescale");
    let per_ns = unit.divisor() as f64 / 1e9 / f64::from(n); // VCD ticks per ns
    assert!(per_ns >= 1.0, "timescale {n} {unit:?} is coarser than 1 ns");
    let tb = format!("tb_{}", r.rec.design.top);
    let dut = h
        .find_scope(&[tb.as_str(), "dut"])
        .unwrap_or_else(|| panic!("{}: no scope {tb}.dut", path.display()));
    let (dut_vars, dut_subscopes) = count(&dut.items);
    // Icarus writes `emif_ea [4:0]` (an index the parser splits off), GHDL
    // `emif_ea[4:0]` (part of the reference)
    let var = |name: &str| {
        dut.items
            .iter()
            .find_map(|it| match it {
                vcd::ScopeItem::Var(v)
                    if v.reference == name
                        || v.reference
                            .strip_prefix(name)
                            .is_some_and(|t| t.starts_with('[')) =>
                {
                    Some(v.code)
                }
                _ => None,
            })
            .unwrap_or_else(|| panic!("{}: no {tb}.dut.{name}", path.display()))
    };
    let clk = var(&r.rec.design.clock);
    let outs: Vec<(String, IdCode)> = r
        .rec
        .design
        .outputs
        .iter()
        .map(|o| (o.name.clone(), var(&o.name)))
        .collect();
    let mut cur: HashMap<IdCode, Option<u64>> = HashMap::new();
    let mut rises: HashMap<String, u64> = HashMap::new();
    let mut clock_rises = 0;
    let mut first_diff = None;
    let mut next_cycle = 0u64; // the next cycle whose outputs are checked
    let mut prev_t = 0u64;
    let cycles = r.outs.len() as u64;
    // cycle n's outputs are final once time passes 2n ns
    let mut check_upto = |t: u64, cur: &HashMap<IdCode, Option<u64>>, next: &mut u64| {
        while *next < cycles && ((2 * *next) as f64 * per_ns) < t as f64 {
            if first_diff.is_none() {
                for (k, (name, id)) in outs.iter().enumerate() {
                    let got = cur.get(id).copied().flatten();
                    if got != Some(u64::from(r.outs[*next as usize][k])) {
                        first_diff = Some((*next, name.clone(), got.unwrap_or(u64::MAX)));
                        break;
                    }
                }
            }
            *next += 1;
        }
    };
    for cmd in p {
        let (id, val) = match cmd.unwrap() {
            Command::Timestamp(t) => {
                check_upto(t, &cur, &mut next_cycle);
                prev_t = t;
                continue;
            }
            Command::ChangeScalar(id, v) => (
                id,
                match v {
                    Value::V0 => Some(0),
                    Value::V1 => Some(1),
                    _ => None,
                },
            ),
            Command::ChangeVector(id, v) => (id, bits(&v)),
            _ => continue,
        };
        let old = cur.insert(id, val).flatten();
        if prev_t > 0 && old == Some(0) && val == Some(1) {
            if id == clk {
                clock_rises += 1;
            }
            if let Some((name, _)) = outs.iter().find(|(_, c)| *c == id) {
                *rises.entry(name.clone()).or_default() += 1;
            }
        }
    }
    // the last cycle: the run ended (after its rising edge)
    check_upto(u64::MAX, &cur, &mut next_cycle);
    SimWaves {
        dut_vars,
        dut_subscopes,
        clock_rises,
        rises,
        first_diff,
    }
}

fn print(r: &ReplayReport) {
    println!(
        "{}: {:?}, {} of {} cycles checked, build {:.2} s, run {:.2} s, {:.0} cycles/s{}",
        r.simulator,
        r.outcome,
        r.checked,
        r.cycles,
        r.build_seconds,
        r.run_seconds,
        r.cycles_per_second,
        r.waves
            .as_ref()
            .map_or(String::new(), |w| format!(", waves {}", w.display()))
    );
}

/// The recording replayed bit-identical on `sim`, its own VCD read back.
fn passes_on(sim: Simulator, label: &str) {
    let r = recorded();
    let wd = WorkDir::new(label).unwrap();
    let rep = replay(&r.rec, sim, &CoreConfig::default(), wd.path(), true)
        .unwrap_or_else(|e| panic!("{sim}: {e}"));
    print(&rep);
    assert_eq!(
        rep.outcome,
        SimOutcome::Pass {
            cycles: r.rec.cycles()
        }
    );
    assert!(rep.passed() && rep.mismatch().is_none());
    assert_eq!(rep.checked, r.rec.cycles());
    let w = rep.waves.as_ref().expect("waves asked for");
    println!("{sim}: VCD {} B", std::fs::metadata(w).unwrap().len());
    let sw = read_sim_vcd(w, r);
    assert_eq!(
        sw.first_diff, None,
        "{sim}: the VCD's outputs = the model's"
    );
    assert_eq!(
        sw.clock_rises,
        r.rec.cycles(),
        "{sim}: one clock edge per cycle"
    );
    assert_eq!(sw.rises.get("dsp_irq").copied().unwrap_or(0), r.stats.irqs);
    assert_eq!(
        sw.rises.get("dac_sync_n").copied().unwrap_or(0),
        r.stats.frames,
        "{sim}: one SYNC rise per DAC frame the rig decoded"
    );
    let ports = 1 + r.rec.design.inputs.len() + r.rec.design.outputs.len();
    assert!(
        sw.dut_subscopes >= 5 && sw.dut_vars > 4 * ports,
        "{sim}: the VCD has the DUT's internals ({} vars in {} sub-scopes)",
        sw.dut_vars,
        sw.dut_subscopes
    );
    println!(
        "{sim}: {} variables under dut in {} sub-scopes",
        sw.dut_vars, sw.dut_subscopes
    );
}

#[test]
fn cosim_window_replays_bit_identical_on_icarus() {
    passes_on(Simulator::Icarus, "replay-icarus");
}

#[test]
fn cosim_window_replays_bit_identical_on_ghdl() {
    passes_on(Simulator::Ghdl, "replay-ghdl");
}

/// The register bank's reset load `oe_r_q <= 1'b0;` becomes `1'b1`: the
/// read-data enable's value under reset is 1 instead of 0, so the core
/// drives the data bus right after a reset edge.
fn wrong_reset_value(text: &str) -> Option<String> {
    let needle = "oe_r_q <= 1'b0;";
    let k = text.find(needle)?;
    Some(format!(
        "{}oe_r_q <= 1'b1;{}",
        &text[..k],
        &text[k + needle.len()..]
    ))
}

#[test]
fn mutated_verilog_fails_at_the_first_differing_cycle_and_port() {
    let r = recorded();
    let cfg = CoreConfig::default();
    let (mut v, _) = emit_core(&cfg, &core_header(GENERATOR, &cfg)).unwrap();
    let f = v
        .files
        .iter_mut()
        .find(|f| f.module.ends_with("_emif"))
        .expect("the register bank");
    f.contents = wrong_reset_value(&f.contents).expect("the reset assignment of oe_r");
    let wd = WorkDir::new("replay-mutant").unwrap();
    let rep = replay_emitted(&r.rec, Simulator::Icarus, &v, wd.path(), true).unwrap();
    print(&rep);
    assert!(!rep.passed());
    let m = rep.mismatch().expect("a mismatch").clone();
    // the bench's expectation is the recording's value
    let k = r
        .rec
        .design
        .outputs
        .iter()
        .position(|p| p.name == m.port)
        .unwrap();
    assert_eq!(
        m.expected_value(),
        Some(u64::from(r.outs[m.cycle as usize][k]))
    );
    assert_ne!(m.got_value(), m.expected_value());
    // the mutant's own VCD, compared here, parts from the model at the same place
    let sw = read_sim_vcd(rep.waves.as_ref().unwrap(), r);
    let (c, port, got) = sw.first_diff.expect("the mutant's VCD differs");
    assert_eq!((m.cycle, m.port.as_str()), (c, port.as_str()));
    assert_eq!(m.got_value(), Some(got));
    assert_eq!(rep.checked, m.cycle + 1);
    let kept = rep
        .kept_dir
        .as_ref()
        .expect("a failing bench keeps its directory");
    assert!(kept.join("tb.v").is_file());
    std::fs::remove_dir_all(kept).unwrap(); // expected evidence, not a failure
                                            // the reset edge ends cycle 0; the wrong value shows from cycle 1 on
    assert_eq!((m.cycle, m.port.as_str()), (1, "emif_ed_oe"));
}

#[test]
fn rejected_parameters_name_the_rule() {
    let r = recorded();
    let cfg = CoreConfig::default();
    let wd = WorkDir::new("replay-bad").unwrap();
    let e = replay(&r.rec, Simulator::Verilator, &cfg, wd.path(), false).unwrap_err();
    assert_eq!(
        e,
        "replay simulator must be Icarus (Verilog) or GHDL (VHDL); Verilator is the live \
         backend's (hdl::live)"
    );
    let (v, x) = emit_core(&cfg, &core_header(GENERATOR, &cfg)).unwrap();
    assert_eq!((v.lang, x.lang), (Lang::Verilog, Lang::Vhdl));
    let e = replay_emitted(&r.rec, Simulator::Ghdl, &v, wd.path(), false).unwrap_err();
    assert_eq!(
        e,
        "replay on ghdl needs the Vhdl design, got the Verilog one"
    );
    let mut other = r.rec.clone();
    other.design.outputs.pop();
    let e = replay_emitted(&other, Simulator::Icarus, &v, wd.path(), false).unwrap_err();
    assert_eq!(
        e,
        "replay: the recorded columns are not the ports of the emitted `jcservo_core` \
         (record with core_design of the same configuration)"
    );
    let d = core_design(&cfg).unwrap();
    let p: PathBuf = wd.path().join("x.hex");
    assert_eq!(
        Recorder::new(&p, &d, 0).unwrap_err(),
        "replay window end c1 must be >= 1 cycle (the window is [0, c1))"
    );
    let mut bad = d.clone();
    bad.outputs[0].name = "not_a_port".into();
    assert_eq!(
        Recorder::new(&p, &bad, 10).unwrap_err(),
        "port `not_a_port`: output unknown to the model's CoreOut (SPEC §2 names expected)"
    );
    let rec = Recorder::new(&p, &d, 10).unwrap();
    assert_eq!(
        rec.finish().unwrap_err(),
        "replay recorder saw no cycle (install it before the first step)"
    );
    assert_eq!(
        rec.finish().unwrap_err(),
        "replay recorder already finished"
    );
}

/// The window starts at the reset: a recorder installed after cycle 0 is
/// an error naming the cycle it expected and the one it saw; cycles from c1
/// on are not recorded.
#[test]
fn recorder_window_starts_at_cycle_zero_and_ends_at_c1() {
    let cfg = cosim_cfg();
    let clk = f64::from(cfg.core.clk_hz);
    let d = core_design(&cfg.core).unwrap();
    let wd = WorkDir::new("replay-window").unwrap();
    let world = || {
        let m = Motion::new(&cfg.lp.plant, &cfg.encoder, clk).unwrap();
        let core = JcservoCore::new(&cfg.core).unwrap();
        World::new(core, m, Disturbance::None, 5.5, 512, clk)
    };
    let mut w = world();
    let late = Recorder::new(&wd.path().join("late.hex"), &d, 100).unwrap();
    w.idle(1);
    w.set_hook(Some(Box::new(late.clone())));
    w.idle(5);
    assert_eq!(
        late.finish().unwrap_err(),
        "replay recorder: expected cycle 0, saw cycle 1 (the window starts at cycle 0, the \
         reset, and has no gaps: install the hook before the first step)"
    );
    let mut w = world();
    let rec = Recorder::new(&wd.path().join("c1.hex"), &d, 7).unwrap();
    w.set_hook(Some(Box::new(rec.clone())));
    w.idle(20);
    assert_eq!(rec.cycles(), 7);
    let win = rec.finish().unwrap();
    assert_eq!((win.cycles(), win.c1), (7, 7));
    let lines = std::fs::read_to_string(&win.vectors.path).unwrap();
    assert_eq!(lines.lines().count(), 7);
}
