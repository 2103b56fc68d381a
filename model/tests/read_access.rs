//! A whole EMIF read access in one call (`JcservoCore::read_access`)
//! against `JcservoCore::step`, the bit-exact reference.
//!
//! ```text
//!  random programme: encoder steps, writes, idle waits, reads of random shape
//!   stepped core: step per cycle, every cycle's outputs kept
//!   fast core (no probe): read_access for each read (its phases stepped when it declines)
//!   * latched = the stepped outputs of the strobe's last cycle, last = those of the access's last
//!   * after each segment: every register equal
//! ```

use jcservo_model::config::CoreConfig;
use jcservo_model::core::{CoreIn, JcservoCore, ReadPhases};
use jcservo_model::regs;
use proptest::prelude::*;

const GRAY: [(bool, bool); 4] = [(false, false), (true, false), (true, true), (false, true)];

/// The encoder pins at count `n`.
fn enc(n: usize) -> CoreIn {
    CoreIn {
        enc_a: GRAY[n % 4].0,
        enc_b: GRAY[n % 4].1,
        ..CoreIn::default()
    }
}

/// A core out of reset and idle for `idle` cycles.
fn started(cfg: &CoreConfig, idle: u64) -> JcservoCore {
    let mut c = JcservoCore::new(cfg).unwrap();
    c.step(&CoreIn {
        rst: true,
        ..CoreIn::default()
    });
    for _ in 0..idle {
        c.step(&CoreIn::default());
    }
    c
}

/// `phases` of the read with address-phase inputs `base`, stepped: the
/// outputs of every cycle.
fn step_read(
    c: &mut JcservoCore,
    base: &CoreIn,
    p: ReadPhases,
) -> Vec<jcservo_model::core::CoreOut> {
    let strobe = CoreIn {
        emif_are_n: false,
        ..*base
    };
    let mut outs = Vec::new();
    for (i, h) in [(base, p.setup), (&strobe, p.strobe), (base, p.hold)] {
        outs.extend((0..h).map(|_| c.step(i)));
    }
    outs
}

/// A programme step: (kind, address, data, lengths).
fn op() -> impl Strategy<Value = (u8, u8, u32, (u64, u64, u64, u64))> {
    (
        0u8..6,
        prop_oneof![
            Just(regs::ADDR_POSITION),
            Just(regs::ADDR_STATUS),
            Just(regs::ADDR_CONTROL),
            Just(regs::ADDR_DAC_CODE),
            Just(regs::ADDR_ENC_CONFIG),
            0u8..32
        ],
        prop_oneof![Just(regs::CONTROL_OUT_EN), any::<u32>()],
        (
            0u64..4,
            1u64..7,
            0u64..4,
            prop_oneof![1u64..20, 100u64..3000],
        ),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Random programmes: every read the core takes in one call shows the
    /// stepped outputs where the master latches and at its end, and
    /// leaves every register as stepping does.
    #[test]
    fn a_read_in_one_call_is_bit_identical_to_stepping(
        ops in prop::collection::vec(op(), 5..60),
        filter_len in 0u8..=4,
    ) {
        let cfg = CoreConfig { sample_div: 256, filter_len, max_speed_rad_s: 1.0, ..CoreConfig::default() };
        let mut stepped = started(&cfg, 20);
        let mut fast = stepped.clone();
        fast.set_probe(false);
        let mut count = 0;
        for (kind, addr, data, (setup, strobe, hold, wait)) in ops {
            let base = CoreIn { emif_ce_n: false, emif_ea: addr, ..enc(count) };
            let mut segs = Vec::new();
            match kind {
                0..=2 => {
                    let base = CoreIn { emif_aoe_n: false, ..base };
                    let p = ReadPhases { setup, strobe, hold };
                    let outs = step_read(&mut stepped, &base, p);
                    match fast.read_access(&base, p) {
                        Some(a) => {
                            prop_assert_eq!(a.latched, outs[(setup + strobe - 1) as usize]);
                            prop_assert_eq!(a.last, *outs.last().unwrap());
                        }
                        None => {
                            step_read(&mut fast, &base, p);
                        }
                    }
                }
                3 => {
                    let wr = CoreIn { emif_ed_in: data, ..base };
                    segs.push((wr, setup));
                    segs.push((CoreIn { emif_awe_n: false, ..wr }, strobe));
                    segs.push((wr, hold));
                }
                _ => count += 1,
            }
            segs.push((enc(count), wait));
            for (i, h) in segs {
                for _ in 0..h {
                    stepped.step(&i);
                    fast.step(&i);
                }
            }
            prop_assert!(fast.same_registers(&stepped), "registers after {kind}");
        }
    }
}

/// A read of ID on a core at rest is one call and reads the ID word; with
/// the probe kept the core declines (the caller runs the phases).
#[test]
fn a_read_at_rest_is_one_call() {
    let cfg = CoreConfig::default();
    let mut c = started(&cfg, 2000);
    let base = CoreIn {
        emif_ce_n: false,
        emif_aoe_n: false,
        emif_ea: regs::ADDR_ID,
        ..CoreIn::default()
    };
    let p = ReadPhases {
        setup: 2,
        strobe: 5,
        hold: 2,
    };
    assert_eq!(c.read_access(&base, p), None, "the probe is kept");
    c.set_probe(false);
    let mut reference = c.clone();
    let outs = step_read(&mut reference, &base, p);
    let a = c.read_access(&base, p).expect("one call");
    assert!(a.latched.emif_ed_oe);
    assert_eq!(a.latched.emif_ed_out, regs::ID_VALUE);
    assert_eq!(a.latched, outs[6]);
    assert_eq!(a.last, outs[8]);
    assert!(c.same_registers(&reference));
}
