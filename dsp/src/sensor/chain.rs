//! [`SensorChain`]: from the tick's registers to the two measurements a
//! drive needs — a fast one for the disturbance observer and a quiet one
//! for the law.
//!
//! ```text
//!  POSITION ─► unwrap ─► y = origin + (count + ½)·q ─┬─► PlantObserver ω_o ──────────► DOB (θ, θ̇)
//!  (VELOCITY, EDGE_TIME,                              │      (fast: keeps d̂/d)
//!   TICK_TIME: not needed)                            └─► PlantObserver ω_l ─► play ─► law (θ, θ̇)
//!  u_a (previous tick), d̂ (previous tick) ──► both observers and the play's prediction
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
//! * VELOCITY, EDGE_TIME and TICK_TIME are part of the snapshot but unused:
//!   the M-method register is one count per period (far too coarse), and an
//!   edge-time-aided measurement (θ at the tick from the exact boundary
//!   crossing) measured no better than the cell centre here.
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
//! 2 × the floating ideal):
//!
//! | observer | ideal | floating | cosim (bound) | ±2 c / 0.008 band: floating, cosim |
//! |---|---|---|---|---|
//! | T1O2 650 | 2.106e-4 (8.8 c) | 4.19e-4 | 19.0 (17.6) missed | 3.96e-4, 18.3 |
//! | IMP 45 | 7.23e-5 (3.0 c) | 1.14e-4 | 5.8 (6.0) | 1.32e-4, 6.3 |
//! | IDOB 100 | 1.029e-2 | 1.10e-2 | 461.5 (859) | 1.10e-2, 457.6 |
//! | T2O3 265 | 2.24e-4 (9.3 c) | 5.96e-4 missed | 27.3 (18.6) missed | 9.10e-4, 37.3 |
//! | MIMP 82 | 4.24e-4 (17.7 c) | 3.93e-4 | 17.2 (35.4) | 4.45e-4, 17.6 |
//!
//! The default band (±1.5 counts / ±0.012 rad/s) replaced ±2 / ±0.008:
//! IMP, MIMP and T2O3 gain (T2O3 by 1.5 ×), T1O2 loses ≈ 4 %.
//!
//! # What limits T1O2 and T2O3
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
use crate::params::{Model, ParamError};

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
}

impl Default for ChainConfig {
    /// ω_o = 10000, ω_l = 1000 rad/s, band ±1.5 counts / ±0.012 rad/s,
    /// bleed 0.003 per tick (τ ≈ 30 ms), δ = 0, origin 0 (the band chosen
    /// over ±2 counts / ±0.008 rad/s for IMP, MIMP and T2O3: see the
    /// module's measurements).
    fn default() -> Self {
        Self {
            observer_bandwidth: 10000.0,
            law_bandwidth: 1000.0,
            band_counts: 1.5,
            band_omega: 0.012,
            bleed: 0.003,
            dac_delay: 0.0,
            origin: 0.0,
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
    base: i64,
    started: bool,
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
        Ok(Self {
            cfg,
            unwrap: PositionUnwrapper::new(),
            fast,
            slow,
            play: [0.0; 2],
            band: [cfg.band_counts * RAD_PER_COUNT, cfg.band_omega],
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
        self.base = counts;
        let y = 0.5 * RAD_PER_COUNT;
        let u_old = self.slow.previous_input();
        let (tf, wf) = self.fast.update(y, u_applied_prev, d_hat_prev);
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
}

#[cfg(test)]
#[path = "chain_tests.rs"]
mod tests;
