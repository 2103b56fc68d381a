//! Ground-truth tests of the EMIF register bank (`jcservo_model::emif`),
//! written from SPEC §2 ("Bus", register map): a bus-functional driver
//! produces C6713-style read and write cycles, and an event-level reference
//! (writes take effect once at the first high AWE sample; reads valid from
//! the 3rd strobe cycle) checks every output on every cycle.

use jcservo_model::emif::{EmifRegs, EmifRegsIn, EmifRegsOut};
use jcservo_model::trace::{SigDef, Trace, DEFAULT_CLOCK_HZ};
use proptest::prelude::*;

// ---------------------------------------------------------------------------
// Register layout from SPEC §2 (independent of the code under test)
// ---------------------------------------------------------------------------

const ID: u32 = 0x4A43_5356;
const A_ID: u8 = 0x00;
const A_CONFIG: u8 = 0x01;
const A_CONTROL: u8 = 0x02;
const A_STATUS: u8 = 0x03;
const A_DAC_CODE: u8 = 0x08;
const A_DAC_LIMIT: u8 = 0x09;
const A_WATCHDOG: u8 = 0x0A;
const A_TICK_TIME: u8 = 0x0C;

// ---------------------------------------------------------------------------
// Bus-functional driver
// ---------------------------------------------------------------------------

/// Pin levels for one cycle.
#[derive(Clone, Copy, Debug)]
struct Pins {
    rst: bool,
    ce_n: bool,
    aoe_n: bool,
    are_n: bool,
    awe_n: bool,
    ea: u8,
    ed: u32,
}

const IDLE: Pins = Pins {
    rst: false,
    ce_n: true,
    aoe_n: true,
    are_n: true,
    awe_n: true,
    ea: 0,
    ed: 0,
};

/// One bus operation of the random programs.
#[derive(Clone, Debug)]
enum Op {
    /// Read: `setup` cycles CE low, strobe low `strobe` (>= 4) cycles, `hold`.
    Read {
        ea: u8,
        setup: u8,
        strobe: u8,
        hold: u8,
    },
    /// Write; the data bus shows `junk` in all strobe cycles but the last.
    Write {
        ea: u8,
        data: u32,
        junk: u32,
        setup: u8,
        strobe: u8,
        hold: u8,
    },
    /// AWE/ARE activity of another CE space (our CE stays high).
    Foreign { ea: u8, data: u32 },
    /// CE rises while AWE is still low: must be dropped.
    CeFirst { ea: u8, data: u32 },
    /// Reset asserted in the last low cycle of a write: dropped, and reset.
    ResetInWrite { ea: u8, data: u32 },
    /// Idle cycles.
    Idle(u8),
}

/// What the reference expects of the program.
#[derive(Default)]
struct Expect {
    /// (cycle of the first high AWE sample, address, data) of every write
    /// that must take effect.
    writes: Vec<(usize, u8, u32)>,
    /// (first strobe cycle, last strobe cycle, address) of every read.
    reads: Vec<(usize, usize, u8)>,
    /// Cycles with `rst` = 1.
    resets: Vec<usize>,
}

