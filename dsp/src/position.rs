//! Positions in encoder counts, and the small frame the law computes in.
//!
//! ```text
//!   POSITION (i32, wraps) ─► unwrap ─► i64 counts ─┐
//!   reference: i64 counts + fraction ──────────────┤
//!                                                  ▼
//!            Frame: origin (i64 counts) ── θ_rel = (counts − origin + frac)·q  (f32, small)
//!                                          r_rel = (ref − origin + frac)·q
//!            law:  e1 = r_rel − θ_rel      (small difference of small numbers)
//! ```
//!
//! # Why
//! The DSP computes in f32. One f32 step at 1 000 rad is 6.1e-5 rad (2.5
//! counts) and at 10 000 rad 40 counts, so a machine that has travelled a few
//! thousand revolutions could no longer position to a count if θ reached the
//! law as absolute radians. Here every position is an integer count (i64: no
//! wrap in any lifetime) plus a fraction of a count, and the law sees positions
//! relative to an origin near the present position, so |θ_rel| stays below
//! [`Frame::REBASE_COUNTS`] counts (about 1.6 rad: f32 resolution 1.2e-7 rad =
//! 0.005 count).
//!
//! # Rules
//! * [`Frame::to_rel`] maps an absolute position into the frame.
//! * [`Frame::follow`] moves the origin to the present count when the position
//!   has drifted more than [`Frame::REBASE_COUNTS`] away; it returns the shift
//!   (rad, exactly `Δcounts·q` as f32) so every piece of state that holds a
//!   position (the DOB's last input, the estimator's θ̂) can be moved by the
//!   same amount. Laws that only use e1 = r − θ need nothing.

use crate::sensor::RAD_PER_COUNT;

/// A position: whole encoder counts plus a fraction of a count in [0, 1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Counts {
    /// Whole counts.
    pub whole: i64,
    /// Fraction of a count, in [0, 1).
    pub frac: f32,
}

impl Counts {
    /// A whole count.
    pub const fn new(whole: i64) -> Self {
        Self { whole, frac: 0.0 }
    }

    /// From a count with a fraction given in f64 (e.g. θ/q of a simulated
    /// plant); the fraction is normalised into [0, 1). Non-finite input gives
    /// `None`.
    pub fn from_f64(counts: f64) -> Option<Self> {
        if !counts.is_finite() || counts.abs() > 9.0e18 {
            return None;
        }
        let w = libm::floor(counts);
        let mut frac = (counts - w) as f32;
        let mut whole = w as i64;
        if frac >= 1.0 {
            frac = 0.0;
            whole += 1;
        }
        Some(Self { whole, frac })
    }

    /// This position moved by `delta` counts (may be fractional, any sign).
    pub fn offset(self, delta: f64) -> Self {
        let d = libm::floor(delta);
        let f = self.frac as f64 + (delta - d);
        let extra = libm::floor(f);
        Self {
            whole: self.whole + d as i64 + extra as i64,
            frac: (f - extra) as f32,
        }
    }

    /// Difference self − other in counts, f64.
    pub fn minus(self, other: Counts) -> f64 {
        (self.whole - other.whole) as f64 + (self.frac as f64 - other.frac as f64)
    }
}

/// The frame the law computes in: an i64 origin near the present position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Frame {
    origin: i64,
}

impl Frame {
    /// Largest |count − origin| before [`Frame::follow`] re-bases: 2¹⁶ counts
    /// (a quarter revolution, 1.57 rad).
    pub const REBASE_COUNTS: i64 = 1 << 16;

    /// A frame with its origin at `origin` counts.
    pub const fn at(origin: i64) -> Self {
        Self { origin }
    }

    /// The origin, counts.
    pub fn origin(&self) -> i64 {
        self.origin
    }

    /// Radians of `p` relative to the origin (f32).
    pub fn to_rel(&self, p: Counts) -> f32 {
        let d = p.whole.wrapping_sub(self.origin);
        // |d| ≤ 2¹⁶ + one period of motion after `follow`: exact in f32
        (d as f32 + p.frac) * RAD_PER_COUNT
    }

    /// Re-bases when `present` is more than [`Frame::REBASE_COUNTS`] from the
    /// origin. Returns the shift of relative positions (rad) to subtract from
    /// any stored relative position, or 0.
    pub fn follow(&mut self, present: i64) -> f32 {
        let d = present.wrapping_sub(self.origin);
        if d.abs() > Self::REBASE_COUNTS {
            self.origin = present;
            d as f32 * RAD_PER_COUNT
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_from_f64_normalises_the_fraction() {
        let c = Counts::from_f64(-0.25).unwrap();
        assert_eq!((c.whole, c.frac), (-1, 0.75));
        let c = Counts::from_f64(2.0).unwrap();
        assert_eq!((c.whole, c.frac), (2, 0.0));
        assert!(Counts::from_f64(f64::NAN).is_none());
        assert!(Counts::from_f64(f64::INFINITY).is_none());
        // 10⁶ revolutions: the fraction survives
        let big = 1.0e6 * 262144.0 + 0.5;
        let c = Counts::from_f64(big).unwrap();
        assert_eq!((c.whole, c.frac), (262_144_000_000, 0.5));
    }

    #[test]
    fn offsets_carry_into_whole_counts() {
        let c = Counts {
            whole: 5,
            frac: 0.75,
        }
        .offset(0.5);
        assert_eq!((c.whole, c.frac), (6, 0.25));
        let c = Counts {
            whole: 5,
            frac: 0.25,
        }
        .offset(-0.5);
        assert_eq!((c.whole, c.frac), (4, 0.75));
        assert_eq!(
            Counts {
                whole: 7,
                frac: 0.5
            }
            .minus(Counts::new(2)),
            5.5
        );
    }

    #[test]
    fn relative_positions_are_exact_far_from_zero() {
        // at 10⁶ revolutions an f32 of absolute radians is 0.5 rad coarse;
        // in the frame a count is still a count
        let base = 262_144_000_000i64;
        let mut f = Frame::at(base);
        let p = Counts {
            whole: base + 3,
            frac: 0.5,
        };
        let rel = f.to_rel(p);
        assert!((rel - 3.5 * RAD_PER_COUNT).abs() < 1e-9, "{rel}");
        // no re-base inside the window
        assert_eq!(f.follow(base + Frame::REBASE_COUNTS), 0.0);
        // outside it the origin moves and the shift is reported
        let sh = f.follow(base + Frame::REBASE_COUNTS + 1);
        assert_eq!(f.origin(), base + Frame::REBASE_COUNTS + 1);
        assert!((sh - (Frame::REBASE_COUNTS + 1) as f32 * RAD_PER_COUNT).abs() < 1e-6);
        let q = Counts::new(base + Frame::REBASE_COUNTS + 2);
        assert!((f.to_rel(q) - RAD_PER_COUNT).abs() < 1e-9);
    }
}
