//! Table 3-1 through the co-simulated loop: the JCTOC (r = 2 rad, λ = 10)
//! on the nominal plant, read through the core's registers (M/T VELOCITY,
//! DSP-side estimator), with the default DSP delays (interrupt latency 1 µs,
//! five EMIF reads, 10 µs compute, the DAC frame: 12.7 µs tick → DAC update).
//!
//! Against the floating ideal-sensor loop (`jcservo step`'s) and SPEC §3:
//! * t_s1, t_s2 within 2 samples of the floating loop's;
//! * t_f ≤ 1.15 × 4·(r/2k)^⅓ (the ideal rest-to-rest time);
//! * overshoot ≤ 0.05 % of the step;
//! * the plant's jerk ≤ k, measured over 16-sample means (the DAC's 16 bits
//!   put a floor of 605 rad/s³ on the sample-to-sample figure; see
//!   `closed_loop::max_abs_jerk_window`), with the 605/16 rad/s³ that floor
//!   leaves;
//! * and, held for 0.8 s more, it stays within one count.

use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_testbench::closed_loop::{self, LawConfig, LoopConfig, Summary, RAD_PER_COUNT, TS};
use jcservo_testbench::cosim::config::CosimConfig;
use jcservo_testbench::cosim::run;

fn table_row(k: f64) {
    let r = 2.0;
    let ideal_tf = 4.0 * (r / (2.0 * k)).cbrt();
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(k));
    lp.duration = (1.35 * ideal_tf).max(0.15);
    let fl = Summary::of(&closed_loop::run(&lp).unwrap());
    let cfg = CosimConfig::new(lp);
    let (run, _) = run::run(
        &cfg,
        JcservoCore::new(&CoreConfig::default()).unwrap(),
        None,
        &mut |_| {},
    )
    .unwrap();
    let co = Summary::of(&run.trace);
    eprintln!("k = {k}: floating {fl:?}\n          cosim    {co:?}");
    eprintln!(
        "          latency {:?}, frames {}, max code step {}",
        run.stats.latency, run.stats.frames, run.stats.max_code_step
    );
    assert!(run.stats.bus_errors.is_empty() && run.stats.dac_errors.is_empty());
    assert_eq!(run.stats.final_state, "running");
    let within = |a: Option<f64>, b: Option<f64>, what: &str| {
        let (a, b) = (a.unwrap(), b.unwrap());
        assert!(
            (a - b).abs() <= 2.0 * TS,
            "k = {k}: {what} cosim {a} vs floating {b}: {:.2} samples apart",
            (a - b).abs() / TS
        );
    };
    within(co.t_s1, fl.t_s1, "t_s1");
    within(co.t_s2, fl.t_s2, "t_s2");
    let tf = co.t_f.expect("settles within one count");
    assert!(
        tf <= 1.15 * ideal_tf,
        "k = {k}: t_f {tf} > 1.15 × {ideal_tf}"
    );
    let os = co.overshoot.unwrap();
    assert!(os <= 0.0005 * r, "k = {k}: overshoot {os} rad");
    let jw = co.max_abs_jerk_w16.unwrap();
    assert!(
        jw <= k + 605.0 / 16.0,
        "k = {k}: plant jerk over 16-sample means {jw} > k"
    );
}

/// Without disturbance the JCTOC ends and stays within one count of the
/// target: k = 1024 held for 0.8 s after its ideal t_f (0.397 s).
#[test]
fn ends_and_stays_within_a_count() {
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    lp.duration = 1.2;
    let (run, _) = run::run(
        &CosimConfig::new(lp),
        JcservoCore::new(&CoreConfig::default()).unwrap(),
        None,
        &mut |_| {},
    )
    .unwrap();
    let tr = &run.trace;
    let worst =
        tr.t.iter()
            .zip(&tr.e1)
            .filter(|(t, _)| **t >= 0.46)
            .map(|(_, e)| e.abs() / RAD_PER_COUNT)
            .fold(0.0, f64::max);
    eprintln!("max |e1| for t >= 0.46 s: {worst:.3} counts");
    assert!(worst <= 1.0, "{worst} counts");
}

#[test]
fn k_512() {
    table_row(512.0);
}

#[test]
fn k_1024() {
    table_row(1024.0);
}

#[test]
fn k_2048() {
    table_row(2048.0);
}

#[test]
fn k_30000() {
    table_row(30000.0);
}
