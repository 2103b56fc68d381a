//! `jcservo step`: one closed-loop step response on the floating plant,
//! written as a CSV of every signal, `summary.json` and PNG plots.
//!
//! ```text
//!  args ──► validate everything ──► closed_loop::run ──► figures + indices
//!                                                          │
//!  DIR ◄── rename ◄── .DIR.tmp-PID/ { trace.csv, summary.json, *.png } ◄─┘
//! ```
//!
//! # Rules
//! * Every argument is checked before anything is written; a bad one gives a
//!   message naming it and its allowed range, and a non-zero exit.
//! * Output goes into a temporary directory beside DIR which is renamed to
//!   DIR only when every file is complete (an existing DIR is replaced
//!   whole), so a failure leaves no half-written output.
//! * `summary.json` holds the figures in SI units; a figure that does not
//!   exist for the run (no jerk reversal for PD, no sample after 1.2 s, never
//!   settled, …) is `null`, never a made-up number.
//! * The progress bar (indicatif) is drawn only when stderr is a terminal and
//!   the run has more than 20 000 samples.
//!
//! # Files
//! | file | content |
//! |---|---|
//! | `trace.csv` | one row per sample, the columns of `closed_loop::Trace::columns` |
//! | `summary.json` | the figures and indices (see [`Figures`]) and the run's settings |
//! | `error.png` | e1 (rad) and e1 in encoder counts over the second half |
//! | `effort.png` | u*, u applied; d and d̂ |
//! | `switching.png` | JCTOC: ρ, ν, e1 − E1, e2 − E2, S; TOC2: U, e1 − E* (not for PD) |
//! | `spectrum.png` | Gaussian-window spectrum of e1 for t ≥ 1.2 s (when the run is that long) |

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use jcservo_dsp::dob::DobSpec;
use jcservo_testbench::closed_loop::{
    self, LawConfig, LoopConfig, LoopError, SensorConfig, Summary, Trace, RAD_PER_COUNT, TS,
};
use jcservo_testbench::disturbance::Disturbance;
use jcservo_testbench::indices;
use jcservo_testbench::plant::PlantConfig;
use plotters::prelude::*;
use serde::Serialize;

use crate::outdir::StagedDir;

// ---------------------------------------------------------------------------
// Arguments
// ---------------------------------------------------------------------------

/// Longest run accepted, s (a 60 s run is 660 000 samples).
pub const MAX_DURATION: f64 = 60.0;
/// Default JCTOC admissible jerk, rad/s³.
pub const DEFAULT_K: f64 = 1024.0;
/// Default second-order TOC acceleration k_SO, rad/s².
pub const DEFAULT_K_SO: f64 = 100.0;
/// Default PD bandwidth ω_pd, rad/s (thesis Exp 3-1).
pub const DEFAULT_WPD: f64 = 18.5;

const AFTER_HELP: &str = "\
OBSERVER (--dob):
  none | idob:WN | t1o1:WN | t1o2:WN | t1o3:WN | t2o2:WN | t2o3:WN | t3o3:WN
  | imp:WN:W | mimp:WN:W | general:B0,B1,..:D0,D1,..
  WN = observer bandwidth, W = internal-model frequency, both rad/s; a number
  may end in `pi` (20pi = 20*pi = 10 Hz). general: C(s) = B(s)/D(s) with
  coefficients in ascending powers of s. Thesis set: idob:100, t1o2:650,
  t2o3:265, imp:45:20pi, mimp:82:20pi.

DISTURBANCE (--disturbance): terms joined by `+` (no `+` inside numbers):
  none                       nothing
  step:AMP[:T0]              d = AMP volts from T0 seconds on (default 0)
  sine:AMP:W[:PHASE]         d = AMP*sin(W*t + PHASE), W in rad/s (`pi` ok)
  triangle:FREQ:AMP:OFFSET   d = OFFSET + AMP*tri(FREQ*t), FREQ in Hz
                             (thesis Exp 4-x: triangle:10:0.2:-0.2)
  coulomb:FC                 Coulomb friction of FC volts (plant property)
  viscous:X                  extra viscous friction X 1/s added to a
  e.g.  --disturbance coulomb:0.05+triangle:10:0.2:-0.2

OUTPUT: DIR/trace.csv, DIR/summary.json (SI units, null where a figure does
not exist), DIR/error.png, effort.png, switching.png, spectrum.png.";

