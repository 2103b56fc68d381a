//! The plant's gain relative to the model, estimated from the motion, so
//! that the bounded JCTOC stays time optimal and overshoot-free on a plant
//! whose gain is not the model's (±20 %).
//!
//! # Why the observer alone is not enough
//!
//! A plant of gain g·b behind the IDOB (C = ωn) follows the acceleration
//! the law plans, c, as
//!
//! ```text
//!   θ̈ = G(s)·c,    G(s) = g·(s + ωn)/(s + g·ωn)
//! ```
//!
//! (the observer sees the mismatch as the matched disturbance
//! d = (g − 1)·u_a and removes it at the rate g·ωn).  G(0) = 1, but on
//! every jerk ramp the plant runs k·(g − 1)/(g·ωn) ahead of (g > 1) or
//! behind (g < 1) the plan, and the law, which owns e3 = z and never
//! measures it, switches on a wrong e3.  Measured at ωn = 100 rad/s: 54–60
//! counts of overshoot at k = 30 000 for g = 1.2, 8.5 at k = 10⁵; 34 for
//! g = 0.8 at k = 30 000, and 1700 at r = 2, where the plant fell so far
//! behind that recovery braking saturated the driver.  A faster observer
//! shrinks the lag but not enough (ωn = 300: still 27 counts at
//! k = 30 000).
//!
//! # The estimate
//!
//! With y = (θ̇ + a·θ)/b the plant gives ẏ = g·u_a + d_o exactly (d_o:
//! load, friction), so over the period that just ended, with the voltage
//! u_a actually applied (the controller's, after the clamp):
//!
//! ```text
//!   d_k = (y_k − y_k−1)/Ts − u_a = (g − 1)·u_a + d_o
//! ```
//!
//! the observer's own disturbance signal (its w = ∫(d − d̂) dt, SPEC §4,
//! is the integral of d_k − d̂).  The least-squares line of d_k on u_a has
//! slope g − 1 and intercept d_o:
//!
//! ```text
//!   ĝ = 1 + Σ(u_a − ū)(d_k − d̄) / Σ(u_a − ū)²    centred sums over the samples
//!                                                with |u_a| ≥ GATE_V, each
//!                                                forgotten by FORGET per sample used
//! ```
//!
//! * Only samples with |u_a| ≥ [`GATE_V`] count (a moving drive): at rest
//!   the estimate is frozen, not forgotten.
//! * A constant load or friction d_o goes into the intercept, not ĝ.
//! * ĝ is 1 until Σ(u_a − ū)² ≥ [`MIN_EXCITATION`] = 50 V² (a held
//!   voltage shows no slope; the first jerk ramp of a move at k = 30 000,
//!   1 → 3.5 V, does; at higher k the reversal −A → +A does).  A lower
//!   threshold let the estimate start on a few noisy samples: in the
//!   co-simulation (quantised sensor, delays) 16 V² gave ĝ ≈ 1.5 early and
//!   80 counts of overshoot; 100 V² starts too late for the IMP observer
//!   (11 counts at k = 30 000, g = 0.8, against 7 at 50 V²).  ĝ is kept
//!   within [[`GAIN_MIN`], [`GAIN_MAX`]].
//! * Measured on the floating loop (r ∈ {2, 20}, k ∈ {30 000, 10⁵, 10⁶},
//!   g ∈ {0.8, 1, 1.2}), worst overshoot: IDOB 100 with a 0.2 V load step
//!   at the start of the move 0.01 count, with 0.05 V of Coulomb friction
//!   0.01; the quantised sensor through the state estimator 2.5 (0.74
//!   with the nominal gain, as without the estimate); T1O2 650 and T2O3
//!   265 0.01; MIMP 82 3.8; IMP 45 7.0 (k = 30 000, r = 2, g = 0.8).
//! * Dead band ([`applied`]): within [`DEAD_BAND`] = 1 % of 1 the
//!   estimate is not applied (ĝ = 1 exactly, the loop is the one without
//!   the estimate), from [`FULL_BAND`] = 2 % it is applied in full,
//!   blended in between.  Without the estimate a mismatch of 2 % costs
//!   ≈ 4 counts at k = 30 000 and 3 % ≈ 7 (measured; −2 … −3 %: 0), so
//!   what the band leaves uncorrected stays below 5 counts; the band keeps the
//!   estimate's noise with a quantised sensor (its velocity comes from a
//!   plant-model observer driven by ĝ·u_a, so it partly confirms ĝ) out of
//!   a nominal loop, whose t_f it otherwise doubled (0.13 → 0.29 s at
//!   k = 30 000, r = 2, the end game creeping the last 20 counts).
//!
//! # How the controller uses it
//!
//! ```text
//!   u_a = (u* − d̂)/ĝ          the plant then sees the model's gain
//!   observer fed ĝ·u_a        so that d̂ estimates d_o only, not (g − 1)·u_a
//! ```
//!
//! With ĝ = g the plant, the observer and the law see the nominal loop:
//! G(s) = 1, and every figure of the nominal grid holds.  Enabled by
//! [`crate::controller::Controller::with_gain_estimate`] (the closed loop
//! does so for the bounded JCTOC with an observer); without it, nothing
//! changes (ĝ = 1 exactly).

