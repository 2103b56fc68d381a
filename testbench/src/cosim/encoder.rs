//! [`EncoderSim`]: the ideal ×4 encoder's A/B as the FPGA samples them,
//! found event by event on the plant's closed-form θ(t); and
//! [`EncoderConfig`], the encoder's imperfections and faults.
//!
//! # Sampling rule
//! Cycle c samples at t_c = c/f_clk (cycle 0 = plant time 0).  A/B in cycle
//! c are those of θ(t_c): a count boundary crossed at instant t shows from the
//! first cycle with t_c ≥ t.  A/B follow SPEC §2's Gray order
//!
//! ```text
//!   n = floor(θ·2¹⁸/2π):  n mod 4   0    1    2    3
//!                          (A, B)   00   10   11   01      (+1 per step)
//!   A from n_A = floor(p),  B from n_B = floor(p − e),  p = θ·2¹⁸/2π
//! ```
//!
//! where e is the A/B phase error (|e| < 0.5 count): e > 0 moves every B edge
//! e counts towards +θ.
//!
//! # Finding the crossings
//! Each channel's counter keeps the cycle `next` of its next change; while
//! `c < next` a cycle costs one integer compare.  `next` is searched on the
//! trajectory of the current input: θ̇ is exponential, so θ has at most one
//! extremum (the piece's turning point or Coulomb stop), which splits the
//! future into monotone stretches.  On each stretch (capped at 2²⁰ cycles
//! when unbounded) a Newton iteration on the cycle grid finds the first
//! cycle whose sampled count differs: the tangent from the last cycle
//! evaluated gives the first cycle at or after the boundary ahead, each
//! evaluated cycle narrows the integer bracket (count n / count ≠ n), and
//! the search ends when the bracket is one cycle wide (bisection after 16
//! guesses; the stretch's last cycle is evaluated only if a guess passes
//! it). At servo speeds that is two evaluations, the state at the change
//! is kept for the restart there, and the result is exactly
//! `floor(θ(t_c)·2¹⁸/2π)` at every cycle, with
//! θ(t_c) evaluated by [`Piece::theta_at`](super::plant::Piece::theta_at).
//!
//! The search is lazy when the next change is far: on a piece without an
//! extremum ahead |θ̇| is bounded by max(|θ̇(t_c)|, |w∞|), which bounds how
//! soon the next boundary can be reached; if that is at least [`LAZY_MIN`]
//! cycles, `next` is that bound instead (at least one cycle early, with a
//! rounding margin), and the counter is re-evaluated there. At slow speed
//! (a dwell, a slow reference) input changes re-plan far more often than
//! the motion crosses boundaries, and such a plan costs one evaluation of
//! θ instead of a search; the levels are unchanged (re-evaluating at a
//! cycle without a change changes nothing).
//!
//! An input change re-plans every counter, but a found change is kept when
//! the new trajectory cannot move it: both leave the change's instant with
//! the same θ, θ̇ and pole, so up to the kept change they differ by at most
//! |Δθ̈|·τ²/2; if that, with a rounding margin, is below the distance of
//! the counts at the change and the cycle before from their boundary, and
//! no extremum or piece end lies in between, the change stays where it
//! was (the margin left shrinks by the drift for the next re-plan).
//!
//! A search looks no further than the next input change announced with
//! [`EncoderSim::set_horizon`] (the co-simulation's next disturbance
//! sub-step): at slow speed the next edge lies many sub-steps ahead and
//! moves at each of them (beyond the drift bound), so a full search per
//! sub-step would be wasted; without a change up to the horizon the next
//! cycle looked at is the one after it. When a drift bound from the state
//! at the re-plan already proves that (θ̇·s + |α0|·s²/2 short of both
//! boundaries), that answer is taken without evaluating θ (module
//! `horizon`): the usual case at servo speeds.
//!
//! # Z and the probe
//! Z and the probe switch are functions of A's count ([`Marks`]): they
//! change only in a cycle in which that count changes, so the search above
//! finds their edges too and the fast-forward stays exact. The cycle of the
//! last probe transition ([`EncoderSim::probe_edge`]) times the switch's
//! bounce ([`super::motion::Motion`]).
//!
//! # Physics at high speed
//! If two or more boundaries are crossed between two samples, the cycle shows
//! the final count: A and B may both change in one cycle, an illegal
//! transition the core must flag (QUAD_ERR).  With one boundary per cycle at
//! most (|θ̇| < f_clk·2π/2¹⁸ ≈ 2157 rad/s at 90 MHz, less the phase error's
//! share) this cannot happen.

