//! The sensor side as the DSP sees it (SPEC §2 registers).
//!
//! ```text
//!  POSITION (i32, wraps) ──► PositionUnwrapper ──► i64 counts ──► θ = counts·2π/2¹⁸ rad
//!  VELOCITY (Q16.16 counts/period) ──────────────► θ̇ = v/65536 · (2π/2¹⁸) / Ts rad/s
//!  (POSITION, EDGE_TIME, TICK_TIME) ──► MtEstimator ──► θ̇ (DSP-side M/T)
//!  (θ of the count's cell centre, applied u) ──► StateEstimator ──► θ̂, θ̂̇
//! ```
//!
//! The raw registers are too coarse for the JCTOC's terminal approach (one
//! count per period of M-method velocity is 0.264 rad/s); a drive feeds its
//! law from [`StateEstimator`], an observer of the plant model (see there).
//!
//! # Unwrapping
//! Successive POSITION reads differ by far less than 2³¹ counts per period
//! (that would be 2³¹/2¹⁸ = 8192 rev per 91 µs), so the signed wrapping
//! difference `raw.wrapping_sub(last)` is the true count change and the
//! accumulated i64 never jumps at the 32-bit wrap.
//!
//! # DSP-side M/T
//! In a window with edges (POSITION changed): v = ΔPOSITION between the last
//! edges of this and the previous window-with-edges divided by the time
//! between those edges (EDGE_TIME difference, u32 wrapping cycles at 90 MHz).
//! In a window without an edge the magnitude is bounded by 1 count / (cycles
//! since the last edge), so it decays toward 0, and after `timeout_cycles`
//! without an edge the estimate is 0.  The first sample gives 0.

use core::f32::consts::PI;

use crate::params::{Model, ParamError, CLOCK_HZ, COUNTS_PER_REV, TS};

/// Radians per encoder count, 2π/2¹⁸.
pub const RAD_PER_COUNT: f32 = 2.0 * PI / COUNTS_PER_REV as f32;

/// Radians of an accumulated count.
pub fn counts_to_rad(counts: i64) -> f32 {
    // split to keep f32 precision for large counts: whole revolutions + rest
    let rev = counts.div_euclid(COUNTS_PER_REV as i64);
    let rem = counts.rem_euclid(COUNTS_PER_REV as i64);
    rev as f32 * (2.0 * PI) + rem as f32 * RAD_PER_COUNT
}

/// rad/s of a VELOCITY register value (Q16.16 counts per sample period Ts).
pub fn velocity_q16_to_rad_s(raw: i32, ts: f32) -> f32 {
    (raw as f32 / 65536.0) * RAD_PER_COUNT / ts
}

/// rad/s of a VELOCITY register value at the nominal Ts.
pub fn velocity_q16_nominal(raw: i32) -> f32 {
    velocity_q16_to_rad_s(raw, TS)
}

/// Unwraps the 32-bit POSITION register into an i64 count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PositionUnwrapper {
    last: i32,
    acc: i64,
    started: bool,
}

impl PositionUnwrapper {
    /// Starts at the first read (its value is taken as is).
    pub fn new() -> Self {
        Self::default()
    }

    /// Feed one POSITION read; returns the unwrapped count.
    pub fn update(&mut self, raw: i32) -> i64 {
        if self.started {
            self.acc += raw.wrapping_sub(self.last) as i64;
        } else {
            self.acc = raw as i64;
            self.started = true;
        }
        self.last = raw;
        self.acc
    }

    /// Unwrapped count so far.
    pub fn counts(&self) -> i64 {
        self.acc
    }
}

/// One tick's snapshot of the timing registers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Snapshot {
    /// POSITION (i32 counts).
    pub position: i32,
    /// EDGE_TIME (u32 clock cycles of the last counted edge).
    pub edge_time: u32,
    /// TICK_TIME (u32 clock cycles of the tick).
    pub tick_time: u32,
}

/// DSP-side M/T velocity estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MtEstimator {
    last_pos: i32,
    last_edge_pos: i32,
    last_edge_time: u32,
    have_edge: bool,
    started: bool,
    v: f32,
    timeout_cycles: u32,
}

impl MtEstimator {
    /// Default standstill timeout: 0.1 s of clock cycles.
    pub const DEFAULT_TIMEOUT: u32 = 9_000_000;

    /// With a standstill timeout in clock cycles (≥ 1).
    pub fn new(timeout_cycles: u32) -> Self {
        Self {
            last_pos: 0,
            last_edge_pos: 0,
            last_edge_time: 0,
            have_edge: false,
            started: false,
            v: 0.0,
            timeout_cycles: timeout_cycles.max(1),
        }
    }

