//! [`EventPlant`]: the plant θ̈ = −a_t·θ̇ + b·(v − f) solved in closed form
//! between input changes, with exact Coulomb stops.
//!
//! # Closed form
//! On a stretch with constant input v and constant friction direction s the
//! acceleration is θ̈ = α0·e^{−a_t·τ} (τ = time since the stretch began,
//! α0 = b·(v − F_c·s) − a_t·θ̇0 its initial acceleration), so
//!
//! ```text
//!   θ̇(τ) = θ̇0 + α0·φ1(τ)              φ1(τ) = (1 − e^{−a_t τ})/a_t
//!   θ(τ)  = θ0 + θ̇0·τ + α0·φ2(τ)       φ2(τ) = (a_t τ − 1 + e^{−a_t τ})/a_t²
//! ```
//!
//! which is the suggested w∞ + (w0 − w∞)e^{−a_t τ} written so that nothing
//! divides by a_t: for x = a_t·τ ≤ 1 (and always for a_t = 0) φ1 = τ·Σ(−x)^k/(k+1)!
//! and φ2 = τ²·Σ(−x)^k/(k+2)! are summed as series (no cancellation); above
//! that the expm1 forms are used.  Querying the state never moves this base
//! point, so the trajectory depends only on the input history, not on how
//! often it is looked at.
//!
//! # Coulomb friction
//! f = F_c·sgn(θ̇) (a voltage).  At rest the plant sticks while |v| ≤ F_c and
//! breaks away with f = F_c·sgn(v) otherwise.  Moving, θ̇ has at most one zero
//! on a stretch (it is exponential in τ); its instant is closed form,
//!
//! ```text
//!   τ* = −ln(1 − a_t·r)/a_t,   r = −θ̇0/α0 > 0, needs a_t·r < 1   (τ* = r for a_t = 0)
//! ```
//!
//! and the stretch ends there with θ̇ = 0 exactly: the plant then sticks or
//! breaks away backwards.  Without Coulomb friction the same instant is only
//! recorded as the turning point ([`Piece::t_turn`]) — the encoder brackets
//! its crossings with it.  A constant input thus gives at most two pieces:
//!
//! ```text
//!   θ̇ ▲ piece 1 (moving, s = +1)
//!     │╲__
//!     │   ╲__  t_end = t_turn
//!   0 ┼──────●━━━━━━━━━━  piece 2: stuck (|v| ≤ F_c) …
//!     │       ╲__          … or breakaway backwards (|v| > F_c)
//! ```
//!
//! # Resolution
//! θ is a base θ0 + θ0_lo (an unevaluated f64 pair, so rounding does not
//! accumulate over input changes) plus an increment computed on its own;
//! a reported θ is rounded once, so its error is about one ulp of |θ|:
//! 2^−30 rad ≈ 9.3·10⁻¹⁰ rad at |θ| = 2π·10⁶ (10⁶ revolutions), i.e.
//! 3.9·10⁻⁵ of an encoder count (2π/2¹⁸ ≈ 2.4·10⁻⁵ rad).  Time is absolute f64 seconds: 1.4·10⁻¹⁴ s
//! resolution at t = 100 s, far below a 90 MHz cycle.
//!
//! The driver saturation (`u_max`) and `substeps` of [`PlantConfig`] are
//! ignored: the input is already the driver's output, and the solution is
//! exact without sub-steps.

use crate::plant::PlantConfig;

/// φ1(τ) = (1 − e^{−aτ})/a and φ2(τ) = (aτ − 1 + e^{−aτ})/a², both ≥ 0.
pub fn phi12(a: f64, tau: f64) -> (f64, f64) {
    let x = a * tau;
    if x <= 1.0 {
        let (g1, g2) = series12(x);
        (tau * g1, tau * tau * g2)
    } else {
        let p1 = -(-x).exp_m1() / a;
        (p1, (tau - p1) / a)
    }
}

/// Σ (−x)^k/(k+1)! and Σ (−x)^k/(k+2)! (alternating and decreasing for
/// 0 ≤ x ≤ 1), summed up to the first term of the first below 10⁻¹⁸ of
/// it: term_k = term_{k−1}·(−x/k), t1 = term_k/(k+1), t2 = t1/(k+2).
/// The first four terms are written out, a division by 1, 2 or 4 as
/// the product by 1, ½ or ¼ (the same value: powers of two).
fn series12(x: f64) -> (f64, f64) {
    let mut s = Series {
        g1: 1.0,
        g2: 0.5,
        term: 1.0,
    };
    if s.add(-x, |t| t * 0.5, |t| t / 3.0)
        || s.add(-x * 0.5, |t| t / 3.0, |t| t * 0.25)
        || s.add(-x / 3.0, |t| t * 0.25, |t| t / 5.0)
        || s.add(-x * 0.25, |t| t / 5.0, |t| t / 6.0)
    {
        return (s.g1, s.g2);
    }
    for k in 5..40 {
        let done = s.add(
            -x / k as f64,
            |t| t / (k + 1) as f64,
            |t| t / (k + 2) as f64,
        );
        if done {
            break;
        }
    }
    (s.g1, s.g2)
}

