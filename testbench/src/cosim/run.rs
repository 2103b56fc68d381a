//! The closed loop through the core: one run of plant → encoder → core →
//! firmware over the EMIF → DAC → plant, at the FPGA clock.
//!
//! ```text
//!  reset (rst high) ─► firmware.start(): ID, DAC_LIMIT, WATCHDOG, CONTROL
//!  loop:
//!    idle until dsp_irq rises (cycle c_k, t_k = c_k/f)      ← the plant state of row k
//!    idle irq_latency
//!    firmware.sample(): 5 EMIF reads (setup/strobe/hold each)
//!    firmware.compute(): front end → law + observer → code (or a fault)
//!    idle compute
//!    firmware.actuate(): DAC_CODE write → the core sends the frame → SYNC↑ → v_dac
//! ```
//!
//! # What a row holds
//! Row k of the [`Trace`] is the plant at t_k (the `dsp_irq` edge), what the
//! firmware computed in that interrupt (u*, d̂, ρ, …), `u` = the voltage of
//! the code it wrote (0 when it wrote none), the plant's mean acceleration
//! over [t_k, t_k+1) (from θ̇ at both ends) and the mean disturbance over it.
//! [`RegTrace`] has the raw registers read and the DAC state.
//!
//! Idle waits fast-forward the core with [`CosimConfig::fast_forward`]
//! (default on; [`super::world`] has the rules): same results, far fewer
//! core calls ([`CosimRun::core_calls`]).
//!
//! # Faults
//! [`LoopFault`]s are applied at the first interrupt at or after their time;
//! encoder faults act through [`super::motion::Motion`]. [`CosimStats`]
//! records when the core's FAULT and the firmware's fault were first seen and
//! when `drv_enable` fell.
//!
//! # What the receiver and the bus saw
//! [`CosimRun::frames`] is every DAC frame the SPI receiver decoded, with the
//! cycle of its SYNC↑; [`RegTrace::dac_write_cycle`] the cycle each row's
//! DAC_CODE write took effect in the core. After the last row the rig reads
//! STATUS, QUAD_ERRORS and CONTROL once more over the EMIF, as a debugger on
//! the DSP's bus would ([`CosimStats::end_status`], …): reads have no side
//! effects (SPEC §2), and this also works after the firmware hung.
//!
//! # The bus log
//! With [`CosimConfig::record_bus`], [`CosimRun::bus`] holds every EMIF
//! access of the run in bus order, each with its start cycle and the value
//! read or written: the start-up (ID read, DAC_LIMIT, WATCHDOG, CONTROL
//! writes), per interrupt the re-arm writes if any, the five snapshot reads
//! and the fault or DAC_CODE writes, and the three end-of-run reads. It is
//! not decimated by `record_every`. With the DAC frames and their cycles it
//! is what a second core backend must reproduce bit for bit:
//!
//! ```text
//!   bus:    cycle  R/W  addr  value      frames:  cycle(SYNC↑)  cmd  data
//!           4      R    0x00  0x4A435356          …
//!           13     W    0x09  DAC_LIMIT
//!           …
//! ```

use jcservo_dsp::dob::Dob;
use jcservo_dsp::firmware::{FaultCause, Firmware, FirmwareConfig, State};
use jcservo_dsp::frontend::Frontend;
use jcservo_dsp::monitor::Monitor;
use jcservo_dsp::output::code_to_volts;
use jcservo_model::core::CoreIn;
use jcservo_model::cycle::CoreCycle;
use serde::Serialize;

use super::config::{CosimConfig, LoopFault};
use super::motion::Motion;
use super::world::{BusOp, CycleHook, EmifMaster, World};
use crate::closed_loop::{counts_of, row, Trace};
use crate::fpga::DacFrame;

/// The raw side of each row.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RegTrace {
    /// POSITION read.
    pub position: Vec<i32>,
    /// VELOCITY read.
    pub velocity: Vec<i32>,
    /// STATUS read.
    pub status: Vec<u32>,
    /// EDGE_TIME read.
    pub edge_time: Vec<u32>,
    /// TICK_TIME read.
    pub tick_time: Vec<u32>,
    /// DAC_CODE written (0x8000 also when none was written).
    pub dac_code: Vec<u32>,
    /// DAC output at t_k, V.
    pub v_dac: Vec<f64>,
    /// `drv_enable` at t_k.
    pub drv_enable: Vec<u32>,
    /// The `dsp_irq` edge cycle of the row.
    pub irq_cycle: Vec<u64>,
    /// Cycle in which the core took the row's DAC_CODE write (the first
    /// cycle `emif_awe_n` is high again); 0 when the row wrote none.
    pub dac_write_cycle: Vec<u64>,
}

