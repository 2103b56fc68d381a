//! `cosim::motion::Motion` (plant + encoder): A/B against the quadrature of
//! the sampled closed form, crossing counts, speed limits, 10⁶ revolutions.

use std::f64::consts::TAU;

use jcservo_testbench::closed_loop::encoder_count;
use jcservo_testbench::cosim::encoder::EncoderConfig;
use jcservo_testbench::cosim::motion::Motion;
use jcservo_testbench::cosim::plant::EventPlant;
use jcservo_testbench::fpga::quadrature;
use jcservo_testbench::plant::PlantConfig;

const F: f64 = 90e6;
/// One count, rad.
const COUNT: f64 = TAU / (1u64 << 18) as f64;

fn plant(theta0: f64, omega0: f64, a: f64, coulomb: f64) -> PlantConfig {
    PlantConfig {
        a,
        coulomb,
        theta0,
        omega0,
        ..PlantConfig::default()
    }
}

/// Random inputs every 8192 cycles; every cycle's A/B vs the quadrature of
/// a twin plant's θ(t_c), v uniform in ±`vmax`. Returns (mismatches,
/// crossing cycles, max Δcount per cycle, Coulomb stops, periods ending stuck).
fn random_run(cfg: &PlantConfig, seed: u64, periods: u64, vmax: f64) -> (u64, u64, i64, u32, u32) {
    let mut m = Motion::new(cfg, &EncoderConfig::default(), F).unwrap();
    let mut twin = EventPlant::new(cfg).unwrap();
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut v = 0.0;
    let (mut prev_ab, mut prev_n) = (quadrature(cfg.theta0), encoder_count(cfg.theta0));
    assert_eq!(m.ab(0), prev_ab);
    assert_eq!(m.count(), prev_n);
    let (mut bad, mut crossings, mut max_step, mut stops, mut stuck) = (0, 0, 0, 0, 0);
    for k in 0..periods {
        let c0 = k * 8192;
        // a new level every ~5 periods (re-applied each period all the same)
        if k == 0 || rng.f64() < 0.2 {
            v = vmax * (2.0 * rng.f64() - 1.0);
        }
        m.set_input(c0, v);
        twin.advance_to(c0 as f64 / F);
        twin.set_input(v);
        stops += u32::from(twin.current_piece().t_end < (c0 + 8192) as f64 / F);
        for c in c0..c0 + 8192 {
            let ab = m.ab(c);
            let th = twin.state_at(c as f64 / F).0;
            let n = encoder_count(th);
            if ab != quadrature(th) {
                bad += 1;
                assert_ne!(n, prev_n, "cycle {c}: wrong A/B outside a crossing cycle");
            }
            if n != prev_n {
                crossings += 1;
                max_step = max_step.max((n - prev_n).abs());
            }
            if ab != prev_ab {
                assert!(
                    ab.0 == prev_ab.0 || ab.1 == prev_ab.1,
                    "cycle {c}: illegal transition {prev_ab:?} → {ab:?}"
                );
            }
            (prev_ab, prev_n) = (ab, n);
        }
        assert_eq!(m.count(), prev_n);
        stuck += u32::from(m.state(c0 + 8192).1 == 0.0);
    }
    (bad, crossings, max_step, stops, stuck)
}

#[test]
fn ab_follow_quadrature_of_sampled_theta_random_inputs() {
    let (bad, crossings, step, _, _) = random_run(&plant(0.3, 6.0, 0.001642, 0.0), 11, 300, 2.0);
    eprintln!("no friction: {crossings} crossing cycles, {bad} mismatches, max step {step}");
    assert!(crossings > 5_000, "too little motion: {crossings}");
    assert_eq!(step, 1);
    assert_eq!(bad, 0);
}

#[test]
fn ab_follow_quadrature_with_coulomb_stops() {
    // F_c = 1 V against ±5 V inputs: stops, sticks and breakaways
    let (bad, crossings, _, stops, stuck) = random_run(&plant(-1.0, 0.5, 0.5, 1.0), 12, 2000, 5.0);
    eprintln!("Coulomb: {crossings} crossing cycles, {stops} stops, {stuck} stuck periods, {bad} mismatches");
    assert!(crossings > 1_000, "too little motion: {crossings}");
    assert!(stops > 10 && stuck > 10, "{stops} stops, {stuck} stuck");
    assert_eq!(bad, 0);
}

#[test]
fn monotone_move_makes_one_transition_per_count() {
    let mut m = Motion::new(
        &plant(0.0, 0.0, 0.001642, 0.0),
        &EncoderConfig::default(),
        F,
    )
    .unwrap();
    m.set_input(0, 1.0);
    let n0 = m.count();
    let (mut prev, mut edges) = (m.ab(0), 0i64);
    let cycles = 5_000_000u64;
    let t = std::time::Instant::now();
    for c in 1..=cycles {
        let ab = m.ab(c);
        edges += i64::from(ab != prev);
        prev = ab;
    }
    let ns = t.elapsed().as_nanos() as f64 / cycles as f64;
    let (th, w) = m.state(cycles);
    eprintln!("ab(): {ns:.1} ns/cycle over {cycles} cycles, {edges} edges, final {w:.1} rad/s");
    // ground truth: θ from rest with a ≈ 0 (Taylor), and its count
    let (a, b, tt) = (0.001642, 180.5, cycles as f64 / F);
    let th_x = b * tt * tt / 2.0 * (1.0 - a * tt / 3.0);
    assert!((th - th_x).abs() < 1e-9 * th_x, "{th} vs {th_x}");
    assert_eq!(m.count(), encoder_count(th));
    assert_eq!(edges, m.count() - n0);
}