/// Nominal control law.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum ControllerKind {
    /// Jerk-constrained time-optimal control.
    Jctoc,
    /// PD by pole placement (double pole at −ω_pd).
    Pd,
    /// Second-order time-optimal control.
    Toc2,
}

/// What the DSP sees.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum SensorKind {
    /// θ and θ̇ exactly (rounded to f32).
    Ideal,
    /// 2¹⁸ counts/rev through the DSP-side state estimator (plant-model
    /// observer fed by the quantised POSITION and the applied voltage).
    Quantised,
    /// 2¹⁸ counts/rev and the raw Q16.16 M-method VELOCITY register, no
    /// estimator (shows the quantisation limit cycle).
    QuantisedRaw,
}

/// `jcservo step` arguments.
#[derive(Args, Debug, Clone)]
#[command(after_help = AFTER_HELP)]
pub struct StepArgs {
    /// Nominal control law.
    #[arg(long, value_enum)]
    pub controller: ControllerKind,
    /// JCTOC: admissible jerk k in rad/s^3 (default 1024); TOC2: k_SO in
    /// rad/s^2 (default 100). Not used by PD.
    #[arg(long, allow_negative_numbers = true)]
    pub k: Option<f64>,
    /// Step size r, rad.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub rf: f64,
    /// JCTOC S-plane double pole lambda, 1/s (default 10). JCTOC only.
    #[arg(long, allow_negative_numbers = true)]
    pub lambda: Option<f64>,
    /// PD bandwidth omega_pd, rad/s (default 18.5). PD only.
    #[arg(long, allow_negative_numbers = true)]
    pub wpd: Option<f64>,
    /// Disturbance observer (see OBSERVER below).
    #[arg(long, default_value = "none")]
    pub dob: String,
    /// Disturbance and friction (see DISTURBANCE below).
    #[arg(long, default_value = "none", allow_hyphen_values = true)]
    pub disturbance: String,
    /// Run length, s, at most 60 [default: 1.5 x the ideal settling time,
    /// at least 0.6 s, and at least 2 s with a disturbance or observer].
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Sensor model.
    #[arg(long, value_enum, default_value_t = SensorKind::Ideal)]
    pub sensor: SensorKind,
    /// Controller's model pole a, 1/s.
    #[arg(long, default_value_t = 0.001642, allow_negative_numbers = true)]
    pub model_a: f64,
    /// Controller's model gain b, rad/(V s^2).
    #[arg(long, default_value_t = 180.5, allow_negative_numbers = true)]
    pub model_b: f64,
    /// Plant pole a, 1/s [default: the model's].
    #[arg(long, allow_negative_numbers = true)]
    pub plant_a: Option<f64>,
    /// Plant gain b, rad/(V s^2) [default: the model's].
    #[arg(long, allow_negative_numbers = true)]
    pub plant_b: Option<f64>,
    /// Output directory (replaced whole, atomically).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Why `jcservo step` failed.
#[derive(Debug, thiserror::Error)]
pub enum StepError {
    /// A bad argument (the message names it).
    #[error("{0}")]
    Arg(String),
    /// The closed loop refused its configuration.
    #[error("{0}")]
    Loop(#[from] LoopError),
    /// Writing the output.
    #[error("--out {path}: {msg}")]
    Io {
        /// The output directory.
        path: String,
        /// What went wrong.
        msg: String,
    },
}

fn arg(msg: impl Into<String>) -> StepError {
    StepError::Arg(msg.into())
}

// ---------------------------------------------------------------------------
// Disturbance syntax
// ---------------------------------------------------------------------------

/// A parsed `--disturbance`: the signal d(t) and plant friction.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DisturbanceArg {
    /// Matched disturbance.
    pub d: Disturbance,
    /// Coulomb friction, V.
    pub coulomb: f64,
    /// Extra viscous friction, 1/s.
    pub viscous: f64,
}

/// An f64 with an optional `pi` suffix (`20pi` = 20π, `pi` = π).
pub fn parse_f64_pi(text: &str) -> Option<f64> {
    let t = text.trim();
    let lower = t.to_ascii_lowercase();
    let v = match lower.strip_suffix("pi") {
        Some("") => std::f64::consts::PI,
        Some(m) => m.parse::<f64>().ok()? * std::f64::consts::PI,
        None => t.parse::<f64>().ok()?,
    };
    Some(v)
}

fn num(what: &'static str, text: &str) -> Result<f64, StepError> {
    let v = parse_f64_pi(text).ok_or_else(|| {
        arg(format!(
            "--disturbance {what} = `{text}` is not a number (examples: 0.2, -0.2, 2e-3, 20pi)"
        ))
    })?;
    if !v.is_finite() {
        return Err(arg(format!(
            "--disturbance {what} must be finite, got `{text}`"
        )));
    }
    Ok(v)
}

/// Parses the `--disturbance` syntax (see the command's help).
pub fn parse_disturbance(text: &str) -> Result<DisturbanceArg, StepError> {
    let mut out = DisturbanceArg::default();
    let mut parts = Vec::new();
    let t = text.trim();
    if t.is_empty() {
        return Err(arg("--disturbance is empty (use `none`)"));
    }
    for term in t.split('+') {
        let term = term.trim();
        let f: Vec<&str> = term.split(':').collect();
        let kind = f[0].to_ascii_lowercase();
        let arity = |lo: usize, hi: usize, form: &str| {
            if f.len() - 1 < lo || f.len() - 1 > hi {
                Err(arg(format!("--disturbance term `{term}`: expected {form}")))
            } else {
                Ok(())
            }
        };
        match kind.as_str() {
            "none" => arity(0, 0, "none")?,
            "step" => {
                arity(1, 2, "step:AMP[:T0]")?;
                let amp = num("step AMP", f[1])?;
                let t0 = if f.len() > 2 {
                    num("step T0", f[2])?
                } else {
                    0.0
                };
                if t0 < 0.0 {
                    return Err(arg(format!(
                        "--disturbance step T0 must be >= 0 s, got {t0}"
                    )));
                }
                parts.push(Disturbance::Step { t0, amp });
            }
            "sine" => {
                arity(2, 3, "sine:AMP:W[:PHASE]")?;
                let amp = num("sine AMP", f[1])?;
                let omega = num("sine W", f[2])?;
                let phase = if f.len() > 3 {
                    num("sine PHASE", f[3])?
                } else {
                    0.0
                };
                if omega <= 0.0 || omega >= std::f64::consts::PI / TS {
                    return Err(arg(format!(
                        "--disturbance sine W must be in (0, pi/Ts = {:.0}) rad/s, got {omega}",
                        std::f64::consts::PI / TS
                    )));
                }
                parts.push(Disturbance::Sine { amp, omega, phase });
            }
            "triangle" => {
                arity(3, 3, "triangle:FREQ:AMP:OFFSET")?;
                let freq = num("triangle FREQ", f[1])?;
                let amp = num("triangle AMP", f[2])?;
                let offset = num("triangle OFFSET", f[3])?;
                if freq <= 0.0 || freq >= 0.5 / TS {
                    return Err(arg(format!(
                        "--disturbance triangle FREQ must be in (0, {:.0}) Hz, got {freq}",
                        0.5 / TS
                    )));
                }
                parts.push(Disturbance::Triangle { freq, amp, offset });
            }
            "coulomb" => {
                arity(1, 1, "coulomb:FC")?;
                let fc = num("coulomb FC", f[1])?;
                if fc < 0.0 {
                    return Err(arg(format!(
                        "--disturbance coulomb FC must be >= 0 V, got {fc}"
                    )));
                }
                out.coulomb += fc;
            }
            "viscous" => {
                arity(1, 1, "viscous:X")?;
                let x = num("viscous X", f[1])?;
                if x < 0.0 {
                    return Err(arg(format!(
                        "--disturbance viscous X must be >= 0 1/s, got {x}"
                    )));
                }
                out.viscous += x;
            }
            _ => {
                return Err(arg(format!(
                    "--disturbance term `{term}`: unknown kind `{}` (expected none, step, sine, \
                     triangle, coulomb, viscous)",
                    f[0]
                )))
            }
        }
    }
    out.d = match parts.len() {
        0 => Disturbance::None,
        1 => parts.remove(0),
        _ => Disturbance::Sum(parts),
    };
    Ok(out)
}

/// Parses `--dob`: `none` or a [`DobSpec`].
pub fn parse_dob(text: &str) -> Result<Option<DobSpec>, StepError> {
    if text.trim().eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    text.parse::<DobSpec>()
        .map(Some)
        .map_err(|e| arg(format!("--dob `{text}`: {e}")))
}

// ---------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------

fn finite_pos(name: &str, v: f64, unit: &str) -> Result<f64, StepError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(arg(format!(
            "{name} must be finite and > 0 {unit}, got {v}"
        )))
    }
}

