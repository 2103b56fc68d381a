//! The co-simulation behind a board top's EMIF stages (`CosimConfig::board`,
//! `cosim::board::BoardPins`): at the timing an asynchronous board states
//! (2 synchroniser stages in, 1 I/O-cell register out; read 2/8/6, write
//! 2/2/2 cycles, `jcservo_hdl::board::emif`) the loop runs with no bus
//! error; a firmware whose read strobe is shorter than the top needs reads
//! the wrong ID (the start-up fails), and the configuration check refuses
//! it by name before it runs.

use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_regs as regs;
use jcservo_testbench::closed_loop::{LawConfig, LoopConfig};
use jcservo_testbench::cosim::board::BoardBus;
use jcservo_testbench::cosim::config::{CosimConfig, EmifTiming};
use jcservo_testbench::cosim::run::{run, CosimRun};

fn t(setup: u32, strobe: u32, hold: u32) -> EmifTiming {
    EmifTiming {
        setup,
        strobe,
        hold,
    }
}

/// An asynchronous board top: read 2/8/6, write 2/2/2 (at most 100 MHz
/// EMIF, SPEC §2 plus the top's stages, 10 ns pads and the C6713's 6.5 ns
/// read setup).
fn hx8k() -> BoardBus {
    BoardBus {
        name: "hx8k-breakout".into(),
        input_stages: 2,
        output_stages: 1,
        read: t(2, 8, 6),
        write: t(2, 2, 2),
    }
}

fn config(board: BoardBus, read: EmifTiming, write: EmifTiming) -> CosimConfig {
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    lp.duration = 0.02;
    let mut cfg = CosimConfig::new(lp);
    cfg.timing.read = read;
    cfg.timing.write = write;
    cfg.board = Some(board);
    cfg
}

fn cosim(cfg: &CosimConfig) -> Result<CosimRun, String> {
    let core = JcservoCore::new(&CoreConfig::default()).unwrap();
    run(cfg, core, None, &mut |_| {}).map(|r| r.0)
}

#[test]
fn the_loop_runs_behind_the_board_stages_at_the_board_timing() {
    let b = hx8k();
    let r = cosim(&config(b.clone(), b.read, b.write)).unwrap();
    assert!(r.stats.bus_errors.is_empty(), "{:?}", r.stats.bus_errors);
    // armed at the end (the writes reached the core through the stages),
    // and the DAC frames of every sample period went out
    assert_ne!(r.stats.end_status & regs::STATUS_ARMED, 0);
    let periods = (0.02 * 90e6 / 8192.0) as u64;
    assert!(r.stats.frames >= periods, "{} frames", r.stats.frames);
    // tick → SYNC↑: irq latency 90 + five reads of 2+8+6 + compute 900 +
    // the write's setup 2 + strobe 2 + 2 (SPEC §2: effect when AWE is
    // first sampled high) + the 2 input stages + 3 (frame start) + 24 SCLK
    // of clk/4; the firmware is told the same delay
    let cycles = 90 + 5 * 16 + 900 + (2 + 2 + 2) + 2 + 3 + 24 * 4;
    let want_us = f64::from(cycles) / 90.0;
    for got in [r.stats.latency.min_us, r.stats.latency.max_us] {
        assert!(
            (got.unwrap() - want_us).abs() < 1e-9,
            "{got:?} vs {want_us}"
        );
    }
    assert_eq!(
        config(b.clone(), b.read, b.write).expected_delay_cycles(),
        cycles
    );
}

#[test]
fn a_read_strobe_shorter_than_the_top_needs_reads_the_wrong_id() {
    // a firmware that ignores the board's timing: the core's own 2/5/2
    let mut lax = hx8k();
    lax.read = t(0, 4, 1);
    let e = cosim(&config(lax, t(2, 5, 2), t(2, 3, 2)))
        .expect_err("the start-up's ID read must fail behind the stages");
    assert!(e.contains("ID"), "{e}");
    // and the board's own check refuses it first, naming the phase
    let e = cosim(&config(hx8k(), t(2, 5, 2), t(2, 3, 2))).unwrap_err();
    assert!(
        e.starts_with("EMIF read strobe: board hx8k-breakout needs at least 8 cycles, given 5"),
        "{e}"
    );
}

/// Behind a board the firmware programs the EMIF before its first access:
/// from the DSP's reset shapes (read 15/63/6, write 15/63/3, the reset
/// CExCTL 0xFFFFFF23) to the board's 2/8/6 and 2/2/2, so the start-up's
/// ID read is followed by the next access 16 cycles later, not 84.
#[test]
fn the_firmware_programs_the_boards_emif_timing_before_its_first_access() {
    use jcservo_testbench::cosim::bus::shapes_of_cectl;
    assert_eq!(
        shapes_of_cectl(jcservo_dsp::emif::CECTL_RESET),
        (t(15, 63, 6), t(15, 63, 3))
    );
    let b = hx8k();
    let mut cfg = config(b.clone(), b.read, b.write);
    cfg.lp.duration = 0.001;
    cfg.record_bus = true;
    let r = cosim(&cfg).unwrap();
    let log = &r.bus;
    assert_eq!((log[0].write, log[0].addr), (false, regs::ADDR_ID));
    assert_eq!(log[1].cycle - log[0].cycle, 2 + 8 + 6);
    assert_eq!(log[2].cycle - log[1].cycle, 2 + 2 + 2, "a write after it");
}

/// The ECLKOUT board top: the strobes, address and data in the SB_IO input
/// registers (1 stage in), 1 I/O-cell register out; read 1/6/4, write
/// 1/1/1 cycles of ECLKOUT = the core clock.
fn eclkout() -> BoardBus {
    BoardBus {
        name: "hx8k-breakout-eclkout".into(),
        input_stages: 1,
        output_stages: 1,
        read: t(1, 6, 4),
        write: t(1, 1, 1),
    }
}

#[test]
fn the_loop_runs_behind_the_eclkout_input_registers_at_the_board_timing() {
    let b = eclkout();
    let r = cosim(&config(b.clone(), b.read, b.write)).unwrap();
    assert!(r.stats.bus_errors.is_empty(), "{:?}", r.stats.bus_errors);
    assert_ne!(r.stats.end_status & regs::STATUS_ARMED, 0);
    // a 1-cycle write strobe still reaches the core once through the
    // input register: the DAC frames of every sample period went out
    let periods = (0.02 * 90e6 / 8192.0) as u64;
    assert!(r.stats.frames >= periods, "{} frames", r.stats.frames);
    // the core's own read strobe of 4 is too short behind the registers:
    // the data reaches the pins 1 + 1 cycles later than at the core
    let mut lax = eclkout();
    lax.read = t(1, 4, 1);
    let e = cosim(&config(lax, t(1, 4, 4), b.write))
        .expect_err("the start-up's ID read must fail behind the registers");
    assert!(e.contains("ID"), "{e}");
}
