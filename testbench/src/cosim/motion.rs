//! [`Motion`]: the plant, its encoder and the encoder's faults behind one
//! cycle-indexed interface — the only physics the co-simulation loop calls.
//!
//! ```text
//!   set_input(c, v) ──► EventPlant ──θ(t)──► EncoderSim ──ideal A/B/Z/probe──► overlay ──► pins(c)
//!                          │                  (next change)            illegal ⊕ (both)
//!   state(c) ◄─────────────┘                                           glitches ⊕
//!                                                                      stuck override
//! ```
//!
//! # Rules
//! * Cycle c is the instant t_c = c/f_clk of the plant's clock (cycle 0 =
//!   t = 0); every call takes a cycle that never decreases from call to call
//!   (equal cycles are fine, e.g. `set_input(c, ..)` then `ab(c)`).
//! * An input set in cycle c applies from t_c on; θ is continuous there, so
//!   `ab(c)` is the same before and after.
//! * `ab(c)` is cached until the next cycle at which the ideal encoder or a
//!   fault can change ([`Motion::next_event`]): in between a call is two
//!   integer compares.
//! * Z and the probe switch follow the ideal count ([`Marks`]); Z takes
//!   glitch and stuck faults as A and B do, the probe its contact bounce
//!   ([`PROBE_BOUNCE_PERIOD`]), both events of [`Motion::next_event`].
//! * Faults overlay the ideal A/B: illegal bursts invert both channels from
//!   their landing cycle on ([`IllegalBurst`]), glitch bursts invert (XOR),
//!   then stuck channels override; [`StuckLevel::Hold`] freezes the level
//!   the A/B with illegal bursts and glitches showed in the fault's start
//!   cycle.
//! * Illegal-burst landings and `Hold` captures are processed in cycle
//!   order whenever a call reaches their cycle, so they do not depend on
//!   which cycles the caller samples.

use super::encoder::{
    check_clock, Channel, EncoderConfig, EncoderSim, GlitchBurst, IllegalBurst, Marks,
    StuckChannel, StuckLevel, PROBE_BOUNCE_PERIOD,
};
use super::plant::EventPlant;
use crate::plant::PlantConfig;

/// Plant + encoder + fault overlay, addressed by FPGA clock cycle.
#[derive(Debug, Clone)]
pub struct Motion {
    plant: EventPlant,
    enc: EncoderSim,
    glitches: Vec<GlitchBurst>,
    stuck: Vec<StuckChannel>,
    /// Captured levels of `Hold` faults (by index in `stuck`).
    held: Vec<Option<bool>>,
    /// Indices of `Hold` faults not yet captured, latest start first.
    pending: Vec<usize>,
    /// Illegal bursts with their events landed and next candidate cycle.
    illegal: Vec<IllegalState>,
    /// Both channels inverted (odd number of illegal events so far).
    flipped: bool,
    dt: f64,
    last: u64,
    /// Cycle up to which (exclusive) `out` stays valid.
    next_slow: u64,
    /// Next cycle at which the fault overlay changes.
    fault_next: u64,
    /// The probe's bounce after each switch transition, cycles.
    bounce: u64,
    out: Pins,
}

/// The encoder-side inputs of the core in one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Pins {
    /// Channel A.
    pub a: bool,
    /// Channel B.
    pub b: bool,
    /// The index Z.
    pub z: bool,
    /// The probe switch.
    pub probe: bool,
}

/// Whether the probe contact falls back in cycle c after a switch
/// transition in cycle `edge` (`u64::MAX`: none) with a bounce of `bounce`
/// cycles ([`PROBE_BOUNCE_PERIOD`]).
fn bounced(edge: u64, bounce: u64, c: u64) -> bool {
    edge != u64::MAX
        && c >= edge
        && c - edge < bounce
        && (c - edge) % PROBE_BOUNCE_PERIOD == PROBE_BOUNCE_PERIOD - 1
}

/// First cycle > c at which the bounce after the transition in `edge`
/// changes the probe level, or `u64::MAX`.
fn bounce_next(edge: u64, bounce: u64, c: u64) -> u64 {
    if edge == u64::MAX || bounce == 0 {
        return u64::MAX;
    }
    if bounced(edge, bounce, c) {
        return c + 1; // the fall-back ends
    }
    let p = PROBE_BOUNCE_PERIOD;
    let mut f = edge + c.saturating_sub(edge) / p * p + p - 1;
    if f <= c {
        f += p;
    }
    if f - edge < bounce {
        f
    } else {
        u64::MAX
    }
}

