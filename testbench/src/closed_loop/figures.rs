//! The motion figures of a run (see the definitions in [`super`]).
//!
//! For a repeating reference they describe the first move
//! ([`Trace::first_move`]).

use serde::Serialize;

use super::{Trace, RAD_PER_COUNT};

/// Times of the sign reversals of the commanded jerk ν (see module docs).
pub fn jerk_reversals(tr: &Trace) -> Vec<f64> {
    let mut out = Vec::new();
    let mut prev: f64 = 0.0; // sign held
    let mut kmax: f64 = 0.0;
    for &v in &tr.nu {
        kmax = kmax.max(v.abs());
    }
    if kmax == 0.0 {
        return out;
    }
    for (j, &v) in tr.nu.iter().enumerate() {
        if v == 0.0 {
            continue;
        }
        let sg = v.signum();
        if prev != 0.0 && sg != prev {
            // this sample spent fraction f with the old sign
            let f = ((1.0 + v / (prev * kmax)) / 2.0).clamp(0.0, 1.0);
            // if the previous sample was the partial one, it already did the switch
            let (jj, ff) =
                if j > 0 && tr.nu[j - 1].abs() < 0.999 * kmax && tr.nu[j - 1].signum() == prev {
                    let fp = ((1.0 + tr.nu[j - 1] / (prev * kmax)) / 2.0).clamp(0.0, 1.0);
                    (j - 1, fp)
                } else {
                    (j, f)
                };
            out.push(tr.t[jj] + ff * tr.ts);
        }
        prev = sg;
    }
    out
}

/// First reversal of the commanded jerk sign, s.
pub fn t_s1(tr: &Trace) -> Option<f64> {
    jerk_reversals(tr).first().copied()
}

/// Second reversal of the commanded jerk sign, s.
pub fn t_s2(tr: &Trace) -> Option<f64> {
    jerk_reversals(tr).get(1).copied()
}

/// First time from which |e1| ≤ band for the rest of the run.
pub fn stays_within(tr: &Trace, band: f64) -> Option<f64> {
    let n = tr.len();
    if n == 0 || tr.e1[n - 1].abs() > band {
        return None;
    }
    match tr.e1.iter().rposition(|e| e.abs() > band) {
        None => Some(tr.t[0]),
        Some(i) => Some(tr.t[i + 1]),
    }
}

/// t_f: from when |e1| stays within one encoder count, s.
pub fn t_f(tr: &Trace) -> Option<f64> {
    stays_within(tr, RAD_PER_COUNT)
}

/// 2 % settling time of the step, s.
pub fn settling_2pct(tr: &Trace) -> Option<f64> {
    let step = (tr.target() - tr.theta0).abs();
    if step == 0.0 {
        return None;
    }
    stays_within(tr, 0.02 * step)
}

/// Overshoot past the target, rad (≥ 0).
pub fn overshoot(tr: &Trace) -> Option<f64> {
    if tr.is_empty() {
        return None;
    }
    let dir = (tr.target() - tr.theta0).signum();
    if dir == 0.0 {
        return None;
    }
    let m = tr
        .theta
        .iter()
        .zip(&tr.r)
        .map(|(th, r)| (th - r) * dir)
        .fold(f64::NEG_INFINITY, f64::max);
    Some(m.max(0.0))
}

/// max |u*|, V.
pub fn max_abs_u_star(tr: &Trace) -> Option<f64> {
    tr.u_star.iter().map(|v| v.abs()).reduce(f64::max)
}

/// max |u| applied, V.
pub fn max_abs_u(tr: &Trace) -> Option<f64> {
    tr.u.iter().map(|v| v.abs()).reduce(f64::max)
}

/// Plant jerk: max over k of |ā_{k+1} − ā_k|/Ts, rad/s³.  The first row's
/// acceleration is compared with the plant's initial rest acceleration
/// (0 for a plant starting at rest with no input), so a jump at t = 0 counts.
pub fn max_abs_jerk(tr: &Trace) -> Option<f64> {
    if tr.acc.is_empty() || tr.every > 1 {
        return None;
    }
    let mut prev = 0.0;
    let mut m: f64 = 0.0;
    for &a in &tr.acc {
        m = m.max((a - prev).abs() / tr.ts);
        prev = a;
    }
    Some(m)
}

/// The figures of a run, SI units, `None` where a figure does not exist.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// First reversal of the commanded jerk, s.
    pub t_s1: Option<f64>,
    /// Second reversal of the commanded jerk, s.
    pub t_s2: Option<f64>,
    /// From when |e1| stays within one encoder count, s.
    pub t_f: Option<f64>,
    /// 2 % settling time, s.
    pub settling_2pct: Option<f64>,
    /// max |u*|, V.
    pub max_abs_u_star: Option<f64>,
    /// Overshoot, rad (≥ 0).
    pub overshoot: Option<f64>,
    /// max plant jerk, rad/s³.
    pub max_abs_jerk: Option<f64>,
}

impl Summary {
    /// Compute every figure (of the first move for a repeating reference).
    pub fn of(tr: &Trace) -> Self {
        let first;
        let tr = if tr.first_move_end.is_some() {
            first = tr.first_move();
            &first
        } else {
            tr
        };
        Self {
            t_s1: t_s1(tr),
            t_s2: t_s2(tr),
            t_f: t_f(tr),
            settling_2pct: settling_2pct(tr),
            max_abs_u_star: max_abs_u_star(tr),
            overshoot: overshoot(tr),
            max_abs_jerk: max_abs_jerk(tr),
        }
    }
}
