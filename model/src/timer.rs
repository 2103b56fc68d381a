//! Sample timer: a one-cycle `capture` pulse every `sample_div` cycles.
//!
//! ```text
//! count    0   1   2  ...  S-2  S-1   0   1  ...  S-1   0
//! capture  ________________________|‾‾‾|_____________|‾‾‾|___
//!                                  ^ window k closes   ^ window k+1
//! ```
//!
//! Exact rule: `count` is 0 after reset and counts `0, 1, …, S−1, 0, …`
//! (S = `sample_div`); `capture = (count == S−1)`, a function of the
//! register only. The first capture is therefore the `S`-th cycle after the
//! reset cycle, and captures are exactly `S` cycles apart.
//!
//! Timing: `capture` is a register (`cap`) computed one cycle
//! ahead, `cap ← !rst & !cap & (count == S−2)`, so that the wide-fanout
//! capture strobe comes straight from a flip-flop; it equals
//! `count == S−1` in every cycle (both are 0 at power-up).

use crate::event::check_skip;
use crate::params::{check_sample_div, SamplerParamError};

// ---------------------------------------------------------------------------
// Ports
// ---------------------------------------------------------------------------

/// Timer inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SampleTimerIn {
    /// Synchronous reset.
    pub rst: bool,
}

/// Timer outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SampleTimerOut {
    /// One-cycle pulse closing a sample window.
    pub capture: bool,
}

// ---------------------------------------------------------------------------
// Registers and cycle behaviour
// ---------------------------------------------------------------------------

/// Cycle model of the sample timer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SampleTimer {
    last: u32,
    count: u32,
    cap: bool,
}

impl SampleTimer {
    /// `sample_div`: power of two in 64..=2²⁴. Power-up: count 0.
    pub fn new(sample_div: u32) -> Result<SampleTimer, SamplerParamError> {
        check_sample_div(sample_div)?;
        Ok(SampleTimer {
            last: sample_div - 1,
            count: 0,
            cap: false,
        })
    }

    /// Outputs during this cycle, then one rising clock edge.
    #[inline]
    pub fn step(&mut self, i: &SampleTimerIn) -> SampleTimerOut {
        let capture = self.cap;
        self.cap = !i.rst && !capture && self.count + 1 == self.last;
        self.count = if i.rst || capture { 0 } else { self.count + 1 };
        SampleTimerOut { capture }
    }

    /// The `capture` output this cycle will show (a function of the register).
    pub fn capture(&self) -> bool {
        self.cap
    }

    /// The counter register, for traces.
    pub fn count(&self) -> u32 {
        self.count
    }

    // -- fast-forward (crate::event) ----------------------------------------

    /// Cycles (from this one) with `capture` unchanged ([`crate::event`]):
    /// `S − 1 − count` cycles with `capture = 0` before the capture cycle;
    /// 1 in the capture cycle and in reset.
    pub fn next_event(&self, i: &SampleTimerIn) -> u64 {
        if i.rst || self.cap {
            1
        } else {
            u64::from(self.last - self.count)
        }
    }

    /// `n` cycles with `i` held, `n < next_event(i)` ([`crate::event`]).
    pub fn skip(&mut self, i: &SampleTimerIn, n: u64) {
        check_skip(n, self.next_event(i));
        self.jump(n);
    }

    /// [`skip`](Self::skip) without the check, closed form: `count ← count + n`.
    #[inline]
    pub(crate) fn jump(&mut self, n: u64) {
        self.count += n as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The capture is every S-th cycle after reset (module docs), so
    /// `next_event` from any cycle is the distance to the next one, and
    /// `skip` lands where stepping does.
    #[test]
    fn next_event_is_the_distance_to_the_capture_and_skip_matches_stepping() {
        let s = 64u32;
        let mut t = SampleTimer::new(s).unwrap();
        t.step(&SampleTimerIn { rst: true });
        let run = SampleTimerIn { rst: false };
        for c in 1..(3 * u64::from(s)) {
            // cycle c after the reset cycle; captures at c = k·S
            let expect = if c % u64::from(s) == 0 {
                1
            } else {
                u64::from(s) - c % u64::from(s)
            };
            assert_eq!(t.next_event(&run), expect, "cycle {c}");
            for m in 0..expect {
                let mut a = t.clone();
                a.skip(&run, m);
                let mut b = t.clone();
                for _ in 0..m {
                    assert!(!b.step(&run).capture);
                }
                assert_eq!(a, b);
            }
            assert_eq!(t.step(&run).capture, c % u64::from(s) == 0);
        }
        assert_eq!(t.next_event(&SampleTimerIn { rst: true }), 1);
    }
}
