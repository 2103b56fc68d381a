//! Velocity estimator (M and M/T, Q16.16 counts per period), the rust-hdl
//! twin of [`jcservo_model::velocity`]; the exact rule, the pipeline
//! timeline and the error bounds are documented there.
//!
//! ```text
//! capture ─► cap_*/prev_* ─► S1: dp, −dp, had_edge, de, dt ─► S2: |dp|, sign, divisor, V_M
//!             st1 ─► st2 ─► st3 = start ─► Divider (32 cycles) ─► done
//!                                                                   │ dn1
//!   R1: mag = sat ? VEL_SAT : q ─► R2: vmt_mag < mag, idle ≥ P−1,  │ dn2: vmt_neg/mag/sig, idle, ref
//!                                      −mag, −vmt_mag              │ dn3: velocity_r (vmt_sig or V_M)
//! ```
//!
//! Every register stage holds at most one adder or comparator.

use rust_hdl::prelude::*;

use jcservo_model::sampler::{
    check_sample_div, check_standstill_periods, check_vel_count_bits, SamplerParamError,
};
use jcservo_model::velocity::VEL_SAT;

use crate::divider::Divider;
use crate::harness::Clocked;

/// M / M/T velocity estimator with its sequential divider.
#[derive(LogicBlock)]
pub struct VelocityEstimator {
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous reset.
    pub rst: Signal<In, Bit>,
    /// One-cycle pulse closing the window.
    pub capture: Signal<In, Bit>,
    /// Encoder position (bits of the i32 count).
    pub position: Signal<In, Bits<32>>,
    /// Timestamp of the last counted edge.
    pub edge_time: Signal<In, Bits<32>>,
    /// Free-running cycle timestamp.
    pub now: Signal<In, Bits<32>>,
    /// 0: M-method, 1: M/T.
    pub vel_mode: Signal<In, Bit>,
    /// One-cycle pulse: new velocity at the end of this cycle.
    pub done: Signal<Out, Bit>,
    /// Published velocity, Q16.16 bits.
    pub velocity: Signal<Out, Bits<32>>,
    /// Position latched at capture.
    pub cap_position: Signal<Out, Bits<32>>,
    /// Edge time latched at capture.
    pub cap_edge_time: Signal<Out, Bits<32>>,
    /// Timestamp of the capture.
    pub cap_tick_time: Signal<Out, Bits<32>>,
    /// The divider.
    pub div: Divider,
    // parameters
    /// Divider numerator shift: 16 + log2(sample_div) (Q16.16 counts per period).
    shift: Constant<Bits<8>>,
    /// Standstill timeout, in sample periods without an edge (`idle` saturates here).
    standstill: Constant<Bits<32>>,
    /// `standstill` − 1: the `idle` count at which a no-edge window times out.
    standstill_m1: Constant<Bits<32>>,
    /// |Δp| magnitude mask: 2^(vel_count_bits−1) − 1 (the divider numerator bits).
    count_mask: Constant<Bits<32>>,
    /// Complement of `count_mask`: |Δp| bits that saturate the M/T velocity.
    ovf_mask: Constant<Bits<32>>,
    /// Saturation value `i32::MAX` (VEL_SAT), Q16.16.
    vel_max: Constant<Bits<32>>,
    /// Negative M-method saturation value `i32::MIN` (0x8000_0000), Q16.16.
    vel_min: Constant<Bits<32>>,
    // capture registers
    /// Position P_k latched at capture (`cap_position`), counts.
    cap_pos: DFF<Bits<32>>,
    /// Last-edge timestamp E_k latched at capture (`cap_edge_time`), cycles.
    cap_edge: DFF<Bits<32>>,
    /// Timestamp T_k (`now`) latched at capture (`cap_tick_time`), cycles.
    cap_tick: DFF<Bits<32>>,
    /// VEL_MODE latched at capture: 0 publishes V_M, 1 publishes V_MT.
    cap_mode: DFF<Bit>,
    /// Position P_{k−1} of the previous capture, counts.
    prev_pos: DFF<Bits<32>>,
    /// Last-edge timestamp E_{k−1} of the previous capture, cycles.
    prev_edge: DFF<Bits<32>>,
    // strobes
    /// Capture strobe delayed 1 cycle (operand stage 1 is loading).
    st1: DFF<Bit>,
    /// Capture strobe delayed 2 cycles (operand stage 2 is loading).
    st2: DFF<Bit>,
    /// Capture strobe delayed 3 cycles: the divider `start`.
    st3: DFF<Bit>,
    /// Divider `done` delayed 1 cycle (result stage R1 holds the saturated quotient).
    dn1: DFF<Bit>,
    /// Divider `done` delayed 2 cycles: update the M/T state (V_MT, `idle`, `ref_valid`).
    dn2: DFF<Bit>,
    /// Divider `done` delayed 3 cycles: publish `velocity_r` (the `done` output).
    dn3: DFF<Bit>,
    // operand stages
    /// Stage 1: Δp = P_k − P_{k−1} (i32 bits), counts per window.
    dp: DFF<Bits<32>>,
    /// Stage 1: −Δp = P_{k−1} − P_k, so |Δp| is a mux in stage 2.
    ndp: DFF<Bits<32>>,
    /// Stage 1: the window had an edge (E_k ≠ E_{k−1}).
    had_edge: DFF<Bit>,
    /// Stage 1: E_k − E_{k−1}, cycles between the last edges of the two windows.
    de: DFF<Bits<32>>,
    /// Stage 1: T_k − E_k, cycles since the last edge.
    dt: DFF<Bits<32>>,
    /// Stage 2: |Δp|, counts.
    mag_dp: DFF<Bits<32>>,
    /// Stage 2: Δp < 0 (the sign of the M/T value of an edge window).
    dp_neg: DFF<Bit>,
    /// Stage 2: divider divisor, `de` in an edge window, else `dt` (cycles).
    divisor_r: DFF<Bits<32>>,
    /// Stage 2: M-method velocity V_M = Δp · 2¹⁶, saturated to i32 (Q16.16).
    v_m: DFF<Bits<32>>,
    /// Stage 3: an edge window whose |Δp| exceeds `count_mask` (saturates M/T).
    edge_ovf: DFF<Bit>,
    // result stages
    /// Result R1: M/T magnitude m, the quotient or `vel_max` when saturated (Q16.16).
    mag: DFF<Bits<32>>,
    /// Result R2: |V_MT| < m (the held value is below the decay bound).
    lt: DFF<Bit>,
    /// Result R2: `idle` ≥ standstill − 1 (a no-edge window now times out).
    idle_hit: DFF<Bit>,
    /// Result R2: −m (Q16.16).
    neg_mag: DFF<Bits<32>>,
    /// Result R2: −|V_MT| (Q16.16).
    neg_vmt: DFF<Bits<32>>,
    // M/T state
    /// Sign of V_MT, the last M/T velocity (1: negative).
    vmt_neg: DFF<Bit>,
    /// |V_MT|, magnitude of the last M/T velocity (Q16.16).
    vmt_mag: DFF<Bits<32>>,
    /// V_MT, the last M/T velocity, signed (Q16.16).
    vmt_sig: DFF<Bits<32>>,
    /// Consecutive no-edge windows, saturating at `standstill` (periods).
    idle: DFF<Bits<32>>,
    /// E_{k−1} is a real edge: the next edge window yields an M/T value (else 0).
    ref_valid: DFF<Bit>,
    /// Published velocity (`velocity`), V_MT or V_M by `cap_mode`, Q16.16.
    velocity_r: DFF<Bits<32>>,
    // combinational
    /// Divider numerator before the shift: |Δp| & `count_mask`, or 1 without an edge.
    num: Signal<Local, Bits<32>>,
    /// `num` widened to 64 bits.
    num64: Signal<Local, Bits<64>>,
    /// Δp bits 31:15 (all equal iff Δp fits i16, the V_M range).
    dp_hi: Signal<Local, Bits<17>>,
    /// Δp fits i16 (`−32768..=32767`): V_M does not saturate.
    dp_in_range: Signal<Local, Bit>,
    /// |Δp| bits above `count_mask` (any set: an M/T saturation).
    mag_hi: Signal<Local, Bits<32>>,
    /// Saturate m: divider overflow, quotient ≥ 2³¹, or `edge_ovf`.
    sat: Signal<Local, Bit>,
    /// `lt` part: high half of |V_MT| < high half of m (`vmt_mag[31:16] < mag[31:16]`).
    ///
    /// `lt` is split in 16-bit halves: three short carry chains.
    lt_hlt: Signal<Local, Bit>,
    /// `lt` part: high half of |V_MT| ≤ high half of m (`vmt_mag[31:16] <= mag[31:16]`).
    lt_hle: Signal<Local, Bit>,
    /// `lt` part: low half of |V_MT| < low half of m (`vmt_mag[15:0] < mag[15:0]`).
    lt_llt: Signal<Local, Bit>,
    /// `neg_mag` operand: low half of m (`mag[15:0]`).
    ///
    /// −x in 16-bit halves, the high half carry-selected:
    /// −x = {lo_zero ? −x_hi : ~x_hi, −x_lo}, lo_zero = (x_lo = 0).
    nm_x_lo: Signal<Local, Bits<16>>,
    /// `neg_mag` operand: high half of m (`mag[31:16]`).
    nm_x_hi: Signal<Local, Bits<16>>,
    /// Low half of −m: `~mag[15:0] + 1`.
    nm_lo: Signal<Local, Bits<16>>,
    /// High half of −m: `-mag[31:16]` if `mag[15:0]` = 0, else `~mag[31:16]`.
    nm_hi: Signal<Local, Bits<16>>,
    /// `neg_vmt` operand: low half of |V_MT| (`vmt_mag[15:0]`).
    nv_x_lo: Signal<Local, Bits<16>>,
    /// `neg_vmt` operand: high half of |V_MT| (`vmt_mag[31:16]`).
    nv_x_hi: Signal<Local, Bits<16>>,
    /// Low half of −|V_MT|: `~vmt_mag[15:0] + 1`.
    nv_lo: Signal<Local, Bits<16>>,
    /// High half of −|V_MT|: `-vmt_mag[31:16]` if `vmt_mag[15:0]` = 0, else `~vmt_mag[31:16]`.
    nv_hi: Signal<Local, Bits<16>>,
}

