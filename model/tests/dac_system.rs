//! Ground-truth tests of the DAC path (`jcservo_model::dac`) from SPEC §2
//! ("DAC"), driven end to end: EMIF bus-functional writes into `EmifRegs`,
//! `FaultUnit`, `DacControl`, wired as the core wires them, and an SPI
//! receiver model of the DAC that checks the electrical frame rules and
//! decodes every frame.

use jcservo_model::dac::{DacControl, DacControlIn, DacMaster, DacOut};
use jcservo_model::emif::{EmifRegs, EmifRegsIn, EmifRegsOut};
use jcservo_model::fault::{FaultUnit, FaultUnitIn, FaultUnitOut};
use jcservo_model::trace::{SigDef, Trace, DEFAULT_CLOCK_HZ};
use proptest::prelude::*;

// SPEC §2 constants (independent of the code under test)
const A_CONTROL: u8 = 0x02;
const A_STATUS: u8 = 0x03;
const A_DAC_CODE: u8 = 0x08;
const A_DAC_LIMIT: u8 = 0x09;
const A_WATCHDOG: u8 = 0x0A;
const OUT_EN: u32 = 1;
const QERR_FAULT: u32 = 4;
const CLEAR: u32 = 0x100;
const LSB_V: f64 = 20.0 / 65536.0;
const CTRL_WORD: u16 = 0x0248;

// ---------------------------------------------------------------------------
// SPI receiver model of the DAC
// ---------------------------------------------------------------------------

/// A decoded frame: `sync_n` fell in cycle `start`, rose in cycle `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Frame {
    start: usize,
    end: usize,
    cmd: u8,
    data: u16,
}

/// Samples SDIN on SCLK falling edges while `sync_n` is low and checks:
/// SCLK high whenever `sync_n` is high and at both `sync_n` edges; SDIN
/// stable across falling edges and changing only with SCLK rising or a
/// `sync_n` edge; exactly 24 falling edges spaced `sclk_div` cycles and
/// `sync_n` low for exactly 24 SCLK periods; 4 leading zero bits.
struct SpiRx {
    div: usize,
    prev: DacOut,
    start: usize,
    word: u32,
    falls: Vec<usize>,
    frames: Vec<Frame>,
    aborted: usize,
    errors: Vec<String>,
}

impl SpiRx {
    fn new(div: usize) -> SpiRx {
        SpiRx {
            div,
            prev: DacOut {
                dac_sclk: true,
                dac_sync_n: true,
                dac_sdin: false,
                busy: false,
            },
            start: 0,
            word: 0,
            falls: vec![],
            frames: vec![],
            aborted: 0,
            errors: vec![],
        }
    }

    fn err(&mut self, c: usize, m: &str) {
        if self.errors.len() < 10 {
            self.errors.push(format!("cycle {c}: {m}"));
        }
    }

    /// `reset_seen`: a reset happened since the frame started (a truncated
    /// frame is then legal: the DAC discards it).
    fn observe(&mut self, c: usize, o: DacOut, reset_seen: bool) {
        let p = self.prev;
        if o.dac_sync_n && p.dac_sync_n && !o.dac_sclk {
            self.err(c, "SCLK low while sync_n high");
        }
        if !o.dac_sync_n && p.dac_sync_n {
            if !o.dac_sclk || !p.dac_sclk {
                self.err(c, "sync_n fell with SCLK low");
            }
            self.start = c;
            self.word = 0;
            self.falls.clear();
        } else if !o.dac_sync_n {
            let rising = o.dac_sclk && !p.dac_sclk;
            if p.dac_sclk && !o.dac_sclk {
                if o.dac_sdin != p.dac_sdin {
                    self.err(c, "SDIN changed at an SCLK falling edge");
                }
                self.word = self.word << 1 | p.dac_sdin as u32;
                self.falls.push(c);
            } else if o.dac_sdin != p.dac_sdin && !rising {
                self.err(c, "SDIN changed without an SCLK rising edge");
            }
        } else if o.dac_sync_n && !p.dac_sync_n {
            if !o.dac_sclk {
                self.err(c, "sync_n rose with SCLK low");
            }
            if self.falls.len() != 24 || c - self.start != 24 * self.div {
                if reset_seen {
                    self.aborted += 1;
                } else {
                    let m = format!(
                        "frame with {} falling edges, sync_n low {} cycles (want 24, {})",
                        self.falls.len(),
                        c - self.start,
                        24 * self.div
                    );
                    self.err(c, &m);
                }
            } else {
                let spaced = self.falls.windows(2).all(|w| w[1] - w[0] == self.div);
                if !spaced || self.falls[0] - self.start != self.div / 2 {
                    self.err(c, "SCLK period is not sclk_div cycles");
                }
                if self.word >> 20 != 0 {
                    self.err(c, "leading 4 bits not zero");
                }
                self.frames.push(Frame {
                    start: self.start,
                    end: c,
                    cmd: (self.word >> 16 & 0xf) as u8,
                    data: self.word as u16,
                });
            }
        }
        self.prev = o;
    }
}

