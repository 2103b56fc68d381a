//! The firmware against a register-file bus: the start-up sequence, the
//! interrupt's reads and writes, and each fault's bus actions (SPEC §2).

use jcservo_dsp::bus::Bus;
use jcservo_dsp::controller::{Controller, Law};
use jcservo_dsp::firmware::{FaultCause, Firmware, FirmwareConfig, StartError, State, VelMode};
use jcservo_dsp::frontend::{Frontend, FrontendConfig, VelocitySource};
use jcservo_dsp::jctoc::Jctoc;
use jcservo_dsp::output::Output;
use jcservo_dsp::params::{JctocParams, Model};
use jcservo_dsp::position::Counts;
use jcservo_dsp::NoObserver;
use jcservo_regs as regs;

/// A register file that logs every access.
#[derive(Default)]
struct Regs {
    mem: [u32; 32],
    log: Vec<(char, u8, u32)>,
}

impl Bus for Regs {
    fn read(&mut self, addr: u8) -> u32 {
        let v = self.mem[addr as usize];
        self.log.push(('r', addr, v));
        v
    }
    fn write(&mut self, addr: u8, value: u32) {
        self.mem[addr as usize] = value;
        self.log.push(('w', addr, value));
    }
}

fn firmware(cfg: FirmwareConfig) -> Firmware<NoObserver> {
    let m = Model::nominal();
    let law = Law::Jctoc(Jctoc::new(JctocParams::new(1024.0, 10.0).unwrap(), m));
    let fe = Frontend::new(
        FrontendConfig {
            velocity: VelocitySource::Register,
            ..FrontendConfig::default()
        },
        m,
    )
    .unwrap();
    Firmware::new(
        cfg,
        Controller::with_observer(law, NoObserver, Output::new()),
        fe,
        None,
    )
}

fn bus() -> Regs {
    let mut b = Regs::default();
    b.mem[regs::ADDR_ID as usize] = regs::ID_VALUE;
    b
}

#[test]
fn start_checks_id_then_writes_limit_watchdog_control() {
    let mut fw = firmware(FirmwareConfig {
        vel_mode: VelMode::Mt,
        qerr_fault: true,
        dac_limit: 1234,
        watchdog: 5,
        actuation_delay: 0.0,
    });
    let mut b = bus();
    fw.start(&mut b).unwrap();
    assert_eq!(
        b.log,
        vec![
            ('r', 0x00, 0x4A43_5356),
            ('w', 0x09, 1234),
            ('w', 0x0A, 5),
            ('w', 0x02, 0b111),
        ]
    );
    assert_eq!(fw.state(), State::Running);
    let mut wrong = Regs::default();
    let mut fw = firmware(FirmwareConfig::default());
    let e = fw.start(&mut wrong).unwrap_err();
    assert_eq!(e, StartError::WrongId(0));
    assert_eq!(
        e.to_string(),
        "FPGA ID register reads 0x00000000, expected 0x4a435356 (\"JCSV\")"
    );
    assert!(wrong.log.iter().all(|a| a.0 == 'r'), "nothing written");
}

#[test]
fn interrupt_reads_the_snapshot_and_writes_one_code() {
    let mut fw = firmware(FirmwareConfig::default());
    let mut b = bus();
    fw.start(&mut b).unwrap();
    b.log.clear();
    let s = fw.on_irq(&mut b, Counts::new(83_443), 0.0, 0.0);
    let reads: Vec<u8> = b.log.iter().filter(|a| a.0 == 'r').map(|a| a.1).collect();
    assert_eq!(reads, vec![0x04, 0x05, 0x03, 0x0B, 0x0C]);
    let writes: Vec<(u8, u32)> = b
        .log
        .iter()
        .filter(|a| a.0 == 'w')
        .map(|a| (a.1, a.2))
        .collect();
    // a step of +2 rad starts with positive jerk: a code above midscale
    assert_eq!(writes.len(), 1);
    assert_eq!(writes[0].0, 0x08);
    assert!(writes[0].1 > 0x8000, "{:#x}", writes[0].1);
    assert_eq!(s.cmd.dac_code, Some(writes[0].1 as u16));
    assert_eq!(fw.codes_written(), 1);
}

#[test]
fn core_fault_stops_driving_and_rearm_follows_the_sequence() {
    let mut fw = firmware(FirmwareConfig::default());
    let mut b = bus();
    fw.start(&mut b).unwrap();
    b.mem[regs::ADDR_STATUS as usize] = regs::STATUS_FAULT | regs::STATUS_WDT_TRIP;
    b.log.clear();
    fw.on_irq(&mut b, Counts::new(1000), 0.0, 0.0);
    let writes: Vec<(u8, u32)> = b
        .log
        .iter()
        .filter(|a| a.0 == 'w')
        .map(|a| (a.1, a.2))
        .collect();
    assert_eq!(writes, vec![(0x02, 0)]);
    assert_eq!(
        fw.state(),
        State::Faulted(FaultCause::Core {
            status: regs::STATUS_FAULT | regs::STATUS_WDT_TRIP
        })
    );
    // faulted: later interrupts write nothing
    b.log.clear();
    fw.on_irq(&mut b, Counts::new(1000), 0.0, 0.0);
    assert!(b.log.iter().all(|a| a.0 == 'r'));
    // re-arm: CLEAR, then the arming CONTROL word
    b.log.clear();
    fw.rearm(&mut b);
    assert_eq!(b.log, vec![('w', 0x02, 0x100), ('w', 0x02, 0b011)]);
    assert_eq!(fw.state(), State::Running);
}

#[test]
fn nan_from_the_law_sends_midscale_and_disarms() {
    let mut fw = firmware(FirmwareConfig::default());
    let mut b = bus();
    fw.start(&mut b).unwrap();
    fw.on_irq(&mut b, Counts::new(1000), 0.0, 0.0);
    fw.inject_nan();
    b.log.clear();
    fw.on_irq(&mut b, Counts::new(1000), 0.0, 0.0);
    let writes: Vec<(u8, u32)> = b
        .log
        .iter()
        .filter(|a| a.0 == 'w')
        .map(|a| (a.1, a.2))
        .collect();
    assert_eq!(writes, vec![(0x08, 0x8000), (0x02, 0)]);
    assert_eq!(fw.state(), State::Faulted(FaultCause::Law));
}