impl VelocityEstimator {
    /// Same parameters and checks as the model's `VelocityEstimator::new`.
    pub fn new(
        sample_div: u32,
        standstill_periods: u32,
        vel_count_bits: u32,
    ) -> Result<VelocityEstimator, SamplerParamError> {
        check_sample_div(sample_div)?;
        check_standstill_periods(sample_div, standstill_periods)?;
        check_vel_count_bits(sample_div, vel_count_bits)?;
        Ok(VelocityEstimator::with_constants(
            sample_div,
            standstill_periods,
            vel_count_bits,
        ))
    }

    /// The block for checked parameters: its constants from them, every
    /// signal and the divider at power-up.
    fn with_constants(
        sample_div: u32,
        standstill_periods: u32,
        vel_count_bits: u32,
    ) -> VelocityEstimator {
        // |Δp| must fit vel_count_bits − 1 magnitude bits
        let mask = (1u64 << (vel_count_bits - 1)) - 1;
        VelocityEstimator {
            clock: Default::default(),
            rst: Default::default(),
            capture: Default::default(),
            position: Default::default(),
            edge_time: Default::default(),
            now: Default::default(),
            vel_mode: Default::default(),
            done: Default::default(),
            velocity: Default::default(),
            cap_position: Default::default(),
            cap_edge_time: Default::default(),
            cap_tick_time: Default::default(),
            div: Divider::new(),
            shift: Constant::new(((16 + sample_div.trailing_zeros()) as u64).into()),
            standstill: Constant::new((standstill_periods as u64).into()),
            standstill_m1: Constant::new(((standstill_periods - 1) as u64).into()),
            count_mask: Constant::new(mask.into()),
            ovf_mask: Constant::new((!mask & 0xFFFF_FFFF).into()),
            vel_max: Constant::new((VEL_SAT as u64).into()),
            vel_min: Constant::new(0x8000_0000_u64.into()),
            cap_pos: Default::default(),
            cap_edge: Default::default(),
            cap_tick: Default::default(),
            cap_mode: Default::default(),
            prev_pos: Default::default(),
            prev_edge: Default::default(),
            st1: Default::default(),
            st2: Default::default(),
            st3: Default::default(),
            dn1: Default::default(),
            dn2: Default::default(),
            dn3: Default::default(),
            dp: Default::default(),
            ndp: Default::default(),
            had_edge: Default::default(),
            de: Default::default(),
            dt: Default::default(),
            mag_dp: Default::default(),
            dp_neg: Default::default(),
            divisor_r: Default::default(),
            v_m: Default::default(),
            edge_ovf: Default::default(),
            mag: Default::default(),
            lt: Default::default(),
            idle_hit: Default::default(),
            neg_mag: Default::default(),
            neg_vmt: Default::default(),
            vmt_neg: Default::default(),
            vmt_mag: Default::default(),
            vmt_sig: Default::default(),
            idle: Default::default(),
            ref_valid: Default::default(),
            velocity_r: Default::default(),
            num: Default::default(),
            lt_hlt: Default::default(),
            lt_hle: Default::default(),
            lt_llt: Default::default(),
            nm_x_lo: Default::default(),
            nm_x_hi: Default::default(),
            nm_lo: Default::default(),
            nm_hi: Default::default(),
            nv_x_lo: Default::default(),
            nv_x_hi: Default::default(),
            nv_lo: Default::default(),
            nv_hi: Default::default(),
            num64: Default::default(),
            dp_hi: Default::default(),
            dp_in_range: Default::default(),
            mag_hi: Default::default(),
            sat: Default::default(),
        }
    }
}