// ---------------------------------------------------------------------------
// The bus → registers → fault → DAC system, as the core wires it
// ---------------------------------------------------------------------------

#[derive(Clone, Copy, Default)]
struct Pins {
    rst: bool,
    ce_n: bool,
    are_n: bool,
    awe_n: bool,
    ea: u8,
    ed: u32,
    qerr: bool,
}

struct Sys {
    emif: EmifRegs,
    fault: FaultUnit,
    dac: DacControl,
    rx: SpiRx,
    cycle: usize,
    tick_period: usize,
    reset_in_frame: bool,
    trace: Trace,
    last: (EmifRegsOut, FaultUnitOut, DacOut),
}

impl Sys {
    fn new(name: &str, sclk_div: u32, tick_period: usize) -> Sys {
        let trace = Trace::create(
            name,
            "dac_system",
            DEFAULT_CLOCK_HZ,
            &SigDef::wires(
                "",
                &[
                    ("rst", 1),
                    ("emif_awe_n", 1),
                    ("emif_ea", 5),
                    ("emif_ed_in", 32),
                    ("dac_code_wr", 1),
                    ("drv_enable", 1),
                    ("fault", 1),
                    ("tick", 1),
                    ("dac_sclk", 1),
                    ("dac_sync_n", 1),
                    ("dac_sdin", 1),
                    ("dac_busy", 1),
                    ("pend", 1),
                    ("pend_code", 16),
                ],
            ),
        )
        .unwrap();
        let mut s = Sys {
            emif: EmifRegs::new(),
            fault: FaultUnit::new(),
            dac: DacControl::new(sclk_div, CTRL_WORD).unwrap(),
            rx: SpiRx::new(sclk_div as usize),
            cycle: 0,
            tick_period,
            reset_in_frame: false,
            trace,
            last: Default::default(),
        };
        s.pins(Pins { rst: true, ..IDLE });
        s.pins(Pins { rst: true, ..IDLE });
        s
    }

    fn pins(&mut self, p: Pins) {
        let tick = self.tick_period > 0 && self.cycle % self.tick_period == self.tick_period - 1;
        let eo = self.emif.outputs();
        let fi = FaultUnitIn {
            rst: p.rst,
            tick,
            out_en: eo.out_en,
            qerr_fault: eo.qerr_fault,
            qerr: p.qerr,
            overspeed: false,
            dac_code_wr: eo.dac_code_wr,
            clear: eo.clear,
            control_wr: eo.control_wr,
            watchdog: eo.watchdog,
        };
        let fo = self.fault.step(&fi);
        let (pend, pcode) = (self.dac.pending(), self.dac.pending_code());
        let d = self.dac.step(&DacControlIn {
            rst: p.rst,
            dac_code: eo.dac_code,
            dac_code_wr: eo.dac_code_wr,
            dac_limit: eo.dac_limit,
            drv_enable: fo.drv_enable,
        });
        let status = fo.quad_err as u32
            | (fo.wdt_trip as u32) << 1
            | (d.busy as u32) << 2
            | (fo.overspeed_sticky as u32) << 3
            | (fo.fault as u32) << 4;
        let eo2 = self.emif.step(&EmifRegsIn {
            rst: p.rst,
            emif_ce_n: p.ce_n,
            emif_aoe_n: p.are_n,
            emif_are_n: p.are_n,
            emif_awe_n: p.awe_n,
            emif_ea: p.ea,
            emif_ed_in: p.ed,
            status,
            quad_errors: fo.quad_errors,
            ..Default::default()
        });
        if p.rst && !d.dac_sync_n {
            self.reset_in_frame = true;
        }
        if d.dac_sync_n {
            // a frame that ends now may be truncated by a reset
            self.rx.observe(self.cycle, d, self.reset_in_frame);
            self.reset_in_frame = false;
        } else {
            self.rx.observe(self.cycle, d, self.reset_in_frame);
        }
        self.trace
            .sample_bits(
                self.cycle as u64,
                &[
                    p.rst as u64,
                    p.awe_n as u64,
                    p.ea as u64,
                    p.ed as u64,
                    eo.dac_code_wr as u64,
                    fo.drv_enable as u64,
                    fo.fault as u64,
                    tick as u64,
                    d.dac_sclk as u64,
                    d.dac_sync_n as u64,
                    d.dac_sdin as u64,
                    d.busy as u64,
                    pend as u64,
                    pcode as u64,
                ],
            )
            .unwrap();
        self.last = (eo2, fo, d);
        self.cycle += 1;
    }