#[test]
fn fast_forward_through_next_event_sees_every_edge() {
    let cfg = plant(0.0, -20.0, 0.001642, 0.3);
    let enc = EncoderConfig {
        phase_error: 0.25,
        ..EncoderConfig::default()
    };
    let (mut slow, mut fast) = (
        Motion::new(&cfg, &enc, F).unwrap(),
        Motion::new(&cfg, &enc, F).unwrap(),
    );
    let mut edges_slow = Vec::new();
    let mut prev = slow.ab(0);
    let end = 2_000_000u64;
    slow.set_input(0, 2.5);
    for c in 1..end {
        let ab = slow.ab(c);
        if ab != prev {
            edges_slow.push((c, ab));
        }
        prev = ab;
    }
    fast.set_input(0, 2.5);
    let mut edges_fast = Vec::new();
    let mut prev = fast.ab(0);
    loop {
        let c = fast.next_event();
        if c >= end {
            break;
        }
        let ab = fast.ab(c);
        if ab != prev {
            edges_fast.push((c, ab));
        }
        prev = ab;
    }
    assert!(edges_slow.len() > 1000, "{} edges", edges_slow.len());
    assert_eq!(edges_fast, edges_slow);
}

#[test]
fn two_counts_per_cycle_shows_the_final_count_and_illegal_transitions() {
    // a = 0, no input: θ = θ0 + ω0 t exactly; the count at t_c from that
    for (cpc, expect_illegal) in [(0.95, false), (2.5, true)] {
        let w0 = cpc * COUNT * F;
        let th0 = 0.123;
        let mut m = Motion::new(&plant(th0, w0, 0.0, 0.0), &EncoderConfig::default(), F).unwrap();
        let (mut prev, mut illegal) = (m.ab(0), 0);
        for c in 1..100_000u64 {
            let ab = m.ab(c);
            let th = th0 + w0 * (c as f64 / F);
            assert_eq!(
                m.count(),
                encoder_count(th),
                "{cpc} counts/cycle, cycle {c}"
            );
            assert_eq!(ab, quadrature(th));
            illegal += i32::from(ab.0 != prev.0 && ab.1 != prev.1);
            prev = ab;
        }
        assert_eq!(
            illegal > 0,
            expect_illegal,
            "{cpc} counts/cycle: {illegal} illegal"
        );
    }
}

#[test]
fn counts_stay_exact_a_million_revolutions_out() {
    // the same motion at θ0 = x and θ0 = 2π·10⁶ + x: identical A/B (2¹⁸·10⁶ ≡ 0 mod 4),
    // counts 2¹⁸·10⁶ apart; edges may move by one cycle only where f64's
    // ulp at 6.3e6 rad (9.3e-10 rad = 3.9e-5 count) straddles a sample
    let x = 0.4;
    let big = TAU * 1e6 + x;
    let off = (1i64 << 18) * 1_000_000;
    let enc = EncoderConfig::default();
    let (mut s, mut l) = (
        Motion::new(&plant(x, 0.3, 0.001642, 0.0), &enc, F).unwrap(),
        Motion::new(&plant(big, 0.3, 0.001642, 0.0), &enc, F).unwrap(),
    );
    let mut rng = fastrand::Rng::with_seed(5);
    let (mut es, mut el) = (Vec::new(), Vec::new());
    let (mut ps, mut pl) = (s.ab(0), l.ab(0));
    assert_eq!(ps, pl);
    for k in 0..200u64 {
        let v = 0.4 * rng.f64() - 0.2;
        s.set_input(k * 8192, v);
        l.set_input(k * 8192, v);
        for c in k * 8192..(k + 1) * 8192 {
            let (a, b) = (s.ab(c), l.ab(c));
            if a != ps {
                es.push((c, a));
            }
            if b != pl {
                el.push((c, b));
            }
            (ps, pl) = (a, b);
        }
        let (ts, tl) = (s.state((k + 1) * 8192).0, l.state((k + 1) * 8192).0);
        assert!(
            ((tl - ts) - TAU * 1e6).abs() < 2e-9,
            "θ drifted: {}",
            tl - ts - TAU * 1e6
        );
        assert!((l.count() - s.count() - off).abs() <= 1);
    }
    assert!(es.len() > 100, "{} edges", es.len());
    assert_eq!(es.len(), el.len());
    for (e1, e2) in es.iter().zip(&el) {
        assert_eq!(e1.1, e2.1);
        assert!(e1.0.abs_diff(e2.0) <= 1, "{e1:?} vs {e2:?}");
    }
    // every count: exact against the encoder_count of the big plant's own θ
    let (th, _) = l.state(200 * 8192);
    assert_eq!(l.count(), encoder_count(th));
}
