//! One run of a [`RunSpec`] on both sides: the floating loop and the
//! co-simulation through a core backend, with an optional waveform window.
//!
//! ```text
//!  RunSpec.lp ──► closed_loop::run ─────────────────────────────► floating: Trace
//!        └──────► CosimConfig::new(lp) ─► cosim::run::run(core) ─► cosim: CosimRun
//!                                            ▲ Waves hook on (c0, c1) ─► <vcd>, <vcd>.gtkw
//! ```
//!
//! # Rules
//! * A run depends on its [`RunSpec`] and backend only: it creates its own
//!   core, firmware and plant, so runs may execute on any thread in any
//!   order and give the same bits.
//! * The waveform's `.gtkw` names its VCD by file name only (the file sits
//!   beside it), so the pair can be moved and two identical runs give
//!   identical files wherever they were written.

use std::path::Path;

use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_model::cycle::CoreCycle;

use super::RunSpec;
use crate::closed_loop::{self, Trace};
use crate::cosim::config::CosimConfig;
use crate::cosim::run::{self, CosimRun};
use crate::cosim::waves::{Waves, WavesInfo};
use crate::cosim::world::CycleHook;

/// The core the co-simulation runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// The bit-exact cycle model (`jcservo_model::core::JcservoCore`).
    Model,
    /// The emitted Verilog, Verilated into a shared library
    /// (`jcservo_hdl::live::VerilatorCore`; needs `verilator` and a C++
    /// compiler).
    Verilator,
}

impl Backend {
    /// `model` / `verilator`.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Model => "model",
            Backend::Verilator => "verilator",
        }
    }

    /// Builds (or finds in its cache) what the backend needs once, before
    /// runs start in parallel; the error says what is missing.
    pub fn prepare(self, core: &CoreConfig) -> Result<(), String> {
        match self {
            Backend::Model => JcservoCore::new(core)
                .map(|_| ())
                .map_err(|e| e.to_string()),
            Backend::Verilator => jcservo_hdl::live::VerilatorCore::build(core)
                .map(|_| ())
                .map_err(|e| format!("--fpga verilator: {e}")),
        }
    }
}

/// A waveform window of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VcdWindow<'a> {
    /// The VCD file (ends in `.vcd`; the `.gtkw` goes beside it).
    pub path: &'a Path,
    /// First cycle recorded.
    pub c0: u64,
    /// One past the last cycle recorded.
    pub c1: u64,
}

/// Both sides of one run.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The floating loop.
    pub floating: Trace,
    /// The co-simulation.
    pub cosim: CosimRun,
    /// The waveform written, if one was asked for.
    pub vcd: Option<WavesInfo>,
}

/// Runs `spec` on the floating loop and through `backend`.
pub fn run(
    spec: &RunSpec,
    backend: Backend,
    vcd: Option<VcdWindow<'_>>,
) -> Result<RunOutput, String> {
    let floating = closed_loop::run(&spec.lp).map_err(|e| format!("{}: {e}", spec.name))?;
    let cfg = CosimConfig::new(spec.lp.clone());
    let (cosim, vcd) = match backend {
        Backend::Model => {
            let core = JcservoCore::new(&cfg.core).map_err(|e| e.to_string())?;
            cosim_on(&cfg, core, vcd)
        }
        Backend::Verilator => {
            let core = jcservo_hdl::live::VerilatorCore::build(&cfg.core)
                .map_err(|e| format!("--fpga verilator: {e}"))?;
            cosim_on(&cfg, core, vcd)
        }
    }
    .map_err(|e| format!("{}: {e}", spec.name))?;
    Ok(RunOutput {
        floating,
        cosim,
        vcd,
    })
}

fn cosim_on<C: CoreCycle>(
    cfg: &CosimConfig,
    core: C,
    vcd: Option<VcdWindow<'_>>,
) -> Result<(CosimRun, Option<WavesInfo>), String> {
    let clock = f64::from(cfg.core.clk_hz);
    let waves = match vcd {
        Some(w) => Some(
            Waves::new(w.path, (w.c0, w.c1), clock, core.probe().is_some())
                .map_err(|e| format!("waveform {}: {e}", w.path.display()))?,
        ),
        None => None,
    };
    let hook = waves
        .as_ref()
        .map(|w| Box::new(w.clone()) as Box<dyn CycleHook>);
    let (r, hook) = run::run(cfg, core, hook, &mut |_| {})?;
    drop(hook);
    let info = match waves {
        Some(w) => {
            let info = w.finish().map_err(|e| format!("waveform: {e}"))?;
            relative_dumpfile(&info).map_err(|e| format!("waveform: {e}"))?;
            Some(info)
        }
        None => None,
    };
    Ok((r, info))
}

/// Rewrites the `.gtkw`'s `[dumpfile]` to the VCD's file name.
fn relative_dumpfile(info: &WavesInfo) -> std::io::Result<()> {
    let text = std::fs::read_to_string(&info.gtkw)?;
    let name = info
        .vcd
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with("[dumpfile] ") {
                format!("[dumpfile] \"{name}\"")
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(&info.gtkw, out.join("\n") + "\n")
}