fn build(ops: &[Op], with_reads: bool) -> (Vec<Pins>, Expect) {
    let mut p = vec![Pins { rst: true, ..IDLE }; 2];
    let mut e = Expect {
        resets: vec![0, 1],
        ..Expect::default()
    };
    let ce = |ea, ed| Pins {
        ce_n: false,
        ea,
        ed,
        ..IDLE
    };
    for op in ops {
        match *op {
            Op::Read {
                ea,
                setup,
                strobe,
                hold,
            } => {
                if !with_reads {
                    p.extend(std::iter::repeat_n(IDLE, (setup + strobe + hold) as usize));
                    continue;
                }
                for _ in 0..setup {
                    p.push(ce(ea, 0));
                }
                let first = p.len();
                for _ in 0..strobe {
                    p.push(Pins {
                        aoe_n: false,
                        are_n: false,
                        ..ce(ea, 0)
                    });
                }
                e.reads.push((first, p.len() - 1, ea));
                for _ in 0..hold {
                    p.push(ce(ea, 0));
                }
            }
            Op::Write {
                ea,
                data,
                junk,
                setup,
                strobe,
                hold,
            } => {
                for _ in 0..setup {
                    p.push(ce(ea ^ 1, junk));
                }
                for k in 0..strobe {
                    let last = k + 1 == strobe;
                    p.push(Pins {
                        awe_n: false,
                        ..ce(
                            if last { ea } else { ea ^ 3 },
                            if last { data } else { junk },
                        )
                    });
                }
                e.writes.push((p.len(), ea, data));
                p.push(ce(ea, junk));
                for _ in 0..hold {
                    p.push(ce(ea, junk));
                }
            }
            Op::Foreign { ea, data } => {
                for _ in 0..3 {
                    p.push(Pins {
                        awe_n: false,
                        ea,
                        ed: data,
                        ..IDLE
                    });
                }
                p.push(Pins {
                    are_n: false,
                    aoe_n: false,
                    ea,
                    ..IDLE
                });
                p.push(IDLE);
            }
            Op::CeFirst { ea, data } => {
                p.push(Pins {
                    awe_n: false,
                    ..ce(ea, data)
                });
                p.push(Pins {
                    awe_n: false,
                    ea,
                    ed: data,
                    ..IDLE
                });
                p.push(IDLE);
            }
            Op::ResetInWrite { ea, data } => {
                p.push(Pins {
                    awe_n: false,
                    ..ce(ea, data)
                });
                e.resets.push(p.len());
                p.push(Pins {
                    rst: true,
                    awe_n: false,
                    ..ce(ea, data)
                });
                p.push(ce(ea, data));
                p.push(IDLE);
            }
            Op::Idle(n) => {
                p.extend(std::iter::repeat_n(IDLE, n as usize));
            }
        }
    }
    p.extend([IDLE; 3]);
    (p, e)
}

// ---------------------------------------------------------------------------
// Read-only inputs and running the block
// ---------------------------------------------------------------------------

/// Read-only register values presented to the bank; STATUS changes every
/// cycle (a value derived from the cycle number) to check that a read shows
/// the value of the previous cycle.
#[derive(Clone, Copy, Debug)]
struct Ro {
    base: u32,
    config: u32,
}

impl Ro {
    fn status(&self, cycle: usize) -> u32 {
        (cycle as u32).wrapping_mul(0x9E37_79B9) ^ self.base
    }
    /// Value of read-only address `ea` during `cycle` (None: not read-only).
    fn value(&self, ea: u8, cycle: usize) -> Option<u32> {
        Some(match ea {
            A_ID => ID,
            A_CONFIG => self.config,
            A_STATUS => self.status(cycle),
            0x04..=0x07 | 0x0B | 0x0C => self.base.wrapping_add(ea as u32 * 0x0101_0101),
            0x0D..=0x1F => 0,
            _ => return None,
        })
    }
    fn input(&self, p: &Pins, cycle: usize) -> EmifRegsIn {
        let f = |ea| self.value(ea, cycle).unwrap();
        EmifRegsIn {
            rst: p.rst,
            emif_ce_n: p.ce_n,
            emif_aoe_n: p.aoe_n,
            emif_are_n: p.are_n,
            emif_awe_n: p.awe_n,
            emif_ea: p.ea,
            emif_ed_in: p.ed,
            status: f(A_STATUS),
            position: f(0x04),
            velocity: f(0x05),
            sample_count: f(0x06),
            quad_errors: f(0x07),
            edge_time: f(0x0B),
            tick_time: f(0x0C),
            config_word: self.config,
        }
    }
}

fn run(pins: &[Pins], ro: Ro, trace: Option<&str>) -> Vec<EmifRegsOut> {
    let mut dut = EmifRegs::new();
    let mut t = trace.map(|n| {
        Trace::create(
            n,
            "emif",
            DEFAULT_CLOCK_HZ,
            &SigDef::wires(
                "",
                &[
                    ("rst", 1),
                    ("emif_ce_n", 1),
                    ("emif_are_n", 1),
                    ("emif_awe_n", 1),
                    ("emif_ea", 5),
                    ("emif_ed_in", 32),
                    ("emif_ed_out", 32),
                    ("emif_ed_oe", 1),
                    ("s_rd", 1),
                    ("s_wr", 1),
                    ("control_wr", 1),
                    ("dac_code_wr", 1),
                    ("dac_code", 16),
                    ("watchdog", 32),
                ],
            ),
        )
        .unwrap()
    });
    let mut outs = Vec::with_capacity(pins.len());
    for (c, p) in pins.iter().enumerate() {
        let (srd, swr) = (dut.s_rd(), dut.s_wr());
        let o = dut.step(&ro.input(p, c));
        if let Some(t) = t.as_mut() {
            t.sample_bits(
                c as u64,
                &[
                    p.rst as u64,
                    p.ce_n as u64,
                    p.are_n as u64,
                    p.awe_n as u64,
                    p.ea as u64,
                    p.ed as u64,
                    o.emif_ed_out as u64,
                    o.emif_ed_oe as u64,
                    srd as u64,
                    swr as u64,
                    o.control_wr as u64,
                    o.dac_code_wr as u64,
                    o.dac_code as u64,
                    o.watchdog as u64,
                ],
            )
            .unwrap();
        }
        outs.push(o);
    }
    if let Some(t) = t {
        t.finish().unwrap();
    }
    outs
}

