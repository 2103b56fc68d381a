//! The floating closed loop: the f32 DSP controller against the f64 plant.
//!
//! ```text
//!            ┌────────── one control period Ts ───────────┐
//!  θ, θ̇ ──► sensor (ideal | 2¹⁸ counts + Q16.16 M-method) ──► Controller::step (f32)
//!                                                              │ u (clamped, V)
//!  plant.advance(u, d(t)) ◄── ZOH ◄─────────────────────────────┘
//!     exact ZOH, N sub-steps, d sampled at sub-step midpoints
//! ```
//!
//! # Timing
//! Sample k is taken at t_k = k·Ts; the controller's output is applied over
//! [t_k, t_k+1) (no computation delay, so the chain's DAC delay is 0).
//! With an estimated sensor the chain is called once per tick as
//! `chain.update(&Registers { position, velocity, edge_time, tick_time },
//! u_applied_prev, d_hat_prev)` and its two measurements go to
//! `Controller::step_split(&out.law, &out.observer, &reference)`; `u_applied_prev`
//! and `d_hat_prev` are the previous tick's `ControlOutput::u` and `::d_hat`.  Row k of the [`Trace`] holds the
//! plant state at t_k, the controller signals computed at t_k and the
//! plant's mean acceleration / disturbance over [t_k, t_k+1).
//!
//! # API (stable; used by the `jcservo step` CLI)
//! * [`LoopConfig`] (+ [`LawConfig`], [`SensorConfig`], plant and
//!   disturbance options) → [`run`] / [`run_with_progress`] → [`Trace`];
//! * [`Trace::columns`] iterates `(name, &[f64])` for CSV;
//! * the figures: [`t_s1`], [`t_s2`], [`t_f`], [`settling_2pct`],
//!   [`overshoot`], [`max_abs_u_star`], [`max_abs_jerk`], all
//!   `Option<f64>` (None where the figure does not exist), and
//!   [`Summary::of`] collecting them.
//!
//! # Definitions of the figures
//! * t_s1, t_s2: times of the first and second reversal of the sign of the
//!   commanded jerk ν (samples with ν = 0 are skipped).  ν is a sample
//!   average, so the reversal instant inside sample j is interpolated from
//!   it: a sample spending the fraction f with the old sign ρ₀ has
//!   ν = ρ₀·k·(2f − 1), t = t_j + f·Ts.
//! * t_f: the first sample time from which |e1| stays ≤ one count (2π/2¹⁸).
//! * settling_2pct: first sample time from which |e1| stays ≤ 2 % of the step.
//! * overshoot: max over the run of (θ − r)·sgn(r − θ0), clamped at ≥ 0.
//! * max_abs_jerk: max over k of |ā_{k+1} − ā_k|/Ts where ā_k is the
//!   plant's mean acceleration over period k (see [`crate::plant`]).

use jcservo_dsp::controller::{Controller, Law, Measurement};
use jcservo_dsp::dob::{Dob, DobError, DobSpec};
use jcservo_dsp::jctoc::Reference;
use jcservo_dsp::jctoc::{Jctoc, Terminal};
use jcservo_dsp::output::Output;
use jcservo_dsp::params::{self, JctocParams, Model, ParamError, PdParams, Toc2Params};
use jcservo_dsp::pd::Pd;
use jcservo_dsp::sensor::{
    self, ChainConfig, MtEstimator, PositionUnwrapper, Registers, SensorChain, Snapshot,
};
use jcservo_dsp::toc2::Toc2;
use serde::Serialize;

use crate::disturbance::Disturbance;
use crate::plant::{Plant, PlantConfig};

/// Radians per encoder count.
pub const RAD_PER_COUNT: f64 = 2.0 * std::f64::consts::PI / 262144.0;
/// Control period 8192 / 90 MHz, s.
pub const TS: f64 = 8192.0 / 90.0e6;

// ---------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------

/// Which nominal law, with its design parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawConfig {
    /// JCTOC: admissible jerk k (rad/s³), S-plane pole λ, sub-steps per sample.
    Jctoc {
        /// k, rad/s³.
        k: f64,
        /// λ, 1/s.
        lambda: f64,
        /// Sub-steps of the plan (1..=256).
        substeps: u32,
    },
    /// PD with a double pole at −ω_pd.
    Pd {
        /// ω_pd, rad/s.
        omega: f64,
    },
    /// Second-order TOC with acceleration k_SO.
    Toc2 {
        /// k_SO, rad/s².
        k_so: f64,
    },
}

