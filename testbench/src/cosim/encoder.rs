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
//! when unbounded) the count at the stretch's last cycle tells whether a
//! boundary is crossed; if so a safeguarded Newton iteration on θ(t) guesses
//! the cycle and an exact integer search (gallop + bisection on the
//! monotone count) pins the first cycle whose sampled count differs.  The
//! result is therefore exactly `floor(θ(t_c)·2¹⁸/2π)` at every cycle, with
//! θ(t_c) evaluated by [`Piece::theta_at`](super::plant::Piece::theta_at).
//!
//! # Physics at high speed
//! If two or more boundaries are crossed between two samples, the cycle shows
//! the final count: A and B may both change in one cycle, an illegal
//! transition the core must flag (QUAD_ERR).  With one boundary per cycle at
//! most (|θ̇| < f_clk·2π/2¹⁸ ≈ 2157 rad/s at 90 MHz, less the phase error's
//! share) this cannot happen.

use std::f64::consts::TAU;

use jcservo_model::config::COUNTS_PER_REV;

use super::plant::EventPlant;

/// Longest stretch searched at once, cycles (a later search resumes there).
pub const SEARCH_HORIZON: u64 = 1 << 20;

const CPR: f64 = COUNTS_PER_REV as f64;

/// An encoder channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// Channel A (leads B for increasing θ).
    A,
    /// Channel B.
    B,
}

/// Glitch pulses: the channel is inverted for `width` cycles, then normal
/// for `gap` cycles, `pulses` times, from cycle `start` on.
///
/// ```text
///   start
///     ▼ width  gap
///     ┌──┐   ┌──┐   ┌──┐        (pulses = 3, overlaid by XOR)
///   ──┘  └───┘  └───┘  └────
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GlitchBurst {
    /// The channel glitched.
    pub channel: Channel,
    /// First cycle of the first pulse.
    pub start: u64,
    /// Number of pulses (≥ 1).
    pub pulses: u32,
    /// Pulse width, cycles (≥ 1).
    pub width: u32,
    /// Cycles between pulses (≥ 1).
    pub gap: u32,
}

/// Level of a stuck channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StuckLevel {
    /// Frozen at the level the channel showed in the fault's start cycle.
    Hold,
    /// Forced low.
    Low,
    /// Forced high.
    High,
}

/// A channel stuck from cycle `start` until `end` (exclusive; `None`: for ever).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StuckChannel {
    /// The channel stuck.
    pub channel: Channel,
    /// First stuck cycle.
    pub start: u64,
    /// First cycle no longer stuck (> `start`), or `None`.
    pub end: Option<u64>,
    /// The level it sticks at.
    pub level: StuckLevel,
}

/// Illegal transitions: both channels invert together in one cycle, at
/// `start` and then every `gap` cycles, `count` times.
///
/// Each inversion stays (it is no pulse): both channels inverted is the
/// Gray phase shifted by 2 counts, so the quadrature goes on legally from
/// there, 2 counts off (an even number of events restores the phase).
///
/// ```text
///   (A,B)  00 → 10 → 11 ═╗          one jump of 2 counts (A and B both
///                        ╚═► 00 → 01 → ...    change): QUAD_ERR, then legal
/// ```
///
/// # Landing cycle
/// An inversion in a cycle where the ideal count also changes would show as
/// a legal ±1 step (±1 + 2 is odd), so event k lands in the first cycle
/// c ≥ max(start + k·gap, previous event + 1) whose ideal counts (A's and
/// B's) equal those of cycle c − 1; the previous event is that of any
/// burst, so every event is one cycle with A and B both changing.  Below
/// one count per cycle such a cycle comes within a few.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IllegalBurst {
    /// Nominal cycle of the first event (≥ 1: cycle 0 has no predecessor).
    pub start: u64,
    /// Number of events (≥ 1).
    pub count: u32,
    /// Cycles between nominal events (≥ 1).
    pub gap: u32,
}

