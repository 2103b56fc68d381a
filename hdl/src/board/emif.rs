//! The C6713 EMIF asynchronous-interface timing (in EMIF clock cycles) a
//! board's firmware must program, derived from the board top's pipeline.
//!
//! ```text
//!   Asynchronous bus (strobes through n synchroniser flops, address/data
//!   through n plain stages; ED and OE through m I/O-cell registers):
//!        ___        setup      strobe        hold     ___
//!   AWE     \______________/‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾\___________/      (write)
//!   data  ==X==== stable from setup start to hold end ====X==
//!   every core edge that may see AWE low also samples stable data, ±1 core cycle
//!
//!   read: ARE falls at t0 → the first stage samples it by t0+T → n-1 more
//!         stages → the core's port sees it (cycle 1 of its strobe) → data
//!         at the core's port from its 3rd cycle → m output registers → pad
//!         by t0+(1+(n-1)+2+m)T+t_pad; the DSP latches at ARE's rise with
//!         setup t_su  ⇒ strobe covers (2+n+m)T + t_pad + t_su
//!         ARE rises at t1 → seen by the core by t1+nT → the core drops OE
//!         after the first cycle it sees ARE high → m registers → pad
//!         released by t1+(1+n+m)T+t_pad
//!         ⇒ read hold + turnaround covers (1+n+m)T + t_pad
//! ```
//!
//! Rules. Asynchronous: a phase that must cover `x` ns lasts
//! `floor(x / E) + 1` EMIF cycles of period `E` (strictly longer than `x`,
//! whatever the phase of the two clocks); write setup, strobe and hold and
//! read setup each cover one core cycle T. Synchronous (the EMIF clock is
//! the core clock, edges aligned, no sampling uncertainty): a phase lasts
//! `ceil(x / T)` cycles, with the same `x` as above: strobe
//! `(2+n+m)T + t_pad + t_su`, hold `(1+n+m)T + t_pad` (the first stage
//! samples the pins at the next edge, T after they change); write 1/1/1
//! and read setup 1 (SPEC §2: the `n` input stages delay strobes, address
//! and data alike, so a 1-cycle write strobe is still sampled exactly once,
//! with its address and data, and the core sees each phase as long as the
//! DSP drove it). At the core's own ports (no pads, no registers) the
//! SPEC §2 figures hold: [`CORE_PORTS`].
//!
//! | bus (T = 11.11 ns) | n | m | write s/t/h | read setup | read strobe | read hold |
//! |---|---|---|---|---|---|---|
//! | asynchronous, 100 MHz EMIF | 2 | 1 | 2/2/2 | 2 | 8 | 6 |
//! | synchronous (ECLKOUT = T) | 1 | 1 | 1/1/1 | 1 | 6 | 4 |
//! | core ports | 0 | 0 | 1/1/1 | 1 | 4 | 1 |

use super::{Board, BusClocking};

/// Pad delay budget (input or output, FPGA I/O cell and board) in ns.
pub const PAD_NS: f64 = 10.0;
/// C6713 read-data setup before the strobe's end, ns (data sheet figure).
pub const DSP_READ_SETUP_NS: f64 = 6.5;
/// The C6713's fastest EMIF clock (ECLKIN/ECLKOUT ≤ 100 MHz): phases long
/// enough at this clock are long enough at any slower one.
pub const EMIF_MAX_HZ: f64 = 100e6;

/// EMIF phases in EMIF clock cycles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EmifTiming {
    /// Write setup.
    pub write_setup: u32,
    /// Write strobe.
    pub write_strobe: u32,
    /// Write hold.
    pub write_hold: u32,
    /// Read setup.
    pub read_setup: u32,
    /// Read strobe.
    pub read_strobe: u32,
    /// Read hold plus turnaround.
    pub read_hold: u32,
}

/// SPEC §2 at the core's ports: write 1/1/1, read setup 1, strobe 4 (data
/// from the 3rd cycle), hold 1 (the core still drives in the first cycle it
/// samples the strobe high).
pub const CORE_PORTS: EmifTiming = EmifTiming {
    write_setup: 1,
    write_strobe: 1,
    write_hold: 1,
    read_setup: 1,
    read_strobe: 4,
    read_hold: 1,
};

