//! Emitter proof on toy blocks: both languages lint/elaborate clean, and the
//! generated HDL simulates cycle-exactly like rust-hdl (Icarus and GHDL)
//! under pseudo-random stimulus. Expected values come from rust-hdl itself
//! (the reference semantics), never from the emitter.

#[path = "common/emitted.rs"]
mod rig;

use jcservo_hdl::emit::{self, Emitted, Header, Lang};
use jcservo_hdl::flow::{Mismatch, SimOutcome};
use jcservo_hdl::harness::{Clocked, Harness};
use rig::Recording;
use rust_hdl::prelude::*;

// ───────────────────────────── toy blocks ─────────────────────────────

/// 8-bit counter with enable and synchronous reset.
#[derive(LogicBlock, Default)]
pub struct Counter {
    pub clock: Signal<In, Clock>,
    pub rst: Signal<In, Bit>,
    pub en: Signal<In, Bit>,
    pub count: Signal<Out, Bits<8>>,
    cnt: DFF<Bits<8>>,
}

impl Logic for Counter {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, cnt);
        if self.rst.val() {
            self.cnt.d.next = 0.into();
        } else if self.en.val() {
            self.cnt.d.next = self.cnt.q.val() + 1;
        }
        self.count.next = self.cnt.q.val();
    }
}

impl Clocked for Counter {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}

/// Expression stress: precedence traps, mixed widths via bit_cast, slices,
/// dynamic shifts, reductions, nested if/match, read-after-write local.
#[derive(LogicBlock)]
pub struct Stress {
    pub clock: Signal<In, Clock>,
    pub rst: Signal<In, Bit>,
    pub a: Signal<In, Bits<8>>,
    pub b: Signal<In, Bits<8>>,
    pub c: Signal<In, Bits<8>>,
    pub d: Signal<In, Bits<4>>,
    pub sel: Signal<In, Bits<2>>,
    pub y1: Signal<Out, Bit>,
    pub y2: Signal<Out, Bits<8>>,
    pub y3: Signal<Out, Bit>,
    pub y4: Signal<Out, Bits<4>>,
    pub y5: Signal<Out, Bits<12>>,
    pub y6: Signal<Out, Bits<8>>,
    pub y7: Signal<Out, Bits<4>>,
    pub y8: Signal<Out, Bit>,
    pub y9: Signal<Out, Bits<8>>,
    pub y10: Signal<Out, Bits<32>>,
    t: Signal<Local, Bits<8>>,
    k: Constant<Bits<8>>,
    acc: DFF<Bits<8>>,
}

impl Default for Stress {
    fn default() -> Self {
        Self {
            clock: Default::default(),
            rst: Default::default(),
            a: Default::default(),
            b: Default::default(),
            c: Default::default(),
            d: Default::default(),
            sel: Default::default(),
            y1: Default::default(),
            y2: Default::default(),
            y3: Default::default(),
            y4: Default::default(),
            y5: Default::default(),
            y6: Default::default(),
            y7: Default::default(),
            y8: Default::default(),
            y9: Default::default(),
            y10: Default::default(),
            t: Default::default(),
            k: Constant::new(0xA5.into()),
            acc: Default::default(),
        }
    }
}

