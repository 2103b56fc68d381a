//! [`SensorChain`]: from the tick's registers to the two measurements a
//! drive needs — a fast one for the disturbance observer and a quiet one
//! for the law.
//!
//! ```text
//!  POSITION ─► unwrap ─► y = origin + (count + ½)·q ─┬─(edge aid)─► PlantObserver ω_o ──► DOB (θ, θ̇)
//!  EDGE_TIME, TICK_TIME ─► edge aid (edge_age > 0)    │               (fast: keeps d̂/d)
//!  (VELOCITY: not needed)                             └─► PlantObserver ω_l ─► play ─► law (θ, θ̇)
//!  u_a (previous tick), d̂ (previous tick) ──► both observers and the play's prediction
//!
//!  edge aid:  count moved up ⇒ last edge at 0, down ⇒ at q (cell-relative)
//!             y_f = clamp(edge + θ̂̇⁻·(TICK_TIME − EDGE_TIME)/f_clk, 0, q)   while age < edge_age·Ts
//!
//!  play:  x_P⁻ = exact model advance of x_P (same inputs)
//!         x_P  = x_L + (1 − bleed)·clamp(x_P⁻ − x_L, ±band)     per component
//! ```
//!
//! # Why two outputs
//! * The DOB needs θ̇ without lag: a filter in front of it slows the d → d̂
//!   loop.  Its observer takes the DOB's own d̂ as known input (no
//!   competing disturbance state, see [`super::observer`]) and runs fast
//!   (default ω_o = 10000 rad/s), so d̂/d stays the thesis C/(s + C) up to
//!   the DOB bandwidths of SPEC §5; its quantisation noise is what the DOB
//!   then filters with its own C(s).
//! * The JCTOC is a time-optimal switching law: near the target any noise
//!   on θ, θ̇ re-plans at full jerk.  Measured on the ideal sensor, white
//!   noise of 3e-6 rad (⅛ count) on θ doubles the triangle error with T2O3,
//!   while a smooth error of a third of a count costs little.  So the law
//!   gets a *play* (backlash) operator around a second, slower observer
//!   (default ω_l = 1000 rad/s): between ticks the law's state follows the
//!   model exactly (known inputs), and it is dragged only when the observer
//!   leaves a band of ±`band_counts` counts / ±`band_omega` rad/s around it
//!   (default ±1.5 counts / ±0.012 rad/s);
//!   `bleed` pulls it slowly (a fraction per tick) onto the observer so no
//!   offset inside the band persists.  A real disturbance transient leaves
//!   the band within a few ticks and passes at the observer's speed; the
//!   count's staircase and the observer's noise stay inside it.
//!
//! # Rules
//! * Call [`SensorChain::update`] once per tick with that tick's registers,
//!   the voltage applied from the previous tick on (after the output clamp,
//!   0 while faulted) and the DOB's d̂ of the previous tick (0 without DOB).
//! * The DAC delay δ (the DAC updates δ after the tick) is a constructor
//!   parameter: the predictions use u_{k−1} for δ and u_k for Ts − δ.
//! * VELOCITY is part of the snapshot but unused: the M-method register is
//!   one count per period (far too coarse).
//! * EDGE_TIME and TICK_TIME feed the optional edge aid of the DOB-side
//!   observer (`edge_age` > 0; default 0 = off): when EDGE_TIME has moved
//!   and the count with it, the last edge was the boundary the count was
//!   entered by (its lower edge moving up, its upper edge moving down), and
//!   while that edge is younger than `edge_age` periods the observer
//!   measures that boundary plus its predicted velocity times the edge's
//!   age, clamped into the cell.  EDGE_TIME moving with the count
//!   unchanged (out and back within a period) forgets the edge: the
//!   boundary is then unknown.  The law side always measures the cell
//!   centre (the edge aid there measured no better).
//! * [`ChainConfig::for_observer`] is the default design per disturbance
//!   observer: T2O3 gets ω_l = [`T2O3_LAW_BANDWIDTH`], every other the
//!   [`ChainConfig::default`].
//! * The first update starts every state at the first count's cell centre,
//!   at rest.  Non-finite inputs give NaN outputs and leave the state.
//! * All states are kept relative to the lower edge of the present count
//!   and shifted by whole counts as the count moves, so f32 keeps sub-count
//!   resolution at any absolute position (at 2 rad an f32 ulp is 1 % of a
//!   count, and per-tick increments of a slow shaft are smaller than that).
//!
//! # Wiring (once per tick)
//! ```text
//!  let out = chain.update(&Registers { position, velocity, edge_time, tick_time },
//!                         prev.u, prev.d_hat);          // prev = last ControlOutput
//!  let o = controller.step_split(&out.law, &out.observer, &reference);
//! ```
//!
//! # Measured (JCTOC k = 1024, r = 2, thesis triangle)
//! max |e1| for t ≥ 1.2 s; target max(2 × ideal, 5 counts).  Floating
//! loop in rad (no DAC delay, modelled EDGE_TIME), co-simulation in counts
//! (the FPGA core, δ = 12.7 µs told to the chain, DAC quantised; bound =
//! 2 × the floating ideal).  "× ideal over r" is the spread over
//! r = 1.94, 1.96 … 2.06 (floating; cosim), which shows how much of a
//! single figure is chance:
//!
//! | observer | ideal | floating | cosim (bound) | × ideal over r | ±2 c / 0.008 band: floating, cosim |
//! |---|---|---|---|---|---|
//! | T1O2 650 | 2.106e-4 (8.8 c) | 3.99e-4 | 17.5 (17.6) | 1.90 … 2.14; 1.99 … 2.34 | 3.96e-4, 18.3 |
//! | IMP 45 | 7.23e-5 (3.0 c) | 1.14e-4 | 5.8 (6.0) | 1.58 … 1.62; 1.85 … 1.97 | 1.32e-4, 6.3 |
//! | IDOB 100 | 1.029e-2 | 1.10e-2 | 461.5 (859) | 1.04 … 1.08; 1.03 … 1.11 | 1.10e-2, 457.6 |
//! | T2O3 265 | 2.24e-4 (9.3 c) | 6.04e-4 missed | 25.9 (18.6) missed | 2.69 … 2.95; 2.72 … 2.99 | 9.10e-4, 37.3 |
//! | MIMP 82 | 4.24e-4 (17.7 c) | 3.93e-4 | 17.2 (35.4) | 0.92 … 0.93; 0.95 … 0.98 | 4.45e-4, 17.6 |
//!
//! T1O2 and T2O3 run [`ChainConfig::for_observer`]'s design.  T1O2 with
//! the default band (before [`T1O2_BAND`]): 4.19e-4 rad, 19.0 counts
//! (missed) at r = 2; over r 1.99 … 2.15 × and 2.16 … 2.25 ×.  Over
//! thirteen r from 1.5 to 3 the band ±1 count / ±0.008 rad/s lowers the
//! mean from 2.11 to 2.04 × (floating) and 2.20 to 2.12 × (cosim), though
//! its worst r is a little worse in the cosim (2.31 × against 2.26 ×): it
//! meets 2 × at r = 2 in both loops (the cosim by 0.5 %), not at every r.
//! Among ω_l 1000 / 1300 × band 1 / 1.5 / 2 counts × 0.008 / 0.012 /
//! 0.016 rad/s no point held T1O2 below 2 × for every r.
//!
//! T2O3 with ω_l = 1000 (the default, before [`T2O3_LAW_BANDWIDTH`]):
//! 5.96e-4 rad, 27.3 counts at r = 2, but 2.66 … 4.31 × and 2.70 … 4.40 ×
//! over r.  ω_l = 500 … 800 all hold T2O3 at 2.7 … 3.1 × for every r; they
//! cost T1O2 (2.2 … 2.8 ×), so only T2O3 gets it.
//!
//! The default band (±1.5 counts / ±0.012 rad/s) replaced ±2 / ±0.008:
//! IMP, MIMP and T2O3 gain (T2O3 by 1.5 ×), T1O2 loses ≈ 4 %.
//!
//! # Measured and not kept (ideas tried, same runs, × ideal)
//! * d̂ of this tick for the law side (the DOB stepped first, then the
//!   law-side observer and play): T1O2 2.06 … 2.16, T2O3 2.75 … 3.69 over
//!   r (before 1.98 … 2.13, 2.66 … 3.89): no better.
//! * The law's state predicted over the DAC delay (lead 0.5 … 2 × δ in the
//!   cosim; 5 … 60 µs in the floating loop): T1O2 2.16 … 2.29 in the cosim
//!   for every lead (2.16 … 2.25 without), T2O3 moves by chance only.
//! * A fast residual estimate (the DOB-side observer's velocity correction
//!   per tick, in volts, low-passed 0.005 … 0.2 per tick) added to d̂ on the
//!   law side: T1O2 2.2 … 3.5, IMP 2.1 … 5.6: worse.
//! * A faster pull once the band is left (bleed 0.03 … 0.3 while clamped):
//!   T1O2 2.0 … 2.5, T2O3 3.5 … 4.8: worse.
//! * The edge aid (above) on the law side or on both sides: T2O3 2.4 …
//!   4.2, T1O2 unchanged.  On the DOB side only (`edge_age` = 3) it helps a
//!   little with ω_l = 1000 (T2O3 mean over r 3.2 instead of 3.5, T1O2 2.08
//!   instead of 2.11; nothing on top of ω_l = 700), and it takes most of
//!   the quantisation noise out of d̂: the cosim's chattering index (ω_c =
//!   the first CI bandwidth) drops for IDOB from 1.39e-2 to 1.27e-3, T1O2
//!   7.5e-3 → 6.2e-3, IMP 1.37e-2 → 9.4e-3.  That reverses Exp 4-1 (IDOB
//!   must chatter more than T1O2, SPEC §5), so it is off by default; a
//!   drive that wants the quieter voltage sets `edge_age`.
//!
//! # What limits T1O2 and T2O3
//! **The oracle** (`testbench/examples/sensing_limits.rs`, asserted in
//! `testbench/tests/sensing_limits.rs`): the floating loop with the law
//! given the *exact* state, except for H ms after each corner of the
//! triangle, in which it sees the nominal model's prediction from the
//! corner (u + d̂ known, the new residual d − d̂ not); the DOB reads this
//! chain's DOB-side observer at ω_o.  Worst × ideal over r = 1.94 … 2.06
//! (in brackets: how far, in counts, the residual had moved T2O3's shaft
//! when the law was told, at the three ω_o):
//!
//! | | T2O3 265 | T1O2 650 |
//! |---|---|---|
//! | exact law (H = 0), ω_o 10000 / 3000 / 1000 | 3.07 / 2.80 / **1.66** | 1.68 / 1.49 / 2.16 |
//! | H = 1 ms (≤ 0.05 / 0.05 / 0.11 c) | 2.62 / 2.74 / 2.44 | 1.65 / 1.60 / 2.23 |
//! | H = 3 ms (≤ 0.68 / 0.80 / 1.36 c) | 2.76 / 3.21 / 5.13 | 1.52 / 1.48 / 2.07 |
//! | this chain (as shipped) | 2.95 | 2.14 |
//!
//! (ω_o 500 … 5000 in the example: T2O3 misses at H = 1 ms for every one.)
//! A sensor that resolves one count learns of the residual when it moves
//! the shaft across the next count boundary: ≈ 3 … 4 ms after the corner
//! for a shaft resting mid-cell (the motion grows like b·Δḋ·t³/6, Δḋ =
//! 16 V/s), and the figure is the worst of ten corners; by then T2O3 has
//! lost the 2 × bound for every DOB-side bandwidth, even with the exact
//! state from then on, while T1O2 holds it at the shipped ω_o.  T2O3's
//! 2 × needs a finer position sensor than 2¹⁸ counts/rev (or a bound of
//! about 3 × for this one); T1O2 sits at its bound because its law side
//! costs about what the oracle allows.
//!
//! The earlier measurements (before the per-observer design; the argument
//! holds):
//! The figure is a maximum over ten triangle corners, and the loop is
//! chaotic at this scale: with the ideal sensor it does not move with r
//! (2.105e-4 for r = 1.95 … 2.05), through the chain it does — T1O2
//! 3.96 … 4.47e-4 (1.9 … 2.1 × ideal) and T2O3 6.0 … 8.7e-4 (2.7 …
//! 3.9 ×) over r = 1.95, 1.98, 2.0, 2.02, 2.05.  T1O2 therefore sits on the
//! 2 × target (met at r = 2 in the floating loop by 0.5 %, missed by 8 %
//! in the co-simulation), and a sweep of the chain's five design values
//! (≈ 700 points: ω_o 3000 … 10000, ω_l 300 … 3000, band 0.5 … 8 counts /
//! 0.002 … 0.1 rad/s, bleed 0.001 … 0.03) found no point that holds T1O2
//! and IMP below 2 × for every r, and T2O3 points below 2 × at r = 2 only
//! (3.8e-4 … 4.4e-4, then 1.0e-3 at r = 1.98).  The cause is the law side:
//! with the chain feeding the DOB and the exact state feeding the law,
//! T2O3 reaches 3.8e-4 and T1O2 3.1e-4; the other way round 5.8e-4 and
//! 3.9e-4.  The JCTOC replans at full jerk on any measurement noise, so the
//! law needs a quiet state, and the quiet state lags exactly what e1 is
//! made of: the play's model prediction carries u + d̂, not the residual
//! d − d̂ that drives the excursion, so the law sees it only once it leaves
//! the band, and the slower observer behind the band lags it.  A residual
//! that steps at the triangle's corners moves the shaft by one count only
//! after ≈ 2 ms, while the ideal-sensor law reacts at once; measured with
//! the exact state delayed by 10 / 30 samples (and the model to bridge the
//! delay) the T1O2 error is 2.9e-4 / 4.8e-4, so a sensor that sees less
//! than a count cannot reach 2 × here.  T2O3's peaks (20 … 36 counts
//! against the ideal 9) also come ≈ 4 ms later than the ideal loop's.
//! Tried and not better: the play around the fast observer, a plain
//! observer for the law (300 … 10000 rad/s), a δ
//! state fed with u_a + d̂ (competes with the DOB, unstable at 200 rad/s),
//! Kalman filters on edge instants (EDGE_TIME) with and without cell
//! constraints, a ramp disturbance model (θ, θ̇, δ, δ̇), predictor form,
//! cascades of a fast δ estimate into a slow observer, the JCTOC terminal
//! mode.

