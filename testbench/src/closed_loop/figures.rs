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

/// Samples per window of [`max_abs_jerk_window`] in [`Summary`]: 16 (1.46 ms).
pub const JERK_WINDOW: usize = 16;

/// Plant jerk from window means: max over k of
/// |mean(ā[k+w..k+2w]) − mean(ā[k..k+w])| / (w·Ts), rad/s³ (`None` if the
/// run is shorter than 2w rows or decimated).
///
/// A 16-bit DAC over ±10 V quantises the acceleration to b·20/2¹⁶ =
/// 0.055 rad/s² (b = 180.5), so the per-sample jerk of a DAC-driven plant
/// has a floor of one code step per sample, 0.055/Ts = 605 rad/s³, whatever
/// k is: at k = 1024 the law ramps 1.7 codes per sample and the codes step
/// by 1 or 2. Over w samples that floor is 605/w rad/s³, so this figure
/// shows the jerk the law commands (≤ k) plus at most 605/w.
pub fn max_abs_jerk_window(tr: &Trace, w: usize) -> Option<f64> {
    let n = tr.acc.len();
    if w == 0 || n < 2 * w || tr.every > 1 {
        return None;
    }
    let mut pre = vec![0.0; n + 1];
    for (i, a) in tr.acc.iter().enumerate() {
        pre[i + 1] = pre[i] + a;
    }
    let mean = |a: usize| (pre[a + w] - pre[a]) / w as f64;
    let mut m: f64 = 0.0;
    for k in 0..=(n - 2 * w) {
        m = m.max((mean(k + w) - mean(k)).abs() / (w as f64 * tr.ts));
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
    /// max plant jerk, rad/s³ (sample to sample).
    pub max_abs_jerk: Option<f64>,
    /// max plant jerk over [`JERK_WINDOW`]-sample means, rad/s³.
    pub max_abs_jerk_w16: Option<f64>,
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
            max_abs_jerk_w16: max_abs_jerk_window(tr, JERK_WINDOW),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_acc(acc: Vec<f64>, ts: f64) -> Trace {
        let mut tr = Trace::new(ts, 1, 0.0, None);
        tr.acc = acc;
        tr
    }

    #[test]
    fn windowed_jerk_of_a_ramp_is_its_slope_and_hides_code_steps() {
        let ts = 1e-4;
        // ā ramps at 1000 rad/s³ but in steps of 0.25 rad/s² every few samples
        // (a quantised ramp): per sample the jerk is 2500, over 16 samples ≈ 1000
        let acc: Vec<f64> = (0..400)
            .map(|k| ((k as f64 * ts * 1000.0) / 0.25).floor() * 0.25)
            .collect();
        let tr = with_acc(acc, ts);
        let per_sample = max_abs_jerk(&tr).unwrap();
        assert!((per_sample - 2500.0).abs() < 1e-6, "{per_sample}");
        let w = max_abs_jerk_window(&tr, 16).unwrap();
        // the quantisation adds at most one step per window: 0.25/(16·ts) = 156
        assert!((1000.0 - 1e-6..=1000.0 + 156.3).contains(&w), "{w}");
        assert!(max_abs_jerk_window(&with_acc(vec![0.0; 20], ts), 16).is_none());
    }
}
