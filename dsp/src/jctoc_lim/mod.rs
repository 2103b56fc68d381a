//! JCTOC that knows the drive's limits: time-optimal under jerk k,
//! acceleration A and velocity V bounds.
//!
//! ```text
//!            e1,e2 (measured)      ┌──────── plan over the coming Ts (N sub-steps) ────────┐
//!  r ──►(−)──────────────────────► │ ρ0 = −sgn(e1 − E1_A(e2,e3))   or JCTOC levels 1–3     │
//!  θ,θ̇ ──┘      e3 = z (own state) │ ρ  = clamp(ρ0, ρ_lo(V), ρ_hi(V)), clamp to |e3| ≤ A   │
//!                                  │ integrate ė1=e2, ė2=e3, ė3=k·ρ exactly per sub-step   │
//!                                  └───────┬───────────────────────────────────────────────┘
//!                                          │ ν = Δz/Ts,  z ← z + Δz,  z̄ = (1/Ts)∫e3
//!                                          ▼
//!                            u* = (a·θ̇ + r̈ − z̄)/b   ──► ZOH ──► plant
//! ```
//!
//! The thesis's JCTOC ([`crate::jctoc`]) bounds the jerk only: above
//! k ≈ 30 000 rad/s³ at r = 2 rad its peak effort k·t_s1/b exceeds the
//! driver's ±5.5 V and the step overshoots.  This law also bounds the plant's
//! acceleration |θ̈| ≤ A and velocity |θ̇| ≤ V, and is time optimal under the
//! three bounds: the rest-to-rest move is the 7-segment profile (jerk ±k,
//! acceleration held at ±A, velocity held at V).  The switching surfaces and
//! why they give that profile: [`surface`] (the derivation).
//!
//! # Rules
//! * Parameters ([`JctocLimParams`]): k finite > 0; A finite > 0 and at most
//!   b·5.5 V − a·V (what the driver can give at full speed); V finite > 0
//!   and at most [`CORE_MAX_SPEED_RAD_S`] (the core counts no faster);
//!   λ and the sub-steps as the JCTOC's.  Each error names the parameter.
//! * Defaults ([`JctocLimParams::for_drive`]): A = (1 − [`A_MARGIN`])·b·5.5 V,
//!   V = (1 − [`V_MARGIN`])·200 rad/s.  The 35 % acceleration margin is
//!   what the observer may need.  A plant whose gain is 20 % below the
//!   model's, with the IDOB (ωn), follows the commanded acceleration as
//!   0.8·(s + ωn)/(s + 0.8·ωn): each reversal of the acceleration from −A
//!   to +A leaves a velocity deficit of 2A·0.2/(0.8·ωn) = 0.005·A s
//!   (ωn = 100 rad/s) that braking must make up above A, within the
//!   plant's 0.8·b·5.5 V, in the braking time √(r/A) of a short move
//!   (r = 2 rad): that needs 0.005·A^{3/2}/√2 ≤ 0.8·b·5.5 − A, which holds
//!   for A = 0.65·b·5.5 V = 645 rad/s² (58 ≤ 149 rad/s²) and fails for
//!   0.75·b·5.5 V (72 > 50).  The reserve above A is used only to recover
//!   (below).  The 5 % velocity margin keeps a mismatched plant's overshoot
//!   of V below the core's overspeed limit.
//! * Braking margin: E1_A is planned with A_s = (1 − [`BRAKE_MARGIN`])·A
//!   while the clamp allows A, so a switch that sampling or f32 rounding
//!   made late (the state just past the surface) is made up within A: the
//!   level-0 rule then raises |e3| above A_s, and the state slides on the
//!   surface with a mean |e3| ≈ A_s.  It costs about 1 % of the braking
//!   time.
//! * Recovery: when the state is past the E1_A surface on the braking side
//!   by more than the band plus [`RECOVERY_E1`] (4 counts) — the plant has
//!   fallen behind the plan, which a nominal plant never does — braking may
//!   use the drive's whole b·5.5 V − a·V instead of A.
//! * Sampled time: the JCTOC's plan (sub-steps integrated exactly,
//!   sample-averaged jerk ν = Δz/Ts, z̄ in u*); the clamps give fractional
//!   ρ ∈ [−1, 1] per sub-step, so |ν| ≤ k and the plan's |e3| ≤ A hold in
//!   every sub-step, hence |z̄| ≤ A.
//! * Unsaturated (the move never reaches A or V, with a sub-step of
//!   margin), ρ is [`Jctoc::rho_at`]'s bit for bit and the law's outputs
//!   equal the JCTOC's exactly.
//! * The bounds are on the plant: θ̇ = ṙ − e2 ∈ [−V, V], θ̈ = r̈ − e3 ∈ [−A, A].
//!
//! # Plant-gain mismatch (±20 %)
//!
//! The law owns e3 = z and never measures it, so a plant of gain g·b
//! behind an observer, which follows the plan as
//! G(s) = g·(s + ωn)/(s + g·ωn) (IDOB), makes it switch on a wrong e3
//! (measured with the IDOB at 100 rad/s: 34–60 counts of overshoot at
//! k = 30 000, 1736 at r = 2 with the weaker plant, 8.5 at k = 10⁵).  What
//! is used: the plant-gain estimate of [`gain`], which the controller turns
//! on for this law with an observer ([`crate::controller::Controller::with_gain_estimate`]):
//! the observer's disturbance signal regressed on the applied voltage gives
//! ĝ, the output is divided by ĝ and the observer told ĝ·u_a, so plant,
//! observer and law see the nominal loop again (measured: ≤ 0.01 count on
//! the whole grid, t_f as nominal).  Weighed and not used:
//! * a larger acceleration margin: the 35 % of A already covers the
//!   steady 1.25× effort of the weaker plant (4.47 V at A); the overshoot
//!   comes from the lag on the ramps, not from the level;
//! * a braking reserve (jerk or acceleration below the bounds): it helps
//!   the weaker plant only, and a 20 % jerk reserve on the braking half
//!   lengthens its jerk phases (2·A/k = 43 ms) by 1/0.8: ≈ 8 % of t_f at
//!   r = 2, k = 30 000 (estimated from the profile), outside the 1.05 ×
//!   budget;
//! * a linear end game: the error arises on the final arc, 1700 counts
//!   before the target, far outside any Ω box;
//! * the observer's bandwidth: ωn = 300 rad/s still leaves 27 counts;
//! * using the observer's residual w = ∫(d − d̂) as the e3 the plan did not
//!   see: planning from the measured e3 = z + δ fixes the stronger plant
//!   (≤ 0.2 count) but rings with the weaker one (380 counts), and folding
//!   δ's predicted decay into (e1, e2) gives the law a direct feed-through
//!   of its own jerk and limit-cycles (up to 300 counts).