use crate::params::Model;

/// |u_a| at or above which a sample enters the estimate, V.
pub const GATE_V: f32 = 1.0;
/// Forgetting factor per sample used (memory ≈ 1024 moving samples).
pub const FORGET: f32 = 1.0 - 1.0 / 1024.0;
/// Centred Σ(u_a − ū)² needed before ĝ leaves 1, V².
pub const MIN_EXCITATION: f32 = 50.0;
/// |ĝ − 1| up to which the estimate is not applied (ĝ = 1 exactly).
pub const DEAD_BAND: f32 = 0.01;
/// |ĝ − 1| from which it is applied in full; linear blend in between.
pub const FULL_BAND: f32 = 0.02;
/// Lowest gain ratio reported.
pub const GAIN_MIN: f32 = 0.5;
/// Highest gain ratio reported.
pub const GAIN_MAX: f32 = 2.0;

/// Recursive estimate of the plant's gain over the model's (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct GainEstimator {
    a: f32,
    inv_bts: f32,
    prev: Option<(f32, f32)>,
    /// Forgotten sums over the samples used: 1, u, u², d, u·d.
    s1: f32,
    su: f32,
    suu: f32,
    sd: f32,
    sud: f32,
    raw: f32,
    gain: f32,
}

impl GainEstimator {
    /// An estimator for the model `m` (a, b, Ts); ĝ starts at 1.
    pub fn new(m: &Model) -> Self {
        Self {
            a: m.a,
            inv_bts: 1.0 / (m.b * m.ts),
            prev: None,
            s1: 0.0,
            su: 0.0,
            suu: 0.0,
            sd: 0.0,
            sud: 0.0,
            raw: 1.0,
            gain: 1.0,
        }
    }

    /// Forgets everything (ĝ = 1).
    pub fn reset(&mut self) {
        self.prev = None;
        (self.s1, self.su, self.suu, self.sd, self.sud) = (0.0, 0.0, 0.0, 0.0, 0.0);
        (self.raw, self.gain) = (1.0, 1.0);
    }

    /// Once per sample: θ (rad), θ̇ (rad/s) and the voltage applied over
    /// the period that just ended (V).  Returns ĝ for this sample.  The
    /// first call only records the state.
    pub fn update(&mut self, theta: f32, omega: f32, u_applied_prev: f32) -> f32 {
        let u = u_applied_prev;
        if let Some((t0, w0)) = self.prev {
            let d = ((omega - w0) + self.a * (theta - t0)) * self.inv_bts - u;
            if libm::fabsf(u) >= GATE_V && d.is_finite() {
                let f = FORGET;
                self.s1 = f * self.s1 + 1.0;
                self.su = f * self.su + u;
                self.suu = f * self.suu + u * u;
                self.sd = f * self.sd + d;
                self.sud = f * self.sud + u * d;
            }
            // centred sums: the slope of d on u, whatever the constant load
            let cuu = self.suu - self.su * self.su / self.s1;
            if self.s1 > 0.0 && cuu >= MIN_EXCITATION {
                let cud = self.sud - self.su * self.sd / self.s1;
                self.raw = (1.0 + cud / cuu).clamp(GAIN_MIN, GAIN_MAX);
                self.gain = applied(self.raw);
            }
        }
        self.prev = Some((theta, omega));
        self.gain
    }

    /// The last ĝ as applied (after the dead band).
    pub fn gain(&self) -> f32 {
        self.gain
    }

    /// The last least-squares estimate, before the dead band.
    pub fn raw(&self) -> f32 {
        self.raw
    }

    /// The position frame moved: every later θ is smaller by `dtheta`.
    pub fn shift(&mut self, dtheta: f32) {
        if let Some((t0, _)) = &mut self.prev {
            *t0 -= dtheta;
        }
    }
}

