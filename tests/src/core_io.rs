//! `jcservo_core` glue for the HDL flows: emit both languages, map the
//! model's `CoreIn`/`CoreOut` to vector columns, record long vectors.

use crate::core_vectors::record;
use crate::stimulus::{CoreStim, StimConfig};
use jcservo_hdl::emit::{self, Emitted, Header};
use jcservo_hdl::flow::{emitted, DesignPorts, FlowError, VectorFile};
use jcservo_model::config::CoreConfig;
use jcservo_model::core::{CoreIn, CoreOut, JcservoCore};
use std::path::{Path, PathBuf};

/// Top module/entity name of the emitted core.
pub const TOP: &str = "jcservo_core";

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

/// The value of output port `name` in `o` (SPEC §2 names), if it is one.
pub fn out_value(o: &CoreOut, name: &str) -> Option<u32> {
    Some(match name {
        "emif_ed_out" => o.emif_ed_out,
        "emif_ed_oe" => o.emif_ed_oe as u32,
        "dac_sclk" => o.dac_sclk as u32,
        "dac_sync_n" => o.dac_sync_n as u32,
        "dac_sdin" => o.dac_sdin as u32,
        "dsp_irq" => o.dsp_irq as u32,
        "drv_enable" => o.drv_enable as u32,
        _ => return None,
    })
}

/// Stimulus parameters derived from a core configuration.
pub fn stim_config(c: &CoreConfig) -> StimConfig {
    StimConfig {
        filter_len: c.filter_len as u32,
        min_edge_cycles: c.min_edge_spacing_cycles(),
        sample_div: c.sample_div,
    }
}

/// Both languages of the core for `cfg` (Verilog first).
pub fn emit_core(cfg: &CoreConfig) -> Result<(Emitted, Emitted), String> {
    let hdl = jcservo_hdl::core::JcservoCore::new(cfg).map_err(|e| e.to_string())?;
    let header = Header {
        generator: "jcservo-tests".into(),
        lines: vec![format!("{cfg:?}")],
    };
    let mut v = emit::emit_all(&hdl, TOP, &header).map_err(|e| e.to_string())?;
    let x = v.pop().ok_or("no VHDL")?;
    let v = v.pop().ok_or("no Verilog")?;
    Ok((v, x))
}

/// Writes both languages under `dir`; returns (Verilog files, VHDL files), compile order.
pub fn write_core(
    v: &Emitted,
    x: &Emitted,
    dir: &Path,
) -> Result<(Vec<PathBuf>, Vec<PathBuf>), FlowError> {
    Ok((
        emitted::write_files(v, &dir.join("verilog"))?,
        emitted::write_files(x, &dir.join("vhdl"))?,
    ))
}

/// Records `cycles` cycles of the model core under stimulus `seed` into `path`.
pub fn record_core(
    path: &Path,
    d: &DesignPorts,
    cfg: &CoreConfig,
    cycles: u64,
    seed: u64,
) -> Result<VectorFile, FlowError> {
    let probe = CoreOut {
        emif_ed_out: 0,
        emif_ed_oe: false,
        dac_sclk: false,
        dac_sync_n: false,
        dac_sdin: false,
        dsp_irq: false,
        drv_enable: false,
    };
    for p in &d.outputs {
        if out_value(&probe, &p.name).is_none() {
            return Err(FlowError::BadPort {
                port: p.name.clone(),
                msg: "output unknown to the model's CoreOut".into(),
            });
        }
    }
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
