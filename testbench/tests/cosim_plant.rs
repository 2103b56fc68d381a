//! `cosim::plant::EventPlant` against the floating plant's exact ZOH, the
//! hand-solved Coulomb stop, and the floating plant's O(h) stop.

use jcservo_testbench::cosim::plant::EventPlant;
use jcservo_testbench::plant::{Plant, PlantConfig};

fn cfg(a: f64, viscous: f64, coulomb: f64, omega0: f64) -> PlantConfig {
    PlantConfig {
        a,
        viscous,
        coulomb,
        omega0,
        substeps: 1,
        ..PlantConfig::default()
    }
}

#[test]
fn matches_floating_exact_zoh_on_random_piecewise_constant_inputs() {
    // pole values: none, the nominal plant, and one where e^{−aτ} matters per period
    for (a, viscous, seed) in [(0.0, 0.0, 1), (0.001642, 0.0, 2), (3.0, 1.5, 3)] {
        let c = PlantConfig {
            theta0: 0.7,
            ..cfg(a, viscous, 0.0, -4.0)
        };
        let ts = 1.0 / 90e6 * 8192.0;
        let mut float = Plant::new(&c, ts).unwrap();
        let mut ev = EventPlant::new(&c).unwrap();
        let mut rng = fastrand::Rng::with_seed(seed);
        for k in 0..3000 {
            let u = 10.0 * rng.f64() - 5.0;
            float.advance(u, &|_| 0.0);
            ev.set_input(u);
            ev.advance_to((k + 1) as f64 * ts);
            let scale_th = float.theta().abs().max(1.0);
            let scale_w = float.omega().abs().max(1.0);
            assert!(
                (ev.theta() - float.theta()).abs() < 1e-9 * scale_th,
                "a={a} k={k}: θ {} vs {}",
                ev.theta(),
                float.theta()
            );
            assert!(
                (ev.omega() - float.omega()).abs() < 1e-9 * scale_w,
                "a={a} k={k}: θ̇ {} vs {}",
                ev.omega(),
                float.omega()
            );
        }
    }
}

#[test]
fn constant_input_from_rest_matches_closed_form() {
    // θ(t) = (b v/a)(t − (1 − e^{−a t})/a), written with exp (not the series)
    let (a, b, v) = (3.0f64, 180.5f64, 0.5f64);
    let mut p = EventPlant::new(&cfg(a, 0.0, 0.0, 0.0)).unwrap();
    p.set_input(v);
    for t in [1e-9, 1e-6, 0.2, 0.5, 2.0] {
        let (th, w) = p.state_at(t);
        let e = (-a * t).exp();
        let (th_x, w_x) = if a * t < 1e-3 {
            // the exp form cancels here: its Taylor series, to O((at)³)
            let x = a * t;
            (
                b * v * t * t / 2.0 * (1.0 - x / 3.0 + x * x / 12.0),
                b * v * t * (1.0 - x / 2.0 + x * x / 6.0),
            )
        } else {
            (b * v / a * (t - (1.0 - e) / a), b * v / a * (1.0 - e))
        };
        assert!(
            (th - th_x).abs() <= 1e-12 * th_x.abs(),
            "t={t}: {th} vs {th_x}"
        );
        assert!((w - w_x).abs() <= 1e-12 * w_x.abs(), "t={t}: {w} vs {w_x}");
    }
    // a = 0: θ = b v t²/2 exactly representable inputs
    let mut p = EventPlant::new(&cfg(0.0, 0.0, 0.0, 0.0)).unwrap();
    p.set_input(2.0);
    assert_eq!(
        p.state_at(0.5),
        (180.5 * 2.0 * 0.25 / 2.0, 180.5 * 2.0 * 0.5)
    );
    assert_eq!(p.acceleration(), 361.0);
}

