//! Fast-forward speed: simulated `jcservo_core` cycles per second with
//! `step` (one call per cycle) and with `advance` (one call per run of
//! cycles with constant outputs), on the same piecewise-constant stimulus.
//! Prints both and the ratio; asserts only that both runs end in the same
//! state (bit-identical), never a time.
//!
//! Run: `cargo bench -p jcservo-model --bench fast_forward`
//!
//! ```text
//!  scenario         encoder                      bus
//!  idle             at rest                      OUT_EN write only
//!  slow move        1 edge / 4320 cycles (0.5 rad/s)
//!  slow move + DSP  1 edge / 4320 cycles         per dsp_irq: read POSITION,
//!                                                VELOCITY, STATUS (5-cycle
//!                                                strobes), write DAC_CODE
//!                                                → one DAC frame per period
//!  fast move + DSP  1 edge / 86 cycles (25 rad/s)  same
//! ```
//!
//! The driver is the same for both: it knows when its inputs next change
//! (next encoder edge, next bus strobe edge) and reacts to `dsp_irq`
//! rising, like the co-simulation loop.

use std::collections::VecDeque;
use std::time::Instant;

use jcservo_model::config::CoreConfig;
use jcservo_model::core::{CoreIn, CoreOut, JcservoCore};
use jcservo_model::regs;

/// A bus access: cycles [start, end) with these strobes.
#[derive(Clone, Copy)]
struct Access {
    start: u64,
    end: u64,
    write: bool,
    addr: u8,
    data: u32,
}

struct World {
    edge_period: Option<u64>,
    next_edge: u64,
    count: i64,
    dsp: bool,
    ops: VecDeque<Access>,
    last_irq: bool,
    code: u32,
}

const GRAY: [(bool, bool); 4] = [(false, false), (true, false), (true, true), (false, true)];

impl World {
    fn new(edge_period: Option<u64>, dsp: bool) -> World {
        let mut ops = VecDeque::new();
        ops.push_back(Access {
            start: 100,
            end: 103,
            write: true,
            addr: regs::ADDR_CONTROL,
            data: regs::CONTROL_OUT_EN,
        });
        World {
            edge_period,
            next_edge: edge_period.unwrap_or(u64::MAX),
            count: 0,
            dsp,
            ops,
            last_irq: false,
            code: 0x8000,
        }
    }

    /// Inputs of cycle `c` and the first later cycle they may change.
    fn input(&mut self, c: u64) -> (CoreIn, u64) {
        if let Some(p) = self.edge_period {
            while c >= self.next_edge {
                self.count += 1;
                self.next_edge += p;
            }
        }
        while self.ops.front().is_some_and(|a| a.end <= c) {
            self.ops.pop_front();
        }
        let (a, b) = GRAY[self.count.rem_euclid(4) as usize];
        let mut i = CoreIn {
            rst: c < 4,
            enc_a: a,
            enc_b: b,
            ..CoreIn::default()
        };
        let mut end = self.next_edge;
        if c < 4 {
            end = 4;
        }
        if let Some(op) = self.ops.front() {
            if op.start <= c {
                i.emif_ce_n = false;
                i.emif_ea = op.addr;
                if op.write {
                    // AWE low until the last cycle, then the high sample
                    if c + 1 < op.end {
                        i.emif_awe_n = false;
                        end = end.min(op.end - 1);
                    } else {
                        end = end.min(op.end);
                    }
                    i.emif_ed_in = op.data;
                } else {
                    i.emif_aoe_n = false;
                    i.emif_are_n = false;
                    end = end.min(op.end);
                }
            } else {
                end = end.min(op.start);
            }
        }
        (i, end)
    }

    /// Outputs seen from cycle `c` on.
    fn output(&mut self, c: u64, o: &CoreOut) {
        if o.dsp_irq && !self.last_irq && self.dsp {
            let mut t = c + 10;
            for addr in [regs::ADDR_POSITION, regs::ADDR_VELOCITY, regs::ADDR_STATUS] {
                self.ops.push_back(Access {
                    start: t,
                    end: t + 5,
                    write: false,
                    addr,
                    data: 0,
                });
                t += 8;
            }
            self.code = 0x8000 + (self.code + 97) % 2000;
            self.ops.push_back(Access {
                start: t,
                end: t + 4,
                write: true,
                addr: regs::ADDR_DAC_CODE,
                data: self.code,
            });
        }
        self.last_irq = o.dsp_irq;
    }
}

fn main() {
    let cfg = CoreConfig::default();
    let cycles: u64 = 27_000_000; // 0.3 s simulated
    let scenarios: [(&str, Option<u64>, bool); 4] = [
        ("idle", None, false),
        ("slow move", Some(4320), false),
        ("slow move + DSP", Some(4320), true),
        ("fast move + DSP", Some(86), true),
    ];
    println!(
        "{cycles} cycles ({:.2} s simulated) per run, sample_div {}, sclk_div {}, filter_len {}",
        cycles as f64 / f64::from(cfg.clk_hz),
        cfg.sample_div,
        cfg.sclk_div,
        cfg.filter_len
    );
    println!(
        "{:<17} {:>14} {:>16} {:>8} {:>14} {:>12}",
        "scenario", "step Mcyc/s", "advance Mcyc/s", "ratio", "advance calls", "cycles/call"
    );
    for (name, edge, dsp) in scenarios {
        let mut stepped = JcservoCore::new(&cfg).unwrap();
        let mut w = World::new(edge, dsp);
        let t0 = Instant::now();
        for c in 0..cycles {
            let (i, _) = w.input(c);
            let o = stepped.step(&i);
            w.output(c, &o);
        }
        let t_step = t0.elapsed().as_secs_f64();

        let mut fast = JcservoCore::new(&cfg).unwrap();
        let mut w = World::new(edge, dsp);
        let mut calls = 0u64;
        let t0 = Instant::now();
        let mut c = 0;
        while c < cycles {
            let (i, end) = w.input(c);
            let (n, o) = fast.advance(&i, end.min(cycles) - c);
            w.output(c, &o);
            c += n;
            calls += 1;
        }
        let t_fast = t0.elapsed().as_secs_f64();
        assert!(fast == stepped, "{name}: advance and step diverged");
        let rate = |t: f64| cycles as f64 / t / 1e6;
        println!(
            "{name:<17} {:>14.1} {:>16.1} {:>7.1}x {calls:>14} {:>12.1}",
            rate(t_step),
            rate(t_fast),
            t_step / t_fast,
            cycles as f64 / calls as f64
        );
    }
    println!(
        "(real time = {:.0} M cycles/s)",
        f64::from(cfg.clk_hz) / 1e6
    );
}
