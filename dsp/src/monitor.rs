//! Plausibility monitor: does the measured motion fit the voltage applied?
//!
//! ```text
//!   window start: x_m ← (θ_meas, θ̇_est)
//!   each period:  x_m ← M·x_m + Γ·u_applied          (the controller's model, no disturbance)
//!                 x_u ← M·x_u + Γ·u_applied          (the same from rest: the voltage's share alone)
//!   window end:   d_implied = (θ_meas − θ_m) / G_W    (G_W: θ response to 1 V held over the window)
//!                 u_w = θ_u / G_W                     (the window's voltage, as one held level)
//!                 |d_implied| > max_disturbance + gain_tolerance·|u_w| in `trips` consecutive windows → trip
//! ```
//!
//! # Why
//! A lost encoder channel (cable off) produces no illegal transition: the
//! live channel alone dithers the count by ±1, the measured position freezes,
//! the law pushes harder and the motor runs away. To any disturbance
//! observer this looks like a load torque equal to the drive's effort, so the
//! only thing that separates it from a real load is size: the disturbance the
//! measured motion implies, given the applied voltage, is larger than any load
//! the machine can have. The same check catches a wrong sign or a
//! disconnected motor.
//!
//! # Rules
//! * `max_disturbance` is the largest matched disturbance (V) the application
//!   expects; the default 1 V is 2.5× the thesis triangle's peak (0.4 V).
//! * `gain_tolerance` is the plant-gain error the application accepts
//!   (motor constant, amplifier gain, inertia; default 0.3 = ±30 %). A plant
//!   g times as strong as the model implies a disturbance of (g − 1)·u for a
//!   held voltage u, so a window that applied `u_w` may imply up to
//!   `gain_tolerance·|u_w|` more than `max_disturbance`. Without it a 20 %
//!   weaker plant trips the 1 V default at 4.5 V of effort (measured: the
//!   bounded JCTOC at k = 30 000, `testbench/tests/cosim_jctoc_lim.rs`).
//!   It raises the bound only while the law pushes: a lost channel while
//!   coasting (the case below) is judged against `max_disturbance` alone,
//!   and one that makes the law push u implies ≈ u and still trips for
//!   |u| > max_disturbance / (1 − gain_tolerance).
//! * Trip time: a channel lost p periods before a window ends leaves the
//!   measurement θ̇·p·Ts short there, implying θ̇·p·Ts/G_W volts
//!   (G_W ≈ b·T_W²/2, T_W = window·Ts; a whole window: 2θ̇/(b·T_W), at the
//!   defaults — 64 periods, 5.8 ms — 1.9 V per rad/s). It trips at that
//!   window's end if p > m* = max_disturbance·G_W/(|θ̇|·Ts), else at the
//!   next one (`trips` = 1): never later than window + m* periods after the
//!   loss. Measured through the co-simulated loop at 8.9 rad/s (m* = 3.8):
//!   17 periods (1.56 ms) for a loss 17 periods before the window end, 5
//!   for 5, 66 (6.0 ms) for 2 (`testbench/tests/cosim_fault_injection.rs`).
//!   The next window starts from the estimator's velocity, which a frozen
//!   measurement also drags to 0, so with `trips` > 1 the later windows must
//!   be implausible by the effort alone (|u| > max_disturbance).
//! * Holding position with the count dithering across a boundary implies
//!   ≈ 2·q/(b·T_W²) ≈ 8e-6 V: no false trip.
//! * The first window starts at the first update; [`Monitor::shift`] follows
//!   the position frame.

use crate::params::{Model, ParamError};

/// Monitor settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorConfig {
    /// Window length, sample periods (8..=4096).
    pub window: u32,
    /// Largest plausible matched disturbance, V (finite, > 0).
    pub max_disturbance: f32,
    /// Consecutive implausible windows before a trip (1..=16).
    pub trips: u32,
    /// Accepted plant-gain error, a fraction (finite, in 0..1).
    pub gain_tolerance: f32,
}

impl Default for MonitorConfig {
    fn default() -> Self {
        Self {
            window: 64,
            max_disturbance: 1.0,
            trips: 1,
            gain_tolerance: 0.3,
        }
    }
}

impl MonitorConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(8..=4096).contains(&self.window) {
            return Err(ParamError {
                name: "monitor window (sample periods)",
                rule: "an integer in 8..=4096",
                got: self.window as f32,
            });
        }
        if !(self.max_disturbance.is_finite() && self.max_disturbance > 0.0) {
            return Err(ParamError {
                name: "monitor max_disturbance (V)",
                rule: "finite and > 0",
                got: self.max_disturbance,
            });
        }
        if !(1..=16).contains(&self.trips) {
            return Err(ParamError {
                name: "monitor trips (consecutive windows)",
                rule: "an integer in 1..=16",
                got: self.trips as f32,
            });
        }
        if !(self.gain_tolerance.is_finite() && (0.0..1.0).contains(&self.gain_tolerance)) {
            return Err(ParamError {
                name: "monitor gain_tolerance (fraction)",
                rule: "finite and in [0, 1)",
                got: self.gain_tolerance,
            });
        }
        Ok(())
    }
}

