//! Jerk-constrained time-optimal control (JCTOC, thesis §3.2, SPEC §3).
//!
//! ```text
//!            e1,e2 (measured)      ┌────────────── plan over the coming Ts ─────────────┐
//!  r ──►(−)──────────────────────► │ N sub-steps of ė1=e2, ė2=e3, ė3=k·ρ(e1,e2,e3)      │
//!  θ,θ̇ ──┘      e3 = z (own state) │ from (e1, e2, z): Δz, ∫e3                          │
//!                                  └───────┬────────────────────────────────────────────┘
//!                                          │ ν = Δz/Ts,  z ← z + Δz,  z̄ = (1/Ts)∫e3
//!                                          ▼
//!                            u* = (a·θ̇ + r̈ − z̄)/b   ──► ZOH ──► plant
//! ```
//!
//! The controller owns the integrator state z (= e3, since with u* above the
//! plant's acceleration is θ̈ ≈ r̈ − z) and commands the jerk of the error,
//! ė3 = ν with |ν| ≤ k.
//!
//! # The switching law (continuous time)
//!
//! * E2(e3) = −e3·|e3|/(2k),   σ = sgn(e2 − E2)   (σ = sgn(e3) on the curve, +1 at e3 = 0)
//! * E1(e2,e3) = −(1/k²)·[e3³/3 + σ·k·e2·e3 + σ·(e3²/2 + σ·k·e2)^{3/2}]
//! * level 0: ρ = −sgn(e1 − E1) while off the E1 surface;
//! * level 1: on it, ρ = −sgn(e2 − E2) while off the E2 curve;
//! * level 2/3: on the final curve ρ = −sgn(e3) outside Ω, ρ = −sgn(S) inside Ω,
//!   S = e3 + 2λ·e2 + λ²·e1,
//!   Ω = {|e1| ≤ k·q³/(6λ³), |e2| ≤ k·q²/(2λ²), |e3| ≤ k·q/λ}, q = 3 − √3.
//!
//! # The sampled-time decision
//!
//! "= 0" never happens exactly in sampled time.  Each sample this module
//! integrates the continuous law above over the coming sample from the
//! measured state, with `substeps` sub-steps of length h = Ts/N (the triple
//! integrator is integrated exactly for the constant ρ of a sub-step), and
//! re-plans every sample.  "On a surface" means inside a band as wide as one
//! sub-step of jerk reversal moves the switching function:
//!
//! * band 1 = |E1(e2, e3 + k·h) − E1(e2, e3 − k·h)|,
//! * band 2 = |E2(e3 + k·h) − E2(e3 − k·h)| = 2·|e3|·h,
//!
//! so sliding along a surface follows the lower-level rule instead of
//! chattering across it.  What is applied:
//!
//! * ν = Δz/Ts, the sample-averaged jerk of the plan, |ν| ≤ k by construction
//!   (it is k times the mean of the sub-steps' ρ ∈ {−1, 0, +1});
//! * z ← z + ν·Ts, continuous (never jumps);
//! * z̄ = (1/Ts)·∫e3 dt over the plan, the mean error acceleration of the
//!   coming sample.  With a zero-order hold the plant's acceleration is
//!   constant over a sample, so applying z̄ (rather than the end value z)
//!   makes the sampled plant's e2 at the next sample equal the plan's, and
//!   successive z̄ differ by at most k·Ts (the plan's e3 is continuous with
//!   slope ≤ k), so the plant's jerk measured sample to sample is ≤ k.
//!
//! The mode reported is the level used by the first sub-step.
//!
//! # Limits
//! The law bounds jerk, not acceleration: the peak effort of a rest-to-rest
//! step is k·t_s1/b = k^{2/3}·(|r|/2)^{1/3}/b.  When that exceeds the driver's
//! ±5.5 V the plant cannot follow the plan and the step overshoots (measured
//! on the nominal plant, r = 2: 270 counts at k = 40000, 3100 counts at
//! k = 60000; k = 30000 needs 5.35 V and is fine).

