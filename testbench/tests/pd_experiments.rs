//! Thesis Exp 3-1 … 3-4 (SPEC §5): PD by pole placement against JCTOC.
//!
//! * same settling: PD ω_pd chosen by the thesis for the JCTOC's 2 % settling;
//! * same effort: PD ω_pd chosen for the JCTOC's max u*, which for a PD at
//!   rest is its initial Kp·r = ω²·r/b;
//! * PD saturates (±5.5 V) where the thesis says: r = 4 with ω = 16 and
//!   k = 2048 with ω = 23.6, and not at r = 2, ω = 18.5 (3.79 V).

use jcservo_testbench::closed_loop::*;

fn run_law(law: LawConfig, r: f64, dur: f64) -> (Trace, Summary) {
    let mut cfg = LoopConfig::thesis(law);
    cfg.r = r;
    cfg.duration = dur;
    let tr = run(&cfg).unwrap();
    let s = Summary::of(&tr);
    eprintln!("{law:?} r={r}: {s:?} max|u|={:?}", max_abs_u(&tr));
    (tr, s)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn exp_3_1_and_3_2_r2_k1024() {
    let (_, j) = run_law(LawConfig::jctoc(1024.0), 2.0, 0.6);
    // 3-1: same settling, ω = 18.5; thesis: both 0.33 s, PD max u* 3.79 V
    let (tr, p) = run_law(LawConfig::Pd { omega: 18.5 }, 2.0, 1.0);
    let (js, ps) = (j.settling_2pct.unwrap(), p.settling_2pct.unwrap());
    assert!(rel(ps, js) <= 0.07, "PD 18.5 settles {ps} vs JCTOC {js}");
    assert!(rel(ps, 0.33) <= 0.05, "PD 18.5 settles {ps} vs thesis 0.33");
    assert!(rel(p.max_abs_u_star.unwrap(), 3.79) <= 0.01);
    assert!(max_abs_u(&tr).unwrap() < 5.5, "no saturation at 3.79 V");
    // 3-2: same effort, ω = 7.13
    let (_, p) = run_law(LawConfig::Pd { omega: 7.13 }, 2.0, 2.0);
    assert!(rel(p.max_abs_u_star.unwrap(), j.max_abs_u_star.unwrap()) <= 0.05);
    // critically damped: (1 + ωt)e^{−ωt} = 0.02 at ωt = 5.834
    let ps = p.settling_2pct.unwrap();
    assert!(rel(ps, 5.834 / 7.13) <= 0.02, "PD 7.13 settles {ps}");
    assert!(ps > 2.0 * js, "same effort: PD is much slower than JCTOC");
}

#[test]
fn exp_3_3_r4() {
    let (_, j) = run_law(LawConfig::jctoc(1024.0), 4.0, 0.8);
    // thesis: JCTOC settles 0.43 s and max u* 0.711 V at r = 4
    assert!(rel(j.settling_2pct.unwrap(), 0.43) <= 0.05);
    assert!(rel(j.max_abs_u_star.unwrap(), 0.711) <= 0.02);
    let (tr, p) = run_law(LawConfig::Pd { omega: 16.0 }, 4.0, 1.0);
    assert!(
        p.max_abs_u_star.unwrap() > 5.5 && max_abs_u(&tr).unwrap() == 5.5,
        "PD 16 saturates"
    );
    // PD 16 still settles faster than the JCTOC here (thesis: "same settling
    // 0.43 s"); an unsaturated critically damped PD settles at 5.834/ω.
    assert!(p.settling_2pct.unwrap() < j.settling_2pct.unwrap());
    let (_, p) = run_law(LawConfig::Pd { omega: 5.67 }, 4.0, 2.5);
    assert!(rel(p.settling_2pct.unwrap(), 5.834 / 5.67) <= 0.02);
    assert!(rel(p.max_abs_u_star.unwrap(), j.max_abs_u_star.unwrap()) <= 0.05);
}

#[test]
fn exp_3_4_k2048() {
    let (_, j) = run_law(LawConfig::jctoc(2048.0), 2.0, 0.5);
    let (tr, p) = run_law(LawConfig::Pd { omega: 23.6 }, 2.0, 1.0);
    assert!(
        p.max_abs_u_star.unwrap() > 5.5 && max_abs_u(&tr).unwrap() == 5.5,
        "PD 23.6 saturates"
    );
    // same settling (thesis 0.256 s): within 8 % of the JCTOC's
    assert!(rel(p.settling_2pct.unwrap(), j.settling_2pct.unwrap()) <= 0.08);
    let (_, p) = run_law(LawConfig::Pd { omega: 9.01 }, 2.0, 2.0);
    assert!(rel(p.max_abs_u_star.unwrap(), j.max_abs_u_star.unwrap()) <= 0.05);
    assert!(rel(p.max_abs_u_star.unwrap(), 0.9) <= 0.02);
    assert!(rel(p.settling_2pct.unwrap(), 5.834 / 9.01) <= 0.02);
}
