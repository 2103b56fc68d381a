//! [`PlantObserver`]: the 2-state (θ, θ̇) current observer of the model
//! θ̈ = −a·θ̇ + b·(u_a + d̂), driven by the applied voltage and the
//! disturbance observer's own estimate.
//!
//! ```text
//!  tick k+1:  x⁻ = Φ(Ts)·x̂ + γ_old·u_{k−1} + γ_new·u_k + γ(Ts)·d̂_k     (exact ZOH)
//!             x̂  = x⁻ + L·(y − θ⁻)                                    (y: this tick's count)
//!
//!  DAC update δ after the tick:   t_k ──δ──┬───────── Ts − δ ──────── t_k+1
//!  the plant sees              u_{k−1}     │  u_k
//!  γ_old = Φ(Ts − δ)·γ(δ),  γ_new = γ(Ts − δ),  γ_old + γ_new = γ(Ts)
//! ```
//!
//! # Rules
//! * No disturbance state: the disturbance the model lacks is exactly
//!   d − d̂, the disturbance observer's own residual.  With y = (θ̇ + aθ)/b
//!   the model's prediction of y over a period is Ts·(u_a + d̂) — the DOB's
//!   integral term — so the DOB's `w` grows only by the observer's
//!   correction: the DOB's integral form runs on the observer's innovation
//!   and the two cannot compete (an extra δ state would, see
//!   [`super::estimator::StateEstimator`]).  For a continuous-time picture
//!   with gains l₁, l₂: w = (d − d̂)·G(s)/s with
//!   G = (l₁s + l₂)/(s² + l₁s + l₂), so d̂/d = C·G/(s + C·G): every pole of
//!   C (the internal models at 0 or ±jω) is kept, and for ω_o ≫ ωn the
//!   thesis response C/(s + C) is kept.
//! * Current estimator (this tick's count is used at once).  L places both
//!   eigenvalues of the error dynamics e⁺ = (I − L·C)·Φ·e at
//!   p = e^{−ω_o·Ts}: with Φ = [1 f; 0 m], trace = 2p and det = p² give
//!   l₁ = 1 − p²/m and l₂ = (m + p²/m − 2p)/f.
//! * Inputs: `u_applied_prev` is the voltage computed at the previous tick,
//!   which reaches the plant δ after it; the observer remembers the one
//!   before for the first δ of the period.  `d_hat_prev` is the DOB's
//!   estimate of the previous tick (held over the whole period, like the
//!   DOB's own integral).  δ = 0 is the classic ZOH.
//! * The first update takes the measurement as θ̂ with θ̂̇ = 0 (at rest).
//!   A non-finite input leaves the state unchanged and is passed through as
//!   NaN (the controller's output stage then latches its fault).

use super::zoh::Zoh;
use crate::params::{Model, ParamError};

/// Highest observer bandwidth, ω_o·Ts ≤ 1 (z-pole e^{−1} ≈ 0.37).
pub const MAX_BANDWIDTH_TS: f32 = 1.0;

/// The 2-state observer with known input (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantObserver {
    m12: f32,
    m22: f32,
    g_old: [f32; 2],
    g_new: [f32; 2],
    g_full: [f32; 2],
    l: [f32; 2],
    x: [f32; 2],
    u_old: f32,
    started: bool,
    bandwidth: f32,
    dac_delay: f32,
}

impl PlantObserver {
    /// Observer of `m` with a double error pole at −`bandwidth` rad/s
    /// (finite, > 0, ≤ 1/Ts) and the DAC update `dac_delay` s after the tick
    /// (finite, ≥ 0, < Ts).
    pub fn new(m: Model, bandwidth: f32, dac_delay: f32) -> Result<Self, ParamError> {
        let ts = m.ts as f64;
        if !(bandwidth.is_finite()
            && bandwidth > 0.0
            && (bandwidth as f64) * ts <= MAX_BANDWIDTH_TS as f64)
        {
            return Err(ParamError {
                name: "observer bandwidth (error pole)",
                rule: "finite, > 0 and <= 1/Ts rad/s",
                got: bandwidth,
            });
        }
        if !(dac_delay.is_finite() && dac_delay >= 0.0 && (dac_delay as f64) < ts) {
            return Err(ParamError {
                name: "dac_delay (DAC update after the tick)",
                rule: "finite, >= 0 and < Ts s",
                got: dac_delay,
            });
        }
        let (a, b, dl) = (m.a as f64, m.b as f64, dac_delay as f64);
        let full = Zoh::new(a, b, ts);
        let first = Zoh::new(a, b, dl);
        let rest = Zoh::new(a, b, ts - dl);
        let g_old = rest.apply([first.g1, first.g2]);
        let g_new = [rest.g1, rest.g2];
        let p = libm::exp(-(bandwidth as f64) * ts);
        let l1 = 1.0 - p * p / full.m22;
        let l2 = (full.m22 + p * p / full.m22 - 2.0 * p) / full.m12;
        let f = |v: [f64; 2]| [v[0] as f32, v[1] as f32];
        Ok(Self {
            m12: full.m12 as f32,
            m22: full.m22 as f32,
            g_old: f(g_old),
            g_new: f(g_new),
            g_full: f([full.g1, full.g2]),
            l: f([l1, l2]),
            x: [0.0; 2],
            u_old: 0.0,
            started: false,
            bandwidth,
            dac_delay,
        })
    }

