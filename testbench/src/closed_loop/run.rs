//! Running a [`LoopConfig`]: the loop itself (sensor → controller → plant,
//! once per period) and its entry points (see the parent module's docs).

use jcservo_dsp::controller::Measurement;
use jcservo_dsp::frontend::{Frontend, RegSample};
use jcservo_dsp::jctoc::{Reference, Terminal};
use jcservo_dsp::params;

use super::{
    counts_of, row, LawProbe, LoopConfig, LoopError, Row, SensorConfig, Trace, RAD_PER_COUNT,
};
use crate::plant::Plant;

/// Run a configuration.
pub fn run(cfg: &LoopConfig) -> Result<Trace, LoopError> {
    run_with_progress(cfg, &mut |_| {})
}

/// Run a configuration, calling `progress` with the completed fraction
/// (0..=1) about every 1 % of the run.
pub fn run_with_progress(
    cfg: &LoopConfig,
    progress: &mut dyn FnMut(f64),
) -> Result<Trace, LoopError> {
    cfg.validate()?;
    let n = (cfg.duration / cfg.ts).round() as usize;
    let mut tr = Trace::new(
        cfg.ts,
        cfg.record_every,
        cfg.plant.theta0,
        cfg.reference.first_move_end(),
    );
    tr.reserve((n / cfg.record_every.max(1) as usize + 1).min(1 << 21));
    let every = cfg.record_every.max(1) as usize;
    let mut k = 0usize;
    run_inner(cfg, None, None, progress, &mut |w| {
        if k.is_multiple_of(every) {
            tr.push(w);
        }
        k += 1;
    })?;
    Ok(tr)
}

/// Run a configuration whose JCTOC law has the opt-in terminal hand-over
/// ([`jcservo_dsp::jctoc::Terminal`]); other laws ignore it.
pub fn run_with_terminal(cfg: &LoopConfig, terminal: Terminal) -> Result<Trace, LoopError> {
    run_every_row(cfg, Some(terminal), None)
}

/// Run a configuration handing every row to `sink` and storing nothing
/// (`record_every` is ignored): soak runs of any length.
pub fn run_streaming(cfg: &LoopConfig, sink: &mut dyn FnMut(&Row)) -> Result<(), LoopError> {
    run_inner(cfg, None, None, &mut |_| {}, sink)
}

/// Run a configuration whose law measurement `probe` may replace each tick
/// (see [`super::probe`]): sensing-limit experiments.
pub fn run_probed(cfg: &LoopConfig, probe: &mut dyn LawProbe) -> Result<Trace, LoopError> {
    run_every_row(cfg, None, Some(probe))
}

/// A run keeping every row (`record_every` ignored), without progress.
fn run_every_row(
    cfg: &LoopConfig,
    terminal: Option<Terminal>,
    probe: Option<&mut dyn LawProbe>,
) -> Result<Trace, LoopError> {
    let mut tr = Trace::new(cfg.ts, 1, cfg.plant.theta0, cfg.reference.first_move_end());
    run_inner(cfg, terminal, probe, &mut |_| {}, &mut |w| tr.push(w))?;
    Ok(tr)
}

/// The registers the core would show, synthesised from the plant: POSITION
/// = floor(θ·2¹⁸/2π) as i32, as if the core had counted from θ = 0 since
/// power-up (so a run at θ0 = 10⁶ revolutions starts on a register that has
/// wrapped 61 times; the front end's `home` makes up the difference),
/// VELOCITY by the M-method, EDGE_TIME and TICK_TIME.  EDGE_TIME is modelled: when the count changed during a
/// period, the last edge is put at t_end − (distance past the last count
/// boundary)/|θ̇(t_end)| (at most one period back), rounded to the 90 MHz
/// clock.  The co-simulation has the real ones.
#[derive(Debug, Clone, Default)]
struct Registers {
    last: Option<i64>,
    edge_time: u32,
}

impl Registers {
    fn read(&mut self, theta: f64, omega: f64, t: f64, ts: f64) -> RegSample {
        let clock = params::CLOCK_HZ as f64;
        let x = theta / RAD_PER_COUNT;
        let c = x.floor() as i64;
        let tick = (t * clock).round() as u64 as u32;
        let dc = self.last.map(|l| c - l).unwrap_or(0);
        if let Some(lc) = self.last {
            if lc != c {
                // distance past the last boundary crossed, in the direction of motion
                let frac = x - x.floor();
                let past = if c > lc { frac } else { 1.0 - frac } * RAD_PER_COUNT;
                let back = if omega.abs() > 0.0 {
                    (past / omega.abs()).min(ts)
                } else {
                    ts
                };
                self.edge_time = tick.wrapping_sub((back * clock).round() as u32);
            }
        }
        self.last = Some(c);
        RegSample {
            position: c as i32, // the low 32 bits: wraps
            velocity: ((dc as i32) as i64).wrapping_shl(16) as i32,
            status: 0,
            edge_time: self.edge_time,
            tick_time: tick,
        }
    }
}

fn run_inner(
    cfg: &LoopConfig,
    terminal: Option<Terminal>,
    mut probe: Option<&mut dyn LawProbe>,
    progress: &mut dyn FnMut(f64),
    sink: &mut dyn FnMut(&Row),
) -> Result<(), LoopError> {
    // --- checks ---
    cfg.validate()?;
    let m = cfg.model()?;
    let mut plant = Plant::new(&cfg.plant, cfg.ts).map_err(LoopError::Config)?;
    let mut ctl = cfg.controller(terminal)?;
    let mut fe = Frontend::new(cfg.frontend_config(), m)?;

    // --- loop ---
    let n = (cfg.duration / cfg.ts).round() as usize;
    let dist = cfg.disturbance.clone();
    let dfn = move |t: f64| dist.at(t);
    let step_every = (n / 100).max(1);
    let mut regs = Registers::default();
    let (mut u_prev, mut d_hat_prev) = (0.0f32, 0.0f32);
    for i in 0..n {
        let t = i as f64 * cfg.ts;
        let (th, w) = (plant.theta(), plant.omega());
        let sensed = match cfg.sensor {
            SensorConfig::Ideal => fe.from_ideal(counts_of(th), w as f32),
            _ => fe.from_registers(&regs.read(th, w, t, cfg.ts), u_prev, d_hat_prev),
        };
        ctl.shift(sensed.shift);
        let law = match probe.as_deref_mut().and_then(|p| p.law(t, th, w)) {
            Some((theta, omega)) => Measurement {
                theta: counts_of(theta).map_or(f32::NAN, |c| fe.frame().to_rel(c)),
                omega: omega as f32,
            },
            None => sensed.law,
        };
        let r_abs = cfg.target_at(t);
        let target = counts_of(r_abs).unwrap_or_default();
        let (rd, rdd) = cfg.target_rates_at(t);
        let o = ctl.step_split(
            &law,
            &sensed.observer,
            &Reference {
                r: fe.reference(target),
                rd,
                rdd,
            },
        );
        (u_prev, d_hat_prev) = (o.u, o.d_hat);
        if let Some(p) = probe.as_deref_mut() {
            p.applied(o.u, o.d_hat);
        }
        let iv = plant.advance(o.u as f64, &dfn);
        let mut w_row = row(t, r_abs, th, w, &o);
        w_row.acc = iv.mean_acc;
        w_row.d = iv.mean_d;
        sink(&w_row);
        if i % step_every == 0 {
            progress(i as f64 / n as f64);
        }
    }
    progress(1.0);
    Ok(())
}
