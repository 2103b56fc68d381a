//! `EncFilter`: per-channel 2-flip-flop synchroniser and glitch filter.
//!
//! One encoder channel (A or B) enters the core asynchronously. It is first
//! sampled by two flip-flops (`s1`, `s2`: the synchroniser), then a counter
//! filter decides the filtered level `y`:
//!
//! ```text
//!   x ──▶[s1]──▶[s2]──┬──────────────────────────┐
//!                     │                          │ N = 0 (bypass)
//!                     └─▶ cnt: cycles s2 ≠ yr ──▶[yr]──┴──▶ y
//! ```
//!
//! # Exact rule (N = `filter_len`, 0..=15)
//!
//! On every rising edge of `clk`:
//!
//! * `rst = 1`: `s1, s2, yr, cnt ← 0` (every register takes its reset value;
//!   the input is ignored while `rst` is high).
//! * otherwise `s1 ← x`, `s2 ← s1`, and
//!   * `s2 = yr`: `cnt ← 0`;
//!   * `s2 ≠ yr` and `cnt ≥ max(N,1) − 1`: `yr ← s2`, `cnt ← 0` (the
//!     synchronised level has differed from `yr` for N consecutive cycles;
//!     `≥` so that a count begun under a longer N ends at once when N is
//!     shortened);
//!   * `s2 ≠ yr` otherwise: `cnt ← cnt + 1`.
//!
//! Output: `y = s2` when the bypass register `byp` is set, else `y = yr`;
//! `byp ← (N = 0)` on every edge (also in reset), so with a constant N it
//! is "`y = s2` when N = 0 (the filter is bypassed: y follows the
//! synchroniser)" from the first edge on (at power-up `s2 = yr = 0`).
//!
//! N may change at run time ([`EncFilter::set_filter_len`], the core's
//! ENC_CONFIG.FILTER, SPEC §2.2): each edge uses the N of its cycle, and
//! the output select follows one edge later (`byp`), so `y` of the next
//! cycle is always known one edge ahead (the rust-hdl encoder decodes from
//! it). A change of N never makes `y` glitch: `yr` tracks `s2` one cycle
//! late under N = 0 too, so leaving the bypass shows the level `y` had.
//!
//! # Latency
//!
//! A change of `x` present in cycle k (i.e. sampled by the edge that ends
//! cycle k) that then stays for at least N cycles appears on `y` in cycle
//! **k + N + 2** (2 synchroniser cycles + N filter cycles), for every N
//! including 0. A pulse of the other level shorter than N cycles is never
//! seen on `y` (any cycle with `s2 = yr` restarts the count).
//!
//! ```text
//!  N = 3     cycle  k   k+1 k+2 k+3 k+4 k+5
//!  x         ___/‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾
//!  s1        _______/‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾
//!  s2        ___________/‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾
//!  cnt         0   0   0 | 1 | 2 | 0   0
//!  y         _______________________/‾‾‾‾‾   (cycle k+5 = k + N + 2)
//! ```

use crate::config::ConfigError;
use crate::event::{check_skip, NEVER};

// ---------------------------------------------------------------------------
// Ports
// ---------------------------------------------------------------------------

/// Inputs of [`EncFilter`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EncFilterIn {
    /// Synchronous active-high reset.
    pub rst: bool,
    /// Raw (asynchronous) channel level.
    pub x: bool,
}

/// Outputs of [`EncFilter`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EncFilterOut {
    /// Filtered level.
    pub y: bool,
}

// ---------------------------------------------------------------------------
// Block
// ---------------------------------------------------------------------------

/// Largest accepted `filter_len`.
pub const FILTER_LEN_MAX: u8 = 15;

/// Synchroniser + glitch filter for one encoder channel (see module docs).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EncFilter {
    n: u8,
    s1: bool,
    s2: bool,
    yr: bool,
    cnt: u8,
    /// Output select: `y = s2` (N was 0 in the last cycle).
    byp: bool,
}

impl EncFilter {
    /// A filter of length `filter_len` (0..=15) at power-up (all registers 0).
    pub fn new(filter_len: u8) -> Result<EncFilter, ConfigError> {
        if filter_len > FILTER_LEN_MAX {
            return Err(ConfigError::OutOfRange {
                param: "filter_len",
                allowed: format!("in 0..={FILTER_LEN_MAX}"),
                got: filter_len.to_string(),
            });
        }
        Ok(EncFilter {
            n: filter_len,
            s1: false,
            s2: false,
            yr: false,
            cnt: 0,
            byp: false,
        })
    }

    /// The filter length N.
    pub fn filter_len(&self) -> u8 {
        self.n
    }

    /// Sets the filter length N (0..=15; the upper bits of `n` are
    /// ignored, as on the 4-bit wires) for the following edges.
    pub fn set_filter_len(&mut self, n: u8) {
        self.n = n & FILTER_LEN_MAX;
    }

    /// A copy with filter length `n` ([`set_filter_len`](Self::set_filter_len)).
    pub(crate) fn with_len(&self, n: u8) -> EncFilter {
        let mut f = self.clone();
        f.set_filter_len(n);
        f
    }

    /// Output during this cycle, then one rising clock edge.
    #[inline]
    pub fn step(&mut self, i: &EncFilterIn) -> EncFilterOut {
        let out = EncFilterOut { y: self.y() };
        self.byp = self.n == 0;
        if i.rst {
            self.s1 = false;
            self.s2 = false;
            self.yr = false;
            self.cnt = 0;
        } else {
            let last = self.n.max(1) - 1;
            if self.s2 == self.yr {
                self.cnt = 0;
            } else if self.cnt >= last {
                self.yr = self.s2;
                self.cnt = 0;
            } else {
                self.cnt += 1;
            }
            self.s2 = self.s1;
            self.s1 = i.x;
        }
        out
    }

