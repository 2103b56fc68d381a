//! The board top `jcservo_top`, built by hand from the emitter's IR (the
//! same `Module` the core's printers consume) and printed in both languages.
//!
//! ```text
//!  clk_osc ─▶ PLL/MMCM(+BUFG) ─▶ clk        eclkout ─▶ SB_GB_IO ─▶ clk  (Synchronous)
//!  LOCK ─▶ lock_sync1 ─▶ lock_sync2 ─▶ por_cnt (0..15) ─▶ rst_q ─▶ core rst
//!  emif_ce_n ─▶ ce_sync1 ─▶ ce_sync2 ─▶ core (Asynchronous; also aoe/are/awe)
//!  emif_ea   ─▶ ea_d1 ─▶ ea_d2 ─▶ core         (two plain stages, aligned)
//!  emif_ed ◀▶ SB_IO/IOBUF[i] ─▶ pad_in ─▶ ed_in_d1 ─▶ ed_in_d2 ─▶ core
//!  Synchronous iCE40: emif_ce_n/aoe_n/are_n/awe_n/ea[i] ─▶ SB_IO input
//!  register ─▶ core; emif_ed ◀▶ SB_IO[i] (input registered too) ─▶ pad_in ─▶ core
//!               ◀─ I/O-cell register ◀─ core emif_ed_out[i]
//!               ◀─ I/O-cell OE register (one per pin) ◀─ core emif_ed_oe
//! ```
//!
//! Rules: the stage counts are the board's [`Pipeline`](super::emif::Pipeline) (the same numbers
//! the firmware's EMIF timing is derived from, [`super::emif`]). `rst` is 1
//! from configuration (power-up value) until LOCK has been seen through the
//! synchroniser for 16 cycles; the strobe stages power up at 1 (idle),
//! every other stage at 0; the synchroniser stages are `Reg::sync`
//! (`async_reg` / `ASYNC_REG`). The read data and its enable leave through
//! I/O-cell registers: SB_IO `PIN_TYPE = 6'b110101`
//! (PIN_OUTPUT_REGISTERED_ENABLE_REGISTERED, PIN_INPUT: output and OE
//! registered on `OUTPUT_CLK`, input unregistered; on a synchronous board
//! `6'b110100`, the input registered on `INPUT_CLK` too, and the strobes
//! and address through input-only SB_IOs `6'b000000`); on 7-series one
//! fabric register per pin for `I` and for `T = !emif_ed_oe` (power-up 1:
//! released), packed into the IOB by the constraints (`IOB TRUE`). Vendor
//! primitives are black boxes.

use std::collections::BTreeMap;

use super::{Board, ClockGen, Family, Ice40Pll, Mmcm};
use crate::emit::ir::{
    BinOp, BlackBoxPort, CmpOp, Conn, Ex, Instance, Module, Param, Reg, Stmt, Sym, SymKind, TEx, Ty,
};
use crate::emit::{EmitError, PortDir, PortInfo};
use jcservo_model::core::{CoreIn, CoreOut, CLOCK};

mod pads;
use pads::{bus_inputs, data_pads};

/// Name of the generated top module/entity.
pub const TOP_NAME: &str = "jcservo_top";

/// Cycles `rst` stays high after the synchronised LOCK.
pub const POR_CYCLES: u32 = 16;

struct B {
    syms: Vec<Sym>,
    regs: Vec<Reg>,
    instances: Vec<Instance>,
    body: Vec<Stmt>,
}

