//! The 3-state observer of the plant model (θ, θ̇ and a constant input
//! disturbance δ) driven by the applied voltage only.  Kept for callers that
//! want one smooth estimate without a disturbance observer; the drive's
//! chain is [`super::chain::SensorChain`].

use crate::params::{Model, ParamError};

// ---------------------------------------------------------------------------
// State estimator (observer of the plant model)
// ---------------------------------------------------------------------------

/// A discrete observer of the controller's plant model, driven by the
/// quantised position and the applied voltage: the smooth θ̂, θ̂̇ a real
/// drive feeds its law with instead of the raw registers.
///
/// ```text
///  u_a (applied, previous period) ──► predict: x⁻ = M·x̂ (+ Γ·u_a)   x = (θ, θ̇, δ)
///  y = count·2π/2¹⁸ (+ ½ count)   ──► correct: x̂ = x⁻ + L·(y − θ⁻)
///                                          └──► θ̂, θ̂̇ to the law and the DOB
/// ```
///
/// # Model and rules
/// * States: θ (rad), θ̇ (rad/s) and δ (V), a constant input-disturbance
///   state (δ̇ = 0) so that friction or a gain mismatch does not bias θ̂, θ̂̇
///   (it is not fed back to the law; the DC-IDOB stays in charge of
///   compensation).
/// * θ̈ = −a·θ̇ + b·(u_a + δ), discretised exactly with a zero-order hold at
///   Ts (in f64 at construction, stored as f32): M = [[1, f₁₂, g₁],
///   [0, e^{−aTs}, g₂], [0, 0, 1]], f₁₂ = (1 − e^{−aTs})/a,
///   g₂ = b·f₁₂, g₁ = b·(Ts − f₁₂)/a (series for small a·Ts).
/// * Current estimator: the correction uses this tick's count, so there is
///   no extra period of lag.  The gain L places the three eigenvalues of the
///   error dynamics e⁺ = (I − L·C)·M·e at z = e^{−ω_o·Ts} (a triple pole at
///   −ω_o rad/s), by Ackermann's formula L = α(M)·[CM; CM²; CM³]⁻¹·[0 0 1]ᵀ.
/// * The first update takes the measurement as θ̂ with θ̂̇ = δ̂ = 0 (the
///   plant is assumed at rest at start, as the law also assumes).
/// * What the quantisation leaves: a count is a cell of width q = 2π/2¹⁸;
///   feeding the cell centre makes the position noise zero-mean, ±q/2, and
///   the velocity noise is about ω_o·q/√12 (at ω_o = 200 rad/s ≈ 1.4e-3
///   rad/s, 190× finer than the M-method register's one count per period).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateEstimator {
    m12: f32,
    m22: f32,
    g1: f32,
    g2: f32,
    l: [f32; 3],
    x: [f32; 3],
    started: bool,
    bandwidth: f32,
}

/// Highest observer bandwidth ω_o, as a fraction of 1/Ts (z-pole e^{−1} ≈ 0.37).
pub const MAX_ESTIMATOR_BANDWIDTH_TS: f32 = 1.0;

impl StateEstimator {
    /// Default observer bandwidth ω_o, rad/s.
    pub const DEFAULT_BANDWIDTH: f32 = 200.0;