use super::observer::PlantObserver;
use super::unwrap::{counts_to_rad, PositionUnwrapper, RAD_PER_COUNT};
use crate::controller::Measurement;
use crate::dob::DobSpec;
use crate::params::{Model, ParamError, CLOCK_HZ};

/// One tick's register snapshot (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Registers {
    /// POSITION, i32 counts (wraps).
    pub position: i32,
    /// VELOCITY, Q16.16 counts per period.
    pub velocity: i32,
    /// EDGE_TIME, u32 clock cycles of the last counted edge.
    pub edge_time: u32,
    /// TICK_TIME, u32 clock cycles of the tick.
    pub tick_time: u32,
}

/// Design values of a [`SensorChain`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainConfig {
    /// ω_o of the DOB's observer, rad/s (finite, > 0, ≤ 1/Ts).
    pub observer_bandwidth: f32,
    /// ω_l of the law's observer, rad/s (finite, > 0, ≤ 1/Ts).
    pub law_bandwidth: f32,
    /// Play band on θ, counts (finite, ≥ 0).
    pub band_counts: f32,
    /// Play band on θ̇, rad/s (finite, ≥ 0).
    pub band_omega: f32,
    /// Pull of the law's state onto its observer per tick (in [0, 1]).
    pub bleed: f32,
    /// DAC update delay after the tick, s (finite, ≥ 0, < Ts).
    pub dac_delay: f32,
    /// Radians of the lower edge of count 0 (the position at reset).
    pub origin: f32,
    /// How long after the last counted edge the DOB-side observer measures
    /// the edge-aided position instead of the cell centre, in sample
    /// periods (finite, ≥ 0; 0 = always the cell centre). See the module's
    /// rules.
    pub edge_age: f32,
}

