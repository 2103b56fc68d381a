//! The loop faults of a run in time order of onset ([`FaultSchedule`]):
//! each acts once, at the first interrupt at or after its time.
//!
//! ```text
//!  interrupt at t_k ──► due(t_k) ──► None                   the DSP hangs (from its onset on, for good)
//!                                └─► Some(Due { nan, rearm }) the handler runs, with these faults now
//! ```

use super::config::LoopFault;

/// What the faults ask of one interrupt whose handler runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Due {
    /// The law's measurement is NaN in this interrupt.
    pub(crate) nan: bool,
    /// The firmware re-arms a faulted output first.
    pub(crate) rearm: bool,
}

/// The faults not yet applied, and whether the DSP hangs.
#[derive(Debug, Clone)]
pub(crate) struct FaultSchedule {
    pending: Vec<LoopFault>,
    hung: bool,
}

/// A fault's onset, s.
fn onset(f: &LoopFault) -> f64 {
    match *f {
        LoopFault::DspHang { at } | LoopFault::LawNan { at } | LoopFault::Rearm { at } => at,
    }
}

impl FaultSchedule {
    /// The schedule of `faults`.
    pub(crate) fn new(faults: &[LoopFault]) -> Self {
        Self {
            pending: faults.to_vec(),
            hung: false,
        }
    }

    /// The interrupt at `t` s: the faults due now are applied; `None` when
    /// the DSP hangs (the handler does not run), else what this handler
    /// run must do.
    pub(crate) fn due(&mut self, t: f64) -> Option<Due> {
        let mut due = Due::default();
        self.pending.retain(|f| {
            if t < onset(f) {
                return true;
            }
            match f {
                LoopFault::DspHang { .. } => self.hung = true,
                LoopFault::LawNan { .. } => due.nan = true,
                LoopFault::Rearm { .. } => due.rearm = true,
            }
            false
        });
        (!self.hung).then_some(due)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_fault_acts_once_and_a_hang_stays() {
        let mut s = FaultSchedule::new(&[
            LoopFault::LawNan { at: 0.1 },
            LoopFault::Rearm { at: 0.1 },
            LoopFault::LawNan { at: 0.3 },
            LoopFault::DspHang { at: 0.5 },
        ]);
        assert_eq!(s.due(0.0), Some(Due::default()));
        let both = Due {
            nan: true,
            rearm: true,
        };
        assert_eq!(
            s.due(0.2),
            Some(both),
            "both at the first interrupt after 0.1"
        );
        assert_eq!(s.due(0.25), Some(Due::default()), "once");
        assert_eq!(s.due(0.3).map(|d| d.nan), Some(true), "at its time exactly");
        assert_eq!(s.due(0.5), None);
        assert_eq!(s.due(9.0), None, "a hang stays");
    }
}
