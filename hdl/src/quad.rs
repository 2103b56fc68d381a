//! `QuadDecoder` (rust-hdl): ×4 quadrature decoder with illegal-transition
//! and overspeed detection, the twin of [`jcservo_model::quad::QuadDecoder`].
//!
//! ```text
//!   state index g(a,b): 00→0, 10→1, 11→2, 01→3   (SPEC: 00 → 10 → 11 → 01 = +1)
//!   (g(new) − g(prev)) mod 4 = 1: up   3: dn   2: qerr   0: nothing
//! ```
//!
//! Outputs are combinational (same cycle as the level change) and 0 while
//! `rst` is high. OVERSPEED rule: a level change whose previous change since
//! reset was fewer than OC (the input `oc`, 1..=31: the core's
//! ENC_CONFIG.FILTER + 2) cycles earlier.
//! Registers: `prev ← (a,b)` on every edge (also in reset: the starting
//! state is the present level); `since ← OC` in reset, `← 1` on a change,
//! else `← min(since + 1, OC)`. See the model's module docs.

use jcservo_model::config::ConfigError;
use jcservo_model::quad::OVERSPEED_CYCLES_MAX;
use rust_hdl::prelude::*;

use crate::harness::Clocked;

/// ×4 quadrature decoder.
#[derive(LogicBlock)]
pub struct QuadDecoder {
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous active-high reset.
    pub rst: Signal<In, Bit>,
    /// Filtered channel A.
    pub a: Signal<In, Bit>,
    /// Filtered channel B.
    pub b: Signal<In, Bit>,
    /// OC, the overspeed threshold of this cycle.
    pub oc: Signal<In, Bits<5>>,
    /// One-cycle pulse: a +1 step.
    pub up: Signal<Out, Bit>,
    /// One-cycle pulse: a −1 step.
    pub dn: Signal<Out, Bit>,
    /// One-cycle pulse: an illegal transition (not counted).
    pub qerr: Signal<Out, Bit>,
    /// One-cycle pulse: a change closer than `overspeed_cycles` to the last.
    pub overspeed: Signal<Out, Bit>,
    // -- registers --
    /// Channel A of the previous cycle (loaded also in reset).
    prev_a: DFF<Bit>,
    /// Channel B of the previous cycle (loaded also in reset).
    prev_b: DFF<Bit>,
    /// Cycles since the last level change, saturating at OC (OC in reset).
    since: DFF<Bits<5>>,
    // -- combinational locals --
    /// Channel A changed this cycle (`a` ≠ `prev_a`).
    ca: Signal<Local, Bit>,
    /// Channel B changed this cycle (`b` ≠ `prev_b`).
    cb: Signal<Local, Bit>,
    /// Not in reset: the outputs may pulse.
    run: Signal<Local, Bit>,
    /// A or B (or both) changed this cycle.
    any: Signal<Local, Bit>,
    /// A level change out of reset (restarts `since`).
    change: Signal<Local, Bit>,
    /// Exactly one channel changed this cycle.
    one: Signal<Local, Bit>,
    /// A legal single-channel step out of reset (an `up` or `dn`).
    single: Signal<Local, Bit>,
    /// The new levels differ (`a` ≠ `b`).
    ab: Signal<Local, Bit>,
    /// Step direction is +1: A changed with `a` ≠ `b`, or B changed with `a` = `b`.
    fwd: Signal<Local, Bit>,
    /// `since` < OC: a change now would be an OVERSPEED.
    slow: Signal<Local, Bit>,
}

impl QuadDecoder {
    /// A decoder raising OVERSPEED for changes closer than OC cycles (the
    /// input `oc`); `overspeed_cycles` (1..=31) is checked as the OC it will
    /// be driven with.
    pub fn new(overspeed_cycles: u32) -> Result<QuadDecoder, ConfigError> {
        if !(1..=OVERSPEED_CYCLES_MAX).contains(&overspeed_cycles) {
            return Err(ConfigError::OutOfRange {
                param: "overspeed_cycles",
                allowed: format!("in 1..={OVERSPEED_CYCLES_MAX}"),
                got: overspeed_cycles.to_string(),
            });
        }
        Ok(QuadDecoder {
            clock: Default::default(),
            rst: Default::default(),
            a: Default::default(),
            b: Default::default(),
            up: Default::default(),
            dn: Default::default(),
            qerr: Default::default(),
            overspeed: Default::default(),
            oc: Default::default(),
            prev_a: Default::default(),
            prev_b: Default::default(),
            since: Default::default(),
            ca: Default::default(),
            cb: Default::default(),
            run: Default::default(),
            any: Default::default(),
            change: Default::default(),
            one: Default::default(),
            single: Default::default(),
            ab: Default::default(),
            fwd: Default::default(),
            slow: Default::default(),
        })
    }
}

impl Logic for QuadDecoder {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, prev_a, prev_b, since);
        // ---- decode ----
        self.ca.next = self.a.val() ^ self.prev_a.q.val();
        self.cb.next = self.b.val() ^ self.prev_b.q.val();
        self.run.next = !self.rst.val();
        self.any.next = self.ca.val() | self.cb.val();
        self.change.next = self.run.val() & self.any.val();
        self.one.next = self.ca.val() ^ self.cb.val();
        self.single.next = self.run.val() & self.one.val();
        // one channel changed: +1 iff (A changed and a != b) or (B changed and a == b)
        self.ab.next = self.a.val() ^ self.b.val();
        self.fwd.next = self.ca.val() == self.ab.val();
        self.slow.next = self.since.q.val() < self.oc.val();
        // ---- outputs ----
        self.up.next = self.single.val() & self.fwd.val();
        self.dn.next = self.single.val() & !self.fwd.val();
        self.qerr.next = self.run.val() & self.ca.val() & self.cb.val();
        self.overspeed.next = self.change.val() & self.slow.val();
        // ---- registers ----
        self.prev_a.d.next = self.a.val();
        self.prev_b.d.next = self.b.val();
        if self.rst.val() {
            self.since.d.next = self.oc.val();
        } else if self.change.val() {
            self.since.d.next = 1.into();
        } else if self.slow.val() {
            self.since.d.next = self.since.q.val() + 1;
        }
    }
}

impl Clocked for QuadDecoder {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}
