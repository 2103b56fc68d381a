//! Property tests of the sampled JCTOC decision over random steps.
//!
//! For any rest-to-rest step r ∈ ±[0.05, 3] rad and k ∈ [300, 5000] rad/s³
//! (all within the ±5.5 V driver range on the nominal plant) the
//! triple-integrator theory gives t_s1 = (|r|/2k)^{1/3}, t_s2 = 3·t_s1,
//! t_f = 4·t_s1; the closed loop must switch within 2 samples of those
//! instants, overshoot by at most one count and never exceed k of plant jerk.
//! From a moving start (θ̇0 ≠ 0) the law must still end within one count.

use jcservo_testbench::closed_loop::*;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn rest_to_rest_steps_follow_the_theory(mag in 0.05f64..3.0, neg in any::<bool>(), k in 300.0f64..5000.0) {
        let r = if neg { -mag } else { mag };
        let t1 = (mag / (2.0 * k)).powf(1.0 / 3.0);
        let mut cfg = LoopConfig::thesis(LawConfig::jctoc(k));
        cfg.r = r;
        cfg.duration = 4.0 * t1 * 1.1 + 0.01;
        let tr = run(&cfg).unwrap();
        let s = Summary::of(&tr);
        prop_assert!((s.t_s1.unwrap() - t1).abs() <= 2.0 * TS, "t_s1 {:?} vs {}", s.t_s1, t1);
        prop_assert!((s.t_s2.unwrap() - 3.0 * t1).abs() <= 2.0 * TS, "t_s2 {:?} vs {}", s.t_s2, 3.0 * t1);
        prop_assert!(s.overshoot.unwrap() <= RAD_PER_COUNT, "overshoot {:?}", s.overshoot);
        prop_assert!(s.t_f.unwrap() <= 1.05 * 4.0 * t1, "t_f {:?}", s.t_f);
        prop_assert!(s.max_abs_jerk.unwrap() <= 1.001 * k);
    }

    #[test]
    fn moving_starts_end_within_one_count(w0 in -3.0f64..3.0, r in -2.0f64..2.0) {
        let mut cfg = LoopConfig::thesis(LawConfig::jctoc(1024.0));
        cfg.r = r;
        cfg.plant.omega0 = w0;
        cfg.duration = 1.2;
        let tr = run(&cfg).unwrap();
        let s = Summary::of(&tr);
        prop_assert!(s.t_f.is_some(), "final error {} counts", tr.e1.last().unwrap() / RAD_PER_COUNT);
        prop_assert!(s.max_abs_jerk.unwrap() <= 1.001 * 1024.0 + 0.01 * w0.abs());
    }
}
