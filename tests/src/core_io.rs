//! `jcservo_core` glue for the HDL flows: the stimulus side (stimulus
//! parameters, long recordings) lives here; emission and the model's I/O
//! as vector columns are [`jcservo_hdl::flow::core_io`]'s.

use crate::core_vectors::record;
use crate::stimulus::StimConfig;
use jcservo_hdl::emit::{Emitted, Header};
use jcservo_hdl::flow::core_io::check_ports;
use jcservo_hdl::flow::{DesignPorts, FlowError, VectorFile};
use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use std::path::Path;

pub use jcservo_hdl::flow::core_io::{write_core, TOP};

/// Stimulus parameters derived from a core configuration.
pub fn stim_config(c: &CoreConfig) -> StimConfig {
    StimConfig {
        filter_len: c.filter_len as u32,
        min_edge_cycles: c.min_edge_spacing_cycles(),
        sample_div: c.sample_div,
    }
}

/// Both languages of the core for `cfg` (Verilog first), generator
/// `jcservo-tests`.
pub fn emit_core(cfg: &CoreConfig) -> Result<(Emitted, Emitted), String> {
    let header = Header {
        generator: "jcservo-tests".into(),
        lines: vec![format!("{cfg:?}")],
    };
    jcservo_hdl::flow::core_io::emit_core(cfg, &header)
}

/// Records `cycles` cycles of the model core under stimulus `seed` into `path`.
pub fn record_core(
    path: &Path,
    d: &DesignPorts,
    cfg: &CoreConfig,
    cycles: u64,
    seed: u64,
) -> Result<VectorFile, FlowError> {
    check_ports(d)?;
    let mut m = JcservoCore::new(cfg).map_err(|e| FlowError::BadArg {
        param: "cfg".into(),
        msg: e.to_string(),
    })?;
    let names: Vec<String> = d.outputs.iter().map(|p| p.name.clone()).collect();
    record(path, d, cycles, seed, stim_config(cfg), |s, outs| {
        let o = m.step(s);
        for (v, n) in outs.iter_mut().zip(&names) {
            *v = o.value(n).unwrap_or(0);
        }
    })
}
