//! `DacMaster` and `DacControl` in rust-hdl: the 24-bit SPI frame shifter
//! and the logic that decides which DAC frames to send.
//!
//! Twins of `jcservo_model::dac::{DacMaster, DacControl}`; the frame timing
//! diagram and the request rules (reset sequence, clamp, midscale, held
//! requests, "at once" while a frame is in flight) are in the model's module
//! docs. Parameters are validated by `jcservo_model::dac::check_sclk_div`.

use jcservo_model::dac::{check_sclk_div, DacParamError};
use jcservo_regs as regs;
use rust_hdl::prelude::*;

use crate::harness::Clocked;

// ---------------------------------------------------------------------------
// DacMaster
// ---------------------------------------------------------------------------

/// 24-bit SPI frame shifter (SCLK idles high, data changes on rising edges).
#[derive(LogicBlock)]
pub struct DacMaster {
    // ---- ports ----
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous reset, active high.
    pub rst: Signal<In, Bit>,
    /// Start a frame with `word` (ignored while busy).
    pub start: Signal<In, Bit>,
    /// Frame bits 23..0.
    pub word: Signal<In, Bits<24>>,
    /// End the frame in flight now (SYNC low part only), then the gap.
    pub cancel: Signal<In, Bit>,
    /// SPI clock.
    pub dac_sclk: Signal<Out, Bit>,
    /// Frame sync, active low.
    pub dac_sync_n: Signal<Out, Bit>,
    /// Serial data.
    pub dac_sdin: Signal<Out, Bit>,
    /// Frame or gap in progress.
    pub busy: Signal<Out, Bit>,
    // ---- registers ----
    /// A frame or its gap is in progress (the `busy` output).
    active: DFF<Bit>,
    /// SCLK is low (`dac_sclk` = !`sclk_low`; SCLK idles high).
    sclk_low: DFF<Bit>,
    /// SYNC is asserted (`dac_sync_n` = !`sync`): the 48 half periods of the frame bits.
    sync: DFF<Bit>,
    /// The data bit on `dac_sdin` (changes with SCLK rising, 0 outside the bits).
    sdin: DFF<Bit>,
    /// The frame bits still to send, next bit in bit 23 (loaded with `word` << 1).
    shreg: DFF<Bits<24>>,
    /// Cycles into the present SCLK half period, 0..=`hmax`.
    hcnt: DFF<Bits<8>>,
    /// SCLK half period of the frame: 0..=47 the bits (SYNC low), 48..=49 the gap.
    half: DFF<Bits<6>>,
    /// `hcnt` = `hmax`: the half period ends at this edge (precomputed one edge ahead).
    ///
    /// Decisions are precomputed one edge ahead (valid while `active`).
    hit: DFF<Bit>,
    /// `half` = 47: the last half period of the frame bits (precomputed).
    half_is_47: DFF<Bit>,
    /// `half` = 49: the last half period of the gap (precomputed).
    half_is_49: DFF<Bit>,
    /// `half` < 47: inside the frame bits, before the last half period (precomputed).
    half_below_47: DFF<Bit>,
    /// Shift-register enable: `active & hit & half_below_47 & half[0]`, one flip-flop.
    shift: DFF<Bit>,
    // ---- locals ----
    /// `half` + 1.
    half_inc: Signal<Local, Bits<6>>,
    /// `cancel` takes effect: a frame bit is in flight (SYNC low part).
    abort: Signal<Local, Bit>,
    // ---- parameters ----
    /// Last count of an SCLK half period: sclk_div / 2 − 1 (cycles).
    hmax: Constant<Bits<8>>,
    /// `hmax` − 1 (mod 256): the count before a half period ends.
    hmax_m1: Constant<Bits<8>>,
}

impl DacMaster {
    /// A frame shifter for `sclk_div` (even, 2..=254).
    pub fn new(sclk_div: u32) -> Result<DacMaster, DacParamError> {
        let d = check_sclk_div(sclk_div)?;
        Ok(DacMaster {
            clock: Default::default(),
            rst: Default::default(),
            start: Default::default(),
            word: Default::default(),
            cancel: Default::default(),
            dac_sclk: Default::default(),
            dac_sync_n: Default::default(),
            dac_sdin: Default::default(),
            busy: Default::default(),
            active: Default::default(),
            sclk_low: Default::default(),
            sync: Default::default(),
            sdin: Default::default(),
            shreg: Default::default(),
            hcnt: Default::default(),
            half: Default::default(),
            hit: Default::default(),
            half_is_47: Default::default(),
            half_is_49: Default::default(),
            half_below_47: Default::default(),
            shift: Default::default(),
            half_inc: Default::default(),
            abort: Default::default(),
            hmax: Constant::new(((d / 2 - 1) as u64).into()),
            hmax_m1: Constant::new((((d / 2 - 1) as u64).wrapping_sub(1) & 0xFF).into()),
        })
    }
}

