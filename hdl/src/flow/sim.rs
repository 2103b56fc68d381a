//! Simulator runners: Icarus Verilog, Verilator and GHDL on the same vectors.
//!
//! A [`Bench`] generates its test bench ([`super::tb`]), builds it once in a
//! fresh [`WorkDir`], and can then run any number of vector files; each run
//! parses the output:
//!
//! - `MISMATCH cycle=<n> port=<p> expected=<hex> got=<hex>` → [`SimOutcome::Mismatch`];
//! - `JCSERVO_TB_PASS cycles=<n>` with `n` = the vector file's line count → [`SimOutcome::Pass`];
//! - anything else (compile error, crash, `JCSERVO_TB_ERROR`, wrong cycle
//!   count) → `Err(FlowError::…)` with the log tail.
//!
//! [`Bench::run_with_waves`] also has the simulator write its own waveform
//! of the design (Icarus: a VCD of every signal under the DUT, GHDL: its VCD
//! of the whole bench; Verilator benches are built without tracing and
//! refuse). It is off in [`Bench::run`].
//!
//! GHDL benches use its LLVM back end (`ghdl-llvm`, Debian package
//! `ghdl-llvm`) when it is installed and `GHDL_BACKEND` is not set: it
//! compiles the design to native code and replays the core's long vectors
//! ≈ 3 × faster than the default mcode back end (same results; see
//! [`ghdl_bench_tool`]). Lint and formal flows keep plain `ghdl`, whose many
//! short analyses are faster on mcode.
//!
//! A missing simulator is `Err(FlowError::ToolMissing)`, never a skip. The
//! work directory is deleted after a pass and kept (path in the report or
//! error) otherwise.

use super::tb::{
    check_path, verilator_main, verilog_tb, vhdl_tb, DesignPorts, VhdlPortStyle, ERROR, MISMATCH,
    PASS,
};
use super::vectors::VectorFile;
use super::{abs_paths, require_tool, run_tool, tail_lines, FlowError, ToolRun, WorkDir};
use std::fmt;
use std::path::{Path, PathBuf};

/// Which simulator ran.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Simulator {
    /// Icarus Verilog (`iverilog -g2005` + `vvp`).
    Icarus,
    /// Verilator (`--cc --exe --build` with a generated C++ main).
    Verilator,
    /// GHDL (`--std=08`).
    Ghdl,
}

impl fmt::Display for Simulator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Simulator::Icarus => "icarus",
            Simulator::Verilator => "verilator",
            Simulator::Ghdl => "ghdl",
        })
    }
}

/// The first output that differed from the vectors.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mismatch {
    /// 0-based cycle (vector line) number.
    pub cycle: u64,
    /// Output port name.
    pub port: String,
    /// Expected value, hex as printed by the bench.
    pub expected: String,
    /// Simulated value, hex as printed by the bench (`x`/`X` digits for unknowns).
    pub got: String,
}

impl Mismatch {
    /// The expected value as a number.
    pub fn expected_value(&self) -> Option<u64> {
        u64::from_str_radix(&self.expected, 16).ok()
    }

    /// The simulated value as a number (`None` if it has unknown digits).
    pub fn got_value(&self) -> Option<u64> {
        u64::from_str_radix(&self.got, 16).ok()
    }
}

/// Pass or first mismatch.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SimOutcome {
    /// Every output matched on every cycle.
    Pass {
        /// Cycles checked (= vector lines).
        cycles: u64,
    },
    /// The first mismatch.
    Mismatch(Mismatch),
}

/// The result of one simulator run.
#[derive(Clone, Debug)]
pub struct SimReport {
    /// Which simulator.
    pub simulator: Simulator,
    /// Pass or first mismatch.
    pub outcome: SimOutcome,
    /// Seconds spent compiling/elaborating.
    pub build_seconds: f64,
    /// Seconds spent running (incl. reading vectors).
    pub run_seconds: f64,
    /// Seconds of the simulation loop alone (Verilator only).
    pub loop_seconds: Option<f64>,
    /// The kept work directory (on a mismatch), for inspection.
    pub kept_dir: Option<PathBuf>,
    /// The simulator's own waveform, when one was asked for.
    pub waves: Option<PathBuf>,
}

impl SimReport {
    /// `Ok(cycles)` on a pass, an error describing the mismatch otherwise.
    pub fn expect_pass(&self) -> Result<u64, FlowError> {
        match &self.outcome {
            SimOutcome::Pass { cycles } => Ok(*cycles),
            SimOutcome::Mismatch(m) => Err(FlowError::SimFailed {
                simulator: self.simulator.to_string(),
                msg: format!(
                    "{MISMATCH}{} port={} expected={} got={}",
                    m.cycle, m.port, m.expected, m.got
                ),
                log: self.kept_dir.clone().unwrap_or_default(),
                tail: String::new(),
            }),
        }
    }
}