/// Builds the closed-loop configuration from the arguments (all checks of
/// the CLI; the closed loop and the DSP parameters check the rest).
pub fn build_config(a: &StepArgs) -> Result<LoopConfig, StepError> {
    if !a.rf.is_finite() || a.rf == 0.0 {
        return Err(arg(format!(
            "--rf (step size) must be finite and non-zero rad, got {}",
            a.rf
        )));
    }
    let law = match a.controller {
        ControllerKind::Jctoc => {
            if a.wpd.is_some() {
                return Err(arg("--wpd is only used by --controller pd"));
            }
            let k = finite_pos("--k (admissible jerk)", a.k.unwrap_or(DEFAULT_K), "rad/s^3")?;
            let lambda = finite_pos("--lambda (S-plane pole)", a.lambda.unwrap_or(10.0), "1/s")?;
            match LawConfig::jctoc(k) {
                LawConfig::Jctoc { substeps, .. } => LawConfig::Jctoc {
                    k,
                    lambda,
                    substeps,
                },
                other => other,
            }
        }
        ControllerKind::Pd => {
            if a.k.is_some() {
                return Err(arg("--k is not used by --controller pd (use --wpd)"));
            }
            if a.lambda.is_some() {
                return Err(arg("--lambda is only used by --controller jctoc"));
            }
            let omega = finite_pos(
                "--wpd (PD bandwidth)",
                a.wpd.unwrap_or(DEFAULT_WPD),
                "rad/s",
            )?;
            LawConfig::Pd { omega }
        }
        ControllerKind::Toc2 => {
            if a.wpd.is_some() {
                return Err(arg("--wpd is only used by --controller pd"));
            }
            if a.lambda.is_some() {
                return Err(arg("--lambda is only used by --controller jctoc"));
            }
            let k_so = finite_pos(
                "--k (TOC acceleration k_SO)",
                a.k.unwrap_or(DEFAULT_K_SO),
                "rad/s^2",
            )?;
            LawConfig::Toc2 { k_so }
        }
    };
    let observer = parse_dob(&a.dob)?;
    let dist = parse_disturbance(&a.disturbance)?;
    if let Some(spec) = &observer {
        spec.validate(Some(TS as f32))
            .map_err(|e| arg(format!("--dob `{}`: {e}", a.dob)))?;
    }
    let model_b = finite_pos("--model-b", a.model_b, "rad/(V s^2)")?;
    if !(a.model_a.is_finite() && a.model_a >= 0.0) {
        return Err(arg(format!(
            "--model-a must be finite and >= 0 1/s, got {}",
            a.model_a
        )));
    }
    let plant_a = a.plant_a.unwrap_or(a.model_a);
    if !(plant_a.is_finite() && plant_a >= 0.0) {
        return Err(arg(format!(
            "--plant-a must be finite and >= 0 1/s, got {plant_a}"
        )));
    }
    let plant_b = finite_pos("--plant-b", a.plant_b.unwrap_or(model_b), "rad/(V s^2)")?;

    let disturbed = observer.is_some() || dist.d != Disturbance::None || dist.coulomb > 0.0;
    let duration = match a.duration {
        Some(d) => {
            if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION) {
                return Err(arg(format!(
                    "--duration must be finite and in (0, {MAX_DURATION}] s, got {d}"
                )));
            }
            d
        }
        None => default_duration(&law, a.rf.abs(), disturbed),
    };
    let plant = PlantConfig {
        a: plant_a,
        b: plant_b,
        coulomb: dist.coulomb,
        viscous: dist.viscous,
        ..PlantConfig::default()
    };
    plant
        .validate()
        .map_err(|e| arg(format!("--disturbance/--plant-*: {e}")))?;
    Ok(LoopConfig {
        law,
        model_a: a.model_a,
        model_b,
        observer,
        plant,
        disturbance: dist.d,
        sensor: match a.sensor {
            SensorKind::Ideal => SensorConfig::Ideal,
            SensorKind::Quantised => SensorConfig::QuantisedMEstimated,
            SensorKind::QuantisedRaw => SensorConfig::QuantisedM,
        },
        r: a.rf,
        duration,
        ts: TS,
    })
}