impl Logic for VelocityEstimator {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, cap_pos, cap_edge, cap_tick, cap_mode, prev_pos, prev_edge, st1, st2, st3,
            dn1, dn2, dn3, dp, ndp, had_edge, de, dt, mag_dp, dp_neg, divisor_r, v_m, edge_ovf,
            mag, lt, idle_hit, neg_mag, neg_vmt, vmt_neg, vmt_mag, vmt_sig, idle, ref_valid,
            velocity_r
        );
        // --- outputs ---
        self.done.next = self.dn3.q.val();
        self.velocity.next = self.velocity_r.q.val();
        self.cap_position.next = self.cap_pos.q.val();
        self.cap_edge_time.next = self.cap_edge.q.val();
        self.cap_tick_time.next = self.cap_tick.q.val();

        // --- divider operands (an AND and a mux) ---
        if self.had_edge.q.val() {
            self.num.next = self.mag_dp.q.val() & self.count_mask.val();
        } else {
            self.num.next = 1.into();
        }
        self.num64.next = bit_cast::<64, 32>(self.num.val());
        self.div.dividend.next = self.num64.val() << self.shift.val();
        self.div.divisor.next = self.divisor_r.q.val();
        self.div.start.next = self.st3.q.val();
        self.div.rst.next = self.rst.val();
        self.div.clock.next = self.clock.val();

        // --- combinational helpers ---
        self.dp_hi.next = self.dp.q.val().get_bits::<17>(15);
        self.dp_in_range.next = self.dp_hi.val().all() || !self.dp_hi.val().any();
        self.mag_hi.next = self.mag_dp.q.val() & self.ovf_mask.val();
        self.sat.next =
            self.div.overflow.val() || self.div.quotient.val().get_bit(31) || self.edge_ovf.q.val();

        // --- registers ---
        if self.rst.val() {
            self.cap_pos.d.next = 0.into();
            self.cap_edge.d.next = 0.into();
            self.cap_tick.d.next = 0.into();
            self.cap_mode.d.next = false;
            self.prev_pos.d.next = 0.into();
            self.prev_edge.d.next = 0.into();
            self.st1.d.next = false;
            self.st2.d.next = false;
            self.st3.d.next = false;
            self.dn1.d.next = false;
            self.dn2.d.next = false;
            self.dn3.d.next = false;
            self.dp.d.next = 0.into();
            self.ndp.d.next = 0.into();
            self.had_edge.d.next = false;
            self.de.d.next = 0.into();
            self.dt.d.next = 0.into();
            self.mag_dp.d.next = 0.into();
            self.dp_neg.d.next = false;
            self.divisor_r.d.next = 0.into();
            self.v_m.d.next = 0.into();
            self.edge_ovf.d.next = false;
            self.mag.d.next = 0.into();
            self.lt.d.next = false;
            self.idle_hit.d.next = false;
            self.neg_mag.d.next = 0.into();
            self.neg_vmt.d.next = 0.into();
            self.vmt_neg.d.next = false;
            self.vmt_mag.d.next = 0.into();
            self.vmt_sig.d.next = 0.into();
            self.idle.d.next = 0.into();
            self.ref_valid.d.next = false;
            self.velocity_r.d.next = 0.into();
        } else {
            // publish (dn3): a mux
            if self.dn3.q.val() {
                if self.cap_mode.q.val() {
                    self.velocity_r.d.next = self.vmt_sig.q.val();
                } else {
                    self.velocity_r.d.next = self.v_m.q.val();
                }
            }
            // M/T state update (dn2)
            if self.dn2.q.val() {
                if self.had_edge.q.val() {
                    self.idle.d.next = 0.into();
                    self.ref_valid.d.next = true;
                    if self.ref_valid.q.val() {
                        self.vmt_neg.d.next = self.dp_neg.q.val();
                        self.vmt_mag.d.next = self.mag.q.val();
                        if self.dp_neg.q.val() {
                            self.vmt_sig.d.next = self.neg_mag.q.val();
                        } else {
                            self.vmt_sig.d.next = self.mag.q.val();
                        }
                    } else {
                        self.vmt_neg.d.next = false;
                        self.vmt_mag.d.next = 0.into();
                        self.vmt_sig.d.next = 0.into();
                    }
                } else if self.idle_hit.q.val() {
                    self.idle.d.next = self.standstill.val();
                    self.ref_valid.d.next = false;
                    self.vmt_neg.d.next = false;
                    self.vmt_mag.d.next = 0.into();
                    self.vmt_sig.d.next = 0.into();
                } else {
                    self.idle.d.next = self.idle.q.val() + 1;
                    if self.lt.q.val() {
                        if self.vmt_neg.q.val() {
                            self.vmt_sig.d.next = self.neg_vmt.q.val();
                        } else {
                            self.vmt_sig.d.next = self.vmt_mag.q.val();
                        }
                    } else {
                        self.vmt_mag.d.next = self.mag.q.val();
                        if self.vmt_neg.q.val() {
                            self.vmt_sig.d.next = self.neg_mag.q.val();
                        } else {
                            self.vmt_sig.d.next = self.mag.q.val();
                        }
                    }
                }
            }
            // result stage R2: one comparator each
            // (a < b = a_hi < b_hi | a_hi <= b_hi & a_lo < b_lo: three
            // 16-bit chains side by side instead of one 32-bit chain)
            self.lt_hlt.next =
                self.vmt_mag.q.val().get_bits::<16>(16) < self.mag.q.val().get_bits::<16>(16);
            self.lt_hle.next =
                self.vmt_mag.q.val().get_bits::<16>(16) <= self.mag.q.val().get_bits::<16>(16);
            self.lt_llt.next =
                self.vmt_mag.q.val().get_bits::<16>(0) < self.mag.q.val().get_bits::<16>(0);
            self.lt.d.next = self.lt_hlt.val() | (self.lt_hle.val() & self.lt_llt.val());
            self.idle_hit.d.next = self.idle.q.val() >= self.standstill_m1.val();
            // −x in halves: no carry chain over 16 bits
            self.nm_x_lo.next = self.mag.q.val().get_bits::<16>(0);
            self.nm_x_hi.next = self.mag.q.val().get_bits::<16>(16);
            self.nm_lo.next = !self.nm_x_lo.val() + 1;
            if self.nm_x_lo.val().any() {
                self.nm_hi.next = !self.nm_x_hi.val();
            } else {
                self.nm_hi.next = !self.nm_x_hi.val() + 1;
            }
            self.neg_mag.d.next =
                (bit_cast::<32, 16>(self.nm_hi.val()) << 16) | bit_cast::<32, 16>(self.nm_lo.val());
            self.nv_x_lo.next = self.vmt_mag.q.val().get_bits::<16>(0);
            self.nv_x_hi.next = self.vmt_mag.q.val().get_bits::<16>(16);
            self.nv_lo.next = !self.nv_x_lo.val() + 1;
            if self.nv_x_lo.val().any() {
                self.nv_hi.next = !self.nv_x_hi.val();
            } else {
                self.nv_hi.next = !self.nv_x_hi.val() + 1;
            }
            self.neg_vmt.d.next =
                (bit_cast::<32, 16>(self.nv_hi.val()) << 16) | bit_cast::<32, 16>(self.nv_lo.val());
            // result stage R1: saturation (a mux)
            if self.sat.val() {
                self.mag.d.next = self.vel_max.val();
            } else {
                self.mag.d.next = self.div.quotient.val();
            }
            // operand stage 3
            self.edge_ovf.d.next = self.had_edge.q.val() && self.mag_hi.val().any();
            // operand stage 2: one negation; M saturation (a mux)
            self.dp_neg.d.next = self.dp.q.val().get_bit(31);
            // |dp| is a mux: −dp (= prev − cap) is computed beside dp in S1
            if self.dp.q.val().get_bit(31) {
                self.mag_dp.d.next = self.ndp.q.val();
            } else {
                self.mag_dp.d.next = self.dp.q.val();
            }
            if self.had_edge.q.val() {
                self.divisor_r.d.next = self.de.q.val();
            } else {
                self.divisor_r.d.next = self.dt.q.val();
            }
            if self.dp_in_range.val() {
                self.v_m.d.next = self.dp.q.val() << 16;
            } else if self.dp.q.val().get_bit(31) {
                self.v_m.d.next = self.vel_min.val();
            } else {
                self.v_m.d.next = self.vel_max.val();
            }
            // operand stage 1: one subtractor / comparator each
            self.dp.d.next = self.cap_pos.q.val() - self.prev_pos.q.val();
            self.ndp.d.next = self.prev_pos.q.val() - self.cap_pos.q.val();
            self.had_edge.d.next = self.cap_edge.q.val() != self.prev_edge.q.val();
            self.de.d.next = self.cap_edge.q.val() - self.prev_edge.q.val();
            self.dt.d.next = self.cap_tick.q.val() - self.cap_edge.q.val();
            // capture
            if self.capture.val() {
                self.prev_pos.d.next = self.cap_pos.q.val();
                self.prev_edge.d.next = self.cap_edge.q.val();
                self.cap_pos.d.next = self.position.val();
                self.cap_edge.d.next = self.edge_time.val();
                self.cap_tick.d.next = self.now.val();
                self.cap_mode.d.next = self.vel_mode.val();
            }
            // strobes
            self.dn3.d.next = self.dn2.q.val();
            self.dn2.d.next = self.dn1.q.val();
            self.dn1.d.next = self.div.done.val();
            self.st3.d.next = self.st2.q.val();
            self.st2.d.next = self.st1.q.val();
            self.st1.d.next = self.capture.val();
        }
    }
}

impl Clocked for VelocityEstimator {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}
