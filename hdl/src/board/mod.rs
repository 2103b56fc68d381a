//! # Board support: from the bare core to a board's top level
//!
//! A [`Board`] describes what the core needs from a board: the clock input
//! and how the core clock is made from it, the bus clocking, and a pin for
//! every contract port. [`Board::validate`] checks it; [`top`] builds the
//! board top from the same IR as the core and prints it in Verilog and VHDL;
//! [`files`] writes the constraints, the pin table and the build scripts.
//!
//! ```text
//!   pins ──▶ ┌──────────────────────── jcservo_top ───────────────────────┐
//!  clk_in ──▶│ SB_PLL40_CORE / MMCME2_BASE ─clk─┬─▶ jcservo_core          │
//!            │   LOCK ─▶ 2-FF sync ─▶ 16-cycle POR ─rst─▶                 │
//!  strobes ─▶│ [Async: 2-FF sync, ea/ed_in alike; ECLKOUT: SB_IO input reg]│
//!  emif_ed ◀▶│ SB_IO / IOBUF ×32, out + OE registered ◀─▶ ed_in / ed_out  │
//!  enc, dac, irq, drv_enable ◀────────────────────────────────────────▶   │
//!            └─────────────────────────────────────────────────────────────┘
//! ```
//!
//! ## Rules
//! - The board ports are the contract ports of SPEC §2 minus `clk`/`rst`
//!   (made on the board), with `emif_ed_in`/`emif_ed_out`/`emif_ed_oe`
//!   merged into the 32-line bidirectional `emif_ed`, plus the clock input
//!   (`clk_osc` from the oscillator, or `eclkout` from the DSP). Every bit
//!   of every board port has exactly one pin; a pin serves one bit; a pin
//!   must be one of the board's header pins.
//! - The core clock is made within 0.5 % of [`CoreConfig::clk_hz`]
//!   ([`pll`]); an oscillator the PLL/MMCM cannot bring there is an error.
//! - [`BusClocking::Synchronous`]: the core runs on the DSP's ECLKOUT (no
//!   PLL); the strobes, address and write data pass one aligned stage, on
//!   iCE40 the SB_IO's own input register ([`Board::sb_io_input_registers`]),
//!   so the core sees them one cycle late and aligned (SPEC §1).
//!   [`BusClocking::Asynchronous`]: the core runs on the board's PLL; the
//!   four strobes pass a 2-flip-flop synchroniser (`async_reg`) and address
//!   and write data pass two plain stages, so the core sees all of them
//!   two cycles late and aligned. On every board the read data and its
//!   enable leave through I/O-cell registers (one cycle). These stage
//!   counts are the board's [`emif::Pipeline`]; [`Board::emif`] derives the
//!   EMIF timing the firmware must program from them.
//! - Reset: `rst` is high from configuration until 16 cycles after the
//!   synchronised PLL LOCK (always-locked for the direct clock).
//!
//! [`CoreConfig::clk_hz`]: jcservo_model::config::CoreConfig::clk_hz

pub mod boards;
pub mod emif;
pub mod files;
pub mod pll;
pub mod safety;
pub mod stubs;
pub mod tb;
pub mod top;

pub use boards::{by_name, BOARD_NAMES, DEFAULT_BOARD};
pub use pll::{ClockGen, Ice40Pll, Mmcm, CLOCK_TOLERANCE};

use jcservo_model::core::{CoreIn, CoreOut, Port};
use std::collections::BTreeMap;

/// FPGA family of a board (selects primitives and tools).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Lattice iCE40 (`SB_PLL40_CORE`, `SB_IO`; Yosys + nextpnr-ice40).
    Ice40,
    /// Xilinx 7-series (`MMCME2_BASE`, `BUFG`, `IOBUF`; Vivado).
    Xilinx7,
}

/// How the DSP's EMIF relates to the core clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BusClocking {
    /// The core clock is the DSP's ECLKOUT: strobes are synchronous (SPEC §1).
    Synchronous,
    /// The core clock comes from the board's oscillator: strobes are
    /// asynchronous and are synchronised in the top.
    Asynchronous,
}

