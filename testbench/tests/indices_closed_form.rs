//! The indices against cases with a closed-form answer.

use jcservo_testbench::indices::{
    butter2, chattering_index, filtfilt_lowpass, itae, itse, max_ss_error, sine_fit, spectrum,
    steady_state_spectrum,
};
use std::f64::consts::PI;

const TS: f64 = 8192.0 / 90.0e6;

fn time(n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64 * TS).collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn itse_itae_of_a_constant_error() {
    // e1 = c on [0, T]: ITSE = c²T²/2, ITAE = |c|T²/2
    let t = time(20001);
    let tt = *t.last().unwrap();
    let c = -0.3;
    let e = vec![c; t.len()];
    assert!(close(itse(&t, &e), c * c * tt * tt / 2.0, 1e-9));
    assert!(close(itae(&t, &e), c.abs() * tt * tt / 2.0, 1e-9));
}

#[test]
fn itse_itae_of_a_ramp_error() {
    // e1 = t: ITSE = T⁴/4, ITAE = T³/3 (trapezoid error O(h²))
    let t = time(20001);
    let tt = *t.last().unwrap();
    assert!(close(itse(&t, &t), tt.powi(4) / 4.0, 1e-6));
    assert!(close(itae(&t, &t), tt.powi(3) / 3.0, 1e-6));
}

#[test]
fn max_steady_state_error_looks_only_after_1_2_s() {
    let t = time((2.0 / TS) as usize);
    let e: Vec<f64> = t.iter().map(|t| (-t).exp()).collect();
    let m = max_ss_error(&t, &e, 1.2).unwrap();
    // first sample at or after 1.2 s
    let k = (1.2 / TS).ceil() as usize;
    assert!(close(m, (-(k as f64) * TS).exp(), 1e-12));
    assert!(close(m, (-1.2f64).exp(), 1e-3));
    assert_eq!(max_ss_error(&t[..100], &e[..100], 1.2), None);
}

fn sine(t: &[f64], w: f64, a: f64) -> Vec<f64> {
    t.iter().map(|t| a * (w * t).sin()).collect()
}

#[test]
fn butterworth_single_pass_is_minus_3db_at_its_cutoff() {
    // |H(e^{jωTs})| of the biquad at ω = wc is 1/√2 (pre-warped bilinear)
    for wc in [500.0, 1000.0, 2000.0] {
        let [b0, b1, b2, a1, a2] = butter2(wc, TS);
        let z = nalgebra::Complex::from_polar(1.0, wc * TS);
        let zi = z.inv();
        let h = (zi * zi * b2 + zi * b1 + b0) / (zi * zi * a2 + zi * a1 + 1.0);
        assert!((h.norm() - 0.5f64.sqrt()).abs() < 1e-9, "{}", h.norm());
    }
}

#[test]
fn filtfilt_passes_a_slow_sine_and_removes_a_fast_one() {
    let t = time(20000);
    let slow = sine(&t, 2.0 * PI * 10.0, 1.0);
    let f = filtfilt_lowpass(&slow, 1000.0, TS);
    // |H|² at 62.8 rad/s with ω_CI = 1000: 1/(1 + 0.0628⁴) ≈ 1 − 1.6e-5,
    // zero phase: the sine comes back sample by sample, edges included.
    let err = slow
        .iter()
        .zip(&f)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err < 2e-3, "slow sine changed by {err}");
    let interior = slow[2000..18000]
        .iter()
        .zip(&f[2000..18000])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(interior < 1e-4, "interior error {interior}");

    // 20 000 rad/s through ω_CI = 500: 1/(1 + 40⁴) ≈ 4e-7
    let fast = sine(&t, 20000.0, 1.0);
    let g = filtfilt_lowpass(&fast, 500.0, TS);
    let left = g[1000..19000].iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(left < 1e-3, "fast sine left {left}");
}

#[test]
fn filtfilt_is_minus_6db_at_the_bandwidth_and_zero_phase() {
    let t = time(40000);
    for wci in [500.0, 1000.0, 2000.0] {
        let x = sine(&t, wci, 1.0);
        let y = filtfilt_lowpass(&x, wci, TS);
        let (ax, px) = sine_fit(&t[5000..35000], &x[5000..35000], wci);
        let (ay, py) = sine_fit(&t[5000..35000], &y[5000..35000], wci);
        assert!((ay / ax - 0.5).abs() < 2e-3, "ω_CI {wci}: gain {}", ay / ax);
        assert!((py - px).abs() < 1e-3, "ω_CI {wci}: phase {}", py - px);
    }
}

