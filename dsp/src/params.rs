//! Validated design parameters of the control laws.
//!
//! Every law is built from a parameter struct that has been checked here
//! first, so a law never runs on a NaN gain or a negative jerk bound.  A bad
//! value gives a [`ParamError`] whose `Display` names the parameter, the rule
//! it breaks and the value received, e.g.
//!
//! ```text
//! k (admissible jerk) must be finite and > 0, got -3
//! ```
//!
//! # Rules
//!
//! | parameter | symbol | rule |
//! |---|---|---|
//! | admissible jerk | k | finite, > 0 (rad/s³) |
//! | S-plane pole | λ | finite, > 0 (1/s) |
//! | JCTOC sub-steps | – | integer in 1..=256 |
//! | PD bandwidth | ω_pd | finite, > 0 (rad/s) |
//! | second-order TOC gain | k_SO | finite, > 0 (rad/s²) |
//! | model pole | a | finite, ≥ 0 (1/s) |
//! | model gain | b | finite, > 0 (rad/(V·s²)) |
//! | sample period | Ts | finite, in (0, 1] s |
//! | output limit | u_max | finite, in (0, 10] V (the DAC spans ±10 V) |
//! | reference | r | finite (rad) |
//!
//! All values are `f32`: the C6713 computes in single precision.

use core::fmt;

// ---------------------------------------------------------------------------
// Constants of the system (SPEC §1)
// ---------------------------------------------------------------------------

/// FPGA / EMIF clock, Hz.
pub const CLOCK_HZ: f32 = 90.0e6;
/// Clock cycles per control period.
pub const CYCLES_PER_SAMPLE: u32 = 8192;
/// Control period Ts = 8192 / 90 MHz ≈ 9.1022e-5 s.
pub const TS: f32 = CYCLES_PER_SAMPLE as f32 / CLOCK_HZ;
/// Controller's nominal model pole a (thesis eq. 7), 1/s.
pub const NOMINAL_A: f32 = 0.001642;
/// Controller's nominal model gain b (thesis eq. 7), rad/(V·s²).
pub const NOMINAL_B: f32 = 180.5;
/// Swept-sine fit of the pole (thesis eq. 3), 1/s.
pub const SWEPT_SINE_A: f32 = 0.1642;
/// Driver input range, ±V.
pub const U_MAX: f32 = 5.5;
/// Encoder counts per revolution after ×4 decoding.
pub const COUNTS_PER_REV: u32 = 1 << 18;

// ---------------------------------------------------------------------------
// Error
// ---------------------------------------------------------------------------

/// A design parameter outside its allowed range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamError {
    /// Parameter name with its meaning, e.g. `"k (admissible jerk)"`.
    pub name: &'static str,
    /// The rule it must satisfy, e.g. `"finite and > 0"`.
    pub rule: &'static str,
    /// The value received.
    pub got: f32,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} must be {}, got {}", self.name, self.rule, self.got)
    }
}

// ---------------------------------------------------------------------------
// Checks
// ---------------------------------------------------------------------------

fn positive(name: &'static str, v: f32) -> Result<f32, ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ParamError {
            name,
            rule: "finite and > 0",
            got: v,
        })
    }
}

fn non_negative(name: &'static str, v: f32) -> Result<f32, ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(ParamError {
            name,
            rule: "finite and >= 0",
            got: v,
        })
    }
}

/// k, the admissible jerk (rad/s³): finite and > 0.
pub fn check_k(k: f32) -> Result<f32, ParamError> {
    positive("k (admissible jerk)", k)
}
/// λ, the S-plane double pole (1/s): finite and > 0.
pub fn check_lambda(l: f32) -> Result<f32, ParamError> {
    positive("lambda (S-plane pole)", l)
}
/// ω_pd (rad/s): finite and > 0.
pub fn check_omega_pd(w: f32) -> Result<f32, ParamError> {
    positive("omega_pd (PD bandwidth)", w)
}
/// k_SO (rad/s²): finite and > 0.
pub fn check_k_so(k: f32) -> Result<f32, ParamError> {
    positive("k_so (second-order TOC gain)", k)
}
/// a (1/s): finite and ≥ 0.
pub fn check_a(a: f32) -> Result<f32, ParamError> {
    non_negative("a (model pole)", a)
}
/// b (rad/(V·s²)): finite and > 0.
pub fn check_b(b: f32) -> Result<f32, ParamError> {
    positive("b (model gain)", b)
}
/// Ts (s): finite and in (0, 1].
pub fn check_ts(ts: f32) -> Result<f32, ParamError> {
    if ts.is_finite() && ts > 0.0 && ts <= 1.0 {
        Ok(ts)
    } else {
        Err(ParamError {
            name: "ts (sample period)",
            rule: "finite and in (0, 1] s",
            got: ts,
        })
    }
}
/// u_max (V): finite and in (0, 10].
pub fn check_u_max(u: f32) -> Result<f32, ParamError> {
    if u.is_finite() && u > 0.0 && u <= 10.0 {
        Ok(u)
    } else {
        Err(ParamError {
            name: "u_max (output limit)",
            rule: "finite and in (0, 10] V",
            got: u,
        })
    }
}
/// r (rad): finite.
pub fn check_r(r: f32) -> Result<f32, ParamError> {
    if r.is_finite() {
        Ok(r)
    } else {
        Err(ParamError {
            name: "r (reference)",
            rule: "finite",
            got: r,
        })
    }
}
/// JCTOC sub-steps per sample: 1..=256.
pub fn check_substeps(n: u32) -> Result<u32, ParamError> {
    if (1..=MAX_SUBSTEPS).contains(&n) {
        Ok(n)
    } else {
        Err(ParamError {
            name: "substeps (JCTOC sub-steps per sample)",
            rule: "an integer in 1..=256",
            got: n as f32,
        })
    }
}

