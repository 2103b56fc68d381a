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
//! Port names: SPEC/brief call the counted-step pulse `edge`; `edge` is a
//! Verilog keyword that rust-hdl rejects, so in both twins it is
//! `edge_pulse`.

use crate::config::ConfigError;
use crate::event::check_skip;
use crate::filter::{EncFilter, EncFilterIn};
use crate::quad::{QuadDecoder, QuadDecoderIn, QuadDecoderOut};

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
}

/// Outputs of [`Encoder`] (all registers).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EncoderOut {
    /// Position count: the bits of a wrapping i32.
    pub position: u32,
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
    quad: QuadDecoder,
    arm: u8,
    position: u32,
    now: u32,
    edge_time: u32,
    edge: bool,
    qerr: bool,
    overspeed: bool,
    // Last cycle's filtered levels and decoder outputs (for traces only).
    last_fa: bool,
    last_fb: bool,
    last_q: QuadDecoderOut,
}

impl Encoder {
    /// Pipeline latency from an encoder change to `position`, cycles: N + 3.
    pub fn latency(filter_len: u8) -> u32 {
        u32::from(filter_len) + 3
    }

    /// An encoder front end with glitch-filter length `filter_len` (0..=15)
    /// and overspeed threshold `filter_len + 2`, at power-up.
    pub fn new(filter_len: u8) -> Result<Encoder, ConfigError> {
        Ok(Encoder {
            n: filter_len,
            fa: EncFilter::new(filter_len)?,
            fb: EncFilter::new(filter_len)?,
            quad: QuadDecoder::new(u32::from(filter_len) + 2)?,
            arm: 0,
            position: 0,
            now: 0,
            edge_time: 0,
            edge: false,
            qerr: false,
            overspeed: false,
            last_fa: false,
            last_fb: false,
            last_q: QuadDecoderOut::default(),
        })
    }

    /// The filter length N.
    pub fn filter_len(&self) -> u8 {
        self.n
    }