/// The partial sums of [`series12`] and its last term (−x)^k/k!.
struct Series {
    g1: f64,
    g2: f64,
    term: f64,
}

impl Series {
    /// The next term: `term·q`, its t1 = `d1(term)` and t2 = `d2(t1)`
    /// added; whether the sum is done.
    #[inline(always)]
    fn add(&mut self, q: f64, d1: impl Fn(f64) -> f64, d2: impl Fn(f64) -> f64) -> bool {
        self.term *= q;
        let t1 = d1(self.term);
        let t2 = d2(t1);
        self.g1 += t1;
        self.g2 += t2;
        t1.abs() <= 1e-18 * self.g1
    }
}

/// One stretch of the trajectory with a single closed form (constant input
/// and friction direction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Start instant, s.
    pub t0: f64,
    /// θ at `t0`, rad (high part).
    pub theta0: f64,
    /// Low part of θ at `t0` (θ0 + θ0_lo exactly, |θ0_lo| ≤ ulp(θ0)/2):
    /// keeps rounding from accumulating over input changes.
    pub theta0_lo: f64,
    /// θ̇ at `t0`, rad/s.
    pub omega0: f64,
    /// θ̈ at `t0`, rad/s².
    pub alpha0: f64,
    /// Total pole a_t = a + viscous, 1/s.
    pub a: f64,
    /// Coulomb direction s (−1, 0, +1); f = F_c·s.
    pub dir: f64,
    /// Instant at which θ̇ passes zero (θ's extremum), or +∞.
    pub t_turn: f64,
    /// End of the piece: the Coulomb stop (= `t_turn`) or +∞.
    pub t_end: f64,
}

impl Piece {
    /// θ(t) − θ0 for t ≥ t0 (clamped at t0).
    pub fn delta_theta(&self, t: f64) -> f64 {
        let tau = (t - self.t0).max(0.0);
        let (_, p2) = phi12(self.a, tau);
        self.omega0 * tau + self.alpha0 * p2
    }
    /// θ(t), rad.
    pub fn theta_at(&self, t: f64) -> f64 {
        self.theta0 + (self.theta0_lo + self.delta_theta(t))
    }
    /// θ(t) as an unevaluated sum hi + lo (hi = θ(t) rounded, lo its error).
    pub fn theta_split(&self, t: f64) -> (f64, f64) {
        let d = self.theta0_lo + self.delta_theta(t);
        let s = self.theta0 + d;
        let bp = s - self.theta0;
        (s, (self.theta0 - (s - bp)) + (d - bp))
    }
    /// [`theta_split`](Self::theta_split) and [`omega_at`](Self::omega_at)
    /// at t with one evaluation of φ1, φ2 (the same expressions).
    pub fn split_state_at(&self, t: f64) -> ((f64, f64), f64) {
        let tau = (t - self.t0).max(0.0);
        let (p1, p2) = phi12(self.a, tau);
        let d = self.theta0_lo + (self.omega0 * tau + self.alpha0 * p2);
        let s = self.theta0 + d;
        let bp = s - self.theta0;
        let split = (s, (self.theta0 - (s - bp)) + (d - bp));
        (split, self.omega0 + self.alpha0 * p1)
    }
    /// θ̇(t), rad/s.
    pub fn omega_at(&self, t: f64) -> f64 {
        let (p1, _) = phi12(self.a, (t - self.t0).max(0.0));
        self.omega0 + self.alpha0 * p1
    }
    /// (θ, θ̇) at t.
    pub fn state_at(&self, t: f64) -> (f64, f64) {
        let tau = (t - self.t0).max(0.0);
        let (p1, p2) = phi12(self.a, tau);
        (
            self.theta0 + (self.theta0_lo + (self.omega0 * tau + self.alpha0 * p2)),
            self.omega0 + self.alpha0 * p1,
        )
    }
    /// θ̈(t) = α0·e^{−a(t−t0)}, rad/s².
    pub fn alpha_at(&self, t: f64) -> f64 {
        let (p1, _) = phi12(self.a, (t - self.t0).max(0.0));
        self.alpha0 * (1.0 - self.a * p1)
    }
    /// True when θ never changes on this piece (at rest with no net force).
    pub fn is_static(&self) -> bool {
        self.omega0 == 0.0 && self.alpha0 == 0.0
    }
}