impl LawConfig {
    /// JCTOC with λ = 10 and the default sub-steps.
    pub fn jctoc(k: f64) -> Self {
        LawConfig::Jctoc {
            k,
            lambda: 10.0,
            substeps: JctocParams::DEFAULT_SUBSTEPS,
        }
    }
}

/// What the DSP sees of the plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SensorConfig {
    /// θ and θ̇ exactly (rounded to f32).
    #[default]
    Ideal,
    /// 2¹⁸ counts/rev (floor), i32 POSITION register with wrap, velocity
    /// from the Q16.16 M-method register ((P_k − P_k−1) << 16).  Its
    /// resolution is one count per period (0.264 rad/s): the JCTOC's final
    /// approach then limit-cycles by hundreds of counts (measured ≈ ±600 at
    /// k = 1024); a drive reads it through the DSP-side estimator,
    /// [`SensorConfig::QuantisedMEstimated`].
    QuantisedM,
    /// 2¹⁸ counts/rev as above, velocity by the DSP-side M/T estimate from
    /// (POSITION, EDGE_TIME, TICK_TIME).  EDGE_TIME is modelled from the
    /// plant: when the count changed during a period, the last edge is put
    /// at t_end − (distance past the last count boundary)/|θ̇(t_end)|
    /// (at most one period back), rounded to the 90 MHz clock.  JCTOC with
    /// this sensor switches within a sample of ideal and ends in a ≈ ±20
    /// count limit cycle at k = 1024 (the bang-bang terminal law against the
    /// estimate's lag at low speed).
    QuantisedMt,
    /// [`SensorConfig::QuantisedM`]'s registers read through the DSP-side
    /// [`SensorChain`] (default [`ChainConfig`]): the observer gets the
    /// chain's fast measurement (2-state observer with u_a + d̂ as input,
    /// double pole at −10000 rad/s), the law its quiet one (a play of
    /// ±2 counts / ±0.008 rad/s around a −1000 rad/s observer), through
    /// [`Controller::step_split`](jcservo_dsp::Controller::step_split).  Only
    /// POSITION is used; the VELOCITY register is not needed.  Measured
    /// (r = 2, k = 1024, thesis triangle, max |e1| for t ≥ 1.2 s): T1O2 650
    /// 4.0e-4, IMP 45 1.29e-4, IDOB 100 1.08e-2, T2O3 265 9.1e-4, MIMP 82
    /// 4.4e-4 rad (ideal sensor 2.1e-4, 7.3e-5, 1.03e-2, 2.2e-4, 4.3e-4);
    /// without disturbance and observer |e1| ≤ 0.1 count after t_f.
    QuantisedMEstimated,
    /// [`SensorConfig::QuantisedMt`]'s registers read through the same
    /// [`SensorChain`].  It uses the position only, so with an ideal
    /// encoder it behaves as [`SensorConfig::QuantisedMEstimated`]; the M/T
    /// estimate is still computed (as firmware would, for monitoring).
    QuantisedMtEstimated,
}

impl SensorConfig {
    /// Does this sensor read through the DSP-side state estimator?
    pub fn estimated(self) -> bool {
        matches!(
            self,
            SensorConfig::QuantisedMEstimated | SensorConfig::QuantisedMtEstimated
        )
    }
}

/// A closed-loop run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopConfig {
    /// Nominal law.
    pub law: LawConfig,
    /// Controller's model pole a, 1/s.
    pub model_a: f64,
    /// Controller's model gain b, rad/(V·s²).
    pub model_b: f64,
    /// Observer (None: u = u*).
    pub observer: Option<DobSpec>,
    /// The plant (may differ from the model).
    pub plant: PlantConfig,
    /// Matched disturbance d(t), V.
    pub disturbance: Disturbance,
    /// Sensor model.
    pub sensor: SensorConfig,
    /// Step target r, rad (from θ0 of the plant).
    pub r: f64,
    /// Run length, s.
    pub duration: f64,
    /// Control period, s.
    pub ts: f64,
}