// ---------------------------------------------------------------------------
// Reference: register state from SPEC
// ---------------------------------------------------------------------------

/// RW register state per SPEC: CONTROL stores bits 0..2, CLEAR reads 0;
/// DAC_CODE/DAC_LIMIT 16 bits; WATCHDOG 32 bits.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rw {
    control: u32,
    dac_code: u16,
    dac_limit: u16,
    watchdog: u32,
}

const RW_RESET: Rw = Rw {
    control: 0,
    dac_code: 0x8000,
    dac_limit: 18022,
    watchdog: 8,
};

#[derive(Clone, Copy, Default, PartialEq, Debug)]
struct Pulses {
    control_wr: bool,
    clear: bool,
    dac_code_wr: bool,
}

/// Expected RW state and write pulses during each cycle.
fn reference(n: usize, e: &Expect) -> (Vec<Rw>, Vec<Pulses>) {
    let mut rw = vec![RW_RESET; n];
    let mut pulses = vec![Pulses::default(); n];
    // events in cycle order: (cycle the effect is visible, write or reset)
    let mut ev: Vec<(usize, Option<(u8, u32)>)> = e.resets.iter().map(|&r| (r + 1, None)).collect();
    ev.extend(e.writes.iter().map(|&(hi, a, d)| (hi + 1, Some((a, d)))));
    ev.sort_by_key(|x| x.0);
    let mut cur = RW_RESET;
    let mut k = 0;
    for c in 0..n {
        while k < ev.len() && ev[k].0 == c {
            match ev[k].1 {
                None => cur = RW_RESET,
                Some((a, d)) => match a {
                    A_CONTROL => {
                        cur.control = d & 0x7;
                        pulses[c].control_wr = true;
                        pulses[c].clear = d >> 8 & 1 == 1;
                    }
                    A_DAC_CODE => {
                        cur.dac_code = d as u16;
                        pulses[c].dac_code_wr = true;
                    }
                    A_DAC_LIMIT => cur.dac_limit = d as u16,
                    A_WATCHDOG => cur.watchdog = d,
                    _ => {}
                },
            }
            k += 1;
        }
        rw[c] = cur;
    }
    (rw, pulses)
}

fn read_value(ro: &Ro, rw: &Rw, ea: u8, cycle: usize) -> u32 {
    match ea {
        A_CONTROL => rw.control,
        A_DAC_CODE => rw.dac_code as u32,
        A_DAC_LIMIT => rw.dac_limit as u32,
        A_WATCHDOG => rw.watchdog,
        _ => ro.value(ea, cycle).unwrap(),
    }
}