    /// An observer of θ̈ = −a·θ̇ + b·(u + δ) sampled at `m.ts` with a triple
    /// error pole at −ω_o (`bandwidth`, rad/s; finite, > 0 and ≤ 1/Ts).
    pub fn new(m: Model, bandwidth: f32) -> Result<Self, ParamError> {
        let ts = m.ts as f64;
        if !(bandwidth.is_finite()
            && bandwidth > 0.0
            && (bandwidth as f64) * ts <= MAX_ESTIMATOR_BANDWIDTH_TS as f64)
        {
            return Err(ParamError {
                name: "estimator bandwidth (observer pole)",
                rule: "finite, > 0 and <= 1/Ts rad/s",
                got: bandwidth,
            });
        }
        let (a, b) = (m.a as f64, m.b as f64);
        let at = a * ts;
        let m22 = libm::exp(-at);
        let (m12, g1) = if at < 1e-4 {
            (
                ts * (1.0 - at / 2.0 + at * at / 6.0),
                b * ts * ts * (0.5 - at / 6.0 + at * at / 24.0),
            )
        } else {
            let f = -libm::expm1(-at) / a;
            (f, b * (ts - f) / a)
        };
        let g2 = b * m12;
        let mm = [[1.0, m12, g1], [0.0, m22, g2], [0.0, 0.0, 1.0]];
        // O = [C·M; C·M²; C·M³], C = [1 0 0]
        let m2 = mat_mul(&mm, &mm);
        let m3 = mat_mul(&m2, &mm);
        let o = [mm[0], m2[0], m3[0]];
        let v = solve3(&o, [0.0, 0.0, 1.0]);
        // α(M) = M³ − 3p·M² + 3p²·M − p³·I
        let p = libm::exp(-(bandwidth as f64) * ts);
        let mut alpha = [[0.0f64; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { 1.0 } else { 0.0 };
                alpha[i][j] =
                    m3[i][j] - 3.0 * p * m2[i][j] + 3.0 * p * p * mm[i][j] - p * p * p * id;
            }
        }
        let mut l = [0.0f32; 3];
        for (i, li) in l.iter_mut().enumerate() {
            *li = (alpha[i][0] * v[0] + alpha[i][1] * v[1] + alpha[i][2] * v[2]) as f32;
        }
        Ok(Self {
            m12: m12 as f32,
            m22: m22 as f32,
            g1: g1 as f32,
            g2: g2 as f32,
            l,
            x: [0.0; 3],
            started: false,
            bandwidth,
        })
    }

    /// The observer gain L (θ, θ̇, δ rows).
    pub fn gain(&self) -> [f32; 3] {
        self.l
    }

    /// ω_o, rad/s.
    pub fn bandwidth(&self) -> f32 {
        self.bandwidth
    }

    /// Back to the not-started state.
    pub fn reset(&mut self) {
        self.x = [0.0; 3];
        self.started = false;
    }

    /// The position frame moved: later measurements are smaller by `dtheta`
    /// rad ([`crate::position::Frame::follow`]); θ̂ moves with them.
    pub fn shift(&mut self, dtheta: f32) {
        self.x[0] -= dtheta;
    }

    /// Estimated θ (rad), θ̇ (rad/s) and δ (V) after the last update.
    pub fn state(&self) -> [f32; 3] {
        self.x
    }