impl LoopConfig {
    /// The thesis's setting: nominal model = plant, r = 2 rad, ideal sensor,
    /// no disturbance, no observer, 0.6 s.
    pub fn thesis(law: LawConfig) -> Self {
        Self {
            law,
            model_a: params::NOMINAL_A as f64,
            model_b: params::NOMINAL_B as f64,
            observer: None,
            plant: PlantConfig::default(),
            disturbance: Disturbance::None,
            sensor: SensorConfig::Ideal,
            r: 2.0,
            duration: 0.6,
            ts: TS,
        }
    }
}

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    /// A controller design parameter.
    #[error("{0}")]
    Param(ParamError),
    /// The observer.
    #[error("{0}")]
    Dob(DobError),
    /// The plant, disturbance or run settings.
    #[error("{0}")]
    Config(String),
}

impl From<ParamError> for LoopError {
    fn from(e: ParamError) -> Self {
        LoopError::Param(e)
    }
}

// ---------------------------------------------------------------------------
// Trace
// ---------------------------------------------------------------------------

/// Per-sample signals of a run (row k at t_k = k·Ts).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Control period, s.
    pub ts: f64,
    /// Initial position θ0, rad.
    pub theta0: f64,
    /// Time t_k, s.
    pub t: Vec<f64>,
    /// Reference r, rad.
    pub r: Vec<f64>,
    /// Plant position θ(t_k), rad.
    pub theta: Vec<f64>,
    /// Plant velocity θ̇(t_k), rad/s.
    pub omega: Vec<f64>,
    /// Plant mean acceleration over [t_k, t_k+1), rad/s².
    pub acc: Vec<f64>,
    /// e1 = r − θ (plant), rad.
    pub e1: Vec<f64>,
    /// e2 = ṙ − θ̇ (plant), rad/s.
    pub e2: Vec<f64>,
    /// e3 = r̈ − θ̈ (plant, mean over the period), rad/s².
    pub e3: Vec<f64>,
    /// Nominal law output u*, V.
    pub u_star: Vec<f64>,
    /// Voltage applied by the DSP (after its clamp), V.
    pub u: Vec<f64>,
    /// Disturbance (mean over the period), V.
    pub d: Vec<f64>,
    /// Observer estimate d̂, V.
    pub d_hat: Vec<f64>,
    /// JCTOC sample-averaged ρ.
    pub rho: Vec<f64>,
    /// JCTOC commanded jerk ν (TOC2: U), rad/s³.
    pub nu: Vec<f64>,
    /// JCTOC integrator z, rad/s².
    pub z: Vec<f64>,
    /// JCTOC E1 (TOC2: E*), rad.
    pub big_e1: Vec<f64>,
    /// JCTOC E2, rad/s.
    pub big_e2: Vec<f64>,
    /// JCTOC S.
    pub s: Vec<f64>,
    /// JCTOC mode 0..=4 (see `jcservo_dsp::jctoc::Mode`).
    pub mode: Vec<f64>,
    /// DSP output fault latched (0/1).
    pub fault: Vec<f64>,
}

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// No samples?
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Final target (last r), rad.
    pub fn target(&self) -> f64 {
        self.r.last().copied().unwrap_or(0.0)
    }
    /// Columns with their CSV names, in a fixed order.
    pub fn columns(&self) -> Vec<(&'static str, &[f64])> {
        vec![
            ("t", &self.t),
            ("r", &self.r),
            ("theta", &self.theta),
            ("omega", &self.omega),
            ("acc", &self.acc),
            ("e1", &self.e1),
            ("e2", &self.e2),
            ("e3", &self.e3),
            ("u_star", &self.u_star),
            ("u", &self.u),
            ("d", &self.d),
            ("d_hat", &self.d_hat),
            ("rho", &self.rho),
            ("nu", &self.nu),
            ("z", &self.z),
            ("E1", &self.big_e1),
            ("E2", &self.big_e2),
            ("S", &self.s),
            ("mode", &self.mode),
            ("fault", &self.fault),
        ]
    }
}

// ---------------------------------------------------------------------------
// Run
// ---------------------------------------------------------------------------

/// Run a configuration.
pub fn run(cfg: &LoopConfig) -> Result<Trace, LoopError> {
    run_with_progress(cfg, &mut |_| {})
}

fn build_law(cfg: &LoopConfig, m: Model, terminal: Option<Terminal>) -> Result<Law, LoopError> {
    Ok(match cfg.law {
        LawConfig::Jctoc {
            k,
            lambda,
            substeps,
        } => {
            let j = Jctoc::new(
                JctocParams::with_substeps(k as f32, lambda as f32, substeps)?,
                m,
            );
            Law::Jctoc(match terminal {
                Some(t) => j.with_terminal(t),
                None => j,
            })
        }
        LawConfig::Pd { omega } => Law::Pd(Pd::new(PdParams::new(omega as f32)?, m)),
        LawConfig::Toc2 { k_so } => Law::Toc2(Toc2::new(Toc2Params::new(k_so as f32)?, m)),
    })
}

