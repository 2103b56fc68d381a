//! The board top's bus pads: the data bus's bidirectional buffers with
//! their I/O-cell registers, and the bus inputs on their way to the core
//! (synchronisers, plain stages, or on a synchronous iCE40 board the
//! SB_IO's own input registers).
//!
//! ```text
//!   synchronous iCE40 (Board::sb_io_input_registers):
//!   emif_ce_n ─▶ pin_ce_n ─▶ SB_IO 6'b000000 (D_IN_0 registered on INPUT_CLK = clk) ─▶ core_ce_n
//!   emif_ea[i] ─▶ pin_ea<i> ─▶ SB_IO 6'b000000 ─▶ core_ea[i]        (also aoe_n, are_n, awe_n)
//!   emif_ed[i] ◀▶ SB_IO 6'b110100 (output, OE and input registered) ─▶ pad_in[i] ─▶ core
//! ```
//!
//! Rules: every SB_IO of such a top connects the same ports (one VHDL
//! component serves them all; an I/O tile's two pads share its clocks, so
//! each takes the core clock on both `INPUT_CLK` and `OUTPUT_CLK`); the
//! input-only cells' output side is off (`PIN_TYPE[5:2]` = 0000, `D_OUT_0`
//! and `OUTPUT_ENABLE` tied low). Their `PACKAGE_PIN` (`inout`) takes the
//! board port through a wire `pin_<name>`: VHDL cannot associate an `in`
//! port with an `inout` formal. The input registers have no power-up value
//! of their own; the first clock edge loads them, long before the core
//! leaves reset.

use std::collections::BTreeMap;

use super::{bb, conn, zero, B};
use crate::board::emif::Pipeline;
use crate::board::{Board, Family};
use crate::emit::ir::{Conn, Ex, Instance, Param, SymKind, TEx, Ty};
use jcservo_model::core::CoreIn;

/// The top's pad-side signals of the core's data bus.
pub(super) struct Pads {
    /// What the pads read (32 bits).
    pub(super) pad_in: usize,
    /// The core's `emif_ed_out`.
    pub(super) ed_out: usize,
    /// The core's `emif_ed_oe`.
    pub(super) ed_oe: usize,
}

/// One bidirectional pad buffer per bit of the data bus `ed`, the read
/// data and its enable through `p.output_stages` (0 or 1) I/O-cell
/// registers on `clk`: SB_IO with its own output and OE flops (and, with
/// [`Board::sb_io_input_registers`], its input flop: `pad_in` is then the
/// first input stage), or IOBUF fed by one `I` and one `T` register per
/// pin on 7-series.
pub(super) fn data_pads(b: &mut B, board: &Board, p: Pipeline, ed: usize, clk: usize) -> Pads {
    use SymKind::{StubIn, StubOut};
    assert!(
        p.output_stages <= 1,
        "a board top has at most one I/O-cell register on the data bus"
    );
    let registered = p.output_stages == 1;
    let pad_in = b.sym("pad_in", 32, StubOut);
    let ed_out = b.sym("core_ed_out", 32, StubOut);
    let ed_oe = b.sym("core_ed_oe", 1, StubOut);
    if board.family == Family::Ice40 {
        let clk_bit = registered.then_some(clk);
        let input_clk = board.sb_io_input_registers().then_some(clk);
        for i in 0..32 {
            let io = sb_io(i, ed, pad_in, ed_out, ed_oe, clk_bit, input_clk);
            b.instances.push(io);
        }
    } else {
        // T = 1 releases the pin: a register powers up released.
        let not_oe = TEx::new(Ex::Not(Box::new(b.sig(ed_oe))), Ty::u(1));
        let all_t = TEx::new(
            Ex::Mux(
                Box::new(not_oe),
                Box::new(TEx::lit(u128::from(u32::MAX), Ty::u(32))),
                Box::new(zero(32)),
            ),
            Ty::u(32),
        );
        let (o, t) = if registered {
            let o = b.reg(
                "ed_o",
                32,
                0,
                clk,
                false,
                "EMIF read data to the pads (I/O-cell register).",
            );
            let t = b.reg(
                "ed_t",
                32,
                u128::from(u32::MAX),
                clk,
                false,
                "EMIF tristate per bit, 1 = released (I/O-cell register).",
            );
            let e = b.sig(ed_out);
            b.assign(o - 1, e);
            b.assign(t - 1, all_t);
            (o, t)
        } else {
            let t = b.sym("pad_t", 32, StubIn);
            b.assign(t, all_t);
            (ed_out, t)
        };
        for i in 0..32 {
            b.instances.push(iobuf(i, ed, pad_in, o, t));
        }
    }
    Pads {
        pad_in,
        ed_out,
        ed_oe,
    }
}