#[test]
fn queries_do_not_perturb_the_trajectory() {
    let c = cfg(0.5, 0.0, 0.2, 3.0);
    let (mut p, mut q) = (EventPlant::new(&c).unwrap(), EventPlant::new(&c).unwrap());
    p.set_input(0.1);
    q.set_input(0.1);
    for k in 1..=50_000 {
        p.advance_to(k as f64 * 1e-5); // through the Coulomb stop near 0.16 s
        if k == 5_000 {
            let (th, w) = q.state_at(0.05);
            assert_eq!((p.theta(), p.omega()), (th, w));
        }
    }
    q.advance_to(0.5);
    assert_eq!(q.omega(), 0.0, "stopped and stuck");
    assert_eq!((p.theta(), p.omega()), (q.theta(), q.omega()));
}

#[test]
fn coulomb_sticks_below_breakaway_and_breaks_away_above() {
    let (b, fc) = (180.5f64, 0.3f64);
    let mut p = EventPlant::new(&PlantConfig {
        theta0: 1.25,
        ..cfg(0.5, 0.0, fc, 0.0)
    })
    .unwrap();
    for (k, v) in [0.25, -0.3, 0.3, -0.1].into_iter().enumerate() {
        p.set_input(v);
        p.advance_to((k + 1) as f64);
        assert_eq!(
            (p.theta(), p.omega(), p.acceleration()),
            (1.25, 0.0, 0.0),
            "v={v}"
        );
    }
    // breakaway with 0.05 V net: θ̇ = w∞(1 − e^{−aτ}), w∞ = b·0.05/a
    p.set_input(-0.35);
    let t0 = p.time();
    let a = 0.5;
    let w_inf = b * (-0.35 + fc) / a;
    for tau in [1e-3, 0.5, 3.0] {
        let (_, w) = p.state_at(t0 + tau);
        let w_x = w_inf * (1.0 - (-a * tau).exp());
        assert!(
            (w - w_x).abs() <= 1e-12 * w_x.abs(),
            "τ={tau}: {w} vs {w_x}"
        );
    }
}

/// Hand solution of a Coulomb stop: v held, moving with θ̇0 > 0.
/// θ̇ = w∞ + (θ̇0 − w∞)e^{−aτ}, w∞ = b(v − F_c)/a < 0; zero at
/// τ* = ln((θ̇0 − w∞)/(−w∞))/a; θ* = θ0 + w∞τ* + (θ̇0 − w∞)(1 − e^{−aτ*})/a.
fn hand_stop(a: f64, b: f64, fc: f64, v: f64, w0: f64, th0: f64) -> (f64, f64) {
    let w_inf = b * (v - fc) / a;
    let ts = ((w0 - w_inf) / -w_inf).ln() / a;
    (
        ts,
        th0 + w_inf * ts + (w0 - w_inf) * (1.0 - (-a * ts).exp()) / a,
    )
}

#[test]
fn coulomb_stop_instant_and_position_match_hand_solution() {
    let (a, viscous, b, fc, w0, th0) = (2.0, 0.5, 180.5, 0.4, 30.0, -2.0);
    let c = PlantConfig {
        theta0: th0,
        ..cfg(a, viscous, fc, w0)
    };
    // |v| ≤ F_c: it stops, then sticks
    let (ts, ths) = hand_stop(a + viscous, b, fc, 0.1, w0, th0);
    let mut p = EventPlant::new(&c).unwrap();
    p.set_input(0.1);
    let end = p.current_piece().t_end;
    assert!((end - ts).abs() < 1e-13 * ts, "stop at {end}, hand {ts}");
    p.advance_to(ts + 1.0);
    assert!(
        (p.theta() - ths).abs() < 1e-12 * ths.abs(),
        "{} vs {ths}",
        p.theta()
    );
    assert_eq!((p.omega(), p.acceleration()), (0.0, 0.0));

    // |v| > F_c backwards: it stops, then breaks away with f = −F_c
    let v = -0.6;
    let (ts, ths) = hand_stop(a + viscous, b, fc, v, w0, th0);
    let mut p = EventPlant::new(&c).unwrap();
    p.set_input(v);
    let at = a + viscous;
    let w2 = b * (v + fc) / at; // terminal velocity of the breakaway
    for d in [1e-4, 0.1, 1.0] {
        let (th, w) = p.state_at(ts + d);
        let e = (-at * d).exp();
        let w_x = w2 * (1.0 - e);
        let th_x = ths + w2 * (d - (1.0 - e) / at);
        assert!((w - w_x).abs() < 1e-9 * w_x.abs(), "d={d}: {w} vs {w_x}");
        assert!((th - th_x).abs() < 1e-11, "d={d}: {th} vs {th_x}");
    }

    // a = 0: uniform deceleration b(F_c − v): τ* = θ̇0/(b(F_c − v)), θ* = θ̇0²/(2b(F_c − v))
    let mut p = EventPlant::new(&cfg(0.0, 0.0, fc, w0)).unwrap();
    p.set_input(0.1);
    let dec = b * (fc - 0.1);
    assert!((p.current_piece().t_end - w0 / dec).abs() < 1e-15);
    p.advance_to(1.0);
    assert!((p.theta() - w0 * w0 / (2.0 * dec)).abs() < 1e-13);
}

