//! The switching surfaces of the bounded law, and their derivation.
//!
//! # Setting
//!
//! As in SPEC §3, with the controller's integrator z = e3 the error obeys
//!
//! ```text
//!   ė1 = e2,   ė2 = e3,   ė3 = ν,   |ν| ≤ k,          target (0, 0, 0)
//! ```
//!
//! For a step reference (ṙ = r̈ = 0) e2 = −θ̇ and e3 = −θ̈, so the drive's
//! limits are bounds on the error state:
//!
//! ```text
//!   |e3| ≤ A   (acceleration: A ≤ b·5.5 V − a·V, what the driver can give)
//!   |e2| ≤ V   (velocity: V ≤ the core's max_speed_rad_s)
//! ```
//!
//! The time-optimal rest-to-rest move under the three bounds (Pontryagin
//! with state constraints; the profile Ruckig computes) has seven segments,
//! here for r > 0 in the plant's jerk:
//!
//! ```text
//!  θ⃛:  +k │ 0  │ −k │   0    │ −k │ 0  │ +k
//!  θ̈:  ↗A  │ A  │ ↘0 │   0    │ ↘−A│ −A │ ↗0
//!  θ̇:  ↗   │ ↗  │ ↗V │   V    │ ↘  │ ↘  │ ↘0
//!       T1   T2   T1     T4     T1   T2   T1      T1 = A/k
//! ```
//!
//! A hold segment (T2: acceleration at its bound, T4: velocity at its
//! bound) vanishes when its bound is not reached; with both gone the
//! profile is the JCTOC's 3-segment one (t_s1, 3·t_s1, 4·t_s1).
//!
//! # 1. The second-order problem and the curve E2
//!
//! Bring (y, e3) = (e2 − v*, e3) to (0, 0) for a target error velocity v*,
//! with |ν| ≤ k and |e3| ≤ A: a double integrator whose "velocity" e3 is
//! bounded.  Its last arc is ν = const from e3 to 0 ending at y = 0, the
//! curve
//!
//! ```text
//!   y = E2(e3) = −e3·|e3|/(2k)
//! ```
//!
//! along which |e3| only decreases, so the bound A never touches it: E2 is
//! the JCTOC's.  Off the curve ρ = −sgn(y − E2(e3)) until |e3| = A, then
//! ν = 0 (a hold) until the curve is met.  A adds a hold, nothing else.
//!
//! # 2. The surface E1_A
//!
//! E1_A(e2, e3) is the e1 from which the maneuver of §1 with v* = 0 ends at
//! e1 = 0: E1_A = −Δe1, the displacement of e1 during the maneuver.  Let
//! σ = sgn(e2 − E2(e3)) (σ = sgn(e3) on the curve).  The maneuver first
//! applies ν = −σk; along it e2 + σ·e3²/(2k) is constant (its derivative is
//! e3 + σ·e3·(−σk)/k = 0), and it meets the curve, e2 = σ·e3p²/(2k), at
//!
//! ```text
//!   e3p² = w = e3²/2 + σ·k·e2          (the peak |e3| of the maneuver)
//! ```
//!
//! * √w ≤ A: no hold.  The displacement is the JCTOC's, and
//!   E1_A = E1 = −(1/k²)·[e3³/3 + σ·k·e2·e3 + σ·w^{3/2}] (SPEC §3) — the
//!   same function, so the law reduces exactly to the JCTOC.
//! * √w > A (and |e3| ≤ A): three arcs, each a polynomial, whose durations
//!   follow from the invariant above:
//!
//! ```text
//!   (a) ν = −σk,  Ta = (A + σ·e3)/k        e3 → −σA,
//!                 e2a = e2 + e3·Ta − σk·Ta²/2
//!   (b) ν = 0,    Tb = (w − A²)/(k·A)      e3 = −σA held, e2 → σA²/(2k)
//!   (c) ν = +σk,  Tc = A/k                 e3 → 0 on the curve, e2 → 0
//!   Δa = e2·Ta + e3·Ta²/2 − σk·Ta³/6
//!   Δb = e2a·Tb − σA·Tb²/2
//!   Δc = σ·A³/(6k²)
//!   E1_A = −(Δa + Δb + Δc)
//! ```
//!
//!   (Tb: at the end of (a) the invariant gives e2a = σ(w − A²/2)/k, and
//!   e2 falls at the rate σA to σA²/(2k).)  At √w = A, Tb = 0 and
//!   Ta = (√w + σe3)/k: the two branches join continuously.
//! * |e3| > A (only from an arbitrary start, the law never goes there): an
//!   arc ν = −sgn(e3)·k of length (|e3| − A)/k comes first (the
//!   acceleration clamp of §4 forces it), then the cases above from its end.
//!
//! # 3. The velocity bound
//!
//! The maneuver of §1 with v* = ṙ − V (plant velocity +V) gives at each
//! state the jerk ρ_lo that makes e2 arrive exactly at v* with e3 = 0 at
//! the latest moment; anything below it overspeeds, so it is a lower bound
//! on ρ.  With v* = ṙ + V it gives the upper bound ρ_hi.  Far from the
//! bound ρ_lo = −1 and ρ_hi = +1 (no constraint).  On its curve (within
//! the band 2·|e3|·h, as the JCTOC's E2 band) the bound is
//! −sat(e3/(k·h)): the jerk that ends e3 at 0 within the sub-step, which
//! holds the velocity (segment T4).  The two bounds cannot cross: they
//! would need e2 − E2(e3) ≤ ṙ − V and ≥ ṙ + V at once.
//!
//! # 4. The acceleration bound
//!
//! A clamp per sub-step of length h: ρ ∈ [(r̈ − A − e3)/(k·h),
//! (r̈ + A − e3)/(k·h)] ∩ [−1, 1], so the sub-step's e3 cannot pass ±A; at
//! |e3| = A it gives ρ = 0, the holds (segments T2).
//!
//! # 5. The law, and why the rest-to-rest move is the 7-segment one
//!
//! ```text
//!   ρ0  = −sgn(e1 − E1_A)            off the E1_A surface (band as JCTOC's)
//!       = JCTOC levels 1–3           on it (E2 curve, final curve, Ω / S)
//!   ρ   = clamp(clamp(ρ0, ρ_lo, ρ_hi), acceleration bounds of §4)
//! ```
//!
//! From rest with e1 = r > 0: ρ0 = −1 (T1 of plant jerk +k) until e3 = −A,
//! held by §4 (T2) while e1 > E1_A.  If the velocity bound is reached first
//! ρ_lo = +1 brings e3 to 0 exactly at e2 = −V (T1), then holds (T4) until
//! e1 = E1_A(−V, 0); along the ρ = +1 arc e1 − E1_A is constant (that arc
//! is the maneuver of §2 itself), so the bound never delays the switch.
//! On the surface the level-1 rule gives +1 up to e3 = +A (T1), held (T2),
//! then on the E2 curve −1 to the origin (T1).  If the velocity bound is
//! not reached, the switch from −A comes from E1_A directly; if neither
//! bound is reached every clamp is inactive and ρ is the JCTOC's, bit for
//! bit.  The Ω box / S-plane end game is kept unchanged: it acts only on
//! the final arc, where |e3| ≤ A already and S has the sign of e3 (SPEC §3),
//! and the acceleration clamp still applies inside it.
//!
//! # Limits
//! * E1_A assumes the braking maneuver does not itself overspeed; from an
//!   arbitrary start where it would (|e2| near V and e3 pushing further),
//!   the velocity bound overrides and re-planning corrects the arrival,
//!   which is then not time optimal.
//! * For a moving reference the clamps bound the plant (θ̇ = ṙ − e2,
//!   θ̈ = r̈ − e3), but E1_A treats the bounds as symmetric about e3 = 0.

