//! Disturbance observers against their continuous design (SPEC §4):
//! frequency response (from the implemented coefficients and from
//! simulation on an independently integrated plant), sinusoid rejection of
//! IMP/MIMP, type of the loop (step and ramp), anti-wind-up.

use jcservo_dsp::dob::{Dob, DobSpec};
use jcservo_testbench::indices::{
    continuous_response, discrete_compensator, discrete_response, logspace, observer_bode, sine_fit,
};
use nalgebra::Complex;
use std::f64::consts::PI;

const TS: f32 = 8192.0 / 90.0e6;
const A: f64 = 0.001642;
const B: f64 = 180.5;
const W10: f32 = 20.0 * std::f32::consts::PI;

// ---------------------------------------------------------------------------
// An independent plant: θ̈ = −a·θ̇ + b·(u + d(t)), RK4 with 16 sub-steps per
// sample, u held over the sample (ZOH).
// ---------------------------------------------------------------------------

struct Plant {
    theta: f64,
    omega: f64,
    t: f64,
}

impl Plant {
    fn new() -> Plant {
        Plant {
            theta: 0.0,
            omega: 0.0,
            t: 0.0,
        }
    }
    fn advance(&mut self, u: f64, d: &dyn Fn(f64) -> f64, ts: f64) {
        let n = 16;
        let h = ts / n as f64;
        let f = |t: f64, w: f64| -A * w + B * (u + d(t));
        for _ in 0..n {
            let (t, th, w) = (self.t, self.theta, self.omega);
            let k1w = f(t, w);
            let k1t = w;
            let k2w = f(t + h / 2.0, w + h / 2.0 * k1w);
            let k2t = w + h / 2.0 * k1w;
            let k3w = f(t + h / 2.0, w + h / 2.0 * k2w);
            let k3t = w + h / 2.0 * k2w;
            let k4w = f(t + h, w + h * k3w);
            let k4t = w + h * k3w;
            self.omega = w + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
            self.theta = th + h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
            self.t = t + h;
        }
    }
}

/// Runs the observer alone (u = u_star − d̂, optionally saturated) for
/// `n` samples; returns (t_k, d(t_k), d̂_k).
fn run(
    spec: &DobSpec,
    d: &dyn Fn(f64) -> f64,
    n: usize,
    u_star: f64,
    u_max: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    run_from(spec, d, n, u_star, u_max, 0.0)
}

/// As [`run`], from an initial velocity `omega0` (rad/s).
fn run_from(
    spec: &DobSpec,
    d: &dyn Fn(f64) -> f64,
    n: usize,
    u_star: f64,
    u_max: f64,
    omega0: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut dob = Dob::new(spec, A as f32, B as f32, TS).unwrap();
    let mut p = Plant::new();
    p.omega = omega0;
    let ts = TS as f64;
    let (mut tv, mut dv, mut hv) = (vec![], vec![], vec![]);
    let mut u_prev = 0.0f64;
    for _ in 0..n {
        let dh = dob.step(p.theta as f32, p.omega as f32, u_prev as f32) as f64;
        tv.push(p.t);
        dv.push(d(p.t));
        hv.push(dh);
        let u = (u_star - dh).clamp(-u_max, u_max);
        p.advance(u, d, ts);
        u_prev = u;
    }
    (tv, dv, hv)
}

fn presets() -> Vec<DobSpec> {
    vec![
        DobSpec::Idob { wn: 100.0 },
        DobSpec::T1o2 { wn: 650.0 },
        DobSpec::T1o3 { wn: 265.0 },
        DobSpec::T2o2 { wn: 265.0 },
        DobSpec::T2o3 { wn: 265.0 },
        DobSpec::T3o3 { wn: 265.0 },
        DobSpec::Imp { wn: 45.0, w: W10 },
        DobSpec::Mimp { wn: 82.0, w: W10 },
    ]
}

fn db(h: Complex<f64>) -> f64 {
    20.0 * h.norm().log10()
}

fn wrap(d: f64) -> f64 {
    (d + 540.0).rem_euclid(360.0) - 180.0
}

// ---------------------------------------------------------------------------
// Frequency response
// ---------------------------------------------------------------------------

/// Every preset: discrete d̂/d of the implemented (f32) coefficients within
/// 0.5 dB and 5° of B/(sD+B) from 1 rad/s up to a tenth of Nyquist.
#[test]
fn presets_match_continuous_up_to_tenth_nyquist() {
    let wmax = PI / (TS as f64) / 10.0;
    let ws = logspace(1.0, wmax, 200);
    for spec in presets() {
        let dob = Dob::new(&spec, A as f32, B as f32, TS).unwrap();
        let mut worst = (0.0f64, 0.0f64);
        for p in observer_bode(&dob, &ws) {
            worst.0 = worst.0.max(p.err_db().abs());
            worst.1 = worst.1.max(p.err_deg().abs());
        }
        assert!(
            worst.0 < 0.5 && worst.1 < 5.0,
            "{spec}: worst error {:.3} dB, {:.2} deg",
            worst.0,
            worst.1
        );
    }
}