/// One pin assignment: a board-port bit on a package pin.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PinAssign {
    /// Board port (`emif_ed`, `enc_a`, …).
    pub port: String,
    /// Bit of a bus port (`None` for 1-bit ports).
    pub bit: Option<usize>,
    /// Package pin (`C16`).
    pub pin: String,
}

impl PinAssign {
    /// `port` or `port[bit]`, as constraint files spell it.
    pub fn signal(&self) -> String {
        match self.bit {
            Some(b) => format!("{}[{b}]", self.port),
            None => self.port.clone(),
        }
    }
}

/// A header pin of a board: package pin, header name and position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HeaderPin {
    /// Package pin (`C16`).
    pub pin: String,
    /// Where on the board (`J2.3`, `Pmod JA pin 1`).
    pub location: String,
}

/// A board description.
#[derive(Debug, Clone, PartialEq)]
pub struct Board {
    /// Name (`hx8k-breakout`).
    pub name: String,
    /// One-line description.
    pub title: String,
    /// FPGA family.
    pub family: Family,
    /// Device/package for the tools (`hx8k`/`ct256`, `xc7a35ticsg324-1L`).
    pub device: String,
    /// Package.
    pub package: String,
    /// Frequency of the clock input in Hz (oscillator or ECLKOUT).
    pub clock_in_hz: f64,
    /// Bus clocking.
    pub bus: BusClocking,
    /// I/O standard for the Xilinx constraints (`LVCMOS33`); empty on iCE40.
    pub io_standard: String,
    /// Pins on the board's headers (and the clock pin).
    pub header: Vec<HeaderPin>,
    /// The pin map.
    pub pins: Vec<PinAssign>,
    /// Package pins that drive a global clock buffer directly; the clock
    /// input must be on one of them (a clock elsewhere reaches the clock
    /// network through fabric routing, whose delay nothing bounds).
    pub clock_pins: Vec<String>,
}

/// A board port (after the bus merge) with its width and direction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoardPort {
    /// Name.
    pub name: String,
    /// Width.
    pub width: usize,
    /// Direction (`In`, `Out`, `InOut`).
    pub dir: crate::emit::PortDir,
    /// One-line description (the core port's, SPEC §2), the port's comment
    /// in the emitted top.
    pub doc: &'static str,
}

/// Board description errors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoardError {
    /// `--board NAME` is not a known board.
    #[error("unknown board `{name}`; choices: {choices}")]
    UnknownBoard {
        /// The name given.
        name: String,
        /// The known boards, comma-separated.
        choices: String,
    },
    /// Two bits share a pin.
    #[error("pin `{pin}` is used twice: by `{first}` and by `{second}`; free header pins: {free}")]
    PinUsedTwice {
        /// The pin.
        pin: String,
        /// Its first user.
        first: String,
        /// Its second user.
        second: String,
        /// Header pins nobody uses.
        free: String,
    },
    /// A contract port bit without a pin.
    #[error("contract port `{port}` has no pin; every one of these needs a pin: {choices}")]
    MissingPort {
        /// The port bit (`emif_ed[7]`).
        port: String,
        /// All board port bits, comma-separated.
        choices: String,
    },
    /// A pin map entry that is not a board port bit.
    #[error("`{port}` is not a board port; choices: {choices}")]
    UnknownPort {
        /// The name given.
        port: String,
        /// All board port bits.
        choices: String,
    },
    /// A pin that is not on the board's headers.
    #[error("pin `{pin}` (for `{port}`) is not a header pin of {board}; choices: {choices}")]
    UnknownPin {
        /// The pin.
        pin: String,
        /// Its user.
        port: String,
        /// Board name.
        board: String,
        /// Header pins.
        choices: String,
    },
    /// The clock generator cannot reach the core clock within 0.5 %.
    #[error("{generator} cannot make {target_mhz:.4} MHz from {fin_mhz:.4} MHz within 0.5 %: nearest reachable {nearest}")]
    ClockUnreachable {
        /// `SB_PLL40_CORE`, `MMCME2_BASE` or `direct clock`.
        generator: String,
        /// Input frequency.
        fin_mhz: f64,
        /// Target.
        target_mhz: f64,
        /// Nearest reachable frequencies.
        nearest: String,
    },
    /// A scalar parameter outside its rule.
    #[error("board parameter `{param}`: {rule}")]
    BadParam {
        /// Parameter name.
        param: String,
        /// Its rule and the value given.
        rule: String,
    },
}