    fn idle(&mut self, n: usize) {
        for _ in 0..n {
            self.pins(IDLE);
        }
    }

    /// A C6713-style write: 1 setup, 2 strobe, 1 hold cycle, CE low.
    fn write(&mut self, ea: u8, ed: u32) {
        let p = Pins {
            ce_n: false,
            ea,
            ed,
            ..IDLE
        };
        self.pins(p);
        self.pins(Pins { awe_n: false, ..p });
        self.pins(Pins { awe_n: false, ..p });
        self.pins(p);
        self.pins(IDLE);
    }

    /// A read with a 4-cycle strobe; returns the data of the last strobe
    /// cycle (checked valid with oe from the 3rd).
    fn read(&mut self, ea: u8) -> u32 {
        let p = Pins {
            ce_n: false,
            ea,
            ..IDLE
        };
        self.pins(p);
        let mut v = vec![];
        for _ in 0..4 {
            self.pins(Pins { are_n: false, ..p });
            v.push(self.last.0);
        }
        self.pins(p);
        self.pins(IDLE);
        assert!(v[2].emif_ed_oe && v[3].emif_ed_oe);
        v[3].emif_ed_out
    }

    fn qerr(&mut self) {
        self.pins(Pins { qerr: true, ..IDLE });
    }

    /// Runs until the DAC is idle (STATUS.DAC_BUSY = 0), at most `max` cycles.
    fn settle(&mut self, max: usize) {
        // a write's request reaches DAC_BUSY a few cycles after the strobe
        self.idle(3);
        for _ in 0..max {
            if !self.last.2.busy && self.cycle > 4 {
                self.idle(2);
                return;
            }
            self.pins(IDLE);
        }
        panic!("DAC still busy after {max} cycles");
    }

    fn finish(self) -> SpiRx {
        assert!(
            self.rx.errors.is_empty(),
            "SPI errors: {:#?}",
            self.rx.errors
        );
        self.trace.finish().unwrap();
        self.rx
    }
}

const IDLE: Pins = Pins {
    rst: false,
    ce_n: true,
    are_n: true,
    awe_n: true,
    ea: 0,
    ed: 0,
    qerr: false,
};

fn data(code: u16) -> (u8, u16) {
    (0b0011, code)
}

fn codes(rx: &SpiRx) -> Vec<(u8, u16)> {
    rx.frames.iter().map(|f| (f.cmd, f.data)).collect()
}

/// The init frames after reset (SPEC): control frame, then midscale.
const INIT: [(u8, u16); 2] = [(0b0100, CTRL_WORD), (0b0011, 0x8000)];

/// Offset-binary code of `v` volts on the ±10 V range (nearest code).
fn code_of(v: f64) -> u16 {
    ((v + 10.0) / LSB_V).round().clamp(0.0, 65535.0) as u16
}

