//! The exact edge search on one monotone stretch ([`Tracker::first_change`]):
//! Newton on the cycle grid, then bisection of the bracket left.

use std::f64::consts::TAU;

use super::{State, Tracker, CPR};
use crate::cosim::plant::EventPlant;
use crate::cosim::round::{ceil_f64, floor_i64};

/// A found change: its cycle, its state and the margin.
type Change = (u64, State, f64);

/// The search on [lo, hi] of one tracker: the evaluations and the measures
/// of a state against the tracker's count.
struct Search<'a> {
    tracker: &'a Tracker,
    plant: &'a EventPlant,
    dt: f64,
    hi: u64,
}

/// Where the Newton phase ended.
enum Newton {
    /// The answer: the change, or none in the stretch.
    Done(Option<Change>),
    /// Left to bisection: the last cycle `l` with count n and its state,
    /// and the first cycle known to have count ≠ n, if one is.
    Bracket(u64, State, Option<(u64, State)>),
}

impl Tracker {
    /// First c in [lo, hi] with count ≠ n, its state and the margin (see
    /// [`Tracker::margin`]), given
    /// count(lo − 1) = n (with its state `start`, if known) and the count
    /// monotone on [lo − 1, hi].
    ///
    /// Newton on the cycle grid: from the last cycle evaluated, the tangent
    /// gives the first cycle at or after the boundary ahead; that cycle is
    /// evaluated and narrows the bracket (l: count n, r: count ≠ n) until
    /// r = l + 1. A guess at or past r probes r − 1, one before l probes
    /// l + 1; a guess past `hi` checks `hi` first (no change there: none in
    /// the stretch). At the speeds of a servo the tangent from the last
    /// change lands on the cycle or next to it: two evaluations. After 16
    /// guesses (or at θ̇ = 0) it bisects.
    pub(super) fn first_change(
        &self,
        plant: &EventPlant,
        dt: f64,
        lo: u64,
        hi: u64,
        start: Option<State>,
    ) -> Option<Change> {
        let search = Search {
            tracker: self,
            plant,
            dt,
            hi,
        };
        let l = lo - 1;
        let sl = start.unwrap_or_else(|| search.state(l));
        match search.newton(l, sl) {
            Newton::Done(found) => found,
            Newton::Bracket(l, sl, r) => search.bisect(l, sl, r),
        }
    }
}

impl Search<'_> {
    /// (θ, θ̇) at cycle c.
    fn state(&self, c: u64) -> State {
        let t = c as f64 * self.dt;
        self.plant.piece_at(t).state_at(t)
    }

    /// The continuous count of a state: the same expression as
    /// [`Tracker::count`] (state_at's θ is theta_at's).
    fn x_of(&self, s: State) -> f64 {
        s.0 * CPR / TAU - self.tracker.offset
    }

    /// Whether the count at a state differs from the tracker's.
    fn moved(&self, s: State) -> bool {
        floor_i64(self.x_of(s)) != self.tracker.n
    }

    /// Distance of both sides from the boundary between them.
    fn margin(&self, sl: State, sr: State) -> f64 {
        let (xl, xr) = (self.x_of(sl), self.x_of(sr));
        let n = self.tracker.n;
        let b = if xr > xl { n + 1 } else { n } as f64;
        (xl - b).abs().min((xr - b).abs())
    }

    /// The tangent's guess from cycle `at` with state `s` (θ̇ ≠ 0): the
    /// first cycle at or after the boundary ahead (NaN or any value when
    /// the tangent does not reach it).
    fn tangent_guess(&self, at: u64, s: State) -> f64 {
        let (th, w) = s;
        let n = self.tracker.n;
        let k = if w > 0.0 { n + 1 } else { n } as f64;
        let target = (k + self.tracker.offset) * TAU / CPR;
        ceil_f64((at as f64 * self.dt + (target - th) / w) / self.dt)
    }

    /// Up to 16 tangent guesses from cycle `l` (count n, state `sl`).
    fn newton(&self, mut l: u64, mut sl: State) -> Newton {
        let mut r: Option<(u64, State)> = None;
        let (mut at, mut s) = (l, sl);
        for _ in 0..16 {
            if let Some((rc, rs)) = r {
                if rc - l == 1 {
                    return Newton::Done(Some((rc, rs, self.margin(sl, rs))));
                }
            }
            if s.1 == 0.0 || !s.1.is_finite() {
                break;
            }
            let guess = self.tangent_guess(at, s);
            let upper = r.map_or(self.hi, |(rc, _)| rc - 1);
            let g = if guess.is_nan() || guess <= l as f64 {
                l + 1
            } else if guess > upper as f64 {
                if r.is_none() {
                    let sh = self.state(self.hi);
                    if !self.moved(sh) {
                        return Newton::Done(None);
                    }
                    r = Some((self.hi, sh));
                    continue;
                }
                upper
            } else {
                guess as u64
            };
            let sg = self.state(g);
            if self.moved(sg) {
                if g > l + 1 {
                    if let Some(m) = self.tracker.first_at(self.plant, self.dt, g, sg) {
                        return Newton::Done(Some((g, sg, m)));
                    }
                }
                r = Some((g, sg));
            } else {
                (l, sl) = (g, sg);
            }
            (at, s) = (g, sg);
        }
        Newton::Bracket(l, sl, r)
    }

    /// Bisects [l, r] (r: `hi` when no cycle with count ≠ n is known yet,
    /// and none when `hi` has count n too).
    fn bisect(&self, mut l: u64, mut sl: State, r: Option<(u64, State)>) -> Option<Change> {
        let (mut rc, mut rs) = match r {
            Some(x) => x,
            None => {
                let sh = self.state(self.hi);
                if !self.moved(sh) {
                    return None;
                }
                (self.hi, sh)
            }
        };
        while rc - l > 1 {
            let m = l + (rc - l) / 2;
            let sm = self.state(m);
            if self.moved(sm) {
                (rc, rs) = (m, sm);
            } else {
                (l, sl) = (m, sm);
            }
        }
        Some((rc, rs, self.margin(sl, rs)))
    }
}
