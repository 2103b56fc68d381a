//! Exp 3-1 … 3-4 (thesis §3.4): the JCTOC against PD by pole placement, of
//! the same settling time and of the same maximum nominal effort; both with
//! the IDOB K = 100, as the thesis says. The PD settling times the thesis
//! gives are hardware figures: a critically damped PD on the model settles
//! at 5.834/ω_pd (closed form), 6–14 % faster, so those numbers differ.

use super::*;

/// 3-1 … 3-4: the JCTOC against PDs of the same settling and the same effort.
struct PdCase {
    id: &'static str,
    title: &'static str,
    k: f64,
    r: f64,
    jctoc_dur: f64,
    /// (run name, ω_pd, duration, what)
    pds: Vec<(&'static str, f64, f64, &'static str)>,
}

fn exp_pd(c: PdCase) -> Experiment {
    let mut setup = common_setup();
    setup.push(format!(
        "r = {} rad: JCTOC k = {} against PD by pole placement (Kp = ω²/b, Kd = (2ω − a)/b); \
         both with IDOB K = 100 (§3.4)",
        c.r, c.k
    ));
    let mut runs = vec![run(
        "jctoc",
        format!("JCTOC k = {}", c.k),
        jctoc(c.k, c.r, c.jctoc_dur, Some(IDOB)),
    )];
    for (name, w, dur, what) in &c.pds {
        runs.push(run(
            name,
            format!("PD ω_pd = {w} ({what})"),
            pd(*w, c.r, *dur),
        ));
    }
    Experiment {
        id: c.id,
        title: c.title,
        setup,
        runs,
        numbers: Vec::new(),
        relations: Vec::new(),
        plots: vec![Plot::Response],
        vcd_at: ideal_ts1(c.r, c.k),
    }
}

pub(super) fn exp_3_1() -> Experiment {
    let mut e = exp_pd(PdCase {
        id: "3-1",
        title: "PD of the same settling time, ω_pd = 18.5",
        k: 1024.0,
        r: 2.0,
        jctoc_dur: 0.6,
        pds: vec![("pd18.5", 18.5, 1.0, "same settling")],
    });
    let (j, p) = ("jctoc", "pd18.5");
    let src = "Exp 3-1 text";
    e.numbers = vec![
        num(
            "JCTOC 2 % settling",
            m(j, Q::Settling2pct),
            0.33,
            src,
            Tol::Rel(0.05),
        ),
        num(
            "JCTOC max u*",
            m(j, Q::MaxUStar),
            0.564,
            src,
            Tol::Rel(0.02),
        ),
        num(
            "PD 2 % settling",
            m(p, Q::Settling2pct),
            0.33,
            src,
            Tol::Rel(0.05),
        ),
        num("PD max u*", m(p, Q::MaxUStar), 3.79, src, Tol::Rel(0.01)),
    ];
    e.relations = vec![
        rel(
            "same",
            "same settling: PD 18.5 within 7 % of the JCTOC's",
            Check::Similar {
                a: m(p, Q::Settling2pct),
                b: m(j, Q::Settling2pct),
                rel: 0.07,
            },
        ),
        rel(
            "effort",
            "the PD needs over 5× the JCTOC's max u*",
            Check::Less {
                a: m(j, Q::MaxUStar),
                b: m(p, Q::MaxUStar),
                factor: 0.2,
            },
        ),
        rel(
            "nosat",
            "the PD does not saturate (max |u| < 5.5 V)",
            Check::AbsBelow {
                a: m(p, Q::MaxU),
                value: 5.499,
            },
        ),
    ];
    e
}

pub(super) fn exp_3_2() -> Experiment {
    let mut e = exp_pd(PdCase {
        id: "3-2",
        title: "PD of the same maximum effort, ω_pd = 7.13",
        k: 1024.0,
        r: 2.0,
        jctoc_dur: 0.6,
        pds: vec![("pd7.13", 7.13, 2.0, "same effort")],
    });
    let (j, p) = ("jctoc", "pd7.13");
    let src = "Exp 3-2 text";
    e.numbers = vec![
        num(
            "JCTOC 2 % settling",
            m(j, Q::Settling2pct),
            0.33,
            src,
            Tol::Rel(0.05),
        ),
        num("PD max u*", m(p, Q::MaxUStar), 0.564, src, Tol::Rel(0.05)),
        because(
            num(
                "PD 2 % settling",
                m(p, Q::Settling2pct),
                0.93,
                src,
                Tol::Rel(0.05),
            ),
            HW_PD,
        ),
    ];
    e.relations = vec![
        rel(
            "same",
            "same effort: PD 7.13's max u* within 5 % of the JCTOC's",
            Check::Similar {
                a: m(p, Q::MaxUStar),
                b: m(j, Q::MaxUStar),
                rel: 0.05,
            },
        ),
        rel(
            "slower",
            "the PD settles over 2× later than the JCTOC",
            Check::Less {
                a: m(j, Q::Settling2pct),
                b: m(p, Q::Settling2pct),
                factor: 0.5,
            },
        ),
        rel(
            "closed",
            "the PD settles at 5.834/ω_pd = 0.818 s (±2 %, critically damped)",
            Check::Near {
                a: m(p, Q::Settling2pct),
                target: 5.834 / 7.13,
                rel: 0.02,
            },
        ),
    ];
    e
}

