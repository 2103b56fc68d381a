//! `jcservo_core` glue for the flows: emit both languages of the core, map
//! the model's [`CoreIn`]/[`CoreOut`] to vector columns by SPEC §2 port
//! name, and stream a model run into a vector file.
//!
//! ```text
//!   CoreConfig ──emit_core──► (Verilog, VHDL) ──write_core──► <dir>/verilog/*.v, <dir>/vhdl/*.vhd
//!                                  │ emitted::design_ports
//!                                  ▼
//!   model cycle (CoreIn, CoreOut) ──CoreVectorWriter──► vector file (columns = the top's ports)
//! ```
//!
//! # Rules
//! * A column is found by its port name: inputs in [`IN_PORTS`], outputs in
//!   [`OUT_PORTS`]; a design port that is neither is an error naming it
//!   ([`check_ports`]), so a renamed port never silently reads 0.
//! * Booleans are 1-bit columns (`true` = 1); `emif_ea` and the data buses
//!   are their integer values, which must fit the port's width.
//! * The clock is not a column (the benches generate it).

use super::tb::DesignPorts;
use super::vectors::{VectorFile, VectorWriter};
use super::{emitted, FlowError};
use crate::emit::{self, Emitted, Header};
use jcservo_model::config::CoreConfig;
use jcservo_model::core::{CoreIn, CoreOut};
use std::path::{Path, PathBuf};

/// Top module/entity name of the emitted core.
pub const TOP: &str = "jcservo_core";

/// The core's input ports (SPEC §2), in [`in_values`] order.
pub const IN_PORTS: [&str; 9] = [
    "rst",
    "enc_a",
    "enc_b",
    "emif_ce_n",
    "emif_aoe_n",
    "emif_are_n",
    "emif_awe_n",
    "emif_ea",
    "emif_ed_in",
];

/// The core's output ports (SPEC §2), in [`out_values`] order.
pub const OUT_PORTS: [&str; 7] = [
    "emif_ed_out",
    "emif_ed_oe",
    "dac_sclk",
    "dac_sync_n",
    "dac_sdin",
    "dsp_irq",
    "drv_enable",
];

/// The values of `i` in [`IN_PORTS`] order.
pub fn in_values(i: &CoreIn) -> [u32; 9] {
    [
        i.rst as u32,
        i.enc_a as u32,
        i.enc_b as u32,
        i.emif_ce_n as u32,
        i.emif_aoe_n as u32,
        i.emif_are_n as u32,
        i.emif_awe_n as u32,
        i.emif_ea as u32,
        i.emif_ed_in,
    ]
}

/// The values of `o` in [`OUT_PORTS`] order.
pub fn out_values(o: &CoreOut) -> [u32; 7] {
    [
        o.emif_ed_out,
        o.emif_ed_oe as u32,
        o.dac_sclk as u32,
        o.dac_sync_n as u32,
        o.dac_sdin as u32,
        o.dsp_irq as u32,
        o.drv_enable as u32,
    ]
}

/// The value of input port `name` in `i` (SPEC §2 names), if it is one.
pub fn in_value(i: &CoreIn, name: &str) -> Option<u32> {
    let k = IN_PORTS.iter().position(|&n| n == name)?;
    Some(in_values(i)[k])
}

/// The value of output port `name` in `o` (SPEC §2 names), if it is one.
pub fn out_value(o: &CoreOut, name: &str) -> Option<u32> {
    let k = OUT_PORTS.iter().position(|&n| n == name)?;
    Some(out_values(o)[k])
}

/// Column indices of `d`'s ports into [`in_values`]/[`out_values`]; an error
/// names the first port the model does not have.
fn columns(d: &DesignPorts) -> Result<(Vec<usize>, Vec<usize>), FlowError> {
    let find = |names: &[&str], p: &str, what: &str, ty: &str| {
        names
            .iter()
            .position(|&n| n == p)
            .ok_or_else(|| FlowError::BadPort {
                port: p.to_string(),
                msg: format!("{what} unknown to the model's {ty} (SPEC §2 names expected)"),
            })
    };
    let ins = d
        .inputs
        .iter()
        .map(|p| find(&IN_PORTS, &p.name, "input", "CoreIn"))
        .collect::<Result<_, _>>()?;
    let outs = d
        .outputs
        .iter()
        .map(|p| find(&OUT_PORTS, &p.name, "output", "CoreOut"))
        .collect::<Result<_, _>>()?;
    Ok((ins, outs))
}

/// Checks that every port of `d` is a port of the model's core.
pub fn check_ports(d: &DesignPorts) -> Result<(), FlowError> {
    columns(d).map(|_| ())
}

/// The header `jcservo gen` style: `generator`, then the configuration's
/// parameter lines ([`CoreConfig::describe`]).
pub fn core_header(generator: &str, cfg: &CoreConfig) -> Header {
    Header {
        generator: generator.to_string(),
        lines: cfg.describe(),
    }
}

/// Both languages of the core for `cfg` (Verilog first), top [`TOP`].
pub fn emit_core(cfg: &CoreConfig, header: &Header) -> Result<(Emitted, Emitted), String> {
    let hdl = crate::core::JcservoCore::new(cfg).map_err(|e| e.to_string())?;
    let mut v = emit::emit_all(&hdl, TOP, header).map_err(|e| format!("HDL generation: {e}"))?;
    let x = v.pop().ok_or("HDL generation: no VHDL")?;
    let v = v.pop().ok_or("HDL generation: no Verilog")?;
    Ok((v, x))
}

/// Writes both languages under `dir` (`verilog/`, `vhdl/`); returns
/// (Verilog files, VHDL files), each in compile order.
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

