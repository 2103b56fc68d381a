//! The edge search up to the horizon without its evaluations: when the
//! count provably cannot change before the next announced input change,
//! the search's answer is known ([`Tracker::quiet_to_horizon`]).
//!
//! ```text
//!  |x(c′) − x(c)| ≤ (|θ̇(c)|·s + |α0|·s²/2)·K·(1 + 1e-6)      s = t_h − t_c, K = 2¹⁸/2π
//!  that + 1e-6 + 1e-12·|x|  <  distance of x(c) from both boundaries of count n
//!      ⇒ count n on every cycle of (c, h]: the search returns h + 1
//! ```
//!
//! On one piece with a ≥ 0, θ(c + s) − θ(c) = θ̇(c)·s + α(c)·φ2(s) with
//! 0 ≤ φ2(s) ≤ s²/2 and |α(c)| ≤ |α0| (θ̈ decays), whatever extremum lies
//! in between: the bound holds in both directions. The search
//! ([`Tracker::search`]) capped at the horizon h finds no change on
//! (c, h] then and returns h + 1, with or without an extremum in
//! between; only its evaluations are saved. The rounding margin is the
//! edge proof's ([`super::edge_proof`]). At servo speeds with a
//! disturbance sub-step as the horizon (a few hundred cycles) this holds
//! on most re-plans.

use std::f64::consts::TAU;

use super::{Tracker, CPR, SEARCH_HORIZON};
use crate::cosim::plant::Piece;

impl Tracker {
    /// Whether the count `n` (continuous count `x` at cycle c, instant
    /// `t`, θ̇ `w`, on piece `p`) provably holds on every cycle up to the
    /// horizon: then the exact search's answer is `horizon + 1` (no change
    /// found up to the cap, see the module docs). Only for a horizon
    /// after c within one search stretch, on a piece that is not static
    /// and does not end before the horizon's instant.
    pub(super) fn quiet_to_horizon(
        &self,
        p: &Piece,
        t: f64,
        x: f64,
        w: f64,
        c: u64,
        dt: f64,
    ) -> bool {
        let h = self.horizon;
        if h <= c || h - c >= SEARCH_HORIZON {
            return false;
        }
        let th = h as f64 * dt;
        if !(p.a.is_finite() && p.a >= 0.0) || p.is_static() || p.t_end <= th || p.t0 > t {
            return false;
        }
        let s = th - t;
        let k = CPR / TAU;
        let drift = (w.abs() * s + p.alpha0.abs() * 0.5 * s * s) * k * (1.0 + 1e-6);
        let err = drift + 1e-6 + 1e-12 * x.abs();
        let n = self.n as f64;
        // false for a NaN anywhere: then the search runs
        err < x - n && err < n + 1.0 - x
    }
}