/// The dead band: 1 within [`DEAD_BAND`] of 1, the estimate itself from
/// [`FULL_BAND`] on, a linear blend of the two in between (continuous).
pub fn applied(raw: f32) -> f32 {
    let x = raw - 1.0;
    let w = ((libm::fabsf(x) - DEAD_BAND) / (FULL_BAND - DEAD_BAND)).clamp(0.0, 1.0);
    1.0 + x * w
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::vec::Vec;

    /// Ground truth: an exact double integrator with pole a and gain g·b
    /// driven by a voltage sequence; the estimate must find g.
    fn drive(g: f64, d_o: f64, volts: &[f64]) -> GainEstimator {
        let m = Model::nominal();
        let (a, b, ts) = (m.a as f64, m.b as f64, m.ts as f64);
        let mut e = GainEstimator::new(&m);
        let (mut th, mut w) = (0.0f64, 0.0f64);
        let mut u_prev = 0.0f64;
        for &u in volts {
            e.update(th as f32, w as f32, u_prev as f32);
            // exact ZOH of θ̈ = −a·θ̇ + b·(g·u + d_o)
            let f = b * (g * u + d_o);
            let ea = (-a * ts).exp();
            let w1 = w * ea + f * (1.0 - ea) / a;
            th += f * ts / a + (w - f / a) * (1.0 - ea) / a;
            w = w1;
            u_prev = u;
        }
        e.update(th as f32, w as f32, u_prev as f32);
        e
    }

    /// The voltage of a rest-to-rest move: ramp 0 → 3 V, hold, ramp to
    /// −3 V, hold, ramp to 0 (`n` samples per segment).
    fn move_volts(n: usize) -> Vec<f64> {
        let mut v = Vec::new();
        let ramp = |v: &mut Vec<f64>, a: f64, b: f64| {
            v.extend((0..n).map(|i| a + (b - a) * (i as f64 + 0.5) / n as f64))
        };
        ramp(&mut v, 0.0, 3.0);
        v.extend(core::iter::repeat_n(3.0, n));
        ramp(&mut v, 3.0, -3.0);
        v.extend(core::iter::repeat_n(-3.0, n));
        ramp(&mut v, -3.0, 0.0);
        v
    }

    #[test]
    fn finds_the_plants_gain_whatever_the_load() {
        let v = move_volts(100);
        for g in [0.8, 1.0, 1.2] {
            for d_o in [0.0, 0.2, -0.3] {
                let e = drive(g, d_o, &v);
                assert!(
                    (e.gain() as f64 - g).abs() < 2e-3,
                    "g={g} d_o={d_o}: {}",
                    e.gain()
                );
            }
        }
    }

    #[test]
    fn needs_varying_voltage() {
        // at rest, below the gate, or held constant: no slope to see
        assert_eq!(drive(1.2, 0.0, &[0.0f64; 2000]).gain(), 1.0);
        assert_eq!(drive(1.2, 0.0, &[0.9f64; 2000]).gain(), 1.0);
        assert_eq!(drive(1.2, 0.0, &[3.0f64; 2000]).gain(), 1.0);
        // a ramp 1 → 3 V: the centred Σ(u − ū)² grows as n·(2 V)²/12, so
        // 120 samples (40 V²) are not enough and 200 (67 V²) are
        let ramp =
            |n: usize| -> Vec<f64> { (0..n).map(|i| 1.0 + 2.0 * i as f64 / n as f64).collect() };
        assert_eq!(drive(1.2, 0.0, &ramp(120)).gain(), 1.0);
        assert!((drive(1.2, 0.0, &ramp(200)).gain() - 1.2).abs() < 5e-3);
    }

    #[test]
    fn frozen_at_rest_and_clamped() {
        let mut v = move_volts(100);
        v.extend([0.0f64; 5000]);
        assert!((drive(1.2, 0.0, &v).gain() - 1.2).abs() < 2e-3);
        assert_eq!(drive(3.0, 0.0, &move_volts(100)).gain(), GAIN_MAX);
        assert_eq!(drive(0.2, 0.0, &move_volts(100)).gain(), GAIN_MIN);
    }

    #[test]
    fn dead_band_is_continuous_and_exact_outside() {
        assert_eq!(applied(1.0), 1.0);
        assert_eq!(applied(1.0 + 0.9 * DEAD_BAND), 1.0);
        assert_eq!(applied(1.0 - 0.9 * DEAD_BAND), 1.0);
        assert_eq!(applied(1.2), 1.2);
        assert_eq!(applied(0.8), 0.8);
        // half way through the blend: half of x applied
        let x = 0.5 * (DEAD_BAND + FULL_BAND);
        assert!((applied(1.0 + x) - (1.0 + 0.5 * x)).abs() < 1e-6);
        // continuous at both edges
        for e in [DEAD_BAND, FULL_BAND] {
            assert!((applied(1.0 + e + 1e-6) - applied(1.0 + e - 1e-6)).abs() < 1e-5);
        }
    }

    #[test]
    fn shift_and_reset() {
        let m = Model::nominal();
        let mut e = GainEstimator::new(&m);
        e.update(1.0, 0.0, 0.0);
        e.shift(1.0);
        // the same physical position in the new frame: no motion seen
        e.update(0.0, 0.0, 0.0);
        assert_eq!(e.prev, Some((0.0, 0.0)));
        e.reset();
        assert_eq!((e.prev, e.gain(), e.raw()), (None, 1.0, 1.0));
    }
}