/// 1.5 × the ideal settling time (JCTOC 4·(r/2k)^⅓, PD ≈ 5.8/ω_pd for 2 %
/// of a critically damped pair, TOC2 2·√(r/k_SO)), at least 0.6 s; at least
/// 2 s when disturbed so that the t ≥ 1.2 s figures exist.
pub fn default_duration(law: &LawConfig, r: f64, disturbed: bool) -> f64 {
    let ideal = match *law {
        LawConfig::Jctoc { k, .. } => 4.0 * (r / (2.0 * k)).cbrt(),
        LawConfig::Pd { omega } => 5.8 / omega,
        LawConfig::Toc2 { k_so } => 2.0 * (r / k_so).sqrt(),
    };
    let mut d = (1.5 * ideal).max(0.6);
    if disturbed {
        d = d.max(2.0);
    }
    (d * 1000.0).ceil().min(MAX_DURATION * 1000.0) / 1000.0
}

// ---------------------------------------------------------------------------
// Figures
// ---------------------------------------------------------------------------

/// What `summary.json` reports (SI units; `None` → `null`): the motion
/// figures of [`Summary`] (t_s1, t_s2, t_f, settling_2pct, max_abs_u_star,
/// overshoot, max_abs_jerk) flattened beside the indices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Figures {
    /// Motion figures.
    #[serde(flatten)]
    pub motion: Summary,
    /// ∫ t·e1² dt, rad²·s².
    pub itse: Option<f64>,
    /// ∫ t·|e1| dt, rad·s².
    pub itae: Option<f64>,
    /// Chattering index of the applied u at ω_CI = 500 rad/s, V.
    pub ci_500: Option<f64>,
    /// … at 1000 rad/s, V.
    pub ci_1000: Option<f64>,
    /// … at 2000 rad/s, V.
    pub ci_2000: Option<f64>,
    /// max |e1| for t ≥ 1.2 s, rad.
    pub max_ss_error: Option<f64>,
}

