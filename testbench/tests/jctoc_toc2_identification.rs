//! Thesis Exp 2-1: second-order TOC as an identification tool.
//!
//! The true plant is a = 0.001642 (thesis eq. 7).  A TOC built on the
//! correct pole converges to the target; one built on the swept-sine fit
//! a = 0.1642 (eq. 3) adds (0.1642 − 0.001642)·θ̇/b of positive velocity
//! feedback, so the plant accelerates and brakes with the wrong profile and
//! misses the switching curve: it reaches the origin badly (overshoot or a
//! larger residual), which is how the thesis chose eq. 7.
//! k_SO = 32 rad/s² (peak |ė| ≈ √(k_SO·r) = 8 rad/s, as Fig 2-6/2-7).

use jcservo_testbench::closed_loop::*;

fn run_a(model_a: f64) -> (Trace, Summary) {
    let mut cfg = LoopConfig::thesis(LawConfig::Toc2 { k_so: 32.0 });
    cfg.model_a = model_a;
    cfg.duration = 0.8;
    let tr = run(&cfg).unwrap();
    let s = Summary::of(&tr);
    (tr, s)
}

fn tail_max(tr: &Trace) -> f64 {
    tr.e1[tr.len() - 500..]
        .iter()
        .fold(0.0f64, |m, e| m.max(e.abs()))
}

#[test]
fn toc2_converges_with_the_adjusted_pole_only() {
    let (good, gs) = run_a(0.001642);
    let (bad, bs) = run_a(0.1642);
    let (g, b) = (tail_max(&good), tail_max(&bad));
    eprintln!("a=0.001642: {gs:?} tail {} counts", g / RAD_PER_COUNT);
    eprintln!("a=0.1642:   {bs:?} tail {} counts", b / RAD_PER_COUNT);
    // minimum time for a double integrator: 2·√(r/k) = 0.5 s
    let ts = gs.settling_2pct.unwrap();
    assert!(ts < 0.5, "settles {ts}");
    assert!(g < 10.0 * RAD_PER_COUNT, "correct pole: residual {g}");
    // Reaching the origin: with the correct pole the sampled bang-bang law
    // overshoots by less than 0.05 % of the step; with the wrong pole the
    // extra velocity feedback (≈ 0.16·8 rad/s² ≈ 4 % of k_SO at peak speed)
    // bends the trajectory off the curve and the overshoot is > 0.5 % of r.
    let (go, bo) = (gs.overshoot.unwrap(), bs.overshoot.unwrap());
    assert!(go < 0.0005 * 2.0, "correct pole overshoot {go}");
    assert!(
        bo > 0.005 * 2.0 && bo > 10.0 * go,
        "wrong pole overshoot {bo} vs {go}"
    );
    // both end up near the target eventually (the thesis: "not ideal", not divergent)
    assert!(b < 10.0 * RAD_PER_COUNT, "{b}");
}