/// Run a configuration, calling `progress` with the completed fraction
/// (0..=1) about every 1 % of the run.
pub fn run_with_progress(
    cfg: &LoopConfig,
    progress: &mut dyn FnMut(f64),
) -> Result<Trace, LoopError> {
    run_inner(cfg, None, progress)
}

/// Run a configuration whose JCTOC law has the opt-in terminal hand-over
/// ([`jcservo_dsp::jctoc::Terminal`]); other laws ignore it.
pub fn run_with_terminal(cfg: &LoopConfig, terminal: Terminal) -> Result<Trace, LoopError> {
    run_inner(cfg, Some(terminal), &mut |_| {})
}

fn run_inner(
    cfg: &LoopConfig,
    terminal: Option<Terminal>,
    progress: &mut dyn FnMut(f64),
) -> Result<Trace, LoopError> {
    // --- checks ---
    let m = Model::new(cfg.model_a as f32, cfg.model_b as f32, cfg.ts as f32)?;
    params::check_r(cfg.r as f32)?;
    if !(cfg.duration.is_finite() && cfg.duration > 0.0 && cfg.duration <= 1000.0) {
        return Err(LoopError::Config(format!(
            "duration must be finite and in (0, 1000] s, got {}",
            cfg.duration
        )));
    }
    cfg.disturbance.validate().map_err(LoopError::Config)?;
    let mut plant = Plant::new(&cfg.plant, cfg.ts).map_err(LoopError::Config)?;
    let law = build_law(cfg, m, terminal)?;
    let obs: Option<Dob> = match &cfg.observer {
        Some(spec) => Some(Dob::new(spec, m.a, m.b, m.ts).map_err(LoopError::Dob)?),
        None => None,
    };
    let mut ctl = Controller::with_observer(law, obs, Output::new());

    // --- loop ---
    let n = (cfg.duration / cfg.ts).round() as usize;
    let mut tr = Trace {
        ts: cfg.ts,
        theta0: cfg.plant.theta0,
        ..Trace::default()
    };
    for v in [
        &mut tr.t,
        &mut tr.r,
        &mut tr.theta,
        &mut tr.omega,
        &mut tr.acc,
        &mut tr.e1,
        &mut tr.e2,
        &mut tr.e3,
        &mut tr.u_star,
        &mut tr.u,
        &mut tr.d,
        &mut tr.d_hat,
        &mut tr.rho,
        &mut tr.nu,
        &mut tr.z,
        &mut tr.big_e1,
        &mut tr.big_e2,
        &mut tr.s,
        &mut tr.mode,
        &mut tr.fault,
    ] {
        v.reserve(n);
    }
    let dist = cfg.disturbance.clone();
    let dfn = move |t: f64| dist.at(t);
    let mut unwrap = PositionUnwrapper::new();
    let mut prev_counts: Option<i64> = None;
    let counts0 = (cfg.plant.theta0 / RAD_PER_COUNT).floor() as i64;
    let step_every = (n / 100).max(1);
    let mut mt = MtEstimator::new(MtEstimator::DEFAULT_TIMEOUT);
    let mut edge_time: u32 = 0;
    let mut last_count: Option<i64> = None;
    let clock = params::CLOCK_HZ as f64;
    let mut chain = if cfg.sensor.estimated() {
        let origin = (counts0 as f64 * RAD_PER_COUNT) as f32; // lower edge of the start cell
        let cc = ChainConfig {
            origin,
            ..ChainConfig::default()
        };
        Some(SensorChain::new(m, cc)?)
    } else {
        None
    };
    let mut regs = Registers::default();
    let (mut u_prev, mut d_prev) = (0.0f32, 0.0f32);
    for i in 0..n {
        let t = i as f64 * cfg.ts;
        let (th, w) = (plant.theta(), plant.omega());
        let meas = match cfg.sensor {
            SensorConfig::Ideal => Measurement {
                theta: th as f32,
                omega: w as f32,
            },
            SensorConfig::QuantisedM | SensorConfig::QuantisedMEstimated => {
                // counts relative to the start, as the FPGA counts from reset
                let c = (th / RAD_PER_COUNT).floor() as i64 - counts0;
                let reg = c as i32; // POSITION register (wraps)
                let cu = unwrap.update(reg);
                let dc = prev_counts.map(|p| cu - p).unwrap_or(0);
                prev_counts = Some(cu);
                let vel_reg = ((dc as i32) as i64).wrapping_shl(16) as i32;
                regs = Registers {
                    position: reg,
                    velocity: vel_reg,
                    ..regs
                };
                Measurement {
                    theta: (cfg.plant.theta0 + sensor::counts_to_rad(cu) as f64) as f32,
                    omega: sensor::velocity_q16_to_rad_s(vel_reg, m.ts),
                }
            }
            SensorConfig::QuantisedMt | SensorConfig::QuantisedMtEstimated => {
                let c = (th / RAD_PER_COUNT).floor() as i64 - counts0;
                let tick = (t * clock).round() as u64 as u32;
                if let Some(lc) = last_count {
                    if lc != c {
                        // distance past the last boundary crossed, in the direction of motion
                        let frac = th / RAD_PER_COUNT - (th / RAD_PER_COUNT).floor();
                        let past = if c > lc { frac } else { 1.0 - frac } * RAD_PER_COUNT;
                        let back = if w.abs() > 0.0 {
                            (past / w.abs()).min(cfg.ts)
                        } else {
                            cfg.ts
                        };
                        edge_time = tick.wrapping_sub((back * clock).round() as u32);
                    }
                }
                last_count = Some(c);
                let reg = c as i32;
                let cu = unwrap.update(reg);
                regs = Registers {
                    position: reg,
                    velocity: 0,
                    edge_time,
                    tick_time: tick,
                };
                let v = mt.update(&Snapshot {
                    position: reg,
                    edge_time,
                    tick_time: tick,
                });
                Measurement {
                    theta: (cfg.plant.theta0 + sensor::counts_to_rad(cu) as f64) as f32,
                    omega: v,
                }
            }
        };
        let (meas, obs_meas) = match chain.as_mut() {
            Some(c) => {
                let out = c.update(&regs, u_prev, d_prev);
                (out.law, out.observer)
            }
            None => (meas, meas),
        };
        let o = ctl.step_split(&meas, &obs_meas, &Reference::step(cfg.r as f32));
        (u_prev, d_prev) = (o.u, o.d_hat);
        let iv = plant.advance(o.u as f64, &dfn);
        tr.t.push(t);
        tr.r.push(cfg.r);
        tr.theta.push(th);
        tr.omega.push(w);
        tr.acc.push(iv.mean_acc);
        tr.e1.push(cfg.r - th);
        tr.e2.push(-w);
        tr.e3.push(-iv.mean_acc);
        tr.u_star.push(o.u_star as f64);
        tr.u.push(o.u as f64);
        tr.d.push(iv.mean_d);
        tr.d_hat.push(o.d_hat as f64);
        tr.rho.push(o.law.rho as f64);
        tr.nu.push(o.law.nu as f64);
        tr.z.push(o.law.z as f64);
        tr.big_e1.push(o.law.big_e1 as f64);
        tr.big_e2.push(o.law.big_e2 as f64);
        tr.s.push(o.law.s as f64);
        tr.mode.push(o.law.mode as u8 as f64);
        tr.fault.push(if o.fault { 1.0 } else { 0.0 });
        if i % step_every == 0 {
            progress(i as f64 / n as f64);
        }
    }
    progress(1.0);
    Ok(tr)
}

