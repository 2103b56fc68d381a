//! The command-line options of `jcservo step`, split so that other commands
//! reuse the closed-loop part.
//!
//! ```text
//!  StepArgs ─┬─ #[command(flatten)] run: LoopArgs   controller, k, rf, lambda, wpd,
//!            │                                      amax, vmax,
//!            │                                      dob, disturbance, duration,
//!            │                                      sensor, model-a/b, plant-a/b
//!            └─ out: DIR
//! ```
//!
//! # Rules
//! * [`LoopArgs`] holds every option that defines one closed-loop run; a
//!   command that simulates the loop flattens it and puts
//!   [`LOOP_SYNTAX_HELP`] in its `after_help`.
//! * Values are only parsed here; their ranges are checked by
//!   [`super::build_config`] before anything runs, each with a message that
//!   names the option and its rule ([`StepError::Arg`]).

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use jcservo_testbench::closed_loop::LoopError;

/// Longest run accepted, s (one hour is 39.6 M samples; the trace then keeps
/// every N-th row, see [`MAX_ROWS`]).
pub(crate) const MAX_DURATION: f64 = 3600.0;
/// Most rows a trace keeps; longer runs record every ⌈samples/MAX_ROWS⌉-th.
pub(crate) const MAX_ROWS: usize = 1 << 21;
/// Default JCTOC admissible jerk, rad/s³.
pub(crate) const DEFAULT_K: f64 = 1024.0;
/// Default second-order TOC acceleration k_SO, rad/s².
pub(crate) const DEFAULT_K_SO: f64 = 100.0;
/// Default PD bandwidth ω_pd, rad/s (thesis Exp 3-1).
pub(crate) const DEFAULT_WPD: f64 = 18.5;

/// The `--dob` and `--disturbance` syntax, for the `after_help` of every
/// command that flattens [`LoopArgs`].
pub(crate) const LOOP_SYNTAX_HELP: &str = "\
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

REFERENCE (--reference): the target, relative to --theta0:
  step                       theta0 + rf from t = 0 on
  backforth:PERIOD[:DWELL]   at theta0 for DWELL s (default 0), then between
                             theta0 + rf and theta0, one move every PERIOD/2 s
                             (figures describe the first move)
  sine:PERIOD                theta0 + rf*(1 - cos(2*pi*t/PERIOD))/2: a swing
                             tracked with its rate and acceleration
                             (figures read the whole run as one move)
  e.g.  --reference backforth:2 --duration 3600   (a move every second, 1 h)
        --rf 0.1 --reference sine:20 --duration 60   (a slow swing, rare edges)";

/// What `jcservo step` writes, after [`LOOP_SYNTAX_HELP`] in its help.
const STEP_OUTPUT_HELP: &str = "\
OUTPUT: DIR/trace.csv, DIR/summary.json (SI units, null where a figure does
not exist), DIR/error.png, effort.png, switching.png, spectrum.png.";

/// The name of an option value as the command line spells it (and as
/// `summary.json` records it): `jctoc`, `quantised-raw`, …
pub(crate) fn value_name<E: ValueEnum>(v: E) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

/// Nominal control law.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum ControllerKind {
    /// Jerk-constrained time-optimal control.
    Jctoc,
    /// JCTOC time-optimal under jerk, acceleration and velocity bounds
    /// (`--amax`, `--vmax`; the drive's limits by default).
    JctocLim,
    /// PD by pole placement (double pole at −ω_pd).
    Pd,
    /// Second-order time-optimal control.
    Toc2,
}

/// What the DSP sees.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum SensorKind {
    /// θ and θ̇ exactly (rounded to f32).
    Ideal,
    /// 2¹⁸ counts/rev through the DSP-side state estimator (plant-model
    /// observer fed by the quantised POSITION and the applied voltage).
    Quantised,
    /// 2¹⁸ counts/rev and the raw Q16.16 M-method VELOCITY register, no
    /// estimator (shows the quantisation limit cycle).
    QuantisedRaw,
}