fn finite(v: Option<f64>) -> Option<f64> {
    v.filter(|x| x.is_finite())
}

/// Computes every figure of a trace; a non-finite figure becomes `None`.
pub fn figures(tr: &Trace) -> Figures {
    let s = Summary::of(tr);
    let nonempty = tr.len() >= 2;
    let ci = |w: f64| finite(indices::chattering_index(&tr.t, &tr.u, w, tr.ts));
    Figures {
        motion: Summary {
            t_s1: finite(s.t_s1),
            t_s2: finite(s.t_s2),
            t_f: finite(s.t_f),
            settling_2pct: finite(s.settling_2pct),
            max_abs_u_star: finite(s.max_abs_u_star),
            overshoot: finite(s.overshoot),
            max_abs_jerk: finite(s.max_abs_jerk),
        },
        itse: finite(nonempty.then(|| indices::itse(&tr.t, &tr.e1))),
        itae: finite(nonempty.then(|| indices::itae(&tr.t, &tr.e1))),
        ci_500: ci(500.0),
        ci_1000: ci(1000.0),
        ci_2000: ci(2000.0),
        max_ss_error: finite(indices::max_ss_error(
            &tr.t,
            &tr.e1,
            indices::STEADY_STATE_FROM,
        )),
    }
}

#[derive(Serialize)]
struct SummaryFile<'a> {
    #[serde(flatten)]
    figures: Figures,
    controller: &'a str,
    k: Option<f64>,
    lambda: Option<f64>,
    wpd: Option<f64>,
    rf: f64,
    dob: Option<String>,
    disturbance: &'a str,
    coulomb: f64,
    viscous: f64,
    sensor: &'a str,
    model_a: f64,
    model_b: f64,
    plant_a: f64,
    plant_b: f64,
    duration: f64,
    ts: f64,
    samples: usize,
    fault: bool,
}

// ---------------------------------------------------------------------------
// CSV
// ---------------------------------------------------------------------------