use std::f64::consts::TAU;

use jcservo_model::config::COUNTS_PER_REV;

use super::plant::{EventPlant, Piece};
use super::round::floor_i64;

mod edge_proof;
mod faults;
mod horizon;
mod marks;
mod newton;

use faults::check_phase_error;
pub use faults::{
    Channel, EncoderConfig, GlitchBurst, IllegalBurst, StuckChannel, StuckLevel, PROBE_BOUNCE_MAX,
    PROBE_BOUNCE_PERIOD,
};
pub use marks::Marks;

/// Longest stretch searched at once, cycles (a later search resumes there).
pub const SEARCH_HORIZON: u64 = 1 << 20;

/// Shortest speed bound used instead of the exact search, cycles: a
/// nearer change is searched for exactly.
pub const LAZY_MIN: u64 = 1024;

const CPR: f64 = COUNTS_PER_REV as f64;

/// (θ, θ̇) at a cycle.
type State = (f64, f64);

/// One counter floor(p − offset) and the cycle of its next change.
#[derive(Debug, Clone)]
struct Tracker {
    offset: f64,
    n: i64,
    next: u64,
    /// (θ, θ̇) at `next` when the search evaluated it (valid until the
    /// trajectory changes, which restarts the tracker).
    next_state: Option<State>,
    /// When `next` is a change the search found: how far, in counts, the
    /// continuous count at `next` and at `next − 1` lie from the boundary
    /// between them (0: unknown). A re-plan that moves θ by less keeps
    /// `next` ([`Tracker::keeps_next`]).
    margin: f64,
    /// The next cycle the trajectory is known to change at (an input
    /// change announced by [`EncoderSim::set_horizon`]; `u64::MAX`: none):
    /// a search needs to look no further.
    horizon: u64,
}

impl Tracker {
    fn count(&self, plant: &EventPlant, dt: f64, c: u64) -> i64 {
        let t = c as f64 * dt;
        let th = plant.piece_at(t).theta_at(t);
        floor_i64(th * CPR / TAU - self.offset)
    }

    /// Sets `n` from cycle c and finds the first later cycle it may change
    /// at: a speed bound when that is far ([`Tracker::bound`]), else the
    /// exact search.
    /// `known`: (θ, θ̇) at c if already evaluated on the present trajectory
    /// (by the search, or by a re-plan).
    fn restart(&mut self, plant: &EventPlant, dt: f64, c: u64, known: Option<State>) {
        let t = c as f64 * dt;
        let p = plant.piece_at(t);
        // the same expression as `count` (state_at's θ is theta_at's)
        let (th, w) = known.unwrap_or_else(|| p.state_at(t));
        let x = th * CPR / TAU - self.offset;
        self.n = floor_i64(x);
        (self.next, self.next_state, self.margin) = match self.bound(p, t, x, w, dt) {
            Some(k) => (c + k, None, 0.0),
            // the search's answer without its evaluations (module horizon)
            None if self.quiet_to_horizon(p, t, x, w, c, dt) => (self.horizon + 1, None, 0.0),
            None => self.search(plant, dt, c, (th, w)),
        };
    }