/// Interrupt-to-DAC-update latency, µs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Latency {
    /// Shortest.
    pub min_us: Option<f64>,
    /// Mean.
    pub mean_us: Option<f64>,
    /// Longest.
    pub max_us: Option<f64>,
    /// Samples measured.
    pub count: u64,
}

/// Counts and events of a run.
///
/// Serialized (`jcservo cosim`'s `summary.json` flattens it): the counts,
/// protocol errors and latency; the fault and end-of-run details are not,
/// the summary reports them grouped (its `faults`).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct CosimStats {
    /// Core backend.
    pub backend: String,
    /// Clock cycles run.
    pub cycles: u64,
    /// `dsp_irq` rising edges.
    pub irqs: u64,
    /// Interrupt handlers run.
    pub isr_runs: u64,
    /// DAC frames received (all commands).
    pub frames: u64,
    /// Control-register frames among them.
    pub control_frames: u64,
    /// Write-and-update frames among them.
    pub data_frames: u64,
    /// DAC protocol violations seen by the receiver.
    pub dac_errors: Vec<String>,
    /// EMIF read-data errors.
    pub bus_errors: Vec<String>,
    /// Interrupt → DAC update (SYNC↑ of the frame with that sample's code).
    pub latency: Latency,
    /// Largest |code − 0x8000| sent in a data frame.
    pub max_code_offset: u32,
    /// Largest change between consecutive data frames' codes.
    pub max_code_step: u32,
    /// First time the core's STATUS.FAULT was read, s.
    #[serde(skip_serializing)]
    pub core_fault_at: Option<f64>,
    /// STATUS at that read.
    #[serde(skip_serializing)]
    pub core_fault_status: Option<u32>,
    /// First firmware fault, s.
    #[serde(skip_serializing)]
    pub firmware_fault_at: Option<f64>,
    /// Its cause.
    #[serde(skip_serializing)]
    pub firmware_fault: Option<String>,
    /// Times `drv_enable` fell, s.
    #[serde(skip_serializing)]
    pub drive_off_at: Vec<f64>,
    /// Cycles in which `drv_enable` was first seen low after being high.
    #[serde(skip_serializing)]
    pub drive_off_cycles: Vec<u64>,
    /// Firmware state at the end.
    #[serde(skip_serializing)]
    pub final_state: String,
    /// STATUS read by the last interrupt.
    #[serde(skip_serializing)]
    pub final_status: u32,
    /// STATUS read over the EMIF after the last row.
    #[serde(skip_serializing)]
    pub end_status: u32,
    /// QUAD_ERRORS read over the EMIF after the last row.
    #[serde(skip_serializing)]
    pub end_quad_errors: u32,
    /// CONTROL read over the EMIF after the last row.
    #[serde(skip_serializing)]
    pub end_control: u32,
}

/// Everything a run produced.
#[derive(Debug, Clone)]
pub struct CosimRun {
    /// Per-sample signals (the floating loop's columns).
    pub trace: Trace,
    /// Raw registers and DAC state per row.
    pub regs: RegTrace,
    /// Counts and events.
    pub stats: CosimStats,
    /// Every frame the DAC's receiver decoded, in order (control and data).
    pub frames: Vec<DacFrame>,
    /// Every EMIF access in bus order (empty unless
    /// [`CosimConfig::record_bus`]; see the [module docs](self)).
    pub bus: Vec<BusOp>,
    /// Calls of the core in the `stats.cycles` cycles (as many as cycles
    /// without fast-forward): the work done, not a result, so it is not in
    /// `stats`.
    pub core_calls: u64,
}

fn describe(c: FaultCause) -> String {
    match c {
        FaultCause::Core { status } => format!("core fault, STATUS = {status:#06x}"),
        FaultCause::Law => "non-finite value from the law or the observer".into(),
        FaultCause::Implausible => {
            "measured motion implausible for the applied voltage (encoder lost?)".into()
        }
    }
}

