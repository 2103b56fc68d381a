//! The `--disturbance` and `--dob` syntax, and numbers with a `pi` suffix.
//!
//! ```text
//!  "coulomb:0.05+triangle:10:0.2:-0.2"
//!     │ split at `+`, each term at `:`
//!     ├─ coulomb:FC ──────────────► plant friction (DisturbanceArg::coulomb)
//!     ├─ viscous:X ───────────────► plant friction (DisturbanceArg::viscous)
//!     └─ none | step | sine | triangle ──► Disturbance (one, or a Sum)
//!  "imp:45:20pi" ──► DobSpec (the DSP crate's syntax), "none" ──► None
//! ```
//!
//! # Rules
//! * A number may end in `pi` (`20pi` = 20π, `pi` = π) and must be finite.
//! * Each term has a fixed number of fields; a wrong count shows the term's
//!   form, an unknown kind lists the known ones.
//! * Ranges: step T0 ≥ 0 s; sine 0 < W < π/Ts; triangle 0 < FREQ < 1/(2Ts);
//!   coulomb FC ≥ 0 V; viscous X ≥ 0 1/s. Several friction terms add up.
//! * Every error names `--disturbance` (or `--dob`) and the offending part.

use jcservo_dsp::dob::DobSpec;
use jcservo_testbench::closed_loop::TS;
use jcservo_testbench::disturbance::Disturbance;
use jcservo_testbench::reference::RefKind;

use super::args::{arg, StepError};

/// A parsed `--disturbance`: the signal d(t) and plant friction.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct DisturbanceArg {
    /// Matched disturbance.
    pub d: Disturbance,
    /// Coulomb friction, V.
    pub coulomb: f64,
    /// Extra viscous friction, 1/s.
    pub viscous: f64,
}

