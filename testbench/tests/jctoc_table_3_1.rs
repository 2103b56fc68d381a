//! Thesis Table 3-1 and Exp 3-6: JCTOC on the ideal plant (a = 0.001642,
//! b = 180.5), r = 2 rad, λ = 10, f32 controller vs f64 plant.
//!
//! Expected values come from the triple-integrator theory (SPEC §3):
//! t_s1 = (r/2k)^{1/3}, t_s2 = 3·t_s1, t_f = 4·t_s1, peak u* = k·t_s1/b, and
//! from the thesis's table (max u*, 2 % settling).

use jcservo_testbench::closed_loop::*;

const R: f64 = 2.0;
const B: f64 = 180.5;

fn ideal_ts1(k: f64) -> f64 {
    (R / (2.0 * k)).powf(1.0 / 3.0)
}

fn run_k(k: f64) -> (Trace, Summary) {
    let mut cfg = LoopConfig::thesis(LawConfig::jctoc(k));
    cfg.duration = 4.0 * ideal_ts1(k) * 1.3 + 0.02;
    let tr = run(&cfg).expect("run");
    let s = Summary::of(&tr);
    eprintln!(
        "k={k}: {s:?} counts overshoot {}",
        s.overshoot.unwrap() / RAD_PER_COUNT
    );
    (tr, s)
}

/// Thesis Table 3-1 / Exp 3-6 figures: (k, max u*, 2 % settling).
const THESIS: [(f64, f64, Option<f64>); 4] = [
    (512.0, 0.357, Some(0.418)),
    (1024.0, 0.564, Some(0.33)),
    (2048.0, 0.9, Some(0.256)),
    (30000.0, 5.4, None),
];

#[test]
fn table_3_1_switching_times_final_time_overshoot() {
    for (k, _, _) in THESIS {
        let (tr, s) = run_k(k);
        let t1 = ideal_ts1(k);
        let five = 5.0 * TS;
        let ts1 = s.t_s1.expect("t_s1");
        let ts2 = s.t_s2.expect("t_s2");
        assert!((ts1 - t1).abs() <= five, "k={k}: t_s1 {ts1} vs ideal {t1}");
        assert!(
            (ts2 - 3.0 * t1).abs() <= five,
            "k={k}: t_s2 {ts2} vs ideal {}",
            3.0 * t1
        );
        let tf = s.t_f.expect("reaches within one count");
        assert!(
            tf <= 1.15 * 4.0 * t1,
            "k={k}: t_f {tf} vs bound {}",
            1.15 * 4.0 * t1
        );
        let os = s.overshoot.unwrap();
        assert!(
            os <= 0.0005 * R,
            "k={k}: overshoot {os} rad = {} counts",
            os / RAD_PER_COUNT
        );
        // stays: the last sample is within one count too (t_f exists ⇒ true); check state is at rest
        assert!(tr.omega.last().unwrap().abs() < 1e-3);
    }
}

#[test]
fn table_3_1_effort_settling_and_plant_jerk() {
    for (k, u_thesis, settle_thesis) in THESIS {
        let (tr, s) = run_k(k);
        let u = s.max_abs_u_star.unwrap();
        let u_ideal = k * ideal_ts1(k) / B;
        assert!(
            (u - u_ideal).abs() <= 0.02 * u_ideal,
            "k={k}: max u* {u} vs ideal {u_ideal}"
        );
        assert!(
            (u - u_thesis).abs() <= 0.02 * u_thesis,
            "k={k}: max u* {u} vs thesis {u_thesis}"
        );
        if let Some(st) = settle_thesis {
            let m = s.settling_2pct.unwrap();
            assert!(
                (m - st).abs() <= 0.05 * st,
                "k={k}: 2 % settling {m} vs thesis {st}"
            );
        }
        // Plant jerk ≤ k: the law bounds |Δz̄| ≤ k·Ts; the plant adds −a·Δθ̇/Ts
        // (a·max|θ̈| ≤ 0.0017·k·t_s1 ≪ 1e-3·k) and f32 rounding of z̄
        // (~1e-7·|z̄|/Ts ≪ 1e-3·k); 1e-3·k bounds both.
        let j = s.max_abs_jerk.unwrap();
        assert!(j <= k * 1.001, "k={k}: plant jerk {j} > k");
        // u* is continuous: |Δu*| ≤ (k·Ts + a·|Δθ̇|)/b per sample, same tolerance
        let du = tr
            .u_star
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0f64, f64::max);
        assert!(du <= k * TS * 1.001 / B, "k={k}: u* jumps by {du} V");
    }
}
