//! The rows of a co-simulation in the making ([`Rows`]): row k opens at
//! interrupt k (the plant state, what the handler computed and the raw
//! registers) and is finished at interrupt k + 1, which brings the plant's
//! mean acceleration and the mean disturbance over [t_k, t_k+1).
//!
//! ```text
//!  interrupt k:    close(t_k, ω_k, d̄) ─► row k−1 done ─► kept when (k−1) mod every = 0
//!                  open(row k, ω_k, regs k)
//!  interrupt k+1:  close(…)           ─► row k done …
//! ```
//!
//! The step row and its raw side are kept together, so both traces hold
//! the same rows (every `record_every`-th finished one).

use super::regs::{RegRow, RegTrace};
use crate::closed_loop::{Row, Trace};

/// Row k, open until interrupt k + 1.
struct Open {
    row: Row,
    /// θ̇ at t_k, rad/s.
    omega: f64,
    regs: RegRow,
}

/// The rows kept and the open one.
pub(crate) struct Rows {
    trace: Trace,
    regs: RegTrace,
    open: Option<Open>,
    /// Rows finished so far.
    done: usize,
    every: usize,
}

impl Rows {
    /// Keeps every `trace.every`-th row of about `n_est` in `trace` (empty).
    pub(crate) fn new(mut trace: Trace, every: u32, n_est: usize) -> Self {
        let every = every.max(1) as usize;
        trace.reserve((n_est / every).min(1 << 21));
        Self {
            trace,
            regs: RegTrace::default(),
            open: None,
            done: 0,
            every,
        }
    }

    /// The interrupt at `t` s with the plant at θ̇ = `omega` and a mean
    /// disturbance `d_mean` since the last: finishes the open row.
    pub(crate) fn close(&mut self, t: f64, omega: f64, d_mean: f64) {
        let Some(mut o) = self.open.take() else {
            return;
        };
        o.row.acc = (omega - o.omega) / (t - o.row.t);
        o.row.d = d_mean;
        if self.done.is_multiple_of(self.every) {
            self.trace.push(&o.row);
            self.regs.push(&o.regs);
        }
        self.done += 1;
    }

    /// Opens the next row: its step side, θ̇ at its start and its raw side.
    pub(crate) fn open(&mut self, row: Row, omega: f64, regs: RegRow) {
        self.open = Some(Open { row, omega, regs });
    }

    /// Rows finished so far.
    pub(crate) fn done(&self) -> usize {
        self.done
    }

    /// The kept rows (a row still open is dropped).
    pub(crate) fn finish(self) -> (Trace, RegTrace) {
        (self.trace, self.regs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64) -> Row {
        Row {
            t,
            ..Row::default()
        }
    }

    #[test]
    fn a_row_is_finished_by_the_next_interrupt_and_every_nth_kept() {
        let mut rows = Rows::new(Trace::new(0.1, 2, 0.0, None), 2, 10);
        rows.close(0.0, 0.0, 9.0); // nothing open
        for k in 0..5u32 {
            let t = f64::from(k) * 0.1;
            let omega = f64::from(k * k);
            rows.close(t, omega, f64::from(k));
            let regs = RegRow {
                irq_cycle: u64::from(k),
                ..RegRow::default()
            };
            rows.open(row(t), omega, regs);
        }
        assert_eq!(rows.done(), 4);
        let (tr, regs) = rows.finish();
        // rows 0 and 2 kept; row 4 still open
        assert_eq!(tr.len(), 2);
        assert_eq!(regs.irq_cycle, [0, 2]);
        assert!((tr.acc[0] - 10.0).abs() < 1e-9, "(1 − 0)/0.1");
        assert!((tr.acc[1] - 50.0).abs() < 1e-9, "(9 − 4)/0.1");
        assert_eq!(tr.d, [1.0, 3.0]);
    }
}
