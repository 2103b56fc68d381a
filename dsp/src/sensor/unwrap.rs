//! Register decoding: POSITION unwrapping, counts → radians, the Q16.16
//! VELOCITY register → rad/s.
//!
//! # Unwrapping
//! Successive POSITION reads differ by far less than 2³¹ counts per period
//! (that would be 2³¹/2¹⁸ = 8192 rev per 91 µs), so the signed wrapping
//! difference `raw.wrapping_sub(last)` is the true count change and the
//! accumulated i64 never jumps at the 32-bit wrap.

use core::f32::consts::PI;

use crate::params::{COUNTS_PER_REV, TS};

/// Radians per encoder count, 2π/2¹⁸.
pub const RAD_PER_COUNT: f32 = 2.0 * PI / COUNTS_PER_REV as f32;

/// Radians of an accumulated count.  Whole revolutions and the rest are
/// converted separately (truncating toward zero, so the rest has the sign of
/// `counts`): f32 keeps the rest's resolution for any count, and a small
/// count (|c| < 2¹⁸) is exactly c·q rounded once.
pub fn counts_to_rad(counts: i64) -> f32 {
    let n = COUNTS_PER_REV as i64;
    let (rev, rem) = (counts / n, counts % n);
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

#[cfg(test)]
mod tests {
    use super::*;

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
    fn small_negative_counts_keep_full_resolution() {
        // −3 counts is −3·q, not −2π + (2¹⁸ − 3)·q (which loses ~2 % of a count in f32)
        for c in [-1i64, -3, -40, -262_143] {
            let truth = c as f64 * 2.0 * core::f64::consts::PI / 262_144.0;
            let got = counts_to_rad(c) as f64;
            assert!(
                (got - truth).abs() <= 1e-7 * truth.abs().max(1e-3),
                "{c}: {got} vs {truth}"
            );
        }
    }

    #[test]
    fn q16_velocity() {
        // one count per period = (2π/2¹⁸)/Ts rad/s
        let v = velocity_q16_nominal(1 << 16);
        assert!((v - RAD_PER_COUNT / TS).abs() < 1e-3);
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