pub mod gain;
pub mod surface;
#[cfg(test)]
mod tests;

pub use surface::{big_e1_lim, rho_to_velocity};

use crate::jctoc::{big_e2, Jctoc, JctocTrace, Mode, Reference};
use crate::params::{self, JctocParams, Model, ParamError, U_MAX};

/// The fastest motion the core counts, rad/s: `max_speed_rad_s` of the
/// core's default configuration (`jcservo_model::config::CoreConfig`).
pub const CORE_MAX_SPEED_RAD_S: f32 = 200.0;
/// Share of the driver's acceleration b·5.5 V kept back for the observer.
pub const A_MARGIN: f32 = 0.35;
/// Share of [`CORE_MAX_SPEED_RAD_S`] kept back against overspeed.
pub const V_MARGIN: f32 = 0.05;

/// Design parameters of the bounded JCTOC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JctocLimParams {
    /// k (admissible jerk), λ (S-plane pole) and sub-steps, as the JCTOC's.
    pub base: JctocParams,
    /// A, admissible acceleration, rad/s².
    pub amax: f32,
    /// V, admissible velocity, rad/s.
    pub vmax: f32,
}

impl JctocLimParams {
    /// Checked constructor (rules in the module doc) for the model `m`.
    pub fn new(base: JctocParams, amax: f32, vmax: f32, m: &Model) -> Result<Self, ParamError> {
        if !(vmax.is_finite() && vmax > 0.0 && vmax <= CORE_MAX_SPEED_RAD_S) {
            return Err(ParamError {
                name: "vmax (admissible velocity)",
                rule: "finite, > 0 and <= 200 rad/s (the core's max_speed_rad_s)",
                got: vmax,
            });
        }
        let drive = m.b * U_MAX - m.a * vmax;
        if !(amax.is_finite() && amax > 0.0 && amax <= drive) {
            return Err(ParamError {
                name: "amax (admissible acceleration)",
                rule: "finite, > 0 and <= b*5.5 V - a*vmax (what the driver can give)",
                got: amax,
            });
        }
        Ok(Self { base, amax, vmax })
    }