/// The options of one closed-loop run, shared by every command that
/// simulates the loop (flatten it with `#[command(flatten)]`).
#[derive(Args, Debug, Clone)]
pub(crate) struct LoopArgs {
    /// Nominal control law (default jctoc, the thesis's JCTOC).
    #[arg(long, value_enum, default_value_t = ControllerKind::Jctoc)]
    pub controller: ControllerKind,
    /// JCTOC and JCTOC-LIM: admissible jerk k in rad/s^3 (default 1024);
    /// TOC2: k_SO in rad/s^2 (default 100). Not used by PD.
    #[arg(long, allow_negative_numbers = true)]
    pub k: Option<f64>,
    /// Step size r, rad.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub rf: f64,
    /// JCTOC S-plane double pole lambda, 1/s (default 10). JCTOC and
    /// JCTOC-LIM only.
    #[arg(long, allow_negative_numbers = true)]
    pub lambda: Option<f64>,
    /// JCTOC-LIM admissible plant acceleration A, rad/s^2 [default:
    /// 0.65 x model b x 5.5 V, a 35 % margin for the observer]; at most
    /// b x 5.5 V - a x vmax.
    #[arg(long, allow_negative_numbers = true)]
    pub amax: Option<f64>,
    /// JCTOC-LIM admissible plant velocity V, rad/s [default: 190, the
    /// core's max_speed_rad_s 200 less 5 %]; at most 200.
    #[arg(long, allow_negative_numbers = true)]
    pub vmax: Option<f64>,
    /// PD bandwidth omega_pd, rad/s (default 18.5). PD only.
    #[arg(long, allow_negative_numbers = true)]
    pub wpd: Option<f64>,
    /// Disturbance observer (see OBSERVER below).
    #[arg(long, default_value = "none")]
    pub dob: String,
    /// Disturbance and friction (see DISTURBANCE below).
    #[arg(long, default_value = "none", allow_hyphen_values = true)]
    pub disturbance: String,
    /// Start position theta0, rad (e.g. 6283185.307 = 10^6 revolutions).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub theta0: f64,
    /// Reference: `step` | `backforth:PERIOD[:DWELL]` | `sine:PERIOD` (see REFERENCE below).
    #[arg(long, default_value = "step")]
    pub reference: String,
    /// Run length, s, at most 3600 [default: 1.5 x the ideal settling time,
    /// at least 0.6 s, and at least 2 s with a disturbance or observer; a
    /// repeating reference: 2 periods].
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
}

/// `jcservo step` arguments.
#[derive(Args, Debug, Clone)]
#[command(after_help = format!("{LOOP_SYNTAX_HELP}\n\n{STEP_OUTPUT_HELP}"))]
pub(crate) struct StepArgs {
    /// The closed-loop run.
    #[command(flatten)]
    pub run: LoopArgs,
    /// Output directory: created, or replaced whole and atomically if
    /// jcservo wrote it.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replacing a directory jcservo did not write.
    #[command(flatten)]
    pub force: crate::out::Force,
}

/// Why `jcservo step` failed.
#[derive(Debug, thiserror::Error)]
pub(crate) enum StepError {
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

/// A [`StepError::Arg`].
pub(crate) fn arg(msg: impl Into<String>) -> StepError {
    StepError::Arg(msg.into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names `summary.json` has always used for the controllers and
    /// sensors.
    #[test]
    fn value_names_are_the_summary_names() {
        assert_eq!(value_name(ControllerKind::Jctoc), "jctoc");
        assert_eq!(value_name(ControllerKind::JctocLim), "jctoc-lim");
        assert_eq!(value_name(ControllerKind::Pd), "pd");
        assert_eq!(value_name(ControllerKind::Toc2), "toc2");
        assert_eq!(value_name(SensorKind::Ideal), "ideal");
        assert_eq!(value_name(SensorKind::Quantised), "quantised");
        assert_eq!(value_name(SensorKind::QuantisedRaw), "quantised-raw");
    }
}
