//! `Encoder`: the encoder front end of `jcservo_core` — two
//! [`EncFilter`]s, a [`QuadDecoder`], the 32-bit wrapping position counter,
//! the free-running cycle timestamp and the last-edge timestamp.
//!
//! ```text
//!  enc_a ─▶[EncFilter N]─ fa ─┐                         ┌─▶[position]──▶ position
//!                             ├─▶[QuadDecoder OC=N+2]─▶─┼─▶[edge_pulse, qerr, overspeed]
//!  enc_b ─▶[EncFilter N]─ fb ─┘        ▲ rst | arm≠0    └─▶[edge_time] ◀── now+1
//!                                      │
//!  rst ──▶[arm: N+3 → 0]───────────────┘            [now] ──▶ now (+1 per cycle)
//! ```
//!
//! # Exact rules (N = `filter_len`, 0..=15)
//!
//! Every output is a register. On every rising edge of `clk`:
//!
//! * `rst = 1`: `position, now, edge_time ← 0`; `edge_pulse, qerr, overspeed ← 0`;
//!   `arm ← N + 3`; both filters reset (their synchronisers clear, so the
//!   encoder input is ignored while `rst` is high).
//! * otherwise: `now ← now + 1` (wrapping); `arm ← arm − 1` unless 0;
//!   `edge_pulse ← up | dn`, `qerr ← qerr_d`, `overspeed ← overspeed_d` (the
//!   decoder's combinational outputs of this cycle); on `up`
//!   `position ← position + 1`, on `dn` `position ← position − 1` (wrapping
//!   i32 arithmetic, carried as u32 bits), and on either
//!   `edge_time ← now + 1`.
//!
//! The decoder is held in reset while `rst = 1` or `arm ≠ 0`: for N + 3
//! cycles after the last reset cycle it only tracks the filtered level. That
//! is exactly the time the cleared synchronisers and filters need to show
//! the real input, so **no count, qerr or overspeed ever follows a reset with
//! the encoder at rest** (input constant from cycle r + 1 on, r = the last
//! reset cycle), whatever its A/B levels and whatever happened before. If
//! the encoder moves during the arming window, steps there may be absorbed into
//! the starting state (not counted); counting is exact from then on.
//!
//! Consequences a consumer (the sampler, the fault unit) relies on:
//!
//! * In a cycle with `edge_pulse = 1`, `position` already includes that step and
//!   `edge_time == now`. `edge_time` is always the `now` value of the last
//!   cycle with `edge_pulse = 1` since reset (0 if none).
//! * `qerr`, `overspeed` and `edge_pulse` are one-cycle pulses, aligned with each
//!   other and with the `position` update. An illegal transition gives
//!   exactly one `qerr` pulse and no position change.
//!
//! # Latency
//!
//! An encoder state change present in cycle k (and stable for ≥ N cycles)
//! shows on `edge_pulse` / `position` / `edge_time` in cycle **k + N + 3**
//! (2 synchroniser + N filter + 1 output register). With the last `rst`
//! cycle r, `now = 0` in cycle r + 1, and the decoder's starting state is
//! the encoder level of cycle r + 1 provided the input does not change in
//! cycles r + 1 ..= r + N.
//!
//! ```text
//!  N = 0      cycle   k-1  k    k+1  k+2  k+3  k+4
//!  enc state          0    1    1    1    1    1     (Gray index, changes in k)
//!  filtered           0    0    0    1    1    1     k + N + 2
//!  edge_pulse         0    0    0    0    1    0     k + N + 3
//!  position           p    p    p    p    p+1  p+1
//!  edge_time          t    t    t    t    now  now   (= now of cycle k+3)
//! ```
//!
//! # OVERSPEED
//!
//! The decoder raises `overspeed` when two successive filtered level
//! changes are fewer than `N + 2` cycles apart (the OVERSPEED rule in
//! [`crate::quad`]); the `Encoder` forwards it registered, with `edge_pulse`.
//!
//! # Index, probe, direction and filter length (SPEC §2.2)
//!
//! The inputs `enc_z` and `probe` pass through the same synchroniser and
//! filter as A and B (`fz`, `fp`); every filter and the OVERSPEED rule use
//! N = `cfg.filter` (ENC_CONFIG.FILTER) of the cycle, so the four filtered
//! levels of one cycle belong together. In the cycle c the decoder sees
//! the filtered levels (`run = !rst & arm = 0`, as for the decoder):
//!
//! * the step: `up`/`dn` of the decoder, swapped when `cfg.dir_invert`
//!   (a write of DIR_INVERT counts nothing); `pos_next = position ± step`.
//! * the index level `idx = fz & (!cfg.index_gate | fa & fb)`; an **index
//!   event** is `run & idx & !idx_prev` (`idx_prev ← idx` every edge, so
//!   the level at the end of the arming window is the starting state). An
//!   event with `cfg.index_arm` is **latched**: `index_pos ← pos_next` (the
//!   count of that cycle including its step) and, with `cfg.index_zero`,
//!   `position ← 0` instead of `pos_next`.
//! * a **probe event** is `run` and the edge of `fp` that `cfg.probe_edge`
//!   selects (0 rising, 1 falling) against `probe_prev ← fp`:
//!   `probe_pos ← pos_next` (before an index zero of the same cycle).
//! * `count` steps like `position` but is never zeroed: the velocity
//!   estimator measures it, so the VELOCITY of the period containing an
//!   index zero is the true motion (`count − position` is the offset the
//!   zero introduced).
//!
//! `index_event`, `index_latched` and `probe_event` are one-cycle pulses in
//! cycle c + 1, with `index_pos`/`probe_pos`/`position` already updated;
//! the register bank sets STATUS.INDEX_SEEN/PROBE_SEEN on them and clears
//! INDEX_ARM on `index_latched`. Reset: all of them 0.
//!
//! Port names: SPEC/brief call the counted-step pulse `edge`; `edge` is a
//! Verilog keyword that rust-hdl rejects, so in both twins it is
//! `edge_pulse`.

