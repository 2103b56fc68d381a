//! The bounded JCTOC through the co-simulated loop with a
//! ±20 % plant-gain mismatch and the IDOB (ωn = 100 rad/s): the grid's
//! worst case, k = 30 000 rad/s³ at r = 2 rad (before the plant-gain
//! estimate: 1763 counts of overshoot with the weaker plant, 72 with the
//! stronger one, measured here; with it 2.0 and 0.0), read through the
//! core's registers with the default DSP delays and the estimator front
//! end.
//!
//! The plausibility monitor runs at its defaults (1 V and a 30 % gain
//! tolerance): a plant 20 % weaker than the model at the default A implies
//! (1 − 0.8)·A/(0.8·b) ≈ 0.9 V of disturbance, 1.2 V with the transients,
//! which the 1 V bound alone tripped (`gain_tolerance: 0` below).

use jcservo_dsp::dob::DobSpec;
use jcservo_dsp::monitor::MonitorConfig;
use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_testbench::closed_loop::{LawConfig, LoopConfig, RAD_PER_COUNT, TS};
use jcservo_testbench::cosim::config::CosimConfig;
use jcservo_testbench::cosim::run;

/// (overshoot in counts, max |e1| in counts and max |θ̇| over the last
/// 0.1 s, final firmware state) of one run.
fn one(gain: f64, monitor: MonitorConfig) -> (f64, f64, f64, String) {
    let mut lp = LoopConfig::thesis(LawConfig::jctoc_lim(30_000.0));
    lp.plant.b = lp.model_b * gain;
    lp.observer = Some(DobSpec::Idob { wn: 100.0 });
    lp.duration = 0.5;
    let mut cfg = CosimConfig::new(lp);
    cfg.monitor = Some(monitor);
    let (r, _) = run::run(
        &cfg,
        JcservoCore::new(&CoreConfig::default()).unwrap(),
        None,
        &mut |_| {},
    )
    .unwrap();
    let tr = &r.trace;
    let target = tr.r[0];
    let os = tr
        .theta
        .iter()
        .fold(0.0f64, |m, th| m.max(th - target))
        .max(0.0);
    let n = (0.1 / TS) as usize;
    let tail = tr.e1.len() - n;
    let e1 = tr.e1[tail..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let w = tr.omega[tail..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (
        os / RAD_PER_COUNT,
        e1 / RAD_PER_COUNT,
        w,
        r.stats.final_state.to_string(),
    )
}

#[test]
fn gain_mismatch_worst_case_no_overshoot_no_limit_cycle() {
    for gain in [0.8, 1.2] {
        let (os, e1, w, state) = one(gain, MonitorConfig::default());
        eprintln!(
            "gain {gain}: overshoot {os:.2} counts, tail |e1| {e1:.3} counts, |w| {w:.4} rad/s, {state}"
        );
        assert_eq!(state, "running", "gain {gain}");
        assert!(os <= 5.0, "gain {gain}: overshoot {os} counts");
        assert!(e1 <= 1.0 && w <= 0.05, "gain {gain}: limit cycle {e1} {w}");
    }
}

#[test]
fn without_the_gain_tolerance_the_weaker_plant_trips_the_monitor() {
    let strict = MonitorConfig {
        gain_tolerance: 0.0,
        ..MonitorConfig::default()
    };
    let (_, _, _, state) = one(0.8, strict);
    assert_ne!(state, "running", "a 20 % weaker plant implies 1.2 V > 1 V");
}
