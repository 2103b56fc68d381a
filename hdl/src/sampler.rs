//! Sampler (timer + velocity estimator + coherent snapshot + `dsp_irq`), the
//! rust-hdl twin of [`jcservo_model::sampler`]; timeline and exact rules are
//! documented there.
//!
//! ```text
//!  SampleTimer ─capture─► VelocityEstimator ─done─► snap_* regs, tick_r, irq_cnt
//!                         (count, edge_time, now, vel_mode)
//!  position ─capture─► cap_pos ─done─► snap_pos
//! ```
//!
//! The estimator measures the encoder's `count` (never zeroed by the
//! index, SPEC §2.2); POSITION's snapshot is `position` latched beside it
//! in `cap_pos` at the same capture.
//!
//! Timing: `dsp_irq = irq_cnt ≠ 0` comes from the flip-flop
//! `irq_nz`, kept equal to `irq_cnt ≠ 0` one edge ahead (`← 1` on a reload,
//! as `irq_cycles ≥ 4`; `← irq_cnt ≠ 1` while counting down), so neither
//! the output nor the decrement enable has a 24-input OR. The decrement of
//! `irq_cnt` and the increment of `snap_count` are split in halves, the high
//! half stepping when the low half wraps (a borrow/carry select on a
//! zero/all-ones test), so no carry chain exceeds 16 bits.

use rust_hdl::prelude::*;

use jcservo_model::sampler::{check_params, SamplerParamError};

use crate::harness::Clocked;
use crate::timer::SampleTimer;
use crate::velocity::VelocityEstimator;

/// The sampler composite.
#[derive(LogicBlock)]
pub struct Sampler {
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous reset.
    pub rst: Signal<In, Bit>,
    /// Encoder position (bits of the i32 count): POSITION.
    pub position: Signal<In, Bits<32>>,
    /// The encoder's count (as `position`, never zeroed): the velocity's.
    pub count: Signal<In, Bits<32>>,
    /// Timestamp of the last counted edge.
    pub edge_time: Signal<In, Bits<32>>,
    /// Free-running cycle timestamp.
    pub now: Signal<In, Bits<32>>,
    /// CONTROL.VEL_MODE: 0 M, 1 M/T.
    pub vel_mode: Signal<In, Bit>,
    /// POSITION snapshot.
    pub snap_position: Signal<Out, Bits<32>>,
    /// VELOCITY snapshot (Q16.16 bits).
    pub snap_velocity: Signal<Out, Bits<32>>,
    /// SAMPLE_COUNT snapshot.
    pub snap_sample_count: Signal<Out, Bits<32>>,
    /// EDGE_TIME snapshot.
    pub snap_edge_time: Signal<Out, Bits<32>>,
    /// TICK_TIME snapshot.
    pub snap_tick_time: Signal<Out, Bits<32>>,
    /// One-cycle pulse: first cycle with the new snapshots.
    pub tick: Signal<Out, Bit>,
    /// DSP interrupt, `irq_cycles` cycles from `tick`.
    pub dsp_irq: Signal<Out, Bit>,
    /// The sample timer.
    pub timer: SampleTimer,
    /// The velocity estimator.
    pub est: VelocityEstimator,
    /// Cycles `dsp_irq` stays high from `tick` (reload value of `irq_cnt`).
    irq_cycles: Constant<Bits<24>>,
    /// POSITION latched at capture, beside the estimator's capture of `count`.
    cap_pos: DFF<Bits<32>>,
    /// POSITION snapshot (`snap_position`), loaded when the velocity is published.
    snap_pos: DFF<Bits<32>>,
    /// SAMPLE_COUNT snapshot: sample ticks since reset (wrapping u32).
    snap_count: DFF<Bits<32>>,
    /// EDGE_TIME snapshot: the last-edge timestamp of the capture, cycles.
    snap_edge: DFF<Bits<32>>,
    /// TICK_TIME snapshot: the timestamp `now` of the capture, cycles.
    snap_tick: DFF<Bits<32>>,
    /// First cycle with the new snapshots (the `tick` output).
    tick_r: DFF<Bit>,
    /// Cycles of `dsp_irq` still to go, reloaded with `irq_cycles` at each tick.
    irq_cnt: DFF<Bits<24>>,
    /// `irq_cnt` ≠ 0, one edge ahead: drives `dsp_irq` and enables the decrement.
    irq_nz: DFF<Bit>,
    /// `irq_cnt` bits 11:0.
    ///
    /// The two counters are stepped in halves (see the module docs).
    ic_lo: Signal<Local, Bits<12>>,
    /// `irq_cnt` bits 23:12.
    ic_hi: Signal<Local, Bits<12>>,
    /// Next `irq_cnt` bits 23:12: decremented when the low half is 0 (borrow).
    ic_hi_n: Signal<Local, Bits<12>>,
    /// `irq_cnt` − 1, from the halves.
    ic_dec: Signal<Local, Bits<24>>,
    /// `snap_count` bits 15:0.
    sc_lo: Signal<Local, Bits<16>>,
    /// `snap_count` bits 31:16.
    sc_hi: Signal<Local, Bits<16>>,
    /// Next `snap_count` bits 31:16: incremented when the low half is all ones.
    sc_hi_n: Signal<Local, Bits<16>>,
    /// `snap_count` + 1, from the halves.
    sc_inc: Signal<Local, Bits<32>>,
}

