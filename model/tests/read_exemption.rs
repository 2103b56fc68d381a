//! The read-data exemption and the probe-less runs (fast-forward, round 3):
//! `JcservoCore::advance_reads`, `advance_reads_len` and `set_probe(false)`
//! against `JcservoCore::step`, the bit-exact reference.
//!
//! ```text
//!  random bus + encoder programme ─► (CoreIn, hold) segments
//!   stepped core: step per cycle, every cycle's outputs kept
//!   fast core:    advance_reads / advance (probe on or off) until the hold is done
//!   * advance_reads_len before each call = the n the call runs
//!   * counts mode (plan_counts, probe off): at least that n, through the
//!     encoder's counts
//!   * every cycle of a run: the stepped outputs, emif_ed_* aside (reads mode)
//!   * the last cycle of a run: all the stepped outputs (where a master latches)
//!   * after each segment: every register equal (and the probe, when kept)
//! ```

use jcservo_model::config::CoreConfig;
use jcservo_model::core::{CoreIn, CoreOut, JcservoCore};
use jcservo_model::cycle::CoreCycle;
use jcservo_model::regs;
use proptest::prelude::*;

const GRAY: [(bool, bool); 4] = [(false, false), (true, false), (true, true), (false, true)];

/// A programme step: (kind, address, data, three lengths).
fn op() -> impl Strategy<Value = (u8, u8, u32, [u64; 3])> {
    (
        0u8..8,
        prop_oneof![
            Just(regs::ADDR_POSITION),
            Just(regs::ADDR_ENC_CONFIG),
            Just(regs::ADDR_INDEX_POS),
            Just(regs::ADDR_PROBE_POS),
            Just(regs::ADDR_STATUS),
            Just(regs::ADDR_CONTROL),
            Just(regs::ADDR_DAC_CODE),
            Just(regs::ADDR_WATCHDOG),
            0u8..32
        ],
        prop_oneof![
            Just(regs::CONTROL_OUT_EN),
            Just(regs::CONTROL_OUT_EN | regs::CONTROL_CLEAR),
            Just(regs::ENC_CONFIG_INDEX_ARM | regs::ENC_CONFIG_INDEX_ZERO),
            any::<u32>()
        ],
        (1u64..6, 1u64..9, prop_oneof![1u64..4, 100u64..3000]),
    )
        .prop_map(|(k, a, d, (x, y, z))| (k, a, d, [x, y, z]))
}

/// Expands the programme: reads and writes as setup / strobe / hold
/// phases, encoder steps, idle waits, short resets, index pulses (kind 6,
/// with a step in their first cycle) and probe toggles (kind 7).
fn segments(ops: &[(u8, u8, u32, [u64; 3])]) -> Vec<(CoreIn, u64)> {
    let mut count = 0usize;
    let mut probe = false;
    let enc_p = |n: usize, probe: bool| CoreIn {
        enc_a: GRAY[n % 4].0,
        enc_b: GRAY[n % 4].1,
        probe,
        ..CoreIn::default()
    };
    let rst = CoreIn {
        rst: true,
        ..CoreIn::default()
    };
    let mut v = vec![(rst, 3)];
    for &(kind, addr, data, [a, b, c]) in ops {
        let p = probe;
        let enc = |n: usize| enc_p(n, p);
        let base = CoreIn {
            emif_ce_n: false,
            emif_ea: addr,
            ..enc(count)
        };
        match kind {
            0 | 1 => {
                let rd = CoreIn {
                    emif_aoe_n: false,
                    ..base
                };
                v.push((rd, a));
                v.push((
                    CoreIn {
                        emif_are_n: false,
                        ..rd
                    },
                    b,
                ));
                v.push((rd, c.min(3)));
                v.push((enc(count), c));
            }
            2 => {
                let wr = CoreIn {
                    emif_ed_in: data,
                    ..base
                };
                v.push((wr, a));
                v.push((
                    CoreIn {
                        emif_awe_n: false,
                        ..wr
                    },
                    b,
                ));
                v.push((wr, c.min(3)));
                v.push((enc(count), c));
            }
            3 | 4 => {
                count += if kind == 3 { 1 } else { 3 };
                v.push((enc(count), a * c));
            }
            6 => {
                count += 1;
                let z = CoreIn {
                    enc_z: true,
                    ..enc(count)
                };
                v.push((z, a * b));
                v.push((enc(count), c));
            }
            7 => {
                probe = !probe;
                v.push((enc_p(count, probe), c));
            }
            _ => v.push((if b == 1 { rst } else { enc(count) }, a)),
        }
    }
    v
}

