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
//! * A column is found by its port name: inputs in [`CoreIn::PORTS`],
//!   outputs in [`CoreOut::PORTS`]; a design port that is neither is an error naming it
//!   ([`check_ports`]), so a renamed port never silently reads 0.
//! * Booleans are 1-bit columns (`true` = 1); `emif_ea` and the data buses
//!   are their integer values, which must fit the port's width.
//! * The clock is not a column (the benches generate it).

use super::tb::DesignPorts;
use super::vectors::{VectorFile, VectorWriter};
use super::{emitted, FlowError};
use crate::emit::{self, Emitted, Header, Lang};
use jcservo_model::config::CoreConfig;
use jcservo_model::core::{CoreIn, CoreOut, Port};
use std::path::{Path, PathBuf};

/// Top module/entity name of the emitted core.
pub use jcservo_model::core::TOP;

/// The names of `ports`, in order.
fn names(ports: &[Port]) -> impl Iterator<Item = &'static str> + '_ {
    ports.iter().map(|p| p.name)
}

/// Column indices of `d`'s ports into [`CoreIn::values`]/[`CoreOut::values`]; an error
/// names the first port the model does not have.
fn columns(d: &DesignPorts) -> Result<(Vec<usize>, Vec<usize>), FlowError> {
    let find = |ports: &[Port], p: &str, what: &str, ty: &str| {
        names(ports)
            .position(|n| n == p)
            .ok_or_else(|| FlowError::BadPort {
                port: p.to_string(),
                msg: format!("{what} unknown to the model's {ty} (SPEC §2 names expected)"),
            })
    };
    let ins = d
        .inputs
        .iter()
        .map(|p| find(&CoreIn::PORTS, &p.name, "input", "CoreIn"))
        .collect::<Result<_, _>>()?;
    let outs = d
        .outputs
        .iter()
        .map(|p| find(&CoreOut::PORTS, &p.name, "output", "CoreOut"))
        .collect::<Result<_, _>>()?;
    Ok((ins, outs))
}

/// The model's inputs from one vector row of `d` (its input columns in
/// order, `row`); every input port of `d` must be one of the model's.
pub fn core_in_of(d: &DesignPorts, row: &[u32]) -> Result<CoreIn, FlowError> {
    let (ins, _) = columns(d)?;
    let mut v = CoreIn::default().values();
    for (&k, &x) in ins.iter().zip(row) {
        v[k] = x;
    }
    Ok(CoreIn::from_values(&v))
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

/// The core's HDL for `cfg` in each of `langs` (in the emitter's order,
/// Verilog first), top [`TOP`], every file headed by `header` (for
/// `jcservo gen`: [`core_header`] with its generator id).
pub fn emit_core_langs(
    cfg: &CoreConfig,
    langs: &[Lang],
    header: &Header,
) -> Result<Vec<Emitted>, String> {
    let hdl = crate::core::JcservoCore::new(cfg).map_err(|e| e.to_string())?;
    let names = crate::blocks::core_module_names();
    let docs = crate::blocks::core_field_docs()?;
    let all = emit::emit_all_named(&hdl, TOP, header, &names, &docs)
        .map_err(|e| format!("HDL generation: {e}"))?;
    Ok(all
        .into_iter()
        .filter(|e| langs.contains(&e.lang))
        .collect())
}

/// Both languages of the core for `cfg`, Verilog first: [`emit_core_langs`].
pub fn emit_core_all(cfg: &CoreConfig, header: &Header) -> Result<Vec<Emitted>, String> {
    emit_core_langs(cfg, &[Lang::Verilog, Lang::Vhdl], header)
}

/// Both languages of the core for `cfg` (Verilog, VHDL): [`emit_core_langs`].
pub fn emit_core(cfg: &CoreConfig, header: &Header) -> Result<(Emitted, Emitted), String> {
    let mut e = emit_core_langs(cfg, &[Lang::Verilog, Lang::Vhdl], header)?.into_iter();
    let v = e.next().ok_or("HDL generation: no Verilog")?;
    let x = e.next().ok_or("HDL generation: no VHDL")?;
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
        let (iv, ov) = (i.values(), o.values());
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

    /// Distinct values per port, so a swapped column shows.
    fn sample() -> (CoreIn, CoreOut) {
        let i = CoreIn::from_values(&[1, 0, 1, 0, 1, 0, 1, 0x15, 0xdead_beef, 1, 0]);
        let o = CoreOut::from_values(&[0x0123_4567, 1, 0, 1, 0, 1, 0, 1, 0]);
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
        let back = core_in_of(&d, &[0xdead_beef, 0x15, 1, 1]).unwrap();
        let idle = CoreIn::default();
        assert_eq!(
            back,
            CoreIn {
                emif_ed_in: 0xdead_beef,
                emif_ea: 0x15,
                rst: true,
                enc_b: true,
                ..idle
            }
        );
    }

    #[test]
    fn unknown_ports_are_named() {
        let d = DesignPorts::new(
            TOP,
            "clk",
            ports(&[("rst", 1), ("enc_q", 1)]).unwrap(),
            ports(&[("dsp_irq", 1)]).unwrap(),
        )
        .unwrap();
        assert_eq!(
            check_ports(&d).unwrap_err().to_string(),
            "port `enc_q`: input unknown to the model's CoreIn (SPEC §2 names expected)"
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
            let mut b: Vec<&str> = names(&CoreIn::PORTS).collect();
            b.sort_unstable();
            assert_eq!(a, b);
            let mut a = outs.clone();
            a.sort_unstable();
            let mut b: Vec<&str> = names(&CoreOut::PORTS).collect();
            b.sort_unstable();
            assert_eq!(a, b);
        }
    }
}