/// The board's bidirectional EMIF data port: the core's `emif_ed_in`,
/// `emif_ed_out` and `emif_ed_oe` merged on the pads.
pub const EMIF_ED: &str = "emif_ed";

/// The board's active-low drive enable: the core's `drv_enable` inverted,
/// so a pin floating high (iCE40 I/Os have weak pull-ups while the FPGA
/// configures) means "drive off" (SPEC §2.1).
pub const DRV_ENABLE_N: &str = "drv_enable_n";

/// The board ports (see the [module rules](self)): the clock input, then
/// the core's ports in [`CoreIn::PORTS`]/[`CoreOut::PORTS`] order without
/// `rst` (made on the board), the write data standing for [`EMIF_ED`],
/// the read data and its enable left out (merged into it), and
/// `drv_enable` brought out inverted as [`DRV_ENABLE_N`].
pub fn board_ports(bus: BusClocking) -> Vec<BoardPort> {
    use crate::emit::PortDir::{In, InOut, Out};
    let (i, o) = (CoreIn::NAME, CoreOut::NAME);
    let p = |name: &str, width: u32, dir, doc| BoardPort {
        name: name.into(),
        width: width as usize,
        dir,
        doc,
    };
    let clock_doc = match bus {
        BusClocking::Synchronous => {
            "The DSP's ECLKOUT: the core clock (the EMIF is synchronous to it)."
        }
        BusClocking::Asynchronous => {
            "The board oscillator: the PLL's reference for the core clock."
        }
    };
    let mut v = vec![p(clock_port(bus), 1, In, clock_doc)];
    for q in CoreIn::PORTS.iter().filter(|q| q.name != i.rst) {
        v.push(match q.name == i.emif_ed_in {
            true => p(
                EMIF_ED,
                q.width,
                InOut,
                "EMIF data ED[31:0]: the FPGA drives it only during a read strobe.",
            ),
            false => p(q.name, q.width, In, q.doc),
        });
    }
    let merged = |q: &&Port| q.name == o.emif_ed_out || q.name == o.emif_ed_oe;
    for q in CoreOut::PORTS.iter().filter(|q| !merged(q)) {
        v.push(match q.name == o.drv_enable {
            true => p(
                DRV_ENABLE_N,
                q.width,
                Out,
                "Drive enable, active low: high (or floating) is drive off (SPEC sec. 2.1).",
            ),
            false => p(q.name, q.width, Out, q.doc),
        });
    }
    v
}

/// Name of the clock input port.
pub fn clock_port(bus: BusClocking) -> &'static str {
    match bus {
        BusClocking::Synchronous => "eclkout",
        BusClocking::Asynchronous => "clk_osc",
    }
}

fn bits_of(ports: &[BoardPort]) -> Vec<String> {
    ports
        .iter()
        .flat_map(|p| {
            (0..p.width).map(move |b| {
                if p.width == 1 {
                    p.name.clone()
                } else {
                    format!("{}[{b}]", p.name)
                }
            })
        })
        .collect()
}

impl Board {
    /// The board ports of this board.
    pub fn ports(&self) -> Vec<BoardPort> {
        board_ports(self.bus)
    }

    /// Checks the description and computes the clock generator settings
    /// for a core clock of `core_hz`.
    pub fn validate(&self, core_hz: f64) -> Result<ClockGen, BoardError> {
        self.check_pins()?;
        self.check_clock_pin()?;
        if !(self.clock_in_hz.is_finite() && self.clock_in_hz > 0.0) {
            return Err(BoardError::BadParam {
                param: "clock_in_hz".into(),
                rule: format!(
                    "must be a positive frequency in Hz, got {}",
                    self.clock_in_hz
                ),
            });
        }
        self.clock_gen(core_hz)
    }