impl Clocked for DacMaster {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}

impl Logic for DacMaster {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self,
            clock,
            active,
            sclk_low,
            sync,
            sdin,
            shreg,
            hcnt,
            half,
            hit,
            half_is_47,
            half_is_49,
            half_below_47,
            shift
        );
        // ---- outputs: registers only ----
        self.dac_sclk.next = !self.sclk_low.q.val();
        self.dac_sync_n.next = !self.sync.q.val();
        self.dac_sdin.next = self.sdin.q.val();
        self.busy.next = self.active.q.val();
        // ---- frame sequencer ----
        // While `active`: hit = (hcnt == hmax), half_is_47 = (half == 47),
        // half_is_49 = (half == 49), half_below_47 = (half < 47), each set on the edge that
        // sets hcnt / half (from the value they take there), so that the
        // wide shift-register enable is one LUT of registers. `shift` is
        // that enable itself, `active & hit & half_below_47 & half[0]` of the next
        // cycle (half_below_47 excludes half_is_47 and half_is_49), from the same branches.
        self.half_inc.next = self.half.q.val() + 1;
        self.shift.d.next = false;
        self.abort.next = self.cancel.val()
            & self.active.q.val()
            & (self.half_below_47.q.val() | self.half_is_47.q.val());
        if self.abort.val() {
            // cancel: the state of the 48th half period (SYNC high, SCLK
            // high), then the gap as after a whole frame
            self.hcnt.d.next = 0.into();
            self.hit.d.next = !self.hmax.val().any();
            self.half.d.next = 48.into();
            self.half_is_47.d.next = false;
            self.half_is_49.d.next = false;
            self.half_below_47.d.next = false;
            self.sync.d.next = false;
            self.sclk_low.d.next = false;
            self.sdin.d.next = false;
        } else if !self.active.q.val() {
            if self.start.val() {
                self.active.d.next = true;
                self.sync.d.next = true;
                self.sclk_low.d.next = false;
                self.sdin.d.next = self.word.val().get_bit(23);
                self.shreg.d.next = self.word.val() << 1;
                self.hcnt.d.next = 0.into();
                self.hit.d.next = !self.hmax.val().any();
                self.half.d.next = 0.into();
                self.half_is_47.d.next = false;
                self.half_is_49.d.next = false;
                self.half_below_47.d.next = true;
            }
        } else if self.hit.q.val() {
            self.hcnt.d.next = 0.into();
            self.hit.d.next = !self.hmax.val().any();
            if self.half_is_49.q.val() {
                self.active.d.next = false;
                self.half.d.next = 0.into();
                self.half_is_47.d.next = false;
                self.half_is_49.d.next = false;
                self.half_below_47.d.next = true;
            } else {
                self.half.d.next = self.half_inc.val();
                self.half_is_47.d.next = self.half.q.val() == 46;
                self.half_is_49.d.next = self.half.q.val() == 48;
                self.half_below_47.d.next = self.half.q.val() < 46;
                // next: hit = (hmax == 0), half + 1 odd, half + 1 < 47
                self.shift.d.next = !self.hmax.val().any()
                    & !self.half.q.val().get_bit(0)
                    & (self.half.q.val() < 46);
                if self.half_is_47.q.val() {
                    self.sync.d.next = false;
                    self.sclk_low.d.next = false;
                    self.sdin.d.next = false;
                } else if self.half_below_47.q.val() {
                    if !self.half.q.val().get_bit(0) {
                        self.sclk_low.d.next = true;
                    } else {
                        self.sclk_low.d.next = false;
                        self.sdin.d.next = self.shreg.q.val().get_bit(23);
                    }
                }
            }
        } else {
            self.hcnt.d.next = self.hcnt.q.val() + 1;
            // hcnt < hmax here, so hcnt + 1 == hmax <=> hcnt == hmax - 1
            self.hit.d.next = self.hcnt.q.val() == self.hmax_m1.val();
            // next: the new hit, half / half_below_47 unchanged
            self.shift.d.next = (self.hcnt.q.val() == self.hmax_m1.val())
                & self.half_below_47.q.val()
                & self.half.q.val().get_bit(0);
        }
        if self.shift.q.val() {
            self.shreg.d.next = self.shreg.q.val() << 1;
        }
        // ---- synchronous reset ----
        if self.rst.val() {
            self.active.d.next = false;
            self.sclk_low.d.next = false;
            self.sync.d.next = false;
            self.sdin.d.next = false;
            self.shreg.d.next = 0.into();
            self.hcnt.d.next = 0.into();
            self.half.d.next = 0.into();
            self.hit.d.next = false;
            self.half_is_47.d.next = false;
            self.half_is_49.d.next = false;
            self.half_below_47.d.next = false;
            self.shift.d.next = false;
        }
    }
}

