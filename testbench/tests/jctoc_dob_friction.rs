//! Thesis Exp 3-0 / Fig 3-7..3-10: JCTOC with and without the IDOB (K = 100)
//! on a plant with Coulomb friction (0.05 V equivalent), optionally plus the
//! thesis's triangle disturbance (10 Hz, 0.2 V amplitude, −0.2 V offset).
//!
//! Without the observer the friction and disturbance act directly on the
//! error dynamics: the law's small terminal voltages cannot break the
//! friction away and the −0.2 V offset pushes back, so the servo stalls short
//! of the target.  With u = u* − d̂ the matched disturbance is cancelled up to
//! the observer bandwidth and the step completes close to the ideal
//! switching times (thesis: t_s1 0.1001, t_s2 0.2995, t_f 0.3978 s vs ideal
//! 0.0992 / 0.298 / 0.397).  With the 10 Hz triangle an IDOB of 100 rad/s
//! leaves a 10 Hz residual (|s/(s+100)| = 0.53 at 20π rad/s) — the reason
//! for the DC-IDOB family of chapter 4 — but no DC error.

use jcservo_dsp::dob::DobSpec;
use jcservo_testbench::closed_loop::*;
use jcservo_testbench::disturbance::Disturbance;

fn cfg(dob: bool, triangle: bool) -> LoopConfig {
    let mut c = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    c.observer = if dob {
        Some(DobSpec::Idob { wn: 100.0 })
    } else {
        None
    };
    c.plant.coulomb = 0.05;
    if triangle {
        c.disturbance = Disturbance::thesis_triangle();
    }
    c.duration = 1.0;
    c
}

/// Mean of e1 over t ≥ 0.6 s (whole periods of 10 Hz), rad.
fn tail_mean(tr: &Trace) -> f64 {
    let i0 = (0.6 / tr.ts) as usize;
    let v = &tr.e1[i0..];
    v.iter().sum::<f64>() / v.len() as f64
}

const T1: f64 = 0.099_212_565_748_012_6; // (2/2048)^{1/3}

#[test]
fn coulomb_only_idob_reaches_the_count_that_jctoc_alone_stalls_short_of() {
    let plain = run(&cfg(false, false)).unwrap();
    let with = run(&cfg(true, false)).unwrap();
    let (sp, sw) = (Summary::of(&plain), Summary::of(&with));
    let (fp, fw) = (
        plain.e1.last().unwrap() / RAD_PER_COUNT,
        with.e1.last().unwrap() / RAD_PER_COUNT,
    );
    eprintln!("plain: {sp:?} final {fp} counts\nIDOB:  {sw:?} final {fw} counts");
    assert!(
        fp > 3.0,
        "plain JCTOC stalls short: final error {fp} counts"
    );
    assert!(
        sw.t_f.is_some() && fw.abs() <= 1.0,
        "IDOB final error {fw} counts"
    );
    // thesis hardware: +0.9 ms and +1.5 ms; here within the same offsets
    assert!((sw.t_s1.unwrap() - T1).abs() < 0.9e-3, "t_s1 {:?}", sw.t_s1);
    assert!(
        (sw.t_s2.unwrap() - 3.0 * T1).abs() < 1.5e-3,
        "t_s2 {:?}",
        sw.t_s2
    );
}

#[test]
fn coulomb_and_triangle_idob_removes_the_dc_error() {
    let plain = run(&cfg(false, true)).unwrap();
    let with = run(&cfg(true, true)).unwrap();
    let (mp, mw) = (
        tail_mean(&plain) / RAD_PER_COUNT,
        tail_mean(&with) / RAD_PER_COUNT,
    );
    let (sp, sw) = (Summary::of(&plain), Summary::of(&with));
    eprintln!("plain: {sp:?} tail mean {mp} counts\nIDOB:  {sw:?} tail mean {mw} counts");
    assert!(
        mp > 500.0,
        "plain JCTOC stalls far short: mean tail error {mp} counts"
    );
    assert!(
        mw.abs() < 50.0 && mw.abs() < mp / 20.0,
        "IDOB mean tail error {mw} counts"
    );
    assert!(sw.settling_2pct.unwrap() < 0.35 && sp.settling_2pct.unwrap() > 0.5);
    assert!((sw.t_s1.unwrap() - T1).abs() < 4e-3, "t_s1 {:?}", sw.t_s1);
}