impl B {
    fn sym(&mut self, name: &str, width: usize, kind: SymKind) -> usize {
        self.syms.push(Sym {
            name: name.into(),
            rust: name.into(),
            ty: Ty::u(width),
            kind,
            is_clock: false,
            var: None,
            doc: None,
        });
        self.syms.len() - 1
    }
    fn width(&self, s: usize) -> usize {
        self.syms[s].ty.width
    }
    fn sig(&self, s: usize) -> TEx {
        TEx::new(Ex::Sig(s), Ty::u(self.width(s)))
    }
    /// A register `<name>_d`/`<name>_q`; returns (d, q).
    /// A register `<name>_q` (next value `<name>_d`) with its comment.
    fn reg(
        &mut self,
        name: &str,
        width: usize,
        init: u128,
        clock: usize,
        sync: bool,
        doc: &str,
    ) -> usize {
        let d = self.sym(&format!("{name}_d"), width, SymKind::RegD);
        let q = self.sym(&format!("{name}_q"), width, SymKind::RegQ(init));
        self.syms[q].doc = Some(doc.to_string());
        self.regs.push(Reg {
            d,
            q,
            clock,
            sync,
            reset: None,
        });
        q
    }
    fn assign(&mut self, t: usize, e: TEx) {
        self.body.push(Stmt::Assign(t, e));
    }
    /// `src` through `n` stages (`<base>_sync<k>` or `<base>_d<k>`);
    /// returns the last stage's output (`src` itself for `n = 0`).
    fn stages(
        &mut self,
        base: &str,
        src: usize,
        n: u32,
        init: u128,
        clock: usize,
        sync: bool,
    ) -> usize {
        let w = self.width(src);
        let mut prev = src;
        for k in 1..=n {
            let name = match sync {
                true => format!("{base}_sync{k}"),
                false => format!("{base}_d{k}"),
            };
            let doc = match sync {
                true => format!("`{base}` synchroniser stage {k} of {n}."),
                false => format!("`{base}` delay stage {k} of {n}."),
            };
            let q = self.reg(&name, w, init, clock, sync, &doc);
            let e = self.sig(prev);
            self.assign(q - 1, e);
            prev = q;
        }
        prev
    }
}

fn bb(ports: &[(&str, SymKind, usize)]) -> Option<Vec<BlackBoxPort>> {
    Some(
        ports
            .iter()
            .map(|(n, d, w)| BlackBoxPort {
                name: (*n).into(),
                dir: d.clone(),
                width: *w,
            })
            .collect(),
    )
}

fn conn(port: &str, sym: usize) -> Conn {
    Conn::whole(port, sym)
}

fn one(w: usize) -> TEx {
    TEx::lit(1, Ty::u(w))
}

fn zero(w: usize) -> TEx {
    TEx::lit(0, Ty::u(w))
}

/// Builds the top module for `board` with clock settings `gen` around a
/// core whose ports are `core_ports` (the emitted `jcservo_core`).
pub(crate) fn build(
    board: &Board,
    gen: ClockGen,
    core_ports: &[PortInfo],
) -> Result<Module, EmitError> {
    let mut b = B {
        syms: vec![],
        regs: vec![],
        instances: vec![],
        body: vec![],
    };
    let port = ports(&mut b, board);
    let clk_in = port[super::clock_port(board.bus)];
    let (clk, lock) = match gen {
        ClockGen::Direct if board.family == Family::Ice40 => (ice40_gb_io(&mut b, clk_in), None),
        ClockGen::Direct => (clk_in, None),
        ClockGen::Ice40(p) => ice40_pll(&mut b, clk_in, p),
        ClockGen::Mmcm(m) => mmcm(&mut b, board, clk_in, m),
    };
    let core_rst = power_on_reset(&mut b, clk, lock);
    let pipe = board.pipeline();
    let pads = data_pads(&mut b, board, pipe, port[super::EMIF_ED], clk);
    let to_core = bus_inputs(&mut b, board, pipe, &port, pads.pad_in, clk);
    let (ci, co) = (CoreIn::NAME, CoreOut::NAME);
    let drv_enable = drive_enable_n(&mut b, port[super::DRV_ENABLE_N]);
    core_instance(&mut b, core_ports, |n| {
        if n == CLOCK.name {
            Some(clk)
        } else if n == ci.rst {
            Some(core_rst)
        } else if n == co.emif_ed_out {
            Some(pads.ed_out)
        } else if n == co.emif_ed_oe {
            Some(pads.ed_oe)
        } else if n == co.drv_enable {
            Some(drv_enable)
        } else {
            to_core.get(n).or_else(|| port.get(n)).copied()
        }
    })?;
    b.syms[clk].is_clock = true;
    Ok(Module {
        name: TOP_NAME.into(),
        path: format!(
            "board: {} top (hand-built IR, jcservo_hdl::board::top)",
            board.name
        ),
        also: vec![],
        syms: b.syms,
        regs: b.regs,
        instances: b.instances,
        temps: vec![],
        body: b.body,
    })
}

/// The core's `drv_enable` (returned: the wire the core drives) onto the
/// active-low board pin `pin`.
fn drive_enable_n(b: &mut B, pin: usize) -> usize {
    let en = b.sym("core_drv_enable", 1, SymKind::StubOut);
    let e = TEx::new(Ex::Not(Box::new(b.sig(en))), Ty::u(1));
    b.assign(pin, e);
    en
}

