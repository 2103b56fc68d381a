//! What limits T2O3 through a one-count encoder (the full table is
//! `cargo run --release -p jcservo-testbench --example sensing_limits`).
//!
//! The law is given the exact state ([`WithheldResidual`]), except for a
//! window after each corner of the thesis triangle in which it sees the
//! nominal model's prediction from the corner (u + d̂ known, the new
//! residual d − d̂ not); the DOB reads the sensor chain's DOB-side observer.
//! The floating loop, JCTOC k = 1024, r = 2, max |e1| for t ≥ 1.2 s.
//!
//! * With a 3 ms window the residual has moved the shaft by at most about a
//!   count, so a sensor that resolves a count cannot tell the law sooner —
//!   and T2O3 misses 2 × ideal for every DOB-side bandwidth, while T1O2 (the
//!   same oracle, the same window) holds it: T2O3's bound needs a finer
//!   sensor than the core's 2¹⁸ counts/rev.
//! * The probe's plumbing: with no window and the ideal sensor it is the
//!   ideal loop, sample for sample.

use jcservo_dsp::dob::DobSpec;
use jcservo_dsp::sensor::ChainConfig;
use jcservo_testbench::closed_loop::probe::WithheldResidual;
use jcservo_testbench::closed_loop::{self, LawConfig, LoopConfig, SensorConfig, RAD_PER_COUNT};
use jcservo_testbench::disturbance::Disturbance;
use jcservo_testbench::indices::max_ss_error;

fn cfg(obs: &str, sensor: SensorConfig, omega_o: Option<f32>) -> LoopConfig {
    let spec: DobSpec = obs.parse().unwrap();
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    lp.disturbance = Disturbance::thesis_triangle();
    lp.duration = 2.0;
    lp.sensor = sensor;
    lp.chain = omega_o.map(|w| ChainConfig {
        observer_bandwidth: w,
        ..ChainConfig::for_observer(Some(&spec))
    });
    lp.observer = Some(spec);
    lp
}

fn mss(tr: &closed_loop::Trace) -> f64 {
    max_ss_error(&tr.t, &tr.e1, 1.2).unwrap()
}

/// The oracle with `window` s after each corner of the run's triangle.
fn oracle(lp: &LoopConfig, window: f64) -> WithheldResidual {
    let (first, every) = lp.disturbance.corners().expect("a triangle");
    WithheldResidual::new(lp.model().unwrap(), window, first, every).unwrap()
}

/// (max |e1|, the largest shaft motion withheld from the law), rad.
fn withheld(lp: &LoopConfig, window: f64) -> (f64, f64) {
    let mut p = oracle(lp, window);
    let tr = closed_loop::run_probed(lp, &mut p).unwrap();
    (mss(&tr), p.max_gap())
}

#[test]
fn with_no_window_on_the_ideal_sensor_the_probe_is_the_ideal_loop() {
    let lp = cfg("t2o3:265", SensorConfig::Ideal, None);
    let plain = closed_loop::run(&lp).unwrap();
    let mut p = oracle(&lp, 0.0);
    let probed = closed_loop::run_probed(&lp, &mut p).unwrap();
    assert_eq!(plain.e1, probed.e1);
    assert_eq!(plain.u, probed.u);
}

#[test]
fn t2o3_needs_the_residual_sooner_than_a_count_shows_it() {
    let ideal = mss(&closed_loop::run(&cfg("t2o3:265", SensorConfig::Ideal, None)).unwrap());
    for wo in [1000.0, 3000.0, 10000.0] {
        let lp = cfg("t2o3:265", SensorConfig::QuantisedMEstimated, Some(wo));
        let (e, gap) = withheld(&lp, 0.003);
        assert!(
            gap <= 1.5 * RAD_PER_COUNT,
            "ω_o {wo}: the law was not told of {:.2} counts",
            gap / RAD_PER_COUNT
        );
        assert!(
            e > 2.0 * ideal,
            "ω_o {wo}: T2O3 with the residual withheld 3 ms holds {:.1} counts <= 2 × ideal {:.1}",
            e / RAD_PER_COUNT,
            ideal / RAD_PER_COUNT
        );
    }
}

#[test]
fn t1o2_holds_twice_ideal_with_the_same_window() {
    let ideal = mss(&closed_loop::run(&cfg("t1o2:650", SensorConfig::Ideal, None)).unwrap());
    let lp = cfg("t1o2:650", SensorConfig::QuantisedMEstimated, None);
    let (e, gap) = withheld(&lp, 0.003);
    assert!(
        gap > 0.3 * RAD_PER_COUNT,
        "the window withheld only {gap} rad"
    );
    assert!(
        e <= 2.0 * ideal,
        "T1O2 with the residual withheld 3 ms: {:.1} counts > 2 × ideal {:.1}",
        e / RAD_PER_COUNT,
        ideal / RAD_PER_COUNT
    );
}