// ---------------------------------------------------------------------------
// DacControl
// ---------------------------------------------------------------------------

/// Decides which DAC frames to send and drives a [`DacMaster`].
#[derive(LogicBlock)]
pub struct DacControl {
    // ---- ports ----
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous reset, active high.
    pub rst: Signal<In, Bit>,
    /// DAC_CODE register.
    pub dac_code: Signal<In, Bits<16>>,
    /// Pulse: DAC_CODE written.
    pub dac_code_wr: Signal<In, Bit>,
    /// DAC_LIMIT register.
    pub dac_limit: Signal<In, Bits<16>>,
    /// The drive is armed in the next cycle (FaultUnit `arm_next`).
    pub enable: Signal<In, Bit>,
    /// Pulse: CONTROL.DAC_INIT written (resend the control frame, then midscale).
    pub dac_init: Signal<In, Bit>,
    /// SPI clock.
    pub dac_sclk: Signal<Out, Bit>,
    /// Frame sync, active low.
    pub dac_sync_n: Signal<Out, Bit>,
    /// Serial data.
    pub dac_sdin: Signal<Out, Bit>,
    /// STATUS.DAC_BUSY.
    pub busy: Signal<Out, Bit>,
    // ---- sub-blocks and registers ----
    /// The SPI frame master.
    master: DacMaster,
    /// Reset sequence: 0 control frame next, 1 midscale frame next, 2 done.
    init: DFF<Bits<2>>,
    /// A DAC_CODE write was seen last cycle: the request stage below is valid.
    ///
    /// The request stage (the model's `req`): the clamp's comparisons and bounds of the
    /// request cycle, registered (free-running; only `req_r` says whether they mean anything).
    req_r: DFF<Bit>,
    /// The request was a DAC_CODE write while enabled (else it requests midscale).
    we_r: DFF<Bit>,
    /// DAC_CODE of the request cycle.
    code_r: DFF<Bits<16>>,
    /// The request code is above midscale + DAC_LIMIT (clamp to `hi_r` if bit 15 set).
    above_r: DFF<Bit>,
    /// The request code is below midscale − DAC_LIMIT (clamp to `lo_r` if bit 15 clear).
    below_r: DFF<Bit>,
    /// Upper clamp bound of the request cycle: 0x8000 + DAC_LIMIT.
    hi_r: DFF<Bits<16>>,
    /// Lower clamp bound of the request cycle: 0x8000 − DAC_LIMIT.
    lo_r: DFF<Bits<16>>,
    /// A data frame is pending, to start when the master is idle (the latest request wins).
    pend: DFF<Bit>,
    /// The pending frame's DAC code, after clamp (midscale after a disarm).
    pend_code: DFF<Bits<16>>,
    /// `enable` of the previous cycle (for its falling edge).
    en_prev: DFF<Bit>,
    /// `enable` fell at the last edge: the first cycle with the drive off.
    ///
    /// The pending request becomes midscale, no frame starts and a data frame in flight is
    /// aborted.
    disarmed: DFF<Bit>,
    // ---- locals ----
    /// DAC_LIMIT widened to 17 bits.
    limit17: Signal<Local, Bits<17>>,
    /// 0x8000 + DAC_LIMIT, 17 bits (the upper clamp bound).
    hi17: Signal<Local, Bits<17>>,
    /// 0x8000 − DAC_LIMIT, 17 bits (the lower clamp bound).
    lo17: Signal<Local, Bits<17>>,
    /// The code to latch into `pend_code`: the clamp bound if `clip`, else `keep`.
    clamped: Signal<Local, Bits<16>>,
    /// DAC_CODE bits 14:0, zero-extended.
    code_lo: Signal<Local, Bits<16>>,
    /// 0x7FFF − DAC_CODE bits 14:0 (their complement), zero-extended.
    code_lo_inv: Signal<Local, Bits<16>>,
    /// DAC_CODE bits 14:0 > DAC_LIMIT (with bit 15: code > 0x8000 + limit).
    above_cmp: Signal<Local, Bit>,
    /// DAC_LIMIT ≤ 0x7FFF − DAC_CODE bits 14:0 (with !bit 15: code + limit < 0x8000).
    below_cmp: Signal<Local, Bit>,
    /// A DAC_CODE write while the drive is enabled.
    we: Signal<Local, Bit>,
    /// The request code lies outside DAC_LIMIT on the side its bit 15 selects.
    clip: Signal<Local, Bit>,
    /// The clamp bound of that side: `hi_r` if code bit 15, else `lo_r`.
    bound: Signal<Local, Bits<16>>,
    /// The unclamped code: `code_r` for a write while enabled, else midscale.
    keep: Signal<Local, Bits<16>>,
    // ---- parameters ----
    /// The control-register frame sent first after reset or DAC_INIT.
    ctrl_frame: Constant<Bits<24>>,
    /// The write-and-update frame with midscale, sent after `ctrl_frame`.
    mid_frame: Constant<Bits<24>>,
    /// The write-and-update command with data 0 (ORed with `pend_code`).
    cmd_update: Constant<Bits<24>>,
    /// Midscale code 0x8000 (the offset-binary zero).
    midscale: Constant<Bits<16>>,
    /// Midscale code 0x8000, 17 bits (for the clamp bounds).
    midscale17: Constant<Bits<17>>,
}

