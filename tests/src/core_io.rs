//! `jcservo_core` glue for the HDL flows: the stimulus side (`CoreStim` →
//! `CoreIn`, long recordings) lives here; emission and the model's I/O as
//! vector columns moved to [`jcservo_hdl::flow::core_io`] and are
//! re-exported under their old paths.

use crate::core_vectors::record;
use crate::stimulus::{CoreStim, StimConfig};
use jcservo_hdl::emit::{Emitted, Header};
use jcservo_hdl::flow::core_io::check_ports;
use jcservo_hdl::flow::{DesignPorts, FlowError, VectorFile};
use jcservo_model::config::CoreConfig;
use jcservo_model::core::{CoreIn, JcservoCore};
use std::path::Path;

pub use jcservo_hdl::flow::core_io::{out_value, write_core, TOP};

/// The model's inputs for one stimulus cycle.
pub fn core_in(s: &CoreStim) -> CoreIn {
    CoreIn {
        rst: s.rst,
        enc_a: s.enc_a,
        enc_b: s.enc_b,
        emif_ce_n: s.emif_ce_n,
        emif_aoe_n: s.emif_aoe_n,
        emif_are_n: s.emif_are_n,
        emif_awe_n: s.emif_awe_n,
        emif_ea: s.emif_ea,
        emif_ed_in: s.emif_ed_in,
    }
}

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
        let o = m.step(&core_in(s));
        for (v, n) in outs.iter_mut().zip(&names) {
            *v = out_value(&o, n).unwrap_or(0);
        }
    })
}
