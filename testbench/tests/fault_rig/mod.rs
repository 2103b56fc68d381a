//! Shared helpers of `cosim_fault_injection.rs`: the rig's runs, the
//! receiver's frames, and the closed-form checks (coasting plant, jerk bound).

use std::f64::consts::TAU;
use std::sync::OnceLock;

use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_regs as regs;
use jcservo_testbench::closed_loop::{LawConfig, LoopConfig};
use jcservo_testbench::cosim::config::CosimConfig;
use jcservo_testbench::cosim::run::{run, CosimRun, CosimStats};
use jcservo_testbench::fpga::DacFrame;

/// FPGA clock, Hz (SPEC §1).
pub const CLK: f64 = 90e6;
/// Sample period, cycles (SPEC §1).
pub const PERIOD: u64 = 8192;
/// Sample period, s.
pub const TS: f64 = PERIOD as f64 / CLK;
/// rad per count (SPEC §1: 2¹⁸ counts/rev).
pub const Q: f64 = TAU / 262144.0;
/// The thesis plant (SPEC §1).
pub const A: f64 = 0.001642;
pub const B: f64 = 180.5;
pub const MID: u32 = regs::DAC_MIDSCALE as u32;
/// One DAC frame: 24 SCLK periods of 4 clock cycles (SPEC §2 defaults).
pub const FRAME_CYCLES: u64 = 24 * 4;

pub fn cosim(cfg: &CosimConfig) -> CosimRun {
    let core = JcservoCore::new(&CoreConfig::default()).unwrap();
    run(cfg, core, None, &mut |_| {}).unwrap().0
}

/// The thesis step (r = 2 rad, k = 1024) through the rig, `duration` s.
pub fn thesis(duration: f64) -> CosimConfig {
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    lp.duration = duration;
    CosimConfig::new(lp)
}

/// Holding position (r = 0) at θ0, `duration` s.
pub fn hold(theta0: f64, duration: f64) -> CosimConfig {
    let mut cfg = thesis(duration);
    cfg.lp.r = 0.0;
    cfg.lp.plant.theta0 = theta0;
    cfg
}

/// The unfaulted full thesis step, 0.6 s, shared by the cases.
pub fn baseline() -> &'static CosimRun {
    static RUN: OnceLock<CosimRun> = OnceLock::new();
    RUN.get_or_init(|| cosim(&thesis(0.6)))
}

pub fn cycle(t: f64) -> u64 {
    (t * CLK).round() as u64
}

/// First row at or after cycle c.
pub fn row_at(run: &CosimRun, c: u64) -> usize {
    run.regs.irq_cycle.iter().position(|&i| i >= c).unwrap()
}

pub fn data_frames(run: &CosimRun) -> impl Iterator<Item = &DacFrame> {
    run.frames
        .iter()
        .filter(|f| f.cmd == regs::DAC_CMD_WRITE_UPDATE)
}

/// The first midscale data frame completed after cycle c.
pub fn midscale_after(run: &CosimRun, c: u64) -> Option<&DacFrame> {
    data_frames(run).find(|f| f.cycle > c && u32::from(f.data) == MID)
}

/// No protocol or bus errors, every data frame within DAC_LIMIT (SPEC §2).
pub fn assert_clean(s: &CosimStats, run: &CosimRun) {
    assert!(s.dac_errors.is_empty(), "{:?}", s.dac_errors);
    assert!(s.bus_errors.is_empty(), "{:?}", s.bus_errors);
    for f in data_frames(run) {
        let off = u32::from(f.data).abs_diff(MID);
        assert!(
            off <= u32::from(regs::DAC_LIMIT_RESET),
            "code {:#06x} at cycle {} beyond DAC_LIMIT",
            f.data,
            f.cycle
        );
    }
}

/// Largest change between consecutive data frames completed before cycle c.
pub fn max_step_before(run: &CosimRun, c: u64) -> u32 {
    let codes: Vec<u32> = data_frames(run)
        .filter(|f| f.cycle < c)
        .map(|f| u32::from(f.data))
        .collect();
    codes
        .windows(2)
        .map(|w| w[0].abs_diff(w[1]))
        .max()
        .unwrap_or(0)
}

/// After the drive fell at cycle `off`, the plant coasts: θ̈ = −a·θ̇ (no
/// torque, no disturbance), so θ̇(t) = θ̇_off·e^{−a(t − t_off)} and θ moves by
/// θ̇_off·(1 − e^{−aΔt})/a. Checked at every row from `from` on.
pub fn assert_coasts(run: &CosimRun, off: u64, from: usize) {
    assert_coasts_between(run, off, from, run.trace.t.len());
}

/// [`assert_coasts`] on rows `from..to`.
pub fn assert_coasts_between(run: &CosimRun, off: u64, from: usize, to: usize) {
    let tr = &run.trace;
    let t_off = off as f64 / CLK;
    // the state at the drive-off instant, from the first coasting row back
    let dt0 = tr.t[from] - t_off;
    let w_off = tr.omega[from] * (A * dt0).exp();
    let th_off = tr.theta[from] - w_off * (1.0 - (-A * dt0).exp()) / A;
    assert!(from < to);
    for k in from..to {
        let dt = tr.t[k] - t_off;
        let w = w_off * (-A * dt).exp();
        let th = th_off + w_off * (1.0 - (-A * dt).exp()) / A;
        assert!(
            (tr.omega[k] - w).abs() <= 1e-9 * w_off.abs().max(1.0),
            "row {k}: θ̇ {} vs coasting {w}",
            tr.omega[k]
        );
        assert!(
            (tr.theta[k] - th).abs() <= 1e-9,
            "row {k}: θ {} vs {th}",
            tr.theta[k]
        );
    }
}

/// Largest code change per sample the law can ask for: |Δu*| ≤ k·Ts/b
/// (u* = (a·θ̇ + r̈ − z)/b, |ż| ≤ k, a·Δθ̇ negligible, r̈ = 0 for a step),
/// in DAC LSBs (20 V / 2¹⁶), rounded codes: ⌈k·Ts/(b·LSB)⌉.
pub fn jerk_code_step(k: f64) -> u32 {
    (k * TS / B / regs::DAC_LSB_V).ceil() as u32
}

/// Rows in which the monitor (or anything) stopped the drive.
pub fn assert_no_trip(r: &CosimRun, what: &str) {
    assert_clean(&r.stats, r);
    assert_eq!(r.stats.firmware_fault, None, "{what}");
    assert_eq!(r.stats.drive_off_cycles, Vec::<u64>::new(), "{what}");
    assert!(r.regs.drv_enable[1..].iter().all(|&d| d == 1), "{what}");
    assert_eq!(r.stats.final_state, "running", "{what}");
}
