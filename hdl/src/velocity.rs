//! Velocity estimator (M and M/T, Q16.16 counts per period), the rust-hdl
//! twin of [`jcservo_model::velocity`]; the exact rule, the timeline and the
//! error bounds are documented there.
//!
//! ```text
//! capture ─► cap_*/prev_* regs ─► start_r ─► Divider (32 cycles) ─► done
//!                                                                     │
//!   M:   Δp<<16 (saturated)            ┐                              ▼
//!   M/T: ±q, min(|V_MT|, q) or 0       ┴─ vel_mode ─► velocity_r, vmt, idle, ref
//! ```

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
    shift: Constant<Bits<8>>,
    standstill: Constant<Bits<32>>,
    count_mask: Constant<Bits<32>>,
    ovf_mask: Constant<Bits<32>>,
    vel_max: Constant<Bits<32>>,
    vel_min: Constant<Bits<32>>,
    // registers
    cap_pos: DFF<Bits<32>>,
    cap_edge: DFF<Bits<32>>,
    cap_tick: DFF<Bits<32>>,
    cap_mode: DFF<Bit>,
    prev_pos: DFF<Bits<32>>,
    prev_edge: DFF<Bits<32>>,
    start_r: DFF<Bit>,
    vmt: DFF<Bits<32>>,
    idle: DFF<Bits<32>>,
    ref_valid: DFF<Bit>,
    velocity_r: DFF<Bits<32>>,
    // combinational
    dp: Signal<Local, Bits<32>>,
    dp_neg: Signal<Local, Bit>,
    had_edge: Signal<Local, Bit>,
    mag_dp: Signal<Local, Bits<32>>,
    num_ovf: Signal<Local, Bit>,
    num: Signal<Local, Bits<32>>,
    num64: Signal<Local, Bits<64>>,
    dp_hi: Signal<Local, Bits<17>>,
    dp_in_range: Signal<Local, Bit>,
    v_m: Signal<Local, Bits<32>>,
    sat: Signal<Local, Bit>,
    mag: Signal<Local, Bits<32>>,
    mt_edge: Signal<Local, Bits<32>>,
    vmt_neg: Signal<Local, Bit>,
    vmt_abs: Signal<Local, Bits<32>>,
    vmt_min: Signal<Local, Bits<32>>,
    decayed: Signal<Local, Bits<32>>,
    idle1: Signal<Local, Bits<32>>,
    vmt_new: Signal<Local, Bits<32>>,
    idle_new: Signal<Local, Bits<32>>,
    ref_new: Signal<Local, Bit>,
    mag_hi: Signal<Local, Bits<32>>,
    edge_ovf: Signal<Local, Bit>,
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
        // |Δp| must fit vel_count_bits − 1 magnitude bits
        let mask = (1u64 << (vel_count_bits - 1)) - 1;
        Ok(VelocityEstimator {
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
            start_r: Default::default(),
            vmt: Default::default(),
            idle: Default::default(),
            ref_valid: Default::default(),
            velocity_r: Default::default(),
            dp: Default::default(),
            dp_neg: Default::default(),
            had_edge: Default::default(),
            mag_dp: Default::default(),
            num_ovf: Default::default(),
            num: Default::default(),
            num64: Default::default(),
            dp_hi: Default::default(),
            dp_in_range: Default::default(),
            v_m: Default::default(),
            sat: Default::default(),
            mag: Default::default(),
            mt_edge: Default::default(),
            vmt_neg: Default::default(),
            vmt_abs: Default::default(),
            vmt_min: Default::default(),
            decayed: Default::default(),
            idle1: Default::default(),
            vmt_new: Default::default(),
            idle_new: Default::default(),
            ref_new: Default::default(),
            mag_hi: Default::default(),
            edge_ovf: Default::default(),
        })
    }
}