impl Default for ChainConfig {
    /// ω_o = 10000, ω_l = 1000 rad/s, band ±1.5 counts / ±0.012 rad/s,
    /// bleed 0.003 per tick (τ ≈ 30 ms), δ = 0, origin 0, no edge aid (the
    /// band chosen over ±2 counts / ±0.008 rad/s for IMP, MIMP and T2O3:
    /// see the module's measurements).
    fn default() -> Self {
        Self {
            observer_bandwidth: 10000.0,
            law_bandwidth: 1000.0,
            band_counts: 1.5,
            band_omega: 0.012,
            bleed: 0.003,
            dac_delay: 0.0,
            origin: 0.0,
            edge_age: 0.0,
        }
    }
}

/// ω_l for T2O3 ([`ChainConfig::for_observer`]), rad/s.
pub const T2O3_LAW_BANDWIDTH: f32 = 700.0;

/// Play band for T1O2 ([`ChainConfig::for_observer`]): counts, rad/s.
pub const T1O2_BAND: (f32, f32) = (1.0, 0.008);

impl ChainConfig {
    /// The default design for the disturbance observer `dob` (None: no
    /// observer): ω_l = [`T2O3_LAW_BANDWIDTH`] for T2O3, which then holds
    /// the thesis triangle 2.7 … 3.0 × ideal for every r instead of
    /// 2.7 … 4.4 ×; the band [`T1O2_BAND`] for T1O2 (4 % lower on average
    /// over r); the default for every other observer (see the module's
    /// measurements).
    pub fn for_observer(dob: Option<&DobSpec>) -> Self {
        match dob {
            Some(DobSpec::T1o2 { .. }) => Self {
                band_counts: T1O2_BAND.0,
                band_omega: T1O2_BAND.1,
                ..Self::default()
            },
            Some(DobSpec::T2o3 { .. }) => Self {
                law_bandwidth: T2O3_LAW_BANDWIDTH,
                ..Self::default()
            },
            _ => Self::default(),
        }
    }
}

