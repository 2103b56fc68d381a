//! Synthesis figures: iCE40 HX8K (Yosys + nextpnr) and Xilinx 7-series (Yosys).
//!
//! ```text
//!   Verilog ─ yosys synth_ice40 -top TOP -json ice40.json ─ stat ─► SB_LUT4, SB_DFF*, SB_CARRY, SB_RAM40_4K
//!                 └─ nextpnr-ice40 --hx8k --package ct256 --freq 90 ─► Fmax (each clock's last "Max frequency" = post-route)
//!   Verilog ─ yosys synth_xilinx -top TOP (family xc7) ─ stat ──────► LUT1..6, FD*, CARRY4, RAMB*, DSP48E1
//! ```
//!
//! Counting rules (from Yosys `stat` after synthesis, flattened top):
//! - iCE40 flip-flops = every cell whose type starts with `SB_DFF`; LUTs =
//!   `SB_LUT4`; carry = `SB_CARRY`; RAM = `SB_RAM40_4K*`.
//! - Xilinx LUTs = `LUT1`..`LUT6` (+ `LUT6_2`); flip-flops = `FDRE FDSE FDCE
//!   FDPE`; carry = `CARRY4`; block RAM = `RAMB18E1 RAMB36E1`; DSP = `DSP48E1`.
//! - Fmax = the smallest over clocks of each clock's last (post-route)
//!   nextpnr figure ([`pnr::parse_fmax`]). The I/O pins are left unconstrained (nextpnr places them).
//! - With several seeds ([`synth_report_seeds`], [`super::pnr`]) the
//!   design's Fmax and critical path are those of the worst seed; every
//!   seed's figure is kept in [`SynthReport::seeds`].
//!
//! These are printed figures (`jcservo synth`), not timed tests.

use super::pnr::{self, SeedRun};
use super::{abs_paths, check_ident, run_tool, FlowError, WorkDir};
use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

/// Resource and timing figures of one design.
#[derive(Clone, Debug, Default)]
pub struct SynthReport {
    /// Top module.
    pub top: String,
    /// iCE40 4-input LUTs (`SB_LUT4`).
    pub ice40_luts: u64,
    /// iCE40 flip-flops (`SB_DFF*`).
    pub ice40_ffs: u64,
    /// iCE40 carry cells (`SB_CARRY`).
    pub ice40_carry: u64,
    /// iCE40 RAM blocks (`SB_RAM40_4K*`).
    pub ice40_ram: u64,
    /// Logic cells used after place and route, and the device's total.
    pub ice40_lcs: Option<(u64, u64)>,
    /// Achieved Fmax in MHz after routing (smallest over clocks; with
    /// several seeds, the worst seed's).
    pub fmax_mhz: f64,
    /// Every nextpnr seed's figures, in seed order.
    pub seeds: Vec<SeedRun>,
    /// Target frequency in MHz.
    pub target_mhz: f64,
    /// The routed critical path of the (last) clock of the worst seed:
    /// start cell, end cell, and nextpnr's "x ns logic, y ns routing" summary.
    pub critical_path: Option<(String, String, String)>,
    /// Xilinx LUTs.
    pub xilinx_luts: u64,
    /// Xilinx flip-flops.
    pub xilinx_ffs: u64,
    /// Xilinx `CARRY4` cells.
    pub xilinx_carry4: u64,
    /// Xilinx block RAMs.
    pub xilinx_bram: u64,
    /// Xilinx DSP slices.
    pub xilinx_dsp: u64,
    /// Wall-clock seconds of the whole flow.
    pub seconds: f64,
}

impl SynthReport {
    /// Whether the achieved Fmax reaches the target.
    pub fn meets_timing(&self) -> bool {
        self.fmax_mhz >= self.target_mhz
    }

    /// Minimum, median and maximum Fmax over [`seeds`](Self::seeds).
    pub fn fmax_spread(&self) -> Option<(f64, f64, f64)> {
        let v: Vec<f64> = self.seeds.iter().map(|s| s.fmax_mhz).collect();
        pnr::min_median_max(&v)
    }
}

impl fmt::Display for SynthReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "synthesis of `{}`", self.top)?;
        writeln!(
            f,
            "  iCE40 HX8K (ct256), yosys synth_ice40 + nextpnr-ice40:"
        )?;
        writeln!(f, "    LUTs (SB_LUT4)          {:>7}", self.ice40_luts)?;
        writeln!(f, "    flip-flops (SB_DFF*)    {:>7}", self.ice40_ffs)?;
        writeln!(f, "    carry cells (SB_CARRY)  {:>7}", self.ice40_carry)?;
        writeln!(f, "    RAM blocks (SB_RAM40)   {:>7}", self.ice40_ram)?;
        if let Some((u, t)) = self.ice40_lcs {
            writeln!(f, "    logic cells (placed)    {u:>7} / {t}")?;
        }
        writeln!(
            f,
            "    Fmax                    {:>7.2} MHz ({} at {:.0} MHz)",
            self.fmax_mhz,
            if self.meets_timing() { "PASS" } else { "FAIL" },
            self.target_mhz
        )?;
        if let Some((from, to, delay)) = &self.critical_path {
            writeln!(f, "    critical path           {from} -> {to} ({delay})")?;
        }
        if self.seeds.len() > 1 {
            if let Some((lo, med, hi)) = self.fmax_spread() {
                writeln!(
                    f,
                    "    Fmax over seeds 1..{}    min {lo:.2} / median {med:.2} / max {hi:.2} MHz",
                    self.seeds.len()
                )?;
            }
            for s in &self.seeds {
                write!(f, "      seed {:>2}  {:>7.2} MHz", s.seed, s.fmax_mhz)?;
                if let Some((from, to, delay)) = &s.critical_path {
                    write!(f, "  {from} -> {to} ({delay})")?;
                }
                writeln!(f)?;
            }
        }
        writeln!(f, "  Xilinx 7-series, yosys synth_xilinx:")?;
        writeln!(f, "    LUTs                    {:>7}", self.xilinx_luts)?;
        writeln!(f, "    flip-flops              {:>7}", self.xilinx_ffs)?;
        writeln!(f, "    CARRY4                  {:>7}", self.xilinx_carry4)?;
        writeln!(f, "    block RAM               {:>7}", self.xilinx_bram)?;
        writeln!(f, "    DSP48E1                 {:>7}", self.xilinx_dsp)?;
        write!(f, "  ({:.1} s)", self.seconds)
    }
}

