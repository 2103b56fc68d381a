//! `CoreCycle`: a `Box<dyn CoreCycle>` holding the model and the plain
//! model, driven with the same stimulus, agree on every output and probe in
//! every cycle, and the stimulus exercises the bus, the DAC and the irq.

use jcservo_model::config::CoreConfig;
use jcservo_model::core::{CoreIn, JcservoCore};
use jcservo_model::cycle::CoreCycle;
use jcservo_model::regs;

/// Deterministic stimulus: reset, bus writes and reads, encoder motion
/// with a few illegal two-step jumps.
fn stimulus(cycles: u64) -> Vec<CoreIn> {
    let mut rng = fastrand::Rng::with_seed(0x2545_F491_4F6C_DD1D);
    let mut rnd = move || rng.u64(..);
    let gray = [(false, false), (true, false), (true, true), (false, true)];
    let mut count: i64 = 0;
    let mut out = Vec::with_capacity(cycles as usize);
    for c in 0..cycles {
        let r = rnd();
        if c % 37 == 0 {
            count += if r & 1 == 0 { 1 } else { -1 };
        }
        if r % 4000 == 0 {
            count += 2; // illegal transition
        }
        let (enc_a, enc_b) = gray[count.rem_euclid(4) as usize];
        let mut i = CoreIn {
            rst: c < 3,
            enc_a,
            enc_b,
            ..CoreIn::default()
        };
        // a bus access every 64 cycles, 4 cycles long
        let slot = (c / 64) % 4;
        if c > 10 && c % 64 < 4 {
            i.emif_ce_n = false;
            match slot {
                0 => {
                    i.emif_awe_n = false;
                    i.emif_ea = regs::ADDR_CONTROL;
                    i.emif_ed_in = regs::CONTROL_OUT_EN;
                }
                1 => {
                    i.emif_awe_n = false;
                    i.emif_ea = regs::ADDR_DAC_CODE;
                    i.emif_ed_in = 0x8000 + (r as u32 & 0xFFF);
                }
                _ => {
                    i.emif_are_n = false;
                    i.emif_aoe_n = false;
                    i.emif_ea = if slot == 2 {
                        regs::ADDR_STATUS
                    } else {
                        regs::ADDR_POSITION
                    };
                }
            }
        }
        out.push(i);
    }
    out
}

#[test]
fn boxed_dyn_core_cycle_matches_the_plain_model() {
    let cfg = CoreConfig {
        sample_div: 256,
        standstill_periods: 32,
        irq_cycles: 8,
        ..CoreConfig::default()
    };
    let mut plain = JcservoCore::new(&cfg).unwrap();
    let mut boxed: Box<dyn CoreCycle> = Box::new(JcservoCore::new(&cfg).unwrap());
    assert_eq!(boxed.backend(), "model");
    assert!(boxed.probe().is_some(), "the model has a probe");
    let (mut frames, mut reads, mut irqs) = (0u32, 0u32, 0u32);
    for (c, i) in stimulus(20_000).iter().enumerate() {
        let want = plain.step(i);
        let got = boxed.cycle(i);
        assert_eq!(got, want, "cycle {c}: outputs");
        let (p, q) = (plain.probe(), boxed.probe().unwrap());
        assert_eq!(
            (p.status, p.encoder.position, p.sampler.snap_velocity),
            (q.status, q.encoder.position, q.sampler.snap_velocity),
            "cycle {c}: probe"
        );
        frames += u32::from(!want.dac_sync_n);
        reads += u32::from(want.emif_ed_oe);
        irqs += u32::from(want.dsp_irq);
    }
    assert!(
        frames > 1000 && reads > 100 && irqs > 10,
        "{frames} {reads} {irqs}"
    );
}

/// A generic driver sees the same backend through `&mut impl CoreCycle`
/// and through a `Box`.
#[test]
fn generic_drivers_accept_the_model_and_a_box() {
    fn run(core: &mut impl CoreCycle, stim: &[CoreIn]) -> (u32, &'static str) {
        let mut irqs = 0;
        for i in stim {
            irqs += u32::from(core.cycle(i).dsp_irq);
        }
        (irqs, core.backend())
    }
    let cfg = CoreConfig {
        sample_div: 256,
        ..CoreConfig::default()
    };
    let stim = stimulus(3_000);
    let a = run(&mut JcservoCore::new(&cfg).unwrap(), &stim);
    let mut b: Box<dyn CoreCycle> = Box::new(JcservoCore::new(&cfg).unwrap());
    assert_eq!(run(&mut b, &stim), a);
    assert!(a.0 > 0, "the irq fired");
}