use crate::config::ConfigError;
use crate::event::check_skip;
use crate::filter::{EncFilter, EncFilterIn};
use crate::quad::{QuadDecoder, QuadDecoderIn, QuadDecoderOut};

mod config;

pub use config::EncConfig;

// ---------------------------------------------------------------------------
// Ports
// ---------------------------------------------------------------------------

/// Inputs of [`Encoder`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EncoderIn {
    /// Synchronous active-high reset.
    pub rst: bool,
    /// Raw encoder channel A (asynchronous).
    pub enc_a: bool,
    /// Raw encoder channel B (asynchronous).
    pub enc_b: bool,
    /// Raw encoder index Z (asynchronous).
    pub enc_z: bool,
    /// Raw probe input (asynchronous).
    pub probe: bool,
    /// ENC_CONFIG as the register bank holds it this cycle.
    pub cfg: EncConfig,
}

impl EncoderIn {
    /// A/B levels with Z and probe low and ENC_CONFIG at its reset value
    /// for `filter_len`: the encoder as before SPEC §2.2.
    pub fn ab(rst: bool, enc_a: bool, enc_b: bool, filter_len: u8) -> EncoderIn {
        EncoderIn {
            rst,
            enc_a,
            enc_b,
            enc_z: false,
            probe: false,
            cfg: EncConfig::reset(filter_len),
        }
    }
}

/// Outputs of [`Encoder`] (all registers).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EncoderOut {
    /// Position count (POSITION): the bits of a wrapping i32.
    pub position: u32,
    /// The count the velocity estimator measures: as `position`, never
    /// zeroed by the index.
    pub count: u32,
    /// Free-running cycle timestamp (0 in the cycle after reset).
    pub now: u32,
    /// One-cycle pulse: a step was counted (`position` includes it).
    pub edge_pulse: bool,
    /// `now` of the last cycle with `edge_pulse = 1`.
    pub edge_time: u32,
    /// One-cycle pulse: an illegal transition (not counted).
    pub qerr: bool,
    /// One-cycle pulse: a level change faster than the filter resolves.
    pub overspeed: bool,
    /// INDEX_POS.
    pub index_pos: u32,
    /// PROBE_POS.
    pub probe_pos: u32,
    /// One-cycle pulse: an index event (armed or not).
    pub index_event: bool,
    /// One-cycle pulse: the armed index event was latched.
    pub index_latched: bool,
    /// One-cycle pulse: a probe event.
    pub probe_event: bool,
}

// ---------------------------------------------------------------------------
// Block
// ---------------------------------------------------------------------------