    /// Every pin assignment names a port bit and a header pin, no pin or
    /// bit is assigned twice, and every port bit has a pin.
    fn check_pins(&self) -> Result<(), BoardError> {
        let bits = bits_of(&self.ports());
        let choices = bits.join(", ");
        let header: Vec<&str> = self.header.iter().map(|h| h.pin.as_str()).collect();
        let mut by_pin: BTreeMap<&str, String> = BTreeMap::new();
        let mut by_bit: BTreeMap<String, &str> = BTreeMap::new();
        for a in &self.pins {
            let sig = a.signal();
            if !bits.contains(&sig) {
                return Err(BoardError::UnknownPort { port: sig, choices });
            }
            if !header.contains(&a.pin.as_str()) {
                return Err(BoardError::UnknownPin {
                    pin: a.pin.clone(),
                    port: sig,
                    board: self.name.clone(),
                    choices: header.join(", "),
                });
            }
            if let Some(first) = by_pin.get(a.pin.as_str()) {
                return Err(BoardError::PinUsedTwice {
                    pin: a.pin.clone(),
                    first: first.clone(),
                    second: sig,
                    free: self.free_pins(&header),
                });
            }
            if by_bit.insert(sig.clone(), a.pin.as_str()).is_some() {
                return Err(BoardError::BadParam {
                    param: "pins".into(),
                    rule: format!("`{sig}` is assigned twice (one pin per port bit)"),
                });
            }
            by_pin.insert(a.pin.as_str(), sig);
        }
        if let Some(missing) = bits.iter().find(|b| !by_bit.contains_key(*b)) {
            return Err(BoardError::MissingPort {
                port: missing.clone(),
                choices,
            });
        }
        Ok(())
    }

    /// The clock input is on a global-buffer pin.
    fn check_clock_pin(&self) -> Result<(), BoardError> {
        let port = clock_port(self.bus);
        let pin = self.pin_of(port).unwrap_or("");
        if self.clock_pins.iter().any(|p| p == pin) {
            return Ok(());
        }
        Err(BoardError::BadParam {
            param: format!("pin of `{port}`"),
            rule: format!(
                "{pin} is not a global-buffer pin of {} {}; choices: {}",
                self.device,
                self.package,
                self.clock_pins.join(", ")
            ),
        })
    }

    /// The header pins no assignment uses (`none` if every one is used).
    fn free_pins(&self, header: &[&str]) -> String {
        let used: Vec<&str> = self.pins.iter().map(|p| p.pin.as_str()).collect();
        let free: Vec<&str> = header
            .iter()
            .copied()
            .filter(|h| !used.contains(h))
            .collect();
        if free.is_empty() {
            "none".into()
        } else {
            free.join(", ")
        }
    }

    /// The clock generator settings for a core clock of `core_hz`.
    fn clock_gen(&self, core_hz: f64) -> Result<ClockGen, BoardError> {
        match (self.bus, self.family) {
            (BusClocking::Synchronous, _) => {
                if (self.clock_in_hz - core_hz).abs() <= CLOCK_TOLERANCE * core_hz {
                    Ok(ClockGen::Direct)
                } else {
                    Err(BoardError::ClockUnreachable {
                        generator: "direct clock (ECLKOUT, no PLL)".into(),
                        fin_mhz: self.clock_in_hz / 1e6,
                        target_mhz: core_hz / 1e6,
                        nearest: format!("{:.4} MHz only", self.clock_in_hz / 1e6),
                    })
                }
            }
            (BusClocking::Asynchronous, Family::Ice40) => {
                pll::ice40_pll(self.clock_in_hz, core_hz).map(ClockGen::Ice40)
            }
            (BusClocking::Asynchronous, Family::Xilinx7) => {
                pll::xilinx_mmcm(self.clock_in_hz, core_hz).map(ClockGen::Mmcm)
            }
        }
    }

    /// The pin of a board-port bit (`emif_ed[3]`), if assigned.
    pub fn pin_of(&self, signal: &str) -> Option<&str> {
        self.pins
            .iter()
            .find(|p| p.signal() == signal)
            .map(|p| p.pin.as_str())
    }

    /// The header location of a package pin.
    pub fn location_of(&self, pin: &str) -> &str {
        self.header
            .iter()
            .find(|h| h.pin == pin)
            .map_or("?", |h| h.location.as_str())
    }
}