fn bit(port: &str, sym: usize, i: usize) -> Conn {
    Conn {
        port: port.into(),
        sym,
        bit: Some(i),
    }
}

/// SB_IO for bit `i`: registered output and OE on `clk` (PIN_TYPE
/// 6'b1101xx), or with `clk = None` combinational (6'b1010xx); the input
/// registered on `input_clk` when given (`PIN_TYPE[1:0]` = 00), else
/// unregistered (01).
fn sb_io(
    i: usize,
    ed: usize,
    pad_in: usize,
    ed_out: usize,
    ed_oe: usize,
    clk: Option<usize>,
    input_clk: Option<usize>,
) -> Instance {
    let mut conns = vec![
        bit("PACKAGE_PIN", ed, i),
        conn("OUTPUT_ENABLE", ed_oe),
        bit("D_OUT_0", ed_out, i),
        bit("D_IN_0", pad_in, i),
    ];
    let output = match clk {
        Some(c) => {
            conns.push(conn("OUTPUT_CLK", c));
            0b110100
        }
        None => 0b101000,
    };
    let input = match input_clk {
        Some(c) => {
            conns.push(conn("INPUT_CLK", c));
            0b00
        }
        None => 0b01,
    };
    sb_io_cell(format!("u_io_ed{i}"), conns, output | input)
}

/// An input-only SB_IO `label` on the 1-bit `pin` registering it on `clk`
/// into bit `i` of `q` (`None`: all of the 1-bit `q`): PIN_TYPE 6'b000000
/// (no output, registered input), the same ports as the data pads' SB_IO
/// (`off` on `OUTPUT_ENABLE` and `D_OUT_0`).
fn sb_io_input(
    label: String,
    pin: usize,
    q: usize,
    i: Option<usize>,
    clk: usize,
    off: usize,
) -> Instance {
    let conns = vec![
        conn("PACKAGE_PIN", pin),
        conn("OUTPUT_ENABLE", off),
        conn("D_OUT_0", off),
        match i {
            Some(i) => bit("D_IN_0", q, i),
            None => conn("D_IN_0", q),
        },
        conn("OUTPUT_CLK", clk),
        conn("INPUT_CLK", clk),
    ];
    sb_io_cell(label, conns, 0b000000)
}

/// The SB_IO ports a top connects, in declaration order, with their
/// directions.
const SB_IO_PORTS: [(&str, SymKind); 6] = [
    ("PACKAGE_PIN", SymKind::InOut),
    ("OUTPUT_ENABLE", SymKind::In),
    ("D_OUT_0", SymKind::In),
    ("D_IN_0", SymKind::Out),
    ("OUTPUT_CLK", SymKind::In),
    ("INPUT_CLK", SymKind::In),
];

/// An SB_IO `label` with `conns`, PIN_TYPE `pin_type` and no pull-up; its
/// black box declares the [`SB_IO_PORTS`] it connects.
fn sb_io_cell(label: String, conns: Vec<Conn>, pin_type: u128) -> Instance {
    let ports: Vec<(&str, SymKind, usize)> = SB_IO_PORTS
        .iter()
        .filter(|(name, _)| conns.iter().any(|c| c.port == *name))
        .map(|(name, dir)| (*name, dir.clone(), 1))
        .collect();
    Instance {
        label,
        module: "SB_IO".into(),
        conns,
        params: vec![
            ("PIN_TYPE".into(), Param::Bits(6, pin_type)),
            ("PULLUP".into(), Param::Bits(1, 0)),
        ],
        black_box: bb(&ports),
    }
}