    /// Output during this cycle, then one rising clock edge.
    #[inline]
    pub fn step(&mut self, i: &EncoderIn) -> EncoderOut {
        let out = self.outputs();
        let fa = self
            .fa
            .step(&EncFilterIn {
                rst: i.rst,
                x: i.enc_a,
            })
            .y;
        let fb = self
            .fb
            .step(&EncFilterIn {
                rst: i.rst,
                x: i.enc_b,
            })
            .y;
        let q = self.quad.step(&QuadDecoderIn {
            rst: i.rst || self.arm != 0,
            a: fa,
            b: fb,
        });
        self.last_fa = fa;
        self.last_fb = fb;
        self.last_q = q;
        if i.rst {
            self.arm = self.n + 3;
            self.position = 0;
            self.now = 0;
            self.edge_time = 0;
            self.edge = false;
            self.qerr = false;
            self.overspeed = false;
        } else {
            let now1 = self.now.wrapping_add(1);
            if self.arm != 0 {
                self.arm -= 1;
            }
            if q.up {
                self.position = self.position.wrapping_add(1);
                self.edge_time = now1;
            }
            if q.dn {
                self.position = self.position.wrapping_sub(1);
                self.edge_time = now1;
            }
            self.now = now1;
            self.edge = q.up || q.dn;
            self.qerr = q.qerr;
            self.overspeed = q.overspeed;
        }
        out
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
            now: self.now,
            edge_pulse: self.edge,
            edge_time: self.edge_time,
            qerr: self.qerr,
            overspeed: self.overspeed,
        }
    }

    // -- fast-forward (crate::event) ----------------------------------------

    /// Cycles (from this one) with unchanged outputs for `i` held
    /// ([`crate::event`]); `now` is exempt (it counts, see
    /// [`skip`](Self::skip)). 1 in reset, in a cycle showing a pulse
    /// (`edge_pulse`, `qerr`, `overspeed` fall next), or when the decoder
    /// sees a change now; else one more than the filters' own
    /// `next_event` (a filtered change shows on the outputs one cycle after
    /// it reaches the decoder).
    ///
    /// ```text
    ///  cycle      0 .. E-2   E-1        E
    ///  fa, fb     constant   changes    -
    ///  decoder    quiet      up/dn/qerr -
    ///  outputs    constant   constant   position, edge_pulse, ...
    /// ```
    pub fn next_event(&self, i: &EncoderIn) -> u64 {
        if i.rst || self.edge || self.qerr || self.overspeed {
            return 1;
        }
        let q = self.quad.next_event(&QuadDecoderIn {
            rst: self.arm != 0,
            a: self.fa.y(),
            b: self.fb.y(),
        });
        if q == 1 {
            return 1;
        }
        let fa = self.fa.next_event(&EncFilterIn {
            rst: false,
            x: i.enc_a,
        });
        let fb = self.fb.next_event(&EncFilterIn {
            rst: false,
            x: i.enc_b,
        });
        fa.min(fb).saturating_add(1)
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
    /// counted.
    pub(crate) fn jump(&mut self, i: &EncoderIn, n: u64) {
        if n == 0 {
            return;
        }
        let (ya, yb) = (self.fa.y(), self.fb.y());
        self.fa.jump(
            &EncFilterIn {
                rst: false,
                x: i.enc_a,
            },
            n,
        );
        self.fb.jump(
            &EncFilterIn {
                rst: false,
                x: i.enc_b,
            },
            n,
        );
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
    /// The decoder.
    pub fn decoder(&self) -> &QuadDecoder {
        &self.quad
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against stepping: random encoder levels (steps, glitches, illegal
    /// jumps, resets) bring the block into every kind of state; for every
    /// held input there, the first change of the outputs (all but `now`) is
    /// no earlier than `next_event`, and `skip(n)` equals n steps.
    #[test]
    fn next_event_and_skip_agree_with_stepping() {
        let mut rng = fastrand::Rng::with_seed(0xD1B5_4A32_D192_ED03);
        for n in [0u8, 2, 7] {
            let mut e = Encoder::new(n).unwrap();
            let (mut a, mut b) = (false, false);
            let (mut tight, mut rest) = (0, 0);
            for c in 0..3000 {
                let seed = rng.u64(..);
                match seed % 16 {
                    0 => a = !a,
                    1 => b = !b,
                    2 => (a, b) = (!a, !b),
                    _ => {}
                }
                e.step(&EncoderIn {
                    rst: c < 2 || seed.is_multiple_of(997),
                    enc_a: a,
                    enc_b: b,
                });
                let i = EncoderIn {
                    rst: false,
                    enc_a: a ^ (seed & 0x100 != 0),
                    enc_b: b,
                };
                let ev = e.next_event(&i);
                let mut r = e.clone();
                let o0 = r.step(&i);
                let same = |o: &EncoderOut| EncoderOut { now: o0.now, ..*o } == o0;
                let first = (1..60u64).find(|_| !same(&r.step(&i)));
                match first {
                    Some(k) => {
                        assert!(ev <= k, "N={n} next_event {ev} > first change {k}");
                        tight += u64::from(ev == k);
                    }
                    // a lower bound may stop early (a filtered change
                    // absorbed while arming is not an output change)
                    None => rest += u64::from(ev == crate::event::NEVER),
                }
                for m in [0, 1, 2, 3, 5, 9, 17, 40, 1 << 20, 1 << 33] {
                    if m < ev {
                        let mut x = e.clone();
                        x.skip(&i, m);
                        let mut y = e.clone();
                        for _ in 0..m.min(200) {
                            y.step(&i);
                        }
                        if m > 200 {
                            // at rest: only `now` and the arming counter move
                            y.now = y.now.wrapping_add((m - 200) as u32);
                        }
                        assert_eq!(x, y, "N={n} m={m}");
                    }
                }
            }
            assert!(
                tight > 100 && rest > 100,
                "N={n}: {tight} exact, {rest} at rest"
            );
        }
    }

    #[test]
    fn filter_len_out_of_range_is_rejected() {
        let e = Encoder::new(16).unwrap_err();
        assert_eq!(e.to_string(), "filter_len must be in 0..=15, got 16");
    }
}
