//! The observer refuses what it cannot run, with messages that name the
//! parameter (SPEC §4).

use jcservo_dsp::dob::{Dob, DobError, DobSpec};
use proptest::prelude::*;

const TS: f32 = 8192.0 / 90.0e6;
const A: f32 = 0.001642;
const B: f32 = 180.5;

fn err(spec: &DobSpec) -> String {
    Dob::new(spec, A, B, TS).unwrap_err().to_string()
}

fn general(num: &[f32], den: &[f32]) -> DobSpec {
    let mut n = [0.0f32; 5];
    let mut d = [0.0f32; 5];
    n[..num.len()].copy_from_slice(num);
    d[..den.len()].copy_from_slice(den);
    DobSpec::General { num: n, den: d }
}

#[test]
fn nonpositive_or_nonfinite_frequencies_are_named() {
    for wn in [0.0, -5.0, f32::NAN, f32::INFINITY] {
        let e = err(&DobSpec::T1o2 { wn });
        assert!(
            e.contains("wn (observer bandwidth) must be finite and > 0"),
            "{e}"
        );
    }
    let e = err(&DobSpec::Imp { wn: 45.0, w: -1.0 });
    assert!(
        e.contains("w (internal-model frequency) must be finite and > 0"),
        "{e}"
    );
}

#[test]
fn internal_model_at_or_above_nyquist_is_refused() {
    let nyq = std::f32::consts::PI / TS;
    for w in [nyq, 2.0 * nyq] {
        let e = err(&DobSpec::Mimp { wn: 82.0, w });
        assert!(e.contains("below the Nyquist frequency"), "{e}");
    }
    // Below Nyquist the range check passes; a 45 rad/s observer still cannot
    // hold a model at half the Nyquist frequency (half a sample of delay is
    // 45 degrees there), which the sampled-loop check catches ...
    assert_eq!(
        Dob::new(
            &DobSpec::Imp {
                wn: 45.0,
                w: 0.5 * nyq
            },
            A,
            B,
            TS
        )
        .unwrap_err(),
        DobError::DiscreteUnstable
    );
    // ... while a model at 2000 rad/s is fine.
    assert!(Dob::new(
        &DobSpec::Imp {
            wn: 45.0,
            w: 2000.0
        },
        A,
        B,
        TS
    )
    .is_ok());
}

#[test]
fn bad_model_and_sample_period_are_named() {
    let s = DobSpec::Idob { wn: 100.0 };
    let e = Dob::new(&s, A, B, 0.0).unwrap_err().to_string();
    assert!(
        e.contains("Ts (sample period) must be finite and > 0"),
        "{e}"
    );
    let e = Dob::new(&s, A, -1.0, TS).unwrap_err().to_string();
    assert!(e.contains("b (model gain)"), "{e}");
    let e = Dob::new(&s, f32::NAN, B, TS).unwrap_err().to_string();
    assert!(e.contains("a (model pole) must be finite"), "{e}");
}

#[test]
fn improper_compensator_is_refused() {
    // C = (s² + 1)/(s + 1)
    let e = Dob::new(&general(&[1.0, 0.0, 1.0], &[1.0, 1.0]), A, B, TS).unwrap_err();
    assert_eq!(
        e,
        DobError::Improper {
            deg_num: 2,
            deg_den: 1
        }
    );
    assert!(e.to_string().contains("must be proper"));
}

#[test]
fn nan_coefficient_is_refused_with_its_power() {
    let e = err(&general(&[1.0, f32::NAN], &[1.0, 1.0]));
    assert!(
        e.contains("numerator B(s) coefficient of s^1 must be finite"),
        "{e}"
    );
    let e = err(&general(&[1.0], &[f32::INFINITY]));
    assert!(e.contains("denominator D(s) coefficient of s^0"), "{e}");
}

#[test]
fn zero_denominator_and_non_hurwitz_are_refused() {
    assert_eq!(
        Dob::new(&general(&[1.0], &[0.0]), A, B, TS).unwrap_err(),
        DobError::ZeroDenominator
    );
    // C = −50: s·D + B = s − 50, root at +50
    let e = Dob::new(&general(&[-50.0], &[1.0]), A, B, TS).unwrap_err();
    assert_eq!(e, DobError::NotHurwitz);
    assert!(e.to_string().contains("not Hurwitz"));
    // C = ω²... s·(s²+1)+0: C = 0 → s·D has a root at 0
    assert_eq!(
        Dob::new(&general(&[0.0], &[1.0]), A, B, TS).unwrap_err(),
        DobError::NotHurwitz
    );
}

#[test]
fn an_observer_too_fast_for_the_sample_rate_is_refused() {
    // IDOB discrete loop: w_k+1 = (1 − ωn·Ts)·w_k, unstable for ωn·Ts > 2.
    let fast = 2.2 / TS;
    let e = Dob::new(&DobSpec::Idob { wn: fast }, A, B, TS).unwrap_err();
    assert_eq!(e, DobError::DiscreteUnstable);
    assert!(e.to_string().contains("unstable when sampled"));
    assert!(Dob::new(&DobSpec::Idob { wn: 1.8 / TS }, A, B, TS).is_ok());
}

#[test]
fn parse_rejects_bad_text_naming_the_part() {
    let e = "mimp:82:2Opi".parse::<DobSpec>().unwrap_err().to_string();
    assert!(e.contains("w = `2Opi`"), "{e}");
    let e = "t2o3".parse::<DobSpec>().unwrap_err().to_string();
    assert!(e.contains("NAME:WN"), "{e}");
    let e = "general:1,2,3,4,5,6:1"
        .parse::<DobSpec>()
        .unwrap_err()
        .to_string();
    assert!(e.contains("at most 5 coefficients"), "{e}");
    let spec: DobSpec = "MIMP:82:20pi".parse().unwrap();
    assert_eq!(
        spec,
        DobSpec::Mimp {
            wn: 82.0,
            w: 20.0 * std::f32::consts::PI
        }
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// C = (b1·s + b0)/(s + d0): s·D + B = s² + (d0 + b1)·s + b0 is
    /// Hurwitz iff b0 > 0 and d0 + b1 > 0 (second-order rule).
    #[test]
    fn first_order_compensators_accepted_iff_hurwitz(
        b0 in -2.0e4f32..2.0e4, b1 in -300.0f32..300.0, d0 in -300.0f32..300.0,
    ) {
        let hurwitz = b0 > 0.0 && d0 + b1 > 0.0;
        // keep well away from the boundary and from the sampling limit
        prop_assume!(b0.abs() > 10.0 && (d0 + b1).abs() > 1.0);
        let r = Dob::new(&general(&[b0, b1], &[d0, 1.0]), A, B, TS);
        if hurwitz {
            prop_assert!(r.is_ok(), "{:?}", r.err());
        } else {
            prop_assert_eq!(r.unwrap_err(), DobError::NotHurwitz);
        }
    }

    /// Display then parse gives the same spec back.
    #[test]
    fn display_parses_back(wn in 1.0f32..5000.0, m in 1u32..100) {
        let w = m as f32 * std::f32::consts::PI;
        for s in [DobSpec::T2o3 { wn }, DobSpec::Imp { wn, w }, DobSpec::Mimp { wn, w: wn }] {
            let back: DobSpec = s.to_string().parse().unwrap();
            prop_assert_eq!(back, s);
        }
    }
}
