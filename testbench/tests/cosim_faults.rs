//! `cosim::motion::Motion` encoder imperfections: A/B phase error, glitch
//! bursts, stuck channels, and rejected configurations.

use std::f64::consts::TAU;

use jcservo_testbench::cosim::encoder::{
    Channel, EncoderConfig, GlitchBurst, StuckChannel, StuckLevel,
};
use jcservo_testbench::cosim::motion::Motion;
use jcservo_testbench::fpga::quadrature;
use jcservo_testbench::plant::PlantConfig;

const F: f64 = 90e6;
const CPR: f64 = (1u64 << 18) as f64;

/// a = 0, no input: θ(t) = θ0 + ω0·t exactly (the independent ground truth).
fn linear(theta0: f64, omega0: f64) -> PlantConfig {
    PlantConfig {
        a: 0.0,
        theta0,
        omega0,
        ..PlantConfig::default()
    }
}

/// θ at cycle c of `linear`, in counts.
fn p_at(theta0: f64, omega0: f64, c: u64) -> f64 {
    (theta0 + omega0 * (c as f64 / F)) * CPR / TAU
}

#[test]
fn phase_error_shifts_b_edges_by_the_stated_fraction() {
    // 1e-3 count per cycle, both directions
    let per_cycle = 1e-3;
    for e in [0.3, -0.2, 0.0] {
        for dir in [1.0, -1.0] {
            let w0 = dir * per_cycle * TAU / CPR * F;
            let th0 = 0.05;
            let enc = EncoderConfig {
                phase_error: e,
                ..EncoderConfig::default()
            };
            let mut m = Motion::new(&linear(th0, w0), &enc, F).unwrap();
            let mut prev = m.ab(0);
            let (mut a_edges, mut b_edges) = (0, 0);
            for c in 1..200_000u64 {
                let ab = m.ab(c);
                let p = p_at(th0, w0, c);
                // how far past its nominal edge (an integer count + offset) the sample lies
                let past = |off: f64| {
                    let x = p - off;
                    if dir > 0.0 {
                        x - x.floor()
                    } else {
                        x.ceil() - x
                    }
                };
                if ab.0 != prev.0 {
                    a_edges += 1;
                    let d = past(0.0);
                    assert!(
                        d <= per_cycle * 1.001,
                        "e={e} dir={dir} A edge {d} count late"
                    );
                }
                if ab.1 != prev.1 {
                    b_edges += 1;
                    let d = past(e);
                    assert!(
                        d <= per_cycle * 1.001,
                        "e={e} dir={dir} B edge {d} count late"
                    );
                    // and B's edges sit at 2 + e and 0 + e (mod 4) counts
                    let k = (p - e).round() as i64;
                    assert_eq!(k.rem_euclid(2), 0, "e={e}: B edge at p={p}");
                }
                assert!(!(ab.0 != prev.0 && ab.1 != prev.1), "illegal at {c}");
                prev = ab;
            }
            assert!(
                a_edges >= 99 && b_edges >= 99,
                "{a_edges} A, {b_edges} B edges"
            );
        }
    }
}

#[test]
fn phase_error_zero_is_the_ideal_quadrature() {
    let (th0, w0) = (-0.3, 7.0);
    let mut m = Motion::new(&linear(th0, w0), &EncoderConfig::default(), F).unwrap();
    for c in (0..1_000_000u64).step_by(7) {
        let th = th0 + w0 * (c as f64 / F);
        assert_eq!(m.ab(c), quadrature(th), "cycle {c}");
    }
}

fn glitch_mask(g: &GlitchBurst, c: u64) -> bool {
    // independent enumeration of the pulse cycles
    (0..u64::from(g.pulses)).any(|k| {
        let s = g.start + k * u64::from(g.width + g.gap);
        (s..s + u64::from(g.width)).contains(&c)
    })
}

#[test]
fn glitch_burst_shows_exactly_the_configured_pulses() {
    let g = GlitchBurst {
        channel: Channel::A,
        start: 1000,
        pulses: 5,
        width: 3,
        gap: 7,
    };
    // at rest: the channel is constant but for the pulses
    let th0 = 10.5 * TAU / CPR;
    let enc = EncoderConfig {
        glitches: vec![g],
        ..EncoderConfig::default()
    };
    let mut m = Motion::new(&linear(th0, 0.0), &enc, F).unwrap();
    let ideal = quadrature(th0);
    assert_eq!(m.next_event(), 1000);
    let (mut rises, mut prev) = (0, m.ab(0).0);
    for c in 0..3000u64 {
        let ab = m.ab(c);
        assert_eq!(ab.0, ideal.0 ^ glitch_mask(&g, c), "cycle {c}");
        assert_eq!(ab.1, ideal.1, "cycle {c}");
        rises += i32::from(ab.0 != ideal.0 && prev == ideal.0);
        prev = ab.0;
    }
    assert_eq!(rises, 5);
    assert_eq!(m.next_event(), u64::MAX);

    // moving: the pulses overlay (XOR) the ideal channel
    let g = GlitchBurst {
        channel: Channel::B,
        start: 20_000,
        pulses: 40,
        width: 2,
        gap: 50,
    };
    let (th0, w0) = (0.2, 3.0);
    let enc = EncoderConfig {
        glitches: vec![g],
        ..EncoderConfig::default()
    };
    let mut m = Motion::new(&linear(th0, w0), &enc, F).unwrap();
    for c in 0..30_000u64 {
        let q = quadrature(th0 + w0 * (c as f64 / F));
        assert_eq!(m.ab(c), (q.0, q.1 ^ glitch_mask(&g, c)), "cycle {c}");
    }
}