/// What the chain gives the controller each tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChainOutput {
    /// For the law (play output).
    pub law: Measurement,
    /// For the disturbance observer (fast observer).
    pub observer: Measurement,
}

/// The measurement chain (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorChain {
    cfg: ChainConfig,
    unwrap: PositionUnwrapper,
    fast: PlantObserver,
    slow: PlantObserver,
    play: [f32; 2],
    band: [f32; 2],
    edge: Option<Edge>,
    edge_time: u32,
    ts: f32,
    base: i64,
    started: bool,
}

/// The last counted edge whose boundary is known.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Edge {
    /// Its boundary, rad above the lower edge of the present count (0 or q).
    at: f32,
    /// EDGE_TIME, clock cycles.
    time: u32,
}

fn check(name: &'static str, rule: &'static str, v: f32, ok: bool) -> Result<(), ParamError> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(ParamError { name, rule, got: v })
    }
}

impl SensorChain {
    /// A chain for the model `m` (its a, b, Ts) with the design `cfg`.
    pub fn new(m: Model, cfg: ChainConfig) -> Result<Self, ParamError> {
        let bw = |name, v: f32| -> Result<PlantObserver, ParamError> {
            PlantObserver::new(m, v, cfg.dac_delay).map_err(|e| {
                if e.name.starts_with("observer bandwidth") {
                    ParamError { name, ..e }
                } else {
                    e
                }
            })
        };
        let fast = bw(
            "observer_bandwidth (DOB-side observer)",
            cfg.observer_bandwidth,
        )?;
        let slow = bw("law_bandwidth (law-side observer)", cfg.law_bandwidth)?;
        check(
            "band_counts (play band on position)",
            "finite and >= 0 counts",
            cfg.band_counts,
            cfg.band_counts >= 0.0,
        )?;
        check(
            "band_omega (play band on velocity)",
            "finite and >= 0 rad/s",
            cfg.band_omega,
            cfg.band_omega >= 0.0,
        )?;
        check(
            "bleed (pull onto the law observer)",
            "finite and in [0, 1]",
            cfg.bleed,
            (0.0..=1.0).contains(&cfg.bleed),
        )?;
        check(
            "origin (position of count 0)",
            "finite rad",
            cfg.origin,
            true,
        )?;
        check(
            "edge_age (edge-aided measurement window)",
            "finite and >= 0 sample periods",
            cfg.edge_age,
            cfg.edge_age >= 0.0,
        )?;
        Ok(Self {
            cfg,
            unwrap: PositionUnwrapper::new(),
            fast,
            slow,
            play: [0.0; 2],
            band: [cfg.band_counts * RAD_PER_COUNT, cfg.band_omega],
            edge: None,
            edge_time: 0,
            ts: m.ts,
            base: 0,
            started: false,
        })
    }

