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
//! * The progress bar is drawn only when stderr is a terminal and the run
//!   has more than 20 000 samples ([`crate::out::progress`]).
//! * The writers are the shared ones of [`crate::out`]; the options of the
//!   loop itself are [`LoopArgs`], which other commands flatten too.
//!
//! # Modules
//! | module | content |
//! |---|---|
//! | [`args`] | clap options ([`StepArgs`] = [`LoopArgs`] + `--out`), [`StepError`] |
//! | [`syntax`] | `--disturbance` / `--dob` parsing, [`syntax::parse_f64_pi`] |
//! | [`figures`](mod@figures) | [`figures::Figures`] of a trace for `summary.json` |
//! | [`summary`] | [`LoopSummary`]: the `summary.json` keys every closed-loop command shares |
//! | [`plots`](mod@plots) | the PNG plots of a trace |
//! | this one | [`build_config`], [`run_step`] |
//!
//! # Files
//! | file | content |
//! |---|---|
//! | `trace.csv` | one row per sample, the columns of `closed_loop::Trace::columns` |
//! | `summary.json` | the figures and indices (see [`figures::Figures`]) and the run's settings |
//! | `error.png` | e1 (rad) and e1 in encoder counts over the second half |
//! | `effort.png` | u*, u applied (drawn as held steps); d and d̂ |
//! | `switching.png` | JCTOC: ρ, ν, e1 − E1, e2 − E2, S; TOC2: U, e1 − E* (not for PD) |
//! | `spectrum.png` | Gaussian-window spectrum of e1 for t ≥ 1.2 s (when the run is that long) |

pub(crate) mod args;
pub(crate) mod figures;
pub(crate) mod plots;
pub(crate) mod summary;
pub(crate) mod syntax;

use jcservo_dsp::jctoc_lim::JctocLimParams;
use jcservo_dsp::params::{JctocParams, Model};
use jcservo_testbench::closed_loop::{self, LawConfig, LoopConfig, SensorConfig, TS};
use jcservo_testbench::disturbance::Disturbance;
use jcservo_testbench::plant::PlantConfig;
use jcservo_testbench::reference::RefKind;

use crate::out::csv::Table;
use crate::out::progress::Progress;
use crate::out::{json, StagedDir};

pub(crate) use args::{
    ControllerKind, LoopArgs, SensorKind, StepArgs, StepError, DEFAULT_K, DEFAULT_K_SO,
    DEFAULT_WPD, MAX_DURATION, MAX_ROWS,
};
pub(crate) use plots::plots;
pub(crate) use summary::LoopSummary;
pub(crate) use syntax::{parse_disturbance, parse_dob, parse_reference};

use args::arg;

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
pub(crate) fn build_config(a: &LoopArgs) -> Result<LoopConfig, StepError> {
    if !a.rf.is_finite() || a.rf == 0.0 {
        return Err(arg(format!(
            "--rf (step size) must be finite and non-zero rad, got {}",
            a.rf
        )));
    }
    refuse_foreign_options(a)?;
    let law = law_config(a)?;
    let observer = parse_dob(&a.dob)?;
    let dist = parse_disturbance(&a.disturbance)?;
    if let Some(spec) = &observer {
        spec.validate(Some(TS as f32))
            .map_err(|e| arg(format!("--dob `{}`: {e}", a.dob)))?;
    }
    let (model_b, plant_a, plant_b) = plant_gains(a)?;
    let law = with_drive_limits(law, a, model_b)?;
    let disturbed = observer.is_some() || dist.d != Disturbance::None || dist.coulomb > 0.0;
    let reference = parse_reference(&a.reference)?;
    if !a.theta0.is_finite() || a.theta0.abs() > 1.0e12 {
        return Err(arg(format!(
            "--theta0 must be finite and within +-1e12 rad, got {}",
            a.theta0
        )));
    }
    let duration = run_duration(a, reference, &law, disturbed)?;
    let samples = (duration / TS).round() as usize;
    let record_every = samples.div_ceil(MAX_ROWS).max(1) as u32;
    let plant = PlantConfig {
        a: plant_a,
        b: plant_b,
        coulomb: dist.coulomb,
        viscous: dist.viscous,
        theta0: a.theta0,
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
        reference,
        duration,
        ts: TS,
        record_every,
        chain: None,
    })
}