/// The board's ports, in `board_ports` order: name → symbol.
fn ports(b: &mut B, board: &Board) -> BTreeMap<String, usize> {
    let mut port = BTreeMap::new();
    for p in board.ports() {
        let kind = match p.dir {
            PortDir::In => SymKind::In,
            PortDir::Out => SymKind::Out,
            PortDir::InOut => SymKind::InOut,
        };
        let s = b.sym(&p.name, p.width, kind);
        b.syms[s].doc = Some(crate::emit::docs::ascii(p.doc));
        port.insert(p.name.clone(), s);
    }
    port
}

/// The clock pin through `SB_GB_IO` straight onto the global network (the
/// pin's dedicated GBIN path, no fabric routing); returns the clock.
/// `PACKAGE_PIN` is declared an input: the board port is one.
fn ice40_gb_io(b: &mut B, clk_in: usize) -> usize {
    use SymKind::{In, Out, StubOut};
    let clk = b.sym(CLOCK.name, 1, StubOut);
    b.instances.push(Instance {
        label: "u_clk_gb".into(),
        module: "SB_GB_IO".into(),
        conns: vec![
            conn("PACKAGE_PIN", clk_in),
            conn("GLOBAL_BUFFER_OUTPUT", clk),
        ],
        params: vec![("PIN_TYPE".into(), Param::Bits(6, 0b000001))],
        black_box: bb(&[("PACKAGE_PIN", In, 1), ("GLOBAL_BUFFER_OUTPUT", Out, 1)]),
    });
    clk
}

/// The iCE40 PLL from `clk_in`; returns (clock, LOCK).
fn ice40_pll(b: &mut B, clk_in: usize, p: Ice40Pll) -> (usize, Option<usize>) {
    use SymKind::{In, Out, StubIn, StubOut};
    let clk = b.sym(CLOCK.name, 1, StubOut);
    let lock = b.sym("pll_lock", 1, StubOut);
    let resetb = b.sym("pll_resetb", 1, StubIn);
    let bypass = b.sym("pll_bypass", 1, StubIn);
    b.assign(resetb, one(1));
    b.assign(bypass, zero(1));
    b.instances.push(Instance {
        label: "u_pll".into(),
        module: "SB_PLL40_CORE".into(),
        conns: vec![
            conn("REFERENCECLK", clk_in),
            conn("PLLOUTGLOBAL", clk),
            conn("LOCK", lock),
            conn("BYPASS", bypass),
            conn("RESETB", resetb),
        ],
        params: vec![
            ("FEEDBACK_PATH".into(), Param::Str("SIMPLE".into())),
            ("DIVR".into(), Param::Bits(4, p.divr.into())),
            ("DIVF".into(), Param::Bits(7, p.divf.into())),
            ("DIVQ".into(), Param::Bits(3, p.divq.into())),
            ("FILTER_RANGE".into(), Param::Bits(3, p.filter_range.into())),
        ],
        black_box: bb(&[
            ("REFERENCECLK", In, 1),
            ("PLLOUTGLOBAL", Out, 1),
            ("LOCK", Out, 1),
            ("BYPASS", In, 1),
            ("RESETB", In, 1),
        ]),
    });
    (clk, Some(lock))
}

/// The 7-series MMCM from `clk_in` and its output BUFG; returns (clock,
/// LOCKED).
fn mmcm(b: &mut B, board: &Board, clk_in: usize, m: Mmcm) -> (usize, Option<usize>) {
    use SymKind::{In, Out, StubIn, StubOut};
    let clk = b.sym(CLOCK.name, 1, StubOut);
    let unbuf = b.sym("mmcm_clkout0", 1, StubOut);
    let fb = b.sym("mmcm_clkfb", 1, StubOut);
    let lock = b.sym("mmcm_locked", 1, StubOut);
    let rst = b.sym("mmcm_rst", 1, StubIn);
    let pwrdwn = b.sym("mmcm_pwrdwn", 1, StubIn);
    b.assign(rst, zero(1));
    b.assign(pwrdwn, zero(1));
    let period_ns = 1e9 / board.clock_in_hz;
    b.instances.push(Instance {
        label: "u_mmcm".into(),
        module: "MMCME2_BASE".into(),
        conns: vec![
            conn("CLKIN1", clk_in),
            conn("CLKFBIN", fb),
            conn("CLKFBOUT", fb),
            conn("CLKOUT0", unbuf),
            conn("LOCKED", lock),
            conn("PWRDWN", pwrdwn),
            conn("RST", rst),
        ],
        params: vec![
            (
                "CLKIN1_PERIOD".into(),
                Param::Real(format!("{period_ns:.3}")),
            ),
            ("DIVCLK_DIVIDE".into(), Param::Int(m.divclk.into())),
            (
                "CLKFBOUT_MULT_F".into(),
                Param::Real(format!("{}.000", m.mult)),
            ),
            (
                "CLKOUT0_DIVIDE_F".into(),
                Param::Real(format!("{}.000", m.div)),
            ),
        ],
        black_box: bb(&[
            ("CLKIN1", In, 1),
            ("CLKFBIN", In, 1),
            ("CLKFBOUT", Out, 1),
            ("CLKOUT0", Out, 1),
            ("LOCKED", Out, 1),
            ("PWRDWN", In, 1),
            ("RST", In, 1),
        ]),
    });
    b.instances.push(Instance {
        label: "u_bufg".into(),
        module: "BUFG".into(),
        conns: vec![conn("I", unbuf), conn("O", clk)],
        params: vec![],
        black_box: bb(&[("I", In, 1), ("O", Out, 1)]),
    });
    (clk, Some(lock))
}