use crate::params::{JctocParams, Model, ParamError};

// ---------------------------------------------------------------------------
// Types
// ---------------------------------------------------------------------------

/// Which rule decided ρ (at the first sub-step of the sample).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Off the E1 surface: ρ = −sgn(e1 − E1).
    #[default]
    E1Surface = 0,
    /// On the E1 surface, off the E2 curve: ρ = −sgn(e2 − E2).
    E2Curve = 1,
    /// On the final curve, outside Ω: ρ = −sgn(e3).
    Final = 2,
    /// On the final curve, inside Ω: ρ = −sgn(S).
    Omega = 3,
    /// At the target (opt-in [`Terminal`] mode): the linear law
    /// ν = −(λ_t⁴·∫e1 + 4λ_t³·e1 + 6λ_t²·e2 + 4λ_t·e3).
    Terminal = 4,
    /// [`crate::jctoc_lim`]: the acceleration bound |e3| ≤ A overrode ρ.
    AccLimit = 5,
    /// [`crate::jctoc_lim`]: the velocity bound |e2| ≤ V overrode ρ.
    VelLimit = 6,
}

/// The opt-in terminal mode: at the target the bang-bang law hands over to a
/// linear law, so sensor quantisation noise cannot keep re-triggering
/// full-jerk switching.
///
/// # Rules
/// * Enter when |e1| ≤ `e1_in`, |e2| ≤ `e2_in` and |e3| ≤ `e3_in`; leave
///   (back to the switching law) when |e1| > `e1_out` or |e2| > `e2_out`
///   (hysteresis: `*_out` ≥ `*_in`).
/// * Inside: ν = −(λ_t⁴·I + 4λ_t³·e1 + 6λ_t²·e2 + 4λ_t·e3), clamped to
///   ±k, with I = ∫e1 dt from 0 at entry — the error dynamics become a
///   quadruple pole at −λ_t.  The integral is what breaks stiction: without
///   it the law's static stiffness (e3 = −λ_t²·e1/3 for a triple pole) needs
///   ≈ 100 counts of error to push 0.05 V of Coulomb friction, and a plant
///   that stops a few counts off would wait for the DC-IDOB's slow ramp.
///   z integrates ν as always, so u* stays continuous at both hand-overs;
///   z̄ = z + ν·Ts/2.
/// * [`Terminal::for_encoder`] sizes the bands to a 2¹⁸-count encoder read
///   through [`crate::sensor::StateEstimator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terminal {
    /// Triple pole of the linear law, 1/s.
    pub lambda_t: f32,
    /// Entry band on |e1|, rad.
    pub e1_in: f32,
    /// Entry band on |e2|, rad/s.
    pub e2_in: f32,
    /// Entry band on |e3|, rad/s².
    pub e3_in: f32,
    /// Exit band on |e1|, rad (≥ `e1_in`).
    pub e1_out: f32,
    /// Exit band on |e2|, rad/s (≥ `e2_in`).
    pub e2_out: f32,
}