// ───────────────────────────── output parsing ─────────────────────────────

fn field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    line.split_whitespace().find_map(|t| t.strip_prefix(key))
}

/// Parses a bench's output (the [`super::tb`] markers) into an outcome:
/// the first mismatch line, else an error line is an error, else the pass
/// line must count `expected_cycles` and the run must have succeeded.
pub fn parse_outcome(
    sim: Simulator,
    run: &ToolRun,
    expected_cycles: u64,
) -> Result<SimOutcome, FlowError> {
    let fail = |msg: String| FlowError::SimFailed {
        simulator: sim.to_string(),
        msg,
        log: run.log.clone(),
        tail: tail_lines(&run.output, 30),
    };
    for line in run.output.lines() {
        if let Some(pos) = line.find(MISMATCH) {
            let l = &line[pos..];
            let m = (|| {
                Some(Mismatch {
                    cycle: l[MISMATCH.len()..]
                        .split_whitespace()
                        .next()?
                        .parse()
                        .ok()?,
                    port: field(l, "port=")?.to_string(),
                    expected: field(l, "expected=")?.to_ascii_lowercase(),
                    got: field(l, "got=")?.to_ascii_lowercase(),
                })
            })();
            return m
                .map(SimOutcome::Mismatch)
                .ok_or_else(|| fail(format!("unparsable mismatch line `{line}`")));
        }
        if line.contains(ERROR) {
            return Err(fail(format!("bench error: {line}")));
        }
    }
    let pass = run.output.lines().find_map(|l| {
        let p = l.find(PASS)?;
        l[p + PASS.len()..].split_whitespace().next()
    });
    match pass.map(|c| c.parse::<u64>()) {
        Some(Ok(c)) if c == expected_cycles && run.success => Ok(SimOutcome::Pass { cycles: c }),
        Some(Ok(c)) if c != expected_cycles => Err(fail(format!(
            "bench checked {c} cycles but the vector file has {expected_cycles}"
        ))),
        _ => Err(fail(format!("no pass sentinel (exit {})", run.status))),
    }
}

fn check_vectors(d: &DesignPorts, v: &VectorFile) -> Result<(), FlowError> {
    if d.inputs != v.inputs || d.outputs != v.outputs {
        return Err(FlowError::BadArg {
            param: "vectors".into(),
            msg: format!(
                "the vector file's columns differ from the ports of `{}`",
                d.top
            ),
        });
    }
    Ok(())
}

// ───────────────────────────── benches ─────────────────────────────

/// A compiled self-checking bench for one design and simulator, runnable on
/// any number of vector files with that design's columns.
#[derive(Debug)]
pub struct Bench {
    simulator: Simulator,
    design: DesignPorts,
    wd: WorkDir,
    /// What runs the built bench: `vvp`, the Verilated executable, or the
    /// GHDL executable the bench was built with ([`ghdl_bench_tool`]).
    runner: String,
    /// Seconds spent compiling/elaborating.
    pub build_seconds: f64,
}

/// The GHDL executable a [`Bench`] builds and runs with: `ghdl-llvm` when
/// installed and `GHDL_BACKEND` is unset, else `ghdl` (the Debian wrapper,
/// which honours `GHDL_BACKEND` and defaults to mcode).
pub fn ghdl_bench_tool() -> &'static str {
    if std::env::var_os("GHDL_BACKEND").is_none() && require_tool("ghdl-llvm").is_ok() {
        "ghdl-llvm"
    } else {
        "ghdl"
    }
}

fn step(
    wd: &WorkDir,
    log: &str,
    tool: &str,
    args: &[String],
    secs: &mut f64,
) -> Result<ToolRun, FlowError> {
    let run = run_tool(wd.path(), log, tool, args)?;
    *secs += run.seconds;
    if !run.success {
        return Err(run.failed());
    }
    Ok(run)
}

impl Bench {
    /// Compiles the Verilog `files` (compile order) and the bench with Icarus (`-g2005`).
    pub fn icarus(files: &[PathBuf], d: &DesignPorts) -> Result<Bench, FlowError> {
        require_tool("iverilog")?;
        require_tool("vvp")?;
        let wd = WorkDir::new(&format!("icarus-{}", d.top))?;
        let tb = wd.write("tb.v", &verilog_tb(d))?;
        let mut args: Vec<String> = vec![
            "-g2005".into(),
            "-o".into(),
            "sim.vvp".into(),
            "-s".into(),
            format!("tb_{}", d.top),
        ];
        args.extend(abs_paths(files)?);
        args.push(tb.to_string_lossy().into_owned());
        let mut secs = 0.0;
        step(&wd, "build.log", "iverilog", &args, &mut secs).inspect_err(|_| keep(&wd))?;
        Ok(Bench {
            simulator: Simulator::Icarus,
            design: d.clone(),
            wd,
            runner: "vvp".into(),
            build_seconds: secs,
        })
    }