/// Builds the firmware a run uses.
pub fn firmware(cfg: &CosimConfig) -> Result<Firmware<Option<Dob>>, String> {
    let m = cfg.lp.model().map_err(|e| e.to_string())?;
    let ctl = cfg.lp.controller(None).map_err(|e| e.to_string())?;
    let delay = (cfg.expected_delay_cycles() as f64 / f64::from(cfg.core.clk_hz)) as f32;
    let mut fc = cfg.lp.frontend_config();
    fc.home = super::super::closed_loop::encoder_count(cfg.lp.plant.theta0);
    fc.chain.dac_delay = delay;
    let fe = Frontend::new(fc, m).map_err(|e| e.to_string())?;
    let mon = match &cfg.monitor {
        Some(mc) => Some(Monitor::new(*mc, m).map_err(|e| e.to_string())?),
        None => None,
    };
    let fw_cfg = FirmwareConfig {
        vel_mode: cfg.vel_mode,
        qerr_fault: cfg.qerr_fault,
        dac_limit: jcservo_regs::DAC_LIMIT_RESET,
        watchdog: cfg.watchdog,
        actuation_delay: delay,
    };
    Ok(Firmware::new(fw_cfg, ctl, fe, mon))
}

/// Runs the co-simulation on `core`, with an optional per-cycle `hook`
/// (waveforms), reporting progress (0..=1) about every 1 %.
pub fn run<C: CoreCycle>(
    cfg: &CosimConfig,
    core: C,
    hook: Option<Box<dyn CycleHook>>,
    progress: &mut dyn FnMut(f64),
) -> Result<(CosimRun, Option<Box<dyn CycleHook>>), String> {
    cfg.validate()?;
    let clock = f64::from(cfg.core.clk_hz);
    let motion = Motion::new(&cfg.lp.plant, &cfg.encoder, clock)?;
    let backend = core.backend().to_string();
    let mut world = World::new(
        core,
        motion,
        cfg.lp.disturbance.clone(),
        cfg.lp.plant.u_max,
        u64::from(cfg.core.sample_div / 16).max(1),
        clock,
    );
    world.set_settling((cfg.dac_settling * clock).round() as u64);
    world.set_hook(hook);
    world.set_fast_forward(cfg.fast_forward);
    let mut fw = firmware(cfg)?;
    let t = cfg.timing;
    let end = (cfg.lp.duration * clock).round() as u64;
    let period = u64::from(cfg.core.sample_div);

    let mut bus_log = cfg.record_bus.then(Vec::new);
    // --- reset and start-up ---
    for _ in 0..cfg.reset_cycles {
        world.step(CoreIn {
            rst: true,
            ..CoreIn::default()
        });
    }
    {
        let mut bus = EmifMaster {
            world: &mut world,
            read: t.read,
            write: t.write,
            log: Vec::new(),
        };
        let started = fw.start(&mut bus).map_err(|e| e.to_string());
        keep(&mut bus_log, &mut bus.log);
        started?;
    }

    let n_est = (end / period) as usize + 1;
    let every = cfg.lp.record_every.max(1) as usize;
    let mut tr = Trace::new(
        cfg.lp.ts,
        cfg.lp.record_every,
        cfg.lp.plant.theta0,
        cfg.lp.reference.first_move_end(),
    );
    tr.reserve((n_est / every).min(1 << 21));
    let mut regs = RegTrace::default();
    let mut stats = CosimStats {
        backend,
        ..CosimStats::default()
    };
    let mut faults: Vec<(LoopFault, bool)> = cfg.faults.iter().map(|f| (*f, false)).collect();
    let mut hung = false;
    let mut pending_latency: Option<(u64, u64)> = None; // (irq cycle, write cycle)
    let mut lat_sum = 0.0;
    let mut last_code: Option<u32> = None;
    let mut prev: Option<(crate::closed_loop::Row, f64)> = None; // row, ω at its start
    let mut k = 0usize;
    let step_every = (n_est / 100).max(1);
    let mut last_status = 0u32;

    loop {
        let Some(irq) = world.wait_irq(2 * period) else {
            return Err(format!(
                "the core raised no dsp_irq within {} cycles of cycle {}",
                2 * period,
                world.cycle
            ));
        };
        // account DAC updates of the last period
        for (c, f) in world.updates.drain(..) {
            let code = u32::from(f.data);
            let off = code.abs_diff(0x8000);
            stats.max_code_offset = stats.max_code_offset.max(off);
            if let Some(l) = last_code {
                stats.max_code_step = stats.max_code_step.max(code.abs_diff(l));
            }
            last_code = Some(code);
            if let Some((irq_c, wr_c)) = pending_latency {
                if c > wr_c {
                    let us = (c - irq_c) as f64 / clock * 1e6;
                    let l = &mut stats.latency;
                    l.min_us = Some(l.min_us.map_or(us, |m| m.min(us)));
                    l.max_us = Some(l.max_us.map_or(us, |m| m.max(us)));
                    lat_sum += us;
                    l.count += 1;
                    pending_latency = None;
                }
            }
        }
        let t_k = world.time(irq);
        let (theta, omega) = world.motion.state(irq);
        let d_mean = world.take_mean_d();
        if let Some((mut r, w0)) = prev.take() {
            r.acc = (omega - w0) / (t_k - r.t);
            r.d = d_mean;
            if k.is_multiple_of(every) {
                tr.push(&r);
            }
            k += 1;
        }
        if irq >= end {
            break;
        }
        // loop faults due now
        let mut nan = false;
        let mut rearm = false;
        for (f, done) in faults.iter_mut() {
            let at = match *f {
                LoopFault::DspHang { at } | LoopFault::LawNan { at } | LoopFault::Rearm { at } => {
                    at
                }
            };
            if !*done && t_k >= at {
                *done = true;
                match f {
                    LoopFault::DspHang { .. } => hung = true,
                    LoopFault::LawNan { .. } => nan = true,
                    LoopFault::Rearm { .. } => rearm = true,
                }
            }
        }
        let r_abs = cfg.lp.target_at(t_k);
        let mut wrote_code = None;
        let mut write_cycle = 0;
        let mut row_out = None;
        if !hung {
            world.analog_mut().isr = true;
            world.idle(u64::from(t.irq_latency));
            let mut bus = EmifMaster {
                world: &mut world,
                read: t.read,
                write: t.write,
                log: Vec::new(),
            };
            if rearm && matches!(fw.state(), State::Faulted(_)) {
                fw.rearm(&mut bus);
            }
            let rs = fw.sample(&mut bus);
            if nan {
                fw.inject_nan();
            }
            let target = counts_of(r_abs).unwrap_or_default();
            let (rd, rdd) = cfg.lp.target_rates_at(t_k);
            let s = fw.compute(&rs, target, rd, rdd);
            bus.world.idle(u64::from(t.compute));
            let wr_c = bus.world.cycle;
            fw.actuate(&mut bus, &s.cmd);
            keep(&mut bus_log, &mut bus.log);
            stats.isr_runs += 1;
            last_status = rs.status;
            if rs.status & jcservo_regs::STATUS_FAULT != 0 && stats.core_fault_at.is_none() {
                stats.core_fault_at = Some(t_k);
                stats.core_fault_status = Some(rs.status);
            }
            if let (State::Faulted(c), None) = (fw.state(), stats.firmware_fault_at) {
                stats.firmware_fault_at = Some(t_k);
                stats.firmware_fault = Some(describe(c));
            }
            if let Some(code) = s.cmd.dac_code {
                pending_latency = Some((irq, wr_c));
                wrote_code = Some(code);
                write_cycle = wr_c + u64::from(t.write.setup + t.write.strobe);
            }
            let a = world.analog_mut();
            a.isr = false;
            a.r = r_abs;
            a.u_star = f64::from(s.out.u_star);
            a.d_hat = f64::from(s.out.d_hat);
            a.rho = f64::from(s.out.law.rho);
            regs.position.push(rs.position);
            regs.velocity.push(rs.velocity);
            regs.status.push(rs.status);
            regs.edge_time.push(rs.edge_time);
            regs.tick_time.push(rs.tick_time);
            row_out = Some(s.out);
        } else {
            regs.position.push(0);
            regs.velocity.push(0);
            regs.status.push(0);
            regs.edge_time.push(0);
            regs.tick_time.push(0);
        }
        let analog = world.analog();
        regs.dac_code.push(u32::from(wrote_code.unwrap_or(0x8000)));
        regs.v_dac.push(analog.v_dac);
        regs.drv_enable.push(u32::from(analog.drv));
        regs.irq_cycle.push(irq);
        regs.dac_write_cycle.push(write_cycle);
        let mut r = row(t_k, r_abs, theta, omega, &row_out.unwrap_or_default());
        r.u = wrote_code.map_or(0.0, |c| f64::from(code_to_volts(c)));
        if row_out.is_none() || matches!(fw.state(), State::Faulted(_)) && wrote_code.is_none() {
            r.fault = 1.0;
        }
        prev = Some((r, omega));
        if k.is_multiple_of(step_every) {
            progress((irq as f64 / end as f64).min(1.0));
        }
    }
    progress(1.0);
    // keep the raw columns aligned with the kept rows
    if every > 1 {
        decimate_regs(&mut regs, every, tr.len());
    } else {
        truncate_regs(&mut regs, tr.len());
    }
    stats.irqs = world.irqs;
    for f in &world.dac.frames {
        stats.frames += 1;
        if f.cmd == jcservo_regs::DAC_CMD_CONTROL {
            stats.control_frames += 1;
        } else if f.cmd == jcservo_regs::DAC_CMD_WRITE_UPDATE {
            stats.data_frames += 1;
        }
    }
    if stats.latency.count > 0 {
        stats.latency.mean_us = Some(lat_sum / stats.latency.count as f64);
    }
    stats.dac_errors = world.dac.errors.clone();
    stats.bus_errors = world.bus_errors.clone();
    stats.drive_off_at = world.drv_fell.iter().map(|&c| world.time(c)).collect();
    stats.final_state = match fw.state() {
        State::Idle => "idle".into(),
        State::Running => "running".into(),
        State::Faulted(c) => format!("faulted: {}", describe(c)),
    };
    stats.final_status = last_status;
    stats.drive_off_cycles = world.drv_fell.clone();
    {
        use jcservo_dsp::bus::Bus;
        let mut bus = EmifMaster {
            world: &mut world,
            read: t.read,
            write: t.write,
            log: Vec::new(),
        };
        stats.end_status = bus.read(jcservo_regs::ADDR_STATUS);
        stats.end_quad_errors = bus.read(jcservo_regs::ADDR_QUAD_ERRORS);
        stats.end_control = bus.read(jcservo_regs::ADDR_CONTROL);
        keep(&mut bus_log, &mut bus.log);
    }
    // every cycle run, the end-of-run reads included
    stats.cycles = world.cycle;
    let core_calls = world.core_calls;
    let frames = std::mem::take(&mut world.dac.frames);
    let hook = world.set_hook(None);
    Ok((
        CosimRun {
            trace: tr,
            regs,
            stats,
            frames,
            bus: bus_log.unwrap_or_default(),
            core_calls,
        },
        hook,
    ))
}

