//! Law probes: replace the measurement the law gets, to find out how good a
//! sensor would have to be (used by [`super::run_probed`]).
//!
//! ```text
//!  plant θ, θ̇ ──► probe.law(t, θ, θ̇) ──Some(θ', θ̇')──► law       (the DOB keeps
//!                                 └─────None──► the front end's  the front end's
//!                                               law measurement  measurement)
//!  controller's u, d̂ ──► probe.applied(u, d̂)
//! ```
//!
//! [`WithheldResidual`] is the oracle of the sensing-limit experiment
//! (`cargo run --release -p jcservo-testbench --example sensing_limits`):
//! the law sees the exact state, except for a window after each given
//! instant (the disturbance's corners), in which it sees what the nominal
//! model predicts from the state at the instant with the applied u + d̂ —
//! everything but the residual d − d̂ that began there. A window of 0 is
//! the exact state throughout. No causal sensor can do better than this
//! oracle for a window as long as it takes the residual to show in the
//! measurement.

use jcservo_dsp::params::Model;
use nalgebra::{Matrix2, Vector2};

/// Replaces the law's measurement (see the module docs).
pub trait LawProbe {
    /// Before the law's step at time `t` with the plant at (`theta`,
    /// `omega`) (absolute rad, rad/s): the law's measurement in the same
    /// units, or None to keep the front end's.
    fn law(&mut self, t: f64, theta: f64, omega: f64) -> Option<(f64, f64)>;
    /// After the step: the voltage applied over the coming period and the
    /// observer's d̂.
    fn applied(&mut self, u: f32, d_hat: f32);
}

/// The exact state with the residual withheld for `window` s after each
/// instant `first + k·every` (see the module docs).
#[derive(Debug, Clone)]
pub struct WithheldResidual {
    phi: Matrix2<f64>,
    gamma: Vector2<f64>,
    window: f64,
    first: f64,
    every: f64,
    /// The predicted (θ, θ̇) while a window is open.
    pred: Option<Vector2<f64>>,
    /// Index of the last instant whose window was opened.
    opened: Option<i64>,
    /// Largest |θ − θ_predicted| seen inside a window, rad.
    max_gap: f64,
}

impl WithheldResidual {
    /// For the nominal model `m` (its a, b, Ts); instants `first + k·every`
    /// (k ≥ 0), windows of `window` s (0: the exact state throughout).
    pub fn new(m: Model, window: f64, first: f64, every: f64) -> Result<Self, String> {
        if !(window.is_finite() && window >= 0.0) {
            return Err(format!("window must be finite and >= 0 s, got {window}"));
        }
        if !(every.is_finite() && every > window) {
            return Err(format!(
                "every must be finite and > window ({window} s), got {every}"
            ));
        }
        if !first.is_finite() {
            return Err(format!("first must be finite, got {first}"));
        }
        let (phi, gamma) = crate::plant::zoh(m.a as f64, m.b as f64, m.ts as f64);
        Ok(Self {
            phi,
            gamma,
            window,
            first,
            every,
            pred: None,
            opened: None,
            max_gap: 0.0,
        })
    }

    /// The largest distance, rad, by which the withheld residual had moved
    /// the shaft away from the law's view inside any window so far: what a
    /// sensor would have had to resolve to tell the law sooner.
    pub fn max_gap(&self) -> f64 {
        self.max_gap
    }
}

impl LawProbe for WithheldResidual {
    fn law(&mut self, t: f64, theta: f64, omega: f64) -> Option<(f64, f64)> {
        let k = ((t - self.first) / self.every).floor() as i64;
        let since = t - (self.first + k as f64 * self.every);
        let open = k >= 0 && since < self.window;
        if !open {
            self.pred = None;
            return Some((theta, omega));
        }
        if self.opened != Some(k) {
            self.opened = Some(k);
            self.pred = Some(Vector2::new(theta, omega));
        }
        let p = self.pred?;
        self.max_gap = self.max_gap.max((theta - p[0]).abs());
        Some((p[0], p[1]))
    }

    fn applied(&mut self, u: f32, d_hat: f32) {
        if let Some(x) = self.pred.as_mut() {
            *x = self.phi * *x + self.gamma * (u as f64 + d_hat as f64);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m() -> Model {
        Model::nominal()
    }

    #[test]
    fn outside_the_windows_it_is_the_exact_state() {
        let mut p = WithheldResidual::new(m(), 0.002, 0.025, 0.05).unwrap();
        assert_eq!(p.law(0.01, 1.5, -0.25), Some((1.5, -0.25)));
        assert_eq!(p.law(0.0271, 1.5, -0.25), Some((1.5, -0.25)));
        // a zero window never opens
        let mut z = WithheldResidual::new(m(), 0.0, 0.025, 0.05).unwrap();
        assert_eq!(z.law(0.025, 2.0, 0.5), Some((2.0, 0.5)));
    }

    #[test]
    fn inside_a_window_it_is_the_model_prediction_from_its_start() {
        // ground truth: the plant's own exact ZOH of θ̈ = −a·θ̇ + b·v
        let mm = m();
        let (a, b, ts) = (mm.a as f64, mm.b as f64, mm.ts as f64);
        let mut p = WithheldResidual::new(mm, 10.0 * ts, 0.0, 1.0).unwrap();
        assert_eq!(p.law(0.0, 1.0, 0.2), Some((1.0, 0.2)));
        p.applied(0.25, 0.05);
        // the plant's θ, θ̇ are ignored inside the window, and the gap kept
        let (th, w) = p.law(ts, 9.0, 9.0).unwrap();
        assert!((p.max_gap() - (9.0 - th)).abs() < 1e-12);
        let v = 0.3;
        let one_minus_e = -(-a * ts).exp_m1(); // 1 − e^(−a·Ts) without cancellation
        let w_true = 0.2 * (1.0 - one_minus_e) + b * v / a * one_minus_e;
        let th_true = 1.0 + 0.2 * one_minus_e / a + b * v / a * (ts - one_minus_e / a);
        // the matrix exponential agrees with the closed form to ≈ 1e-11
        assert!((w - w_true).abs() < 1e-9, "{w} vs {w_true}");
        assert!((th - th_true).abs() < 1e-9, "{th} vs {th_true}");
        // the next instant's window restarts from the plant
        assert_eq!(p.law(1.0, 3.0, 0.0), Some((3.0, 0.0)));
    }

    #[test]
    fn bad_windows_are_refused_by_name() {
        let e = WithheldResidual::new(m(), -1.0, 0.0, 0.05).unwrap_err();
        assert_eq!(e, "window must be finite and >= 0 s, got -1");
        let e = WithheldResidual::new(m(), 0.05, 0.0, 0.05).unwrap_err();
        assert_eq!(e, "every must be finite and > window (0.05 s), got 0.05");
        let e = WithheldResidual::new(m(), 0.0, f64::NAN, 0.05).unwrap_err();
        assert_eq!(e, "first must be finite, got NaN");
    }
}
