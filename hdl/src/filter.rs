//! `EncFilter` (rust-hdl): per-channel 2-flip-flop synchroniser and glitch
//! filter, the twin of [`jcservo_model::filter::EncFilter`].
//!
//! ```text
//!   x ──▶[sync1]──▶[sync2]──┬───────────────────────────────┐
//!                           │                               │ N = 0 (bypass)
//!                           └─▶ cnt: cycles sync2 ≠ yr ──▶[yr]──┴──▶ y
//! ```
//!
//! `y_next` is the value `y` takes after the next rising edge (`sync1`
//! for N = 0 — the next cycle's select `byp` — `yr`'s next value else, 0
//! under `rst`); the encoder decodes from it one edge ahead.
//!
//! `sync1`/`sync2` are the metastability stages: the emitter marks fields
//! named `sync<k>` with `async_reg` / `ASYNC_REG` (see `emit::ir::Reg::sync`).
//!
//! Rule (N = the input `n`, 0..=15, of the cycle: the core's
//! ENC_CONFIG.FILTER), on every rising edge: with `rst`, all of `sync1,
//! sync2, yr, cnt ← 0`; else `sync1 ← x`, `sync2 ← sync1`, and `cnt ← 0` if
//! `sync2 = yr`, `yr ← sync2, cnt ← 0` if `sync2 ≠ yr` and `cnt ≥ max(N,1) − 1`,
//! `cnt ← cnt + 1` otherwise; `byp ← (N = 0)`. `y = sync2` when `byp`, else
//! `y = yr`.
//!
//! Latency: a change of `x` in cycle k that stays ≥ N cycles shows on `y`
//! in cycle k + N + 2; pulses shorter than N cycles never reach `y`. See the
//! model's module docs for the timing diagram.

use jcservo_model::config::ConfigError;
use jcservo_model::filter::FILTER_LEN_MAX;
use rust_hdl::prelude::*;

use crate::harness::Clocked;

/// Synchroniser + glitch filter for one encoder channel.
#[derive(LogicBlock)]
pub struct EncFilter {
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous active-high reset.
    pub rst: Signal<In, Bit>,
    /// Raw (asynchronous) channel level.
    pub x: Signal<In, Bit>,
    /// Filter length N of this cycle (0: bypass).
    pub n: Signal<In, Bits<4>>,
    /// Filtered level.
    pub y: Signal<Out, Bit>,
    /// The level `y` shows after the next rising edge (combinational in
    /// `rst`, `x`-independent: the D side of `y`'s register).
    pub y_next: Signal<Out, Bit>,
    // -- combinational locals --
    /// N = 0 this cycle: the filter is bypassed (`y` follows `sync2`).
    bypass: Signal<Local, Bit>,
    /// Last count of a qualifying run: max(N,1) − 1 (cycles).
    last: Signal<Local, Bits<4>>,
    /// `cnt` ≥ `last`: a `sync2` ≠ `yr` difference has lasted long enough to pass.
    hit: Signal<Local, Bit>,
    // -- registers --
    /// First metastability stage: the raw level `x`, one cycle late.
    sync1: DFF<Bit>,
    /// Second metastability stage: the synchronised level (`sync1` one cycle late).
    sync2: DFF<Bit>,
    /// Filtered level: takes `sync2` once it has differed for N cycles.
    yr: DFF<Bit>,
    /// Cycles `sync2` has differed from `yr` in the current run (0 while equal).
    cnt: DFF<Bits<4>>,
    /// Output select: `y` = `sync2` (N was 0 in the last cycle), else `y` = `yr`.
    ///
    /// As the model's `byp`.
    byp: DFF<Bit>,
}

impl EncFilter {
    /// A filter (its length is the input `n`); `filter_len` (0..=15) is
    /// checked as the length it will be driven with.
    pub fn new(filter_len: u8) -> Result<EncFilter, ConfigError> {
        if filter_len > FILTER_LEN_MAX {
            return Err(ConfigError::OutOfRange {
                param: "filter_len",
                allowed: format!("in 0..={FILTER_LEN_MAX}"),
                got: filter_len.to_string(),
            });
        }
        Ok(EncFilter {
            clock: Default::default(),
            rst: Default::default(),
            x: Default::default(),
            n: Default::default(),
            y: Default::default(),
            y_next: Default::default(),
            bypass: Default::default(),
            last: Default::default(),
            hit: Default::default(),
            sync1: Default::default(),
            sync2: Default::default(),
            yr: Default::default(),
            cnt: Default::default(),
            byp: Default::default(),
        })
    }
}

impl Logic for EncFilter {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, sync1, sync2, yr, cnt, byp);
        // ---- the length: last = max(N,1) − 1; `≥` so a shortened N ends a count ----
        self.bypass.next = !self.n.val().any();
        if self.bypass.val() {
            self.last.next = 0.into();
        } else {
            self.last.next = self.n.val() - 1;
        }
        self.hit.next = self.cnt.q.val() >= self.last.val();
        // ---- output: the select follows N one edge late ----
        self.byp.d.next = self.bypass.val();
        if self.byp.q.val() {
            self.y.next = self.sync2.q.val();
        } else {
            self.y.next = self.yr.q.val();
        }
        // ---- next output (mirrors the register rules below) ----
        if self.rst.val() {
            self.y_next.next = false;
        } else if self.bypass.val() {
            self.y_next.next = self.sync1.q.val();
        } else if (self.sync2.q.val() != self.yr.q.val()) & self.hit.val() {
            self.y_next.next = self.sync2.q.val();
        } else {
            self.y_next.next = self.yr.q.val();
        }
        // ---- registers ----
        if self.rst.val() {
            self.sync1.d.next = false;
            self.sync2.d.next = false;
            self.yr.d.next = false;
            self.cnt.d.next = 0.into();
        } else {
            self.sync1.d.next = self.x.val();
            self.sync2.d.next = self.sync1.q.val();
            if self.sync2.q.val() == self.yr.q.val() {
                self.cnt.d.next = 0.into();
            } else if self.hit.val() {
                self.yr.d.next = self.sync2.q.val();
                self.cnt.d.next = 0.into();
            } else {
                self.cnt.d.next = self.cnt.q.val() + 1;
            }
        }
    }
}

impl Clocked for EncFilter {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}
