//! The sampled-time decision is insensitive to the number of sub-steps of
//! the plan: from 4 to 64 sub-steps per sample the switching instants stay
//! within one sample of the continuous-time ideal (r/2k)^{1/3}, 3·(r/2k)^{1/3}
//! and the overshoot within one encoder count (r = 2, k = 1024).

use jcservo_testbench::closed_loop::*;

#[test]
fn switching_within_one_sample_for_4_to_64_substeps() {
    let k = 1024.0;
    let t1 = (1.0f64 / k).powf(1.0 / 3.0);
    for n in [4u32, 64] {
        let mut c = LoopConfig::thesis(LawConfig::Jctoc {
            k,
            lambda: 10.0,
            substeps: n,
        });
        c.duration = 0.45;
        let tr = run(&c).unwrap();
        let s = Summary::of(&tr);
        assert!(
            (s.t_s1.unwrap() - t1).abs() <= TS,
            "n={n}: t_s1 {:?}",
            s.t_s1
        );
        assert!(
            (s.t_s2.unwrap() - 3.0 * t1).abs() <= TS,
            "n={n}: t_s2 {:?}",
            s.t_s2
        );
        assert!(
            s.overshoot.unwrap() <= RAD_PER_COUNT,
            "n={n}: overshoot {:?}",
            s.overshoot
        );
        assert!(s.t_f.unwrap() <= 1.05 * 4.0 * t1, "n={n}: t_f {:?}", s.t_f);
    }
}