impl Logic for VelocityEstimator {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, cap_pos, cap_edge, cap_tick, cap_mode, prev_pos, prev_edge, start_r, vmt,
            idle, ref_valid, velocity_r
        );
        // --- outputs ---
        self.done.next = self.div.done.val();
        self.velocity.next = self.velocity_r.q.val();
        self.cap_position.next = self.cap_pos.q.val();
        self.cap_edge_time.next = self.cap_edge.q.val();
        self.cap_tick_time.next = self.cap_tick.q.val();

        // --- divider operands ---
        self.dp.next = self.cap_pos.q.val() - self.prev_pos.q.val();
        self.dp_neg.next = self.dp.val().get_bit(31);
        self.had_edge.next = self.cap_edge.q.val() != self.prev_edge.q.val();
        if self.dp_neg.val() {
            self.mag_dp.next = !self.dp.val() + 1;
        } else {
            self.mag_dp.next = self.dp.val();
        }
        self.mag_hi.next = self.mag_dp.val() & self.ovf_mask.val();
        self.num_ovf.next = self.mag_hi.val().any();
        if self.had_edge.val() {
            self.num.next = self.mag_dp.val() & self.count_mask.val();
            self.div.divisor.next = self.cap_edge.q.val() - self.prev_edge.q.val();
        } else {
            self.num.next = 1.into();
            self.div.divisor.next = self.cap_tick.q.val() - self.cap_edge.q.val();
        }
        self.num64.next = bit_cast::<64, 32>(self.num.val());
        self.div.dividend.next = self.num64.val() << self.shift.val();
        self.div.start.next = self.start_r.q.val();
        self.div.rst.next = self.rst.val();
        self.div.clock.next = self.clock.val();

        // --- M: Δp << 16, saturated ---
        self.dp_hi.next = self.dp.val().get_bits::<17>(15);
        self.dp_in_range.next = self.dp_hi.val().all() || !self.dp_hi.val().any();
        if self.dp_in_range.val() {
            self.v_m.next = self.dp.val() << 16;
        } else if self.dp_neg.val() {
            self.v_m.next = self.vel_min.val();
        } else {
            self.v_m.next = self.vel_max.val();
        }

        // --- M/T magnitude, signs, decay ---
        self.edge_ovf.next = self.had_edge.val() && self.num_ovf.val();
        self.sat.next =
            self.div.overflow.val() || self.div.quotient.val().get_bit(31) || self.edge_ovf.val();
        if self.sat.val() {
            self.mag.next = self.vel_max.val();
        } else {
            self.mag.next = self.div.quotient.val();
        }
        if self.dp_neg.val() {
            self.mt_edge.next = !self.mag.val() + 1;
        } else {
            self.mt_edge.next = self.mag.val();
        }
        self.vmt_neg.next = self.vmt.q.val().get_bit(31);
        if self.vmt_neg.val() {
            self.vmt_abs.next = !self.vmt.q.val() + 1;
        } else {
            self.vmt_abs.next = self.vmt.q.val();
        }
        if self.vmt_abs.val() < self.mag.val() {
            self.vmt_min.next = self.vmt_abs.val();
        } else {
            self.vmt_min.next = self.mag.val();
        }
        if self.vmt_neg.val() {
            self.decayed.next = !self.vmt_min.val() + 1;
        } else {
            self.decayed.next = self.vmt_min.val();
        }
        self.idle1.next = self.idle.q.val() + 1;
        if self.had_edge.val() {
            self.idle_new.next = 0.into();
            self.ref_new.next = true;
            if self.ref_valid.q.val() {
                self.vmt_new.next = self.mt_edge.val();
            } else {
                self.vmt_new.next = 0.into();
            }
        } else if self.idle1.val() >= self.standstill.val() {
            self.idle_new.next = self.standstill.val();
            self.ref_new.next = false;
            self.vmt_new.next = 0.into();
        } else {
            self.idle_new.next = self.idle1.val();
            self.ref_new.next = self.ref_valid.q.val();
            self.vmt_new.next = self.decayed.val();
        }

        // --- registers ---
        if self.rst.val() {
            self.cap_pos.d.next = 0.into();
            self.cap_edge.d.next = 0.into();
            self.cap_tick.d.next = 0.into();
            self.cap_mode.d.next = false;
            self.prev_pos.d.next = 0.into();
            self.prev_edge.d.next = 0.into();
            self.start_r.d.next = false;
            self.vmt.d.next = 0.into();
            self.idle.d.next = 0.into();
            self.ref_valid.d.next = false;
            self.velocity_r.d.next = 0.into();
        } else {
            if self.div.done.val() {
                self.idle.d.next = self.idle_new.val();
                self.ref_valid.d.next = self.ref_new.val();
                self.vmt.d.next = self.vmt_new.val();
                if self.cap_mode.q.val() {
                    self.velocity_r.d.next = self.vmt_new.val();
                } else {
                    self.velocity_r.d.next = self.v_m.val();
                }
            }
            if self.capture.val() {
                self.prev_pos.d.next = self.cap_pos.q.val();
                self.prev_edge.d.next = self.cap_edge.q.val();
                self.cap_pos.d.next = self.position.val();
                self.cap_edge.d.next = self.edge_time.val();
                self.cap_tick.d.next = self.now.val();
                self.cap_mode.d.next = self.vel_mode.val();
            }
            self.start_r.d.next = self.capture.val();
        }
    }
}

impl Clocked for VelocityEstimator {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}