/// The outputs with the EMIF data pins blanked.
fn no_emif(o: CoreOut) -> CoreOut {
    CoreOut {
        emif_ed_out: 0,
        emif_ed_oe: false,
        ..o
    }
}

/// How the fast core runs.
#[derive(Clone, Copy, PartialEq)]
enum Mode {
    /// `advance`.
    Advance,
    /// `advance_reads`.
    Reads,
    /// `advance_reads_planned` with `plan_counts`.
    Counts,
}

/// Runs the programme on a stepped and a fast core in `mode`; `probe`:
/// the fast core keeps its probe. Returns (cycles, fast calls).
fn run(
    cfg: &CoreConfig,
    segs: &[(CoreIn, u64)],
    mode: Mode,
    probe: bool,
) -> Result<(u64, u64), TestCaseError> {
    let reads = mode != Mode::Advance;
    let mut stepped = JcservoCore::new(cfg).unwrap();
    let mut fast = JcservoCore::new(cfg).unwrap();
    fast.set_probe(probe);
    prop_assert_eq!(CoreCycle::probe(&fast).is_some(), probe);
    let (mut t, mut calls) = (0u64, 0u64);
    for (seg, &(i, h)) in segs.iter().enumerate() {
        let outs: Vec<CoreOut> = (0..h).map(|_| stepped.step(&i)).collect();
        let mut done = 0;
        while done < h {
            let predicted = fast.advance_reads_len(&i, h - done);
            let (n, o) = match mode {
                Mode::Advance => fast.advance(&i, h - done),
                Mode::Reads => fast.advance_reads(&i, h - done),
                Mode::Counts => {
                    let plan = fast.plan_counts(&i);
                    fast.advance_reads_planned(&i, h - done, plan)
                }
            };
            prop_assert!(n >= 1 && n <= h - done);
            if mode == Mode::Counts {
                prop_assert!(predicted.is_none_or(|p| n >= p), "at least the reads plan");
            } else if reads {
                // None in reset: `rst`, or the first 16 cycles (SPEC §2.1)
                let reset = i.rst || t + done < u64::from(jcservo_model::regs::POR_CYCLES);
                prop_assert_eq!(predicted, (!reset).then_some(n), "advance_reads_len");
            }
            let last = outs[(done + n - 1) as usize];
            prop_assert_eq!(o, last, "last cycle of the run at {}", t + done + n - 1);
            for k in done..done + n {
                let s = outs[k as usize];
                if reads {
                    prop_assert_eq!(no_emif(o), no_emif(s), "cycle {}", t + k);
                } else {
                    prop_assert_eq!(o, s, "cycle {}", t + k);
                }
            }
            done += n;
            calls += 1;
        }
        t += h;
        prop_assert!(
            fast.same_registers(&stepped),
            "registers after segment {seg} ({i:?})"
        );
        if probe {
            prop_assert!(fast == stepped, "core and probe after segment {seg}");
        }
    }
    Ok((t, calls))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Random bus and encoder programmes: the three fast modes reach the
    /// stepped core's registers and show its outputs (reads mode: all but
    /// the EMIF data pins inside a run, all of them in its last cycle).
    #[test]
    fn reads_and_probe_less_runs_are_bit_identical_to_stepping(
        ops in prop::collection::vec(op(), 10..80),
        sample_div in prop_oneof![Just(256u32), Just(8192)],
        filter_len in 0u8..=6,
    ) {
        let cfg = CoreConfig { sample_div, filter_len, max_speed_rad_s: 1.0, ..CoreConfig::default() };
        let segs = segments(&ops);
        let (_, with_probe) = run(&cfg, &segs, Mode::Reads, true)?;
        let (_, without) = run(&cfg, &segs, Mode::Reads, false)?;
        prop_assert_eq!(without, with_probe, "the probe changes no run length");
        run(&cfg, &segs, Mode::Advance, false)?;
        run(&cfg, &segs, Mode::Counts, false)?;
    }
}

