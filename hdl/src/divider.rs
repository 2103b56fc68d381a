//! Sequential restoring divider (64-bit / 32-bit → 32-bit quotient), the
//! rust-hdl twin of [`jcservo_model::divider`] — same ports, same cycle
//! behaviour; see the model's module docs for the timeline and exact rule.
//!
//! ```text
//! start ─┐  rem (33) ◄─ dividend[63:32]      each busy cycle:
//!        │  lo  (32) ◄─ dividend[31:0]        r = rem<<1 | lo[31]
//!        │  dv  (32) ◄─ divisor               r ≥ dv ? (rem = r−dv, q = q<<1|1)
//!        └─ ovf ◄─ rem ≥ dv (first busy cycle)       : (rem = r,    q = q<<1)
//! ```
//!
//! # Timing structure (equivalent to the model's registers)
//!
//! The model's `rem` and `quot` are not registers here; the selection
//! `ge ? r − dv : r` is deferred to the start of the next cycle, so that the
//! borrow of `r − dv` ends in a flip-flop instead of fanning out to 33
//! multiplexers in the same cycle:
//!
//! ```text
//!            ┌──────────── rp (33): r of the last step ───────────┐
//!   ge ──────┤ rem = ge ? {dhi, dlo} : rp   (= the model's rem)   │
//!            └─► r = rem<<1 | lo[31] ─► r − dv (carry-select) ─► dlo, dhi, ge (registers)
//!   quotient = {quot[30:0], ge}          (= the model's quot, wiring only)
//! ```
//!
//! `r − dv` is a carry-select subtractor: the low 16 bits once, the high 17
//! bits with and without the low borrow, selected by it before `dhi` is
//! registered; the final borrow is `r < dv`, so `ge` = no borrow. After
//! `start` (and reset) `ge = 0` and `rp` holds `N >> 32` (0), so `rem` and
//! `quotient` equal the model's in every cycle. The overflow test
//! `N >> 32 >= d` is made in the first busy cycle from the latched `rp`
//! (= `N >> 32` there) and `dv`, split into 16-bit halves
//! (`hi_h > d_h | hi_h == d_h & hi_l >= d_l`): no carry chain above 17 bits,
//! and none from the divider's inputs.

use rust_hdl::prelude::*;

use crate::harness::Clocked;