#[test]
fn stuck_channel_holds_while_the_other_keeps_counting() {
    let (th0, w0) = (0.2, 3.0); // ≈ 1 count per 720 cycles
    let enc = EncoderConfig {
        stuck: vec![
            StuckChannel {
                channel: Channel::A,
                start: 50_000,
                end: Some(200_000),
                level: StuckLevel::Hold,
            },
            StuckChannel {
                channel: Channel::B,
                start: 300_000,
                end: None,
                level: StuckLevel::High,
            },
        ],
        ..EncoderConfig::default()
    };
    let mut m = Motion::new(&linear(th0, w0), &enc, F).unwrap();
    let q = |c: u64| quadrature(th0 + w0 * (c as f64 / F));
    let held = q(50_000).0;
    let (mut b_edges, mut a_edges_late, mut prev) = (0, 0, m.ab(0));
    // sparse calls too: the hold level is captured at its start cycle even if not sampled then
    for c in (0..400_000u64).filter(|c| c % 3 == 0 || (49_990..50_010).contains(c)) {
        let ab = m.ab(c);
        let ideal = q(c);
        match c {
            0..=49_999 => assert_eq!(ab, ideal, "cycle {c}"),
            50_000..=199_999 => {
                assert_eq!(ab, (held, ideal.1), "cycle {c}");
                b_edges += i32::from(ab.1 != prev.1);
            }
            200_000..=299_999 => assert_eq!(ab, ideal, "cycle {c}"),
            _ => {
                assert_eq!(ab, (ideal.0, true), "cycle {c}");
                a_edges_late += i32::from(ab.0 != prev.0);
            }
        }
        prev = ab;
    }
    assert!(
        b_edges > 100 && a_edges_late > 50,
        "{b_edges} B, {a_edges_late} A edges"
    );
}

#[test]
fn bad_encoder_configs_and_calls_are_rejected_with_named_messages() {
    let p = PlantConfig::default();
    let err = |enc: EncoderConfig| Motion::new(&p, &enc, F).unwrap_err();
    assert_eq!(
        err(EncoderConfig {
            phase_error: 0.5,
            ..EncoderConfig::default()
        }),
        "encoder phase_error must be finite and in (-0.5, 0.5) counts, got 0.5"
    );
    assert_eq!(
        err(EncoderConfig {
            phase_error: f64::NAN,
            ..EncoderConfig::default()
        }),
        "encoder phase_error must be finite and in (-0.5, 0.5) counts, got NaN"
    );
    let g = GlitchBurst {
        channel: Channel::A,
        start: 0,
        pulses: 1,
        width: 1,
        gap: 1,
    };
    for (bad, name) in [
        (GlitchBurst { pulses: 0, ..g }, "pulses"),
        (GlitchBurst { width: 0, ..g }, "width"),
        (GlitchBurst { gap: 0, ..g }, "gap"),
    ] {
        assert_eq!(
            err(EncoderConfig {
                glitches: vec![g, bad],
                ..EncoderConfig::default()
            }),
            format!("encoder glitches[1].{name} must be >= 1, got 0")
        );
    }
    assert_eq!(
        err(EncoderConfig {
            stuck: vec![StuckChannel {
                channel: Channel::B,
                start: 10,
                end: Some(10),
                level: StuckLevel::Low,
            }],
            ..EncoderConfig::default()
        }),
        "encoder stuck[0].end must be > start (10), got 10"
    );
    for clk in [0.0, f64::INFINITY] {
        assert_eq!(
            Motion::new(&p, &EncoderConfig::default(), clk).unwrap_err(),
            format!("clock_hz (FPGA clock) must be finite and > 0 Hz, got {clk}")
        );
    }
    for (name, bad_plant) in [
        (
            "theta0",
            PlantConfig {
                theta0: f64::NAN,
                ..PlantConfig::default()
            },
        ),
        (
            "omega0",
            PlantConfig {
                omega0: f64::NAN,
                ..PlantConfig::default()
            },
        ),
    ] {
        assert_eq!(
            Motion::new(&bad_plant, &EncoderConfig::default(), F).unwrap_err(),
            format!("plant {name} must be finite, got NaN")
        );
    }
    let inf_plant = PlantConfig {
        theta0: f64::INFINITY,
        ..PlantConfig::default()
    };
    assert_eq!(
        inf_plant.validate().unwrap_err(),
        "plant theta0 must be finite, got inf"
    );

    let panic_msg = |f: fn(&mut Motion)| {
        let mut m = Motion::new(&p, &EncoderConfig::default(), F).unwrap();
        m.ab(100);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(&mut m)));
        r.unwrap_err().downcast_ref::<String>().cloned().unwrap()
    };
    assert_eq!(
        panic_msg(|m| {
            m.ab(99);
        }),
        "Motion::ab: cycle must be >= the last cycle seen (100), got 99"
    );
    assert_eq!(
        panic_msg(|m| m.set_input(50, 1.0)),
        "Motion::set_input: cycle must be >= the last cycle seen (100), got 50"
    );
    assert_eq!(
        panic_msg(|m| m.set_input(200, f64::NAN)),
        "Motion::set_input: v must be finite, got NaN"
    );
    assert_eq!(
        panic_msg(|m| {
            m.state(0);
        }),
        "Motion::state: cycle must be >= the last cycle seen (100), got 0"
    );
}