impl Terminal {
    /// Checked constructor: every value finite and > 0, exits ≥ entries.
    pub fn new(
        lambda_t: f32,
        (e1_in, e2_in, e3_in): (f32, f32, f32),
        (e1_out, e2_out): (f32, f32),
    ) -> Result<Self, ParamError> {
        let pos = |name: &'static str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(ParamError {
                    name,
                    rule: "finite and > 0",
                    got: v,
                })
            }
        };
        let t = Self {
            lambda_t: pos("lambda_t (terminal pole)", lambda_t)?,
            e1_in: pos("e1_in (terminal entry band)", e1_in)?,
            e2_in: pos("e2_in (terminal entry band)", e2_in)?,
            e3_in: pos("e3_in (terminal entry band)", e3_in)?,
            e1_out: pos("e1_out (terminal exit band)", e1_out)?,
            e2_out: pos("e2_out (terminal exit band)", e2_out)?,
        };
        if t.e1_out < t.e1_in {
            return Err(ParamError {
                name: "e1_out (terminal exit band)",
                rule: ">= e1_in",
                got: t.e1_out,
            });
        }
        if t.e2_out < t.e2_in {
            return Err(ParamError {
                name: "e2_out (terminal exit band)",
                rule: ">= e2_in",
                got: t.e2_out,
            });
        }
        Ok(t)
    }

    /// Bands for a 2¹⁸-count encoder read through the state estimator at
    /// its default bandwidth (velocity noise ≈ 1.4e-3 rad/s):
    /// λ_t = 100 s⁻¹ (half the estimator's 200), enter within 1 count,
    /// 0.01 rad/s (7× the velocity noise) and 2 rad/s²; leave beyond 3 counts
    /// or 0.05 rad/s (the estimate's position noise is a fraction of a
    /// count, so noise alone does not cross the 2-count hysteresis).
    ///
    /// Measured on the nominal plant (r = 2, k = 512..2048): the dither left
    /// in u drops from ≤ 0.026 V to 0.0033 V.  With 0.05 V Coulomb friction
    /// and the IDOB it is worse than the switching law alone (stick-slip
    /// hunting of ≈ 3 counts: the linear law and the observer ramp slowly
    /// through the stiction band), which is why it is opt-in.
    pub fn for_encoder() -> Self {
        let q = crate::sensor::RAD_PER_COUNT;
        Self {
            lambda_t: 100.0,
            e1_in: 1.0 * q,
            e2_in: 0.01,
            e3_in: 2.0,
            e1_out: 3.0 * q,
            e2_out: 0.05,
        }
    }
}

/// A reference trajectory sample: r, ṙ, r̈.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Position r, rad.
    pub r: f32,
    /// Velocity ṙ, rad/s.
    pub rd: f32,
    /// Acceleration r̈, rad/s².
    pub rdd: f32,
}

impl Reference {
    /// A constant (step) reference: ṙ = r̈ = 0.
    pub fn step(r: f32) -> Self {
        Self {
            r,
            rd: 0.0,
            rdd: 0.0,
        }
    }
}

/// Internal signals of one JCTOC sample, for traces.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JctocTrace {
    /// e1 = r − θ (measured), rad.
    pub e1: f32,
    /// e2 = ṙ − θ̇ (measured), rad/s.
    pub e2: f32,
    /// e3 as the controller knows it: its own z at the sample, rad/s².
    pub e3: f32,
    /// E1(e2, e3), rad.
    pub big_e1: f32,
    /// E2(e3), rad/s.
    pub big_e2: f32,
    /// S = e3 + 2λ·e2 + λ²·e1.
    pub s: f32,
    /// Sample-averaged ρ = ν/k ∈ [−1, 1].
    pub rho: f32,
    /// Sample-averaged commanded jerk ν = Δz/Ts, rad/s³.
    pub nu: f32,
    /// Integrator state z after the update, rad/s².
    pub z: f32,
    /// Mean planned e3 over the coming sample, used in u*, rad/s².
    pub z_bar: f32,
    /// Rule used at the first sub-step.
    pub mode: Mode,
}

/// The JCTOC law with its integrator state.
#[derive(Debug, Clone)]
pub struct Jctoc {
    p: JctocParams,
    m: Model,
    z: f32,
    // Ω box half-widths.
    om1: f32,
    om2: f32,
    om3: f32,
    last: JctocTrace,
    terminal: Option<Terminal>,
    in_terminal: bool,
    int_e1: f32,
}

// ---------------------------------------------------------------------------
// Switching functions
// ---------------------------------------------------------------------------

