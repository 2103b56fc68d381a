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
        let out = EncoderOut {
            position: self.position,
            now: self.now,
            edge_pulse: self.edge,
            edge_time: self.edge_time,
            qerr: self.qerr,
            overspeed: self.overspeed,
        };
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

    #[test]
    fn filter_len_out_of_range_is_rejected() {
        let e = Encoder::new(16).unwrap_err();
        assert_eq!(e.to_string(), "filter_len must be in 0..=15, got 16");
    }
}
