//! The emit tests' rig over the flow layer ([`jcservo_hdl::flow`]): lint an
//! emitted design pair, and replay a rust-hdl recording through the flow's
//! self-checking benches (Icarus for the Verilog, GHDL for the VHDL).
//!
//! The emitted files are written into a fresh [`WorkDir`], removed after a
//! pass and kept after a failure (like every flow work directory).

use std::path::PathBuf;

use jcservo_hdl::emit::{Emitted, Lang};
use jcservo_hdl::flow::{
    self, emitted, Bench, DesignPorts, FlowError, Port, SimOutcome, SimReport, Vectors,
    VhdlPortStyle, WorkDir,
};

/// Per-cycle stimulus and rust-hdl's outputs, by port name: every input of
/// the design (the clock excluded) and any of its outputs.
pub struct Recording {
    /// Input port names, in row order.
    pub inputs: Vec<String>,
    /// Output port names, in row order.
    pub outputs: Vec<String>,
    /// Per cycle: (input values, expected output values).
    pub rows: Vec<(Vec<u64>, Vec<u64>)>,
}

impl Recording {
    /// An empty recording of the named ports.
    pub fn new(inputs: &[&str], outputs: &[&str]) -> Recording {
        let own = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
        Recording {
            inputs: own(inputs),
            outputs: own(outputs),
            rows: vec![],
        }
    }
}

/// `e`'s files in a fresh work directory, in compile order.
fn written(e: &Emitted) -> Result<(WorkDir, Vec<PathBuf>), FlowError> {
    let wd = WorkDir::new(&format!("emitted-{}-{:?}", e.top, e.lang))?;
    let files = emitted::write_files(e, wd.path())?;
    Ok((wd, files))
}

/// The flow lints: Verilator `-Wall` and Yosys on the Verilog `v`; GHDL
/// analysis, elaboration and synthesis on the VHDL `h`.
pub fn lint(v: &Emitted, h: &Emitted) -> Result<(), FlowError> {
    let (wv, vf) = written(v)?;
    flow::lint_verilator(&vf, &v.top)
        .and_then(|()| flow::lint_yosys(&vf, &v.top))
        .inspect_err(|_| wv.mark_keep())?;
    let (wh, hf) = written(h)?;
    flow::lint_ghdl_synth(&hf, &h.top).inspect_err(|_| wh.mark_keep())
}

/// The bench interface for `rec`'s columns, widths from `e`'s top ports.
fn bench_ports(e: &Emitted, rec: &Recording) -> Result<DesignPorts, FlowError> {
    let all = emitted::design_ports(e)?;
    let pick = |names: &[String], from: &[Port]| -> Result<Vec<Port>, FlowError> {
        names
            .iter()
            .map(|n| {
                from.iter()
                    .find(|p| p.name == *n)
                    .cloned()
                    .ok_or_else(|| FlowError::BadPort {
                        port: n.clone(),
                        msg: format!("not a port of `{}` in this direction", e.top),
                    })
            })
            .collect()
    };
    if rec.inputs.len() != all.inputs.len() {
        return Err(FlowError::BadVectors(format!(
            "{} inputs recorded, `{}` has {} (an undriven input floats)",
            rec.inputs.len(),
            e.top,
            all.inputs.len()
        )));
    }
    let inputs = pick(&rec.inputs, &all.inputs)?;
    let outputs = pick(&rec.outputs, &all.outputs)?;
    DesignPorts::new(&all.top, &all.clock, inputs, outputs)
}

fn vectors(d: &DesignPorts, rec: &Recording) -> Result<Vectors, FlowError> {
    let narrow = |xs: &[u64]| -> Result<Vec<u32>, FlowError> {
        xs.iter()
            .map(|&x| {
                u32::try_from(x)
                    .map_err(|_| FlowError::BadVectors(format!("value {x:#x} wider than 32 bits")))
            })
            .collect()
    };
    let mut v = Vectors::new(&d.inputs, &d.outputs)?;
    for (i, o) in &rec.rows {
        v.push(&narrow(i)?, &narrow(o)?)?;
    }
    Ok(v)
}

/// Replays `rec` on `e` (Icarus for Verilog, GHDL for VHDL).
fn run(e: &Emitted, rec: &Recording) -> Result<SimReport, FlowError> {
    let (wd, files) = written(e)?;
    let d = bench_ports(e, rec)?;
    let vf = vectors(&d, rec)?.write_hex(&wd.path().join("vectors.hex"))?;
    let bench = match e.lang {
        Lang::Verilog => Bench::icarus(&files, &d),
        Lang::Vhdl => Bench::ghdl(&files, &d, VhdlPortStyle::default()),
    }
    .inspect_err(|_| wd.mark_keep())?;
    let report = bench.run(&vf).inspect_err(|_| wd.mark_keep())?;
    if report.expect_pass().is_err() {
        wd.mark_keep();
    }
    Ok(report)
}

/// Replays `rec` on `e`: a pass of every cycle or the first mismatch.
pub fn simulate(e: &Emitted, rec: &Recording) -> Result<SimOutcome, FlowError> {
    Ok(run(e, rec)?.outcome)
}

/// [`simulate`] in both languages; an error unless both pass every cycle.
pub fn simulate_both(v: &Emitted, h: &Emitted, rec: &Recording) -> Result<(), FlowError> {
    for e in [v, h] {
        run(e, rec)?.expect_pass()?;
    }
    Ok(())
}
