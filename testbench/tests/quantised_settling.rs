//! JCTOC on the realistic quantised sensors, read through the DSP-side
//! state estimator (`jcservo_dsp::sensor::StateEstimator`).
//!
//! Setting: r = 2 rad, k = 512 / 1024 / 2048, λ = 10, nominal plant, 1.5 s.
//! Sensors: 2¹⁸ counts/rev + Q16.16 M-method VELOCITY register
//! (`QuantisedMEstimated`) and + DSP-side M/T (`QuantisedMtEstimated`).
//!
//! Bounds and why:
//! * |e1| ≤ 2 counts from 1.3·t_f on (t_f = 4·(r/2k)^{1/3}): the count cell
//!   itself leaves ±½ count of uncertainty; 2 counts allows the estimator's
//!   sub-count noise with margin, and is an order of magnitude below what
//!   the raw registers give (measured ≈ 22 counts with raw M/T, ≈ 400–800
//!   with the raw M register), so a regression to a limit cycle fails it.
//! * t_s1, t_s2 within 5 samples of (r/2k)^{1/3} and 3× that.
//! * no sustained limit cycle: max |u| over the last 0.3 s ≤ 0.03 V — the
//!   raw sensors' limit cycles need 0.04–0.2 V there; 0.03 V is 5.4 rad/s²,
//!   about 5 % of the step's peak effort at k = 512.
//! * with 0.05 V Coulomb friction + IDOB 100: the same position bound, and
//!   switching within 5 samples of the ideal-sensor run with the same
//!   friction and observer (the IDOB itself delays the switches by ≈ 5 and
//!   ≈ 12 samples, as in the thesis's Exp 3-0).

use jcservo_dsp::dob::DobSpec;
use jcservo_dsp::jctoc::Terminal;
use jcservo_testbench::closed_loop::*;

const ESTIMATED: [SensorConfig; 2] = [
    SensorConfig::QuantisedMEstimated,
    SensorConfig::QuantisedMtEstimated,
];

fn cfg(sensor: SensorConfig, k: f64, friction: bool) -> LoopConfig {
    let mut c = LoopConfig::thesis(LawConfig::jctoc(k));
    c.sensor = sensor;
    c.duration = 1.5;
    if friction {
        c.plant.coulomb = 0.05;
        c.observer = Some(DobSpec::Idob { wn: 100.0 });
    }
    c
}

fn t1(k: f64) -> f64 {
    (2.0 / (2.0 * k)).powf(1.0 / 3.0)
}

/// max |e1| in counts from time t on.
fn worst_after(tr: &Trace, t: f64) -> f64 {
    let i0 = (t / tr.ts).ceil() as usize;
    tr.e1[i0..].iter().fold(0.0f64, |m, e| m.max(e.abs())) / RAD_PER_COUNT
}

/// max |u| over the last `span` seconds, V.
fn tail_u(tr: &Trace, span: f64) -> f64 {
    let j0 = tr.len() - (span / tr.ts) as usize;
    tr.u[j0..].iter().fold(0.0f64, |m, e| m.max(e.abs()))
}

#[test]
fn estimated_sensors_settle_within_two_counts_without_a_limit_cycle() {
    for sensor in ESTIMATED {
        for k in [512.0, 1024.0, 2048.0] {
            let tr = run(&cfg(sensor, k, false)).unwrap();
            let s = Summary::of(&tr);
            let w = worst_after(&tr, 1.3 * 4.0 * t1(k));
            let u = tail_u(&tr, 0.3);
            eprintln!(
                "{sensor:?} k={k}: |e1| after 1.3 t_f ≤ {w:.2} counts, tail |u| ≤ {u:.4} V, {s:?}"
            );
            assert!(w <= 2.0, "{sensor:?} k={k}: |e1| {w} counts after 1.3·t_f");
            assert!(u <= 0.03, "{sensor:?} k={k}: tail |u| {u} V (limit cycle)");
            let (a, b) = (s.t_s1.unwrap(), s.t_s2.unwrap());
            assert!((a - t1(k)).abs() <= 5.0 * TS, "{sensor:?} k={k}: t_s1 {a}");
            assert!(
                (b - 3.0 * t1(k)).abs() <= 5.0 * TS,
                "{sensor:?} k={k}: t_s2 {b}"
            );
            assert!(s.overshoot.unwrap() <= 0.0005 * 2.0);
        }
    }
}

