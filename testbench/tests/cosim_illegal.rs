//! `cosim::motion::Motion` illegal-transition bursts: exactly one cycle with
//! A and B both changing per event, the quadrature legal (2 counts off)
//! in between, at rest and moving at 0.4 count per cycle.
//!
//! Ground truth: the plant moves at a constant speed (a = 0, no input), so
//! its count is floor((1 ± 8c)/20) in integers; the landing cycles follow
//! the rule of `IllegalBurst`'s doc, enumerated here on that count.

use std::f64::consts::TAU;

use jcservo_testbench::cosim::encoder::{EncoderConfig, IllegalBurst};
use jcservo_testbench::cosim::motion::Motion;
use jcservo_testbench::plant::PlantConfig;

const F: f64 = 90e6;
const CPR: f64 = (1u64 << 18) as f64;

/// Plant at count `p0` (fraction included) moving `per_cycle` counts per cycle.
fn linear(p0: f64, per_cycle: f64) -> PlantConfig {
    PlantConfig {
        a: 0.0,
        theta0: p0 * TAU / CPR,
        omega0: per_cycle * F * TAU / CPR,
        ..PlantConfig::default()
    }
}

/// SPEC §2 Gray order: (A, B) → n mod 4.
fn phase(ab: (bool, bool)) -> i64 {
    match ab {
        (false, false) => 0,
        (true, false) => 1,
        (true, true) => 2,
        (false, true) => 3,
    }
}

/// Landing cycles of `bursts` on the ideal count `n(c)`, by the documented
/// rule: event k of a burst may land from max(start + k·gap, last + 1) on,
/// in the first cycle whose count equals the previous cycle's; one event
/// per cycle over all bursts.
fn landings(bursts: &[IllegalBurst], n: impl Fn(u64) -> i64, until: u64) -> Vec<u64> {
    let mut due: Vec<(u64, u32)> = bursts.iter().map(|b| (b.start, 0)).collect();
    let mut out = Vec::new();
    for c in 1..until {
        let Some(i) = (0..bursts.len()).find(|&i| due[i].1 < bursts[i].count && due[i].0 <= c)
        else {
            continue;
        };
        if n(c) != n(c - 1) {
            continue;
        }
        out.push(c);
        due[i].1 += 1;
        due[i].0 = bursts[i].start + u64::from(due[i].1) * u64::from(bursts[i].gap);
    }
    out
}

/// Samples every cycle below `until`; checks A/B against the ideal count
/// n(c) with a 2-count Gray offset per landed event, and returns the cycles
/// in which A and B both changed.
fn double_changes(m: &mut Motion, n: impl Fn(u64) -> i64, until: u64, land: &[u64]) -> Vec<u64> {
    let mut prev = m.ab(0);
    let mut both = Vec::new();
    for c in 1..until {
        let ab = m.ab(c);
        let k = land.iter().filter(|&&e| e <= c).count() as i64;
        assert_eq!(
            phase(ab),
            (n(c) + 2 * k).rem_euclid(4),
            "cycle {c}: n = {}, {k} events",
            n(c)
        );
        if ab.0 != prev.0 && ab.1 != prev.1 {
            both.push(c);
        }
        prev = ab;
    }
    both
}

#[test]
fn at_rest_each_event_is_one_double_change_at_its_nominal_cycle() {
    let b = IllegalBurst {
        start: 1000,
        count: 7,
        gap: 50,
    };
    // a second burst on the same cycles lands one cycle later each time, and
    // gap = 1 gives back-to-back events
    let same = IllegalBurst { count: 3, ..b };
    let tight = IllegalBurst {
        start: 5000,
        count: 4,
        gap: 1,
    };
    let n = |_c: u64| 10;
    let bursts = [b, same, tight];
    let enc = EncoderConfig {
        illegal: bursts.to_vec(),
        ..EncoderConfig::default()
    };
    let mut m = Motion::new(&linear(10.5, 0.0), &enc, F).unwrap();
    assert_eq!(m.next_event(), 1000);
    let land = landings(&bursts, n, 6000);
    let mut expect: Vec<u64> = (0..7).map(|k| 1000 + 50 * k).collect();
    expect.extend([1001, 1051, 1101, 5000, 5001, 5002, 5003]);
    expect.sort_unstable();
    assert_eq!(land, expect, "the rule at rest");
    assert_eq!(double_changes(&mut m, n, 6000, &land), expect);
    assert_eq!(m.next_event(), u64::MAX);
}

#[test]
fn moving_fast_each_event_lands_in_a_quiet_cycle_both_directions() {
    let bursts = [
        IllegalBurst {
            start: 1000,
            count: 200,
            gap: 37,
        },
        IllegalBurst {
            start: 3000,
            count: 50,
            gap: 111,
        },
    ];
    let total: usize = bursts.iter().map(|b| b.count as usize).sum();
    let until = 20_000;
    for dir in [1i64, -1] {
        // p(c) = 0.05 ± 0.4·c counts: 2 count changes in every 5 cycles
        let n = |c: u64| (1 + dir * 8 * c as i64).div_euclid(20);
        let enc = EncoderConfig {
            illegal: bursts.to_vec(),
            ..EncoderConfig::default()
        };
        let mut m = Motion::new(&linear(0.05, 0.4 * dir as f64), &enc, F).unwrap();
        let land = landings(&bursts, n, until);
        assert_eq!(land.len(), total, "dir {dir}: all events land");
        let nominal = |b: &IllegalBurst, k: u32| b.start + u64::from(k) * u64::from(b.gap);
        let postponed = (0..bursts[0].count)
            .filter(|&k| !land.contains(&nominal(&bursts[0], k)))
            .count();
        assert!(postponed > 20, "dir {dir}: only {postponed} postponed");
        assert_eq!(double_changes(&mut m, n, until, &land), land, "dir {dir}");
        // the count went on: ~0.4·until ideal steps
        assert_eq!(m.count(), n(until - 1));
    }
}

#[test]
fn landings_do_not_depend_on_which_cycles_are_sampled() {
    let bursts = [IllegalBurst {
        start: 700,
        count: 40,
        gap: 13,
    }];
    let enc = EncoderConfig {
        illegal: bursts.to_vec(),
        ..EncoderConfig::default()
    };
    let n = |c: u64| (1 + 8 * c as i64).div_euclid(20);
    let land = landings(&bursts, n, 5000);
    let mut m = Motion::new(&linear(0.05, 0.4), &enc, F).unwrap();
    for c in (0..5000u64).step_by(7) {
        let k = land.iter().filter(|&&e| e <= c).count() as i64;
        assert_eq!(phase(m.ab(c)), (n(c) + 2 * k).rem_euclid(4), "cycle {c}");
    }
}

#[test]
fn bad_illegal_bursts_are_rejected_with_named_messages() {
    let b = IllegalBurst {
        start: 1,
        count: 1,
        gap: 1,
    };
    for (bad, name) in [
        (IllegalBurst { start: 0, ..b }, "start"),
        (IllegalBurst { count: 0, ..b }, "count"),
        (IllegalBurst { gap: 0, ..b }, "gap"),
    ] {
        let enc = EncoderConfig {
            illegal: vec![b, bad],
            ..EncoderConfig::default()
        };
        assert_eq!(
            enc.validate().unwrap_err(),
            format!("encoder illegal[1].{name} must be >= 1, got 0")
        );
        assert_eq!(
            Motion::new(&PlantConfig::default(), &enc, F).unwrap_err(),
            format!("encoder illegal[1].{name} must be >= 1, got 0")
        );
    }
}