/// The plausibility monitor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Monitor {
    cfg: MonitorConfig,
    m12: f32,
    m22: f32,
    g1: f32,
    g2: f32,
    gain_w: f32,
    th: f32,
    w: f32,
    th_u: f32,
    w_u: f32,
    n: u32,
    started: bool,
    strikes: u32,
    last_implied: f32,
}

impl Monitor {
    /// A monitor of the controller's model `m`.
    pub fn new(cfg: MonitorConfig, m: Model) -> Result<Self, ParamError> {
        cfg.validate()?;
        let (ts, a, b) = (m.ts as f64, m.a as f64, m.b as f64);
        let at = a * ts;
        let m22 = libm::exp(-at);
        let m12 = if at < 1e-6 {
            ts * (1.0 - at / 2.0)
        } else {
            -libm::expm1(-at) / a
        };
        let g1 = if at < 1e-4 {
            b * ts * ts * (0.5 - at / 6.0)
        } else {
            b * (ts - m12) / a
        };
        let g2 = b * m12;
        // θ after `window` periods of 1 V from rest
        let (mut th, mut w) = (0.0f64, 0.0f64);
        for _ in 0..cfg.window {
            th += m12 * w + g1;
            w = m22 * w + g2;
        }
        Ok(Self {
            cfg,
            m12: m12 as f32,
            m22: m22 as f32,
            g1: g1 as f32,
            g2: g2 as f32,
            gain_w: th as f32,
            th: 0.0,
            w: 0.0,
            th_u: 0.0,
            w_u: 0.0,
            n: 0,
            started: false,
            strikes: 0,
            last_implied: 0.0,
        })
    }

    /// The settings.
    pub fn config(&self) -> &MonitorConfig {
        &self.cfg
    }

    /// The disturbance implied by the last complete window, V.
    pub fn last_implied(&self) -> f32 {
        self.last_implied
    }

    /// Back to the not-started state.
    pub fn reset(&mut self) {
        self.started = false;
        self.strikes = 0;
        self.n = 0;
        self.last_implied = 0.0;
    }

    /// The position frame moved by `dtheta` rad.
    pub fn shift(&mut self, dtheta: f32) {
        self.th -= dtheta;
    }

