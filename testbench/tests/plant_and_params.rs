//! Plant integration, sensors, parameter errors and faults through the loop.

use jcservo_testbench::closed_loop::*;
use jcservo_testbench::disturbance::Disturbance;
use jcservo_testbench::plant::{Plant, PlantConfig};

#[test]
fn exact_zoh_matches_closed_form_over_many_samples() {
    // constant u from rest: θ(t) = (b·u/a)·(t − (1 − e^{−a t})/a)
    let cfg = PlantConfig {
        a: 3.0,
        ..PlantConfig::default()
    };
    let mut p = Plant::new(&cfg, TS).unwrap();
    for _ in 0..1000 {
        p.advance(0.5, &|_| 0.0);
    }
    let t = 1000.0 * TS;
    let (a, b, u) = (3.0f64, 180.5f64, 0.5f64);
    let th = b * u / a * (t - (1.0 - (-a * t).exp()) / a);
    assert!(
        (p.theta() - th).abs() < 1e-9 * th.abs().max(1.0),
        "{} vs {th}",
        p.theta()
    );
}

#[test]
fn sinusoidal_disturbance_is_sub_stepped() {
    // d = A sin(ωt) on a pure double integrator (a = 0): θ̇(t) = bA(1 − cos ωt)/ω
    let cfg = PlantConfig {
        a: 0.0,
        substeps: 32,
        ..PlantConfig::default()
    };
    let mut p = Plant::new(&cfg, TS).unwrap();
    let w = 20.0 * std::f64::consts::PI;
    let d = move |t: f64| 0.2 * (w * t).sin();
    let n = 2000;
    for _ in 0..n {
        p.advance(0.0, &d);
    }
    let t = n as f64 * TS;
    let v = 180.5 * 0.2 * (1.0 - (w * t).cos()) / w;
    assert!(
        (p.omega() - v).abs() < 1e-4 * v.abs().max(1e-3),
        "{} vs {v}",
        p.omega()
    );
}

#[test]
fn bad_parameters_give_named_errors() {
    let mut cfg = LoopConfig::thesis(LawConfig::jctoc(-3.0));
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "k (admissible jerk) must be finite and > 0, got -3"
    );
    cfg.law = LawConfig::Jctoc {
        k: 1024.0,
        lambda: f64::NAN,
        substeps: 32,
    };
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "lambda (S-plane pole) must be finite and > 0, got NaN"
    );
    cfg.law = LawConfig::Jctoc {
        k: 1024.0,
        lambda: 10.0,
        substeps: 0,
    };
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "substeps (JCTOC sub-steps per sample) must be an integer in 1..=256, got 0"
    );
    cfg.law = LawConfig::Pd { omega: 0.0 };
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "omega_pd (PD bandwidth) must be finite and > 0, got 0"
    );
    cfg.law = LawConfig::Toc2 { k_so: -1.0 };
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "k_so (second-order TOC gain) must be finite and > 0, got -1"
    );
    cfg.law = LawConfig::jctoc(1024.0);
    cfg.model_b = 0.0;
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "b (model gain) must be finite and > 0, got 0"
    );
    cfg.model_b = 180.5;
    cfg.model_a = -1.0;
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "a (model pole) must be finite and >= 0, got -1"
    );
    cfg.model_a = 0.001642;
    cfg.ts = 0.0;
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "ts (sample period) must be finite and in (0, 1] s, got 0"
    );
    cfg.ts = TS;
    cfg.r = f64::INFINITY;
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "r (reference) must be finite, got inf"
    );
    cfg.r = 2.0;
    cfg.duration = -1.0;
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "duration must be finite and in (0, 3600] s, got -1"
    );
    cfg.duration = 0.1;
    cfg.plant.coulomb = -0.1;
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "plant coulomb must be finite and >= 0, got -0.1"
    );
    cfg.plant.coulomb = 0.0;
    cfg.disturbance = Disturbance::Sine {
        amp: f64::NAN,
        omega: 1.0,
        phase: 0.0,
    };
    assert_eq!(
        run(&cfg).unwrap_err().to_string(),
        "disturbance sine amp must be finite, got NaN"
    );
}

#[test]
fn quantised_sensor_loop_still_positions() {
    // 2¹⁸ counts/rev (floor) + DSP-side M/T velocity: switching times stay
    // within 5 samples of ideal, the jerk stays bounded and the position ends
    // in a limit cycle of a few tens of counts (measured ≈ ±20) around the
    // target: the bang-bang law near the origin sees a position quantised
    // to one count.
    let mut cfg = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    cfg.sensor = SensorConfig::QuantisedMt;
    cfg.duration = 0.6;
    let tr = run(&cfg).unwrap();
    let s = Summary::of(&tr);
    eprintln!(
        "quantised: {s:?} overshoot counts {}",
        s.overshoot.unwrap() / RAD_PER_COUNT
    );
    let tail = &tr.e1[tr.len() - 1000..];
    let worst = tail.iter().fold(0.0f64, |m, e| m.max(e.abs())) / RAD_PER_COUNT;
    eprintln!("quantised: worst tail error {worst} counts");
    assert!(worst < 30.0, "tail error {worst} counts");
    assert!(s.overshoot.unwrap() < 0.0005 * 2.0);
    assert!(s.max_abs_jerk.unwrap() <= 1024.0 * 1.001);
    assert!((s.t_s2.unwrap() - 3.0 * (1.0f64 / 1024.0).powf(1.0 / 3.0)).abs() < 5.0 * TS);
    assert!((s.t_s1.unwrap() - (1.0f64 / 1024.0).powf(1.0 / 3.0)).abs() < 5.0 * TS);
}

#[test]
fn nan_disturbance_is_rejected_and_faults_are_latched_in_the_dsp() {
    use jcservo_dsp::controller::{Controller, Law, Measurement};
    use jcservo_dsp::jctoc::Jctoc;
    use jcservo_dsp::params::{JctocParams, Model};
    let j = Jctoc::new(JctocParams::new(1024.0, 10.0).unwrap(), Model::nominal());
    let mut c = Controller::new(Law::Jctoc(j));
    let o = c.step(
        &Measurement {
            theta: 0.0,
            omega: f32::INFINITY,
        },
        2.0,
    );
    assert!(o.fault && o.code == 0x8000 && o.u == 0.0);
    let o = c.step(
        &Measurement {
            theta: 0.0,
            omega: 0.0,
        },
        2.0,
    );
    assert!(o.fault && o.code == 0x8000);
}
