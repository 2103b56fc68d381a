//! VELOCITY versus the true velocity of a continuous angle θ(t) — the error
//! bounds derived in `jcservo_model::velocity` from first principles:
//!
//! * M (count quantisation): |V − v̄| < 1 count/period, v̄ the mean velocity
//!   over the window; v̄ = ω·2¹⁸/2π·Ts at constant ω.
//! * M/T (edge-timing quantisation, each timestamp within one cycle of the
//!   true crossing): in a window with edges
//!   |V − v| ≤ (|V| + 2⁻¹⁶)/(Δt − 1) + 2⁻¹⁶ with Δt = EDGE_TIME_k − EDGE_TIME_{k−1};
//!   in a window without edges the error stays within the last such bound
//!   and |V| ≤ S/(TICK_TIME − EDGE_TIME).
//! * Under acceleration, plus |a|·lag from the centre of the measured
//!   interval to the tick.
//! * The mean over many periods (so a VELOCITY stuck at 0 fails at
//!   0.1 rad/s = 0.38 count/period, where one count of per-tick slack
//!   would hide it): M readings telescope, Σ_{k=2..N} V_k = P_N − P_1,
//!   each snapshot within one count of its true position (the filter delay
//!   cancels at constant speed), so |mean V − v| ≤ 2/(N − 1). M/T: the
//!   mean of the per-tick bounds above.
//!
//! 2¹⁸ counts/rev, 90 MHz, S = 8192 cycles/period (SPEC §1).

mod sampler_support;

use jcservo_model::sampler::Sampler;
use sampler_support::*;

const S: u32 = 8192;
const LSB: f64 = 1.0 / 65536.0;
const EPS: f64 = 1e-9;
const STANDSTILL: u32 = 16;

/// Which checks ran, so that no test passes vacuously.
#[derive(Default, Debug)]
struct Counts {
    ticks: u32,
    edge_windows: u32,
    empty_windows: u32,
    max_err: f64,
    /// Ticks in the mean, Σ V, Σ true v, Σ per-tick bound.
    mean_n: u32,
    sum_v: f64,
    sum_truth: f64,
    sum_bound: f64,
}

impl Counts {
    fn add_mean(&mut self, v: f64, truth: f64, bound: f64) {
        self.mean_n += 1;
        self.sum_v += v;
        self.sum_truth += truth;
        self.sum_bound += bound;
    }

    /// The mean rule of the module docs: `Err` names the means and the
    /// allowed error.
    fn check_mean(&self, name: &str, vel_mode: bool) -> Result<(), String> {
        let n = f64::from(self.mean_n);
        if self.mean_n < 20 {
            return Err(format!("{name}: only {} ticks in the mean", self.mean_n));
        }
        let (mv, mt) = (self.sum_v / n, self.sum_truth / n);
        let tol = if vel_mode {
            self.sum_bound / n
        } else {
            2.0 / (n - 1.0)
        } + EPS;
        if (mv - mt).abs() <= tol {
            Ok(())
        } else {
            Err(format!(
                "{name}: mean VELOCITY {mv} over {n} ticks vs true {mt}: |error| {} > {tol}",
                (mv - mt).abs()
            ))
        }
    }
}

/// θ(t) = θ0 + ω·t + α·t²/2; checks every tick of a run of `periods`
/// periods against the bound of `vel_mode`'s method.
fn check_motion(name: &str, omega: f64, alpha: f64, vel_mode: bool, periods: u64) -> Counts {
    check_motion_of(name, omega, alpha, vel_mode, periods, false)
}

/// [`check_motion`]; with `stuck_at_zero` every VELOCITY reading is
/// replaced by 0 (a mutant core) before the checks.
fn check_motion_of(
    name: &str,
    omega: f64,
    alpha: f64,
    vel_mode: bool,
    periods: u64,
    stuck_at_zero: bool,
) -> Counts {
    let theta0 = 0.3711;
    let mut enc = AngleEncoder::new(move |t: f64| theta0 + omega * t + 0.5 * alpha * t * t);
    let mut s = Sampler::new(S, 4, STANDSTILL, 16).unwrap();
    let tp = S as f64 / CLK_HZ; // period in seconds
                                // acceleration in counts/period per period
    let a = alpha * K * tp * tp;
    let v_at = |now: u32| (omega + alpha * now as f64 / CLK_HZ) * K * tp;

    let mut c = Counts::default();
    let mut prev_edge = 0u32;
    let mut edges_seen = 0u32;
    // (bound, centre of the measured interval) of the last edge window
    let mut last: Option<(f64, f64)> = None;
    run(
        name,
        &mut s,
        &mut enc,
        vel_mode,
        periods * S as u64 + 100,
        |cy| {
            let o = &cy.out;
            if !o.tick {
                return;
            }
            c.ticks += 1;
            let v = if stuck_at_zero {
                0.0
            } else {
                q(o.snap_velocity)
            };
            let t_k = o.snap_tick_time;
            let e_k = o.snap_edge_time;
            let truth = v_at(t_k);
            let err = (v - truth).abs();
            if !vel_mode {
                if c.ticks == 1 {
                    // the first window after reset spans only S − 1 cycles
                    // (now = 0 … S−1) relative to the reset position 0
                    return;
                }
                let bound = 1.0 + a.abs() * 0.5 + EPS;
                assert!(
                    err < bound,
                    "{name}: tick {} M velocity {v} vs true {truth}: error {err} >= {bound}",
                    c.ticks
                );
                c.max_err = c.max_err.max(err);
                c.add_mean(v, truth, 0.0);
                return;
            }
            if e_k != prev_edge {
                if edges_seen >= 1 {
                    let dt = e_k.wrapping_sub(prev_edge) as f64;
                    let centre = (e_k as f64 + prev_edge as f64) / 2.0 - 1.0;
                    let quant = (v.abs() + LSB) / (dt - 1.0) + LSB;
                    let lag = (t_k as f64 - centre) / S as f64;
                    let bound = quant + a.abs() * lag + EPS;
                    assert!(
                    err <= bound,
                    "{name}: tick {} M/T velocity {v} vs true {truth}: error {err} > {bound} (dt {dt})",
                    c.ticks
                );
                    last = Some((quant, centre));
                    c.edge_windows += 1;
                    c.max_err = c.max_err.max(err);
                    c.add_mean(v, truth, bound);
                }
                edges_seen += 1;
                prev_edge = e_k;
            } else if let Some((quant, centre)) = last {
                let since = t_k.wrapping_sub(e_k) as f64;
                assert!(
                    v.abs() <= S as f64 / since + EPS,
                    "{name}: tick {} no-edge M/T |{v}| exceeds S/(cycles since edge) = {}",
                    c.ticks,
                    S as f64 / since
                );
                let lag = (t_k as f64 - centre) / S as f64;
                let bound = quant.max(LSB) + a.abs() * lag + EPS;
                assert!(
                err <= bound,
                "{name}: tick {} no-edge M/T velocity {v} vs true {truth}: error {err} > {bound}",
                c.ticks
            );
                c.empty_windows += 1;
                c.max_err = c.max_err.max(err);
                c.add_mean(v, truth, bound);
            }
        },
    );
    assert!(
        c.ticks as u64 >= periods - 1,
        "{name}: only {} ticks",
        c.ticks
    );
    eprintln!("{name}: {c:?}");
    c
}

