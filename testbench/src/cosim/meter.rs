//! What the DAC updates of a run measure ([`UpdateMeter`]): the
//! interrupt-to-update latency of each written code, and the codes' offset
//! from midscale and step between updates.
//!
//! ```text
//!  irq_k ── … ── DAC_CODE write starts (wr) ── … ── SYNC↑ of the next update after wr
//!    └──────────────────── latency of sample k ───────────┘
//! ```
//!
//! A sample's latency is measured at the first update frame that
//! completes after its write started; a sample whose frame never came
//! (the next write replaced it first) is not measured.

use serde::Serialize;

use crate::fpga::DacFrame;

/// Interrupt-to-DAC-update latency, µs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Latency {
    /// Shortest.
    pub min_us: Option<f64>,
    /// Mean.
    pub mean_us: Option<f64>,
    /// Longest.
    pub max_us: Option<f64>,
    /// Samples measured.
    pub count: u64,
}

/// The meter.
#[derive(Debug, Clone, Default)]
pub(crate) struct UpdateMeter {
    /// (irq cycle, write cycle) of the code waiting for its frame.
    pending: Option<(u64, u64)>,
    lat: Latency,
    sum_us: f64,
    last_code: Option<u32>,
    max_offset: u32,
    max_step: u32,
}

impl UpdateMeter {
    /// The interrupt at `irq` started writing a code in cycle `wr`.
    pub(crate) fn wrote(&mut self, irq: u64, wr: u64) {
        self.pending = Some((irq, wr));
    }

    /// A write-and-update frame completed in cycle `c`, on a clock at
    /// `clock_hz`.
    pub(crate) fn update(&mut self, c: u64, f: &DacFrame, clock_hz: f64) {
        let code = u32::from(f.data);
        self.max_offset = self.max_offset.max(code.abs_diff(0x8000));
        if let Some(l) = self.last_code {
            self.max_step = self.max_step.max(code.abs_diff(l));
        }
        self.last_code = Some(code);
        match self.pending {
            Some((irq, wr)) if c > wr => {
                let us = (c - irq) as f64 / clock_hz * 1e6;
                let l = &mut self.lat;
                l.min_us = Some(l.min_us.map_or(us, |m| m.min(us)));
                l.max_us = Some(l.max_us.map_or(us, |m| m.max(us)));
                self.sum_us += us;
                l.count += 1;
                self.pending = None;
            }
            _ => {}
        }
    }

    /// The latency over the run (the mean over the samples measured).
    pub(crate) fn latency(&self) -> Latency {
        Latency {
            mean_us: (self.lat.count > 0).then(|| self.sum_us / self.lat.count as f64),
            ..self.lat
        }
    }

    /// Largest |code − 0x8000| of an update.
    pub(crate) fn max_code_offset(&self) -> u32 {
        self.max_offset
    }

    /// Largest change between consecutive updates' codes.
    pub(crate) fn max_code_step(&self) -> u32 {
        self.max_step
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(data: u16) -> DacFrame {
        DacFrame {
            cycle: 0,
            cmd: jcservo_regs::DAC_CMD_WRITE_UPDATE,
            data,
            lead: 0,
        }
    }

    #[test]
    fn latency_is_measured_at_the_first_update_after_the_write() {
        let mut m = UpdateMeter::default();
        m.update(50, &frame(0x8000), 1e6); // nothing pending
        m.wrote(100, 200);
        m.update(200, &frame(0x8010), 1e6); // not after the write
        m.update(250, &frame(0x7FF0), 1e6); // 150 cycles = 150 µs
        m.update(300, &frame(0x8000), 1e6); // taken already
        m.wrote(1000, 1010);
        m.update(1050, &frame(0x8000), 1e6); // 50 µs
        let l = m.latency();
        assert_eq!((l.min_us, l.max_us, l.count), (Some(50.0), Some(150.0), 2));
        assert_eq!(l.mean_us, Some(100.0));
        assert_eq!(m.max_code_offset(), 0x10);
        assert_eq!(m.max_code_step(), 0x20);
    }

    #[test]
    fn no_sample_no_latency() {
        let l = UpdateMeter::default().latency();
        assert_eq!(l, Latency::default());
    }
}
