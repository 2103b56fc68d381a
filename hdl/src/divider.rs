//! Sequential restoring divider (64-bit / 32-bit → 32-bit quotient), the
//! rust-hdl twin of [`jcservo_model::divider`] — same ports, same cycle
//! behaviour; see the model's module docs for the timeline and exact rule.
//!
//! ```text
//! start ─┐  rem (33) ◄─ dividend[63:32]      each busy cycle:
//!        │  lo  (32) ◄─ dividend[31:0]        r = rem<<1 | lo[31]
//!        │  dv  (32) ◄─ divisor               r ≥ dv ? (rem = r−dv, q = q<<1|1)
//!        └─ ovf ◄─ dividend[63:32] ≥ divisor          : (rem = r,    q = q<<1)
//! ```
//!
//! The step computes `r − dv` as a carry-select subtractor (low 16 bits;
//! high 17 bits with and without the low borrow, selected by it): no carry
//! chain is longer than 18 bits; the final borrow is `r < dv`.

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
    rem: DFF<Bits<33>>,
    lo: DFF<Bits<32>>,
    dv: DFF<Bits<32>>,
    quot: DFF<Bits<32>>,
    count: DFF<Bits<5>>,
    busy_r: DFF<Bit>,
    done_r: DFF<Bit>,
    ovf: DFF<Bit>,
    hi: Signal<Local, Bits<32>>,
    rem_sh: Signal<Local, Bits<33>>,
    r: Signal<Local, Bits<33>>,
    dv33: Signal<Local, Bits<33>>,
    quot_sh: Signal<Local, Bits<32>>,
    lo_d: Signal<Local, Bits<17>>,
    hi0: Signal<Local, Bits<18>>,
    hi1: Signal<Local, Bits<18>>,
    hi_d: Signal<Local, Bits<18>>,
    ge: Signal<Local, Bit>,
    diff_hi: Signal<Local, Bits<33>>,
    diff_lo: Signal<Local, Bits<33>>,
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
            rem: Default::default(),
            lo: Default::default(),
            dv: Default::default(),
            quot: Default::default(),
            count: Default::default(),
            busy_r: Default::default(),
            done_r: Default::default(),
            ovf: Default::default(),
            hi: Default::default(),
            rem_sh: Default::default(),
            r: Default::default(),
            dv33: Default::default(),
            quot_sh: Default::default(),
            lo_d: Default::default(),
            hi0: Default::default(),
            hi1: Default::default(),
            hi_d: Default::default(),
            ge: Default::default(),
            diff_hi: Default::default(),
            diff_lo: Default::default(),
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
        dff_setup!(self, clock, rem, lo, dv, quot, count, busy_r, done_r, ovf);
        // --- outputs ---
        self.busy.next = self.busy_r.q.val();
        self.done.next = self.done_r.q.val();
        self.quotient.next = self.quot.q.val();
        self.overflow.next = self.ovf.q.val();
        // --- one restoring step ---
        self.hi.next = self.dividend.val().get_bits::<32>(32);
        self.rem_sh.next = self.rem.q.val() << 1;
        self.r.next = self.rem_sh.val() | bit_cast::<33, 1>(self.lo.q.val().get_bits::<1>(31));
        self.dv33.next = bit_cast::<33, 32>(self.dv.q.val());
        self.quot_sh.next = self.quot.q.val() << 1;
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
        self.ge.next = !self.hi_d.val().get_bit(17);
        self.diff_hi.next = bit_cast::<33, 17>(self.hi_d.val().get_bits::<17>(0)) << 16;
        self.diff_lo.next = bit_cast::<33, 16>(self.lo_d.val().get_bits::<16>(0));
        // --- registers ---
        if self.rst.val() {
            self.rem.d.next = 0.into();
            self.lo.d.next = 0.into();
            self.dv.d.next = 0.into();
            self.quot.d.next = 0.into();
            self.count.d.next = 0.into();
            self.busy_r.d.next = false;
            self.done_r.d.next = false;
            self.ovf.d.next = false;
        } else if self.start.val() {
            self.rem.d.next = bit_cast::<33, 32>(self.hi.val());
            self.lo.d.next = self.dividend.val().get_bits::<32>(0);
            self.dv.d.next = self.divisor.val();
            self.quot.d.next = 0.into();
            self.count.d.next = 0.into();
            self.busy_r.d.next = true;
            self.done_r.d.next = false;
            self.ovf.d.next = self.hi.val() >= self.divisor.val();
        } else if self.busy_r.q.val() {
            if self.ge.val() {
                self.rem.d.next = self.diff_hi.val() | self.diff_lo.val();
                self.quot.d.next = self.quot_sh.val() | 1;
            } else {
                self.rem.d.next = self.r.val();
                self.quot.d.next = self.quot_sh.val();
            }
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