/// Time after which θ̇ = ω0 + α0·φ1(τ) reaches zero, if it does.
fn zero_velocity_after(a: f64, omega0: f64, alpha0: f64) -> Option<f64> {
    if omega0 == 0.0 || omega0 * alpha0 >= 0.0 {
        return None;
    }
    let r = -omega0 / alpha0; // > 0
    let x = a * r;
    if x >= 1.0 {
        return None; // decays towards a terminal velocity of the same sign
    }
    Some(if x < 1e-4 {
        // −ln(1 − x)/x = 1 + x/2 + x²/3 + x³/4 + …
        r * (1.0 + x * (0.5 + x * (1.0 / 3.0 + x * 0.25)))
    } else {
        -(-x).ln_1p() / a
    })
}

/// The plant solved event by event (see the module docs).
#[derive(Debug, Clone)]
pub struct EventPlant {
    a: f64,
    b: f64,
    fc: f64,
    v: f64,
    t: f64,
    cur: Piece,
    nxt: Option<Piece>,
}

impl EventPlant {
    /// A plant at t = 0 in state (`theta0`, `omega0`) with input 0.
    /// `cfg.u_max` and `cfg.substeps` are validated but not used.
    pub fn new(cfg: &PlantConfig) -> Result<Self, String> {
        cfg.validate()?;
        let mut p = Self {
            a: cfg.a + cfg.viscous,
            b: cfg.b,
            fc: cfg.coulomb,
            v: 0.0,
            t: 0.0,
            cur: Piece {
                t0: 0.0,
                theta0: cfg.theta0,
                theta0_lo: 0.0,
                omega0: cfg.omega0,
                alpha0: 0.0,
                a: cfg.a + cfg.viscous,
                dir: 0.0,
                t_turn: f64::INFINITY,
                t_end: f64::INFINITY,
            },
            nxt: None,
        };
        p.rebase(0.0, (cfg.theta0, 0.0), cfg.omega0);
        Ok(p)
    }

    /// Builds the pieces of the current input from (θ, θ̇) at t.
    fn rebase(&mut self, t: f64, theta: (f64, f64), omega: f64) {
        let (cur, nxt) = self.pieces_from(t, theta, omega);
        self.cur = cur;
        self.nxt = nxt;
    }

    fn rest_piece(&self, t: f64, theta: (f64, f64)) -> Piece {
        let (dir, alpha0) = if self.fc > 0.0 && self.v.abs() <= self.fc {
            (0.0, 0.0) // sticks
        } else {
            let s = if self.fc > 0.0 { self.v.signum() } else { 0.0 };
            (s, self.b * (self.v - self.fc * s))
        };
        Piece {
            t0: t,
            theta0: theta.0,
            theta0_lo: theta.1,
            omega0: 0.0,
            alpha0,
            a: self.a,
            dir,
            t_turn: f64::INFINITY,
            t_end: f64::INFINITY,
        }
    }

    fn pieces_from(&self, t: f64, theta: (f64, f64), omega: f64) -> (Piece, Option<Piece>) {
        if omega == 0.0 {
            return (self.rest_piece(t, theta), None);
        }
        let s = if self.fc > 0.0 { omega.signum() } else { 0.0 };
        let alpha0 = self.b * (self.v - self.fc * s) - self.a * omega;
        let t_turn = zero_velocity_after(self.a, omega, alpha0).map_or(f64::INFINITY, |d| t + d);
        let mut p = Piece {
            t0: t,
            theta0: theta.0,
            theta0_lo: theta.1,
            omega0: omega,
            alpha0,
            a: self.a,
            dir: s,
            t_turn,
            t_end: f64::INFINITY,
        };
        if self.fc > 0.0 && t_turn.is_finite() {
            p.t_end = t_turn;
            let stop = p.theta_split(t_turn);
            return (p, Some(self.rest_piece(t_turn, stop)));
        }
        (p, None)
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        self.t
    }
    /// θ at [`time`](Self::time), rad.
    pub fn theta(&self) -> f64 {
        self.cur.theta_at(self.t)
    }
    /// θ̇ at [`time`](Self::time), rad/s.
    pub fn omega(&self) -> f64 {
        self.cur.omega_at(self.t)
    }
    /// The input v now applied, V.
    pub fn input(&self) -> f64 {
        self.v
    }
    /// θ̈ now, rad/s² (0 while stuck).
    pub fn acceleration(&self) -> f64 {
        self.cur.alpha_at(self.t)
    }
    /// The piece in force at [`time`](Self::time).
    pub fn current_piece(&self) -> &Piece {
        &self.cur
    }
    /// The piece after the current one's Coulomb stop, if it has one.
    pub fn following_piece(&self) -> Option<&Piece> {
        self.nxt.as_ref()
    }
    /// The piece in force at t (t ≥ [`time`](Self::time), not checked:
    /// this is the hot path of the encoder).
    pub fn piece_at(&self, t: f64) -> &Piece {
        match &self.nxt {
            Some(n) if t >= self.cur.t_end => n,
            _ => &self.cur,
        }
    }