/// Moves a master's accesses into the run's log, when it keeps one.
fn keep(log: &mut Option<Vec<BusOp>>, ops: &mut Vec<BusOp>) {
    match log {
        Some(l) => l.append(ops),
        None => ops.clear(),
    }
}

fn truncate_regs(r: &mut RegTrace, n: usize) {
    r.position.truncate(n);
    r.velocity.truncate(n);
    r.status.truncate(n);
    r.edge_time.truncate(n);
    r.tick_time.truncate(n);
    r.dac_code.truncate(n);
    r.v_dac.truncate(n);
    r.drv_enable.truncate(n);
    r.irq_cycle.truncate(n);
    r.dac_write_cycle.truncate(n);
}

fn decimate_regs(r: &mut RegTrace, every: usize, n: usize) {
    fn keep<T: Copy>(v: &mut Vec<T>, every: usize, n: usize) {
        let kept: Vec<T> = v.iter().step_by(every).copied().take(n).collect();
        *v = kept;
    }
    keep(&mut r.position, every, n);
    keep(&mut r.velocity, every, n);
    keep(&mut r.status, every, n);
    keep(&mut r.edge_time, every, n);
    keep(&mut r.tick_time, every, n);
    keep(&mut r.dac_code, every, n);
    keep(&mut r.v_dac, every, n);
    keep(&mut r.drv_enable, every, n);
    keep(&mut r.irq_cycle, every, n);
    keep(&mut r.dac_write_cycle, every, n);
}