/// Power-on reset: LOCK through a synchroniser (or, without a PLL, "locked"
/// from configuration on through two plain stages), then `POR_CYCLES`
/// cycles; returns the core's `rst` input.
fn power_on_reset(b: &mut B, clk: usize, lock: Option<usize>) -> usize {
    let locked = match lock {
        Some(l) => b.stages("lock", l, 2, 0, clk, true),
        None => {
            let q1 = b.reg(
                "lock_d1",
                1,
                0,
                clk,
                false,
                "No PLL: \"locked\" 1 cycle after configuration.",
            );
            let q2 = b.reg(
                "lock_d2",
                1,
                0,
                clk,
                false,
                "No PLL: \"locked\" 2 cycles after configuration.",
            );
            b.assign(q1 - 1, one(1));
            let e = b.sig(q1);
            b.assign(q2 - 1, e);
            q2
        }
    };
    let cnt = b.reg(
        "por_cnt",
        4,
        0,
        clk,
        false,
        "Power-on reset: cycles since the clock locked.",
    );
    let rst_q = b.reg(
        CoreIn::NAME.rst,
        1,
        1,
        clk,
        false,
        "The core's reset: high until POR_CYCLES after lock.",
    );
    let full = TEx::new(
        Ex::Cmp(
            CmpOp::Eq,
            Box::new(b.sig(cnt)),
            Box::new(TEx::lit(u128::from(POR_CYCLES - 1), Ty::u(4))),
        ),
        Ty::u(1),
    );
    let inc = TEx::new(
        Ex::Bin(BinOp::Add, Box::new(b.sig(cnt)), Box::new(one(4))),
        Ty::u(4),
    );
    let next = TEx::new(
        Ex::Mux(Box::new(full.clone()), Box::new(b.sig(cnt)), Box::new(inc)),
        Ty::u(4),
    );
    let cnt_d = TEx::new(
        Ex::Mux(Box::new(b.sig(locked)), Box::new(next), Box::new(zero(4))),
        Ty::u(4),
    );
    b.assign(cnt - 1, cnt_d);
    let done = TEx::new(
        Ex::Bin(BinOp::LAnd, Box::new(b.sig(locked)), Box::new(full)),
        Ty::u(1),
    );
    b.assign(rst_q - 1, TEx::new(Ex::Not(Box::new(done)), Ty::u(1)));
    let core_rst = b.sym("core_rst", 1, SymKind::StubIn);
    let e = b.sig(rst_q);
    b.assign(core_rst, e);
    core_rst
}

/// The core instance, in the core's port order, each port connected to
/// `signal(name)` (an error if there is none or its width differs).
fn core_instance(
    b: &mut B,
    core_ports: &[PortInfo],
    signal: impl Fn(&str) -> Option<usize>,
) -> Result<(), EmitError> {
    let mut conns = vec![];
    for p in core_ports {
        let Some(s) = signal(&p.name) else {
            return Err(EmitError::Unsupported {
                block: TOP_NAME.into(),
                what: format!("core port `{}` has no board connection", p.name),
            });
        };
        if b.width(s) != p.width {
            return Err(EmitError::Unsupported {
                block: TOP_NAME.into(),
                what: format!(
                    "core port `{}` is {} bits, its board signal {}",
                    p.name,
                    p.width,
                    b.width(s)
                ),
            });
        }
        conns.push(conn(&p.name, s));
    }
    b.instances.push(Instance {
        label: "u_core".into(),
        module: "jcservo_core".into(),
        conns,
        params: vec![],
        black_box: None,
    });
    Ok(())
}