/// Sequential divider; `done` 33 cycles after `start`.
#[derive(LogicBlock)]
pub struct Divider {
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous reset.
    pub rst: Signal<In, Bit>,
    /// Latch the operands and begin.
    pub start: Signal<In, Bit>,
    /// Dividend.
    pub dividend: Signal<In, Bits<64>>,
    /// Divisor.
    pub divisor: Signal<In, Bits<32>>,
    /// Division in progress.
    pub busy: Signal<Out, Bit>,
    /// One-cycle pulse: result valid.
    pub done: Signal<Out, Bit>,
    /// Quotient.
    pub quotient: Signal<Out, Bits<32>>,
    /// Quotient does not fit 32 bits, or divisor 0.
    pub overflow: Signal<Out, Bit>,
    /// Partial remainder `r` of the last step, before the deferred `ge` selection.
    ///
    /// Holds `dividend[63:32]` after `start`.
    rp: DFF<Bits<33>>,
    /// Low 16 bits of the last step's `r − dv` (selected as the remainder when `ge`).
    dlo: DFF<Bits<16>>,
    /// High 17 bits of the last step's `r − dv` (low borrow already selected).
    dhi: DFF<Bits<17>>,
    /// The last step had `r ≥ dv`: its quotient bit, and selects `r − dv` as remainder.
    ge: DFF<Bit>,
    /// Dividend bits not yet shifted in; its bit 31 enters the remainder each step.
    lo: DFF<Bits<32>>,
    /// Divisor latched at `start`.
    dv: DFF<Bits<32>>,
    /// Quotient bits of the steps before the last (the quotient is {`quot[30:0]`, `ge`}).
    quot: DFF<Bits<32>>,
    /// Step counter of the busy phase, 0..=31.
    count: DFF<Bits<5>>,
    /// Division in progress (the `busy` output).
    busy_r: DFF<Bit>,
    /// Result valid pulse (the `done` output), one cycle after the 32nd step.
    done_r: DFF<Bit>,
    /// Quotient overflow or divisor 0, tested in the first busy cycle (`overflow`).
    ovf: DFF<Bit>,
    /// High 32 bits of the dividend input (`dividend[63:32]`), loaded into `rp` at `start`.
    hi: Signal<Local, Bits<32>>,
    /// The model's remainder: {`dhi`, `dlo`} when `ge`, else `rp`.
    rem: Signal<Local, Bits<33>>,
    /// `rem` shifted left by one.
    rem_sh: Signal<Local, Bits<33>>,
    /// This step's trial value: `rem << 1 | lo[31]` (33 bits).
    r: Signal<Local, Bits<33>>,
    /// The divisor widened to 33 bits.
    dv33: Signal<Local, Bits<33>>,
    /// `quot` shifted left by one.
    quot_sh: Signal<Local, Bits<32>>,
    /// The present quotient {`quot[30:0]`, `ge`} (the `quotient` output).
    q_now: Signal<Local, Bits<32>>,
    /// Low 16 bits of `r − dv`; bit 16 is the borrow into the high half.
    lo_d: Signal<Local, Bits<17>>,
    /// High 17 bits of `r − dv` without a low borrow; bit 17 is the final borrow.
    hi0: Signal<Local, Bits<18>>,
    /// High 17 bits of `r − dv` with a low borrow (r + !dv); bit 17 is the final borrow.
    hi1: Signal<Local, Bits<18>>,
    /// High half of `r − dv`: `hi1` if the low half borrowed, else `hi0`.
    hi_d: Signal<Local, Bits<18>>,
    /// The last step's difference {`dhi`, `dlo`} (33 bits).
    d_cat: Signal<Local, Bits<33>>,
    /// Overflow test: `rp[31:16]` > `dv[31:16]`.
    o_hgt: Signal<Local, Bit>,
    /// Overflow test: `rp[31:16]` = `dv[31:16]`.
    o_heq: Signal<Local, Bit>,
    /// Overflow test: `rp[15:0]` ≥ `dv[15:0]`.
    o_lge: Signal<Local, Bit>,
}

impl Divider {
    /// Power-up: every register 0.
    pub fn new() -> Divider {
        Divider {
            clock: Default::default(),
            rst: Default::default(),
            start: Default::default(),
            dividend: Default::default(),
            divisor: Default::default(),
            busy: Default::default(),
            done: Default::default(),
            quotient: Default::default(),
            overflow: Default::default(),
            rp: Default::default(),
            dlo: Default::default(),
            dhi: Default::default(),
            ge: Default::default(),
            lo: Default::default(),
            dv: Default::default(),
            quot: Default::default(),
            count: Default::default(),
            busy_r: Default::default(),
            done_r: Default::default(),
            ovf: Default::default(),
            hi: Default::default(),
            rem: Default::default(),
            rem_sh: Default::default(),
            r: Default::default(),
            dv33: Default::default(),
            quot_sh: Default::default(),
            q_now: Default::default(),
            lo_d: Default::default(),
            hi0: Default::default(),
            hi1: Default::default(),
            hi_d: Default::default(),
            d_cat: Default::default(),
            o_hgt: Default::default(),
            o_heq: Default::default(),
            o_lge: Default::default(),
        }
    }
}

impl Default for Divider {
    fn default() -> Self {
        Divider::new()
    }
}

