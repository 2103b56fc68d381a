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
//!   * `s2 ≠ yr` and `cnt = max(N,1) − 1`: `yr ← s2`, `cnt ← 0` (the
//!     synchronised level has differed from `yr` for N consecutive cycles);
//!   * `s2 ≠ yr` otherwise: `cnt ← cnt + 1`.
//!
//! Output: `y = s2` when N = 0 (the filter is bypassed: y follows the
//! synchroniser), else `y = yr`.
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
        })
    }

    /// The filter length N.
    pub fn filter_len(&self) -> u8 {
        self.n
    }

    /// Output during this cycle, then one rising clock edge.
    #[inline]
    pub fn step(&mut self, i: &EncFilterIn) -> EncFilterOut {
        let out = EncFilterOut {
            y: if self.n == 0 { self.s2 } else { self.yr },
        };
        if i.rst {
            self.s1 = false;
            self.s2 = false;
            self.yr = false;
            self.cnt = 0;
        } else {
            let last = self.n.max(1) - 1;
            if self.s2 == self.yr {
                self.cnt = 0;
            } else if self.cnt == last {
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

    #[test]
    fn filter_len_out_of_range_is_rejected() {
        let e = EncFilter::new(16).unwrap_err();
        assert_eq!(e.to_string(), "filter_len must be in 0..=15, got 16");
        assert!(EncFilter::new(15).is_ok());
    }
}