#[inline]
fn sgn(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// E2(e3) = −e3·|e3|/(2k).
#[inline]
pub fn big_e2(e3: f32, k: f32) -> f32 {
    -e3 * libm::fabsf(e3) / (2.0 * k)
}

/// σ = sgn(e2 − E2), with σ = sgn(e3) on the curve and +1 when both are 0.
#[inline]
pub fn sigma(e2: f32, e3: f32, k: f32) -> f32 {
    let d = e2 - big_e2(e3, k);
    if d > 0.0 || (d == 0.0 && e3 >= 0.0) {
        1.0
    } else {
        -1.0
    }
}

/// E1(e2, e3) = −(1/k²)·[e3³/3 + σ·k·e2·e3 + σ·(e3²/2 + σ·k·e2)^{3/2}].
#[inline]
pub fn big_e1(e2: f32, e3: f32, k: f32) -> f32 {
    let s = sigma(e2, e3, k);
    let w = max0(0.5 * e3 * e3 + s * k * e2);
    let w32 = w * libm::sqrtf(w);
    -(e3 * e3 * e3 / 3.0 + s * k * e2 * e3 + s * w32) / (k * k)
}

/// `libm::fmaxf(x, 0.0)` inline (its rule: the other argument for a NaN,
/// else the greater, x on a tie): the law's hot path calls it 96 times a
/// sample.
#[inline]
fn max0(x: f32) -> f32 {
    if x.is_nan() || x < 0.0 {
        0.0
    } else {
        x
    }
}

/// q = 3 − √3, the Ω box parameter.
pub const Q: f32 = 3.0 - 1.732_050_8;

impl Jctoc {
    /// A JCTOC for validated parameters and model; z starts at 0 (plant at rest).
    pub fn new(p: JctocParams, m: Model) -> Self {
        let (k, l) = (p.k, p.lambda);
        Self {
            p,
            m,
            z: 0.0,
            om1: k * Q * Q * Q / (6.0 * l * l * l),
            om2: k * Q * Q / (2.0 * l * l),
            om3: k * Q / l,
            last: JctocTrace::default(),
            terminal: None,
            in_terminal: false,
            int_e1: 0.0,
        }
    }

    /// The same law with the opt-in terminal mode (see [`Terminal`]).
    pub fn with_terminal(mut self, t: Terminal) -> Self {
        self.terminal = Some(t);
        self
    }

    /// The terminal mode, if enabled.
    pub fn terminal(&self) -> Option<&Terminal> {
        self.terminal.as_ref()
    }

    /// Checked constructor from raw numbers.
    pub fn from_raw(k: f32, lambda: f32, substeps: u32, m: Model) -> Result<Self, ParamError> {
        Ok(Self::new(
            JctocParams::with_substeps(k, lambda, substeps)?,
            m,
        ))
    }

    /// Parameters.
    pub fn params(&self) -> &JctocParams {
        &self.p
    }

    /// Integrator state z.
    pub fn z(&self) -> f32 {
        self.z
    }

    /// Back to rest (z = 0).
    pub fn reset(&mut self) {
        self.z = 0.0;
        self.in_terminal = false;
        self.int_e1 = 0.0;
        self.last = JctocTrace::default();
    }

    /// Signals of the last sample.
    pub fn trace(&self) -> &JctocTrace {
        &self.last
    }

    /// Ω box half-widths (e1, e2, e3).
    pub fn omega_box(&self) -> (f32, f32, f32) {
        (self.om1, self.om2, self.om3)
    }

    /// The continuous switching law at one state with sub-step length h:
    /// returns (ρ, rule).
    pub fn rho_at(&self, e1: f32, e2: f32, e3: f32, h: f32) -> (f32, Mode) {
        let k = self.p.k;
        let kh = k * h;
        let d1 = e1 - big_e1(e2, e3, k);
        let band1 = libm::fabsf(big_e1(e2, e3 + kh, k) - big_e1(e2, e3 - kh, k));
        if libm::fabsf(d1) > band1 {
            return (-sgn(d1), Mode::E1Surface);
        }
        self.rho_on_e1(e1, e2, e3, h)
    }

    /// Levels 1–3 of the switching law (on the E1 surface): ρ = −sgn(e2 − E2)
    /// off the E2 curve, then the final-curve / Ω rule.
    pub fn rho_on_e1(&self, e1: f32, e2: f32, e3: f32, h: f32) -> (f32, Mode) {
        let k = self.p.k;
        let d2 = e2 - big_e2(e3, k);
        let band2 = 2.0 * libm::fabsf(e3) * h;
        if libm::fabsf(d2) > band2 {
            return (-sgn(d2), Mode::E2Curve);
        }
        let inside = libm::fabsf(e1) <= self.om1
            && libm::fabsf(e2) <= self.om2
            && libm::fabsf(e3) <= self.om3;
        if inside {
            let l = self.p.lambda;
            let s = e3 + 2.0 * l * e2 + l * l * e1;
            (-sgn(s), Mode::Omega)
        } else {
            (-sgn(e3), Mode::Final)
        }
    }

    /// One control sample: measured θ (rad), θ̇ (rad/s) and the reference.
    /// Returns u* (V), before any observer and before the output clamp.
    pub fn step(&mut self, theta: f32, omega: f32, r: &Reference) -> f32 {
        let k = self.p.k;
        let ts = self.m.ts;
        let n = self.p.substeps;
        let e1 = r.r - theta;
        let e2 = r.rd - omega;
        let z0 = self.z;

        // --- terminal mode (opt-in): hysteresis, then the linear law ---
        if let Some(t) = self.terminal {
            let (a1, a2) = (libm::fabsf(e1), libm::fabsf(e2));
            let was = self.in_terminal;
            self.in_terminal = if was {
                a1 <= t.e1_out && a2 <= t.e2_out
            } else {
                a1 <= t.e1_in && a2 <= t.e2_in && libm::fabsf(z0) <= t.e3_in
            };
            if self.in_terminal {
                if !was {
                    self.int_e1 = 0.0;
                }
                self.int_e1 += e1 * ts;
                let lt = t.lambda_t;
                let l2 = lt * lt;
                let lin =
                    -(l2 * l2 * self.int_e1 + 4.0 * l2 * lt * e1 + 6.0 * l2 * e2 + 4.0 * lt * z0);
                let nu = lin.clamp(-k, k);
                let z1 = z0 + nu * ts;
                let z_bar = z0 + 0.5 * nu * ts;
                self.z = z1;
                let l = self.p.lambda;
                self.last = JctocTrace {
                    e1,
                    e2,
                    e3: z0,
                    big_e1: big_e1(e2, z0, k),
                    big_e2: big_e2(z0, k),
                    s: z0 + 2.0 * l * e2 + l * l * e1,
                    rho: nu / k,
                    nu,
                    z: z1,
                    z_bar,
                    mode: Mode::Terminal,
                };
                return (self.m.a * omega + r.rdd - z_bar) / self.m.b;
            }
        }

        // --- plan: integrate the continuous law over the coming sample ---
        let pl = crate::plan::plan(e1, e2, z0, k, ts, n, |x1, x2, x3, h| {
            self.rho_at(x1, x2, x3, h)
        });
        let (rho_avg, nu, z1, z_bar, mode) = (pl.rho_avg, pl.nu, pl.z1, pl.z_bar, pl.mode);
        self.z = z1;

        let l = self.p.lambda;
        self.last = JctocTrace {
            e1,
            e2,
            e3: z0,
            big_e1: big_e1(e2, z0, k),
            big_e2: big_e2(z0, k),
            s: z0 + 2.0 * l * e2 + l * l * e1,
            rho: rho_avg,
            nu,
            z: z1,
            z_bar,
            mode,
        };
        (self.m.a * omega + r.rdd - z_bar) / self.m.b
    }
}

#[cfg(test)]
mod tests;