/// A read at the default EMIF timing (setup 2, strobe 5, hold 2) on a core
/// at rest: `advance` stops at every cycle the register bank moves (the
/// address, the strobe and the data each sampled, then loaded), the
/// exemption runs each phase at once: 3 calls, the data of the register
/// in the last strobe cycle.
#[test]
fn a_read_is_one_call_per_phase() {
    let cfg = CoreConfig {
        sample_div: 8192,
        ..CoreConfig::default()
    };
    let read = |reads: bool| {
        let mut c = JcservoCore::new(&cfg).unwrap();
        c.step(&CoreIn {
            rst: true,
            ..CoreIn::default()
        });
        let mut t = 1;
        while t < 2000 {
            t += c.advance(&CoreIn::default(), 2000 - t).0;
        }
        let rd = CoreIn {
            emif_ce_n: false,
            emif_aoe_n: false,
            emif_ea: regs::ADDR_ID,
            ..CoreIn::default()
        };
        let strobe = CoreIn {
            emif_are_n: false,
            ..rd
        };
        let (mut calls, mut latched) = (0, None);
        for (i, h) in [(rd, 2u64), (strobe, 5), (rd, 2)] {
            let mut done = 0;
            while done < h {
                let (n, o) = if reads {
                    c.advance_reads(&i, h - done)
                } else {
                    c.advance(&i, h - done)
                };
                done += n;
                calls += 1;
                if i == strobe && done == h {
                    latched = Some(o);
                }
            }
        }
        let o = latched.unwrap();
        assert!(o.emif_ed_oe, "data driven in the last strobe cycle");
        assert_eq!(o.emif_ed_out, regs::ID_VALUE);
        calls
    };
    assert_eq!(read(true), 3);
    assert!(read(false) >= 6, "advance: {} calls", read(false));
}

/// An encoder count on a core at rest: `advance_reads` stops at the
/// count and at its pulse (3 calls), a run planned with `plan_counts`
/// goes through both (1 call, the same registers).
#[test]
fn a_count_is_one_call_with_plan_counts() {
    let cfg = CoreConfig {
        sample_div: 8192,
        ..CoreConfig::default()
    };
    let calls = |counts: bool| {
        let mut c = JcservoCore::new(&cfg).unwrap();
        c.set_probe(false);
        let mut t = 0;
        while t < 2000 {
            t += c.advance(&CoreIn::default(), 2000 - t).0;
        }
        let moved = CoreIn {
            enc_a: true,
            ..CoreIn::default()
        };
        let (mut calls, mut done) = (0, 0);
        while done < 1000 {
            let plan = if counts {
                c.plan_counts(&moved)
            } else {
                c.plan_reads(&moved)
            };
            done += c.advance_reads_planned(&moved, 1000 - done, plan).0;
            calls += 1;
        }
        (calls, c)
    };
    let (slow, a) = calls(false);
    let (fast, b) = calls(true);
    assert_eq!((slow, fast), (3, 1));
    let mut stepped = JcservoCore::new(&cfg).unwrap();
    for k in 0..3000 {
        stepped.step(&CoreIn {
            enc_a: k >= 2000,
            ..CoreIn::default()
        });
    }
    assert!(a.same_registers(&stepped) && b.same_registers(&stepped));
}

#[test]
fn zero_max_cycles_is_rejected_by_the_read_exemption() {
    let cfg = CoreConfig::default();
    let msg = |e: Box<dyn std::any::Any + Send>| e.downcast_ref::<String>().cloned().unwrap();
    let mut m = JcservoCore::new(&cfg).unwrap();
    let e = std::panic::catch_unwind(move || m.advance_reads(&CoreIn::default(), 0)).unwrap_err();
    assert_eq!(
        msg(e),
        "advance_reads: max_cycles must be at least 1, got 0"
    );
    let m = JcservoCore::new(&cfg).unwrap();
    let e =
        std::panic::catch_unwind(move || m.advance_reads_len(&CoreIn::default(), 0)).unwrap_err();
    assert_eq!(
        msg(e),
        "advance_reads_len: max_cycles must be at least 1, got 0"
    );
}