/// Encoder imperfections. Faults overlay the ideal A/B in this order:
/// illegal bursts invert both channels from their landing cycle on (a Gray
/// phase offset), glitch bursts invert (XOR, so overlapping bursts cancel),
/// then stuck channels override (a later entry wins over an earlier one).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EncoderConfig {
    /// Shift of B's edges towards +θ, counts, |e| < 0.5.
    pub phase_error: f64,
    /// Glitch bursts.
    pub glitches: Vec<GlitchBurst>,
    /// Stuck channels.
    pub stuck: Vec<StuckChannel>,
    /// Illegal-transition bursts.
    pub illegal: Vec<IllegalBurst>,
}

impl EncoderConfig {
    /// Checks every field; the error names it and its rule.
    pub fn validate(&self) -> Result<(), String> {
        check_phase_error(self.phase_error)?;
        for (i, g) in self.glitches.iter().enumerate() {
            for (name, v) in [("pulses", g.pulses), ("width", g.width), ("gap", g.gap)] {
                if v == 0 {
                    return Err(format!("encoder glitches[{i}].{name} must be >= 1, got 0"));
                }
            }
        }
        for (i, b) in self.illegal.iter().enumerate() {
            for (name, v) in [
                ("start", b.start),
                ("count", u64::from(b.count)),
                ("gap", u64::from(b.gap)),
            ] {
                if v == 0 {
                    return Err(format!("encoder illegal[{i}].{name} must be >= 1, got 0"));
                }
            }
        }
        for (i, s) in self.stuck.iter().enumerate() {
            if let Some(e) = s.end {
                if e <= s.start {
                    return Err(format!(
                        "encoder stuck[{i}].end must be > start ({}), got {e}",
                        s.start
                    ));
                }
            }
        }
        Ok(())
    }
}

fn check_phase_error(e: f64) -> Result<(), String> {
    if e.is_finite() && e.abs() < 0.5 {
        Ok(())
    } else {
        Err(format!(
            "encoder phase_error must be finite and in (-0.5, 0.5) counts, got {e}"
        ))
    }
}

/// One counter floor(p − offset) and the cycle of its next change.
#[derive(Debug, Clone)]
struct Tracker {
    offset: f64,
    n: i64,
    next: u64,
}

impl Tracker {
    fn count(&self, plant: &EventPlant, dt: f64, c: u64) -> i64 {
        let t = c as f64 * dt;
        let th = plant.piece_at(t).theta_at(t);
        (th * CPR / TAU - self.offset).floor() as i64
    }

    /// Sets `n` from cycle c and finds the first later cycle it changes at.
    fn restart(&mut self, plant: &EventPlant, dt: f64, c: u64) {
        self.n = self.count(plant, dt, c);
        self.next = self.search(plant, dt, c);
    }

    /// First cycle > c0 whose count differs from `n` (= the count at c0),
    /// or the end of a searched stretch without change, or `u64::MAX`.
    fn search(&self, plant: &EventPlant, dt: f64, c0: u64) -> u64 {
        let t0 = c0 as f64 * dt;
        let p = *plant.piece_at(t0);
        let mut lo = c0 + 1;
        if p.t_turn.is_finite() && p.t_turn > t0 {
            // monotone up to the extremum: cycles with t_c ≤ t_turn
            let turn_c = (p.t_turn / dt).floor();
            if turn_c < lo.saturating_add(SEARCH_HORIZON) as f64 {
                let hi = turn_c as u64;
                if hi >= lo {
                    if let Some(c) = self.first_change(plant, dt, lo, hi) {
                        return c;
                    }
                    lo = hi + 1;
                }
            } else {
                let hi = lo + SEARCH_HORIZON - 1;
                return self.first_change(plant, dt, lo, hi).unwrap_or(hi);
            }
        }
        // beyond the extremum (or none ahead): monotone or at rest for ever
        let t_lo = lo as f64 * dt;
        if plant.piece_at(t_lo).is_static() {
            return if self.count(plant, dt, lo) != self.n {
                lo
            } else {
                u64::MAX
            };
        }
        let hi = lo.saturating_add(SEARCH_HORIZON - 1);
        self.first_change(plant, dt, lo, hi).unwrap_or(hi)
    }