fn csv(tr: &Trace) -> String {
    let cols = tr.columns();
    let mut s = String::with_capacity(tr.len() * cols.len() * 14 + 256);
    let names: Vec<&str> = cols.iter().map(|(n, _)| *n).collect();
    s.push_str(&names.join(","));
    s.push('\n');
    for k in 0..tr.len() {
        for (i, (_, c)) in cols.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            let v = c.get(k).copied().unwrap_or(f64::NAN);
            let _ = write!(s, "{v}");
        }
        s.push('\n');
    }
    s
}

// ---------------------------------------------------------------------------
// Plots
// ---------------------------------------------------------------------------

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Hack Regular from epaint_default_fonts (MIT/Bitstream), so text
        // renders without any system font.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::HACK_REGULAR,
        );
    });
}

/// Min/max decimation to about `buckets` columns, keeping spikes visible.
fn decimate(t: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(y.len());
    if n <= 2 * buckets {
        return (0..n).map(|k| (t[k], y[k])).collect();
    }
    let per = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for start in (0..n).step_by(per) {
        let end = (start + per).min(n);
        let (mut lo, mut hi) = (start, start);
        for k in start..end {
            if y[k] < y[lo] {
                lo = k;
            }
            if y[k] > y[hi] {
                hi = k;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((t[a], y[a]));
        if b != a {
            out.push((t[b], y[b]));
        }
    }
    out
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

const PALETTE: [RGBColor; 4] = [
    RGBColor(0, 90, 181),
    RGBColor(220, 50, 32),
    RGBColor(0, 140, 70),
    RGBColor(120, 60, 160),
];

fn panel(
    area: &Area<'_>,
    title: &str,
    ylabel: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, pts) in series {
        for &(x, y) in pts {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, -1.0, 1.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let span = y1 - y0;
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        0.5 * y0.abs().max(1e-9)
    };
    let (y0, y1) = (y0 - pad, y1 + pad);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(ylabel)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|x| e(&x))?;
    for (i, (name, pts)) in series.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                pts.iter()
                    .copied()
                    .filter(|(x, y)| x.is_finite() && y.is_finite()),
                c.stroke_width(1),
            ))
            .map_err(|x| e(&x))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    if series.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(|x| e(&x))?;
    }
    Ok(())
}

type Panel<'a> = (&'a str, &'a str, Vec<(&'a str, Vec<(f64, f64)>)>);

/// Encodes an RGB buffer as PNG.
fn png(buf: &[u8], w: u32, h: u32) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut out),
        buf,
        w,
        h,
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|e| e.to_string())?;
    Ok(out)
}