/// An [`IllegalBurst`] in progress.
#[derive(Debug, Clone)]
struct IllegalState {
    burst: IllegalBurst,
    /// Events landed so far.
    done: u32,
    /// First cycle the next event may land in (`u64::MAX`: all landed).
    due: u64,
}

fn glitch_xor(glitches: &[GlitchBurst], ch: Channel, c: u64) -> bool {
    let mut x = false;
    for g in glitches.iter().filter(|g| g.channel == ch && c >= g.start) {
        let period = u64::from(g.width) + u64::from(g.gap);
        let off = c - g.start;
        if off / period < u64::from(g.pulses) && off % period < u64::from(g.width) {
            x = !x;
        }
    }
    x
}

/// First cycle > c at which any glitch or stuck fault starts or ends.
fn faults_next(glitches: &[GlitchBurst], stuck: &[StuckChannel], c: u64) -> u64 {
    let mut next = u64::MAX;
    for g in glitches {
        let period = u64::from(g.width) + u64::from(g.gap);
        let cand = if c < g.start {
            Some(g.start)
        } else {
            let off = c - g.start;
            let k = off / period;
            if k >= u64::from(g.pulses) {
                None
            } else if off % period < u64::from(g.width) {
                Some(g.start + k * period + u64::from(g.width))
            } else if k + 1 < u64::from(g.pulses) {
                Some(g.start + (k + 1) * period)
            } else {
                None
            }
        };
        next = next.min(cand.unwrap_or(u64::MAX));
    }
    for s in stuck {
        if c < s.start {
            next = next.min(s.start);
        } else if let Some(e) = s.end.filter(|&e| c < e) {
            next = next.min(e);
        }
    }
    next
}

impl Motion {
    /// A plant from `plant` at t = 0 (input 0) with the encoder `enc`
    /// sampled at `clock_hz`; its A/B start as `fpga::quadrature(theta0)`.
    pub fn new(plant: &PlantConfig, enc: &EncoderConfig, clock_hz: f64) -> Result<Self, String> {
        check_clock(clock_hz)?;
        enc.validate()?;
        let p = EventPlant::new(plant)?;
        let marks = Marks::at(enc.index_angle, enc.probe_angle);
        let e = EncoderSim::new(enc.phase_error, clock_hz, &p, 0)?.with_marks(marks);
        let mut pending: Vec<usize> = (0..enc.stuck.len())
            .filter(|&i| enc.stuck[i].level == StuckLevel::Hold)
            .collect();
        pending.sort_by_key(|&i| std::cmp::Reverse(enc.stuck[i].start));
        let mut m = Self {
            plant: p,
            enc: e,
            glitches: enc.glitches.clone(),
            stuck: enc.stuck.clone(),
            held: vec![None; enc.stuck.len()],
            pending,
            illegal: enc
                .illegal
                .iter()
                .map(|&b| IllegalState {
                    burst: b,
                    done: 0,
                    due: b.start,
                })
                .collect(),
            flipped: false,
            dt: 1.0 / clock_hz,
            last: 0,
            next_slow: 0,
            fault_next: 0,
            bounce: (enc.probe_bounce * clock_hz).round() as u64,
            out: Pins::default(),
        };
        m.advance("new", 0);
        m.refresh(0);
        Ok(m)
    }

    /// The plant (its clock is at the last cycle that moved it).
    pub fn plant(&self) -> &EventPlant {
        &self.plant
    }

    /// Cycle c's instant c/f_clk, s.
    pub fn cycle_time(&self, c: u64) -> f64 {
        c as f64 * self.dt
    }

    /// Earliest cycle an illegal event may land in (`u64::MAX`: none left).
    fn illegal_due(&self) -> u64 {
        self.illegal.iter().map(|s| s.due).min().unwrap_or(u64::MAX)
    }