/// Cell-type counts from the last module section of a Yosys `stat` text.
pub fn parse_stat(text: &str) -> BTreeMap<String, u64> {
    let mut cells = BTreeMap::new();
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with("===") {
            cells.clear();
            continue;
        }
        let mut it = t.split_whitespace();
        if let (Some(name), Some(n), None) = (it.next(), it.next(), it.next()) {
            if name
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_uppercase() || c == '$')
            {
                if let Ok(n) = n.parse::<u64>() {
                    cells.insert(name.to_string(), n);
                }
            }
        }
    }
    cells
}

fn sum(cells: &BTreeMap<String, u64>, pred: impl Fn(&str) -> bool) -> u64 {
    cells.iter().filter(|(k, _)| pred(k)).map(|(_, v)| v).sum()
}

/// Runs the iCE40 and Xilinx flows on the Verilog `files` with top `top`
/// (nextpnr seed 1).
pub fn synth_report(files: &[PathBuf], top: &str) -> Result<SynthReport, FlowError> {
    synth_report_seeds(files, top, 1)
}

/// [`synth_report`] with nextpnr seeds `1..=seeds` ([`pnr::run_seeds`]);
/// `seeds` must be in `1..=`[`pnr::MAX_SEEDS`].
pub fn synth_report_seeds(
    files: &[PathBuf],
    top: &str,
    seeds: u32,
) -> Result<SynthReport, FlowError> {
    check_ident("top", top)?;
    pnr::check_seeds(seeds)?;
    let t0 = std::time::Instant::now();
    let wd = WorkDir::new(&format!("synth-{top}"))?;
    let src = abs_paths(files)?.join(" ");
    let keep_err = |wd: WorkDir, e: FlowError| {
        wd.keep();
        e
    };
    // ── iCE40
    let ys = wd.write(
        "ice40.ys",
        &format!("read_verilog -noautowire {src}\nsynth_ice40 -top {top} -json ice40.json\ntee -o stat_ice40.txt stat\n"),
    )?;
    let run = run_tool(
        wd.path(),
        "ice40.log",
        "yosys",
        &["-q".into(), "-s".into(), ys.to_string_lossy().into_owned()],
    )?;
    if let Err(e) = run.check() {
        return Err(keep_err(wd, e));
    }
    let stat_path = wd.path().join("stat_ice40.txt");
    let stat = std::fs::read_to_string(&stat_path).map_err(super::io_err(&stat_path))?;
    let c = parse_stat(&stat);
    let mut r = SynthReport {
        top: top.to_string(),
        ice40_luts: sum(&c, |k| k == "SB_LUT4"),
        ice40_ffs: sum(&c, |k| k.starts_with("SB_DFF")),
        ice40_carry: sum(&c, |k| k == "SB_CARRY"),
        ice40_ram: sum(&c, |k| k.starts_with("SB_RAM40_4K")),
        target_mhz: pnr::PNR_TARGET_MHZ,
        ..SynthReport::default()
    };
    let runs = match pnr::run_seeds(wd.path(), seeds) {
        Ok(r) => r,
        Err(e) => return Err(keep_err(wd, e)),
    };
    let worst = runs
        .iter()
        .min_by(|a, b| a.fmax_mhz.total_cmp(&b.fmax_mhz))
        .expect("at least one seed");
    r.fmax_mhz = worst.fmax_mhz;
    r.critical_path = worst.critical_path.clone();
    r.ice40_lcs = runs[0].lcs;
    r.seeds = runs;
    // ── Xilinx 7-series
    let ys = wd.write(
        "xilinx.ys",
        &format!("read_verilog -noautowire {src}\nsynth_xilinx -top {top} -flatten\ntee -o stat_xilinx.txt stat\n"),
    )?;
    let run = run_tool(
        wd.path(),
        "xilinx.log",
        "yosys",
        &["-q".into(), "-s".into(), ys.to_string_lossy().into_owned()],
    )?;
    if let Err(e) = run.check() {
        return Err(keep_err(wd, e));
    }
    let stat_path = wd.path().join("stat_xilinx.txt");
    let stat = std::fs::read_to_string(&stat_path).map_err(super::io_err(&stat_path))?;
    let c = parse_stat(&stat);
    r.xilinx_luts = sum(&c, |k| k.starts_with("LUT") && k.len() >= 4);
    r.xilinx_ffs = sum(&c, |k| matches!(k, "FDRE" | "FDSE" | "FDCE" | "FDPE"));
    r.xilinx_carry4 = sum(&c, |k| k == "CARRY4");
    r.xilinx_bram = sum(&c, |k| k.starts_with("RAMB"));
    r.xilinx_dsp = sum(&c, |k| k.starts_with("DSP48"));
    r.seconds = t0.elapsed().as_secs_f64();
    Ok(r)
}