fn figure(panels: &[Panel<'_>]) -> Result<Vec<u8>, String> {
    let (w, h) = (1100u32, 260 * panels.len() as u32 + 20);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let areas = root.split_evenly((panels.len(), 1));
        for (a, (title, ylabel, series)) in areas.iter().zip(panels) {
            panel(a, title, ylabel, series)?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    png(&buf, w, h)
}

/// Renders the PNG plots: (file name, PNG bytes).
fn plots(tr: &Trace, kind: ControllerKind) -> Result<Vec<(&'static str, Vec<u8>)>, String> {
    let mut files = Vec::new();
    register_font();
    const B: usize = 1500;
    let t = &tr.t;
    let d = |y: &[f64]| decimate(t, y, B);
    // error
    let half = tr.len() / 2;
    let counts: Vec<f64> = tr.e1.iter().map(|e| e / RAD_PER_COUNT).collect();
    files.push((
        "error.png",
        figure(&[
            (
                "position error e1 = r - theta",
                "e1 (rad)",
                vec![("e1", d(&tr.e1))],
            ),
            (
                "e1 over the second half of the run",
                "e1 (counts)",
                vec![("e1", decimate(&t[half..], &counts[half..], B))],
            ),
        ])?,
    ));
    // effort
    files.push((
        "effort.png",
        figure(&[
            (
                "control effort",
                "V",
                vec![("u* (law)", d(&tr.u_star)), ("u (applied)", d(&tr.u))],
            ),
            (
                "disturbance and its estimate",
                "V",
                vec![("d (mean per sample)", d(&tr.d)), ("d-hat", d(&tr.d_hat))],
            ),
        ])?,
    ));
    // switching variables
    let diff = |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x - y).collect() };
    match kind {
        ControllerKind::Jctoc => files.push((
            "switching.png",
            figure(&[
                ("rho (sample average)", "rho", vec![("rho", d(&tr.rho))]),
                ("commanded jerk nu", "rad/s^3", vec![("nu", d(&tr.nu))]),
                (
                    "e1 - E1(e2, e3)",
                    "rad",
                    vec![("e1 - E1", d(&diff(&tr.e1, &tr.big_e1)))],
                ),
                (
                    "e2 - E2(e3)",
                    "rad/s",
                    vec![("e2 - E2", d(&diff(&tr.e2, &tr.big_e2)))],
                ),
                (
                    "S = e3 + 2 lambda e2 + lambda^2 e1",
                    "rad/s^2",
                    vec![("S", d(&tr.s))],
                ),
            ])?,
        )),
        ControllerKind::Toc2 => files.push((
            "switching.png",
            figure(&[
                ("TOC output U", "rad/s^2", vec![("U", d(&tr.nu))]),
                (
                    "e1 - E*(e2)",
                    "rad",
                    vec![("e1 - E*", d(&diff(&tr.e1, &tr.big_e1)))],
                ),
            ])?,
        )),
        ControllerKind::Pd => {}
    }
    // spectrum
    if let Some(sp) =
        indices::steady_state_spectrum(&tr.t, &tr.e1, tr.ts, indices::STEADY_STATE_FROM)
    {
        let pts: Vec<(f64, f64)> = sp
            .freq_hz
            .iter()
            .zip(&sp.amplitude)
            .filter(|(f, _)| **f <= 100.0)
            .map(|(f, a)| (*f, a / RAD_PER_COUNT))
            .collect();
        let (w, h) = (1100u32, 360u32);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            let ymax = pts.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-6) * 1.05;
            let mut chart = ChartBuilder::on(&root)
                .caption(
                    "spectrum of e1 for t >= 1.2 s (Gaussian window)",
                    ("sans-serif", 16),
                )
                .margin(8)
                .x_label_area_size(32)
                .y_label_area_size(78)
                .build_cartesian_2d(0.0..100.0, 0.0..ymax)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc("f (Hz)")
                .y_desc("amplitude (counts)")
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(LineSeries::new(pts, PALETTE[0].stroke_width(1)))
                .map_err(|e| e.to_string())?;
            root.present().map_err(|e| e.to_string())?;
        }
        files.push(("spectrum.png", png(&buf, w, h)?));
    }
    Ok(files)
}

// ---------------------------------------------------------------------------
// The command
// ---------------------------------------------------------------------------

