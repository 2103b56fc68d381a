//! Position at any distance, through the core: a JCTOC step (k = 1024,
//! r = 2) starting 10⁶ revolutions out switches and settles exactly as one
//! starting at 0 (the firmware forms every error from integer counts in a
//! frame near the present position), and ends within one count.

use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_testbench::closed_loop::{LawConfig, LoopConfig, Summary, RAD_PER_COUNT};
use jcservo_testbench::cosim::config::CosimConfig;
use jcservo_testbench::cosim::run;

fn step_from(theta0: f64) -> (Summary, f64) {
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    lp.plant.theta0 = theta0;
    lp.duration = 0.55;
    let (run, _) = run::run(
        &CosimConfig::new(lp),
        JcservoCore::new(&CoreConfig::default()).unwrap(),
        None,
        &mut |_| {},
    )
    .unwrap();
    let end = run.trace.e1.last().unwrap().abs() / RAD_PER_COUNT;
    (Summary::of(&run.trace), end)
}

#[test]
fn a_step_a_million_revolutions_out_is_the_step_at_zero() {
    // start on the same position within the count as at 0 (an exact count
    // boundary), so the encoder sees the same motion
    let far = (1.0e6 * 262_144.0) * RAD_PER_COUNT;
    let (s0, e0) = step_from(0.0);
    let (s1, e1) = step_from(far);
    eprintln!("at 0: {s0:?}, end {e0:.3} counts\nfar:  {s1:?}, end {e1:.3} counts");
    let ts = jcservo_testbench::closed_loop::TS;
    for (what, a, b) in [
        ("t_s1", s0.t_s1, s1.t_s1),
        ("t_s2", s0.t_s2, s1.t_s2),
        ("t_f", s0.t_f, s1.t_f),
    ] {
        let (a, b) = (a.unwrap(), b.unwrap());
        assert!((a - b).abs() <= 1e-3 * ts, "{what}: {a} at 0, {b} far");
    }
    assert!(e1 <= 1.0, "ends {e1} counts off");
}
