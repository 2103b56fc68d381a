//! DSP-side M/T velocity from (POSITION, EDGE_TIME, TICK_TIME).
//!
//! In a window with edges (POSITION changed): v = ΔPOSITION between the last
//! edges of this and the previous window-with-edges divided by the time
//! between those edges (EDGE_TIME difference, u32 wrapping cycles at 90 MHz).
//! In a window without an edge the magnitude is bounded by 1 count / (cycles
//! since the last edge), so it decays toward 0, and after `timeout_cycles`
//! without an edge the estimate is 0.  The first sample gives 0.

use super::unwrap::RAD_PER_COUNT;
use crate::params::CLOCK_HZ;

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
}
