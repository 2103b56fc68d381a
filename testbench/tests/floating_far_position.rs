//! The floating loop far from θ = 0: a JCTOC step (k = 1024 rad/s³,
//! r = 2 rad) started at θ0 = 2π·10⁴, 2π·10⁶ and −2π·10⁶ rad switches and
//! settles as the same step at θ0 = 0, with the ideal sensor and with the
//! quantised M register read through the estimator.
//!
//! Ground truth: the run at θ0 = 0, where every position is small.  Two
//! things make a far start behave as one at 0:
//! * the DSP: positions reach the f32 law as differences in the front end's
//!   frame (i64 counts + fraction); an f32 of absolute radians would be
//!   0.5 rad coarse at 2π·10⁶ (first test);
//! * the plant: it integrates θ − θ0 (`jcservo_testbench::plant`), so the
//!   only difference left is the rounding of the sum θ0 + (θ − θ0) that the
//!   sensors read (≤ 9.3e-10 rad = 4e-5 count at 2π·10⁶).
//!
//! That rounding can still flip a count reading when θ − θ0 lies within
//! 4e-5 count of a boundary at a sample, after which the quantised run's
//! final approach differs by a fraction of a count.  Hence the bounds:
//! * t_s1, t_s2 (interpolated inside a sample from ν, fixed by the move
//!   long before the approach): equal within 1e-9 s;
//! * t_f, a sample instant (the first from which |e1| stays within one
//!   count): may move by one sample Ts;
//! * the run ends within one count of its target.
//!
//! Measured: every Δ is 0 with both sensors; one count reading flips in
//! the quantised run at −2π·10⁶ (sample 3872), ending 0.35 instead of
//! 0.44 count off.  (Before the plant integrated θ − θ0 it drifted by up to
//! 0.05 count at 2π·10⁶; the quantised run's t_f then moved by 31 samples.)

use std::f64::consts::TAU;

use jcservo_testbench::closed_loop::*;

/// Switching instants: equal to 1e-9 s.
const SWITCH_TOL: f64 = 1e-9;

const FAR: [f64; 3] = [TAU * 1e4, TAU * 1e6, -TAU * 1e6];

fn step(theta0: f64, sensor: SensorConfig) -> Trace {
    let mut c = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    c.sensor = sensor;
    c.plant.theta0 = theta0;
    c.duration = 1.0;
    run(&c).unwrap()
}

#[test]
fn an_f32_absolute_radian_at_a_million_revolutions_is_half_a_radian_coarse() {
    let x = (TAU * 1e6) as f32;
    assert_eq!(
        f32::from_bits(x.to_bits() + 1) - x,
        0.5,
        "f32 spacing at 2π·10⁶ rad"
    );
    // 0.5 rad = 20861 counts: no servo could settle to one count on that
}

#[test]
fn a_step_far_from_zero_switches_and_settles_as_at_zero() {
    for sensor in [SensorConfig::Ideal, SensorConfig::QuantisedMEstimated] {
        let base = step(0.0, sensor);
        let (s1, s2, tf) = (t_s1(&base), t_s2(&base), t_f(&base));
        println!("{sensor:?} θ0 = 0: t_s1 {s1:?} t_s2 {s2:?} t_f {tf:?}");
        let (s1, s2, tf) = (s1.unwrap(), s2.unwrap(), tf.unwrap());
        for th0 in FAR {
            let tr = step(th0, sensor);
            let (a1, a2, af) = (t_s1(&tr).unwrap(), t_s2(&tr).unwrap(), t_f(&tr).unwrap());
            let end = tr.e1.last().unwrap().abs() / RAD_PER_COUNT;
            println!(
                "{sensor:?} θ0 = {th0:e}: Δt_s1 {:e} Δt_s2 {:e} Δt_f {:e} ({} samples), end |e1| {end:.3} count",
                a1 - s1,
                a2 - s2,
                af - tf,
                ((af - tf) / tr.ts).round()
            );
            assert!(
                (a1 - s1).abs() <= SWITCH_TOL,
                "{sensor:?} θ0 {th0}: t_s1 {a1} vs {s1}"
            );
            assert!(
                (a2 - s2).abs() <= SWITCH_TOL,
                "{sensor:?} θ0 {th0}: t_s2 {a2} vs {s2}"
            );
            assert!(
                (af - tf).abs() <= tr.ts * (1.0 + 1e-9),
                "{sensor:?} θ0 {th0}: t_f {af} vs {tf}"
            );
            assert!(end <= 1.0, "{sensor:?} θ0 {th0}: ends {end} counts off");
        }
    }
}