    fn check_time(&self, what: &str, t: f64) {
        assert!(
            t.is_finite() && t >= self.t,
            "EventPlant::{what}: t must be finite and >= time() = {}, got {t}",
            self.t
        );
    }

    /// Applies input v (V) from [`time`](Self::time) on.
    ///
    /// # Panics
    /// If v is not finite.
    pub fn set_input(&mut self, v: f64) {
        assert!(
            v.is_finite(),
            "EventPlant::set_input: v must be finite, got {v}"
        );
        let (theta, mut omega) = self.cur.split_state_at(self.t);
        if self.cur.dir * omega < 0.0 {
            omega = 0.0; // rounding just before a stop, or stuck
        }
        self.v = v;
        self.rebase(self.t, theta, omega);
    }

    /// Moves the clock to t, exactly (passing any Coulomb stop on the way).
    ///
    /// # Panics
    /// If t is not finite or earlier than [`time`](Self::time).
    pub fn advance_to(&mut self, t: f64) {
        self.check_time("advance_to", t);
        if t >= self.cur.t_end {
            if let Some(n) = self.nxt.take() {
                self.cur = n;
            }
        }
        self.t = t;
    }

    /// (θ, θ̇) at t without moving the clock.
    ///
    /// # Panics
    /// If t is not finite or earlier than [`time`](Self::time).
    pub fn state_at(&self, t: f64) -> (f64, f64) {
        self.check_time("state_at", t);
        self.piece_at(t).state_at(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_expm1_forms_meet_at_the_switch() {
        // both branches vs the naive closed form at x = 1 ± ε, where the naive one is accurate
        for (a, tau) in [(2.0, 0.5 - 1e-12), (2.0, 0.5 + 1e-12), (0.5, 3.0)] {
            let (p1, p2) = phi12(a, tau);
            let e = (-a * tau).exp();
            assert!((p1 - (1.0 - e) / a).abs() < 1e-14, "{a} {tau}");
            assert!(
                (p2 - (a * tau - 1.0 + e) / (a * a)).abs() < 1e-13,
                "{a} {tau}"
            );
        }
        // a = 0: the double integrator
        assert_eq!(phi12(0.0, 3.0), (3.0, 4.5));
    }

    /// The series as first written (one loop, every division): the
    /// reference for [`series12`].
    fn series12_loop(x: f64) -> (f64, f64) {
        let (mut g1, mut g2) = (1.0, 0.5);
        let mut term = 1.0;
        for k in 1..40 {
            term *= -x / k as f64;
            let t1 = term / (k + 1) as f64;
            let t2 = t1 / (k + 2) as f64;
            g1 += t1;
            g2 += t2;
            if t1.abs() <= 1e-18 * g1 {
                break;
            }
        }
        (g1, g2)
    }

    #[test]
    fn series_with_its_first_terms_written_out_is_the_loop_bit_for_bit() {
        let mut xs = vec![0.0, -0.0, 1.0, 0.5, 0.25, 1e-300, f64::MIN_POSITIVE / 3.0];
        let mut rng = fastrand::Rng::with_seed(0x2545_f491_4f6c_dd1d);
        // magnitudes from 1e-20 to 1 (the plant's a·τ is ~1e-8)
        xs.extend((0..200_000).map(|_| 10f64.powf(-20.0 * rng.f64())));
        for x in xs {
            let (a, b) = (series12(x), series12_loop(x));
            assert!(
                a.0.to_bits() == b.0.to_bits() && a.1.to_bits() == b.1.to_bits(),
                "x = {x:e}: {a:?} vs {b:?}"
            );
        }
    }

    #[test]
    fn stop_instant_series_matches_log_form() {
        // a·r = 4e-4 (log branch) and 4e-6 (series branch) vs the plain log form
        for a in [1e-3, 1e-5] {
            let (w, al) = (2.0, -5.0);
            let d = zero_velocity_after(a, w, al).unwrap();
            let w_inf = (al + a * w) / a; // u/a
            let exact = ((w - w_inf) / (-w_inf)).ln() / a;
            assert!((d - exact).abs() < 1e-10 * exact, "a={a}: {d} vs {exact}");
        }
        assert_eq!(zero_velocity_after(0.0, 2.0, -5.0), Some(0.4));
        assert_eq!(zero_velocity_after(0.0, 2.0, 5.0), None);
    }
}
