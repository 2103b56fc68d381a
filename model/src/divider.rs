//! Sequential restoring divider: 64-bit dividend / 32-bit divisor → 32-bit
//! quotient, one quotient bit per clock cycle.
//!
//! Used by the M/T velocity estimator ([`crate::velocity`]); it is a block of
//! its own so that it can be proven against exact integer division.
//!
//! # Timeline
//!
//! ```text
//! cycle      c        c+1      c+2   ...   c+32     c+33
//! start    __|‾‾‾‾‾‾|______________________________________
//! busy     _________|‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾|__________
//! iteration           q31      q30   ...   q0
//! done     ____________________________________|‾‾‾‾‾‾|___   (1 cycle)
//! quotient                                      valid, held until next start
//! ```
//!
//! `done` is high exactly [`DIV_LATENCY`] = 33 cycles after the `start`
//! cycle; `quotient` and `overflow` are registers, valid from the `done`
//! cycle until the next `start`. `overflow` is decided in the first busy
//! cycle (from the latched operands; `start` clears it), so that its
//! comparison starts at flip-flops (timing).
//!
//! # Exact rule
//!
//! With `N = dividend`, `d = divisor` (both latched in the `start` cycle):
//!
//! * `overflow = (N >> 32) >= d`, i.e. the true quotient `⌊N/d⌋` does not fit
//!   32 bits, or `d = 0`. The quotient is then unspecified (but deterministic,
//!   identical in model and HDL).
//! * otherwise `quotient = ⌊N/d⌋` (truncation; both operands unsigned).
//!
//! Algorithm (restoring, MSB first): the remainder register `rem` (33 bits) is
//! preloaded with `N >> 32` — which is `< d` whenever there is no overflow —
//! and each busy cycle does `r = (rem << 1) | next dividend bit`; if `r ≥ d`
//! then `rem = r − d` and the quotient bit is 1, else `rem = r` and the bit is
//! 0. Because `rem < d < 2³²` before the shift, `r < 2³³`: 33 bits suffice
//! (in the overflow case `r` is truncated to 33 bits, identically in the HDL).
//!
//! A `start` while busy restarts the division with the new operands.
//! Synchronous reset clears every register (`busy = done = 0`).

// ---------------------------------------------------------------------------
// Ports
// ---------------------------------------------------------------------------

/// Cycles from the `start` cycle to the `done` cycle.
pub const DIV_LATENCY: u32 = 33;

const MASK33: u64 = (1u64 << 33) - 1;

use crate::event::{check_skip, NEVER};

/// Divider inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DividerIn {
    /// Synchronous reset.
    pub rst: bool,
    /// Latch `dividend`/`divisor` and begin a division.
    pub start: bool,
    /// 64-bit unsigned dividend.
    pub dividend: u64,
    /// 32-bit unsigned divisor.
    pub divisor: u32,
}

/// Divider outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DividerOut {
    /// A division is in progress.
    pub busy: bool,
    /// One-cycle pulse: `quotient`/`overflow` are valid.
    pub done: bool,
    /// `⌊dividend / divisor⌋` (valid from `done` while `overflow` = 0).
    pub quotient: u32,
    /// The quotient does not fit 32 bits (or the divisor is 0).
    pub overflow: bool,
}

// ---------------------------------------------------------------------------
// Registers and cycle behaviour
// ---------------------------------------------------------------------------

/// Cycle model of the sequential divider (registers only).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Divider {
    rem: u64,
    lo: u32,
    dv: u32,
    quot: u32,
    count: u8,
    busy: bool,
    done: bool,
    ovf: bool,
}

impl Divider {
    /// Power-up state: every register 0.
    pub fn new() -> Divider {
        Divider::default()
    }

    /// Outputs during the current cycle (registers only).
    #[inline]
    pub fn outputs(&self) -> DividerOut {
        DividerOut {
            busy: self.busy,
            done: self.done,
            quotient: self.quot,
            overflow: self.ovf,
        }
    }

    /// The overflow rule on the latched operands: `N >> 32 >= d` (`rem`
    /// holds `N >> 32` until the first iteration).
    #[inline]
    fn first_overflow(&self) -> bool {
        self.rem >= u64::from(self.dv)
    }

    /// One restoring iteration (a busy cycle).
    #[inline]
    fn iterate(&mut self) {
        let r = ((self.rem << 1) | (self.lo >> 31) as u64) & MASK33;
        let ge = r >= self.dv as u64;
        self.rem = if ge { r - self.dv as u64 } else { r };
        self.quot = (self.quot << 1) | ge as u32;
        self.lo <<= 1;
    }

    // -- fast-forward (crate::event) ----------------------------------------