    /// The gain L (θ, θ̇ rows).
    pub fn gain(&self) -> [f32; 2] {
        self.l
    }

    /// ω_o, rad/s.
    pub fn bandwidth(&self) -> f32 {
        self.bandwidth
    }

    /// δ, s.
    pub fn dac_delay(&self) -> f32 {
        self.dac_delay
    }

    /// Estimated (θ, θ̇) after the last update.
    pub fn state(&self) -> [f32; 2] {
        self.x
    }

    /// The voltage remembered for the first δ of the coming period (V).
    pub fn previous_input(&self) -> f32 {
        self.u_old
    }

    /// Move the position origin: the state's θ becomes θ + `d` (rad).  A
    /// caller that keeps θ relative to the present count (so that f32 keeps
    /// sub-count resolution at any absolute position) shifts by whole counts.
    pub fn shift(&mut self, d: f32) {
        self.x[0] += d;
    }

    /// Back to the not-started state.
    pub fn reset(&mut self) {
        self.x = [0.0; 2];
        self.u_old = 0.0;
        self.started = false;
    }

    /// The model's exact advance of `x` over one period: `u_old` for the
    /// first δ, `u_new` for the rest, `d_hat` over the whole period.
    pub fn propagate(&self, x: [f32; 2], u_old: f32, u_new: f32, d_hat: f32) -> [f32; 2] {
        [
            x[0] + self.m12 * x[1]
                + self.g_old[0] * u_old
                + self.g_new[0] * u_new
                + self.g_full[0] * d_hat,
            self.m22 * x[1]
                + self.g_old[1] * u_old
                + self.g_new[1] * u_new
                + self.g_full[1] * d_hat,
        ]
    }