// ---------------------------------------------------------------------------
// Figures
// ---------------------------------------------------------------------------

/// Times of the sign reversals of the commanded jerk ν (see module docs).
pub fn jerk_reversals(tr: &Trace) -> Vec<f64> {
    let mut out = Vec::new();
    let mut prev: f64 = 0.0; // sign held
    let mut kmax: f64 = 0.0;
    for &v in &tr.nu {
        kmax = kmax.max(v.abs());
    }
    if kmax == 0.0 {
        return out;
    }
    for (j, &v) in tr.nu.iter().enumerate() {
        if v == 0.0 {
            continue;
        }
        let sg = v.signum();
        if prev != 0.0 && sg != prev {
            // this sample spent fraction f with the old sign
            let f = ((1.0 + v / (prev * kmax)) / 2.0).clamp(0.0, 1.0);
            // if the previous sample was the partial one, it already did the switch
            let (jj, ff) =
                if j > 0 && tr.nu[j - 1].abs() < 0.999 * kmax && tr.nu[j - 1].signum() == prev {
                    let fp = ((1.0 + tr.nu[j - 1] / (prev * kmax)) / 2.0).clamp(0.0, 1.0);
                    (j - 1, fp)
                } else {
                    (j, f)
                };
            out.push(tr.t[jj] + ff * tr.ts);
        }
        prev = sg;
    }
    out
}

