//! Ten minutes of the floating loop under the thesis's triangle
//! disturbance with the IDOB: JCTOC k = 1024 rad/s³, r = 2 rad, a move every
//! second (back and forth, period 2 s), ideal sensor, streamed
//! (`closed_loop::run_streaming`, nothing stored: ≈ 6.6 M samples).
//!
//! ```text
//!   window n = [n, n+1) s:  |← move ≈ 0.4 s →|      held part      |
//!                           n              n + 0.5  max |e1| here  n + 1
//! ```
//!
//! What must not drift over the run: the held error's mean over the last
//! minute's windows stays within 10 % of the first minute's (the loop's
//! state, the observer's estimate and the front end's frame come back to
//! the same regime after hundreds of moves); every window's figure is
//! finite; |d̂| ≤ 1 V (the triangle spans −0.4..0 V, so d̂ beyond 1 V would
//! be a runaway) and |u| ≤ 5.5 V (the driver limit) throughout; the DSP
//! output's fault never latches.

use jcservo_dsp::dob::DobSpec;
use jcservo_testbench::closed_loop::*;
use jcservo_testbench::disturbance::Disturbance;
use jcservo_testbench::reference::RefKind;

const MINUTES: f64 = 10.0;
const WINDOW: f64 = 1.0;

#[test]
fn ten_minutes_of_moves_under_the_triangle_do_not_drift() {
    let mut c = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    c.observer = Some("idob:100".parse::<DobSpec>().unwrap());
    c.disturbance = Disturbance::thesis_triangle();
    c.reference = RefKind::BackForth {
        period: 2.0,
        dwell: 0.0,
    };
    c.duration = MINUTES * 60.0;
    let windows = (c.duration / WINDOW).round() as usize;

    let mut held = vec![0.0f64; windows];
    let (mut d_hat_max, mut u_max, mut faults, mut rows) = (0.0f64, 0.0f64, 0u64, 0u64);
    let started = std::time::Instant::now();
    run_streaming(&c, &mut |w: &Row| {
        rows += 1;
        let n = ((w.t / WINDOW).floor() as usize).min(windows - 1);
        if w.t - n as f64 * WINDOW >= 0.5 * WINDOW {
            let e = (w.r - w.theta).abs();
            // NaN-propagating max: a non-finite error poisons the window
            held[n] = if e.is_nan() { f64::NAN } else { held[n].max(e) };
        }
        d_hat_max = d_hat_max.max(w.d_hat.abs());
        u_max = u_max.max(w.u.abs());
        faults += u64::from(w.fault != 0.0);
    })
    .unwrap();
    let elapsed = started.elapsed();

    let counts = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64 / RAD_PER_COUNT;
    let first = counts(&held[..60]);
    let last = counts(&held[windows - 60..]);
    let worst = held.iter().fold(0.0f64, |m, &e| m.max(e)) / RAD_PER_COUNT;
    println!(
        "{rows} samples in {elapsed:.2?}; held max |e1|: first minute mean {first:.3} count, \
         last minute {last:.3} count, worst window {worst:.3} count; max |d̂| {d_hat_max:.4} V, \
         max |u| {u_max:.4} V"
    );
    assert_eq!(rows, (c.duration / c.ts).round() as u64);
    for (n, e) in held.iter().enumerate() {
        assert!(e.is_finite() && *e > 0.0, "window {n}: held max |e1| {e}");
    }
    assert!(
        (last - first).abs() <= 0.1 * first,
        "held error drifted: first minute {first} count, last {last} count"
    );
    assert!(d_hat_max <= 1.0, "max |d̂| {d_hat_max} V");
    assert!(u_max <= 5.5, "max |u| {u_max} V");
    assert_eq!(faults, 0, "output fault latched in {faults} samples");
}