/// The encoder front end (see module docs).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Encoder {
    n: u8,
    fa: EncFilter,
    fb: EncFilter,
    fz: EncFilter,
    fp: EncFilter,
    quad: QuadDecoder,
    arm: u8,
    position: u32,
    count: u32,
    now: u32,
    edge_time: u32,
    edge: bool,
    qerr: bool,
    overspeed: bool,
    idx_prev: bool,
    probe_prev: bool,
    index_pos: u32,
    probe_pos: u32,
    index_ev: bool,
    index_hit: bool,
    probe_ev: bool,
    // Last cycle's filtered levels and decoder outputs (for traces only).
    last_fa: bool,
    last_fb: bool,
    last_q: QuadDecoderOut,
}

/// The four filtered levels of one cycle.
#[derive(Clone, Copy)]
struct Levels {
    a: bool,
    b: bool,
    z: bool,
    p: bool,
}

impl Encoder {
    /// Pipeline latency from an encoder change to `position`, cycles: N + 3.
    pub fn latency(filter_len: u8) -> u32 {
        u32::from(filter_len) + 3
    }

    /// An encoder front end whose reset filter length is `filter_len`
    /// (0..=15; the arming window is `filter_len + 3`), at power-up.
    pub fn new(filter_len: u8) -> Result<Encoder, ConfigError> {
        Ok(Encoder {
            n: filter_len,
            fa: EncFilter::new(filter_len)?,
            fb: EncFilter::new(filter_len)?,
            fz: EncFilter::new(filter_len)?,
            fp: EncFilter::new(filter_len)?,
            quad: QuadDecoder::new(u32::from(filter_len) + 2)?,
            arm: 0,
            position: 0,
            count: 0,
            now: 0,
            edge_time: 0,
            edge: false,
            qerr: false,
            overspeed: false,
            idx_prev: false,
            probe_prev: false,
            index_pos: 0,
            probe_pos: 0,
            index_ev: false,
            index_hit: false,
            probe_ev: false,
            last_fa: false,
            last_fb: false,
            last_q: QuadDecoderOut::default(),
        })
    }

    /// The reset filter length N (the generator's `filter_len`).
    pub fn filter_len(&self) -> u8 {
        self.n
    }

    /// Every filter and the decoder's OVERSPEED threshold on length `n`.
    fn set_len(&mut self, n: u8) {
        for f in [&mut self.fa, &mut self.fb, &mut self.fz, &mut self.fp] {
            f.set_filter_len(n);
        }
        self.quad.set_overspeed_cycles(u32::from(n & 0xF) + 2);
    }

    /// Output during this cycle, then one rising clock edge.
    #[inline]
    pub fn step(&mut self, i: &EncoderIn) -> EncoderOut {
        let out = self.outputs();
        self.set_len(i.cfg.filter);
        let f = |f: &mut EncFilter, x| f.step(&EncFilterIn { rst: i.rst, x }).y;
        let l = Levels {
            a: f(&mut self.fa, i.enc_a),
            b: f(&mut self.fb, i.enc_b),
            z: f(&mut self.fz, i.enc_z),
            p: f(&mut self.fp, i.probe),
        };
        let q = self.quad.step(&QuadDecoderIn {
            rst: i.rst || self.arm != 0,
            a: l.a,
            b: l.b,
        });
        let run = !i.rst && self.arm == 0;
        let idx = index_level(&l, &i.cfg);
        let index_event = run && idx && !self.idx_prev;
        let probe_event = run && l.p != self.probe_prev && l.p != i.cfg.probe_edge;
        self.idx_prev = idx;
        self.probe_prev = l.p;
        self.last_fa = l.a;
        self.last_fb = l.b;
        self.last_q = q;
        if i.rst {
            self.arm = self.n + 3;
            self.reset_counters();
        } else {
            self.count_step(&q, &i.cfg, index_event, probe_event);
        }
        out
    }

    /// The reset branch: every counter, timestamp, latch and pulse 0.
    fn reset_counters(&mut self) {
        self.position = 0;
        self.count = 0;
        self.now = 0;
        self.edge_time = 0;
        self.edge = false;
        self.qerr = false;
        self.overspeed = false;
        self.index_pos = 0;
        self.probe_pos = 0;
        self.index_ev = false;
        self.index_hit = false;
        self.probe_ev = false;
    }