impl Sampler {
    /// Same parameters and checks as the model's `Sampler::new`.
    pub fn new(
        sample_div: u32,
        irq_cycles: u32,
        standstill_periods: u32,
        vel_count_bits: u32,
    ) -> Result<Sampler, SamplerParamError> {
        check_params(sample_div, irq_cycles, standstill_periods, vel_count_bits)?;
        Ok(Sampler {
            clock: Default::default(),
            rst: Default::default(),
            position: Default::default(),
            count: Default::default(),
            edge_time: Default::default(),
            now: Default::default(),
            vel_mode: Default::default(),
            snap_position: Default::default(),
            snap_velocity: Default::default(),
            snap_sample_count: Default::default(),
            snap_edge_time: Default::default(),
            snap_tick_time: Default::default(),
            tick: Default::default(),
            dsp_irq: Default::default(),
            timer: SampleTimer::new(sample_div)?,
            est: VelocityEstimator::new(sample_div, standstill_periods, vel_count_bits)?,
            irq_cycles: Constant::new((irq_cycles as u64).into()),
            cap_pos: Default::default(),
            snap_pos: Default::default(),
            snap_count: Default::default(),
            snap_edge: Default::default(),
            snap_tick: Default::default(),
            tick_r: Default::default(),
            irq_cnt: Default::default(),
            irq_nz: Default::default(),
            ic_lo: Default::default(),
            ic_hi: Default::default(),
            ic_hi_n: Default::default(),
            ic_dec: Default::default(),
            sc_lo: Default::default(),
            sc_hi: Default::default(),
            sc_hi_n: Default::default(),
            sc_inc: Default::default(),
        })
    }
}

impl Sampler {
    /// The sampler of a core configuration, as the model's
    /// `Sampler::from_config`.
    pub fn from_config(
        cfg: &jcservo_model::config::CoreConfig,
    ) -> Result<Sampler, SamplerParamError> {
        Sampler::new(
            cfg.sample_div,
            cfg.irq_cycles,
            cfg.standstill_periods,
            u32::from(cfg.vel_count_bits),
        )
    }
}

impl Logic for Sampler {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, cap_pos, snap_pos, snap_count, snap_edge, snap_tick, tick_r, irq_cnt,
            irq_nz
        );
        // --- sub-blocks ---
        self.timer.clock.next = self.clock.val();
        self.timer.rst.next = self.rst.val();
        self.est.clock.next = self.clock.val();
        self.est.rst.next = self.rst.val();
        self.est.capture.next = self.timer.capture.val();
        self.est.position.next = self.count.val();
        self.est.edge_time.next = self.edge_time.val();
        self.est.now.next = self.now.val();
        self.est.vel_mode.next = self.vel_mode.val();
        // --- outputs ---
        self.snap_position.next = self.snap_pos.q.val();
        self.snap_velocity.next = self.est.velocity.val();
        self.snap_sample_count.next = self.snap_count.q.val();
        self.snap_edge_time.next = self.snap_edge.q.val();
        self.snap_tick_time.next = self.snap_tick.q.val();
        self.tick.next = self.tick_r.q.val();
        self.dsp_irq.next = self.irq_nz.q.val();
        // --- the counters' next values, in halves ---
        self.ic_lo.next = self.irq_cnt.q.val().get_bits::<12>(0);
        self.ic_hi.next = self.irq_cnt.q.val().get_bits::<12>(12);
        if self.ic_lo.val().any() {
            self.ic_hi_n.next = self.ic_hi.val();
        } else {
            self.ic_hi_n.next = self.ic_hi.val() - 1;
        }
        self.ic_dec.next = (bit_cast::<24, 12>(self.ic_hi_n.val()) << 12)
            | bit_cast::<24, 12>(self.ic_lo.val() - 1);
        self.sc_lo.next = self.snap_count.q.val().get_bits::<16>(0);
        self.sc_hi.next = self.snap_count.q.val().get_bits::<16>(16);
        if self.sc_lo.val().all() {
            self.sc_hi_n.next = self.sc_hi.val() + 1;
        } else {
            self.sc_hi_n.next = self.sc_hi.val();
        }
        self.sc_inc.next = (bit_cast::<32, 16>(self.sc_hi_n.val()) << 16)
            | bit_cast::<32, 16>(self.sc_lo.val() + 1);
        // --- registers ---
        if self.timer.capture.val() {
            self.cap_pos.d.next = self.position.val();
        }
        if self.rst.val() {
            self.cap_pos.d.next = 0.into();
            self.snap_pos.d.next = 0.into();
            self.snap_count.d.next = 0.into();
            self.snap_edge.d.next = 0.into();
            self.snap_tick.d.next = 0.into();
            self.tick_r.d.next = false;
            self.irq_cnt.d.next = 0.into();
            self.irq_nz.d.next = false;
        } else if self.est.done.val() {
            self.snap_pos.d.next = self.cap_pos.q.val();
            self.snap_count.d.next = self.sc_inc.val();
            self.snap_edge.d.next = self.est.cap_edge_time.val();
            self.snap_tick.d.next = self.est.cap_tick_time.val();
            self.tick_r.d.next = true;
            self.irq_cnt.d.next = self.irq_cycles.val();
            self.irq_nz.d.next = true;
        } else {
            self.tick_r.d.next = false;
            if self.irq_nz.q.val() {
                self.irq_cnt.d.next = self.ic_dec.val();
                self.irq_nz.d.next = self.irq_cnt.q.val() != 1;
            }
        }
    }
}

impl Clocked for Sampler {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}