use crate::jctoc::{big_e1, big_e2, sigma};

/// E1_A(e2, e3): the e1 from which the bounded second-order maneuver
/// (module doc §2) ends at the origin.  Equals [`big_e1`] (bit for bit)
/// when the maneuver's peak |e3| = √w ≤ A and |e3| ≤ A.
pub fn big_e1_lim(e2: f32, e3: f32, k: f32, amax: f32) -> f32 {
    if libm::fabsf(e3) > amax {
        // arc ν = −sgn(e3)·k back to the bound, then the rest
        let s = if e3 > 0.0 { 1.0 } else { -1.0 };
        let t0 = (libm::fabsf(e3) - amax) / k;
        let d0 = e2 * t0 + e3 * t0 * t0 * 0.5 - s * k * t0 * t0 * t0 / 6.0;
        let e2b = e2 + e3 * t0 - s * k * t0 * t0 * 0.5;
        return big_e1_lim(e2b, s * amax, k, amax) - d0;
    }
    let s = sigma(e2, e3, k);
    let w = 0.5 * e3 * e3 + s * k * e2;
    if w <= amax * amax {
        return big_e1(e2, e3, k);
    }
    let ta = (amax + s * e3) / k;
    let e2a = e2 + e3 * ta - s * k * ta * ta * 0.5;
    let tb = (w - amax * amax) / (k * amax);
    let da = e2 * ta + e3 * ta * ta * 0.5 - s * k * ta * ta * ta / 6.0;
    let db = e2a * tb - s * amax * tb * tb * 0.5;
    let dc = s * amax * amax * amax / (6.0 * k * k);
    -(da + db + dc)
}