/// Streams the model core's per-cycle I/O into a vector file whose columns
/// are a design's ports (see the [module rules](self)).
pub struct CoreVectorWriter {
    w: VectorWriter,
    in_cols: Vec<usize>,
    out_cols: Vec<usize>,
    ins: Vec<u32>,
    outs: Vec<u32>,
}

impl CoreVectorWriter {
    /// Creates (truncates) `path` with `d`'s columns; every port of `d` must
    /// be one of the model's ([`check_ports`]).
    pub fn create(path: &Path, d: &DesignPorts) -> Result<CoreVectorWriter, FlowError> {
        let (in_cols, out_cols) = columns(d)?;
        Ok(CoreVectorWriter {
            w: VectorWriter::create(path, &d.inputs, &d.outputs)?,
            ins: vec![0; in_cols.len()],
            outs: vec![0; out_cols.len()],
            in_cols,
            out_cols,
        })
    }

    /// Appends one cycle: the inputs applied during it and the outputs
    /// during it (the model's `step()` convention).
    pub fn push(&mut self, i: &CoreIn, o: &CoreOut) -> Result<(), FlowError> {
        let (iv, ov) = (in_values(i), out_values(o));
        for (v, &k) in self.ins.iter_mut().zip(&self.in_cols) {
            *v = iv[k];
        }
        for (v, &k) in self.outs.iter_mut().zip(&self.out_cols) {
            *v = ov[k];
        }
        self.w.push(&self.ins, &self.outs)
    }

    /// Cycles written so far.
    pub fn cycles(&self) -> u64 {
        self.w.cycles()
    }

    /// Flushes and closes the file.
    pub fn finish(self) -> Result<VectorFile, FlowError> {
        self.w.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::vectors::ports;

    /// Distinct values per field, so a swapped column shows.
    fn sample() -> (CoreIn, CoreOut) {
        let i = CoreIn {
            rst: true,
            enc_a: false,
            enc_b: true,
            emif_ce_n: false,
            emif_aoe_n: true,
            emif_are_n: false,
            emif_awe_n: true,
            emif_ea: 0x15,
            emif_ed_in: 0xdead_beef,
        };
        let o = CoreOut {
            emif_ed_out: 0x0123_4567,
            emif_ed_oe: true,
            dac_sclk: false,
            dac_sync_n: true,
            dac_sdin: false,
            dsp_irq: true,
            drv_enable: false,
        };
        (i, o)
    }

    #[test]
    fn columns_follow_the_design_order_by_name() {
        let (i, o) = sample();
        // a permuted interface: columns are found by name, not position
        let d = DesignPorts::new(
            TOP,
            "clk",
            ports(&[("emif_ed_in", 32), ("emif_ea", 5), ("rst", 1), ("enc_b", 1)]).unwrap(),
            ports(&[("dsp_irq", 1), ("emif_ed_out", 32), ("dac_sync_n", 1)]).unwrap(),
        )
        .unwrap();
        let path = std::env::temp_dir().join(format!("core_io_{}.hex", std::process::id()));
        let mut w = CoreVectorWriter::create(&path, &d).unwrap();
        w.push(&i, &o).unwrap();
        assert_eq!(w.cycles(), 1);
        let f = w.finish().unwrap();
        let text = std::fs::read_to_string(&f.path).unwrap();
        std::fs::remove_file(&f.path).unwrap();
        assert_eq!(text, "deadbeef 15 1 1 1 01234567 1\n");
        assert_eq!(in_value(&i, "emif_ea"), Some(0x15));
        assert_eq!(out_value(&o, "dac_sync_n"), Some(1));
        assert_eq!(in_value(&i, "clk"), None);
        assert_eq!(out_value(&o, "rst"), None);
    }

    #[test]
    fn unknown_ports_are_named() {
        let d = DesignPorts::new(
            TOP,
            "clk",
            ports(&[("rst", 1), ("enc_z", 1)]).unwrap(),
            ports(&[("dsp_irq", 1)]).unwrap(),
        )
        .unwrap();
        assert_eq!(
            check_ports(&d).unwrap_err().to_string(),
            "port `enc_z`: input unknown to the model's CoreIn (SPEC §2 names expected)"
        );
        let d = DesignPorts::new(
            TOP,
            "clk",
            ports(&[("rst", 1)]).unwrap(),
            ports(&[("dsp_irq", 1), ("led", 1)]).unwrap(),
        )
        .unwrap();
        assert_eq!(
            check_ports(&d).unwrap_err().to_string(),
            "port `led`: output unknown to the model's CoreOut (SPEC §2 names expected)"
        );
    }

    #[test]
    fn emitted_core_ports_are_the_models() {
        let cfg = CoreConfig::default();
        let (v, x) = emit_core(&cfg, &core_header("t", &cfg)).unwrap();
        for e in [&v, &x] {
            let d = emitted::design_ports(e).unwrap();
            let ins: Vec<&str> = d.inputs.iter().map(|p| p.name.as_str()).collect();
            let outs: Vec<&str> = d.outputs.iter().map(|p| p.name.as_str()).collect();
            assert_eq!((d.top.as_str(), d.clock.as_str()), (TOP, "clk"));
            let mut a = ins.clone();
            a.sort_unstable();
            let mut b = IN_PORTS.to_vec();
            b.sort_unstable();
            assert_eq!(a, b);
            let mut a = outs.clone();
            a.sort_unstable();
            let mut b = OUT_PORTS.to_vec();
            b.sort_unstable();
            assert_eq!(a, b);
        }
    }
}