    /// The drive's defaults for jerk k: λ = 10, default sub-steps,
    /// A = (1 − [`A_MARGIN`])·b·5.5 V, V = (1 − [`V_MARGIN`])·200 rad/s.
    pub fn for_drive(k: f32, m: &Model) -> Result<Self, ParamError> {
        let base = JctocParams::new(params::check_k(k)?, 10.0)?;
        Self::new(base, Self::default_amax(m), Self::default_vmax(), m)
    }

    /// Default A for the model: (1 − [`A_MARGIN`])·b·5.5 V.
    pub fn default_amax(m: &Model) -> f32 {
        (1.0 - A_MARGIN) * m.b * U_MAX
    }

    /// Default V: (1 − [`V_MARGIN`])·[`CORE_MAX_SPEED_RAD_S`].
    pub fn default_vmax() -> f32 {
        (1.0 - V_MARGIN) * CORE_MAX_SPEED_RAD_S
    }
}

/// The bounded JCTOC with its integrator state.
#[derive(Debug, Clone)]
pub struct JctocLim {
    p: JctocLimParams,
    m: Model,
    /// The unbounded law: levels 1–3 (E2 curve, final curve, Ω / S).
    base: Jctoc,
    z: f32,
    /// Recovery acceleration bound: the drive's b·5.5 V − a·V.
    a_rec: f32,
    /// Braking bound the surface is planned with: (1 − [`BRAKE_MARGIN`])·A.
    a_brake: f32,
    last: JctocTrace,
}

/// Share of A the braking surface keeps back, so that a switch made late by
/// sampling or f32 rounding is made up within A (2 %).
pub const BRAKE_MARGIN: f32 = 0.02;

/// How far past the E1_A surface (beyond its band) the state must be before
/// the law brakes with the drive's reserve above A, rad (4 counts).
pub const RECOVERY_E1: f32 = 4.0 * crate::sensor::RAD_PER_COUNT;

impl JctocLim {
    /// A bounded JCTOC for validated parameters; z starts at 0 (at rest).
    pub fn new(p: JctocLimParams, m: Model) -> Self {
        Self {
            p,
            m,
            base: Jctoc::new(p.base, m),
            z: 0.0,
            a_rec: libm::fmaxf(m.b * U_MAX - m.a * p.vmax, p.amax),
            a_brake: (1.0 - BRAKE_MARGIN) * p.amax,
            last: JctocTrace::default(),
        }
    }

    /// Checked constructor from raw numbers.
    pub fn from_raw(
        k: f32,
        amax: f32,
        vmax: f32,
        lambda: f32,
        substeps: u32,
        m: Model,
    ) -> Result<Self, ParamError> {
        let base = JctocParams::with_substeps(k, lambda, substeps)?;
        Ok(Self::new(JctocLimParams::new(base, amax, vmax, &m)?, m))
    }