/// The discrete C_d(z) really is Tustin of C(s): C_d(z) = C(K(z−1)/(z+1)),
/// evaluated here from the polynomials B, D of the SPEC table.
#[test]
fn realisation_is_the_bilinear_transform_of_c() {
    let ts = TS as f64;
    for spec in presets() {
        let dob = Dob::new(&spec, A as f32, B as f32, TS).unwrap();
        let (bn, dn) = spec.compensator();
        let k = spec.tustin_k(ts);
        for w in [3.0, 30.0, 300.0, 3000.0, 15000.0] {
            let z = Complex::from_polar(1.0, w * ts);
            let s = (z - 1.0) / (z + 1.0) * k;
            let ev = |p: &[f64]| {
                p.iter()
                    .rev()
                    .fold(Complex::new(0.0, 0.0), |a, c| a * s + *c)
            };
            let want = ev(&bn) / ev(&dn);
            let got = discrete_compensator(&dob, z);
            let rel = (got - want).norm() / want.norm();
            assert!(rel < 2e-3, "{spec} at {w} rad/s: rel error {rel:e}");
        }
    }
}

/// The simulated observer on an RK4 plant shows the same d̂/d as the
/// analytic discrete response (within 0.05 dB, 0.3°) and so the continuous
/// one within 0.5 dB / 5°.
#[test]
fn simulation_agrees_with_discrete_response() {
    let ts = TS as f64;
    for (spec, ws) in [
        (DobSpec::T1o2 { wn: 650.0 }, vec![100.0, 650.0, 2500.0]),
        (DobSpec::Imp { wn: 45.0, w: W10 }, vec![20.0, 150.0]),
    ] {
        let dob = Dob::new(&spec, A as f32, B as f32, TS).unwrap();
        for w in ws {
            let d = move |t: f64| 0.2 * (w * t).sin();
            // settle for 0.5 s, then fit over whole periods in the next 0.3 s
            let n0 = (0.5 / ts) as usize;
            let n = n0 + (0.3 / ts) as usize;
            let (t, dv, h) = run(&spec, &d, n, 0.0, 1e9);
            let (ad, pd) = sine_fit(&t[n0..], &dv[n0..], w);
            let (ah, ph) = sine_fit(&t[n0..], &h[n0..], w);
            let sim_db = 20.0 * (ah / ad).log10();
            let sim_deg = wrap((ph - pd).to_degrees());
            let hd = discrete_response(&dob, w);
            let hc = continuous_response(&spec, w);
            assert!(
                (sim_db - db(hd)).abs() < 0.05 && wrap(sim_deg - hd.arg().to_degrees()).abs() < 0.3,
                "{spec} at {w}: sim {sim_db:.3} dB {sim_deg:.2}°, discrete {:.3} dB {:.2}°",
                db(hd),
                hd.arg().to_degrees()
            );
            assert!(
                (sim_db - db(hc)).abs() < 0.5 && wrap(sim_deg - hc.arg().to_degrees()).abs() < 5.0,
                "{spec} at {w}: sim {sim_db:.3} dB {sim_deg:.2}°, continuous {:.3} dB {:.2}°",
                db(hc),
                hc.arg().to_degrees()
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Sinusoid rejection (IMP, MIMP) and its absence for IDOB
// ---------------------------------------------------------------------------

fn residual_of(spec: &DobSpec) -> (f64, f64) {
    let ts = TS as f64;
    let w = W10 as f64;
    let amp = 0.2;
    let d = move |t: f64| amp * (w * t).sin() - 0.2;
    let n = (2.5 / ts) as usize;
    let (t, dv, h) = run(spec, &d, n, 0.0, 1e9);
    let from = (1.5 / ts) as usize;
    // (1) pointwise |d(t_k) − d̂_k| over the last second
    let max_pt = (from..n)
        .map(|k| (dv[k] - h[k]).abs())
        .fold(0.0f64, f64::max);
    // (2) what the plant feels: the average of d − d̂ over each hold interval
    let avg = |k: usize| -> f64 {
        let m = 64;
        (0..m)
            .map(|i| d(t[k] + (i as f64 + 0.5) * ts / m as f64))
            .sum::<f64>()
            / m as f64
    };
    let max_avg = (from..n - 1)
        .map(|k| (avg(k) - h[k]).abs())
        .fold(0.0f64, f64::max);
    (max_pt / amp, max_avg / amp)
}

#[test]
fn imp_and_mimp_reject_the_10hz_sinusoid_below_one_percent() {
    for spec in [
        DobSpec::Imp { wn: 45.0, w: W10 },
        DobSpec::Mimp { wn: 82.0, w: W10 },
    ] {
        let (pt, avg) = residual_of(&spec);
        assert!(
            pt < 0.01,
            "{spec}: pointwise residual {:.4} of amplitude",
            pt
        );
        assert!(avg < 0.002, "{spec}: hold-average residual {:.5}", avg);
    }
}

#[test]
fn idob_does_not_reject_the_sinusoid() {
    // |1 − T(j20π)| = |s/(s+100)| ≈ 0.53 for IDOB ωn = 100.
    let (pt, _) = residual_of(&DobSpec::Idob { wn: 100.0 });
    let want = (W10 as f64) / ((W10 as f64).powi(2) + 100.0f64.powi(2)).sqrt();
    assert!(
        (pt - want).abs() < 0.03,
        "residual {pt:.3}, expected {want:.3}"
    );
}

// ---------------------------------------------------------------------------
// Loop type: steps for all, ramps for the type-2/3 presets
// ---------------------------------------------------------------------------

#[test]
fn every_preset_estimates_a_constant_disturbance_exactly() {
    let ts = TS as f64;
    for spec in presets() {
        let d = |t: f64| if t >= 0.01 { 0.3 } else { 0.0 };
        let n = (1.5 / ts) as usize;
        let (_, _, h) = run(&spec, &d, n, 0.0, 1e9);
        let e = (h[n - 1] - 0.3).abs();
        assert!(e < 1e-4, "{spec}: steady error {e:e} V");
    }
}

#[test]
fn ramp_error_is_finite_for_type_1_and_zero_for_type_2() {
    // d = 1 V/s · t.  1 − T(s) for T1O2 = s(s+2ωn)/(s+ωn)² → lag 2/ωn;
    // for IDOB s/(s+ωn) → lag 1/ωn; T2O2, T2O3, T3O3 → 0.
    let ts = TS as f64;
    let rate = 1.0;
    let cases = [
        (DobSpec::Idob { wn: 100.0 }, rate / 100.0),
        (DobSpec::T1o2 { wn: 650.0 }, 2.0 * rate / 650.0),
        (DobSpec::T2o2 { wn: 265.0 }, 0.0),
        (DobSpec::T2o3 { wn: 265.0 }, 0.0),
        (DobSpec::T3o3 { wn: 265.0 }, 0.0),
    ];
    for (spec, lag) in cases {
        let d = move |t: f64| rate * t;
        let n = (0.8 / ts) as usize;
        let (t, dv, h) = run(&spec, &d, n, 0.0, 1e9);
        let err = dv[n - 1] - h[n - 1];
        // d(t_k) vs d̂_k: at steady state d̂_k is the average of d over the
        // coming hold interval [t_k, t_k+1) (w stops moving), so it leads
        // d(t_k) by half a sample: Ts/2·rate less error.
        let want = lag - 0.5 * ts * rate;
        assert!(
            (err - want).abs() < 2e-6 + 0.002 * lag,
            "{spec}: ramp error {err:e}, expected {want:e} (t = {})",
            t[n - 1]
        );
    }
}

// ---------------------------------------------------------------------------
// Anti-wind-up: the applied (saturated) voltage keeps d̂ right
// ---------------------------------------------------------------------------

#[test]
fn saturation_does_not_wind_up_the_estimate() {
    let ts = TS as f64;
    for spec in [DobSpec::T1o2 { wn: 650.0 }, DobSpec::T2o3 { wn: 265.0 }] {
        let d = |_t: f64| 0.3;
        // The controller demands 10 V for the whole run; the driver gives 5.5.
        let n = (0.3 / ts) as usize;
        let (_, _, h) = run(&spec, &d, n, 10.0, 5.5);
        let e = (h[n - 1] - 0.3).abs();
        assert!(e < 3e-3, "{spec}: d̂ = {} while saturated", h[n - 1]);
    }
}

// ---------------------------------------------------------------------------
// f32 precision over a long run with large θ and θ̇
// ---------------------------------------------------------------------------

/// 20 s at 50 rad/s (θ reaches 1000 rad, y = θ̇/b ≈ 0.28 V·s): the f32
/// observer still estimates a constant 0.3 V to 1e-4 V and tracks the
/// 10 Hz sinusoid (IMP) to 1 % — no drift from the growing integral.
#[test]
fn long_fast_run_keeps_f32_precision() {
    let ts = TS as f64;
    let n = (20.0 / ts) as usize;
    let (_, _, h) = run_from(&DobSpec::T2o3 { wn: 265.0 }, &|_t| 0.3, n, 0.0, 1e9, 50.0);
    let tail = &h[n - 1000..];
    let worst = tail.iter().map(|v| (v - 0.3).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-4, "T2O3 error {worst:e} V after 20 s");

    let w = W10 as f64;
    let d = move |t: f64| 0.2 * (w * t).sin();
    let (_, dv, h) = run_from(&DobSpec::Imp { wn: 45.0, w: W10 }, &d, n, 0.0, 1e9, 50.0);
    let worst = (n - 20000..n)
        .map(|k| (dv[k] - h[k]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.01 * 0.2, "IMP residual {worst:e} V after 20 s");
}
