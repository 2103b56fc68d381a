//! Recording a design's per-cycle I/O from a model into a vector file.
//!
//! ```text
//!   Stimulus ──CoreStim──► model step ──outputs──► VectorWriter (columns = emitted top ports)
//! ```
//!
//! Input columns are looked up by SPEC §2 port name in [`CoreStim`]
//! ([`CoreIn::value`](jcservo_model::core::CoreIn::value)); a column the stimulus does not know is an error naming
//! it. Output values come from a caller-supplied closure that fills them in
//! the design's output-column order.

use crate::stimulus::{CoreStim, StimConfig, Stimulus};
use jcservo_hdl::flow::{DesignPorts, FlowError, VectorFile, VectorWriter};
use std::path::Path;

/// Resolves the design's input columns against the stimulus' ports.
pub fn check_inputs(d: &DesignPorts) -> Result<(), FlowError> {
    let probe = CoreStim::default();
    for p in &d.inputs {
        if probe.value(&p.name).is_none() {
            return Err(FlowError::BadPort {
                port: p.name.clone(),
                msg: "input column unknown to the core stimulus (SPEC §2 names expected)".into(),
            });
        }
    }
    Ok(())
}

/// Records `cycles` cycles of stimulus `seed`/`cfg` and the outputs that
/// `step` computes (filling the design's outputs in column order) into `path`.
pub fn record<F>(
    path: &Path,
    d: &DesignPorts,
    cycles: u64,
    seed: u64,
    cfg: StimConfig,
    mut step: F,
) -> Result<VectorFile, FlowError>
where
    F: FnMut(&CoreStim, &mut [u32]),
{
    check_inputs(d)?;
    let mut w = VectorWriter::create(path, &d.inputs, &d.outputs)?;
    let mut ins = vec![0u32; d.inputs.len()];
    let mut outs = vec![0u32; d.outputs.len()];
    for s in Stimulus::new(seed, cfg).take(cycles as usize) {
        for (v, p) in ins.iter_mut().zip(&d.inputs) {
            *v = s.value(&p.name).unwrap_or(0);
        }
        step(&s, &mut outs);
        w.push(&ins, &outs)?;
    }
    w.finish()
}