    /// Lands the illegal event due in cycle x (the encoder advanced to x)
    /// or, if the ideal count changes in x, postpones every event due there.
    fn land_illegal(&mut self, x: u64) {
        if self.enc.changed_in(x) {
            for s in self.illegal.iter_mut().filter(|s| s.due == x) {
                s.due = x + 1;
            }
            return;
        }
        let i = self
            .illegal
            .iter()
            .position(|s| s.due == x)
            .expect("an event is due");
        self.flipped = !self.flipped;
        let s = &mut self.illegal[i];
        s.done += 1;
        s.due = if s.done < s.burst.count {
            let nominal = s.burst.start + u64::from(s.done) * u64::from(s.burst.gap);
            nominal.max(x + 1)
        } else {
            u64::MAX
        };
        // one event per cycle: the others due here wait for the next one
        for s in self.illegal.iter_mut().filter(|s| s.due == x) {
            s.due = x + 1;
        }
    }

    /// Moves encoder, fault captures and plant to cycle c.
    fn advance(&mut self, what: &str, c: u64) {
        assert!(
            c >= self.last,
            "Motion::{what}: cycle must be >= the last cycle seen ({}), got {c}",
            self.last
        );
        loop {
            let cap = self
                .pending
                .last()
                .map_or(u64::MAX, |&i| self.stuck[i].start);
            let ill = self.illegal_due();
            if cap.min(ill) > c {
                break;
            }
            if ill <= cap {
                // an event in cycle x is part of the level a capture in x sees
                self.enc.advance(&self.plant, ill);
                self.land_illegal(ill);
                continue;
            }
            let i = self.pending.pop().expect("a capture is due");
            let s = self.stuck[i];
            self.enc.advance(&self.plant, s.start);
            let (a, b) = self.enc.levels();
            let ideal = match s.channel {
                Channel::A => a ^ self.flipped,
                Channel::B => b ^ self.flipped,
                Channel::Z => self.enc.marks_levels().0,
            };
            self.held[i] = Some(ideal ^ glitch_xor(&self.glitches, s.channel, s.start));
        }
        self.enc.advance(&self.plant, c);
        self.plant.advance_to(self.cycle_time(c));
        self.last = c;
    }

    /// Recomputes the overlaid A/B/Z and the probe for cycle c and how
    /// long they hold.
    fn refresh(&mut self, c: u64) {
        if self.faultless() {
            self.refresh_ideal();
        } else {
            self.refresh_overlay(c);
        }
    }

    /// [`refresh`](Self::refresh) with the fault overlay.
    fn refresh_overlay(&mut self, c: u64) {
        let (ia, ib) = self.enc.levels();
        let (iz, ip) = self.enc.marks_levels();
        let (ia, ib) = (ia ^ self.flipped, ib ^ self.flipped);
        let mut a = ia ^ glitch_xor(&self.glitches, Channel::A, c);
        let mut b = ib ^ glitch_xor(&self.glitches, Channel::B, c);
        let mut z = iz ^ glitch_xor(&self.glitches, Channel::Z, c);
        let edge = self.enc.probe_edge();
        let probe = ip ^ bounced(edge, self.bounce, c);
        for (i, s) in self.stuck.iter().enumerate() {
            if c >= s.start && !matches!(s.end, Some(e) if c >= e) {
                let lv = match s.level {
                    StuckLevel::Low => false,
                    StuckLevel::High => true,
                    StuckLevel::Hold => self.held[i].expect("captured at start"),
                };
                match s.channel {
                    Channel::A => a = lv,
                    Channel::B => b = lv,
                    Channel::Z => z = lv,
                }
            }
        }
        self.out = Pins { a, b, z, probe };
        self.fault_next = faults_next(&self.glitches, &self.stuck, c)
            .min(self.illegal_due())
            .min(bounce_next(edge, self.bounce, c));
        let capture = self
            .pending
            .last()
            .map_or(u64::MAX, |&i| self.stuck[i].start);
        self.next_slow = self.enc.next_change().min(self.fault_next).min(capture);
    }

    /// No fault configured (no glitch, stuck channel or illegal burst)
    /// and no probe bounce: the pins are the ideal encoder's.
    fn faultless(&self) -> bool {
        self.glitches.is_empty()
            && self.stuck.is_empty()
            && self.illegal.is_empty()
            && self.bounce == 0
    }