/// An f64 with an optional `pi` suffix (`20pi` = 20π, `pi` = π).
pub(crate) fn parse_f64_pi(text: &str) -> Option<f64> {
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

/// A [`num`] that must be ≥ 0 `unit`.
fn non_negative(what: &'static str, text: &str, unit: &str) -> Result<f64, StepError> {
    let v = num(what, text)?;
    if v < 0.0 {
        return Err(arg(format!(
            "--disturbance {what} must be >= 0 {unit}, got {v}"
        )));
    }
    Ok(v)
}

/// Parses the `--disturbance` syntax (see the command's help).
pub(crate) fn parse_disturbance(text: &str) -> Result<DisturbanceArg, StepError> {
    let mut out = DisturbanceArg::default();
    let mut parts = Vec::new();
    let t = text.trim();
    if t.is_empty() {
        return Err(arg("--disturbance is empty (use `none`)"));
    }
    for term in t.split('+') {
        let term = term.trim();
        let f: Vec<&str> = term.split(':').collect();
        let arity = |lo: usize, hi: usize, form: &str| {
            if f.len() - 1 < lo || f.len() - 1 > hi {
                Err(arg(format!("--disturbance term `{term}`: expected {form}")))
            } else {
                Ok(())
            }
        };
        match f[0].to_ascii_lowercase().as_str() {
            "none" => arity(0, 0, "none")?,
            "step" => {
                arity(1, 2, "step:AMP[:T0]")?;
                parts.push(step_term(&f)?);
            }
            "sine" => {
                arity(2, 3, "sine:AMP:W[:PHASE]")?;
                parts.push(sine_term(&f)?);
            }
            "triangle" => {
                arity(3, 3, "triangle:FREQ:AMP:OFFSET")?;
                parts.push(triangle_term(&f)?);
            }
            "coulomb" => {
                arity(1, 1, "coulomb:FC")?;
                out.coulomb += non_negative("coulomb FC", f[1], "V")?;
            }
            "viscous" => {
                arity(1, 1, "viscous:X")?;
                out.viscous += non_negative("viscous X", f[1], "1/s")?;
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

/// `step:AMP[:T0]` (arity checked).
fn step_term(f: &[&str]) -> Result<Disturbance, StepError> {
    let amp = num("step AMP", f[1])?;
    let t0 = match f.get(2) {
        Some(x) => non_negative("step T0", x, "s")?,
        None => 0.0,
    };
    Ok(Disturbance::Step { t0, amp })
}

/// `sine:AMP:W[:PHASE]` (arity checked), W below the Nyquist rate.
fn sine_term(f: &[&str]) -> Result<Disturbance, StepError> {
    let amp = num("sine AMP", f[1])?;
    let omega = num("sine W", f[2])?;
    let phase = match f.get(3) {
        Some(x) => num("sine PHASE", x)?,
        None => 0.0,
    };
    if omega <= 0.0 || omega >= std::f64::consts::PI / TS {
        return Err(arg(format!(
            "--disturbance sine W must be in (0, pi/Ts = {:.0}) rad/s, got {omega}",
            std::f64::consts::PI / TS
        )));
    }
    Ok(Disturbance::Sine { amp, omega, phase })
}

/// `triangle:FREQ:AMP:OFFSET` (arity checked), FREQ below the Nyquist rate.
fn triangle_term(f: &[&str]) -> Result<Disturbance, StepError> {
    let freq = num("triangle FREQ", f[1])?;
    let amp = num("triangle AMP", f[2])?;
    let offset = num("triangle OFFSET", f[3])?;
    if freq <= 0.0 || freq >= 0.5 / TS {
        return Err(arg(format!(
            "--disturbance triangle FREQ must be in (0, {:.0}) Hz, got {freq}",
            0.5 / TS
        )));
    }
    Ok(Disturbance::Triangle { freq, amp, offset })
}

/// Parses `--dob`: `none` or a [`DobSpec`].
pub(crate) fn parse_dob(text: &str) -> Result<Option<DobSpec>, StepError> {
    if text.trim().eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    text.parse::<DobSpec>()
        .map(Some)
        .map_err(|e| arg(format!("--dob `{text}`: {e}")))
}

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
        assert_eq!(e, "--disturbance coulomb FC must be >= 0 V, got -1");
        let e = parse_disturbance("viscous:-2e-3").unwrap_err().to_string();
        assert_eq!(e, "--disturbance viscous X must be >= 0 1/s, got -0.002");
        let e = parse_disturbance("step:0.1:-1").unwrap_err().to_string();
        assert_eq!(e, "--disturbance step T0 must be >= 0 s, got -1");
        let e = parse_disturbance("sine:0.1").unwrap_err().to_string();
        assert!(e.contains("sine:AMP:W[:PHASE]"), "{e}");
        let e = parse_disturbance("wind:3").unwrap_err().to_string();
        assert!(e.contains("unknown kind `wind`"), "{e}");
        let e = parse_disturbance("sine:0.1:1e9").unwrap_err().to_string();
        assert!(e.contains("sine W must be in"), "{e}");
    }

    #[test]
    fn numbers_take_a_pi_suffix() {
        let pi = std::f64::consts::PI;
        assert_eq!(parse_f64_pi("pi"), Some(pi));
        assert_eq!(parse_f64_pi(" 20pi "), Some(20.0 * pi));
        assert_eq!(parse_f64_pi("-0.5PI"), Some(-0.5 * pi));
        assert_eq!(parse_f64_pi("2e-3"), Some(2e-3));
        assert_eq!(parse_f64_pi("x"), None);
        assert_eq!(parse_f64_pi("xpi"), None);
        let e = parse_disturbance("step:inf").unwrap_err().to_string();
        assert_eq!(e, "--disturbance step AMP must be finite, got `inf`");
        let e = parse_disturbance(" ").unwrap_err().to_string();
        assert_eq!(e, "--disturbance is empty (use `none`)");
    }

    #[test]
    fn dob_none_or_a_spec() {
        assert_eq!(parse_dob("none").unwrap(), None);
        assert_eq!(parse_dob(" NONE ").unwrap(), None);
        let spec = parse_dob("imp:45:20pi").unwrap().unwrap();
        assert_eq!(spec.to_string(), "imp:45:20pi");
        let e = parse_dob("bogus:1").unwrap_err().to_string();
        assert!(e.starts_with("--dob `bogus:1`: "), "{e}");
    }
}

/// Parses `--reference`: `step`, `backforth:PERIOD[:DWELL]` or `sine:PERIOD`.
pub(crate) fn parse_reference(text: &str) -> Result<RefKind, StepError> {
    let t = text.trim();
    let f: Vec<&str> = t.split(':').collect();
    let kind = match f[0].to_ascii_lowercase().as_str() {
        "step" if f.len() == 1 => RefKind::Step,
        "backforth" if (2..=3).contains(&f.len()) => {
            let n = |what: &str, s: &str| {
                parse_f64_pi(s).ok_or_else(|| {
                    arg(format!(
                        "--reference backforth {what} = `{s}` is not a number"
                    ))
                })
            };
            RefKind::BackForth {
                period: n("PERIOD", f[1])?,
                dwell: if f.len() == 3 { n("DWELL", f[2])? } else { 0.0 },
            }
        }
        "sine" if f.len() == 2 => RefKind::Sine {
            period: parse_f64_pi(f[1]).ok_or_else(|| {
                arg(format!(
                    "--reference sine PERIOD = `{}` is not a number",
                    f[1]
                ))
            })?,
        },
        _ => {
            return Err(arg(format!(
                "--reference `{t}`: expected step, backforth:PERIOD[:DWELL] or sine:PERIOD"
            )))
        }
    };
    kind.validate()
        .map_err(|e| arg(format!("--reference `{t}`: {e}")))?;
    Ok(kind)
}

#[cfg(test)]
mod reference_tests {
    use super::*;

    #[test]
    fn reference_syntax() {
        assert_eq!(parse_reference("step").unwrap(), RefKind::Step);
        assert_eq!(
            parse_reference("backforth:2").unwrap(),
            RefKind::BackForth {
                period: 2.0,
                dwell: 0.0
            }
        );
        assert_eq!(
            parse_reference("backforth:1.5:0.25").unwrap(),
            RefKind::BackForth {
                period: 1.5,
                dwell: 0.25
            }
        );
        assert_eq!(
            parse_reference("sine:20").unwrap(),
            RefKind::Sine { period: 20.0 }
        );
        assert_eq!(
            parse_reference("sine:-1").unwrap_err().to_string(),
            "--reference `sine:-1`: reference sine PERIOD must be finite and > 0 s, got -1"
        );
        assert_eq!(
            parse_reference("sine:x").unwrap_err().to_string(),
            "--reference sine PERIOD = `x` is not a number"
        );
        assert_eq!(
            parse_reference("backforth:0").unwrap_err().to_string(),
            "--reference `backforth:0`: reference backforth PERIOD must be finite and > 0 s, got 0"
        );
        assert_eq!(
            parse_reference("zigzag").unwrap_err().to_string(),
            "--reference `zigzag`: expected step, backforth:PERIOD[:DWELL] or sine:PERIOD"
        );
        assert!(parse_reference("backforth:x")
            .unwrap_err()
            .to_string()
            .contains("PERIOD = `x` is not a number"));
    }
}