    /// One edge outside reset: the step (direction per DIR_INVERT), the
    /// timestamps, the index and probe latches (module docs).
    fn count_step(&mut self, q: &QuadDecoderOut, cfg: &EncConfig, index: bool, probe: bool) {
        let now1 = self.now.wrapping_add(1);
        if self.arm != 0 {
            self.arm -= 1;
        }
        let (up, dn) = if cfg.dir_invert {
            (q.dn, q.up)
        } else {
            (q.up, q.dn)
        };
        let delta = u32::from(up).wrapping_sub(u32::from(dn));
        let pos_next = self.position.wrapping_add(delta);
        let hit = index && cfg.index_arm;
        if hit {
            self.index_pos = pos_next;
        }
        if probe {
            self.probe_pos = pos_next;
        }
        self.position = if hit && cfg.index_zero { 0 } else { pos_next };
        self.count = self.count.wrapping_add(delta);
        if up || dn {
            self.edge_time = now1;
        }
        self.now = now1;
        self.edge = up || dn;
        self.qerr = q.qerr;
        self.overspeed = q.overspeed;
        self.index_ev = index;
        self.index_hit = hit;
        self.probe_ev = probe;
    }

    /// Forces the `now` register to `now` (nothing else changes): the
    /// next cycle shows it and counts on from it. A test force,
    /// so a run reaches the 32-bit wrap of `now`/EDGE_TIME/TICK_TIME
    /// without 2³² cycles; the rust-hdl twin has the same
    /// (`jcservo_hdl::encoder::Encoder::force_now`).
    pub fn force_now(&mut self, now: u32) {
        self.now = now;
    }

    /// Outputs during the current cycle (registers only).
    pub fn outputs(&self) -> EncoderOut {
        EncoderOut {
            position: self.position,
            count: self.count,
            now: self.now,
            edge_pulse: self.edge,
            edge_time: self.edge_time,
            qerr: self.qerr,
            overspeed: self.overspeed,
            index_pos: self.index_pos,
            probe_pos: self.probe_pos,
            index_event: self.index_ev,
            index_latched: self.index_hit,
            probe_event: self.probe_ev,
        }
    }

    // -- fast-forward (crate::event) ----------------------------------------

    /// Cycles (from this one) with unchanged outputs for `i` held
    /// ([`crate::event`]); `now` is exempt (it counts, see
    /// [`skip`](Self::skip)). 1 in reset, in a cycle showing a pulse
    /// (`edge_pulse`, `qerr`, `overspeed`, the index and probe pulses fall
    /// next), when the decoder sees a change now, or when the index level
    /// or the probe level differs from its `_prev` register; else one more
    /// than the four filters' own `next_event` under N = `i.cfg.filter` (a
    /// filtered change shows on the outputs one cycle after it reaches the
    /// decoder).
    ///
    /// ```text
    ///  cycle      0 .. E-2   E-1        E
    ///  fa .. fp   constant   changes    -
    ///  decoder    quiet      up/dn/qerr/index/probe
    ///  outputs    constant   constant   position, edge_pulse, ...
    /// ```
    pub fn next_event(&self, i: &EncoderIn) -> u64 {
        let pulse = self.edge || self.qerr || self.overspeed;
        if i.rst || pulse || self.index_ev || self.index_hit || self.probe_ev {
            return 1;
        }
        // y does not depend on the filter length (its bypass is a register)
        let l = Levels {
            a: self.fa.y(),
            b: self.fb.y(),
            z: self.fz.y(),
            p: self.fp.y(),
        };
        let q = self.quad.next_event(&QuadDecoderIn {
            rst: self.arm != 0,
            a: l.a,
            b: l.b,
        });
        if q == 1 || index_level(&l, &i.cfg) != self.idx_prev || l.p != self.probe_prev {
            return 1;
        }
        // each filter on its own (no array of copies: it stalled the loads)
        let n = i.cfg.filter;
        let f = |f: &EncFilter, x| f.with_len(n).next_event(&EncFilterIn { rst: false, x });
        f(&self.fa, i.enc_a)
            .min(f(&self.fb, i.enc_b))
            .min(f(&self.fz, i.enc_z))
            .min(f(&self.fp, i.probe))
            .saturating_add(1)
    }