impl Logic for Stress {
    #[allow(clippy::precedence)]
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, acc);
        // Rust: (a & b) == c ; Verilog without parentheses: a & (b == c)
        self.y1.next = self.a.val() & self.b.val() == self.c.val();
        // (a + b) << 2, modulo 2^8
        self.y2.next = self.a.val() + self.b.val() << 2;
        // comparison of different widths through bit_cast; literal sized by context
        self.y3.next = bit_cast::<12, 8>(self.a.val()) + 300 > bit_cast::<12, 4>(self.d.val()) << 6;
        self.y4.next = self.a.val().get_bits::<4>(3) ^ self.d.val();
        // get_bits past the top zero-fills; subtraction wraps before the cast
        self.y5.next = bit_cast::<12, 8>(self.a.val() - self.b.val())
            | bit_cast::<12, 4>(self.c.val().get_bits::<4>(6));
        // read-after-write local
        self.t.next = self.a.val() ^ self.k.val();
        if self.t.val().get_bit(7) {
            self.t.next = self.t.val() + self.c.val();
        }
        match self.sel.val().index() {
            0 => self.y6.next = self.t.val(),
            1 => self.y6.next = self.acc.q.val(),
            2 => {
                if self.a.val() > self.b.val() {
                    self.y6.next = self.a.val();
                } else if self.a.val() == self.b.val() {
                    self.y6.next = 0x55.into();
                } else {
                    self.y6.next = self.b.val();
                }
            }
            _ => self.y6.next = !self.t.val(),
        }
        // truncation of a sum (pushed down) and of a dynamic right shift (temporary)
        self.y7.next = bit_cast::<4, 8>(self.a.val() + self.b.val())
            ^ bit_cast::<4, 8>(self.c.val() >> self.d.val());
        self.y8.next = self.a.val().any() && !self.b.val().all()
            || self.c.val().xor() && self.a.val().get_bit(self.d.val().get_bits::<3>(0).index());
        self.y9.next = self.b.val() << self.d.val();
        self.y10.next = bit_cast::<16, 8>(self.a.val()) * bit_cast::<16, 8>(self.c.val());
        if self.rst.val() {
            self.acc.d.next = 0.into();
        } else {
            self.acc.d.next = self.acc.q.val() + self.t.val() + self.b.val().get_bit(0);
        }
    }
}

impl Clocked for Stress {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}

/// Two identical counters (one shared module) and arithmetic on their outputs.
#[derive(LogicBlock, Default)]
pub struct Pair {
    pub clock: Signal<In, Clock>,
    pub rst: Signal<In, Bit>,
    pub en: Signal<In, Bit>,
    pub sum: Signal<Out, Bits<8>>,
    pub both: Signal<Out, Bit>,
    c1: Counter,
    c2: Counter,
}

impl Logic for Pair {
    #[hdl_gen]
    fn update(&mut self) {
        self.c1.clock.next = self.clock.val();
        self.c2.clock.next = self.clock.val();
        self.c1.rst.next = self.rst.val();
        self.c2.rst.next = self.rst.val();
        self.c1.en.next = self.en.val();
        self.c2.en.next = !self.en.val();
        self.sum.next = self.c1.count.val() + self.c2.count.val();
        self.both.next = self.c1.count.val().get_bit(0) & self.c2.count.val().get_bit(0);
    }
}

impl Clocked for Pair {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}

// ───────────────────────────── helpers ─────────────────────────────

fn header() -> Header {
    Header {
        generator: "jcservo-hdl emit tests".into(),
        lines: vec!["toy = true".into()],
    }
}

fn lint_both(v: &Emitted, h: &Emitted) {
    rig::lint(v, h).unwrap_or_else(|e| panic!("{e}"));
}

fn simulate_both(v: &Emitted, h: &Emitted, rec: &Recording) {
    rig::simulate_both(v, h, rec).unwrap_or_else(|e| panic!("{e}"));
}

/// The first mismatch of `rec` on the Verilog `v` (which must not pass).
fn first_mismatch(v: &Emitted, rec: &Recording) -> Mismatch {
    match rig::simulate(v, rec).unwrap_or_else(|e| panic!("{e}")) {
        SimOutcome::Mismatch(m) => m,
        SimOutcome::Pass { cycles } => panic!("the mutant passed {cycles} cycles"),
    }
}

fn emit2<B: Block>(b: &B, name: &str) -> (Emitted, Emitted) {
    let v = emit::emit(b, name, Lang::Verilog, &header()).unwrap_or_else(|e| panic!("{e}"));
    let h = emit::emit(b, name, Lang::Vhdl, &header()).unwrap_or_else(|e| panic!("{e}"));
    (v, h)
}

// ───────────────────────────── tests ─────────────────────────────

#[test]
fn counter_lints_and_matches_rust_hdl() {
    let (v, h) = emit2(&Counter::default(), "toy_counter");
    lint_both(&v, &h);
    let mut hs = Harness::new(Counter::default());
    let mut rng = fastrand::Rng::with_seed(0x1234_5678);
    let mut vec = Recording::new(&["rst", "en"], &["count"]);
    for cyc in 0..400 {
        let r = rng.u64(..);
        let rst = cyc == 0 || cyc == 350;
        let en = r >> 8 & 3 != 0;
        let out = hs.step(
            |b| {
                b.rst.next = rst;
                b.en.next = en;
            },
            |b| vec![b.count.val().to_u64()],
        );
        vec.rows.push((vec![rst as u64, en as u64], out));
    }
    // The stimulus must exercise wrap-around: the counter passes 255.
    assert!(vec.rows.iter().any(|r| r.1[0] == 255));
    simulate_both(&v, &h, &vec);
    // An off-by-one width (a 7-bit count register) must be caught.
    let mut m = v.clone();
    let top = m.files.last_mut().unwrap();
    assert!(
        top.contents.contains("reg [7:0] cnt_q = 8'h0;"),
        "{}",
        top.contents
    );
    top.contents = top
        .contents
        .replace("reg [7:0] cnt_q = 8'h0;", "reg [6:0] cnt_q = 7'h0;");
    let m = first_mismatch(&m, &vec);
    assert_eq!(m.port, "count", "{m:?}");
}