/// Checks every output on every cycle against the reference.
fn check(pins: &[Pins], e: &Expect, ro: &Ro, outs: &[EmifRegsOut]) -> Result<(), String> {
    let n = pins.len();
    let (rw, pulses) = reference(n, e);
    // documented rule: oe(c) = strobe(c-2) & strobe(c-1) (no reset in
    // between): up from the 3rd strobe cycle to one cycle after the strobe.
    let strobe = |c: usize| !pins[c].ce_n && !pins[c].aoe_n && !pins[c].are_n && !pins[c].rst;
    let oe_expected: Vec<bool> = (0..n)
        .map(|c| c >= 2 && strobe(c - 2) && strobe(c - 1))
        .collect();
    for &(first, last, ea) in &e.reads {
        for c in first + 2..=last {
            // SPEC: the addressed register on ed_out with oe=1 from the 3rd
            // strobe cycle on; the value is that of the previous cycle.
            let want = read_value(ro, &rw[c - 1], ea, c - 1);
            if !outs[c].emif_ed_oe || outs[c].emif_ed_out != want {
                return Err(format!(
                    "cycle {c}: read of {ea:#04x}: oe={} ed_out={:#010x}, want oe=1 {want:#010x}",
                    outs[c].emif_ed_oe, outs[c].emif_ed_out
                ));
            }
        }
    }
    for c in 0..n {
        let o = &outs[c];
        if o.emif_ed_oe != oe_expected[c] {
            return Err(format!(
                "cycle {c}: emif_ed_oe={} want {}",
                o.emif_ed_oe, oe_expected[c]
            ));
        }
        if !o.emif_ed_oe && o.emif_ed_out != 0 {
            return Err(format!("cycle {c}: ed_out={:#x} while oe=0", o.emif_ed_out));
        }
        let got = Rw {
            control: o.out_en as u32 | (o.vel_mode as u32) << 1 | (o.qerr_fault as u32) << 2,
            dac_code: o.dac_code,
            dac_limit: o.dac_limit,
            watchdog: o.watchdog,
        };
        // cycle 0 is the power-up state; from cycle 1 on the reset state.
        if c >= 1 && got != rw[c] {
            return Err(format!("cycle {c}: registers {got:x?} want {:x?}", rw[c]));
        }
        let gp = Pulses {
            control_wr: o.control_wr,
            clear: o.clear,
            dac_code_wr: o.dac_code_wr,
        };
        if c >= 1 && gp != pulses[c] {
            return Err(format!("cycle {c}: pulses {gp:?} want {:?}", pulses[c]));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Directed tests
// ---------------------------------------------------------------------------

fn rd(ea: u8) -> Op {
    Op::Read {
        ea,
        setup: 1,
        strobe: 4,
        hold: 1,
    }
}

fn wr(ea: u8, data: u32) -> Op {
    Op::Write {
        ea,
        data,
        junk: 0xDEAD_BEEF,
        setup: 1,
        strobe: 2,
        hold: 1,
    }
}

const RO: Ro = Ro {
    base: 0x1357_9BDF,
    config: 0x0123_4567,
};

#[test]
fn emif_reset_values_and_readback() {
    let mut ops: Vec<Op> = (0..0x20).map(rd).collect();
    ops.extend([
        wr(A_CONTROL, 0xFFFF_FFFF),
        rd(A_CONTROL),
        wr(A_DAC_CODE, 0x1234_ABCD),
        rd(A_DAC_CODE),
        wr(A_DAC_LIMIT, 0xFFFF_0001),
        rd(A_DAC_LIMIT),
        wr(A_WATCHDOG, 0xFEDC_BA98),
        rd(A_WATCHDOG),
        // writes to read-only and unmapped addresses change nothing
        wr(A_ID, 1),
        wr(A_STATUS, 0xFFFF_FFFF),
        wr(A_TICK_TIME, 5),
        wr(0x1F, 5),
        rd(A_ID),
        rd(A_TICK_TIME),
        rd(0x1F),
    ]);
    let (pins, e) = build(&ops, true);
    let outs = run(&pins, RO, Some("emif_reset_values_and_readback"));
    check(&pins, &e, &RO, &outs).unwrap();
    // spot checks of literal SPEC values
    let (f0, l0, _) = e.reads[0];
    assert_eq!(outs[l0].emif_ed_out, 0x4A43_5356);
    assert!(
        !outs[f0 + 1].emif_ed_oe,
        "oe must not be up in the 2nd strobe cycle"
    );
    let at = |i: usize| outs[e.reads[i].1].emif_ed_out;
    assert_eq!(at(A_DAC_LIMIT as usize), 18022);
    assert_eq!(at(A_WATCHDOG as usize), 8);
    assert_eq!(at(A_DAC_CODE as usize), 0x8000);
    assert_eq!(at(A_CONTROL as usize), 0);
    assert_eq!(at(0x20), 0x7, "CONTROL keeps bits 0..2, CLEAR reads 0");
    assert_eq!(at(0x21), 0xABCD);
    assert_eq!(at(0x22), 0x0001);
    assert_eq!(at(0x23), 0xFEDC_BA98);
    assert_eq!(at(0x24), 0x4A43_5356);
    assert_eq!(at(0x26), 0);
}

#[test]
fn emif_write_takes_effect_once_at_awe_rising() {
    // a long strobe with changing data: only the last low cycle counts, and
    // exactly one dac_code_wr pulse, in the cycle after the first high sample
    let ops = [
        Op::Write {
            ea: A_DAC_CODE,
            data: 0x0000_4321,
            junk: 0x0000_1111,
            setup: 2,
            strobe: 6,
            hold: 3,
        },
        Op::Idle(4),
    ];
    let (pins, e) = build(&ops, true);
    let outs = run(
        &pins,
        RO,
        Some("emif_write_takes_effect_once_at_awe_rising"),
    );
    check(&pins, &e, &RO, &outs).unwrap();
    let hi = e.writes[0].0;
    assert!(pins[hi].awe_n && !pins[hi - 1].awe_n);
    assert_eq!(outs[hi].dac_code, 0x8000, "not yet in the first high cycle");
    assert_eq!(outs[hi + 1].dac_code, 0x4321);
    let n_pulses = outs.iter().filter(|o| o.dac_code_wr).count();
    assert_eq!(n_pulses, 1);
    assert!(outs[hi + 1].dac_code_wr);
}

#[test]
fn emif_foreign_ce_and_early_ce_rise_are_ignored() {
    let ops = [
        Op::Foreign {
            ea: A_DAC_CODE,
            data: 0x1111,
        },
        Op::CeFirst {
            ea: A_WATCHDOG,
            data: 77,
        },
        Op::ResetInWrite {
            ea: A_DAC_LIMIT,
            data: 5,
        },
        rd(A_DAC_CODE),
        rd(A_WATCHDOG),
        rd(A_DAC_LIMIT),
    ];
    let (pins, e) = build(&ops, true);
    let outs = run(
        &pins,
        RO,
        Some("emif_foreign_ce_and_early_ce_rise_are_ignored"),
    );
    check(&pins, &e, &RO, &outs).unwrap();
    assert!(outs.iter().all(|o| !o.dac_code_wr && !o.control_wr));
    assert_eq!(outs[e.reads[1].1].emif_ed_out, 8);
    assert_eq!(outs[e.reads[2].1].emif_ed_out, 18022);
}

// ---------------------------------------------------------------------------
// Property tests
// ---------------------------------------------------------------------------

fn addr() -> impl Strategy<Value = u8> {
    prop_oneof![3 => 0x02u8..=0x0A, 1 => 0u8..0x20]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        4 => (addr(), 0u8..3, 4u8..8, 0u8..3).prop_map(|(ea, setup, strobe, hold)| Op::Read {
            ea,
            setup,
            strobe,
            hold
        }),
        4 => (addr(), any::<u32>(), any::<u32>(), 0u8..3, 1u8..5, 0u8..3).prop_map(
            |(ea, data, junk, setup, strobe, hold)| Op::Write {
                ea,
                data,
                junk,
                setup,
                strobe,
                hold
            }
        ),
        1 => (addr(), any::<u32>()).prop_map(|(ea, data)| Op::Foreign { ea, data }),
        1 => (addr(), any::<u32>()).prop_map(|(ea, data)| Op::CeFirst { ea, data }),
        1 => (addr(), any::<u32>()).prop_map(|(ea, data)| Op::ResetInWrite { ea, data }),
        2 => (0u8..4).prop_map(Op::Idle),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Random programs (back-to-back accesses with zero setup/hold, long
    /// and minimal strobes, foreign CE activity, resets inside writes): every
    /// output on every cycle matches the SPEC reference.
    #[test]
    fn emif_random_programs_match_spec(ops in prop::collection::vec(op(), 1..60),
                                       base in any::<u32>(), config in any::<u32>()) {
        let ro = Ro { base, config };
        let (pins, e) = build(&ops, true);
        let outs = run(&pins, ro, Some("emif_random_programs_match_spec"));
        if let Err(msg) = check(&pins, &e, &ro, &outs) {
            prop_assert!(false, "{}", msg);
        }
    }

    /// Reads have no side effects: the same program with its reads replaced
    /// by idle cycles gives identical non-bus outputs on every cycle.
    #[test]
    fn emif_reads_have_no_side_effects(ops in prop::collection::vec(op(), 1..60), base in any::<u32>()) {
        let ro = Ro { base, config: 0 };
        let (p1, _) = build(&ops, true);
        let (p2, _) = build(&ops, false);
        prop_assert_eq!(p1.len(), p2.len());
        let o1 = run(&p1, ro, None);
        let o2 = run(&p2, ro, Some("emif_reads_have_no_side_effects"));
        for c in 0..p1.len() {
            let strip = |o: &EmifRegsOut| EmifRegsOut { emif_ed_out: 0, emif_ed_oe: false, ..*o };
            prop_assert_eq!(strip(&o1[c]), strip(&o2[c]), "cycle {}", c);
        }
    }
}