fn volts(code: u16) -> f64 {
    -10.0 + code as f64 * 20.0 / 65536.0
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

#[test]
fn dac_reset_sequence_control_then_midscale() {
    for div in [2u32, 4, 6, 10] {
        let mut s = Sys::new(
            &format!("dac_reset_sequence_control_then_midscale_div{div}"),
            div,
            0,
        );
        s.settle(200 * div as usize);
        s.idle(50);
        let rx = s.finish();
        assert_eq!(codes(&rx), INIT, "sclk_div {div}");
        // back to back: the midscale frame follows the control frame with
        // sync_n high for sclk_div + 1 cycles
        assert_eq!(rx.frames[1].start - rx.frames[0].end, div as usize + 1);
    }
}

#[test]
fn dac_bad_sclk_div_is_rejected() {
    for bad in [0u32, 1, 3, 5, 255, 256, 1000] {
        let e = DacControl::new(bad, 0).expect_err("must be rejected");
        assert_eq!(
            e.to_string(),
            format!("sclk_div must be even and in 2..=254, got {bad}")
        );
        assert!(DacMaster::new(bad).is_err());
    }
    assert!(DacMaster::new(254).is_ok() && DacMaster::new(2).is_ok());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// A requested voltage inside the limit reaches the DAC within 1 LSB;
    /// outside it, the code is clamped to |code − 0x8000| <= DAC_LIMIT.
    #[test]
    fn dac_code_to_voltage_and_clamp(
        limit in prop_oneof![Just(18022u16), 0u16..0x8000, 0x7000u16..=0xFFFF],
        volts_req in prop::collection::vec(-10.0f64..10.0, 1..6),
        div in prop_oneof![Just(4u32), Just(2), Just(8)],
    ) {
        let mut s = Sys::new("dac_code_to_voltage_and_clamp", div, 0);
        s.settle(200 * div as usize);
        if limit != 18022 {
            s.write(A_DAC_LIMIT, limit as u32);
        }
        s.write(A_CONTROL, OUT_EN);
        for &v in &volts_req {
            s.write(A_DAC_CODE, code_of(v) as u32);
            s.settle(100 * div as usize);
        }
        let rx = s.finish();
        let got = codes(&rx);
        prop_assert_eq!(got.len(), 2 + volts_req.len());
        prop_assert_eq!(&got[..2], &INIT[..]);
        let lim_v = limit as f64 * LSB_V;
        for (k, &v) in volts_req.iter().enumerate() {
            let (cmd, code) = got[2 + k];
            prop_assert_eq!(cmd, 0b0011);
            let dev = code as i32 - 0x8000;
            prop_assert!(dev.unsigned_abs() <= limit as u32, "code {:#x} beyond limit {}", code, limit);
            let want = v.clamp(-lim_v, lim_v).clamp(-10.0, 10.0 - LSB_V);
            prop_assert!((volts(code) - want).abs() <= LSB_V,
                "requested {} V (limit {} V): DAC at {} V", v, lim_v, volts(code));
        }
    }
}

#[test]
fn dac_default_limit_is_5v5() {
    let mut s = Sys::new("dac_default_limit_is_5v5", 4, 0);
    s.settle(400);
    s.write(A_CONTROL, OUT_EN);
    for v in [9.0, -9.0, 5.5, -5.5] {
        s.write(A_DAC_CODE, code_of(v) as u32);
        s.settle(400);
    }
    let rx = s.finish();
    for f in &rx.frames[2..] {
        let v = volts(f.data);
        assert!(
            (v.abs() - 5.5).abs() <= LSB_V,
            "{v} V is not ±5.5 V within 1 LSB"
        );
    }
}

#[test]
fn dac_midscale_while_out_en_off_or_fault() {
    let mut s = Sys::new("dac_midscale_while_out_en_off_or_fault", 4, 0);
    s.settle(400);
    s.write(A_DAC_CODE, 0x9000); // OUT_EN = 0
    s.settle(400);
    s.write(A_CONTROL, OUT_EN | QERR_FAULT);
    s.write(A_DAC_CODE, 0x9001);
    s.settle(400);
    s.qerr(); // fault
    s.settle(400);
    s.write(A_DAC_CODE, 0x9002); // faulted
    s.settle(400);
    s.write(A_CONTROL, OUT_EN | QERR_FAULT | CLEAR); // clear, not re-armed
    s.write(A_DAC_CODE, 0x9003);
    s.settle(400);
    s.write(A_CONTROL, OUT_EN | QERR_FAULT); // re-arm
    s.write(A_DAC_CODE, 0x9004);
    s.settle(400);
    assert_eq!(s.read(A_STATUS) & 0x10, 0, "FAULT cleared");
    let rx = s.finish();
    assert_eq!(
        codes(&rx)[2..],
        [
            data(0x8000), // OUT_EN = 0
            data(0x9001),
            data(0x8000), // entering fault
            data(0x8000), // write while faulted
            data(0x8000), // cleared but not re-armed
            data(0x9004)
        ]
    );
}

#[test]
fn dac_writes_during_frame_are_held_latest_wins() {
    let mut s = Sys::new("dac_writes_during_frame_are_held_latest_wins", 4, 0);
    s.settle(400);
    s.write(A_CONTROL, OUT_EN);
    s.write(A_DAC_CODE, 0x8100);
    // the frame (96 cycles) is in flight: three more writes
    s.write(A_DAC_CODE, 0x8200);
    s.write(A_DAC_CODE, 0x8300);
    assert!(s.read(A_STATUS) & 0x4 != 0, "DAC_BUSY during a frame");
    s.write(A_DAC_CODE, 0x8400);
    s.settle(400);
    assert_eq!(s.read(A_STATUS) & 0x4, 0, "DAC_BUSY clears");
    let rx = s.finish();
    assert_eq!(codes(&rx)[2..], [data(0x8100), data(0x8400)]);
    assert_eq!(rx.frames[3].start - rx.frames[2].end, 5, "sent right after");
}

#[test]
fn dac_fault_and_out_en_off_send_midscale_at_once() {
    let mut s = Sys::new("dac_fault_and_out_en_off_send_midscale_at_once", 4, 0);
    s.settle(400);
    s.write(A_CONTROL, OUT_EN | QERR_FAULT);
    s.write(A_DAC_CODE, 0x8123);
    s.idle(20); // frame in flight
    let fault_cycle = s.cycle;
    s.qerr();
    s.settle(400);
    // idle bus: clear, re-arm, then OUT_EN = 0
    s.write(A_CONTROL, QERR_FAULT | CLEAR);
    s.write(A_CONTROL, OUT_EN);
    s.write(A_DAC_CODE, 0x7000);
    s.settle(400);
    let off_cycle = s.cycle + 3; // the write's first high AWE sample
    s.write(A_CONTROL, 0);
    s.settle(400);
    let rx = s.finish();
    assert_eq!(
        codes(&rx)[2..],
        [data(0x8123), data(0x8000), data(0x7000), data(0x8000)]
    );
    let f = &rx.frames;
    assert!(f[2].end > fault_cycle, "the in-flight frame completes");
    assert_eq!(f[3].start - f[2].end, 5, "midscale right after it");
    // idle bus: sync_n falls a few cycles after OUT_EN = 0 is written
    assert!(
        f[5].start - off_cycle <= 5,
        "midscale at once: {}",
        f[5].start - off_cycle
    );
}

#[test]
fn dac_watchdog_trip_sends_midscale() {
    let mut s = Sys::new("dac_watchdog_trip_sends_midscale", 4, 200);
    s.settle(400);
    s.write(A_WATCHDOG, 2);
    s.write(A_CONTROL, OUT_EN);
    s.write(A_DAC_CODE, 0x9999);
    s.idle(1000); // no more writes: 2 silent periods trip it
    let st = s.read(A_STATUS);
    let rx = s.finish();
    assert_eq!(st & 0x12, 0x12, "FAULT and WDT_TRIP set, STATUS = {st:#x}");
    assert_eq!(codes(&rx)[2..], [data(0x9999), data(0x8000)]);
}

#[test]
fn dac_reset_mid_frame_restarts_the_sequence() {
    let mut s = Sys::new("dac_reset_mid_frame_restarts_the_sequence", 4, 0);
    s.settle(400);
    s.write(A_CONTROL, OUT_EN);
    s.write(A_DAC_CODE, 0x8555);
    s.idle(30);
    s.pins(Pins { rst: true, ..IDLE });
    s.settle(400);
    let rx = s.finish();
    assert_eq!(rx.aborted, 1, "the truncated frame is discarded");
    assert_eq!(codes(&rx), [INIT[0], INIT[1], INIT[0], INIT[1]]);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// DAC_CODE writes at random times (back-to-back, during frames, after
    /// long pauses): the frames carry written codes in write order, never
    /// one twice; a write followed by two frame times of quiet is sent; the
    /// last frame carries the last write (the latest wins); no frame is cut.
    #[test]
    fn dac_random_writes_latest_wins(
        writes in prop::collection::vec((any::<u16>(), prop_oneof![3 => 0usize..20, 1 => 0usize..300]), 1..40),
        div in prop_oneof![Just(4u32), Just(2), Just(6)],
    ) {
        let mut s = Sys::new("dac_random_writes_latest_wins", div, 0);
        s.settle(200 * div as usize);
        s.write(A_DAC_LIMIT, 0xFFFF); // no clamping: frames carry the codes
        s.write(A_CONTROL, OUT_EN);
        let quiet = 2 * 25 * div as usize + 10;
        let mut must_send = vec![];
        for (k, &(code, gap)) in writes.iter().enumerate() {
            s.write(A_DAC_CODE, code as u32);
            s.idle(gap);
            if gap >= quiet {
                must_send.push(k);
            }
        }
        s.settle(400 * div as usize);
        let rx = s.finish();
        prop_assert_eq!(rx.aborted, 0);
        let sent: Vec<u16> = rx.frames[2..].iter().map(|f| f.data).collect();
        prop_assert!(rx.frames[2..].iter().all(|f| f.cmd == 0b0011));
        // in write order, each write at most once
        let mut next = 0;
        for &c in &sent {
            let pos = writes[next..].iter().position(|w| w.0 == c);
            prop_assert!(pos.is_some(), "frame {:#06x} is not a later write", c);
            next += pos.unwrap() + 1;
        }
        prop_assert_eq!(sent.last().copied(), Some(writes.last().unwrap().0), "the latest wins");
        for k in must_send {
            prop_assert!(sent.contains(&writes[k].0), "write {} ({:#06x}) followed by quiet was dropped", k, writes[k].0);
        }
    }
}
