//! The sensor side as the DSP sees it (SPEC §2 registers).
//!
//! ```text
//!  POSITION (i32, wraps) ──► PositionUnwrapper ──► i64 counts ──► θ = counts·2π/2¹⁸ rad
//!  VELOCITY (Q16.16 counts/period) ──────────────► θ̇ = v/65536 · (2π/2¹⁸) / Ts rad/s
//!  (POSITION, EDGE_TIME, TICK_TIME) ──► MtEstimator ──► θ̇ (DSP-side M/T)
//! ```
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

use crate::params::{CLOCK_HZ, COUNTS_PER_REV, TS};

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