/// Options of another law are refused, not ignored.
fn refuse_foreign_options(a: &LoopArgs) -> Result<(), StepError> {
    let c = a.controller;
    if a.k.is_some() && c == ControllerKind::Pd {
        return Err(arg("--k is not used by --controller pd (use --wpd)"));
    }
    if a.wpd.is_some() && c != ControllerKind::Pd {
        return Err(arg("--wpd is only used by --controller pd"));
    }
    let jctoc_like = matches!(c, ControllerKind::Jctoc | ControllerKind::JctocLim);
    if a.lambda.is_some() && !jctoc_like {
        return Err(arg(
            "--lambda is only used by --controller jctoc and jctoc-lim",
        ));
    }
    if a.amax.is_some() && c != ControllerKind::JctocLim {
        return Err(arg("--amax is only used by --controller jctoc-lim"));
    }
    if a.vmax.is_some() && c != ControllerKind::JctocLim {
        return Err(arg("--vmax is only used by --controller jctoc-lim"));
    }
    Ok(())
}

/// The law of `--controller` with its own options (the bounded JCTOC's A
/// and V come later, from the model: [`with_drive_limits`]).
fn law_config(a: &LoopArgs) -> Result<LawConfig, StepError> {
    let k_jerk = || finite_pos("--k (admissible jerk)", a.k.unwrap_or(DEFAULT_K), "rad/s^3");
    let lambda = || finite_pos("--lambda (S-plane pole)", a.lambda.unwrap_or(10.0), "1/s");
    Ok(match a.controller {
        ControllerKind::Jctoc => {
            let (k, lambda) = (k_jerk()?, lambda()?);
            match LawConfig::jctoc(k) {
                LawConfig::Jctoc { substeps, .. } => LawConfig::Jctoc {
                    k,
                    lambda,
                    substeps,
                },
                other => other,
            }
        }
        ControllerKind::JctocLim => {
            let (k, lambda) = (k_jerk()?, lambda()?);
            match LawConfig::jctoc_lim(k) {
                LawConfig::JctocLim {
                    amax,
                    vmax,
                    substeps,
                    ..
                } => LawConfig::JctocLim {
                    k,
                    amax,
                    vmax,
                    lambda,
                    substeps,
                },
                other => other,
            }
        }
        ControllerKind::Pd => LawConfig::Pd {
            omega: finite_pos(
                "--wpd (PD bandwidth)",
                a.wpd.unwrap_or(DEFAULT_WPD),
                "rad/s",
            )?,
        },
        ControllerKind::Toc2 => LawConfig::Toc2 {
            k_so: finite_pos(
                "--k (TOC acceleration k_SO)",
                a.k.unwrap_or(DEFAULT_K_SO),
                "rad/s^2",
            )?,
        },
    })
}

/// The model's gain and the plant's pole and gain (the plant defaults to
/// the model).
fn plant_gains(a: &LoopArgs) -> Result<(f64, f64, f64), StepError> {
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
    Ok((model_b, plant_a, plant_b))
}

/// The bounded JCTOC's A and V: defaults from the model, checked by the
/// law (`--amax`/`--vmax` named in the error); other laws pass unchanged.
fn with_drive_limits(law: LawConfig, a: &LoopArgs, model_b: f64) -> Result<LawConfig, StepError> {
    let LawConfig::JctocLim {
        k,
        lambda,
        substeps,
        ..
    } = law
    else {
        return Ok(law);
    };
    let m =
        Model::new(a.model_a as f32, model_b as f32, TS as f32).map_err(|e| arg(e.to_string()))?;
    let amax = a.amax.unwrap_or(JctocLimParams::default_amax(&m) as f64);
    let vmax = a.vmax.unwrap_or(JctocLimParams::default_vmax() as f64);
    let base = JctocParams::with_substeps(k as f32, lambda as f32, substeps)
        .map_err(|e| arg(e.to_string()))?;
    JctocLimParams::new(base, amax as f32, vmax as f32, &m).map_err(|e| {
        let opt = if e.name.starts_with("amax") {
            "--amax"
        } else {
            "--vmax"
        };
        arg(format!("{opt}: {e}"))
    })?;
    Ok(LawConfig::JctocLim {
        k,
        amax,
        vmax,
        lambda,
        substeps,
    })
}

/// `--duration`, or the default: a repeating reference runs two periods
/// (after its dwell), rounded up to the ms and at most the limit; a step
/// [`default_duration`].
fn run_duration(
    a: &LoopArgs,
    reference: RefKind,
    law: &LawConfig,
    disturbed: bool,
) -> Result<f64, StepError> {
    if let Some(d) = a.duration {
        if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION) {
            return Err(arg(format!(
                "--duration must be finite and in (0, {MAX_DURATION}] s, got {d}"
            )));
        }
        return Ok(d);
    }
    let up_to_ms = |t: f64| (t * 1000.0).ceil().min(MAX_DURATION * 1000.0) / 1000.0;
    Ok(match reference {
        RefKind::BackForth { period, dwell } => up_to_ms(dwell + 2.0 * period),
        RefKind::Sine { period } => up_to_ms(2.0 * period),
        RefKind::Step => default_duration(law, a.rf.abs(), disturbed),
    })
}

