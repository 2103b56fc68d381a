//! The figures of one step response, as `summary.json` reports them.
//!
//! ```text
//!  Trace ──► Summary::of (motion figures) ─┐
//!        ──► indices (ITSE, ITAE, CI, ss) ─┴─► Figures ──► summary.json
//! ```
//!
//! # Rules
//! * SI units throughout (s, rad, V, rad/s³).
//! * A figure that does not exist for the run is `None` (`null` in JSON):
//!   no jerk reversal (PD), no sample after [`indices::STEADY_STATE_FROM`],
//!   never settled, fewer than two samples, or any non-finite result.
//!   No number is ever made up.

use jcservo_testbench::closed_loop::{Summary, Trace};
use jcservo_testbench::indices;
use serde::Serialize;

/// What `summary.json` reports (SI units; `None` → `null`): the motion
/// figures of [`Summary`] (t_s1, t_s2, t_f, settling_2pct, max_abs_u_star,
/// overshoot, max_abs_jerk) flattened beside the indices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Figures {
    /// Motion figures.
    #[serde(flatten)]
    pub motion: Summary,
    /// ∫ t·e1² dt, rad²·s².
    pub itse: Option<f64>,
    /// ∫ t·|e1| dt, rad·s².
    pub itae: Option<f64>,
    /// Chattering index of the applied u at ω_CI = 500 rad/s, V.
    pub ci_500: Option<f64>,
    /// … at 1000 rad/s, V.
    pub ci_1000: Option<f64>,
    /// … at 2000 rad/s, V.
    pub ci_2000: Option<f64>,
    /// max |e1| for t ≥ 1.2 s, rad.
    pub max_ss_error: Option<f64>,
}

fn finite(v: Option<f64>) -> Option<f64> {
    v.filter(|x| x.is_finite())
}

/// Computes every figure of a trace; a non-finite figure becomes `None`.
pub(crate) fn figures(tr: &Trace) -> Figures {
    let s = Summary::of(tr);
    let nonempty = tr.len() >= 2;
    let ci = |w: f64| finite(indices::chattering_index(&tr.t, &tr.u, w, tr.ts));
    Figures {
        motion: Summary {
            t_s1: finite(s.t_s1),
            t_s2: finite(s.t_s2),
            t_f: finite(s.t_f),
            settling_2pct: finite(s.settling_2pct),
            max_abs_u_star: finite(s.max_abs_u_star),
            overshoot: finite(s.overshoot),
            max_abs_jerk: finite(s.max_abs_jerk),
            max_abs_jerk_w16: finite(s.max_abs_jerk_w16),
        },
        itse: finite(nonempty.then(|| indices::itse(&tr.t, &tr.e1))),
        itae: finite(nonempty.then(|| indices::itae(&tr.t, &tr.e1))),
        ci_500: ci(500.0),
        ci_1000: ci(1000.0),
        ci_2000: ci(2000.0),
        max_ss_error: finite(indices::max_ss_error(
            &tr.t,
            &tr.e1,
            indices::STEADY_STATE_FROM,
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run that sits at a constant error `e` for 0 ≤ t ≤ 2 s.
    fn flat_error(e: f64) -> Trace {
        let ts = 1e-3;
        let n = 2001;
        let z = vec![0.0; n];
        Trace {
            ts,
            theta0: 0.0,
            every: 1,
            first_move_end: None,
            t: (0..n).map(|k| k as f64 * ts).collect(),
            r: vec![1.0; n],
            theta: vec![1.0 - e; n],
            e1: vec![e; n],
            omega: z.clone(),
            acc: z.clone(),
            e2: z.clone(),
            e3: z.clone(),
            u_star: z.clone(),
            u: z.clone(),
            d: z.clone(),
            d_hat: z.clone(),
            rho: z.clone(),
            nu: z.clone(),
            z: z.clone(),
            big_e1: z.clone(),
            big_e2: z.clone(),
            s: z.clone(),
            mode: z.clone(),
            fault: z,
        }
    }

    #[test]
    fn indices_match_their_closed_forms() {
        // e1 ≡ e on [0, 2]: ∫ t e² dt = 2 e², ∫ t |e| dt = 2 |e|, and the
        // largest |e1| after 1.2 s is |e| (the trapezoid rule is exact here).
        let e = -0.003;
        let f = figures(&flat_error(e));
        let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(close(f.itse, 2.0 * e * e), "{:?}", f.itse);
        assert!(close(f.itae, 2.0 * e.abs()), "{:?}", f.itae);
        assert!(close(f.max_ss_error, e.abs()), "{:?}", f.max_ss_error);
        // the motion never reverses its jerk: no t_s1, t_s2
        assert_eq!((f.motion.t_s1, f.motion.t_s2), (None, None));
    }

    #[test]
    fn missing_or_non_finite_figures_are_none() {
        let f = figures(&Trace::default());
        assert_eq!((f.itse, f.itae, f.max_ss_error), (None, None, None));
        let mut tr = flat_error(0.01);
        tr.e1[1500] = f64::NAN;
        let f = figures(&tr);
        assert_eq!((f.itse, f.itae), (None, None));
        // serialised, a missing figure is null
        let v = serde_json::to_value(f).unwrap();
        assert!(v["itse"].is_null() && v["t_s1"].is_null(), "{v}");
    }
}
