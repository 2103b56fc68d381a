//! Direct cycle driver for rust-hdl `LogicBlock`s.
//!
//! rust-hdl's threaded `Simulation` is far too slow for long equivalence runs,
//! so tests drive a block's signals directly:
//!
//! ```text
//!        set inputs        read outputs        rising edge
//!   clk ____|‾‾‾‾‾‾‾‾‾‾|______________________|‾‾‾‾‾‾‾‾‾‾
//!           ^ step(): set → clock low, settle → read → clock high, settle
//! ```
//!
//! [`Harness::step`] has exactly the semantics of the model's
//! `step(&mut self, &In) -> Out`: what `read` sees are the outputs during the
//! cycle, before the edge that advances the registers.

use rust_hdl::prelude::*;

/// A block whose clock input the harness can toggle.
pub trait Clocked {
    /// The block's `clock` input.
    fn clock_mut(&mut self) -> &mut Signal<In, Clock>;
}

/// Maximum delta cycles allowed for the combinational logic to settle.
const SETTLE_ITERS: usize = 1000;

/// Drives a rust-hdl block one clock cycle at a time.
pub struct Harness<B: Block + Clocked> {
    /// The block under test; read outputs with `h.uut.port.val()`.
    pub uut: B,
    cycles: u64,
}

impl<B: Block + Clocked> Harness<B> {
    /// Wraps and connects `uut`; every register is at its power-up value (0).
    pub fn new(mut uut: B) -> Self {
        uut.connect_all();
        let mut h = Harness { uut, cycles: 0 };
        h.uut.clock_mut().next = Clock::from(false);
        h.settle();
        h
    }

    /// Cycles stepped so far.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    fn settle(&mut self) {
        assert!(
            simulate(&mut self.uut, SETTLE_ITERS),
            "rust-hdl block failed to settle (combinational loop?)"
        );
    }

    /// One clock cycle: `set` writes the inputs' `.next`, the combinational
    /// logic settles with the clock low, `read` samples the outputs, then the
    /// rising edge advances the registers. Returns what `read` returned.
    pub fn step<R>(&mut self, set: impl FnOnce(&mut B), read: impl FnOnce(&B) -> R) -> R {
        set(&mut self.uut);
        self.uut.clock_mut().next = Clock::from(false);
        self.settle();
        let r = read(&self.uut);
        self.uut.clock_mut().next = Clock::from(true);
        self.settle();
        self.cycles += 1;
        r
    }
}