impl DacControl {
    /// DAC control for `sclk_div` (even, 2..=254) and the control-register
    /// word sent after reset.
    pub fn new(sclk_div: u32, ctrl_word: u16) -> Result<DacControl, DacParamError> {
        let frame = |cmd: u8, data: u16| -> Constant<Bits<24>> {
            Constant::new((regs::dac_frame(cmd, data) as u64).into())
        };
        Ok(DacControl {
            clock: Default::default(),
            rst: Default::default(),
            dac_code: Default::default(),
            dac_code_wr: Default::default(),
            dac_limit: Default::default(),
            enable: Default::default(),
            dac_init: Default::default(),
            dac_sclk: Default::default(),
            dac_sync_n: Default::default(),
            dac_sdin: Default::default(),
            busy: Default::default(),
            master: DacMaster::new(sclk_div)?,
            init: Default::default(),
            req_r: Default::default(),
            we_r: Default::default(),
            code_r: Default::default(),
            above_r: Default::default(),
            below_r: Default::default(),
            hi_r: Default::default(),
            lo_r: Default::default(),
            pend: Default::default(),
            pend_code: Default::default(),
            en_prev: Default::default(),
            disarmed: Default::default(),
            limit17: Default::default(),
            hi17: Default::default(),
            lo17: Default::default(),
            clamped: Default::default(),
            code_lo: Default::default(),
            code_lo_inv: Default::default(),
            above_cmp: Default::default(),
            below_cmp: Default::default(),
            we: Default::default(),
            clip: Default::default(),
            bound: Default::default(),
            keep: Default::default(),
            ctrl_frame: frame(regs::DAC_CMD_CONTROL, ctrl_word),
            mid_frame: frame(regs::DAC_CMD_WRITE_UPDATE, regs::DAC_MIDSCALE),
            cmd_update: frame(regs::DAC_CMD_WRITE_UPDATE, 0),
            midscale: Constant::new((regs::DAC_MIDSCALE as u64).into()),
            midscale17: Constant::new((regs::DAC_MIDSCALE as u64).into()),
        })
    }
}

impl Clocked for DacControl {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}

