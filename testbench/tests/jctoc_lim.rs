//! The bounded JCTOC on the floating loop: time-optimal under
//! jerk k, acceleration A and velocity V, against the closed-form 7-segment
//! rest-to-rest duration computed here from the profile (not from the law).
//!
//! Grid: k ∈ {30 000, 10⁵, 10⁶} rad/s³ × r ∈ {2, 20, 200} rad, the drive's
//! default A = 0.65·b·5.5 V and V = 190 rad/s, nominal plant, ideal sensor.

use jcservo_dsp::dob::DobSpec;
use jcservo_testbench::closed_loop::*;

const KS: [f64; 3] = [30_000.0, 1e5, 1e6];
const RS: [f64; 3] = [2.0, 20.0, 200.0];

/// Duration of the symmetric jerk-limited ramp from rest to velocity v
/// (first half of a 7-segment profile) and the distance it covers.
fn ramp(v: f64, k: f64, a: f64) -> (f64, f64) {
    let t = if v >= a * a / k {
        v / a + a / k // +k for a/k, hold a, −k for a/k
    } else {
        2.0 * (v / k).sqrt() // +k, −k: triangle in acceleration
    };
    (t, v * t / 2.0) // symmetric: mean velocity v/2
}

/// The time-optimal rest-to-rest duration under k, A, V (Ruckig's
/// 7-segment profile): cruise at V if two ramps fit, else the peak velocity
/// v with two ramps covering r exactly (bisection; distance grows with v).
fn seven_segment_time(r: f64, k: f64, a: f64, v: f64) -> f64 {
    let (ta, da) = ramp(v, k, a);
    if 2.0 * da <= r {
        return 2.0 * ta + (r - 2.0 * da) / v;
    }
    let (mut lo, mut hi) = (0.0, v);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if 2.0 * ramp(mid, k, a).1 < r {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    2.0 * ramp(0.5 * (lo + hi), k, a).0
}

fn bounds() -> (f64, f64) {
    match LawConfig::jctoc_lim(1.0) {
        LawConfig::JctocLim { amax, vmax, .. } => (amax, vmax),
        _ => unreachable!(),
    }
}

fn config(k: f64, r: f64, t_opt: f64) -> LoopConfig {
    let mut cfg = LoopConfig::thesis(LawConfig::jctoc_lim(k));
    cfg.r = r;
    cfg.duration = 1.2 * t_opt + 0.05;
    cfg
}

/// Table 3-1 (k = 512, 1024, 2048; r = 2): the move never reaches A or V,
/// and the bounded law's run is the JCTOC's, sample for sample, so every
/// figure of testbench/tests/jctoc_table_3_1.rs is the same.  At k = 30 000
/// the JCTOC needs 966 rad/s² (5.35 V), the bounded law holds it at A.
#[test]
fn table_3_1_unsaturated_is_the_jctoc_exactly() {
    let (amax, _) = bounds();
    for k in [512.0, 1024.0, 2048.0, 30_000.0] {
        let mut a = LoopConfig::thesis(LawConfig::jctoc(k));
        a.duration = 4.0 * (2.0 / (2.0 * k)).cbrt() * 1.3 + 0.02;
        let mut b = a.clone();
        b.law = LawConfig::jctoc_lim(k);
        let (ta, tb) = (run(&a).unwrap(), run(&b).unwrap());
        let peak = |t: &Trace| t.acc.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if k < 10_000.0 {
            assert_eq!(ta.u_star, tb.u_star, "k={k}: u* differs");
            assert_eq!(ta.theta, tb.theta, "k={k}: theta differs");
            assert_eq!(ta.nu, tb.nu, "k={k}: nu differs");
            assert_eq!(Summary::of(&ta), Summary::of(&tb), "k={k}");
        } else {
            // k·t_s1 = k^{2/3}·(r/2)^{1/3} (SPEC §3)
            let want = k.powf(2.0 / 3.0);
            assert!((peak(&ta) - want).abs() < 0.02 * want, "{}", peak(&ta));
            assert!(peak(&tb) <= amax * 1.001, "{}", peak(&tb));
        }
    }
}

/// The law's default V is the core's configured `max_speed_rad_s` less 5 %.
#[test]
fn default_velocity_is_the_cores_max_speed_less_the_margin() {
    let core = jcservo_model::config::CoreConfig::default().max_speed_rad_s;
    assert_eq!(jcservo_dsp::jctoc_lim::CORE_MAX_SPEED_RAD_S as f64, core);
    assert!((bounds().1 - 0.95 * core).abs() < 1e-4);
}

#[test]
fn seven_segment_reference_matches_the_jctoc_closed_form() {
    // unbounded A and V: 4·(r/2k)^{1/3} (SPEC §3)
    for (r, k) in [(2.0f64, 1024.0f64), (20.0, 1e5)] {
        let want = 4.0 * (r / (2.0 * k)).cbrt();
        let got = seven_segment_time(r, k, 1e9, 1e9);
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
    }
    // A-held, V-held: T = r/V + V/A + A/k (sum of the segments)
    let (r, k, a, v) = (200.0, 1e5, 700.0, 190.0);
    assert!((seven_segment_time(r, k, a, v) - (r / v + v / a + a / k)).abs() < 1e-12);
}

#[test]
fn grid_time_optimal_within_bounds_no_overshoot() {
    let (amax, vmax) = bounds();
    let mut table = String::from("   k        r    t_opt (s)   t_f (s)   ratio  overshoot(counts) max|u| max|acc| max|vel| max jerk/k\n");
    let mut fails = Vec::new();
    for k in KS {
        for r in RS {
            let t_opt = seven_segment_time(r, k, amax, vmax);
            let tr = run(&config(k, r, t_opt)).expect("run");
            let s = Summary::of(&tr);
            let tf = s.t_f.unwrap_or(f64::INFINITY);
            let os = s.overshoot.unwrap_or(0.0) / RAD_PER_COUNT;
            let u = max_abs_u(&tr).unwrap();
            let acc = tr.acc.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let vel = tr.omega.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let jerk = s.max_abs_jerk.unwrap();
            table += &format!(
                "{k:>8} {r:>5} {t_opt:>10.5} {tf:>10.5} {:>7.4} {os:>8.2} {u:>8.4} {acc:>8.2} {vel:>8.3} {:>8.5}\n",
                tf / t_opt,
                jerk / k
            );
            if tf > 1.05 * t_opt {
                fails.push(format!("k={k} r={r}: t_f {tf} > 1.05 x {t_opt}"));
            }
            if os > 1.0 {
                fails.push(format!("k={k} r={r}: overshoot {os} counts"));
            }
            if u > 5.5 {
                fails.push(format!("k={k} r={r}: |u| {u} V"));
            }
            if acc > amax * 1.001 {
                fails.push(format!("k={k} r={r}: |acc| {acc} > A {amax}"));
            }
            if vel > vmax * 1.0001 {
                fails.push(format!("k={k} r={r}: |vel| {vel} > V {vmax}"));
            }
            if jerk > k * 1.001 {
                fails.push(format!("k={k} r={r}: jerk {jerk} > k"));
            }
        }
    }
    eprintln!("{table}");
    assert!(fails.is_empty(), "{fails:#?}\n{table}");
}

/// ±20 % plant gain with the IDOB (ωn = 100 rad/s): in every cell of the
/// grid, overshoot ≤ 5 counts and no limit cycle.  The closed loop turns
/// on the plant-gain estimate for the bounded law with an observer
/// ([`jcservo_dsp::jctoc_lim::gain`]).  Before it, with the observer alone:
/// k = 30 000 34–60 counts (1736 at r = 2 with the weaker plant), k = 10⁵
/// with the stronger plant 8.5–8.7; measured with it: ≤ 0.01 count.
#[test]
fn gain_mismatch_with_idob_no_overshoot_no_limit_cycle() {
    let (amax, vmax) = bounds();
    let mut fails = Vec::new();
    for k in KS {
        for r in RS {
            for gain in [0.8, 1.2] {
                let t_opt = seven_segment_time(r, k, amax, vmax);
                let mut cfg = config(k, r, t_opt);
                cfg.plant.b = cfg.model_b * gain;
                cfg.observer = Some(DobSpec::Idob { wn: 100.0 });
                cfg.duration = 1.3 * t_opt + 0.3;
                let tr = run(&cfg).expect("run");
                let s = Summary::of(&tr);
                let os = s.overshoot.unwrap_or(0.0) / RAD_PER_COUNT;
                // no limit cycle: over the last 0.1 s the error stays within
                // 1 count and the velocity within 0.05 rad/s
                let n = (0.1 / TS) as usize;
                let tail = tr.e1.len() - n;
                let e1 = tr.e1[tail..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let w = tr.omega[tail..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
                eprintln!(
                    "k={k} r={r} gain={gain}: overshoot {os:.2} counts, tail |e1| {:.3} counts, \
                     |w| {w:.4} rad/s, t_f {:?}",
                    e1 / RAD_PER_COUNT,
                    s.t_f
                );
                if e1 > RAD_PER_COUNT || w > 0.05 {
                    fails.push(format!(
                        "k={k} r={r} gain={gain}: limit cycle e1 {e1} w {w}"
                    ));
                }
                if os > 5.0 {
                    fails.push(format!("k={k} r={r} gain={gain}: overshoot {os} counts"));
                }
            }
        }
    }
    assert!(fails.is_empty(), "{fails:#?}");
}