    /// One tick: measured θ (rad, frame-relative), estimated θ̇ (rad/s) and
    /// the voltage applied over the period that just ended. Returns true when
    /// the monitor trips (then again every later window until [`Monitor::reset`]).
    pub fn update(&mut self, theta: f32, omega_est: f32, u_applied_prev: f32) -> bool {
        if !self.started {
            self.started = true;
            self.th = theta;
            self.w = omega_est;
            self.th_u = 0.0;
            self.w_u = 0.0;
            self.n = 0;
            return false;
        }
        let u = u_applied_prev;
        let th = self.th + self.m12 * self.w + self.g1 * u;
        self.w = self.m22 * self.w + self.g2 * u;
        self.th = th;
        let th_u = self.th_u + self.m12 * self.w_u + self.g1 * u;
        self.w_u = self.m22 * self.w_u + self.g2 * u;
        self.th_u = th_u;
        self.n += 1;
        if self.n < self.cfg.window {
            return false;
        }
        let implied = (theta - self.th) / self.gain_w;
        let u_w = self.th_u / self.gain_w;
        self.last_implied = implied;
        let bound = self.cfg.max_disturbance + self.cfg.gain_tolerance * libm::fabsf(u_w);
        let bad = !(implied.is_finite() && bound.is_finite()) || libm::fabsf(implied) > bound;
        self.strikes = if bad { self.strikes + 1 } else { 0 };
        self.th = theta;
        self.w = omega_est;
        self.th_u = 0.0;
        self.w_u = 0.0;
        self.n = 0;
        self.strikes >= self.cfg.trips
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::string::ToString;

    /// The exact plant θ̈ = −aθ̇ + b(u + d) over one period (a ≈ 0 series).
    fn plant(th: &mut f64, w: &mut f64, v: f64) {
        let (ts, b) = (crate::params::TS as f64, crate::params::NOMINAL_B as f64);
        *th += *w * ts + 0.5 * b * v * ts * ts;
        *w += b * v * ts;
    }

    #[test]
    fn a_constant_disturbance_is_measured_as_itself() {
        let mut m = Monitor::new(MonitorConfig::default(), Model::nominal()).unwrap();
        let (mut th, mut w) = (0.0f64, 0.0f64);
        let (u, d) = (0.3, -0.6);
        for _ in 0..=64 {
            m.update(th as f32, w as f32, u);
            plant(&mut th, &mut w, u as f64 + d);
        }
        assert!(
            (m.last_implied() as f64 - d).abs() < 0.02,
            "{}",
            m.last_implied()
        );
    }

    #[test]
    fn a_frozen_position_while_moving_trips_at_the_window_end() {
        // moving at 2 rad/s, then the measurement freezes at the next tick
        let run = |trips: u32, omega_after: f32| {
            let cfg = MonitorConfig {
                trips,
                ..MonitorConfig::default()
            };
            let mut m = Monitor::new(cfg, Model::nominal()).unwrap();
            let (th, w) = (0.0f32, 2.0f32);
            m.update(th, w, 0.0);
            (1..=300).find(|_| m.update(th + w * crate::params::TS, omega_after, 0.0))
        };
        assert_eq!(run(1, 0.0), Some(64));
        // the second window starts from the estimator's velocity: still 2 rad/s → trips
        assert_eq!(run(2, 2.0), Some(128));
        // an estimator that followed the frozen count to rest: no second strike
        assert_eq!(run(2, 0.0), None);
    }

    /// A plant 20 % weaker than the model under a held 4.5 V implies
    /// −0.2·4.5 = −0.9 V over a window started at rest, 1.2 V from 6 V:
    /// within 1 V + 0.3·|u| and not within 1 V alone.
    #[test]
    fn a_weaker_plant_is_within_the_gain_tolerance() {
        let run = |tol: f32, u: f32| {
            let cfg = MonitorConfig {
                gain_tolerance: tol,
                ..MonitorConfig::default()
            };
            let mut m = Monitor::new(cfg, Model::nominal()).unwrap();
            let (ts, b) = (
                crate::params::TS as f64,
                0.8 * crate::params::NOMINAL_B as f64,
            );
            let (mut th, mut w) = (0.0f64, 0.0f64);
            let mut tripped = false;
            for _ in 0..=64 {
                tripped |= m.update(th as f32, w as f32, u);
                th += w * ts + 0.5 * b * u as f64 * ts * ts;
                w += b * u as f64 * ts;
            }
            (tripped, m.last_implied())
        };
        let (tripped, implied) = run(0.3, 6.0);
        assert!((implied + 1.2).abs() < 0.03, "implied {implied}");
        assert!(!tripped);
        assert!(!run(0.3, -6.0).0);
        assert!(
            run(0.0, 6.0).0,
            "without the tolerance 1.2 V trips the 1 V bound"
        );
        assert!(!run(0.0, 4.5).0, "0.9 V is within 1 V");
        // the bound grows with the effort: 0.02 at 6 V is 1.12 V, below 1.2 V
        assert!(run(0.02, 6.0).0);
    }

    /// A frozen count while the law pushes 3 V implies ≈ 3 V plus the
    /// motion: beyond 1 V + 0.3·3 V, so it still trips.
    #[test]
    fn a_frozen_position_under_effort_trips_despite_the_tolerance() {
        let mut m = Monitor::new(MonitorConfig::default(), Model::nominal()).unwrap();
        m.update(0.0, 0.0, 3.0);
        assert_eq!((1..=300).find(|_| m.update(0.0, 0.0, 3.0)), Some(64));
        assert!(m.last_implied() < -2.9, "{}", m.last_implied());
    }

    #[test]
    fn dither_across_a_count_does_not_trip() {
        let mut m = Monitor::new(MonitorConfig::default(), Model::nominal()).unwrap();
        let q = crate::sensor::RAD_PER_COUNT;
        for k in 0..10_000 {
            let th = if (k / 3) % 2 == 0 { 0.0 } else { q };
            assert!(!m.update(th, 0.0, 0.0), "tick {k}");
        }
        assert!(m.last_implied().abs() < 1e-4);
    }

    #[test]
    fn settings_are_validated() {
        let bad = MonitorConfig {
            window: 4,
            ..MonitorConfig::default()
        };
        assert_eq!(
            bad.validate().unwrap_err().to_string(),
            "monitor window (sample periods) must be an integer in 8..=4096, got 4"
        );
        let bad = MonitorConfig {
            max_disturbance: f32::NAN,
            ..MonitorConfig::default()
        };
        assert_eq!(
            bad.validate().unwrap_err().to_string(),
            "monitor max_disturbance (V) must be finite and > 0, got NaN"
        );
        let bad = MonitorConfig {
            trips: 0,
            ..MonitorConfig::default()
        };
        assert!(Monitor::new(bad, Model::nominal()).is_err());
        for tol in [-0.1f32, 1.0, f32::INFINITY] {
            let bad = MonitorConfig {
                gain_tolerance: tol,
                ..MonitorConfig::default()
            };
            assert_eq!(
                bad.validate().unwrap_err().to_string(),
                std::format!(
                    "monitor gain_tolerance (fraction) must be finite and in [0, 1), got {tol}"
                )
            );
        }
    }
}
