//! HDL in the loop, by replay: the co-simulation runs on the model core
//! while a [`Recorder`] writes the core's per-cycle inputs and outputs of a
//! window starting at the reset (cycle 0) into a vector file; [`replay`]
//! then emits the core (as `jcservo gen` does), runs that window through
//! Icarus Verilog (the Verilog) or GHDL (the VHDL) with the self-checking
//! bench of `jcservo_hdl::flow`, and reports a pass or the first differing
//! cycle and port, optionally with the simulator's own waveform of every
//! HDL-internal signal.
//!
//! ```text
//!   cosim::run(model core) ──Tap──► Hooks ─┬─► Waves     (cosim.vcd: ports, model internals, loop)
//!                                          └─► Recorder  (cycles [0, c1) → core.hex)
//!                                                 │ finish → RecordedWindow
//!   CoreConfig ──emit_core──► Verilog | VHDL      ▼
//!                     └──────────► Bench::icarus | Bench::ghdl ── run(core.hex) ──► ReplayReport
//!                                   (waves: icarus.vcd | ghdl.vcd, the simulator's own)
//! ```
//!
//! # Why replay, not a live simulator
//! The loop's inputs to the core (encoder A/B from the plant, the EMIF
//! master's strobes from the firmware) depend on the core's outputs, so a
//! live HDL backend has to step the simulator cycle by cycle. Replay
//! instead takes the model's closed-loop I/O as the stimulus *and* the
//! expectation: while the HDL matches the model bit for bit, it would have
//! produced the same loop, so one pass proves the HDL closed the same loop;
//! the first mismatch is where the two loops would part.
//!
//! # Rules
//! * The window is `[0, c1)`: the recorder must see cycle 0 (the reset) and
//!   then every cycle in order; a missed cycle is an error at
//!   [`Recorder::finish`] naming it (a fast-forwarding World steps the
//!   window per cycle: [`CycleHook::next_needed`]). Cycles from `c1` on are ignored; a run
//!   that ends earlier gives a shorter window (its length is reported).
//! * Columns are the emitted top's ports ([`core_design`]); replay checks
//!   that the recorded columns are the emitted design's before it runs.
//! * Icarus runs Verilog, GHDL runs VHDL; Verilator is refused (it is the
//!   live backend's business, `hdl/src/live`). A missing simulator is an
//!   error naming its Debian package, never a skip.
//! * With `waves`, the simulator writes `<dir>/icarus.vcd` (every signal
//!   under the DUT, `$dumpvars(0, dut)`) or `<dir>/ghdl.vcd` (GHDL `--vcd=`,
//!   every signal of the bench, the DUT's internals under `dut`). Bench time:
//!   cycle n is [2n, 2n + 2) ns, rising edge at 2n + 1 ns.
//! * `cycles_per_second` is the cycles the simulator checked (up to and
//!   including a mismatch) over the wall time of the simulator run
//!   (start-up, vector reading and waveform writing included).

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use jcservo_hdl::emit::{Emitted, Lang};
use jcservo_hdl::flow::core_io::{core_header, emit_core, CoreVectorWriter};
use jcservo_hdl::flow::{
    emitted, Bench, DesignPorts, Mismatch, SimOutcome, Simulator, VectorFile, VhdlPortStyle,
};
use jcservo_model::config::CoreConfig;

use super::world::{CycleHook, Tap};

/// The generator named in the replayed HDL's header comments.
pub const GENERATOR: &str = concat!("jcservo-testbench ", env!("CARGO_PKG_VERSION"), " replay");

/// The bench interface of the emitted core for `cfg` (its columns are what
/// a [`Recorder`] writes).
pub fn core_design(cfg: &CoreConfig) -> Result<DesignPorts, String> {
    let (v, _) = emit_core(cfg, &core_header(GENERATOR, cfg))?;
    emitted::design_ports(&v).map_err(|e| e.to_string())
}

/// A recorded window: the vector file and where it lies.
#[derive(Debug, Clone)]
pub struct RecordedWindow {
    /// The vector file (cycle n of the run on line n).
    pub vectors: VectorFile,
    /// Its columns.
    pub design: DesignPorts,
    /// The window asked for: `[0, c1)`.
    pub c1: u64,
}