fn trace_name(method: &str, omega: f64) -> String {
    let w = format!("{omega}").replace('-', "neg").replace('.', "p");
    format!("velocity_bounds_{method}_{w}")
}

#[test]
fn m_method_within_one_count_at_all_speeds() {
    for omega in [0.1, 1.0, 10.0, 100.0, -100.0] {
        let c = check_motion(&trace_name("m", omega), omega, 0.0, false, 60);
        c.check_mean(&trace_name("m", omega), false).unwrap();
        // the test is not vacuous: the reading tracks the speed
        let v = counts_per_period(omega, S);
        assert!(
            c.max_err < 1.0,
            "omega {omega}: max error {} (v {v})",
            c.max_err
        );
    }
}

#[test]
fn mt_method_within_edge_timing_bound_at_all_speeds() {
    for omega in [0.1f64, 1.0, 10.0, 100.0, -0.1, -100.0] {
        let periods = if omega.abs() < 0.5 { 120 } else { 40 };
        let c = check_motion(&trace_name("mt", omega), omega, 0.0, true, periods);
        c.check_mean(&trace_name("mt", omega), true).unwrap();
        assert!(
            c.edge_windows >= 30,
            "omega {omega}: only {} edge windows",
            c.edge_windows
        );
        if omega.abs() < 0.5 {
            // 0.38 counts/period: most windows have no edge → decay path used
            assert!(
                c.empty_windows >= 30,
                "omega {omega}: {} empty windows",
                c.empty_windows
            );
        }
    }
}

/// The mutant run: VELOCITY stuck at 0 at 0.1 rad/s
/// (0.38 count/period) passes every per-tick M check (error 0.38 < 1
/// count) but fails the mean check; the real readings pass it.
#[test]
fn velocity_stuck_at_zero_fails_the_mean_at_0_1_rad_s() {
    let v = counts_per_period(0.1, S);
    assert!(v > 0.3 && v < 1.0, "{v}: inside the per-tick slack");
    let stuck = check_motion_of("velocity_bounds_stuck_m", 0.1, 0.0, false, 200, true);
    let e = stuck
        .check_mean("stuck", false)
        .expect_err("a VELOCITY stuck at 0 must fail the mean check");
    eprintln!("mutant caught: {e}");
    let real = check_motion_of("velocity_bounds_real_m", 0.1, 0.0, false, 200, false);
    real.check_mean("real", false).unwrap();
    let real_mt = check_motion_of("velocity_bounds_real_mt", 0.1, 0.0, true, 200, false);
    real_mt.check_mean("real M/T", true).unwrap();
}

/// The M/T rule is far more accurate than M at speed (first-principles
/// bound ≈ v/S vs 1 count): at 100 rad/s every M/T error < 0.06 count/period.
#[test]
fn mt_error_at_100_rad_s_is_below_0_06_counts_per_period() {
    let c = check_motion("velocity_mt_accuracy_100", 100.0, 0.0, true, 30);
    // v/S = 379.7/8192 = 0.046, plus truncation
    assert!(c.max_err < 0.06, "max error {}", c.max_err);
}

#[test]
fn both_methods_track_slow_acceleration() {
    for (mode, name) in [(false, "velocity_accel_m"), (true, "velocity_accel_mt")] {
        let c = check_motion(name, 10.0, 400.0, mode, 80);
        assert!(c.ticks >= 79);
    }
    for (mode, name) in [(false, "velocity_decel_m"), (true, "velocity_decel_mt")] {
        check_motion(name, -12.0, 300.0, mode, 80);
    }
}