/// First reversal of the commanded jerk sign, s.
pub fn t_s1(tr: &Trace) -> Option<f64> {
    jerk_reversals(tr).first().copied()
}

/// Second reversal of the commanded jerk sign, s.
pub fn t_s2(tr: &Trace) -> Option<f64> {
    jerk_reversals(tr).get(1).copied()
}

/// First time from which |e1| ≤ band for the rest of the run.
pub fn stays_within(tr: &Trace, band: f64) -> Option<f64> {
    let n = tr.len();
    if n == 0 || tr.e1[n - 1].abs() > band {
        return None;
    }
    match tr.e1.iter().rposition(|e| e.abs() > band) {
        None => Some(tr.t[0]),
        Some(i) => Some(tr.t[i + 1]),
    }
}

/// t_f: from when |e1| stays within one encoder count, s.
pub fn t_f(tr: &Trace) -> Option<f64> {
    stays_within(tr, RAD_PER_COUNT)
}

/// 2 % settling time of the step, s.
pub fn settling_2pct(tr: &Trace) -> Option<f64> {
    let step = (tr.target() - tr.theta0).abs();
    if step == 0.0 {
        return None;
    }
    stays_within(tr, 0.02 * step)
}

/// Overshoot past the target, rad (≥ 0).
pub fn overshoot(tr: &Trace) -> Option<f64> {
    if tr.is_empty() {
        return None;
    }
    let dir = (tr.target() - tr.theta0).signum();
    if dir == 0.0 {
        return None;
    }
    let m = tr
        .theta
        .iter()
        .zip(&tr.r)
        .map(|(th, r)| (th - r) * dir)
        .fold(f64::NEG_INFINITY, f64::max);
    Some(m.max(0.0))
}

/// max |u*|, V.
pub fn max_abs_u_star(tr: &Trace) -> Option<f64> {
    tr.u_star.iter().map(|v| v.abs()).reduce(f64::max)
}

/// max |u| applied, V.
pub fn max_abs_u(tr: &Trace) -> Option<f64> {
    tr.u.iter().map(|v| v.abs()).reduce(f64::max)
}

/// Plant jerk: max over k of |ā_{k+1} − ā_k|/Ts, rad/s³.  The first row's
/// acceleration is compared with the plant's initial rest acceleration
/// (0 for a plant starting at rest with no input), so a jump at t = 0 counts.
pub fn max_abs_jerk(tr: &Trace) -> Option<f64> {
    if tr.acc.is_empty() {
        return None;
    }
    let mut prev = 0.0;
    let mut m: f64 = 0.0;
    for &a in &tr.acc {
        m = m.max((a - prev).abs() / tr.ts);
        prev = a;
    }
    Some(m)
}

/// The figures of a run, SI units, `None` where a figure does not exist.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// First reversal of the commanded jerk, s.
    pub t_s1: Option<f64>,
    /// Second reversal of the commanded jerk, s.
    pub t_s2: Option<f64>,
    /// From when |e1| stays within one encoder count, s.
    pub t_f: Option<f64>,
    /// 2 % settling time, s.
    pub settling_2pct: Option<f64>,
    /// max |u*|, V.
    pub max_abs_u_star: Option<f64>,
    /// Overshoot, rad (≥ 0).
    pub overshoot: Option<f64>,
    /// max plant jerk, rad/s³.
    pub max_abs_jerk: Option<f64>,
}

impl Summary {
    /// Compute every figure.
    pub fn of(tr: &Trace) -> Self {
        Self {
            t_s1: t_s1(tr),
            t_s2: t_s2(tr),
            t_f: t_f(tr),
            settling_2pct: settling_2pct(tr),
            max_abs_u_star: max_abs_u_star(tr),
            overshoot: overshoot(tr),
            max_abs_jerk: max_abs_jerk(tr),
        }
    }
}