    /// Builds the Verilog `files` with Verilator (`--cc --exe --build -O3`,
    /// generated C++ main, class `Vdut`).
    pub fn verilator(files: &[PathBuf], d: &DesignPorts) -> Result<Bench, FlowError> {
        require_tool("verilator")?;
        require_tool("make")?;
        require_tool("g++")?;
        let wd = WorkDir::new(&format!("verilator-{}", d.top))?;
        let main = wd.write("main.cpp", &verilator_main(d))?;
        let mut args: Vec<String> = [
            "--cc",
            "--exe",
            "--build",
            "-j",
            "2",
            "-O3",
            "--x-assign",
            "fast",
            "--prefix",
            "Vdut",
            "-Mdir",
            "obj",
            "-o",
            "vsim",
            "--top-module",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        args.push(d.top.clone());
        args.push(main.to_string_lossy().into_owned());
        args.extend(abs_paths(files)?);
        let mut secs = 0.0;
        step(&wd, "build.log", "verilator", &args, &mut secs).inspect_err(|_| keep(&wd))?;
        let runner = wd
            .path()
            .join("obj")
            .join("vsim")
            .to_string_lossy()
            .into_owned();
        Ok(Bench {
            simulator: Simulator::Verilator,
            design: d.clone(),
            wd,
            runner,
            build_seconds: secs,
        })
    }

    /// Analyses the VHDL `files` (compile order) and the bench with GHDL
    /// (`--std=08`) and elaborates the bench.
    pub fn ghdl(
        files: &[PathBuf],
        d: &DesignPorts,
        style: VhdlPortStyle,
    ) -> Result<Bench, FlowError> {
        let ghdl = ghdl_bench_tool();
        require_tool(ghdl)?;
        let wd = WorkDir::new(&format!("ghdl-{}", d.top))?;
        let tb = wd.write("tb.vhd", &vhdl_tb(d, style))?;
        let mut args: Vec<String> = vec!["-a".into(), "--std=08".into()];
        args.extend(abs_paths(files)?);
        args.push(tb.to_string_lossy().into_owned());
        let mut secs = 0.0;
        step(&wd, "analyse.log", ghdl, &args, &mut secs).inspect_err(|_| keep(&wd))?;
        let elab = vec!["-e".into(), "--std=08".into(), format!("tb_{}", d.top)];
        step(&wd, "elab.log", ghdl, &elab, &mut secs).inspect_err(|_| keep(&wd))?;
        Ok(Bench {
            simulator: Simulator::Ghdl,
            design: d.clone(),
            wd,
            runner: ghdl.into(),
            build_seconds: secs,
        })
    }

    /// Which simulator.
    pub fn simulator(&self) -> Simulator {
        self.simulator
    }

    /// Runs the bench on `v` (whose columns must be the design's ports).
    pub fn run(&self, v: &VectorFile) -> Result<SimReport, FlowError> {
        self.run_inner(v, None)
    }

    /// Like [`Bench::run`], and the simulator writes its own VCD of the
    /// design to `waves` (an absolute path without quotes, backslashes or
    /// newlines; created or truncated): Icarus dumps every signal under the
    /// DUT, GHDL every signal of the bench. Verilator benches have no
    /// tracing: an error.
    pub fn run_with_waves(&self, v: &VectorFile, waves: &Path) -> Result<SimReport, FlowError> {
        self.run_inner(v, Some(waves))
    }

    fn run_inner(&self, v: &VectorFile, waves: Option<&Path>) -> Result<SimReport, FlowError> {
        check_vectors(&self.design, v)?;
        let path = check_path("vectors path", &v.path)?;
        let wpath = waves_arg(self.simulator, waves)?;
        let top = &self.design.top;
        let log = format!(
            "run-{}.log",
            RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
        );
        let args = match self.simulator {
            Simulator::Icarus => {
                let mut args = vec!["-n".into(), "sim.vvp".into(), format!("+vectors={path}")];
                if let Some(w) = &wpath {
                    args.push(format!("+waves={w}"));
                }
                args
            }
            Simulator::Verilator => vec![path],
            Simulator::Ghdl => {
                let mut args = vec![
                    "-r".into(),
                    "--std=08".into(),
                    format!("tb_{top}"),
                    "--ieee-asserts=disable".into(),
                    format!("-gvectors={path}"),
                ];
                if let Some(w) = &wpath {
                    args.push(format!("--vcd={w}"));
                }
                args
            }
        };
        let run = run_tool(self.wd.path(), &log, &self.runner, &args)?;
        let loop_seconds = run
            .output
            .lines()
            .find_map(|l| l.strip_prefix("JCSERVO_VERILATOR_TIME seconds="))
            .and_then(|s| s.trim().parse().ok());
        let outcome =
            parse_outcome(self.simulator, &run, v.cycles).inspect_err(|_| keep(&self.wd))?;
        if let Some(w) = waves.filter(|w| !w.is_file()) {
            keep(&self.wd);
            return Err(FlowError::SimFailed {
                simulator: self.simulator.to_string(),
                msg: format!("the waveform {} was not written", w.display()),
                log: run.log.clone(),
                tail: tail_lines(&run.output, 30),
            });
        }
        let kept_dir = match outcome {
            SimOutcome::Pass { .. } => None,
            SimOutcome::Mismatch(_) => {
                keep(&self.wd);
                Some(self.wd.path().to_path_buf())
            }
        };
        Ok(SimReport {
            simulator: self.simulator,
            outcome,
            build_seconds: self.build_seconds,
            run_seconds: run.seconds,
            loop_seconds,
            kept_dir,
            waves: waves.map(Path::to_path_buf),
        })
    }
}

/// Validates a waveform path for `sim`: absolute, plain, and not Verilator.
fn waves_arg(sim: Simulator, waves: Option<&Path>) -> Result<Option<String>, FlowError> {
    Ok(match waves {
        None => None,
        Some(_) if sim == Simulator::Verilator => {
            return Err(FlowError::BadArg {
                param: "waves".into(),
                msg: "Verilator benches are built without tracing; use Icarus or GHDL for the simulator's own waveform".into(),
            })
        }
        Some(w) if !w.is_absolute() => {
            return Err(FlowError::BadArg {
                param: "waves".into(),
                msg: format!("`{}` must be an absolute path (the simulator runs in its work directory)", w.display()),
            })
        }
        Some(w) => Some(check_path("waves", w)?),
    })
}

static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Marks a work directory to be kept after drop (failure evidence).
fn keep(wd: &WorkDir) {
    wd.mark_keep();
}

// ───────────────────────────── one-shot runners ─────────────────────────────

/// Compiles and runs the Verilog `files` (compile order) under Icarus Verilog 2005.
pub fn run_icarus(
    files: &[PathBuf],
    d: &DesignPorts,
    v: &VectorFile,
) -> Result<SimReport, FlowError> {
    check_vectors(d, v)?;
    Bench::icarus(files, d)?.run(v)
}

/// Builds the Verilog `files` with Verilator and runs the C++ bench on `v`.
pub fn run_verilator(
    files: &[PathBuf],
    d: &DesignPorts,
    v: &VectorFile,
) -> Result<SimReport, FlowError> {
    check_vectors(d, v)?;
    Bench::verilator(files, d)?.run(v)
}

/// Analyses, elaborates and runs the VHDL `files` and bench under GHDL
/// (`--ieee-asserts=disable`: an unknown value is caught by the comparison instead).
pub fn run_ghdl(
    files: &[PathBuf],
    d: &DesignPorts,
    style: VhdlPortStyle,
    v: &VectorFile,
) -> Result<SimReport, FlowError> {
    check_vectors(d, v)?;
    Bench::ghdl(files, d, style)?.run(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waves_paths_are_checked() {
        assert_eq!(waves_arg(Simulator::Icarus, None).unwrap(), None);
        assert_eq!(waves_arg(Simulator::Verilator, None).unwrap(), None);
        assert_eq!(
            waves_arg(Simulator::Ghdl, Some(Path::new("/w/g.vcd"))).unwrap(),
            Some("/w/g.vcd".to_string())
        );
        assert_eq!(
            waves_arg(Simulator::Verilator, Some(Path::new("/w/v.vcd")))
                .unwrap_err()
                .to_string(),
            "invalid argument `waves`: Verilator benches are built without tracing; use Icarus or GHDL for the simulator's own waveform"
        );
        assert_eq!(
            waves_arg(Simulator::Icarus, Some(Path::new("w.vcd")))
                .unwrap_err()
                .to_string(),
            "invalid argument `waves`: `w.vcd` must be an absolute path (the simulator runs in its work directory)"
        );
    }
}