    /// [`refresh`](Self::refresh) without faults: what its overlay
    /// leaves of the ideal levels (nothing flipped, inverted, overridden
    /// or bounced; no fault edge, no capture ahead).
    fn refresh_ideal(&mut self) {
        let (a, b) = self.enc.levels();
        let (z, probe) = self.enc.marks_levels();
        self.out = Pins { a, b, z, probe };
        self.fault_next = u64::MAX;
        self.next_slow = self.enc.next_change();
    }

    /// A/B levels the FPGA samples in cycle `c`.
    ///
    /// # Panics
    /// If c is below the last cycle seen by any call.
    pub fn ab(&mut self, c: u64) -> (bool, bool) {
        let p = self.pins(c);
        (p.a, p.b)
    }

    /// A/B, Z and the probe the FPGA samples in cycle `c`.
    ///
    /// # Panics
    /// If c is below the last cycle seen by any call.
    pub fn pins(&mut self, c: u64) -> Pins {
        if c < self.next_slow {
            assert!(
                c >= self.last,
                "Motion::ab: cycle must be >= the last cycle seen ({}), got {c}",
                self.last
            );
            self.last = c;
            return self.out;
        }
        self.advance("ab", c);
        self.refresh(c);
        self.out
    }

    /// The plant input becomes v (V, the driver's output plus disturbance)
    /// from cycle c's instant on.
    ///
    /// # Panics
    /// If v is not finite or c is below the last cycle seen.
    pub fn set_input(&mut self, c: u64, v: f64) {
        assert!(
            v.is_finite(),
            "Motion::set_input: v must be finite, got {v}"
        );
        self.advance("set_input", c);
        let old = *self.plant.piece_at(self.cycle_time(c));
        self.plant.set_input(v);
        self.enc.retarget_after(&self.plant, c, &old);
        self.refresh(c);
    }

    /// The next cycle at which [`set_input`](Self::set_input) will be
    /// called (`u64::MAX`: unknown): the encoder's searches stop there
    /// ([`EncoderSim::set_horizon`](super::encoder::EncoderSim::set_horizon)).
    /// A hint: [`ab`](Self::ab) is exact whatever it says.
    pub fn set_horizon(&mut self, c: u64) {
        self.enc.set_horizon(c);
    }

    /// Plant (θ, θ̇) at cycle c's instant.
    ///
    /// # Panics
    /// If c is below the last cycle seen.
    pub fn state(&mut self, c: u64) -> (f64, f64) {
        self.advance("state", c);
        self.refresh(c);
        (self.plant.theta(), self.plant.omega())
    }

    /// Ideal encoder count floor(θ·2¹⁸/2π) at the last cycle evaluated.
    pub fn count(&self) -> i64 {
        self.enc.count()
    }

    /// The next cycle at which [`pins`](Self::pins) can change (a count change,
    /// a fault edge, or the end of a searched stretch where it may not), or
    /// `u64::MAX` if nothing changes until the next input.
    pub fn next_event(&self) -> u64 {
        self.enc.next_change().min(self.fault_next)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without faults the short refresh leaves what the overlay leaves, at
    /// every cycle of a moving plant with input changes.
    #[test]
    fn refresh_without_faults_is_the_overlays() {
        let enc = EncoderConfig {
            phase_error: 0.1,
            ..EncoderConfig::default()
        };
        let mut m = Motion::new(&PlantConfig::default(), &enc, 90e6).unwrap();
        assert!(m.faultless());
        let mut changes = 0;
        for c in 0..200_000u64 {
            if c % 5_000 == 0 {
                m.set_input(c, if c < 150_000 { 3.0 } else { -3.0 });
            }
            m.pins(c);
            let (mut ideal, mut overlay) = (m.clone(), m.clone());
            ideal.refresh_ideal();
            overlay.refresh_overlay(c);
            assert_eq!(ideal.out, overlay.out, "cycle {c}");
            assert_eq!(ideal.fault_next, overlay.fault_next, "cycle {c}");
            assert_eq!(ideal.next_slow, overlay.next_slow, "cycle {c}");
            changes += usize::from(m.enc.changed_in(c));
        }
        assert!(changes > 20, "the encoder moved: {changes} changes");
    }
}
