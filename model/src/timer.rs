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
//! Timing (issue 3): `capture` is a register (`cap`) computed one cycle
//! ahead, `cap ← !rst & !cap & (count == S−2)`, so that the wide-fanout
//! capture strobe comes straight from a flip-flop; it equals
//! `count == S−1` in every cycle (both are 0 at power-up).

use crate::sampler::{check_sample_div, SamplerParamError};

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
#[derive(Clone, Debug)]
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
}
