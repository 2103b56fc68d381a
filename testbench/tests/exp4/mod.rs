//! The relations of Exp 4-1 … 4-4 (SPEC §5, thesis Tables 4-1 … 4-4),
//! shared by the floating-loop tests (`observer_closed_loop.rs`) and the
//! co-simulation tests (`cosim_observers.rs`): the indices of one run and
//! one check per experiment, so both loops are held to the same reading.

#![allow(dead_code)] // each test file uses the part it needs

use jcservo_testbench::closed_loop::Trace;
use jcservo_testbench::indices;

/// The indices the relations read, from t ≥ 1.2 s where "steady state".
#[derive(Debug, Clone, Copy)]
pub struct Idx {
    /// ITSE of the whole run.
    pub itse: f64,
    /// ITSE from t = 1.2 s.
    pub itse_ss: f64,
    /// Chattering index at ω_CI = 500, 1000, 2000.
    pub ci: [f64; 3],
    /// max |e1| for t ≥ 1.2 s, rad.
    pub mss: f64,
    /// Steady-state e1 spectrum at 10 Hz.
    pub at10: f64,
}

/// The indices of a trace.
pub fn idx(tr: &Trace) -> Idx {
    let k0 = tr.t.iter().position(|t| *t >= 1.2).unwrap();
    let tt: Vec<f64> = tr.t[k0..].iter().map(|t| t - tr.t[k0]).collect();
    Idx {
        itse: indices::itse(&tr.t, &tr.e1),
        itse_ss: indices::itse(&tt, &tr.e1[k0..]),
        ci: indices::CI_BANDWIDTHS
            .map(|w| indices::chattering_index(&tr.t, &tr.u, w, tr.ts).unwrap()),
        mss: indices::max_ss_error(&tr.t, &tr.e1, 1.2).unwrap(),
        at10: indices::steady_state_spectrum(&tr.t, &tr.e1, tr.ts, 1.2)
            .unwrap()
            .at(10.0)
            .unwrap(),
    }
}

/// `a` and `b` within `rel` of the larger.
pub fn similar(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.max(b)
}

/// `low[i] < factor · high[i]` for every chattering bandwidth.
fn ci_below(low: &Idx, high: &Idx, factor: f64, what: &str) {
    for i in 0..3 {
        assert!(
            low.ci[i] < factor * high.ci[i],
            "{what}: CI[{i}] {} vs {factor} × {}",
            low.ci[i],
            high.ci[i]
        );
    }
}

/// Exp 4-1: IDOB 100 and T1O2 650 have a similar ITSE, T1O2 chatters less.
pub fn exp_4_1(idob: &Idx, t1o2: &Idx, what: &str) {
    assert!(
        similar(idob.itse, t1o2.itse, 0.1),
        "{what}: ITSE IDOB {} vs T1O2 {}",
        idob.itse,
        t1o2.itse
    );
    ci_below(t1o2, idob, 1.0, &format!("{what} (T1O2 vs IDOB)"));
}

/// Exp 4-2: T2O3 265 has a lower ITSE than T1O2 650 and, with a quantised
/// sensor (`chattering`), chatters less.
pub fn exp_4_2(t1o2: &Idx, t2o3: &Idx, what: &str, chattering: bool) {
    assert!(
        t2o3.itse < t1o2.itse,
        "{what}: ITSE T2O3 {} vs T1O2 {}",
        t2o3.itse,
        t1o2.itse
    );
    if chattering {
        ci_below(t2o3, t1o2, 1.0, &format!("{what} (T2O3 vs T1O2)"));
    }
}

/// Exp 4-3: IMP 45 has a lower steady-state ITSE than T1O2 650.
pub fn exp_4_3(t1o2: &Idx, imp: &Idx, what: &str) {
    assert!(
        imp.itse_ss < t1o2.itse_ss,
        "{what}: steady-state ITSE IMP {} vs T1O2 {}",
        imp.itse_ss,
        t1o2.itse_ss
    );
}

/// Exp 4-4: IMP 45 and MIMP 82 have a similar ITSE, MIMP chatters less than
/// half as much.
pub fn exp_4_4(imp: &Idx, mimp: &Idx, what: &str) {
    assert!(
        similar(imp.itse, mimp.itse, 0.1),
        "{what}: ITSE IMP {} vs MIMP {}",
        imp.itse,
        mimp.itse
    );
    ci_below(mimp, imp, 0.5, &format!("{what} (MIMP vs IMP)"));
}