impl Logic for Divider {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, rp, dlo, dhi, ge, lo, dv, quot, count, busy_r, done_r, ovf);
        // --- outputs: the model's quot is {quot[30:0], ge} ---
        self.busy.next = self.busy_r.q.val();
        self.done.next = self.done_r.q.val();
        self.quot_sh.next = self.quot.q.val() << 1;
        if self.ge.q.val() {
            self.q_now.next = self.quot_sh.val() | 1;
        } else {
            self.q_now.next = self.quot_sh.val();
        }
        self.quotient.next = self.q_now.val();
        self.overflow.next = self.ovf.q.val();
        // --- the model's rem: the last step's selection, deferred ---
        self.d_cat.next =
            (bit_cast::<33, 17>(self.dhi.q.val()) << 16) | bit_cast::<33, 16>(self.dlo.q.val());
        if self.ge.q.val() {
            self.rem.next = self.d_cat.val();
        } else {
            self.rem.next = self.rp.q.val();
        }
        // --- one restoring step ---
        self.hi.next = self.dividend.val().get_bits::<32>(32);
        self.rem_sh.next = self.rem.val() << 1;
        self.r.next = self.rem_sh.val() | bit_cast::<33, 1>(self.lo.q.val().get_bits::<1>(31));
        self.dv33.next = bit_cast::<33, 32>(self.dv.q.val());
        // r − dv as a carry-select subtractor (short carry chains): the low
        // 16 bits once, the high 17 bits with and without the low borrow;
        // the final borrow is the comparison r < dv
        self.lo_d.next = bit_cast::<17, 16>(self.r.val().get_bits::<16>(0))
            - bit_cast::<17, 16>(self.dv33.val().get_bits::<16>(0));
        self.hi0.next = bit_cast::<18, 17>(self.r.val().get_bits::<17>(16))
            - bit_cast::<18, 17>(self.dv33.val().get_bits::<17>(16));
        self.hi1.next = bit_cast::<18, 17>(self.r.val().get_bits::<17>(16))
            + !bit_cast::<18, 17>(self.dv33.val().get_bits::<17>(16));
        if self.lo_d.val().get_bit(16) {
            self.hi_d.next = self.hi1.val();
        } else {
            self.hi_d.next = self.hi0.val();
        }
        // --- overflow test in the first busy cycle (rp = N >> 32 there), from
        // the latched operands, in 16-bit halves ---
        self.o_hgt.next = self.rp.q.val().get_bits::<16>(16) > self.dv.q.val().get_bits::<16>(16);
        self.o_heq.next = self.rp.q.val().get_bits::<16>(16) == self.dv.q.val().get_bits::<16>(16);
        self.o_lge.next = self.rp.q.val().get_bits::<16>(0) >= self.dv.q.val().get_bits::<16>(0);
        // --- registers ---
        if self.rst.val() {
            self.rp.d.next = 0.into();
            self.dlo.d.next = 0.into();
            self.dhi.d.next = 0.into();
            self.ge.d.next = false;
            self.lo.d.next = 0.into();
            self.dv.d.next = 0.into();
            self.quot.d.next = 0.into();
            self.count.d.next = 0.into();
            self.busy_r.d.next = false;
            self.done_r.d.next = false;
            self.ovf.d.next = false;
        } else if self.start.val() {
            self.rp.d.next = bit_cast::<33, 32>(self.hi.val());
            self.ge.d.next = false;
            self.lo.d.next = self.dividend.val().get_bits::<32>(0);
            self.dv.d.next = self.divisor.val();
            self.quot.d.next = 0.into();
            self.count.d.next = 0.into();
            self.busy_r.d.next = true;
            self.done_r.d.next = false;
            self.ovf.d.next = false;
        } else if self.busy_r.q.val() {
            if self.count.q.val() == 0 {
                self.ovf.d.next = self.o_hgt.val() | (self.o_heq.val() & self.o_lge.val());
            }
            self.rp.d.next = self.r.val();
            self.dlo.d.next = self.lo_d.val().get_bits::<16>(0);
            self.dhi.d.next = self.hi_d.val().get_bits::<17>(0);
            self.ge.d.next = !self.hi_d.val().get_bit(17);
            self.quot.d.next = self.q_now.val();
            self.lo.d.next = self.lo.q.val() << 1;
            if self.count.q.val() == 31 {
                self.busy_r.d.next = false;
                self.done_r.d.next = true;
                self.count.d.next = 0.into();
            } else {
                self.count.d.next = self.count.q.val() + 1;
            }
        } else {
            self.done_r.d.next = false;
        }
    }
}

impl Clocked for Divider {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}