    /// After an input change at instant `t` (new piece `new`, the previous
    /// trajectory's piece `old`): whether `next` is still the first change.
    /// Both trajectories leave t with the same θ and θ̇ and the same pole,
    /// so they differ by Δα·φ2(τ) ≤ |Δα|·τ²/2 (Δα the change of θ̈ at t,
    /// bounded without evaluating the old θ̈ there since
    /// |α_old(t) − α0_old| ≤ |α0_old|·a·(t − t0_old)). If that, with a
    /// rounding margin, is below `margin` at `next`, and the new trajectory
    /// is monotone up to `next` (no extremum or end in between), the count
    /// is still `n` at `next − 1` and changes at `next`; returns the drift
    /// bound (the margin left is `margin` less it).
    fn keeps_next(&self, old: &Piece, new: &Piece, t: f64, dt: f64) -> Option<f64> {
        if self.margin <= 0.0 || self.next == u64::MAX || new.omega0 == 0.0 {
            return None;
        }
        let tr = self.next as f64 * dt;
        let inside = |e: f64| e > t && e <= tr;
        if new.a != old.a
            || new.dir != old.dir
            || new.t0 != t
            || old.t_end <= tr
            || inside(new.t_turn)
            || inside(new.t_end)
            || tr <= t
        {
            return None;
        }
        let d_alpha = (new.alpha0 - old.alpha0).abs() + old.alpha0.abs() * old.a * (t - old.t0);
        let tau = tr - t;
        let drift = d_alpha * (1.0 + 1e-6) * 0.5 * tau * tau * CPR / TAU;
        let slack = 1e-6 + 1e-12 * (new.theta0 * CPR / TAU).abs();
        (drift + slack < self.margin).then_some(drift + slack)
    }

    /// Cycles k ≥ [`LAZY_MIN`] such that the count cannot change before
    /// cycle c + k (c the cycle of instant `t`, `x` its continuous count,
    /// `w` its θ̇), or `None` (then the exact search runs). Only on a piece
    /// with a > 0, no extremum and no end ahead: θ̇ then moves
    /// monotonically from `w` towards w∞ = ω0 + α0/a, so
    /// |θ̇| ≤ W = max(|w|, |w∞|) and the next boundary in the direction of
    /// motion is at least dist/W away (dist less a rounding margin).
    fn bound(&self, p: &super::plant::Piece, t: f64, x: f64, w: f64, dt: f64) -> Option<u64> {
        let ahead = |e: f64| e > t && e.is_finite();
        if p.a.is_nan() || p.a <= 0.0 || ahead(p.t_turn) || ahead(p.t_end) || p.is_static() {
            return None;
        }
        let up = w > 0.0 || (w == 0.0 && p.alpha0 > 0.0);
        let n = self.n as f64;
        let dist = if up { n + 1.0 - x } else { x - n };
        let margin = 1e-3 + 1e-12 * x.abs();
        let w_inf = p.omega0 + p.alpha0 / p.a;
        let v = w.abs().max(w_inf.abs()) * (1.0 + 1e-9) * CPR / TAU * dt; // counts/cycle
        let k = (dist - margin) / v - 1.0;
        if k.is_nan() || k < LAZY_MIN as f64 {
            return None;
        }
        Some((k as u64).min(1 << 40))
    }

    /// First cycle > c0 whose count differs from `n` (= the count at c0,
    /// whose (θ, θ̇) is `s0`), or the end of a searched stretch without
    /// change, or `u64::MAX`; with the state at the change when it is one.
    fn search(&self, plant: &EventPlant, dt: f64, c0: u64, s0: State) -> (u64, Option<State>, f64) {
        let t0 = c0 as f64 * dt;
        let p = *plant.piece_at(t0);
        let mut lo = c0 + 1;
        let mut start = Some(s0);
        // no further than the next known input change: without a change
        // up to it, the next cycle to look at is the one after it
        let cap = if self.horizon > c0 {
            self.horizon
        } else {
            u64::MAX
        };
        let capped = |hi: u64| if hi > cap { (cap, cap + 1) } else { (hi, hi) };
        if p.t_turn.is_finite() && p.t_turn > t0 {
            // monotone up to the extremum: cycles with t_c ≤ t_turn
            let turn_c = (p.t_turn / dt).floor();
            if turn_c < lo.saturating_add(SEARCH_HORIZON) as f64 {
                let hi = turn_c as u64;
                if hi >= lo {
                    let (h, none) = capped(hi);
                    if let Some((c, s, m)) = self.first_change(plant, dt, lo, h, start) {
                        return (c, Some(s), m);
                    }
                    if h < hi {
                        return (none, None, 0.0);
                    }
                    lo = hi + 1;
                    start = None;
                }
            } else {
                let (h, none) = capped(lo + SEARCH_HORIZON - 1);
                return match self.first_change(plant, dt, lo, h, start) {
                    Some((c, s, m)) => (c, Some(s), m),
                    None => (none, None, 0.0),
                };
            }
        }
        if lo > cap {
            return (lo, None, 0.0);
        }
        // beyond the extremum (or none ahead): monotone or at rest for ever
        let t_lo = lo as f64 * dt;
        if plant.piece_at(t_lo).is_static() {
            return if self.count(plant, dt, lo) != self.n {
                (lo, None, 0.0)
            } else {
                (u64::MAX, None, 0.0)
            };
        }
        let (h, none) = capped(lo.saturating_add(SEARCH_HORIZON - 1));
        match self.first_change(plant, dt, lo, h, start) {
            Some((c, s, m)) => (c, Some(s), m),
            None => (none, None, 0.0),
        }
    }
}