    /// The design values.
    pub fn config(&self) -> &ChainConfig {
        &self.cfg
    }

    /// The DOB-side observer.
    pub fn observer(&self) -> &PlantObserver {
        &self.fast
    }

    /// The law-side observer (before the play).
    pub fn law_observer(&self) -> &PlantObserver {
        &self.slow
    }

    /// Back to the not-started state (the next POSITION is count 0's read).
    pub fn reset(&mut self) {
        self.unwrap = PositionUnwrapper::new();
        self.fast.reset();
        self.slow.reset();
        self.play = [0.0; 2];
        self.edge = None;
        self.edge_time = 0;
        self.base = 0;
        self.started = false;
    }

    /// One tick (see the module rules), positions as `origin` + radians.
    pub fn update(
        &mut self,
        regs: &Registers,
        u_applied_prev: f32,
        d_hat_prev: f32,
    ) -> ChainOutput {
        let (counts, mut out) = self.update_local(regs, u_applied_prev, d_hat_prev);
        let o = self.cfg.origin + counts_to_rad(counts);
        out.law.theta += o;
        out.observer.theta += o;
        out
    }

    /// One tick, positions relative to the lower edge of the present count:
    /// returns the unwrapped count (from the first POSITION read, taken as
    /// is) and the two measurements with θ in radians above that edge. A
    /// caller that keeps positions as integer counts (the firmware's
    /// `position::Frame`) adds its own frame offset, so no f32 ever holds an
    /// absolute position.
    pub fn update_local(
        &mut self,
        regs: &Registers,
        u_applied_prev: f32,
        d_hat_prev: f32,
    ) -> (i64, ChainOutput) {
        let counts = self.unwrap.update(regs.position);
        // Every state is kept relative to the lower edge of the present
        // count (f32 keeps sub-count resolution at any position): shift by
        // the whole counts moved, then measure the cell centre.
        if self.started {
            let d = counts_to_rad(self.base - counts);
            self.fast.shift(d);
            self.slow.shift(d);
            self.play[0] += d;
        }
        let moved = counts - self.base;
        self.base = counts;
        let y = 0.5 * RAD_PER_COUNT;
        let yf = self.edge_aided(regs, moved, y, u_applied_prev, d_hat_prev);
        let u_old = self.slow.previous_input();
        let (tf, wf) = self.fast.update(yf, u_applied_prev, d_hat_prev);
        let (ts, ws) = self.slow.update(y, u_applied_prev, d_hat_prev);
        if !(ts.is_finite() && ws.is_finite() && tf.is_finite() && wf.is_finite()) {
            let nan = Measurement {
                theta: f32::NAN,
                omega: f32::NAN,
            };
            return (
                counts,
                ChainOutput {
                    law: nan,
                    observer: nan,
                },
            );
        }
        let x = [ts, ws];
        if self.started {
            let xp = self
                .slow
                .propagate(self.play, u_old, u_applied_prev, d_hat_prev);
            for i in 0..2 {
                let off = (xp[i] - x[i]).clamp(-self.band[i], self.band[i]);
                self.play[i] = x[i] + (1.0 - self.cfg.bleed) * off;
            }
        } else {
            self.started = true;
            self.play = x;
        }
        (
            counts,
            ChainOutput {
                law: Measurement {
                    theta: self.play[0],
                    omega: self.play[1],
                },
                observer: Measurement {
                    theta: tf,
                    omega: wf,
                },
            },
        )
    }