/// 1.5 × the ideal settling time (JCTOC 4·(r/2k)^⅓, PD ≈ 5.8/ω_pd for 2 %
/// of a critically damped pair, TOC2 2·√(r/k_SO)), at least 0.6 s; at least
/// 2 s when disturbed so that the t ≥ 1.2 s figures exist.
pub(crate) fn default_duration(law: &LawConfig, r: f64, disturbed: bool) -> f64 {
    let ideal = match *law {
        LawConfig::Jctoc { k, .. } => 4.0 * (r / (2.0 * k)).cbrt(),
        // the 7-segment time: never shorter than the unbounded JCTOC's, and
        // at most r/V + V/A + A/k (every segment at its bound)
        LawConfig::JctocLim { k, amax, vmax, .. } => {
            let r = r.abs();
            (4.0 * (r / (2.0 * k)).cbrt()).max(r / vmax + vmax / amax + amax / k)
        }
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
// The command
// ---------------------------------------------------------------------------

/// Runs `jcservo step`.
pub(crate) fn run_step(args: &StepArgs) -> Result<(), StepError> {
    let run = &args.run;
    let cfg = build_config(run)?;
    let io = |e: &dyn std::fmt::Display| StepError::Io {
        path: args.out.display().to_string(),
        msg: e.to_string(),
    };
    // DIR is checked before the run; the stage becomes DIR only once every
    // file is written. The closed loop checks the rest (DSP parameters, the
    // observer against the model and Ts) when it starts.
    let stage = StagedDir::new(&args.out, "step", args.force.force).map_err(|e| io(&e))?;
    let n = (cfg.duration / cfg.ts).round() as usize;
    let bar = Progress::new("simulating", n);
    let trace = closed_loop::run_with_progress(&cfg, &mut |f| bar.set_fraction(f));
    bar.finish();
    let tr = trace?;

    let summary = LoopSummary::new(run, &cfg, &tr);
    let json = json::to_pretty(&summary).map_err(|e| io(&e))?;
    let table = Table::from_columns(tr.columns()).map_err(|e| io(&e))?;

    let file = stage.create("trace.csv").map_err(|e| io(&e))?;
    table.write(file).map_err(|e| io(&e))?;
    stage.write("summary.json", json).map_err(|e| io(&e))?;
    for (name, bytes) in plots(&tr, run.controller).map_err(|e| io(&format!("plotting: {e}")))? {
        stage.write(name, bytes).map_err(|e| io(&e))?;
    }
    stage.commit().map_err(|e| io(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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

    fn loop_args(list: &[&str]) -> LoopArgs {
        #[derive(clap::Parser)]
        struct W {
            #[command(flatten)]
            a: LoopArgs,
        }
        let argv = std::iter::once("jcservo").chain(list.iter().copied());
        <W as clap::Parser>::try_parse_from(argv).unwrap().a
    }

    fn refused(list: &[&str]) -> String {
        build_config(&loop_args(list)).unwrap_err().to_string()
    }

    #[test]
    fn defaults_are_the_documented_ones() {
        // as the --help text states: k = 1024 rad/s^3, lambda = 10 1/s, k_SO = 100 rad/s^2,
        // omega_pd = 18.5 rad/s, r = 2 rad, plant = model (a = 0.001642, b = 180.5)
        let c = build_config(&loop_args(&["--controller", "jctoc"])).unwrap();
        assert!(
            matches!(c.law, LawConfig::Jctoc { k, lambda, .. } if k == 1024.0 && lambda == 10.0)
        );
        assert_eq!((c.r, c.model_a, c.model_b), (2.0, 0.001642, 180.5));
        assert_eq!((c.plant.a, c.plant.b), (0.001642, 180.5));
        assert_eq!(c.ts, 8192.0 / 90.0e6);
        let c = build_config(&loop_args(&["--controller", "toc2"])).unwrap();
        assert_eq!(c.law, LawConfig::Toc2 { k_so: 100.0 });
        let c = build_config(&loop_args(&["--controller", "pd", "--plant-b", "170"])).unwrap();
        assert_eq!(c.law, LawConfig::Pd { omega: 18.5 });
        assert_eq!((c.plant.b, c.model_b), (170.0, 180.5));
    }

    #[test]
    fn the_controller_defaults_to_jctoc() {
        // no --controller: the thesis's JCTOC at its defaults, not PD or TOC2
        let c = build_config(&loop_args(&[])).unwrap();
        assert!(
            matches!(c.law, LawConfig::Jctoc { k, lambda, .. } if k == 1024.0 && lambda == 10.0),
            "{:?}",
            c.law
        );
        // and the options that belong to another law are still refused
        assert_eq!(
            refused(&["--wpd", "20"]),
            refused(&["--controller", "jctoc", "--wpd", "20"])
        );
    }

    #[test]
    fn jctoc_lim_defaults_options_and_ranges() {
        // defaults: A = 0.65 x b x 5.5 V for the model's b, V = 0.95 x 200 rad/s
        let c = build_config(&loop_args(&["--controller", "jctoc-lim", "--k", "1e5"])).unwrap();
        match c.law {
            LawConfig::JctocLim {
                k,
                amax,
                vmax,
                lambda,
                ..
            } => {
                assert_eq!((k, lambda), (1e5, 10.0));
                assert!((amax - 0.65 * 180.5 * 5.5).abs() < 1e-3, "{amax}");
                assert!((vmax - 190.0).abs() < 1e-4, "{vmax}");
            }
            other => panic!("{other:?}"),
        }
        let c = build_config(&loop_args(&[
            "--controller",
            "jctoc-lim",
            "--model-b",
            "100",
        ]))
        .unwrap();
        assert!(matches!(c.law, LawConfig::JctocLim { amax, .. }
            if (amax - 0.65 * 100.0 * 5.5).abs() < 1e-3));
        let c = build_config(&loop_args(&[
            "--controller",
            "jctoc-lim",
            "--amax",
            "500",
            "--vmax",
            "100",
        ]))
        .unwrap();
        assert!(matches!(c.law, LawConfig::JctocLim { amax, vmax, .. }
            if amax == 500.0 && vmax == 100.0));
        assert_eq!(
            refused(&["--controller", "jctoc-lim", "--amax", "2000"]),
            "--amax: amax (admissible acceleration) must be finite, > 0 and \
             <= b*5.5 V - a*vmax (what the driver can give), got 2000"
        );
        assert_eq!(
            refused(&["--controller", "jctoc-lim", "--vmax", "300"]),
            "--vmax: vmax (admissible velocity) must be finite, > 0 and \
             <= 200 rad/s (the core's max_speed_rad_s), got 300"
        );
        assert_eq!(
            refused(&["--controller", "jctoc", "--amax", "500"]),
            "--amax is only used by --controller jctoc-lim"
        );
        assert_eq!(
            refused(&["--controller", "pd", "--vmax", "50"]),
            "--vmax is only used by --controller jctoc-lim"
        );
    }

    #[test]
    fn options_of_another_law_are_refused() {
        let cases: [(&[&str], &str); 5] = [
            (
                &["--controller", "pd", "--k", "3"],
                "--k is not used by --controller pd (use --wpd)",
            ),
            (
                &["--controller", "pd", "--k", "3", "--lambda", "4"],
                "--k is not used by --controller pd (use --wpd)",
            ),
            (
                &["--controller", "jctoc", "--wpd", "3"],
                "--wpd is only used by --controller pd",
            ),
            (
                &["--controller", "toc2", "--wpd", "3", "--lambda", "4"],
                "--wpd is only used by --controller pd",
            ),
            (
                &["--controller", "toc2", "--lambda", "4"],
                "--lambda is only used by --controller jctoc and jctoc-lim",
            ),
        ];
        for (list, want) in cases {
            assert_eq!(refused(list), want, "{list:?}");
        }
    }

    #[test]
    fn ranges_are_checked_with_the_rule_in_the_message() {
        let cases: [(&[&str], &str); 9] = [
            (
                &["--rf", "0"],
                "--rf (step size) must be finite and non-zero rad, got 0",
            ),
            (
                &["--lambda", "-1"],
                "--lambda (S-plane pole) must be finite and > 0 1/s, got -1",
            ),
            (
                &["--model-a", "-1"],
                "--model-a must be finite and >= 0 1/s, got -1",
            ),
            (
                &["--model-b", "0"],
                "--model-b must be finite and > 0 rad/(V s^2), got 0",
            ),
            (
                &["--plant-a", "-2"],
                "--plant-a must be finite and >= 0 1/s, got -2",
            ),
            (
                &["--plant-b", "inf"],
                "--plant-b must be finite and > 0 rad/(V s^2), got inf",
            ),
            (
                &["--duration", "3601"],
                "--duration must be finite and in (0, 3600] s, got 3601",
            ),
            (
                &["--theta0", "nan"],
                "--theta0 must be finite and within +-1e12 rad, got NaN",
            ),
            (
                &["--reference", "backforth:1:-1"],
                "--reference `backforth:1:-1`: reference backforth DWELL must be finite and >= 0 s, got -1",
            ),
        ];
        for (list, want) in cases {
            let mut argv = vec!["--controller", "jctoc"];
            argv.extend_from_slice(list);
            assert_eq!(refused(&argv), want, "{list:?}");
        }
    }
}