impl RecordedWindow {
    /// Cycles recorded (`min(c1, cycles run)`).
    pub fn cycles(&self) -> u64 {
        self.vectors.cycles
    }
}

struct Rec {
    w: CoreVectorWriter,
    design: DesignPorts,
    c1: u64,
    next: u64,
    err: Option<String>,
}

/// A [`CycleHook`] that streams the core's I/O of cycles `[0, c1)` into a
/// vector file. A handle: clones share one recording (install a clone in
/// the World, keep one to [`finish`](Recorder::finish)); after `finish`
/// every clone ignores further cycles.
#[derive(Clone)]
pub struct Recorder {
    inner: Rc<RefCell<Option<Rec>>>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.inner.borrow().as_ref() {
            Some(r) => f
                .debug_struct("Recorder")
                .field("c1", &r.c1)
                .field("next", &r.next)
                .finish(),
            None => f.write_str("Recorder(finished)"),
        }
    }
}

impl Recorder {
    /// Records into `path` (created or truncated) with `design`'s columns
    /// (see [`core_design`]); `c1 >= 1` is the end of the window.
    pub fn new(path: &Path, design: &DesignPorts, c1: u64) -> Result<Recorder, String> {
        if c1 == 0 {
            return Err("replay window end c1 must be >= 1 cycle (the window is [0, c1))".into());
        }
        let w = CoreVectorWriter::create(path, design).map_err(|e| e.to_string())?;
        Ok(Recorder {
            inner: Rc::new(RefCell::new(Some(Rec {
                w,
                design: design.clone(),
                c1,
                next: 0,
                err: None,
            }))),
        })
    }

    /// Cycles recorded so far (0 after `finish`).
    pub fn cycles(&self) -> u64 {
        self.inner.borrow().as_ref().map_or(0, |r| r.w.cycles())
    }

    /// Closes the file. Errors: a cycle missed or seen out of order, a
    /// value that did not fit its port, an I/O error, nothing recorded, or
    /// `finish` called twice.
    pub fn finish(&self) -> Result<RecordedWindow, String> {
        let r = self
            .inner
            .borrow_mut()
            .take()
            .ok_or("replay recorder already finished")?;
        if let Some(e) = r.err {
            return Err(e);
        }
        if r.next == 0 {
            return Err("replay recorder saw no cycle (install it before the first step)".into());
        }
        let vectors = r.w.finish().map_err(|e| e.to_string())?;
        Ok(RecordedWindow {
            vectors,
            design: r.design,
            c1: r.c1,
        })
    }
}

impl CycleHook for Recorder {
    fn cycle(&mut self, tap: Tap<'_>) {
        let mut g = self.inner.borrow_mut();
        let Some(r) = g.as_mut() else { return };
        if r.err.is_some() || tap.cycle >= r.c1 {
            return;
        }
        if tap.cycle != r.next {
            r.err = Some(format!(
                "replay recorder: expected cycle {}, saw cycle {} (the window starts at cycle 0, \
                 the reset, and has no gaps: install the hook before the first step)",
                r.next, tap.cycle
            ));
            return;
        }
        if let Err(e) = r.w.push(tap.i, tap.o) {
            r.err = Some(format!("replay recorder, cycle {}: {e}", tap.cycle));
            return;
        }
        r.next += 1;
    }

    /// Every cycle of `[0, c1)` (none after [`Recorder::finish`]).
    fn next_needed(&self, c: u64) -> u64 {
        match self.inner.borrow().as_ref() {
            Some(r) if c < r.c1 => c,
            _ => u64::MAX,
        }
    }
}

/// What a replay found.
#[derive(Debug, Clone)]
pub struct ReplayReport {
    /// Which simulator.
    pub simulator: Simulator,
    /// Pass, or the first mismatch (cycle, port, expected, got).
    pub outcome: SimOutcome,
    /// Cycles in the window.
    pub cycles: u64,
    /// Cycles the simulator checked (the window on a pass, through the
    /// mismatching cycle otherwise).
    pub checked: u64,
    /// Seconds compiling/elaborating.
    pub build_seconds: f64,
    /// Seconds of the simulator run.
    pub run_seconds: f64,
    /// `checked / run_seconds`.
    pub cycles_per_second: f64,
    /// The simulator's own waveform (when asked for).
    pub waves: Option<PathBuf>,
    /// The HDL files simulated, compile order.
    pub hdl: Vec<PathBuf>,
    /// The bench's work directory, kept on a mismatch.
    pub kept_dir: Option<PathBuf>,
}

