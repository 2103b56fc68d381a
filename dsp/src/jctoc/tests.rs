//! Tests of the JCTOC law: the final arc, the first move of a step, rest
//! on target, the terminal mode and its bands, the Ω box, and `max0`
//! against libm's `fmaxf`.

use super::*;
use crate::params::TS;

fn law(k: f32) -> Jctoc {
    Jctoc::new(JctocParams::new(k, 10.0).unwrap(), Model::nominal())
}

#[test]
fn max0_is_libms_fmaxf_with_zero_bit_for_bit() {
    let special = [
        0.0,
        -0.0,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MIN_POSITIVE,
    ];
    let spread = (0..100_000u32).map(|k| f32::from_bits(k.wrapping_mul(0x9e37_79b9)));
    for x in special.into_iter().chain(spread) {
        assert_eq!(max0(x).to_bits(), libm::fmaxf(x, 0.0).to_bits(), "{x:e}");
    }
}

#[test]
fn final_arc_is_on_both_curves() {
    // From the end of the final arc backwards: e3 = k·τ, e2 = −kτ²/2, e1 = kτ³/6
    // reaches the origin with ν = −k (first principles).
    let k = 1024.0;
    let tau = 0.05f32;
    let (e1, e2, e3) = (k * tau * tau * tau / 6.0, -k * tau * tau / 2.0, k * tau);
    assert!((big_e2(e3, k) - e2).abs() < 1e-5);
    assert!((big_e1(e2, e3, k) - e1).abs() < 1e-5);
}

#[test]
fn first_move_of_a_positive_step_is_negative_jerk() {
    let mut j = law(1024.0);
    let u = j.step(0.0, 0.0, &Reference::step(2.0));
    assert!(j.trace().nu < 0.0 && u > 0.0);
    assert!((j.trace().nu + 1024.0).abs() < 1e-3);
}

#[test]
fn at_rest_on_target_stays() {
    let mut j = law(1024.0);
    let u = j.step(2.0, 0.0, &Reference::step(2.0));
    assert_eq!(u, 0.0);
    assert_eq!(j.z(), 0.0);
}

#[test]
fn terminal_mode_hysteresis_continuity_and_linear_law() {
    let t = Terminal::for_encoder();
    let mut j = law(1024.0).with_terminal(t);
    let q = crate::sensor::RAD_PER_COUNT;
    // at rest half a count short of the target: inside the entry box
    let u0 = j.step(2.0 - 0.5 * q, 0.0, &Reference::step(2.0));
    assert_eq!(j.trace().mode, Mode::Terminal);
    // ν = −λ_t³·4·e1 − λ_t⁴·Ts·e1 (I = e1·Ts after the first sample)
    let e1 = j.trace().e1; // 0.5 count up to the f32 rounding of 2 − θ
    assert!((e1 - 0.5 * q).abs() < 0.02 * q);
    let lt = 100.0f32;
    let want = -(lt.powi(4) * e1 * TS + 4.0 * lt.powi(3) * e1);
    assert!(
        (j.trace().nu - want).abs() < 1e-3 * want.abs(),
        "{} vs {want}",
        j.trace().nu
    );
    // u* = −z̄/b with z̄ = ν·Ts/2: continuous (tiny) at entry
    assert!((u0 + want * TS / 2.0 / 180.5).abs() < 1e-7);
    // 2 counts off: beyond the entry band but inside the exit band → stays
    j.step(2.0 - 2.0 * q, 0.0, &Reference::step(2.0));
    assert_eq!(j.trace().mode, Mode::Terminal);
    // 4 counts off: leaves, the switching law decides again
    let z_before = j.z();
    j.step(2.0 - 4.0 * q, 0.0, &Reference::step(2.0));
    assert_ne!(j.trace().mode, Mode::Terminal);
    // z (hence u*) never jumps: it moves by at most k·Ts
    assert!((j.z() - z_before).abs() <= 1024.0 * TS * 1.0001);
    // 2 counts off again: not re-entered (entry needs 1 count)
    j.step(2.0 - 2.0 * q, 0.0, &Reference::step(2.0));
    assert_ne!(j.trace().mode, Mode::Terminal);
}

#[test]
fn terminal_bands_are_validated() {
    extern crate std;
    use std::string::ToString;
    assert_eq!(
        Terminal::new(100.0, (1.0, 1.0, 1.0), (0.5, 1.0))
            .unwrap_err()
            .to_string(),
        "e1_out (terminal exit band) must be >= e1_in, got 0.5"
    );
    assert_eq!(
        Terminal::new(f32::NAN, (1.0, 1.0, 1.0), (1.0, 1.0))
            .unwrap_err()
            .to_string(),
        "lambda_t (terminal pole) must be finite and > 0, got NaN"
    );
    assert!(Terminal::new(100.0, (1.0, 1.0, 0.0), (1.0, 1.0)).is_err());
    assert!(Terminal::new(100.0, (1.0, 1.0, 1.0), (1.0, 0.5)).is_err());
    assert!(Terminal::new(100.0, (1.0, 1.0, 1.0), (2.0, 2.0)).is_ok());
}

#[test]
fn without_terminal_mode_never_reported() {
    let mut j = law(1024.0);
    j.step(2.0 - 1e-6, 0.0, &Reference::step(2.0));
    assert_ne!(j.trace().mode, Mode::Terminal);
}

#[test]
fn omega_box_matches_spec() {
    let j = law(1024.0);
    let (a, b, c) = j.omega_box();
    let q = 3.0 - 3f32.sqrt();
    assert!((a - 1024.0 * q * q * q / 6000.0).abs() < 1e-4);
    assert!((b - 1024.0 * q * q / 200.0).abs() < 1e-4);
    assert!((c - 1024.0 * q / 10.0).abs() < 1e-3);
}