    /// First c in [lo, hi] with count ≠ n, given count(lo − 1) = n and the
    /// count monotone on [lo − 1, hi].
    fn first_change(&self, plant: &EventPlant, dt: f64, lo: u64, hi: u64) -> Option<u64> {
        let n_hi = self.count(plant, dt, hi);
        if n_hi == self.n {
            return None;
        }
        let (mut l, mut r) = (lo - 1, hi); // count(l) = n, count(r) ≠ n
        let est = self
            .newton_guess(plant, dt, l, r, n_hi > self.n)
            .clamp(lo, hi);
        let mut step = 1;
        if self.count(plant, dt, est) != self.n {
            r = est;
            while r - l > 1 {
                let c = r.saturating_sub(step).max(l + 1);
                if self.count(plant, dt, c) != self.n {
                    r = c;
                    step *= 2;
                } else {
                    l = c;
                    break;
                }
            }
        } else {
            l = est;
            while r - l > 1 {
                let c = (l + step).min(r - 1);
                if self.count(plant, dt, c) == self.n {
                    l = c;
                    step *= 2;
                } else {
                    r = c;
                    break;
                }
            }
        }
        while r - l > 1 {
            let m = l + (r - l) / 2;
            if self.count(plant, dt, m) != self.n {
                r = m;
            } else {
                l = m;
            }
        }
        Some(r)
    }

    /// The cycle at which θ(t) reaches the boundary (safeguarded Newton on
    /// the piece in force at cycle r, bracketed by the instants of l and r).
    fn newton_guess(&self, plant: &EventPlant, dt: f64, l: u64, r: u64, up: bool) -> u64 {
        let tr = r as f64 * dt;
        let p = plant.piece_at(tr);
        let k = if up { self.n + 1 } else { self.n } as f64;
        let target = (k + self.offset) * TAU / CPR;
        let (mut a, mut b) = ((l as f64 * dt).max(p.t0), tr);
        let rising = up;
        let mut t = b;
        for _ in 0..12 {
            let (th, w) = p.state_at(t);
            let g = th - target;
            if (g >= 0.0) == rising {
                b = t;
            } else {
                a = t;
            }
            let mut nt = if w != 0.0 { t - g / w } else { f64::NAN };
            if !(nt > a && nt < b) {
                nt = 0.5 * (a + b);
            }
            if (nt - t).abs() < 0.05 * dt {
                t = nt;
                break;
            }
            t = nt;
        }
        (t / dt).ceil().max(0.0) as u64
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
            };
            t.restart(plant, dt, c);
            t
        };
        Ok(Self {
            dt,
            at: c,
            changed: u64::MAX,
            a: mk(0.0),
            b: (phase_error != 0.0).then(|| mk(phase_error)),
        })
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
        for t in std::iter::once(&mut self.a).chain(self.b.as_mut()) {
            while t.next <= c {
                let (at, n) = (t.next, t.n);
                t.restart(plant, dt, at);
                if t.n != n && (changed == u64::MAX || at > changed) {
                    changed = at;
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
        for t in std::iter::once(&mut self.a).chain(self.b.as_mut()) {
            let n = t.n;
            t.restart(plant, dt, c);
            if t.n != n {
                self.changed = c;
            }
        }
        self.at = c;
    }

    /// Ideal A/B at the last cycle advanced to.
    pub fn levels(&self) -> (bool, bool) {
        let nb = self.b.as_ref().map_or(self.a.n, |b| b.n);
        (a_level(self.a.n), b_level(nb))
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