impl ReplayReport {
    /// True when every output matched on every cycle of the window.
    pub fn passed(&self) -> bool {
        matches!(self.outcome, SimOutcome::Pass { cycles } if cycles == self.cycles)
    }

    /// The first mismatch, if any.
    pub fn mismatch(&self) -> Option<&Mismatch> {
        match &self.outcome {
            SimOutcome::Mismatch(m) => Some(m),
            SimOutcome::Pass { .. } => None,
        }
    }
}

/// The language a replay simulator runs.
fn lang_of(sim: Simulator) -> Result<Lang, String> {
    match sim {
        Simulator::Icarus => Ok(Lang::Verilog),
        Simulator::Ghdl => Ok(Lang::Vhdl),
        Simulator::Verilator => Err(
            "replay simulator must be Icarus (Verilog) or GHDL (VHDL); Verilator is the live \
             backend's (hdl::live)"
                .into(),
        ),
    }
}

/// Emits the core for `cfg` (as `jcservo gen` does), writes the language
/// `sim` runs under `dir`, and replays `rec` on it (see the [module
/// rules](self)).
pub fn replay(
    rec: &RecordedWindow,
    sim: Simulator,
    cfg: &CoreConfig,
    dir: &Path,
    waves: bool,
) -> Result<ReplayReport, String> {
    let lang = lang_of(sim)?;
    let (v, x) = emit_core(cfg, &core_header(GENERATOR, cfg))?;
    let hdl = if lang == Lang::Verilog { v } else { x };
    replay_emitted(rec, sim, &hdl, dir, waves)
}

/// Replays `rec` on an already emitted design `hdl` (e.g. a mutated one):
/// writes its files under `<dir>/verilog` or `<dir>/vhdl`, builds the
/// bench, runs it.
pub fn replay_emitted(
    rec: &RecordedWindow,
    sim: Simulator,
    hdl: &Emitted,
    dir: &Path,
    waves: bool,
) -> Result<ReplayReport, String> {
    let lang = lang_of(sim)?;
    if hdl.lang != lang {
        return Err(format!(
            "replay on {sim} needs the {lang:?} design, got the {:?} one",
            hdl.lang
        ));
    }
    let d = emitted::design_ports(hdl).map_err(|e| e.to_string())?;
    if d != rec.design {
        return Err(format!(
            "replay: the recorded columns are not the ports of the emitted `{}` \
             (record with core_design of the same configuration)",
            d.top
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("replay dir {}: {e}", dir.display()))?;
    let dir = dir
        .canonicalize()
        .map_err(|e| format!("replay dir {}: {e}", dir.display()))?;
    let sub = if lang == Lang::Verilog {
        "verilog"
    } else {
        "vhdl"
    };
    let files = emitted::write_files(hdl, &dir.join(sub)).map_err(|e| e.to_string())?;
    let bench = match sim {
        Simulator::Icarus => Bench::icarus(&files, &d),
        _ => Bench::ghdl(&files, &d, VhdlPortStyle::default()),
    }
    .map_err(|e| e.to_string())?;
    let r = if waves {
        bench.run_with_waves(&rec.vectors, &dir.join(format!("{sim}.vcd")))
    } else {
        bench.run(&rec.vectors)
    }
    .map_err(|e| e.to_string())?;
    let checked = match &r.outcome {
        SimOutcome::Pass { cycles } => *cycles,
        SimOutcome::Mismatch(m) => m.cycle + 1,
    };
    Ok(ReplayReport {
        simulator: sim,
        outcome: r.outcome,
        cycles: rec.cycles(),
        checked,
        build_seconds: r.build_seconds,
        run_seconds: r.run_seconds,
        cycles_per_second: checked as f64 / r.run_seconds.max(1e-9),
        waves: r.waves,
        hdl: files,
        kept_dir: r.kept_dir,
    })
}