    /// `n` cycles with `i` held, `n < next_event(i)` ([`crate::event`]).
    pub fn skip(&mut self, i: &EncoderIn, n: u64) {
        check_skip(n, self.next_event(i));
        self.jump(i, n);
    }

    /// [`skip`](Self::skip) without the check, closed form: the filters
    /// settle (at most N + 3 steps each), the decoder tracks the constant
    /// filtered level (held in reset for the first `min(arm, n)` cycles),
    /// `arm ← arm − min(arm, n)`, `now ← now + n` (wrapping); nothing is
    /// counted, latched or detected (the index and probe levels equal
    /// their `_prev` registers throughout).
    pub(crate) fn jump(&mut self, i: &EncoderIn, n: u64) {
        if n == 0 {
            return;
        }
        self.set_len(i.cfg.filter);
        let (ya, yb) = (self.fa.y(), self.fb.y());
        let fs = [&mut self.fa, &mut self.fb, &mut self.fz, &mut self.fp];
        for (f, x) in fs.into_iter().zip([i.enc_a, i.enc_b, i.enc_z, i.probe]) {
            f.jump(&EncFilterIn { rst: false, x }, n);
        }
        let held = n.min(u64::from(self.arm));
        let q = |rst| QuadDecoderIn { rst, a: ya, b: yb };
        self.quad.jump(&q(true), held);
        self.quad.jump(&q(false), n - held);
        self.arm -= held as u8;
        self.now = self.now.wrapping_add(n as u32);
        self.last_fa = ya;
        self.last_fb = yb;
        self.last_q = QuadDecoderOut::default();
    }

    /// Up to `len` cycles of the encoder alone with `i` held: jumped to
    /// each of its own events ([`next_event`](Self::next_event)) and
    /// stepped there, the state that of stepping every cycle. It stops
    /// after the first stepped cycle whose edge changes what the other
    /// blocks of the core see ([`Encoder::seen`]: the qerr, overspeed,
    /// index and probe pulses, INDEX_POS, PROBE_POS); a counted step
    /// (`position`, `count`, `edge_time`, `edge_pulse`) does not stop it.
    /// Returns the cycles run (≥ 1 for `len` ≥ 1).
    ///
    /// ```text
    ///  A/B change ── jump N+2 ── step (count) ── step (pulse falls) ── jump to len
    /// ```
    pub(crate) fn run_alone(&mut self, i: &EncoderIn, len: u64) -> u64 {
        let seen = self.seen();
        let mut done = 0;
        while done < len {
            let ne = self.next_event(i);
            if ne > len - done {
                self.jump(i, len - done);
                return len;
            }
            self.jump(i, ne - 1);
            self.step(i);
            done += ne;
            if self.seen() != seen {
                break;
            }
        }
        done
    }

    /// The outputs other blocks of the core take from the encoder outside
    /// a capture of the sampler: the fault unit's qerr and overspeed, the
    /// register bank's index and probe pulses and latches.
    fn seen(&self) -> (bool, bool, bool, bool, bool, u32, u32) {
        (
            self.qerr,
            self.overspeed,
            self.index_ev,
            self.index_hit,
            self.probe_ev,
            self.index_pos,
            self.probe_pos,
        )
    }

    // -- internal state for traces ------------------------------------------

    /// Filtered (a, b) of the cycle just stepped.
    pub fn filtered(&self) -> (bool, bool) {
        (self.last_fa, self.last_fb)
    }
    /// Decoder outputs of the cycle just stepped.
    pub fn decoder_out(&self) -> QuadDecoderOut {
        self.last_q
    }
    /// Arming counter (decoder held while ≠ 0).
    pub fn arm(&self) -> u8 {
        self.arm
    }
    /// The channel filters (A, B).
    pub fn filters(&self) -> (&EncFilter, &EncFilter) {
        (&self.fa, &self.fb)
    }
    /// The index and probe filters (Z, probe).
    pub fn zp_filters(&self) -> (&EncFilter, &EncFilter) {
        (&self.fz, &self.fp)
    }
    /// The decoder.
    pub fn decoder(&self) -> &QuadDecoder {
        &self.quad
    }
}

/// The index level of a cycle: filtered Z, with INDEX_GATE also A and B.
fn index_level(l: &Levels, cfg: &EncConfig) -> bool {
    l.z && (!cfg.index_gate || l.a && l.b)
}

#[cfg(test)]
mod tests;