pub(super) fn exp_3_3() -> Experiment {
    let mut e = exp_pd(PdCase {
        id: "3-3",
        title: "r = 4: PD ω_pd = 16 (same settling) and 5.67 (same effort)",
        k: 1024.0,
        r: 4.0,
        jctoc_dur: 0.8,
        pds: vec![
            ("pd16", 16.0, 1.0, "same settling"),
            ("pd5.67", 5.67, 2.5, "same effort"),
        ],
    });
    let (j, p, q) = ("jctoc", "pd16", "pd5.67");
    let src = "Exp 3-3 text";
    e.numbers = vec![
        num(
            "JCTOC 2 % settling",
            m(j, Q::Settling2pct),
            0.43,
            src,
            Tol::Rel(0.05),
        ),
        num(
            "JCTOC max u*",
            m(j, Q::MaxUStar),
            0.711,
            src,
            Tol::Rel(0.02),
        ),
        because(
            num(
                "PD 16 2 % settling",
                m(p, Q::Settling2pct),
                0.43,
                src,
                Tol::Rel(0.07),
            ),
            "PD 16 saturates and still settles before the JCTOC on the model",
        ),
        num(
            "PD 16 max |u| (saturated)",
            m(p, Q::MaxU),
            5.5,
            src,
            Tol::Abs(DAC_LSB),
        ),
        num(
            "PD 5.67 max u*",
            m(q, Q::MaxUStar),
            0.711,
            src,
            Tol::Rel(0.05),
        ),
        because(
            num(
                "PD 5.67 2 % settling",
                m(q, Q::Settling2pct),
                1.4,
                src,
                Tol::Rel(0.05),
            ),
            HW_PD,
        ),
    ];
    e.relations = vec![
        rel(
            "sat",
            "PD 16 saturates: max u* > 5.5 V",
            Check::Above {
                a: m(p, Q::MaxUStar),
                value: 5.5,
            },
        ),
        rel(
            "clamp",
            "… and the applied u is clamped at 5.5 V (within one DAC LSB)",
            Check::NearAbs {
                a: m(p, Q::MaxU),
                target: 5.5,
                abs: DAC_LSB,
            },
        ),
        differs(
            rel(
                "same",
                "same settling: PD 16 within 7 % of the JCTOC",
                Check::Similar {
                    a: m(p, Q::Settling2pct),
                    b: m(j, Q::Settling2pct),
                    rel: 0.07,
                },
            ),
            Some("PD 16 settles before the JCTOC on the model (thesis: both 0.43 s on hardware)"),
            Some("PD 16 settles before the JCTOC on the model (thesis: both 0.43 s on hardware)"),
        ),
        rel(
            "effort",
            "same effort: PD 5.67's max u* within 5 % of the JCTOC's",
            Check::Similar {
                a: m(q, Q::MaxUStar),
                b: m(j, Q::MaxUStar),
                rel: 0.05,
            },
        ),
        rel(
            "slower",
            "PD 5.67 settles over 2× later than the JCTOC",
            Check::Less {
                a: m(j, Q::Settling2pct),
                b: m(q, Q::Settling2pct),
                factor: 0.5,
            },
        ),
    ];
    e
}

pub(super) fn exp_3_4() -> Experiment {
    let mut e = exp_pd(PdCase {
        id: "3-4",
        title: "k = 2048: PD ω_pd = 23.6 (same settling) and 9.01 (same effort)",
        k: 2048.0,
        r: 2.0,
        jctoc_dur: 0.5,
        pds: vec![
            ("pd23.6", 23.6, 1.0, "same settling"),
            ("pd9.01", 9.01, 2.0, "same effort"),
        ],
    });
    let (j, p, q) = ("jctoc", "pd23.6", "pd9.01");
    let src = "Exp 3-4 text";
    e.numbers = vec![
        num(
            "JCTOC 2 % settling",
            m(j, Q::Settling2pct),
            0.256,
            src,
            Tol::Rel(0.05),
        ),
        num("JCTOC max u*", m(j, Q::MaxUStar), 0.9, src, Tol::Rel(0.02)),
        num(
            "PD 23.6 2 % settling",
            m(p, Q::Settling2pct),
            0.256,
            src,
            Tol::Rel(0.08),
        ),
        num(
            "PD 23.6 max |u| (saturated)",
            m(p, Q::MaxU),
            5.5,
            src,
            Tol::Abs(DAC_LSB),
        ),
        num(
            "PD 9.01 max u*",
            m(q, Q::MaxUStar),
            0.9,
            src,
            Tol::Rel(0.02),
        ),
        because(
            num(
                "PD 9.01 2 % settling",
                m(q, Q::Settling2pct),
                0.71,
                src,
                Tol::Rel(0.05),
            ),
            HW_PD,
        ),
    ];
    e.relations = vec![
        rel(
            "sat",
            "PD 23.6 saturates: max u* > 5.5 V",
            Check::Above {
                a: m(p, Q::MaxUStar),
                value: 5.5,
            },
        ),
        rel(
            "clamp",
            "… and the applied u is clamped at 5.5 V (within one DAC LSB)",
            Check::NearAbs {
                a: m(p, Q::MaxU),
                target: 5.5,
                abs: DAC_LSB,
            },
        ),
        rel(
            "same",
            "same settling: PD 23.6 within 8 % of the JCTOC",
            Check::Similar {
                a: m(p, Q::Settling2pct),
                b: m(j, Q::Settling2pct),
                rel: 0.08,
            },
        ),
        rel(
            "effort",
            "same effort: PD 9.01's max u* within 5 % of the JCTOC's",
            Check::Similar {
                a: m(q, Q::MaxUStar),
                b: m(j, Q::MaxUStar),
                rel: 0.05,
            },
        ),
        rel(
            "slower",
            "PD 9.01 settles over 2× later than the JCTOC",
            Check::Less {
                a: m(j, Q::Settling2pct),
                b: m(q, Q::Settling2pct),
                factor: 0.5,
            },
        ),
    ];
    e
}