#[test]
fn stress_lints_and_matches_rust_hdl() {
    let (v, h) = emit2(&Stress::default(), "toy_stress");
    // every binary expression is parenthesised: the precedence trap prints safely
    let top = &v.files.last().unwrap().contents;
    assert!(top.contains("assign y1 = ((a & b) == c);"), "{top}");
    lint_both(&v, &h);
    let mut hs = Harness::new(Stress::default());
    let mut rng = fastrand::Rng::with_seed(0x9E37_79B9_7F4A_7C15);
    let ins = ["rst", "a", "b", "c", "d", "sel"];
    let outs = ["y1", "y2", "y3", "y4", "y5", "y6", "y7", "y8", "y9", "y10"];
    let mut vec = Recording::new(&ins, &outs);
    for cyc in 0..600 {
        let r = rng.u64(..);
        let mut i = vec![
            (cyc == 0 || r.is_multiple_of(61)) as u64,
            r >> 8 & 0xFF,
            r >> 16 & 0xFF,
            r >> 24 & 0xFF,
            r >> 32 & 0xF,
            r >> 36 & 3,
        ];
        if r >> 40 & 7 == 0 {
            i[2] = i[1]; // a == b sometimes
        }
        if r >> 43 & 7 == 0 {
            i[3] = i[1] & i[2]; // (a & b) == c sometimes
        }
        let ic = i.clone();
        let out = hs.step(
            |b| {
                b.rst.next = ic[0] != 0;
                b.a.next = ic[1].into();
                b.b.next = ic[2].into();
                b.c.next = ic[3].into();
                b.d.next = ic[4].into();
                b.sel.next = ic[5].into();
            },
            |b| {
                vec![
                    b.y1.val() as u64,
                    b.y2.val().to_u64(),
                    b.y3.val() as u64,
                    b.y4.val().to_u64(),
                    b.y5.val().to_u64(),
                    b.y6.val().to_u64(),
                    b.y7.val().to_u64(),
                    b.y8.val() as u64,
                    b.y9.val().to_u64(),
                    b.y10.val().to_u64(),
                ]
            },
        );
        vec.rows.push((i, out));
    }
    // y1 must be 1 at least once (the trap is only visible then).
    assert!(vec.rows.iter().any(|r| r.1[0] == 1));
    simulate_both(&v, &h, &vec);
}

#[test]
fn pair_shares_module_and_matches_rust_hdl() {
    let (v, h) = emit2(&Pair::default(), "toy_pair");
    let mods: Vec<&str> = v.files.iter().map(|f| f.module.as_str()).collect();
    assert_eq!(
        mods,
        ["toy_pair_c1", "toy_pair"],
        "identical counters share one module, top last"
    );
    assert_eq!(h.files[0].module, "jcservo_pkg");
    lint_both(&v, &h);
    let mut hs = Harness::new(Pair::default());
    let mut rng = fastrand::Rng::with_seed(77);
    let mut vec = Recording::new(&["rst", "en"], &["sum", "both"]);
    for cyc in 0..300 {
        let r = rng.u64(..);
        let rst = cyc == 0 || r.is_multiple_of(101);
        let en = r >> 9 & 1 != 0;
        let out = hs.step(
            |b| {
                b.rst.next = rst;
                b.en.next = en;
            },
            |b| vec![b.sum.val().to_u64(), b.both.val() as u64],
        );
        vec.rows.push((vec![rst as u64, en as u64], out));
    }
    simulate_both(&v, &h, &vec);
}