/// The jerk (ρ ∈ [−1, 1]) of the second-order maneuver that brings e2 to
/// `target` with e3 = 0 (module doc §1, §3): −sgn(e2 − target − E2(e3))
/// off the curve, −sat(e3/(k·h)) within the band 2·|e3|·h of it.
pub fn rho_to_velocity(e2: f32, e3: f32, target: f32, k: f32, h: f32) -> f32 {
    let d = (e2 - target) - big_e2(e3, k);
    if libm::fabsf(d) > 2.0 * libm::fabsf(e3) * h {
        if d > 0.0 {
            -1.0
        } else {
            1.0
        }
    } else {
        (-e3 / (k * h)).clamp(-1.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Simulates the bounded second-order maneuver from first principles
    /// (small exact constant-jerk steps of the rule "ν = −σk, held at
    /// |e3| = A, until the curve is crossed, then ν = +σk until e3 = 0")
    /// and returns its displacement of e1.
    fn simulate(mut e2: f64, mut e3: f64, k: f64, a: f64) -> f64 {
        let dt = 1e-7;
        let curve = |e2: f64, e3: f64| e2 + e3 * e3.abs() / (2.0 * k);
        let s0 = curve(e2, e3).signum();
        let mut x1 = 0.0f64;
        let mut phase_c = false;
        loop {
            if !phase_c && curve(e2, e3).signum() != s0 {
                phase_c = true;
            }
            if phase_c && e3 * s0 >= 0.0 {
                return x1;
            }
            let nu = if phase_c {
                s0 * k
            } else if e3 * -s0 >= a {
                0.0
            } else {
                -s0 * k
            };
            x1 += e2 * dt + e3 * dt * dt / 2.0 + nu * dt * dt * dt / 6.0;
            e2 += e3 * dt + nu * dt * dt / 2.0;
            e3 += nu * dt;
            if !phase_c && e3 * -s0 > a {
                e3 = -s0 * a;
            }
        }
    }

    #[test]
    fn unbounded_branch_is_the_jctoc_surface() {
        for &(e2, e3) in &[(-3.0f32, 10.0f32), (5.0, -40.0), (-0.2, 0.0), (1.0, 3.0)] {
            assert_eq!(big_e1_lim(e2, e3, 1024.0, 1e6), big_e1(e2, e3, 1024.0));
        }
    }

    #[test]
    fn bounded_branch_matches_a_simulated_maneuver() {
        // k = 1e5, A = 700: states where the maneuver holds at ±A
        let (k, a) = (1e5f64, 700.0f64);
        for &(e2, e3) in &[
            (-150.0f64, 0.0f64),
            (-60.0, -500.0),
            (80.0, 300.0),
            (-20.0, 650.0),
        ] {
            let want = -simulate(e2, e3, k, a);
            let got = big_e1_lim(e2 as f32, e3 as f32, k as f32, a as f32) as f64;
            assert!(
                (got - want).abs() <= 2e-3 * want.abs().max(1e-3),
                "({e2}, {e3}): E1_A {got} vs simulated {want}"
            );
        }
    }

    #[test]
    fn bounded_branch_joins_continuously() {
        // √w = A exactly at e3 = 0, e2 = −A²/k (σ = −1)
        let (k, a) = (1e5f32, 700.0f32);
        let e2 = -a * a / k;
        let lo = big_e1_lim(e2 * 0.9999, 0.0, k, a);
        let hi = big_e1_lim(e2 * 1.0001, 0.0, k, a);
        assert!((lo - hi).abs() < 1e-3 * lo.abs(), "{lo} vs {hi}");
    }

    #[test]
    fn outside_the_bound_prepends_the_return_arc() {
        // from e3 = A + k·t0 the arc back to A takes t0; compare with the
        // state reached at its end (first principles)
        let (k, a) = (1e5f32, 700.0f32);
        let (e2, t0) = (50.0f32, 1e-3f32);
        let e3 = a + k * t0;
        let e2b = e2 + e3 * t0 - k * t0 * t0 / 2.0;
        let d0 = e2 * t0 + e3 * t0 * t0 / 2.0 - k * t0 * t0 * t0 / 6.0;
        let want = big_e1_lim(e2b, a, k, a) - d0;
        assert!((big_e1_lim(e2, e3, k, a) - want).abs() < 1e-4 * want.abs());
    }

    #[test]
    fn velocity_rule_far_on_and_past_the_curve() {
        let (k, h) = (1e5f32, 3e-6f32);
        // far below the bound, e3 = 0: no constraint (−1 for a lower bound)
        assert_eq!(rho_to_velocity(0.0, 0.0, -190.0, k, h), -1.0);
        // on the target with e3 = 0: hold
        assert_eq!(rho_to_velocity(-190.0, 0.0, -190.0, k, h), 0.0);
        // past it: push back
        assert_eq!(rho_to_velocity(-191.0, 0.0, -190.0, k, h), 1.0);
        // e3 = −500 with e2 such that stopping now lands at −190 − 1: brake
        let e3 = -500.0f32;
        let e2 = -190.0 + e3 * e3 / (2.0 * k) - 1.0;
        assert_eq!(rho_to_velocity(e2, e3, -190.0, k, h), 1.0);
    }
}