    /// One tick: the position measured now (rad) and the voltage applied
    /// over the period that just ended (V).  Returns (θ̂, θ̂̇).  A
    /// non-finite input leaves the state unchanged and is passed through (the
    /// controller's output stage then latches its fault).
    pub fn update(&mut self, theta_meas: f32, u_applied_prev: f32) -> (f32, f32) {
        if !(theta_meas.is_finite() && u_applied_prev.is_finite()) {
            return (theta_meas, f32::NAN);
        }
        if !self.started {
            self.started = true;
            self.x = [theta_meas, 0.0, 0.0];
            return (theta_meas, 0.0);
        }
        let [th, w, d] = self.x;
        let v = u_applied_prev + d;
        let th_p = th + self.m12 * w + self.g1 * v;
        let w_p = self.m22 * w + self.g2 * v;
        let eps = theta_meas - th_p;
        self.x = [
            th_p + self.l[0] * eps,
            w_p + self.l[1] * eps,
            d + self.l[2] * eps,
        ];
        if !self.x.iter().all(|v| v.is_finite()) {
            self.x = [theta_meas, 0.0, 0.0];
        }
        (self.x[0], self.x[1])
    }
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

/// Solves A·x = y by Cramer's rule (A is the observability matrix,
/// non-singular for b > 0, Ts > 0).
fn solve3(a: &[[f64; 3]; 3], y: [f64; 3]) -> [f64; 3] {
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    let mut x = [0.0; 3];
    for (j, xj) in x.iter_mut().enumerate() {
        let mut m = *a;
        for i in 0..3 {
            m[i][j] = y[i];
        }
        *xj = det(&m) / d;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::super::unwrap::RAD_PER_COUNT;
    use super::*;
    use crate::params::{NOMINAL_A, NOMINAL_B, TS};

    fn est(w: f32) -> StateEstimator {
        StateEstimator::new(Model::nominal(), w).unwrap()
    }

    #[test]
    fn estimator_error_poles_are_the_requested_triple_pole() {
        // char. polynomial of (I − L·C)·M must be (z − p)³, p = e^{−ω_o·Ts}:
        // trace 3p, sum of principal 2×2 minors 3p², determinant p³.
        let e = est(200.0);
        let (ts, a, b) = (TS as f64, NOMINAL_A as f64, NOMINAL_B as f64);
        let f12 = (1.0 - (-a * ts).exp()) / a;
        let mm = [
            [1.0, f12, b * (ts - f12) / a],
            [0.0, (-a * ts).exp(), b * f12],
            [0.0, 0.0, 1.0],
        ];
        let l = e.gain();
        let mut x = [[0.0f64; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                x[i][j] = mm[i][j] - l[i] as f64 * mm[0][j];
            }
        }
        let p = (-200.0 * ts).exp();
        let tr = x[0][0] + x[1][1] + x[2][2];
        let m2 = x[0][0] * x[1][1] - x[0][1] * x[1][0] + x[0][0] * x[2][2] - x[0][2] * x[2][0]
            + x[1][1] * x[2][2]
            - x[1][2] * x[2][1];
        let det = x[0][0] * (x[1][1] * x[2][2] - x[1][2] * x[2][1])
            - x[0][1] * (x[1][0] * x[2][2] - x[1][2] * x[2][0])
            + x[0][2] * (x[1][0] * x[2][1] - x[1][1] * x[2][0]);
        assert!((tr - 3.0 * p).abs() < 1e-5, "trace {tr} vs {}", 3.0 * p);
        assert!((m2 - 3.0 * p * p).abs() < 1e-4, "minors {m2}");
        assert!((det - p * p * p).abs() < 1e-4, "det {det}");
    }

    #[test]
    fn estimator_recovers_velocity_and_an_input_disturbance_from_counts() {
        // plant θ̈ = −aθ̇ + b(u + d) with u = 0.02 V, d = −0.05 V (so it
        // decelerates from 3 rad/s), read as 2¹⁸ counts (cell centre);
        // after 0.1 s (20 time constants of ω_o = 200) the estimate is within
        // a few count-noise levels of the truth.
        let mut e = est(200.0);
        let (a, b, ts) = (NOMINAL_A as f64, NOMINAL_B as f64, TS as f64);
        let (u, d) = (0.02f64, -0.05f64);
        let (mut th, mut w) = (0.3f64, 3.0f64);
        let q = RAD_PER_COUNT as f64;
        // first tick: at rest is assumed, so there is an initial transient
        let mut out = (0.0, 0.0);
        for _ in 0..1100 {
            let y = ((th / q).floor() + 0.5) * q;
            out = e.update(y as f32, u as f32);
            // exact enough: 64 Euler sub-steps of the plant
            for _ in 0..64 {
                let h = ts / 64.0;
                let acc = -a * w + b * (u + d);
                th += w * h + 0.5 * acc * h * h;
                w += acc * h;
            }
        }
        // `out` refers to the state before the last plant advance
        let acc = -a * w + b * (u + d);
        let w_prev = w - acc * ts;
        assert!(
            (out.1 as f64 - w_prev).abs() < 0.02,
            "ω̂ {} vs {w_prev}",
            out.1
        );
        let dd = e.state()[2] as f64;
        assert!((dd - d).abs() < 0.005, "δ̂ {dd} vs {d}");
    }

    #[test]
    fn estimator_bandwidth_is_validated() {
        use std::string::ToString;
        extern crate std;
        let e = StateEstimator::new(Model::nominal(), 0.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "estimator bandwidth (observer pole) must be finite, > 0 and <= 1/Ts rad/s, got 0"
        );
        assert!(StateEstimator::new(Model::nominal(), f32::NAN).is_err());
        assert!(StateEstimator::new(Model::nominal(), 1.1 / TS).is_err());
        assert!(StateEstimator::new(Model::nominal(), 0.9 / TS).is_ok());
    }

    #[test]
    fn estimator_passes_non_finite_input_through_without_corrupting_state() {
        let mut e = est(200.0);
        e.update(1.0, 0.0);
        let s0 = e.state();
        let (th, w) = e.update(f32::NAN, 0.0);
        assert!(th.is_nan() && w.is_nan());
        assert_eq!(e.state(), s0);
        let (th, _) = e.update(1.0, 0.0);
        assert!((th - 1.0).abs() < 1e-6);
    }
}