impl Logic for DacControl {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, init, req_r, we_r, code_r, above_r, below_r, hi_r, lo_r, pend, pend_code,
            en_prev, disarmed
        );
        clock!(self, clock, master);
        // ---- outputs: registers only ----
        self.dac_sclk.next = self.master.dac_sclk.val();
        self.dac_sync_n.next = self.master.dac_sync_n.val();
        self.dac_sdin.next = self.master.dac_sdin.val();
        self.busy.next = self.master.busy.val()
            | self.req_r.q.val()
            | self.pend.q.val()
            | (self.init.q.val() != 2);
        // ---- clamp: |code - 0x8000| <= limit, one comparator per bound ----
        // code > 0x8000 + limit  <=>  code[15] & (code[14:0] > limit)
        // code + limit < 0x8000  <=>  !code[15] & (limit <= 0x7FFF - code[14:0]),
        // where 0x7FFF - code[14:0] is the complement of code[14:0]
        self.code_lo.next = bit_cast::<16, 15>(self.dac_code.val().get_bits::<15>(0));
        self.code_lo_inv.next = bit_cast::<16, 15>(!self.dac_code.val().get_bits::<15>(0));
        self.above_cmp.next = self.code_lo.val() > self.dac_limit.val();
        self.below_cmp.next = self.dac_limit.val() <= self.code_lo_inv.val();
        self.limit17.next = bit_cast::<17, 16>(self.dac_limit.val());
        self.hi17.next = self.midscale17.val() + self.limit17.val();
        self.lo17.next = self.midscale17.val() - self.limit17.val();
        // ---- request stage: comparators and bounds end in flip-flops ----
        // (`we` = a write while enabled; else the request is midscale)
        self.we.next = self.dac_code_wr.val() & self.enable.val();
        self.req_r.d.next = self.dac_code_wr.val();
        // `enable` falling, registered: in the first cycle with the drive
        // off the pending request becomes midscale, no frame starts and a
        // data frame in flight is aborted
        self.disarmed.d.next = self.en_prev.q.val() & !self.enable.val();
        self.we_r.d.next = self.we.val();
        self.code_r.d.next = self.dac_code.val();
        self.above_r.d.next = self.above_cmp.val();
        self.below_r.d.next = self.below_cmp.val();
        self.hi_r.d.next = self.hi17.val().get_bits::<16>(0);
        self.lo_r.d.next = self.lo17.val().get_bits::<16>(0);
        // the code to latch, in two LUT levels after the registers: at most
        // one bound can apply (code[15] tells which), `clip` says whether it
        // does, and every case that latches midscale is folded into `keep`
        if self.code_r.q.val().get_bit(15) {
            self.clip.next = self.we_r.q.val() & self.above_r.q.val();
            self.bound.next = self.hi_r.q.val();
        } else {
            self.clip.next = self.we_r.q.val() & self.below_r.q.val();
            self.bound.next = self.lo_r.q.val();
        }
        if self.we_r.q.val() {
            self.keep.next = self.code_r.q.val();
        } else {
            self.keep.next = self.midscale.val();
        }
        if self.clip.val() {
            self.clamped.next = self.bound.val();
        } else {
            self.clamped.next = self.keep.val();
        }
        // ---- start the next frame when the master is idle ----
        // `word` is the frame a start would send, whether or not one starts
        // (the master reads it only with `start`): it depends on `init` and
        // `pend_code` alone, so `pend` and `busy` drive `start` only
        // (the shift register's load cone).
        self.master.rst.next = self.rst.val();
        self.master.start.next = false;
        self.master.cancel.next = self.disarmed.q.val() & (self.init.q.val() == 2);
        if self.init.q.val() == 0 {
            self.master.word.next = self.ctrl_frame.val();
        } else if self.init.q.val() == 1 {
            self.master.word.next = self.mid_frame.val();
        } else {
            self.master.word.next =
                self.cmd_update.val() | bit_cast::<24, 16>(self.pend_code.q.val());
        }
        if !self.master.busy.val() {
            if self.init.q.val() == 0 {
                self.master.start.next = true;
                self.init.d.next = 1.into();
            } else if self.init.q.val() == 1 {
                self.master.start.next = true;
                self.init.d.next = 2.into();
            } else if self.pend.q.val() & !self.disarmed.q.val() {
                self.master.start.next = true;
                self.pend.d.next = false;
            }
        }
        // ---- last cycle's request (the latest wins) ----
        // `clamped` is midscale unless it was a write while enabled; a
        // disarm replaces it with midscale
        if self.disarmed.q.val() {
            self.pend.d.next = true;
            self.pend_code.d.next = self.midscale.val();
        } else if self.req_r.q.val() {
            self.pend.d.next = true;
            self.pend_code.d.next = self.clamped.val();
        }
        // ---- DAC_INIT: the reset sequence again, pending requests dropped ----
        if self.dac_init.val() {
            self.init.d.next = 0.into();
            self.pend.d.next = false;
        }
        self.en_prev.d.next = self.enable.val();
        // ---- synchronous reset ----
        if self.rst.val() {
            self.master.start.next = false;
            self.init.d.next = 0.into();
            self.req_r.d.next = false;
            self.pend.d.next = false;
            self.pend_code.d.next = 0.into();
            self.en_prev.d.next = false;
            self.disarmed.d.next = false;
            self.master.cancel.next = false;
        }
    }
}
