//! The pass criteria of a sweep: `key = "OP NUMBER [UNIT]"` over the
//! summary's keys.
//!
//! # Rules
//! * OP is one of `<`, `<=`, `>`, `>=`, `==`, `!=`; NUMBER is finite.
//! * A unit converts the number to the summary's SI units: `counts`/`count`
//!   → rad (2π/2¹⁸), `ms`, `us` → s, `mV` → V, `%` → /100; keys that name
//!   their unit (`latency.max_us`) take a plain number.
//! * The worst run of a criterion is its largest value for `<`, `<=`, `==`
//!   and `!=`, its smallest for `>` and `>=`.

use super::spec::bad;

/// 2π / 2¹⁸: one encoder count in rad.
pub(crate) const RAD_PER_COUNT: f64 = std::f64::consts::TAU / 262_144.0;

/// A comparison of a criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Op {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `==`
    Eq,
    /// `!=`
    Ne,
}

impl Op {
    /// `x OP bound`.
    pub(crate) fn holds(self, x: f64, bound: f64) -> bool {
        match self {
            Op::Lt => x < bound,
            Op::Le => x <= bound,
            Op::Gt => x > bound,
            Op::Ge => x >= bound,
            Op::Eq => x == bound,
            Op::Ne => x != bound,
        }
    }

    /// Larger values are worse (a `<`/`<=` bound), else smaller ones.
    pub(crate) fn larger_is_worse(self) -> bool {
        matches!(self, Op::Lt | Op::Le | Op::Eq | Op::Ne)
    }
}

/// A pass criterion on one summary key.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Criterion {
    /// The summary key (flattened: `latency.max_us`).
    pub key: String,
    /// The comparison.
    pub op: Op,
    /// The bound in the key's units.
    pub bound: f64,
    /// As written in the spec.
    pub text: String,
}

/// `key = "OP NUMBER [UNIT]"`.
pub(crate) fn criterion(key: &str, v: &toml::Value) -> Result<Criterion, String> {
    let form = "expected \"OP NUMBER [UNIT]\" with OP one of < <= > >= == !=";
    let text = v.as_str().ok_or_else(|| bad("criteria", key, form))?.trim();
    let ops = [
        ("<=", Op::Le),
        (">=", Op::Ge),
        ("==", Op::Eq),
        ("!=", Op::Ne),
        ("<", Op::Lt),
        (">", Op::Gt),
    ];
    let (op, rest) = ops
        .iter()
        .find_map(|(s, op)| text.strip_prefix(s).map(|r| (*op, r.trim())))
        .ok_or_else(|| bad("criteria", key, form))?;
    let mut words = rest.split_whitespace();
    let num: f64 = words
        .next()
        .and_then(|w| w.parse().ok())
        .filter(|x: &f64| x.is_finite())
        .ok_or_else(|| bad("criteria", key, form))?;
    let scale = match words.next() {
        None => 1.0,
        Some("counts" | "count") => RAD_PER_COUNT,
        Some("rad" | "s" | "V") => 1.0,
        Some("ms") => 1e-3,
        Some("us") => 1e-6,
        Some("mV") => 1e-3,
        Some("%") => 1e-2,
        Some(u) => {
            return Err(bad(
                "criteria",
                key,
                format!("unknown unit `{u}` (counts, rad, s, ms, us, V, mV, %)"),
            ))
        }
    };
    if words.next().is_some() {
        return Err(bad("criteria", key, form));
    }
    Ok(Criterion {
        key: key.to_string(),
        op,
        bound: num * scale,
        text: format!("{key} {text}"),
    })
}