/// IOBUF for bit `i` of `ed`: `I` from bit `i` of `o`, `T` from bit `i` of
/// `t`, `O` into bit `i` of `pad_in`.
fn iobuf(i: usize, ed: usize, pad_in: usize, o: usize, t: usize) -> Instance {
    use SymKind::{In, InOut, Out};
    Instance {
        label: format!("u_io_ed{i}"),
        module: "IOBUF".into(),
        conns: vec![
            bit("IO", ed, i),
            bit("I", o, i),
            bit("T", t, i),
            bit("O", pad_in, i),
        ],
        params: vec![],
        black_box: bb(&[("IO", InOut, 1), ("I", In, 1), ("T", In, 1), ("O", Out, 1)]),
    }
}

/// The bus inputs of the core (core port → symbol): each through
/// `p.input_stages` stages (synchronisers for the strobes, plain stages
/// for address and data), the pins themselves when there are none; with
/// [`Board::sb_io_input_registers`] the strobes and address through
/// input-only SB_IO registers and the data as the data pads registered it.
pub(super) fn bus_inputs(
    b: &mut B,
    board: &Board,
    p: Pipeline,
    port: &BTreeMap<String, usize>,
    pad_in: usize,
    clk: usize,
) -> BTreeMap<String, usize> {
    let mut to_core = BTreeMap::new();
    let ci = CoreIn::NAME;
    let strobes = [
        (ci.emif_ce_n, "ce_n"),
        (ci.emif_aoe_n, "aoe_n"),
        (ci.emif_are_n, "are_n"),
        (ci.emif_awe_n, "awe_n"),
    ];
    let n = p.input_stages;
    if board.sb_io_input_registers() {
        assert_eq!(n, 1, "an SB_IO has one input register");
        let off = b.sym("io_out_off", 1, SymKind::StubIn);
        b.assign(off, zero(1));
        for (q, base) in strobes.into_iter().chain([(ci.emif_ea, "ea")]) {
            let src = port[q];
            let w = b.width(src);
            let reg = b.sym(&format!("core_{base}"), w, SymKind::StubOut);
            for i in 0..w {
                // one 1-bit wire per pad (Verilator reads a bit-select on
                // an inout connection as unused)
                let (name, bit_of) = match w {
                    1 => (base.to_string(), None),
                    _ => (format!("{base}{i}"), Some(i)),
                };
                let pin = b.sym(&format!("pin_{name}"), 1, SymKind::StubIn);
                let e = TEx::new(Ex::Select(src, i), Ty::u(1));
                b.assign(pin, e);
                let io = sb_io_input(format!("u_io_{name}"), pin, reg, bit_of, clk, off);
                b.instances.push(io);
            }
            to_core.insert(q.to_string(), reg);
        }
        to_core.insert(ci.emif_ed_in.into(), pad_in);
        return to_core;
    }
    if n == 0 {
        for (q, _) in strobes {
            to_core.insert(q.to_string(), port[q]);
        }
        to_core.insert(ci.emif_ea.into(), port[ci.emif_ea]);
        to_core.insert(ci.emif_ed_in.into(), pad_in);
        return to_core;
    }
    let mut via = |b: &mut B, core: &str, src: usize, base: &str, init, sync| {
        let q = b.stages(base, src, n, init, clk, sync);
        let s = b.sym(&format!("core_{base}"), b.width(src), SymKind::StubIn);
        let e = b.sig(q);
        b.assign(s, e);
        to_core.insert(core.to_string(), s);
    };
    for (q, base) in strobes {
        via(b, q, port[q], base, 1, true);
    }
    via(b, ci.emif_ea, port[ci.emif_ea], "ea", 0, false);
    via(b, ci.emif_ed_in, pad_in, "ed_in", 0, false);
    to_core
}