/// The clock stages a board top puts between the pins and the core's EMIF
/// ports. [`super::top`] builds the top from it, and [`min_timing`] derives
/// the firmware's timing from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pipeline {
    /// How the bus relates to the core clock.
    pub bus: BusClocking,
    /// Stages on the strobes, address and write data (synchronisers on the
    /// strobes of an asynchronous bus; on a synchronous iCE40 bus the SB_IO
    /// input registers): the core sees the pins this many cycles late.
    pub input_stages: u32,
    /// I/O-cell registers on the read data and its output enable: the pads
    /// follow the core's `emif_ed_out`/`emif_ed_oe` this many cycles late.
    pub output_stages: u32,
}

/// Synchroniser depth on an asynchronous bus (2 flip-flops).
pub const SYNC_STAGES: u32 = 2;
/// Input registers on a synchronous bus (one aligned stage: the I/O cell's
/// own input register, so the pad-to-flop path is fixed and short).
pub const ALIGNED_INPUT_STAGES: u32 = 1;
/// I/O-cell output registers on the data bus and its enable.
pub const OUTPUT_STAGES: u32 = 1;

impl Pipeline {
    /// The pipeline of a board top on `bus`.
    pub fn of(bus: BusClocking) -> Self {
        Self {
            bus,
            input_stages: match bus {
                BusClocking::Asynchronous => SYNC_STAGES,
                BusClocking::Synchronous => ALIGNED_INPUT_STAGES,
            },
            output_stages: OUTPUT_STAGES,
        }
    }
}

/// A board's EMIF timing: what the firmware programs, and at which clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardEmif {
    /// The top's pipeline it is derived from.
    pub pipeline: Pipeline,
    /// The EMIF clock the cycle counts are for, Hz.
    pub emif_hz: f64,
    /// The minimum phases.
    pub timing: EmifTiming,
}

impl Board {
    /// The stages between this board's pins and the core.
    pub fn pipeline(&self) -> Pipeline {
        Pipeline::of(self.bus)
    }

    /// Whether the top's input stage is the SB_IO's own input register (a
    /// synchronous iCE40 board: strobes, address and data registered on
    /// the core clock in the I/O cell, `PIN_TYPE[1:0]` = 00); elsewhere the
    /// input stages are fabric flops.
    pub fn sb_io_input_registers(&self) -> bool {
        self.family == super::Family::Ice40 && self.bus == BusClocking::Synchronous
    }

    /// The EMIF timing the firmware must program for this board with the
    /// core at `core_hz`: on an asynchronous bus for the fastest EMIF clock
    /// ([`EMIF_MAX_HZ`], so any slower clock is covered too), on a
    /// synchronous one for ECLKOUT = the core clock.
    pub fn emif(&self, core_hz: f64) -> BoardEmif {
        let emif_hz = match self.bus {
            BusClocking::Asynchronous => EMIF_MAX_HZ,
            BusClocking::Synchronous => core_hz,
        };
        BoardEmif {
            pipeline: self.pipeline(),
            emif_hz,
            timing: min_timing(self.pipeline(), core_hz, emif_hz),
        }
    }
}

fn cover(ns: f64, e_ns: f64) -> u32 {
    (ns / e_ns).floor() as u32 + 1
}

fn cycles_aligned(ns: f64, t_ns: f64) -> u32 {
    // a hair below a whole number of cycles is that number (rounding of T)
    (ns / t_ns - 1e-9).ceil() as u32
}