    /// Parameters.
    pub fn params(&self) -> &JctocLimParams {
        &self.p
    }

    /// Integrator state z.
    pub fn z(&self) -> f32 {
        self.z
    }

    /// Back to rest (z = 0).
    pub fn reset(&mut self) {
        self.z = 0.0;
        self.last = JctocTrace::default();
    }

    /// Signals of the last sample (`big_e1` holds E1_A).
    pub fn trace(&self) -> &JctocTrace {
        &self.last
    }

    /// The continuous bounded law at one state with sub-step length h, for
    /// a reference moving at ṙ = `rd`, r̈ = `rdd`: (ρ, rule).
    pub fn rho_at(&self, e1: f32, e2: f32, e3: f32, h: f32, rd: f32, rdd: f32) -> (f32, Mode) {
        let (k, a, v) = (self.p.base.k, self.p.amax, self.p.vmax);
        let kh = k * h;
        // level 0 on E1_A (planned with the braking bound A_s), levels 1–3
        // as the JCTOC
        let a_s = self.a_brake;
        let d1 = e1 - big_e1_lim(e2, e3, k, a_s);
        let band1 = libm::fabsf(big_e1_lim(e2, e3 + kh, k, a_s) - big_e1_lim(e2, e3 - kh, k, a_s));
        let off = libm::fabsf(d1) > band1;
        let (rho0, mut mode) = if off {
            (if d1 > 0.0 { -1.0 } else { 1.0 }, Mode::E1Surface)
        } else {
            self.base.rho_on_e1(e1, e2, e3, h)
        };
        // recovery: past the surface by more than the band plus `RECOVERY_E1`
        // while braking (ρ0 pushes e2 toward 0: a plant that fell behind the
        // plan), the law may use the drive's reserve up to `a_rec`
        let a = if off && libm::fabsf(d1) > band1 + RECOVERY_E1 && rho0 * e2 < 0.0 {
            self.a_rec
        } else {
            a
        };
        // velocity: θ̇ = ṙ − e2 within ±V
        let lo = rho_to_velocity(e2, e3, rd - v, k, h);
        let hi = rho_to_velocity(e2, e3, rd + v, k, h);
        let mut rho = rho0.max(lo).min(hi);
        if rho != rho0 {
            mode = Mode::VelLimit;
        }
        // acceleration: θ̈ = r̈ − e3 within ±A, for the whole sub-step
        let alo = ((rdd - a - e3) / kh).clamp(-1.0, 1.0);
        let ahi = ((rdd + a - e3) / kh).clamp(-1.0, 1.0);
        let ra = rho.max(alo).min(ahi);
        if ra != rho {
            mode = Mode::AccLimit;
            rho = ra;
        }
        (rho, mode)
    }

    /// One control sample: measured θ (rad), θ̇ (rad/s) and the reference.
    /// Returns u* (V), before any observer and before the output clamp.
    pub fn step(&mut self, theta: f32, omega: f32, r: &Reference) -> f32 {
        let k = self.p.base.k;
        let ts = self.m.ts;
        let e1 = r.r - theta;
        let e2 = r.rd - omega;
        let z0 = self.z;
        let (rd, rdd) = (r.rd, r.rdd);
        let pl = crate::plan::plan(e1, e2, z0, k, ts, self.p.base.substeps, |x1, x2, x3, h| {
            self.rho_at(x1, x2, x3, h, rd, rdd)
        });
        self.z = pl.z1;
        let l = self.p.base.lambda;
        self.last = JctocTrace {
            e1,
            e2,
            e3: z0,
            big_e1: big_e1_lim(e2, z0, k, self.a_brake),
            big_e2: big_e2(z0, k),
            s: z0 + 2.0 * l * e2 + l * l * e1,
            rho: pl.rho_avg,
            nu: pl.nu,
            z: pl.z1,
            z_bar: pl.z_bar,
            mode: pl.mode,
        };
        (self.m.a * omega + r.rdd - pl.z_bar) / self.m.b
    }
}
