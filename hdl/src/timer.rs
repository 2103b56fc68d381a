//! Sample timer, the rust-hdl twin of [`jcservo_model::timer`]: `capture`
//! is high in the cycle `count == sample_div − 1`; `count` wraps to 0 there
//! and after reset. `capture` comes from the register `cap_r`, computed one
//! cycle ahead (`count == sample_div − 2`), as in the model.

use rust_hdl::prelude::*;

use jcservo_model::sampler::{check_sample_div, SamplerParamError};

use crate::harness::Clocked;

/// Sample timer (24-bit counter: sample_div ≤ 2²⁴).
#[derive(LogicBlock)]
pub struct SampleTimer {
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous reset.
    pub rst: Signal<In, Bit>,
    /// One-cycle pulse closing a sample window.
    pub capture: Signal<Out, Bit>,
    /// Cycles since the last `capture` (or reset), 0..=sample_div − 1.
    count: DFF<Bits<24>>,
    /// The `capture` pulse, registered: set in the cycle `count` = sample_div − 2.
    cap_r: DFF<Bit>,
    /// The count one cycle before the window closes (sample_div − 2).
    last_m1: Constant<Bits<24>>,
}

impl SampleTimer {
    /// `sample_div`: power of two in 64..=2²⁴.
    pub fn new(sample_div: u32) -> Result<SampleTimer, SamplerParamError> {
        check_sample_div(sample_div)?;
        Ok(SampleTimer {
            clock: Default::default(),
            rst: Default::default(),
            capture: Default::default(),
            count: Default::default(),
            cap_r: Default::default(),
            last_m1: Constant::new(((sample_div - 2) as u64).into()),
        })
    }
}

impl Logic for SampleTimer {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, count, cap_r);
        self.capture.next = self.cap_r.q.val();
        if self.rst.val() || self.cap_r.q.val() {
            self.count.d.next = 0.into();
            self.cap_r.d.next = false;
        } else {
            self.count.d.next = self.count.q.val() + 1;
            self.cap_r.d.next = self.count.q.val() == self.last_m1.val();
        }
    }
}

impl Clocked for SampleTimer {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}