#[test]
fn mutated_design_is_caught_by_the_vectors() {
    // Drop the parentheses of y1 as rust-hdl's printer does: the vectors
    // recorded from rust-hdl must expose it.
    let (mut v, _) = emit2(&Stress::default(), "toy_stress");
    let top = v.files.last_mut().unwrap();
    assert!(top.contents.contains("assign y1 = ((a & b) == c);"));
    top.contents = top
        .contents
        .replace("assign y1 = ((a & b) == c);", "assign y1 = a & b == c;");
    let mut hs = Harness::new(Stress::default());
    let mut vec = Recording::new(&["rst", "a", "b", "c", "d", "sel"], &["y1"]);
    for (a, b, c) in [(0xF0u64, 0x3C, 0x30), (1, 2, 3), (0xFF, 0xFF, 0xFF)] {
        let out = hs.step(
            |u| {
                u.rst.next = true;
                u.a.next = a.into();
                u.b.next = b.into();
                u.c.next = c.into();
            },
            |u| vec![u.y1.val() as u64],
        );
        vec.rows.push((vec![1, a, b, c, 0, 0], out));
    }
    let m = first_mismatch(&v, &vec);
    assert_eq!((m.cycle, m.port.as_str()), (0, "y1"), "{m:?}");
}

#[test]
fn emission_is_deterministic() {
    for lang in [Lang::Verilog, Lang::Vhdl] {
        let a = emit::emit(&Stress::default(), "toy_stress", lang, &header()).unwrap();
        let b = emit::emit(&Stress::default(), "toy_stress", lang, &header()).unwrap();
        assert_eq!(a, b);
        let p1 = emit::emit(&Pair::default(), "toy_pair", lang, &header()).unwrap();
        let p2 = emit::emit(&Pair::default(), "toy_pair", lang, &header()).unwrap();
        assert_eq!(p1, p2);
    }
}

/// Signed arithmetic: add/sub/neg wrap, signed comparisons, casts.
#[derive(LogicBlock, Default)]
pub struct Sgn {
    pub clock: Signal<In, Clock>,
    pub a: Signal<In, Signed<8>>,
    pub b: Signal<In, Signed<8>>,
    pub ub: Signal<In, Bits<8>>,
    pub s: Signal<Out, Signed<8>>,
    pub lt: Signal<Out, Bit>,
    pub n: Signal<Out, Signed<8>>,
    pub u: Signal<Out, Bits<8>>,
    pub c: Signal<Out, Bit>,
    pub m: Signal<Out, Signed<8>>,
}

impl Logic for Sgn {
    #[hdl_gen]
    fn update(&mut self) {
        self.s.next = self.a.val() + self.b.val();
        self.lt.next = self.a.val() < self.b.val();
        self.n.next = -self.a.val();
        self.u.next = unsigned_cast(self.a.val() - self.b.val());
        self.c.next = signed_cast(self.ub.val()) > self.a.val();
        self.m.next = self.a.val() + (-3).into();
    }
}

impl Clocked for Sgn {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}

#[test]
fn signed_lints_and_matches_rust_hdl() {
    let (v, h) = emit2(&Sgn::default(), "toy_signed");
    lint_both(&v, &h);
    let mut hs = Harness::new(Sgn::default());
    let mut rng = fastrand::Rng::with_seed(0xABCD_EF01);
    let mut vec = Recording::new(&["a", "b", "ub"], &["s", "lt", "n", "u", "c", "m"]);
    let sv = |x: Signed<8>| x.inner().to_u64();
    for _ in 0..300 {
        let r = rng.u64(..);
        let (a, b, ub) = (r & 0xFF, r >> 8 & 0xFF, r >> 16 & 0xFF);
        let out = hs.step(
            |u| {
                u.a.next = signed_cast(Bits::<8>::from(a));
                u.b.next = signed_cast(Bits::<8>::from(b));
                u.ub.next = ub.into();
            },
            |u| {
                vec![
                    sv(u.s.val()),
                    u.lt.val() as u64,
                    sv(u.n.val()),
                    u.u.val().to_u64(),
                    u.c.val() as u64,
                    sv(u.m.val()),
                ]
            },
        );
        vec.rows.push((vec![a, b, ub], out));
    }
    // signed comparison differs from unsigned on mixed signs: both outcomes occur
    assert!(vec.rows.iter().any(|r| r.1[1] == 1) && vec.rows.iter().any(|r| r.1[1] == 0));
    simulate_both(&v, &h, &vec);
}
