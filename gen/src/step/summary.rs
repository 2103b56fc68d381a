//! The settings and figures of one closed-loop run as `summary.json` holds
//! them, shared by `jcservo step` and `jcservo cosim` (which flattens
//! [`LoopSummary`] into its own summary, so both files have these keys with
//! the same names and meaning).
//!
//! ```text
//!  LoopArgs + LoopConfig + Trace ──► LoopSummary { figures (flattened),
//!                                       controller, k, …, samples, fault }
//! ```
//!
//! # Rules
//! * SI units; a figure that does not exist is `null` ([`Figures`]).
//! * Option values are spelt as on the command line ([`value_name`]), the
//!   `--disturbance` and `--reference` texts as given (trimmed).
//! * `fault` is true when any row of the trace is marked faulted.

use jcservo_testbench::closed_loop::{LawConfig, LoopConfig, Trace};
use serde::Serialize;

use super::args::{value_name, LoopArgs};
use super::figures::{figures, Figures};

/// The keys every closed-loop `summary.json` has.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct LoopSummary {
    /// The figures of the trace.
    #[serde(flatten)]
    pub figures: Figures,
    /// `--controller`.
    pub controller: String,
    /// JCTOC / JCTOC-LIM k (rad/s³) or TOC2 k_SO (rad/s²); `null` for PD.
    pub k: Option<f64>,
    /// JCTOC / JCTOC-LIM λ, 1/s.
    pub lambda: Option<f64>,
    /// JCTOC-LIM admissible acceleration A, rad/s² (`null` for other laws).
    pub amax: Option<f64>,
    /// JCTOC-LIM admissible velocity V, rad/s (`null` for other laws).
    pub vmax: Option<f64>,
    /// PD ω_pd, rad/s.
    pub wpd: Option<f64>,
    /// Step size, rad.
    pub rf: f64,
    /// The observer, in `--dob` syntax (`null`: none).
    pub dob: Option<String>,
    /// `--disturbance` as given.
    pub disturbance: String,
    /// Coulomb friction, V.
    pub coulomb: f64,
    /// Extra viscous friction, 1/s.
    pub viscous: f64,
    /// `--sensor`.
    pub sensor: String,
    /// Model pole a, 1/s.
    pub model_a: f64,
    /// Model gain b, rad/(V s²).
    pub model_b: f64,
    /// Plant pole a, 1/s.
    pub plant_a: f64,
    /// Plant gain b, rad/(V s²).
    pub plant_b: f64,
    /// Start position, rad.
    pub theta0: f64,
    /// `--reference` as given.
    pub reference: String,
    /// Run length, s.
    pub duration: f64,
    /// Sample period, s.
    pub ts: f64,
    /// Samples run (duration / ts, rounded).
    pub samples: usize,
    /// The trace keeps every `record_every`-th sample.
    pub record_every: u32,
    /// Any row faulted.
    pub fault: bool,
}

impl LoopSummary {
    /// The summary of the run of `cfg` (built from `args`) that gave `tr`.
    pub(crate) fn new(args: &LoopArgs, cfg: &LoopConfig, tr: &Trace) -> LoopSummary {
        let (k, lambda, wpd) = match cfg.law {
            LawConfig::Jctoc { k, lambda, .. } | LawConfig::JctocLim { k, lambda, .. } => {
                (Some(k), Some(lambda), None)
            }
            LawConfig::Pd { omega } => (None, None, Some(omega)),
            LawConfig::Toc2 { k_so } => (Some(k_so), None, None),
        };
        LoopSummary {
            figures: figures(tr),
            controller: value_name(args.controller),
            k,
            lambda,
            amax: match cfg.law {
                LawConfig::JctocLim { amax, .. } => Some(amax),
                _ => None,
            },
            vmax: match cfg.law {
                LawConfig::JctocLim { vmax, .. } => Some(vmax),
                _ => None,
            },
            wpd,
            rf: cfg.r,
            dob: cfg.observer.map(|s| s.to_string()),
            disturbance: args.disturbance.trim().to_string(),
            coulomb: cfg.plant.coulomb,
            viscous: cfg.plant.viscous,
            sensor: value_name(args.sensor),
            model_a: cfg.model_a,
            model_b: cfg.model_b,
            plant_a: cfg.plant.a,
            plant_b: cfg.plant.b,
            theta0: cfg.plant.theta0,
            reference: args.reference.trim().to_string(),
            duration: cfg.duration,
            ts: cfg.ts,
            samples: (cfg.duration / cfg.ts).round() as usize,
            record_every: cfg.record_every,
            fault: tr.fault.iter().any(|f| *f != 0.0),
        }
    }
}