    /// The DOB-side observer's measurement (see the module rules): the
    /// edge-aided position while the last counted edge is known and recent,
    /// else `centre`.
    fn edge_aided(&mut self, regs: &Registers, moved: i64, centre: f32, u: f32, d_hat: f32) -> f32 {
        if self.started && regs.edge_time != self.edge_time {
            self.edge = match moved.signum() {
                1 => Some(Edge {
                    at: 0.0,
                    time: regs.edge_time,
                }),
                -1 => Some(Edge {
                    at: RAD_PER_COUNT,
                    time: regs.edge_time,
                }),
                // out and back within the period: which boundary is unknown
                _ => None,
            };
        }
        self.edge_time = regs.edge_time;
        let Some(e) = self.edge else {
            return centre;
        };
        let age = regs.tick_time.wrapping_sub(e.time) as f32 / CLOCK_HZ;
        if age >= self.cfg.edge_age * self.ts {
            self.edge = None;
            return centre;
        }
        let omega = self
            .fast
            .propagate(self.fast.state(), self.fast.previous_input(), u, d_hat)[1];
        let y = (e.at + omega * age).clamp(0.0, RAD_PER_COUNT);
        if y.is_finite() {
            y
        } else {
            centre
        }
    }
}

#[cfg(test)]
#[path = "chain_tests.rs"]
mod tests;