/// The minimum timing for a top with pipeline `p`, the core at `core_hz`
/// and the EMIF clock at `emif_hz` (see the module rules).
pub fn min_timing(p: Pipeline, core_hz: f64, emif_hz: f64) -> EmifTiming {
    let t = 1e9 / core_hz;
    let (n, m) = (f64::from(p.input_stages), f64::from(p.output_stages));
    match p.bus {
        BusClocking::Synchronous => EmifTiming {
            read_strobe: cycles_aligned((2.0 + n + m) * t + PAD_NS + DSP_READ_SETUP_NS, t),
            read_hold: cycles_aligned((1.0 + n + m) * t + PAD_NS, t),
            ..CORE_PORTS
        },
        BusClocking::Asynchronous => {
            let e = 1e9 / emif_hz;
            EmifTiming {
                write_setup: cover(t, e),
                write_strobe: cover(t, e),
                write_hold: cover(t, e),
                read_setup: cover(t, e),
                read_strobe: cover((2.0 + n + m) * t + PAD_NS + DSP_READ_SETUP_NS, e),
                read_hold: cover((1.0 + n + m) * t + PAD_NS, e),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pipe(bus: BusClocking, n: u32, m: u32) -> Pipeline {
        Pipeline {
            bus,
            input_stages: n,
            output_stages: m,
        }
    }

    #[test]
    fn async_at_100_mhz_emif() {
        // T = 11.11 ns, E = 10 ns, n = 2, m = 1: 11.11 → 2; 5T+16.5 = 72.06
        // → 8; 4T+10 = 54.4 → 6.
        let t = min_timing(pipe(BusClocking::Asynchronous, 2, 1), 90e6, 100e6);
        assert_eq!((t.write_setup, t.write_strobe, t.write_hold), (2, 2, 2));
        assert_eq!((t.read_setup, t.read_strobe, t.read_hold), (2, 8, 6));
        // without the output register: 4T+16.5 = 60.9 → 7; 3T+10 = 43.3 → 5.
        let t = min_timing(pipe(BusClocking::Asynchronous, 2, 0), 90e6, 100e6);
        assert_eq!((t.read_strobe, t.read_hold), (7, 5));
    }

    #[test]
    fn equal_clocks_still_need_two_cycles() {
        // E = T: one cycle could fall between two core edges' apertures.
        let t = min_timing(pipe(BusClocking::Asynchronous, 2, 1), 90e6, 90e6);
        assert_eq!(t.write_strobe, 2);
        // 5T + 16.5 ns = 6.49 T → 7; 4T + 10 ns = 4.9 T → 5
        assert_eq!((t.read_strobe, t.read_hold), (7, 5));
    }

    #[test]
    fn synchronous_without_registers_is_the_spec_strobe() {
        // (2+0)T + 16.5 ns = 38.7 ns → 4 cycles of 11.1 ns: SPEC §2's 4.
        let t = min_timing(pipe(BusClocking::Synchronous, 0, 0), 90e6, 90e6);
        assert_eq!(t.read_strobe, 4);
        // with an output register one more; hold (1+1)T + 10 ns → 3.
        let t = min_timing(pipe(BusClocking::Synchronous, 0, 1), 90e6, 90e6);
        assert_eq!((t.read_setup, t.read_strobe, t.read_hold), (1, 5, 3));
        assert_eq!((t.write_setup, t.write_strobe, t.write_hold), (1, 1, 1));
    }

    #[test]
    fn synchronous_input_registers_lengthen_the_read() {
        // n = 1, m = 1, T = 11.11 ns: 4T + 16.5 = 60.94 ns = 5.48 T → 6;
        // 3T + 10 = 43.33 ns = 3.9 T → 4; writes and read setup unchanged.
        let t = min_timing(pipe(BusClocking::Synchronous, 1, 1), 90e6, 90e6);
        assert_eq!((t.read_setup, t.read_strobe, t.read_hold), (1, 6, 4));
        assert_eq!((t.write_setup, t.write_strobe, t.write_hold), (1, 1, 1));
        // n = 2: 5T + 16.5 = 72.06 ns = 6.49 T → 7; 4T + 10 = 54.4 ns → 5.
        let t = min_timing(pipe(BusClocking::Synchronous, 2, 1), 90e6, 90e6);
        assert_eq!((t.read_strobe, t.read_hold), (7, 5));
        // at 50 MHz (T = 20 ns), n = 1, m = 1: 96.5 ns → 5; 70 ns → 4.
        let t = min_timing(pipe(BusClocking::Synchronous, 1, 1), 50e6, 50e6);
        assert_eq!((t.read_strobe, t.read_hold), (5, 4));
    }

    #[test]
    fn each_bus_has_its_pipeline() {
        let p = Pipeline::of(BusClocking::Synchronous);
        assert_eq!((p.input_stages, p.output_stages), (1, 1));
        let p = Pipeline::of(BusClocking::Asynchronous);
        assert_eq!((p.input_stages, p.output_stages), (2, 1));
    }
}