    // -- fast-forward (crate::event) ----------------------------------------

    /// At rest for input `x`: a fixed point of [`step`](Self::step).
    #[inline]
    fn settled(&self, x: bool) -> bool {
        self.s1 == x && self.s2 == x && self.yr == x && self.cnt == 0 && self.byp == (self.n == 0)
    }

    /// The output this cycle.
    pub(crate) fn y(&self) -> bool {
        if self.byp {
            self.s2
        } else {
            self.yr
        }
    }

    /// Cycles (from this one) during which `y` keeps its present value with
    /// `i` held ([`crate::event`]). At rest ([`NEVER`]) once `s1 = s2 = yr =
    /// x` and `cnt = 0`; otherwise found by stepping a copy, at most
    /// N + 3 cycles (2 synchroniser + N count + 1 to clear `cnt`).
    #[inline]
    pub fn next_event(&self, i: &EncFilterIn) -> u64 {
        if i.rst {
            return 1;
        }
        if self.settled(i.x) {
            return NEVER;
        }
        self.next_change(i)
    }

    /// [`next_event`](Self::next_event) of a filter not at rest, by
    /// stepping a copy (the at-rest answer stays inline at the caller).
    #[inline(never)]
    fn next_change(&self, i: &EncFilterIn) -> u64 {
        let y0 = self.y();
        let mut f = self.clone();
        let mut k = 0;
        loop {
            f.step(i);
            k += 1;
            if f.y() != y0 {
                return k;
            }
            if f.settled(i.x) {
                return NEVER;
            }
        }
    }

    /// `n` cycles with `i` held, `n < next_event(i)` ([`crate::event`]).
    pub fn skip(&mut self, i: &EncFilterIn, n: u64) {
        check_skip(n, self.next_event(i));
        self.jump(i, n);
    }

    /// [`skip`](Self::skip) without the check: steps until at rest (at most
    /// N + 3 cycles), then nothing changes — exact for every `n`.
    #[inline]
    pub(crate) fn jump(&mut self, i: &EncFilterIn, n: u64) {
        if n != 0 && !self.settled(i.x) {
            self.jump_moving(i, n);
        }
    }

    /// [`jump`](Self::jump) of a filter not at rest (the at-rest case
    /// stays inline at the caller).
    #[inline(never)]
    fn jump_moving(&mut self, i: &EncFilterIn, n: u64) {
        let mut left = n;
        while left != 0 && !self.settled(i.x) {
            self.step(i);
            left -= 1;
        }
    }

    // -- internal state for traces ------------------------------------------

    /// First synchroniser flip-flop.
    pub fn s1(&self) -> bool {
        self.s1
    }
    /// Second synchroniser flip-flop (the synchronised level).
    pub fn s2(&self) -> bool {
        self.s2
    }
    /// Filter register (the output unless N = 0).
    pub fn yr(&self) -> bool {
        self.yr
    }
    /// Stability counter.
    pub fn cnt(&self) -> u8 {
        self.cnt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against stepping: from every reachable state (random x sequences),
    /// for both levels held, `next_event` is exactly the first output change
    /// (or none within 40 cycles) and `skip(n)` equals n steps for every
    /// admissible n.
    #[test]
    fn next_event_and_skip_agree_with_stepping() {
        let mut rng = fastrand::Rng::with_seed(0x9E37_79B9_7F4A_7C15);
        for n in [0u8, 1, 3, 15] {
            let mut f = EncFilter::new(n).unwrap();
            f.step(&EncFilterIn {
                rst: true,
                x: false,
            });
            for _ in 0..400 {
                let x = rng.bool();
                f.step(&EncFilterIn { rst: false, x });
                for held in [false, true] {
                    let i = EncFilterIn {
                        rst: false,
                        x: held,
                    };
                    let e = f.next_event(&i);
                    let mut r = f.clone();
                    let y0 = r.step(&i).y;
                    let mut first = None;
                    for k in 1..40u64 {
                        if r.step(&i).y != y0 && first.is_none() {
                            first = Some(k);
                        }
                    }
                    match first {
                        Some(k) => assert_eq!(e, k, "N={n}"),
                        None => assert_eq!(e, NEVER, "N={n}"),
                    }
                    for m in 0..e.min(25) {
                        let mut a = f.clone();
                        a.skip(&i, m);
                        let mut b = f.clone();
                        for _ in 0..m {
                            b.step(&i);
                        }
                        assert_eq!(a, b, "N={n} m={m}");
                    }
                }
            }
        }
    }

    #[test]
    fn skip_past_the_next_event_is_rejected() {
        let mut f = EncFilter::new(3).unwrap();
        f.step(&EncFilterIn {
            rst: true,
            x: false,
        });
        let i = EncFilterIn {
            rst: false,
            x: true,
        };
        // the change of cycle 0 shows on y in cycle k + N + 2 = 5 (module docs)
        assert_eq!(f.next_event(&i), 5);
        let e = std::panic::catch_unwind(move || f.clone().skip(&i, 5)).unwrap_err();
        assert_eq!(
            e.downcast_ref::<String>().unwrap(),
            "skip: n must be below next_event = 5, got 5"
        );
    }

    #[test]
    fn filter_len_out_of_range_is_rejected() {
        let e = EncFilter::new(16).unwrap_err();
        assert_eq!(e.to_string(), "filter_len must be in 0..=15, got 16");
        assert!(EncFilter::new(15).is_ok());
    }
}