#[test]
fn coulomb_stop_vs_many_substep_floating_plant_is_within_its_o_h() {
    let (a, b, fc, v, w0) = (1.0, 180.5, 0.4, 0.1, 12.0);
    let c = cfg(a, 0.0, fc, w0);
    let (ts, ths) = hand_stop(a, b, fc, v, w0, 0.0);
    let mut ev = EventPlant::new(&c).unwrap();
    ev.set_input(v);
    for h in [1e-4, 1e-5, 1e-6] {
        // one sub-step per "period" h: the floating plant's own sub-step
        let mut fl = Plant::new(&c, h).unwrap();
        let mut k = 0u64;
        while fl.omega() != 0.0 {
            fl.advance(v, &|_| 0.0);
            k += 1;
        }
        let t_fl = k as f64 * h;
        // it zeroes θ̇ at the end of the sub-step that holds the exact stop
        assert!(
            ts > t_fl - h - 1e-12 && ts <= t_fl + 1e-12,
            "h={h}: exact stop {ts} not in ({}, {t_fl}]",
            t_fl - h
        );
        // position: the floating plant overshoots by ∫ of the reversed
        // velocity over at most one sub-step, ≤ |θ̈|h²/2 with |θ̈| ≤ b(F_c − v)
        let bound = b * (fc - v) * h * h / 2.0;
        let (th, _) = ev.state_at(t_fl);
        assert!(
            (fl.theta() - th).abs() <= bound * 1.01 + 1e-12,
            "h={h}: {} vs {th} (bound {bound})",
            fl.theta()
        );
        assert!((th - ths).abs() < 1e-12);
    }
}

#[test]
fn bad_plant_config_and_calls_are_rejected_with_named_messages() {
    let e = EventPlant::new(&PlantConfig {
        b: 0.0,
        ..PlantConfig::default()
    })
    .unwrap_err();
    assert_eq!(e, "plant b must be finite and > 0, got 0");
    let e = EventPlant::new(&PlantConfig {
        coulomb: -1.0,
        ..PlantConfig::default()
    })
    .unwrap_err();
    assert_eq!(e, "plant coulomb must be finite and >= 0, got -1");

    let msg = |f: fn(&mut EventPlant)| {
        let mut p = EventPlant::new(&PlantConfig::default()).unwrap();
        p.advance_to(1.0);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(&mut p)));
        let e = r.unwrap_err();
        e.downcast_ref::<String>().cloned().unwrap()
    };
    assert_eq!(
        msg(|p| p.set_input(f64::NAN)),
        "EventPlant::set_input: v must be finite, got NaN"
    );
    assert_eq!(
        msg(|p| p.advance_to(0.5)),
        "EventPlant::advance_to: t must be finite and >= time() = 1, got 0.5"
    );
    assert_eq!(
        msg(|p| {
            p.state_at(f64::INFINITY);
        }),
        "EventPlant::state_at: t must be finite and >= time() = 1, got inf"
    );
}
