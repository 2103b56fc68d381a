//! Model speed: simulated `jcservo_core` cycles per second under realistic
//! encoder motion and DSP-like bus traffic. Prints figures; asserts nothing.
//!
//! Run: `cargo bench -p jcservo-model --bench core_cycles`
//!
//! Stimulus: θ(t) = 2 rad · sin(2π·2 Hz·t) (peak 25 rad/s, about 1 Mcounts/s),
//! at every `dsp_irq` the "DSP" reads POSITION, VELOCITY, STATUS (4-cycle
//! strobes) and writes DAC_CODE, so the watchdog stays fed and a DAC frame
//! goes out every period.

use std::f64::consts::TAU;
use std::time::Instant;

use jcservo_model::config::{CoreConfig, COUNTS_PER_REV};
use jcservo_model::core::{CoreIn, JcservoCore};
use jcservo_model::regs;

/// A scripted bus: (cycle offset after irq, ce_n, are_n, awe_n, addr, data).
fn bus_script() -> Vec<(u32, bool, bool, bool, u8, u32)> {
    let mut v = Vec::new();
    let mut t = 10;
    for a in [regs::ADDR_POSITION, regs::ADDR_VELOCITY, regs::ADDR_STATUS] {
        for k in 0..5 {
            v.push((t + k, false, false, true, a, 0));
        }
        t += 8;
    }
    for k in 0..3 {
        v.push((
            t + k,
            false,
            true,
            false,
            regs::ADDR_DAC_CODE,
            0x8000 + 1000,
        ));
    }
    v
}

fn main() {
    let cfg = CoreConfig::default();
    let mut core = JcservoCore::new(&cfg).unwrap();
    let script = bus_script();
    let cycles: u64 = 90_000_000; // one simulated second
    let dt = 1.0 / cfg.clk_hz as f64;
    let counts_per_rad = COUNTS_PER_REV as f64 / TAU;
    let gray = [(false, false), (true, false), (true, true), (false, true)];
    let mut since_irq = u32::MAX;
    let mut last_irq = false;
    let mut pc = 0usize;
    let mut sink = 0u64;
    let start = Instant::now();
    for c in 0..cycles {
        let theta = 2.0 * (TAU * 2.0 * c as f64 * dt).sin();
        let count = (theta * counts_per_rad).floor() as i64;
        let (a, b) = gray[count.rem_euclid(4) as usize];
        let mut i = CoreIn {
            rst: c < 4,
            enc_a: a,
            enc_b: b,
            ..CoreIn::default()
        };
        if since_irq != u32::MAX {
            while pc < script.len() && script[pc].0 < since_irq {
                pc += 1;
            }
            if pc < script.len() && script[pc].0 == since_irq {
                let (_, ce, re, we, addr, data) = script[pc];
                i.emif_ce_n = ce;
                i.emif_aoe_n = re;
                i.emif_are_n = re;
                i.emif_awe_n = we;
                i.emif_ea = addr;
                i.emif_ed_in = data;
            }
            since_irq += 1;
        }
        if c == 100 {
            // OUT_EN on.
            i.emif_ce_n = false;
            i.emif_awe_n = false;
            i.emif_ea = regs::ADDR_CONTROL;
            i.emif_ed_in = regs::CONTROL_OUT_EN;
        }
        let o = core.step(&i);
        if o.dsp_irq && !last_irq {
            since_irq = 0;
            pc = 0;
        }
        last_irq = o.dsp_irq;
        sink = sink.wrapping_add(u64::from(o.emif_ed_out) ^ o.dac_sdin as u64);
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "jcservo_core model: {cycles} cycles in {secs:.3} s = {:.2} M cycles/s ({:.2}x real time at 90 MHz) [checksum {sink:x}]",
        cycles as f64 / secs / 1e6,
        cycles as f64 / secs / cfg.clk_hz as f64
    );
}