#[test]
fn raw_registers_do_limit_cycle_which_is_why_the_estimator_exists() {
    // The same bound fails without the estimator: documents the problem
    // (and that the bound above can fail).
    for sensor in [SensorConfig::QuantisedM, SensorConfig::QuantisedMt] {
        let tr = run(&cfg(sensor, 1024.0, false)).unwrap();
        let w = worst_after(&tr, 1.3 * 4.0 * t1(1024.0));
        eprintln!("{sensor:?}: |e1| after 1.3 t_f up to {w:.1} counts");
        assert!(w > 5.0, "{sensor:?}: {w}");
    }
}

#[test]
fn estimated_sensors_with_coulomb_friction_and_idob_settle() {
    let ideal = run(&cfg(SensorConfig::Ideal, 1024.0, true)).unwrap();
    let si = Summary::of(&ideal);
    for sensor in ESTIMATED {
        let tr = run(&cfg(sensor, 1024.0, true)).unwrap();
        let s = Summary::of(&tr);
        let w = worst_after(&tr, 1.3 * 4.0 * t1(1024.0));
        let u = tail_u(&tr, 0.3);
        eprintln!("{sensor:?} + friction + IDOB: |e1| ≤ {w:.2} counts, tail |u| ≤ {u:.4} V, {s:?} (ideal {si:?})");
        assert!(w <= 2.0, "{sensor:?}: |e1| {w} counts after 1.3·t_f");
        // holding at rest needs no voltage; the friction level plus the
        // dither bound above covers the IDOB's own breakaway transients
        assert!(u <= 0.05 + 0.03, "{sensor:?}: tail |u| {u} V");
        let (a, b) = (s.t_s1.unwrap(), s.t_s2.unwrap());
        assert!(
            (a - si.t_s1.unwrap()).abs() <= 5.0 * TS,
            "t_s1 {a} vs {si:?}"
        );
        assert!(
            (b - si.t_s2.unwrap()).abs() <= 5.0 * TS,
            "t_s2 {b} vs {si:?}"
        );
    }
}

#[test]
fn terminal_hand_over_removes_the_dither_on_a_frictionless_plant() {
    // With Terminal::for_encoder the law is linear (quadruple pole at
    // −100 s⁻¹) once within a count of the target: what u still carries is
    // the estimate's noise through that linear law, not full-jerk switching.
    // Bound 0.006 V: a fifth of the switching law's dither bound above
    // (measured 0.0033 V against 0.011–0.026 V without the hand-over).
    for sensor in ESTIMATED {
        for k in [512.0, 1024.0, 2048.0] {
            let tr = run_with_terminal(&cfg(sensor, k, false), Terminal::for_encoder()).unwrap();
            let s = Summary::of(&tr);
            let w = worst_after(&tr, 1.3 * 4.0 * t1(k));
            let u = tail_u(&tr, 0.3);
            eprintln!("terminal {sensor:?} k={k}: |e1| ≤ {w:.2} counts, tail |u| ≤ {u:.4} V");
            assert!(w <= 2.0, "{sensor:?} k={k}: |e1| {w} counts after 1.3·t_f");
            assert!(u <= 0.006, "{sensor:?} k={k}: tail |u| {u} V");
            assert!(tr.mode.last() == Some(&4.0), "ends in the terminal mode");
            let (a, b) = (s.t_s1.unwrap(), s.t_s2.unwrap());
            assert!((a - t1(k)).abs() <= 5.0 * TS, "{sensor:?} k={k}: t_s1 {a}");
            assert!(
                (b - 3.0 * t1(k)).abs() <= 5.0 * TS,
                "{sensor:?} k={k}: t_s2 {b}"
            );
            assert!(
                s.max_abs_jerk.unwrap() <= k * 1.01,
                "jerk {:?}",
                s.max_abs_jerk
            );
        }
    }
}