#[test]
fn filtfilt_keeps_constants_and_ramps_to_the_edges() {
    let t = time(5000);
    let c = vec![2.5; t.len()];
    let fc = filtfilt_lowpass(&c, 500.0, TS);
    assert!(fc.iter().all(|v| (v - 2.5).abs() < 1e-12));
    let r: Vec<f64> = t.iter().map(|t| 1.0 + 3.0 * t).collect();
    let fr = filtfilt_lowpass(&r, 500.0, TS);
    let err = r
        .iter()
        .zip(&fr)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-6, "ramp error {err}");
}

#[test]
fn chattering_index_of_a_chattering_and_a_smooth_signal() {
    let t = time(40000);
    // constant: nothing to chatter
    let c = vec![0.7; t.len()];
    assert!(chattering_index(&t, &c, 1000.0, TS).unwrap() < 1e-12);
    // 0.7 V + a ±0.1 V square wave of period 20 samples (3450 rad/s): the
    // low-pass at 500 rad/s keeps only 0.7 V, so χ = mean|±0.1| = 0.1 V.
    let sq: Vec<f64> = (0..t.len())
        .map(|k| 0.7 + if (k / 10) % 2 == 0 { 0.1 } else { -0.1 })
        .collect();
    let chi = chattering_index(&t, &sq, 500.0, TS).unwrap();
    assert!((chi - 0.1).abs() < 0.003, "χ = {chi}");
    // the wider the filter, the more of the square wave counts as signal
    let chi2000 = chattering_index(&t, &sq, 2000.0, TS).unwrap();
    assert!(chi2000 < chi, "χ(2000) = {chi2000} vs χ(500) = {chi}");
    // a slow sine is signal, not chattering
    let s = sine(&t, 30.0, 1.0);
    assert!(chattering_index(&t, &s, 500.0, TS).unwrap() < 1e-4);
    assert_eq!(chattering_index(&t[..1], &s[..1], 500.0, TS), None);
}

#[test]
fn spectrum_peak_sits_at_the_sine_frequency_with_its_amplitude() {
    let n = 16384;
    let df = 1.0 / (n as f64 * TS);
    let f0 = 15.0 * df; // ≈ 10.06 Hz, on a bin
    let t = time(n);
    let x: Vec<f64> = t
        .iter()
        .map(|t| 0.05 + 0.3 * (2.0 * PI * f0 * t).sin())
        .collect();
    let s = spectrum(&x, TS).unwrap();
    let (fp, ap) = s.peak_above(0.5 * df).unwrap();
    assert!((fp - f0).abs() < 1e-9, "peak at {fp} Hz, want {f0}");
    assert!((ap - 0.3).abs() < 3e-3, "peak amplitude {ap}");
    assert!(
        (s.amplitude[0] - 0.05).abs() < 1e-3,
        "DC {}",
        s.amplitude[0]
    );
    // far from the tone the Gaussian window leaves (almost) nothing
    assert!(s.at(200.0).unwrap() < 1e-5);
}

#[test]
fn steady_state_spectrum_uses_only_the_tail() {
    // a big transient before 1.2 s and a small 10 Hz tone after it
    let t = time((2.4 / TS) as usize);
    let e: Vec<f64> = t
        .iter()
        .map(|&t| {
            if t < 1.2 {
                5.0
            } else {
                1e-3 * (2.0 * PI * 10.0 * t).sin()
            }
        })
        .collect();
    let s = steady_state_spectrum(&t, &e, TS, 1.2).unwrap();
    assert!(
        s.amplitude[0] < 1e-4,
        "transient leaked: DC {}",
        s.amplitude[0]
    );
    let (fp, ap) = s.peak_above(1.0).unwrap();
    assert!(
        (fp - 10.0).abs() < 1.0 && (ap - 1e-3).abs() < 2e-4,
        "{fp} Hz {ap}"
    );
}