/// The ideal encoder: A/B as the FPGA samples them in each cycle.
#[derive(Debug, Clone)]
pub struct EncoderSim {
    dt: f64,
    at: u64,
    /// Last cycle in which a tracker's count changed (`u64::MAX`: none).
    changed: u64,
    a: Tracker,
    b: Option<Tracker>,
    /// Z's and the probe switch's cells ([`Marks`]).
    marks: Marks,
    /// Last cycle in which the ideal probe level changed (`u64::MAX`: none).
    probe_edge: u64,
}

fn a_level(n: i64) -> bool {
    matches!(n.rem_euclid(4), 1 | 2)
}
fn b_level(n: i64) -> bool {
    matches!(n.rem_euclid(4), 2 | 3)
}

impl EncoderSim {
    /// An encoder at cycle `c` on `plant` (whose clock must be at cycle c's
    /// instant or before), sampled at `clock_hz`.
    pub fn new(
        phase_error: f64,
        clock_hz: f64,
        plant: &EventPlant,
        c: u64,
    ) -> Result<Self, String> {
        check_phase_error(phase_error)?;
        check_clock(clock_hz)?;
        let dt = 1.0 / clock_hz;
        let mk = |offset| {
            let mut t = Tracker {
                offset,
                n: 0,
                next: 0,
                next_state: None,
                margin: 0.0,
                horizon: u64::MAX,
            };
            t.restart(plant, dt, c, None);
            t
        };
        Ok(Self {
            dt,
            at: c,
            changed: u64::MAX,
            a: mk(0.0),
            b: (phase_error != 0.0).then(|| mk(phase_error)),
            marks: Marks::default(),
            probe_edge: u64::MAX,
        })
    }

    /// The encoder with Z and the probe switch at `marks`.
    pub fn with_marks(mut self, marks: Marks) -> Self {
        self.marks = marks;
        self
    }

    /// Notes A's count going from `old` to `self.a.n` in cycle `at`.
    fn a_moved(&mut self, old: i64, at: u64) {
        if self.marks.probe(old) != self.marks.probe(self.a.n) {
            self.probe_edge = at;
        }
    }

    /// Cycle c's sampling instant c/f_clk, s.
    pub fn cycle_time(&self, c: u64) -> f64 {
        c as f64 * self.dt
    }

    /// Brings the encoder to cycle c (≥ the last cycle), processing every
    /// change due up to it on the plant's present trajectory.
    pub fn advance(&mut self, plant: &EventPlant, c: u64) {
        let dt = self.dt;
        let mut changed = self.changed;
        let mut note = |at: u64| {
            if changed == u64::MAX || at > changed {
                changed = at;
            }
        };
        while self.a.next <= c {
            let (at, n) = (self.a.next, self.a.n);
            self.a.restart(plant, dt, at, self.a.next_state);
            if self.a.n != n {
                note(at);
                self.a_moved(n, at);
            }
        }
        if let Some(t) = self.b.as_mut() {
            while t.next <= c {
                let (at, n) = (t.next, t.n);
                t.restart(plant, dt, at, t.next_state);
                if t.n != n {
                    note(at);
                }
            }
        }
        self.changed = changed;
        self.at = self.at.max(c);
    }