/// Largest number of JCTOC sub-steps per sample.
pub const MAX_SUBSTEPS: u32 = 256;

// ---------------------------------------------------------------------------
// Parameter sets
// ---------------------------------------------------------------------------

/// The controller's plant model θ̈ = −a·θ̇ + b·u and its sample period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    /// Pole a, 1/s.
    pub a: f32,
    /// Gain b, rad/(V·s²).
    pub b: f32,
    /// Sample period, s.
    pub ts: f32,
}

impl Model {
    /// Checked constructor.
    pub fn new(a: f32, b: f32, ts: f32) -> Result<Self, ParamError> {
        Ok(Self {
            a: check_a(a)?,
            b: check_b(b)?,
            ts: check_ts(ts)?,
        })
    }
    /// The thesis's nominal model (eq. 7) at Ts = 8192/90 MHz.
    pub fn nominal() -> Self {
        Self {
            a: NOMINAL_A,
            b: NOMINAL_B,
            ts: TS,
        }
    }
}

/// JCTOC design parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JctocParams {
    /// Admissible jerk k, rad/s³.
    pub k: f32,
    /// S-plane double pole λ, 1/s.
    pub lambda: f32,
    /// Sub-steps of the continuous law integrated per sample.
    pub substeps: u32,
}

impl JctocParams {
    /// Default number of sub-steps per sample.
    pub const DEFAULT_SUBSTEPS: u32 = 32;
    /// Checked constructor with the default sub-step count.
    pub fn new(k: f32, lambda: f32) -> Result<Self, ParamError> {
        Self::with_substeps(k, lambda, Self::DEFAULT_SUBSTEPS)
    }
    /// Checked constructor.
    pub fn with_substeps(k: f32, lambda: f32, substeps: u32) -> Result<Self, ParamError> {
        Ok(Self {
            k: check_k(k)?,
            lambda: check_lambda(lambda)?,
            substeps: check_substeps(substeps)?,
        })
    }
}

/// PD design parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdParams {
    /// Closed-loop double pole ω_pd, rad/s.
    pub omega: f32,
}

impl PdParams {
    /// Checked constructor.
    pub fn new(omega: f32) -> Result<Self, ParamError> {
        Ok(Self {
            omega: check_omega_pd(omega)?,
        })
    }
}

/// Second-order TOC design parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Toc2Params {
    /// Acceleration magnitude k_SO, rad/s².
    pub k_so: f32,
}

impl Toc2Params {
    /// Checked constructor.
    pub fn new(k_so: f32) -> Result<Self, ParamError> {
        Ok(Self {
            k_so: check_k_so(k_so)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::string::ToString;

    #[test]
    fn messages_name_the_parameter() {
        assert_eq!(
            check_k(-3.0).unwrap_err().to_string(),
            "k (admissible jerk) must be finite and > 0, got -3"
        );
        assert_eq!(
            check_ts(2.0).unwrap_err().to_string(),
            "ts (sample period) must be finite and in (0, 1] s, got 2"
        );
        assert_eq!(
            check_substeps(0).unwrap_err().to_string(),
            "substeps (JCTOC sub-steps per sample) must be an integer in 1..=256, got 0"
        );
        assert!(check_a(f32::NAN).is_err());
        assert!(check_a(0.0).is_ok());
        assert!(check_b(0.0).is_err());
        assert!(check_lambda(f32::INFINITY).is_err());
    }

    #[test]
    fn ts_matches_spec() {
        assert!((TS - 9.1022e-5).abs() < 1e-8);
    }
}
