//! The encoder's re-plan on input changes (`EncoderSim::retarget_after`):
//! a counter keeps its next change when the new trajectory provably cannot
//! move it, and searches again otherwise. Inputs here change every 97
//! cycles by small steps (most re-plans keep the change) and one in five
//! times by up to ±3 V (a change near its boundary must be searched again); A/B are checked in every cycle against the
//! quadrature of a twin plant's θ(t_c), the ground truth. With a search
//! horizon (`Motion::set_horizon`: the next input change announced, as the
//! co-simulation does with its disturbance sub-steps) the levels stay
//! exact, also when the announced cycle is wrong.

use jcservo_testbench::closed_loop::encoder_count;
use jcservo_testbench::cosim::encoder::EncoderConfig;
use jcservo_testbench::cosim::motion::Motion;
use jcservo_testbench::cosim::plant::EventPlant;
use jcservo_testbench::fpga::quadrature;
use jcservo_testbench::plant::PlantConfig;

const F: f64 = 90e6;

/// Returns (cycles with a count change, mismatching cycles).
fn run(cfg: &PlantConfig, seed: u64, cycles: u64, v0: f64) -> (u64, u64) {
    run_h(cfg, seed, cycles, v0, None)
}

/// `horizon`: before each input change at c, announce c + h as the next
/// one (h = 97: right; other values: wrong).
fn run_h(cfg: &PlantConfig, seed: u64, cycles: u64, v0: f64, horizon: Option<u64>) -> (u64, u64) {
    let mut m = Motion::new(cfg, &EncoderConfig::default(), F).unwrap();
    let mut twin = EventPlant::new(cfg).unwrap();
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut v = v0;
    let mut prev_n = encoder_count(cfg.theta0);
    let (mut crossings, mut bad) = (0, 0);
    for c in 0..cycles {
        if c % 97 == 0 {
            v += if rng.f64() < 0.2 {
                6.0 * rng.f64() - 3.0
            } else {
                1e-3 * (rng.f64() - 0.5)
            };
            v = v.clamp(-3.0, 3.0);
            if let Some(h) = horizon {
                m.set_horizon(c + h);
            }
            m.set_input(c, v);
            twin.advance_to(c as f64 / F);
            twin.set_input(v);
        }
        let th = twin.state_at(c as f64 / F).0;
        let n = encoder_count(th);
        bad += u64::from(m.ab(c) != quadrature(th));
        crossings += u64::from(n != prev_n);
        prev_n = n;
    }
    (crossings, bad)
}

#[test]
fn frequent_small_input_changes_keep_every_edge_exact() {
    // moving at ≈ 2.5 rad/s (an edge every ≈ 900 cycles), no friction
    let (crossings, bad) = run(
        &PlantConfig {
            theta0: 0.3,
            omega0: 2.5,
            ..PlantConfig::default()
        },
        7,
        3_000_000,
        0.0,
    );
    assert!(crossings > 1_000, "{crossings} crossings");
    assert_eq!(bad, 0, "{crossings} crossings");
}

#[test]
fn with_coulomb_stops_too() {
    let (crossings, bad) = run(
        &PlantConfig {
            theta0: -1.0,
            omega0: 0.5,
            a: 0.5,
            coulomb: 1.0,
            ..PlantConfig::default()
        },
        8,
        3_000_000,
        1.0,
    );
    assert!(crossings > 20, "{crossings} crossings");
    assert_eq!(bad, 0, "{crossings} crossings");
}

/// Slow motion (an edge every ≈ 20 000 cycles): here a small input change
/// does move the next edge, and the re-plan must search.
#[test]
fn slow_motion_re_plans_move_the_edges() {
    let (crossings, bad) = run(
        &PlantConfig {
            theta0: 0.1,
            omega0: 0.05,
            ..PlantConfig::default()
        },
        9,
        3_000_000,
        0.0,
    );
    assert!(crossings > 50, "{crossings} crossings");
    assert_eq!(bad, 0, "{crossings} crossings");
}

/// The search horizon: announced right (every 97 cycles), too early (the
/// searches stop short and resume) and too late; slow and fast motion,
/// with Coulomb stops: every cycle's A/B still equal the ground truth's.
#[test]
fn a_search_horizon_right_or_wrong_keeps_every_edge_exact() {
    let slow = PlantConfig {
        theta0: 0.1,
        omega0: 0.05,
        ..PlantConfig::default()
    };
    let fast = PlantConfig {
        theta0: 0.3,
        omega0: 2.5,
        ..PlantConfig::default()
    };
    let stops = PlantConfig {
        theta0: -1.0,
        omega0: 0.5,
        a: 0.5,
        coulomb: 1.0,
        ..PlantConfig::default()
    };
    for (cfg, v0, min) in [(&slow, 0.0, 10), (&fast, 0.0, 300), (&stops, 1.0, 5)] {
        for h in [97, 1, 40, 500] {
            let (crossings, bad) = run_h(cfg, 11 + h, 1_000_000, v0, Some(h));
            assert_eq!(bad, 0, "h = {h}: {crossings} crossings");
            assert!(crossings > min, "h = {h}: {crossings} crossings");
        }
    }
}