    /// Whether the ideal count (A's or B's) in cycle c differs from that in
    /// cycle c − 1; c must be the last cycle advanced to.
    pub fn changed_in(&self, c: u64) -> bool {
        self.changed == c
    }

    /// Re-plans after the plant's trajectory changed at cycle c (an input
    /// change); call [`advance`](Self::advance) to c first.
    pub fn retarget(&mut self, plant: &EventPlant, c: u64) {
        let dt = self.dt;
        let a0 = self.a.n;
        for t in std::iter::once(&mut self.a).chain(self.b.as_mut()) {
            let n = t.n;
            t.restart(plant, dt, c, None);
            if t.n != n {
                self.changed = c;
            }
        }
        self.a_moved(a0, c);
        self.at = c;
    }

    /// [`retarget`](Self::retarget) knowing the trajectory's piece at c
    /// before the change (`old`): a counter whose count at c is unchanged
    /// keeps its next change when the new trajectory provably cannot move
    /// it (the drift bound of the module docs); the others search again.
    pub fn retarget_after(&mut self, plant: &EventPlant, c: u64, old: &Piece) {
        let dt = self.dt;
        let t = c as f64 * dt;
        let new = *plant.piece_at(t);
        let a0 = self.a.n;
        // θ and θ̇ at c on the new trajectory, shared by both counters
        // (state_at's θ is theta_at's)
        let s = new.state_at(t);
        for tr in std::iter::once(&mut self.a).chain(self.b.as_mut()) {
            let n = tr.n;
            let x = s.0 * CPR / TAU - tr.offset;
            if floor_i64(x) == n {
                if let Some(drift) = tr.keeps_next(old, &new, t, dt) {
                    tr.next_state = None;
                    tr.margin -= drift;
                    continue;
                }
            }
            tr.restart(plant, dt, c, Some(s));
            if tr.n != n {
                self.changed = c;
            }
        }
        self.a_moved(a0, c);
        self.at = c;
    }

    /// Announces the next cycle at which the plant's input will change
    /// (`u64::MAX`: unknown): later searches stop there, since that change
    /// re-plans anyway; without a change up to it the next cycle looked at
    /// is the one after it (where the count is evaluated again if the
    /// input did not change after all: the levels are exact either way).
    pub fn set_horizon(&mut self, c: u64) {
        for t in std::iter::once(&mut self.a).chain(self.b.as_mut()) {
            t.horizon = c;
        }
    }

    /// Ideal A/B at the last cycle advanced to.
    pub fn levels(&self) -> (bool, bool) {
        let nb = self.b.as_ref().map_or(self.a.n, |b| b.n);
        (a_level(self.a.n), b_level(nb))
    }

    /// Ideal Z and probe switch at the last cycle advanced to ([`Marks`]).
    pub fn marks_levels(&self) -> (bool, bool) {
        (self.marks.z(self.a.n), self.marks.probe(self.a.n))
    }

    /// The last cycle in which the ideal probe level changed (`u64::MAX`:
    /// none since the start), as of the last cycle advanced to.
    pub fn probe_edge(&self) -> u64 {
        self.probe_edge
    }

    /// Ideal count floor(θ·2¹⁸/2π) at the last cycle advanced to.
    pub fn count(&self) -> i64 {
        self.a.n
    }

    /// The next cycle at which [`levels`](Self::levels) may change (a count
    /// change or the end of a searched stretch), or `u64::MAX`.
    pub fn next_change(&self) -> u64 {
        self.b
            .as_ref()
            .map_or(self.a.next, |b| b.next.min(self.a.next))
    }
}

pub(crate) fn check_clock(clock_hz: f64) -> Result<(), String> {
    if clock_hz.is_finite() && clock_hz > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "clock_hz (FPGA clock) must be finite and > 0 Hz, got {clock_hz}"
        ))
    }
}