/// Runs `jcservo step`.
pub fn run_step(args: &StepArgs) -> Result<(), StepError> {
    let cfg = build_config(args)?;
    // The closed loop checks the rest (DSP parameters, the observer against
    // the model and Ts) when it starts; only after the run succeeded is
    // anything written.
    let n = (cfg.duration / cfg.ts).round() as usize;
    let bar = (std::io::stderr().is_terminal() && n > 20_000).then(|| {
        let pb = indicatif::ProgressBar::new(1000);
        if let Ok(st) = indicatif::ProgressStyle::with_template(
            "simulating {bar:40} {percent:>3}% {elapsed_precise} eta {eta}",
        ) {
            pb.set_style(st);
        }
        pb
    });
    let trace = closed_loop::run_with_progress(&cfg, &mut |f| {
        if let Some(pb) = &bar {
            pb.set_position((f * 1000.0) as u64);
        }
    });
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    let tr = trace?;
    let figs = figures(&tr);

    let io = |e: &dyn std::fmt::Display| StepError::Io {
        path: args.out.display().to_string(),
        msg: e.to_string(),
    };
    let (k, lambda, wpd) = match cfg.law {
        LawConfig::Jctoc { k, lambda, .. } => (Some(k), Some(lambda), None),
        LawConfig::Pd { omega } => (None, None, Some(omega)),
        LawConfig::Toc2 { k_so } => (Some(k_so), None, None),
    };
    let summary = SummaryFile {
        figures: figs,
        controller: match args.controller {
            ControllerKind::Jctoc => "jctoc",
            ControllerKind::Pd => "pd",
            ControllerKind::Toc2 => "toc2",
        },
        k,
        lambda,
        wpd,
        rf: cfg.r,
        dob: cfg.observer.map(|s| s.to_string()),
        disturbance: args.disturbance.trim(),
        coulomb: cfg.plant.coulomb,
        viscous: cfg.plant.viscous,
        sensor: match args.sensor {
            SensorKind::Ideal => "ideal",
            SensorKind::Quantised => "quantised",
            SensorKind::QuantisedRaw => "quantised-raw",
        },
        model_a: cfg.model_a,
        model_b: cfg.model_b,
        plant_a: cfg.plant.a,
        plant_b: cfg.plant.b,
        duration: cfg.duration,
        ts: cfg.ts,
        samples: tr.len(),
        fault: tr.fault.iter().any(|f| *f != 0.0),
    };
    let json = serde_json::to_string_pretty(&summary).map_err(|e| io(&e))?;

    let stage = StagedDir::new(&args.out).map_err(|e| io(&e))?;
    stage.write("trace.csv", csv(&tr)).map_err(|e| io(&e))?;
    stage
        .write("summary.json", json + "\n")
        .map_err(|e| io(&e))?;
    for (name, bytes) in plots(&tr, args.controller).map_err(|e| io(&format!("plotting: {e}")))? {
        stage.write(name, bytes).map_err(|e| io(&e))?;
    }
    stage.commit().map_err(|e| io(&e))?;
    Ok(())
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disturbance_syntax() {
        let d = parse_disturbance("coulomb:0.05+triangle:10:0.2:-0.2").unwrap();
        assert_eq!(d.coulomb, 0.05);
        assert_eq!(
            d.d,
            Disturbance::Triangle {
                freq: 10.0,
                amp: 0.2,
                offset: -0.2
            }
        );
        let d = parse_disturbance("step:0.2:0.1 + sine:0.1:20pi").unwrap();
        match d.d {
            Disturbance::Sum(v) => {
                assert_eq!(v[0], Disturbance::Step { t0: 0.1, amp: 0.2 });
                match v[1] {
                    Disturbance::Sine { amp, omega, .. } => {
                        assert_eq!(amp, 0.1);
                        assert!((omega - 20.0 * std::f64::consts::PI).abs() < 1e-4);
                    }
                    ref o => panic!("{o:?}"),
                }
            }
            o => panic!("{o:?}"),
        }
        assert_eq!(
            parse_disturbance("none").unwrap(),
            DisturbanceArg::default()
        );
    }

    #[test]
    fn disturbance_errors_name_the_part() {
        let e = parse_disturbance("triangle:10:x:-0.2")
            .unwrap_err()
            .to_string();
        assert!(e.contains("triangle AMP = `x`"), "{e}");
        let e = parse_disturbance("coulomb:-1").unwrap_err().to_string();
        assert!(e.contains("coulomb FC must be >= 0"), "{e}");
        let e = parse_disturbance("sine:0.1").unwrap_err().to_string();
        assert!(e.contains("sine:AMP:W[:PHASE]"), "{e}");
        let e = parse_disturbance("wind:3").unwrap_err().to_string();
        assert!(e.contains("unknown kind `wind`"), "{e}");
        let e = parse_disturbance("sine:0.1:1e9").unwrap_err().to_string();
        assert!(e.contains("sine W must be in"), "{e}");
    }

    #[test]
    fn default_duration_covers_settling_and_steady_state() {
        // JCTOC k = 1024, r = 2: t_f = 4·(1/1024)^⅓ = 0.397 s → 0.6 s floor
        assert_eq!(default_duration(&LawConfig::jctoc(1024.0), 2.0, false), 0.6);
        // PD ω = 5.67 (Exp 3-3, settles 1.4 s in the thesis) → 1.5·5.8/5.67
        let d = default_duration(&LawConfig::Pd { omega: 5.67 }, 4.0, false);
        assert!(d > 1.4 && d < 1.6, "{d}");
        // with a disturbance the t ≥ 1.2 s window must exist
        assert!(default_duration(&LawConfig::jctoc(1024.0), 2.0, true) >= 2.0);
    }

    #[test]
    fn decimation_keeps_extremes() {
        let t: Vec<f64> = (0..10000).map(|k| k as f64).collect();
        let mut y = vec![0.0; 10000];
        y[4321] = 7.0;
        y[8000] = -3.0;
        let p = decimate(&t, &y, 100);
        assert!(p.len() <= 202);
        assert!(p.contains(&(4321.0, 7.0)) && p.contains(&(8000.0, -3.0)));
    }
}
