//! Model ≡ rust-hdl for `FaultUnit`: random tick, qerr, overspeed, CLEAR,
//! CONTROL-write and DAC_CODE-write pulses, OUT_EN/QERR_FAULT changes,
//! random WATCHDOG values and resets drive both; every output is compared
//! on every cycle. One run per case also starts QUAD_ERRORS near u32::MAX
//! through the twin test hooks to cover saturation.

mod common;
#[path = "common/fault_io.rs"]
mod fault_io;

use fault_io::{get, set};
use jcservo_hdl::fault::FaultUnit as HdlFault;
use jcservo_hdl::harness::Harness;
use jcservo_model::fault::{FaultUnit, FaultUnitIn, FaultUnitOut};
use proptest::prelude::*;

fn diff(m: &FaultUnitOut, h: &FaultUnitOut) -> Option<String> {
    macro_rules! cmp {
        ($($f:ident),*) => {$(
            if m.$f != h.$f {
                return Some(format!("port {}: model {:?}, hdl {:?}", stringify!($f), m.$f, h.$f));
            }
        )*};
    }
    cmp!(
        fault,
        quad_err,
        wdt_trip,
        overspeed_sticky,
        quad_errors,
        drv_enable,
        armed,
        drv_pump,
        dac_clr_n
    );
    None
}

/// Per-cycle random stimulus from a seed: pulse densities chosen per case.
fn stimulus(seed: u64, n: usize, dens: [u32; 6], period: usize) -> Vec<FaultUnitIn> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut r = move || rng.u32(..);
    let mut v = Vec::with_capacity(n);
    let (mut out_en, mut qf, mut wd) = (false, false, 3u32);
    for c in 0..n {
        let p = |r: &mut dyn FnMut() -> u32, d: u32| r() % 1000 < d;
        let rst = c < 2 || p(&mut r, dens[5]);
        let control_wr = p(&mut r, dens[0]);
        if control_wr {
            out_en = r() % 4 != 0;
            qf = r() % 2 == 0;
        }
        let clear = control_wr && r() % 3 == 0;
        if p(&mut r, 3) {
            wd = r() % 6;
        }
        v.push(FaultUnitIn {
            rst,
            tick: c % period == period - 1,
            out_en,
            qerr_fault: qf,
            qerr: p(&mut r, dens[1]),
            overspeed: p(&mut r, dens[2]),
            dac_code_wr: p(&mut r, dens[3]),
            clear: clear || p(&mut r, dens[4]),
            control_wr,
            watchdog: wd,
        });
        if rst {
            out_en = false;
            qf = false;
            wd = 8;
        }
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn fault_model_equals_hdl(
        seed in any::<u64>(),
        dens in [5u32..60, 0u32..80, 0u32..50, 0u32..30, 0u32..20, 0u32..3],
        period in 4usize..40,
        preset in prop::option::of(0u32..8),
        pump in prop_oneof![Just(1u32), 2u32..64, Just(4096)],
    ) {
        let stim = stimulus(seed, 20_000, dens, period);
        let mut model = FaultUnit::with_pump(pump).unwrap();
        let mut h = Harness::new(HdlFault::with_pump(pump).unwrap());
        for (c, i) in stim.iter().enumerate() {
            if let (2, Some(k)) = (c, preset) {
                model.preset_quad_errors(u32::MAX - k);
                h.uut.preset_quad_errors(u32::MAX - k);
            }
            let arm_next = model.arm_next(i);
            let m = model.step(i);
            let (o, hdl_arm_next) = h.step(|b| set(b, i), |b| (get(b), b.arm_next.val()));
            if let Some(d) = diff(&m, &o) {
                prop_assert!(false, "cycle {}: {}", c, d);
            }
            prop_assert_eq!(arm_next, hdl_arm_next, "cycle {}: arm_next", c);
        }
    }
}

/// rust-hdl's structural checks pass and its own Verilog compiles with
/// Icarus Verilog (a missing iverilog fails the test).
#[test]
fn fault_hdl_passes_checks_and_emits_verilog() {
    common::passes_rust_hdl_checks_and_iverilog(HdlFault::new(), "fault");
}

/// SPEC §2: `drv_enable` is driven straight from a flip-flop.
/// In the emitted Verilog its continuous assignment is exactly the
/// `armed` register's output, in both the fault unit and (via
/// the fault unit's port) the core.
#[test]
fn drv_enable_comes_straight_from_a_flip_flop() {
    use jcservo_hdl::emit::{self, Header, Lang};
    let v = emit::emit(
        &HdlFault::new(),
        "jcservo_fault",
        Lang::Verilog,
        &Header::default(),
    )
    .unwrap();
    let top = &v.files.last().unwrap().contents;
    assert!(top.contains("assign drv_enable = armed_r_q;"), "{top}");
    assert!(top.contains("reg armed_r_q = 1'b0;"), "{top}");
    assert!(top.contains("armed_r_q <= armed_r_d;"), "{top}");
}