    /// One tick: the position measured now (rad), the voltage computed at
    /// the previous tick (V) and the DOB's estimate of the previous tick
    /// (V).  Returns (θ̂, θ̂̇).
    pub fn update(&mut self, theta_meas: f32, u_applied_prev: f32, d_hat_prev: f32) -> (f32, f32) {
        if !(theta_meas.is_finite() && u_applied_prev.is_finite() && d_hat_prev.is_finite()) {
            return (f32::NAN, f32::NAN);
        }
        if !self.started {
            self.started = true;
            self.x = [theta_meas, 0.0];
            self.u_old = u_applied_prev;
            return (theta_meas, 0.0);
        }
        let xp = self.propagate(self.x, self.u_old, u_applied_prev, d_hat_prev);
        let eps = theta_meas - xp[0];
        let x = [xp[0] + self.l[0] * eps, xp[1] + self.l[1] * eps];
        self.u_old = u_applied_prev;
        self.x = if x.iter().all(|v| v.is_finite()) {
            x
        } else {
            [theta_meas, 0.0]
        };
        (self.x[0], self.x[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{NOMINAL_A, NOMINAL_B, TS};
    extern crate std;
    use std::string::ToString;

    fn obs(w: f32, delay: f32) -> PlantObserver {
        PlantObserver::new(Model::nominal(), w, delay).unwrap()
    }

    /// Exact solution of θ̈ = −aθ̇ + b·v over h from (θ, θ̇), v held.
    fn exact(x: [f64; 2], v: f64, h: f64) -> [f64; 2] {
        let (a, b) = (NOMINAL_A as f64, NOMINAL_B as f64);
        let e = (-a * h).exp();
        [
            x[0] + x[1] * (1.0 - e) / a + b * v / a * (h - (1.0 - e) / a),
            x[1] * e + b * v / a * (1.0 - e),
        ]
    }

    #[test]
    fn error_poles_are_the_requested_double_pole() {
        // char. polynomial of (I − L·C)·Φ must be (z − p)², p = e^{−ω_o·Ts}
        for w in [200.0f32, 1000.0, 8000.0] {
            let o = obs(w, 0.0);
            let (ts, a) = (TS as f64, NOMINAL_A as f64);
            let (f, m) = ((1.0 - (-a * ts).exp()) / a, (-a * ts).exp());
            let [l1, l2] = o.gain().map(|v| v as f64);
            let x = [[1.0 - l1, (1.0 - l1) * f], [-l2, m - l2 * f]];
            let p = (-(w as f64) * ts).exp();
            let tr = x[0][0] + x[1][1];
            let det = x[0][0] * x[1][1] - x[0][1] * x[1][0];
            assert!(
                (tr - 2.0 * p).abs() < 1e-6,
                "w={w}: trace {tr} vs {}",
                2.0 * p
            );
            assert!((det - p * p).abs() < 1e-6, "w={w}: det {det} vs {}", p * p);
        }
    }

    #[test]
    fn prediction_is_exact_for_an_input_split_by_the_dac_delay() {
        // The plant sees u_{k−1} for δ = 0.3·Ts after each tick, then u_k,
        // and a disturbance d equal to the fed d̂: measured exactly, the
        // observer's innovation stays at f32 rounding.  The same data through
        // an observer that assumes δ = 0 leaves a visible error.
        let ts = TS as f64;
        let dl = 0.3 * ts;
        let mut exact_o = obs(1000.0, dl as f32);
        let mut naive = obs(1000.0, 0.0);
        let mut x = [0.25f64, 0.0];
        let (mut u_old, d) = (0.0f64, -0.04f64);
        let (mut worst, mut worst_naive) = (0.0f64, 0.0f64);
        for k in 0..400 {
            let u = 0.3 * (k as f64 * 0.05).sin() + if k % 7 == 0 { 0.2 } else { 0.0 };
            let got = exact_o.update(x[0] as f32, u_old as f32, d as f32);
            let gn = naive.update(x[0] as f32, u_old as f32, d as f32);
            if k > 0 {
                worst = worst.max((got.1 as f64 - x[1]).abs());
                worst_naive = worst_naive.max((gn.1 as f64 - x[1]).abs());
            }
            // the period after tick k: u_old (the previous command) for δ, then u
            x = exact(exact(x, u_old + d, dl), u + d, ts - dl);
            u_old = u;
        }
        assert!(
            worst < 2e-4,
            "split-input observer velocity error {worst} rad/s"
        );
        assert!(
            worst_naive > 10.0 * worst,
            "δ = 0 observer: {worst_naive} vs {worst}"
        );
    }

    #[test]
    fn first_update_and_non_finite_inputs() {
        let mut o = obs(1000.0, 0.0);
        assert_eq!(o.update(0.5, 0.0, 0.0), (0.5, 0.0));
        let s = o.state();
        let (a, b) = o.update(f32::NAN, 0.0, 0.0);
        assert!(a.is_nan() && b.is_nan());
        let (a, _) = o.update(0.5, 0.0, f32::INFINITY);
        assert!(a.is_nan());
        assert_eq!(o.state(), s);
        o.reset();
        assert_eq!(o.update(-1.0, 0.0, 0.0), (-1.0, 0.0));
    }

    #[test]
    fn parameters_are_validated() {
        let e = PlantObserver::new(Model::nominal(), 0.0, 0.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "observer bandwidth (error pole) must be finite, > 0 and <= 1/Ts rad/s, got 0"
        );
        assert!(PlantObserver::new(Model::nominal(), f32::NAN, 0.0).is_err());
        assert!(PlantObserver::new(Model::nominal(), 1.01 / TS, 0.0).is_err());
        assert!(PlantObserver::new(Model::nominal(), 0.99 / TS, 0.0).is_ok());
        let e = PlantObserver::new(Model::nominal(), 1000.0, -1e-6).unwrap_err();
        assert_eq!(
            e.to_string(),
            "dac_delay (DAC update after the tick) must be finite, >= 0 and < Ts s, got -0.000001"
        );
        assert!(PlantObserver::new(Model::nominal(), 1000.0, TS).is_err());
        assert!(PlantObserver::new(Model::nominal(), 1000.0, f32::NAN).is_err());
        assert!(PlantObserver::new(Model::nominal(), 1000.0, 0.99 * TS).is_ok());
    }
}