    /// Feed one snapshot; returns rad/s.
    pub fn update(&mut self, s: &Snapshot) -> f32 {
        if !self.started {
            self.started = true;
            self.last_pos = s.position;
            self.v = 0.0;
            return 0.0;
        }
        let moved = s.position != self.last_pos;
        self.last_pos = s.position;
        if moved {
            if self.have_edge {
                let dc = s.edge_time.wrapping_sub(self.last_edge_time);
                let dn = s.position.wrapping_sub(self.last_edge_pos);
                if dc > 0 {
                    self.v = dn as f32 * RAD_PER_COUNT * CLOCK_HZ / dc as f32;
                }
            }
            self.have_edge = true;
            self.last_edge_pos = s.position;
            self.last_edge_time = s.edge_time;
        } else if self.have_edge {
            let since = s.tick_time.wrapping_sub(self.last_edge_time);
            if since >= self.timeout_cycles {
                self.v = 0.0;
            } else if since > 0 {
                let bound = RAD_PER_COUNT * CLOCK_HZ / since as f32;
                if libm::fabsf(self.v) > bound {
                    self.v = if self.v > 0.0 { bound } else { -bound };
                }
            }
        }
        self.v
    }
}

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
    use super::*;
    use crate::params::{NOMINAL_A, NOMINAL_B};

    #[test]
    fn unwraps_across_the_32_bit_wrap() {
        let mut u = PositionUnwrapper::new();
        assert_eq!(u.update(i32::MAX - 5), i32::MAX as i64 - 5);
        assert_eq!(u.update(i32::MIN + 4), i32::MAX as i64 + 5);
        assert_eq!(u.update(i32::MAX - 1), i32::MAX as i64 - 1);
    }

    #[test]
    fn radians_per_revolution() {
        assert!((counts_to_rad(1 << 18) - 2.0 * PI).abs() < 1e-6);
        assert!((counts_to_rad(-(1 << 17)) + PI).abs() < 1e-6);
    }

    #[test]
    fn q16_velocity() {
        // one count per period = (2π/2¹⁸)/Ts rad/s
        let v = velocity_q16_nominal(1 << 16);
        assert!((v - RAD_PER_COUNT / TS).abs() < 1e-3);
    }

    #[test]
    fn mt_estimate_of_constant_speed_and_decay() {
        // 10 counts per 8192 cycles, edges evenly spaced, with u32 wrap in the middle
        let mut m = MtEstimator::new(MtEstimator::DEFAULT_TIMEOUT);
        let t0 = u32::MAX - 20_000;
        let mut v = 0.0;
        for i in 0..6u32 {
            let tick = t0.wrapping_add(i * 8192);
            let pos = (i * 10) as i32;
            let edge = tick.wrapping_sub(100);
            v = m.update(&Snapshot {
                position: pos,
                edge_time: edge,
                tick_time: tick,
            });
        }
        let truth = 10.0 * RAD_PER_COUNT * CLOCK_HZ / 8192.0;
        assert!((v - truth).abs() < 1e-3 * truth, "{v} vs {truth}");
        // no more edges: bounded by 1 count / time since the last edge
        let last_edge = t0.wrapping_add(5 * 8192).wrapping_sub(100);
        let tick = t0.wrapping_add(200 * 8192);
        let v2 = m.update(&Snapshot {
            position: 50,
            edge_time: last_edge,
            tick_time: tick,
        });
        let bound = RAD_PER_COUNT * CLOCK_HZ / tick.wrapping_sub(last_edge) as f32;
        assert!(v2 > 0.0 && v2 <= bound * 1.0001);
        let v3 = m.update(&Snapshot {
            position: 50,
            edge_time: last_edge,
            tick_time: tick.wrapping_add(9_100_000),
        });
        assert_eq!(v3, 0.0);
    }

    // --- state estimator ---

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

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 64, ..Default::default() })]
        #[test]
        fn unwrapped_count_tracks_the_true_count(start in proptest::num::i64::ANY, steps in proptest::collection::vec(-100_000i64..100_000, 1..50)) {
            let start = start / 4; // stay far from i64 overflow
            let mut u = PositionUnwrapper::new();
            let mut truth = start;
            u.update(truth as i32);
            let base = (truth as i32) as i64 - truth; // first read is taken as is
            for d in steps {
                truth += d;
                let got = u.update(truth as i32); // the register is the low 32 bits
                proptest::prop_assert_eq!(got, truth + base);
            }
        }
    }
}