    /// Cycles (from this one) with `busy` and `done` unchanged
    /// ([`crate::event`]); while busy, `quotient` and `overflow` are exempt
    /// (the partial quotient, and the overflow decided in the first busy
    /// cycle: nothing may use them before `done`). Busy with
    /// `count` iterations done: `32 − count` (the remaining steps); 1 on
    /// `start`, in reset and in the `done` cycle; idle: [`NEVER`].
    pub fn next_event(&self, i: &DividerIn) -> u64 {
        if i.rst || i.start || self.done {
            1
        } else if self.busy {
            32 - u64::from(self.count)
        } else {
            NEVER
        }
    }

    /// `n` cycles with `i` held, `n < next_event(i)` ([`crate::event`]).
    pub fn skip(&mut self, i: &DividerIn, n: u64) {
        check_skip(n, self.next_event(i));
        self.jump(n);
    }

    /// [`skip`](Self::skip) without the check: `n` bare iterations while
    /// busy (no strobes, no state machine; `n` < 32 − `count`), nothing
    /// when idle.
    ///
    /// Without overflow `rem < d` holds before every iteration, so an
    /// iteration is one step of long division and `k` of them are one
    /// division (closed form):
    ///
    /// ```text
    ///  X = rem·2^k + (lo >> (32 − k))     the next k dividend bits brought down
    ///  rem' = X mod d,  quot' = quot·2^k + ⌊X/d⌋ (mod 2³²),  lo' = lo·2^k
    /// ```
    ///
    /// With overflow (the 33-bit truncation matters) it iterates.
    pub(crate) fn jump(&mut self, n: u64) {
        if !self.busy || n == 0 {
            return;
        }
        debug_assert!(n < 32, "a busy divider has fewer than 32 iterations left");
        if self.count == 0 {
            self.ovf = self.first_overflow();
        }
        let k = n as u32;
        if !self.ovf && self.rem < u64::from(self.dv) {
            let d = u64::from(self.dv);
            let x = (self.rem << k) | (u64::from(self.lo) >> (32 - k));
            self.rem = x % d;
            self.quot = (self.quot << k) | (x / d) as u32;
            self.lo <<= k;
        } else {
            for _ in 0..n {
                self.iterate();
            }
        }
        self.count += k as u8;
    }

    /// Outputs during this cycle, then one rising clock edge.
    #[inline]
    pub fn step(&mut self, i: &DividerIn) -> DividerOut {
        let out = self.outputs();
        if i.rst {
            *self = Divider::default();
        } else if i.start {
            let hi = i.dividend >> 32;
            self.rem = hi;
            self.lo = i.dividend as u32;
            self.dv = i.divisor;
            self.quot = 0;
            self.count = 0;
            self.busy = true;
            self.done = false;
            self.ovf = false;
        } else if self.busy {
            if self.count == 0 {
                self.ovf = self.first_overflow();
            }
            self.iterate();
            if self.count == 31 {
                self.busy = false;
                self.done = true;
                self.count = 0;
            } else {
                self.count += 1;
            }
        } else {
            self.done = false;
        }
        out
    }

    /// Remainder register (33 bits), for traces.
    pub fn remainder(&self) -> u64 {
        self.rem
    }

    /// Iteration counter (0..=31), for traces.
    pub fn count(&self) -> u8 {
        self.count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// From every cycle of a division (and the idle cycles around it),
    /// `skip` equals stepping, `next_event` is the cycle `done` rises, and
    /// the quotient is ⌊N/d⌋ (exact integer division, the ground truth).
    #[test]
    fn skip_matches_stepping_through_a_division() {
        let (num, den) = (0x0000_1234_5678_9ABCu64, 0x0003_0F0Fu32);
        let mut d = Divider::new();
        d.step(&DividerIn {
            rst: true,
            ..Default::default()
        });
        let idle = DividerIn::default();
        assert_eq!(d.next_event(&idle), NEVER);
        d.step(&DividerIn {
            start: true,
            dividend: num,
            divisor: den,
            ..Default::default()
        });
        for c in 0..40u64 {
            let e = d.next_event(&idle);
            let mut r = d.clone();
            let first_done = (0..40u64).find(|_| r.step(&idle).done);
            if c < 32 {
                assert_eq!(e, 32 - c, "cycle {c} of the division");
                assert_eq!(first_done, Some(e));
            }
            for m in 0..e.min(40) {
                let mut a = d.clone();
                a.skip(&idle, m);
                let mut b = d.clone();
                for _ in 0..m {
                    b.step(&idle);
                }
                assert_eq!(a, b, "cycle {c}, skip {m}");
            }
            let o = d.step(&idle);
            if o.done {
                assert_eq!(u64::from(o.quotient), num / u64::from(den));
                assert!(!o.overflow);
            }
        }
        assert_eq!(d.next_event(&idle), NEVER);
    }
}
