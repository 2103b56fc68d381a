//! Unit tests of the bounded JCTOC (closed-loop figures: testbench/tests/jctoc_lim.rs).

use super::*;
extern crate std;
use std::string::ToString;

fn law(k: f32) -> JctocLim {
    JctocLim::new(
        JctocLimParams::for_drive(k, &Model::nominal()).unwrap(),
        Model::nominal(),
    )
}

#[test]
fn parameters_are_validated_with_named_messages() {
    let m = Model::nominal();
    let base = JctocParams::new(1e5, 10.0).unwrap();
    assert_eq!(
        JctocLimParams::new(base, 2000.0, 190.0, &m)
            .unwrap_err()
            .to_string(),
        "amax (admissible acceleration) must be finite, > 0 and <= b*5.5 V - a*vmax \
         (what the driver can give), got 2000"
    );
    assert_eq!(
        JctocLimParams::new(base, 700.0, 250.0, &m)
            .unwrap_err()
            .to_string(),
        "vmax (admissible velocity) must be finite, > 0 and <= 200 rad/s \
         (the core's max_speed_rad_s), got 250"
    );
    assert!(JctocLimParams::new(base, f32::NAN, 190.0, &m).is_err());
    assert!(JctocLimParams::new(base, -1.0, 190.0, &m).is_err());
    assert!(JctocLimParams::new(base, 700.0, 0.0, &m).is_err());
    // the drive's exact limit at V is accepted, a hair above it is not
    let edge = m.b * 5.5 - m.a * 190.0;
    assert!(JctocLimParams::new(base, edge, 190.0, &m).is_ok());
    assert!(JctocLimParams::new(base, edge * 1.001, 190.0, &m).is_err());
    assert_eq!(
        JctocLim::from_raw(-1.0, 700.0, 190.0, 10.0, 32, m)
            .unwrap_err()
            .to_string(),
        "k (admissible jerk) must be finite and > 0, got -1"
    );
}

#[test]
fn drive_defaults_are_the_stated_margins() {
    let p = JctocLimParams::for_drive(1e5, &Model::nominal()).unwrap();
    // SPEC §1: b = 180.5, ±5.5 V; core max_speed_rad_s = 200
    assert!((p.amax - 0.65 * 180.5 * 5.5).abs() < 1e-3);
    assert!((p.vmax - 190.0).abs() < 1e-4);
    assert_eq!(p.base.lambda, 10.0);
}

#[test]
fn acceleration_bound_holds_at_a() {
    let j = law(1e5);
    let a = j.params().amax;
    let h = TS_H;
    // far from the target, at e3 = −A: ρ0 = −1 would go past; held (ρ = 0)
    let (rho, mode) = j.rho_at(150.0, -10.0, -a, h, 0.0, 0.0);
    assert_eq!((rho, mode), (0.0, Mode::AccLimit));
    // half a sub-step of jerk from the bound: ρ lands exactly on it
    let (rho, _) = j.rho_at(150.0, -10.0, -a + 0.5 * 1e5 * h, h, 0.0, 0.0);
    assert!((rho + 0.5).abs() < 1e-3, "{rho}");
}

#[test]
fn velocity_bound_holds_at_v() {
    let j = law(1e5);
    let v = j.params().vmax;
    let h = TS_H;
    // cruising at θ̇ = V (e2 = −V, e3 = 0), far from the target: hold
    let (rho, mode) = j.rho_at(150.0, -v, 0.0, h, 0.0, 0.0);
    assert_eq!((rho, mode), (0.0, Mode::VelLimit));
    // accelerating at A with the stopping arc landing 1 rad/s beyond V: brake
    let a = j.params().amax;
    let e2 = -v + a * a / (2.0 * 1e5) - 1.0;
    let (rho, mode) = j.rho_at(150.0, e2, -a, h, 0.0, 0.0);
    assert_eq!((rho, mode), (1.0, Mode::VelLimit));
}

const TS_H: f32 = crate::params::TS / 32.0;

/// Both laws on the same ideal double-integrator plant (b·u = θ̈, exact ZOH
/// in f64): unsaturated, the bounded law's every output equals the JCTOC's.
#[test]
fn unsaturated_it_is_the_jctoc_bit_for_bit() {
    let m = Model::new(0.0, 180.5, crate::params::TS).unwrap();
    let k = 1024.0f32;
    let mut j = Jctoc::new(JctocParams::new(k, 10.0).unwrap(), m);
    let mut l = JctocLim::new(JctocLimParams::for_drive(k, &m).unwrap(), m);
    let (mut th, mut w) = (0.0f64, 0.0f64);
    let ts = crate::params::TS as f64;
    let r = Reference::step(2.0);
    let mut moved = 0.0f32;
    for _ in 0..6000 {
        let uj = j.step(th as f32, w as f32, &r);
        let ul = l.step(th as f32, w as f32, &r);
        assert_eq!(uj.to_bits(), ul.to_bits());
        assert_eq!(j.trace(), l.trace());
        moved = moved.max(uj.abs());
        let acc = 180.5 * uj as f64;
        th += w * ts + acc * ts * ts / 2.0;
        w += acc * ts;
    }
    // it did move (peak u* = k·t_s1/b ≈ 0.56 V, SPEC §3) and arrived
    assert!(moved > 0.5);
    assert!((th - 2.0).abs() < 1e-3);
}

#[test]
fn first_move_of_a_positive_step_and_rest_on_target() {
    let mut j = law(1e6);
    let u = j.step(0.0, 0.0, &Reference::step(200.0));
    assert!(j.trace().nu < 0.0 && u > 0.0);
    let mut j = law(1e6);
    assert_eq!(j.step(2.0, 0.0, &Reference::step(2.0)), 0.0);
    assert_eq!(j.z(), 0.0);
}
