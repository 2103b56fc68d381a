//! The DC-IDOB family of disturbance observers (thesis ch. 4, SPEC §4).
//!
//! A matched disturbance `d` (volts, added to the control voltage) is
//! estimated from the measured position θ and velocity θ̇ and the voltage
//! actually applied, and the controller subtracts the estimate:
//! `u = u* − d̂`.
//!
//! ```text
//!            d ──┐
//!   u* ──(+)──u──▶ sat ──u_a──(+)──▶ b/(s(s+a)) ──▶ θ, θ̇
//!         ▲−                      │                  │
//!         │                       ▼                  ▼
//!         │       ┌──────────────────────────────────────────┐
//!         └── d̂ ──┤ w = (θ̇ + a·θ)/b − ∫(u_a + d̂) dt ;  d̂ = C·w │
//!                 └──────────────────────────────────────────┘
//! ```
//!
//! # The integral form
//!
//! With `y = (θ̇ + a·θ)/b` the plant gives `ẏ = u_a + d` exactly, so
//! `w = y − y(0) − ∫(u_a + d̂) dt = ∫(d − d̂) dt`: no differentiation, and the
//! estimate never winds up on saturation because the *applied* voltage is
//! integrated.  The loop `d̂ = C(s)·w` then gives
//! `d̂/d = C/(s + C) = B(s)/(s·D(s) + B(s))` for `C = B/D`.
//!
//! # Discretisation (the stated method)
//!
//! * **The integral is exact.**  Between samples `u_a` and `d̂` are held
//!   (zero-order hold), so `∫(u_a + d̂) dt` over one period is exactly
//!   `Ts·(u_a,k−1 + d̂_k−1)`, and `w` is kept as a state:
//!   `w_k = w_k−1 + (y_k − y_k−1) − Ts·(u_a,k−1 + d̂_k−1)`.
//!   This is the integral form rearranged so that `w` (small) rather than the
//!   ever-growing integral is stored in `f32`; the rounding of each `y_k`
//!   telescopes away instead of accumulating.
//!   `w` starts from 0 at the first sample after [`Dob::new`] / [`Dob::reset`]
//!   (that first call only records `y_0` and returns 0).
//! * **C(s) is discretised by Tustin** (bilinear, `s = K·(z−1)/(z+1)`), with
//!   `K = 2/Ts`, except for [`DobSpec::Imp`] and [`DobSpec::Mimp`], which
//!   pre-warp at the internal-model frequency ω (`K = ω/tan(ω·Ts/2)`) so that
//!   the poles of `C` land exactly on `e^{±jωTs}` and the sinusoid is rejected
//!   exactly.
//! * **Causality.**  `d̂_k` uses `w` up to and including sample `k` (a
//!   proper `C` has a direct feed-through term); `d̂_k` itself can only act on
//!   `w` from sample `k+1` on, which is the one-sample delay that the
//!   zero-order hold puts in any sampled loop.  The discrete loop is therefore
//!   `d̂(z)/d = C_d(z)/(jω) / (1 + C_d(z)·Ts/(z−1))`, `z = e^{jωTs}`, for a
//!   sinusoidal `d` sampled at the same instants: the `d → w` path is the
//!   exact integral, the `d̂ → w` path a forward-Euler integrator.  Compared
//!   with the continuous `C/(s + C)` the relative error is about
//!   `j·(ω·Ts/2)·T(jω)`, i.e. at most `≈ ωn·Ts/2` rad for the low-pass
//!   presets.  Measured from the f32 coefficients as they run, 1 rad/s to a
//!   tenth of Nyquist (3451 rad/s), worst |error|: IDOB 100 0.04 dB / 0.13°,
//!   T1O2 650 0.13 dB / 0.50°, T2O3 265 0.13 dB / 0.47°, IMP 45 0.05 dB /
//!   0.23°, MIMP 82 0.07 dB / 0.25°, T3O3 265 0.32 dB / 1.2° — but T3O3 at
//!   ωn = 650 reaches 0.72 dB / 3.0°: the error grows with ωn·Ts, most for the
//!   high-type presets whose d̂/d rolls off slowest.
//!
//! # Realisation (f32 on the DSP)
//!
//! The discrete `C_d(z)` runs in **delta form** of a controllable-canonical
//! state-space realisation, computed in `f64` at construction and rounded to
//! `f32` once:
//!
//! ```text
//!   d̂_k   = H·x_k + J·w_k
//!   x_k+1 = x_k + (E·x_k + F·w_k)          E = A_d − I   (small, ~ωn·Ts)
//! ```
//!
//! Storing `E = A_d − I` instead of `A_d` keeps the pole positions accurate
//! to f32 *relative* precision of their distance from `z = 1` (a direct-form
//! filter at ωn·Ts ≈ 0.06 would lose most of its digits there), and poles at
//! `s = 0` (T2O2, T2O3, T3O3) stay exactly at `z = 1`.
//!
//! # Validation
//!
//! [`Dob::new`] rejects, with an error that names the parameter:
//! non-finite or non-positive ωn, ω, Ts, b; non-finite a; ω at or above the
//! Nyquist frequency π/Ts; non-finite coefficients; an all-zero denominator;
//! an improper `C` (deg B > deg D); deg D > 4; a continuous closed loop
//! `s·D(s) + B(s)` that is not Hurwitz (Routh–Hurwitz); and a *discrete*
//! observer loop that is unstable at this Ts (too fast an observer for the
//! sample rate, e.g. IDOB with ωn·Ts > 2).

use core::f32::consts::PI;
use core::fmt;
use core::str::FromStr;

// ---------------------------------------------------------------------------
// Limits
// ---------------------------------------------------------------------------

/// Highest degree of the compensator's denominator D(s).
pub const MAX_ORDER: usize = 4;
/// Number of polynomial coefficients in [`DobSpec::General`] (degrees 0..=4).
pub const NCOEF: usize = MAX_ORDER + 1;

// ---------------------------------------------------------------------------
// Specification
// ---------------------------------------------------------------------------

/// Which observer, with its design frequencies in rad/s.
///
/// The table of SPEC §4; `wn` is ωn, `w` the internal-model frequency ω.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DobSpec {
    /// IDOB = T1O1: `C = ωn`, `d̂/d = ωn/(s+ωn)`.
    Idob { wn: f32 },
    /// `C = ωn²/(s+2ωn)`, `d̂/d = ωn²/(s+ωn)²`.
    T1o2 { wn: f32 },
    /// `C = ωn³/(s²+3ωn·s+3ωn²)`, `d̂/d = ωn³/(s+ωn)³`.
    T1o3 { wn: f32 },
    /// `C = (2ωn·s+ωn²)/s`, `d̂/d = (2ωn·s+ωn²)/(s+ωn)²`.
    T2o2 { wn: f32 },
    /// `C = (3ωn²·s+ωn³)/(s²+3ωn·s)`, `d̂/d = (3ωn²·s+ωn³)/(s+ωn)³`.
    T2o3 { wn: f32 },
    /// `C = (3ωn·s²+3ωn²·s+ωn³)/s²`, `d̂/d = (3ωn·s²+3ωn²·s+ωn³)/(s+ωn)³`.
    T3o3 { wn: f32 },
    /// Internal model of a sinusoid ω: `C = H/(s²+ω²)`,
    /// `H = 3ωn·s² + (3ωn²−ω²)·s + ωn³`, `d̂/d = H/(s+ωn)³`.
    Imp { wn: f32, w: f32 },
    /// Modified internal model: `C = H/((s+4ωn)(s²+ω²))`,
    /// `H = (6ωn²−ω²)·s² + 4ωn(ωn²−ω²)·s + ωn⁴`, `d̂/d = H/(s+ωn)⁴`.
    Mimp { wn: f32, w: f32 },
    /// Any proper `C(s) = B(s)/D(s)`.  Coefficients in **ascending powers
    /// of s**: `num[i]` and `den[i]` multiply `s^i` (so `den = [3, 1, 0, 0, 0]`
    /// is `s + 3`).  Trailing zeros set the degree.
    General {
        num: [f32; NCOEF],
        den: [f32; NCOEF],
    },
}

/// A polynomial in ascending powers of s (index = power), f64.
pub type Poly = [f64; NCOEF + 1];

impl DobSpec {
    /// Short lower-case name (`"idob"`, `"t1o2"`, …, `"general"`).
    pub fn name(&self) -> &'static str {
        match self {
            DobSpec::Idob { .. } => "idob",
            DobSpec::T1o2 { .. } => "t1o2",
            DobSpec::T1o3 { .. } => "t1o3",
            DobSpec::T2o2 { .. } => "t2o2",
            DobSpec::T2o3 { .. } => "t2o3",
            DobSpec::T3o3 { .. } => "t3o3",
            DobSpec::Imp { .. } => "imp",
            DobSpec::Mimp { .. } => "mimp",
            DobSpec::General { .. } => "general",
        }
    }

    /// Checks the design frequencies (finite, > 0; ω below π/Ts when `ts` is
    /// given) and the general coefficients (finite).
    pub fn validate(&self, ts: Option<f32>) -> Result<(), DobError> {
        let pos = |name: &'static str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(DobError::Param {
                    name,
                    rule: "finite and > 0 rad/s",
                    got: v,
                })
            }
        };
        match *self {
            DobSpec::Idob { wn }
            | DobSpec::T1o2 { wn }
            | DobSpec::T1o3 { wn }
            | DobSpec::T2o2 { wn }
            | DobSpec::T2o3 { wn }
            | DobSpec::T3o3 { wn } => pos("wn (observer bandwidth)", wn),
            DobSpec::Imp { wn, w } | DobSpec::Mimp { wn, w } => {
                pos("wn (observer bandwidth)", wn)?;
                pos("w (internal-model frequency)", w)?;
                if let Some(ts) = ts {
                    let nyq = PI / ts;
                    if w >= nyq {
                        return Err(DobError::AboveNyquist { w, nyquist: nyq });
                    }
                }
                Ok(())
            }
            DobSpec::General { num, den } => {
                for (i, v) in num.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(DobError::NonFiniteCoef {
                            which: "numerator B(s)",
                            power: i,
                            got: *v,
                        });
                    }
                }
                for (i, v) in den.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(DobError::NonFiniteCoef {
                            which: "denominator D(s)",
                            power: i,
                            got: *v,
                        });
                    }
                }
                Ok(())
            }
        }
    }

    /// The compensator `C(s) = B(s)/D(s)` as (B, D), ascending powers, f64.
    /// Does not validate.
    pub fn compensator(&self) -> (Poly, Poly) {
        let mut b = [0.0f64; NCOEF + 1];
        let mut d = [0.0f64; NCOEF + 1];
        match *self {
            DobSpec::Idob { wn } => {
                let n = wn as f64;
                b[0] = n;
                d[0] = 1.0;
            }
            DobSpec::T1o2 { wn } => {
                let n = wn as f64;
                b[0] = n * n;
                d[0] = 2.0 * n;
                d[1] = 1.0;
            }
            DobSpec::T1o3 { wn } => {
                let n = wn as f64;
                b[0] = n * n * n;
                d[0] = 3.0 * n * n;
                d[1] = 3.0 * n;
                d[2] = 1.0;
            }
            DobSpec::T2o2 { wn } => {
                let n = wn as f64;
                b[0] = n * n;
                b[1] = 2.0 * n;
                d[1] = 1.0;
            }
            DobSpec::T2o3 { wn } => {
                let n = wn as f64;
                b[0] = n * n * n;
                b[1] = 3.0 * n * n;
                d[1] = 3.0 * n;
                d[2] = 1.0;
            }
            DobSpec::T3o3 { wn } => {
                let n = wn as f64;
                b[0] = n * n * n;
                b[1] = 3.0 * n * n;
                b[2] = 3.0 * n;
                d[2] = 1.0;
            }
            DobSpec::Imp { wn, w } => {
                let (n, w) = (wn as f64, w as f64);
                b[0] = n * n * n;
                b[1] = 3.0 * n * n - w * w;
                b[2] = 3.0 * n;
                d[0] = w * w;
                d[2] = 1.0;
            }
            DobSpec::Mimp { wn, w } => {
                let (n, w) = (wn as f64, w as f64);
                b[0] = n * n * n * n;
                b[1] = 4.0 * n * (n * n - w * w);
                b[2] = 6.0 * n * n - w * w;
                // (s + 4ωn)(s² + ω²) = s³ + 4ωn·s² + ω²·s + 4ωn·ω²
                d[0] = 4.0 * n * w * w;
                d[1] = w * w;
                d[2] = 4.0 * n;
                d[3] = 1.0;
            }
            DobSpec::General { num, den } => {
                for i in 0..NCOEF {
                    b[i] = num[i] as f64;
                    d[i] = den[i] as f64;
                }
            }
        }
        (b, d)
    }

    /// The continuous closed loop `d̂/d = B(s)/(s·D(s) + B(s))` as
    /// (numerator, denominator), ascending powers.  Does not validate.
    pub fn closed_loop(&self) -> (Poly, Poly) {
        let (b, d) = self.compensator();
        let mut den = b;
        for i in 0..NCOEF {
            den[i + 1] += d[i];
        }
        (b, den)
    }

    /// Tustin constant K in `s = K·(z−1)/(z+1)`: `2/Ts`, or pre-warped at ω
    /// for the internal-model observers.
    pub fn tustin_k(&self, ts: f64) -> f64 {
        match *self {
            DobSpec::Imp { w, .. } | DobSpec::Mimp { w, .. } => {
                let w = w as f64;
                w / libm::tan(w * ts / 2.0)
            }
            _ => 2.0 / ts,
        }
    }
}

// ---------------------------------------------------------------------------
// Display / parsing of a spec: "idob:100", "imp:45:20pi", "general:B:D"
// ---------------------------------------------------------------------------

/// Writes `v` as `Npi` when it is an integer multiple of π in f32 (so that
/// the text parses back to the same value), else as a plain number.
fn write_freq(f: &mut fmt::Formatter<'_>, v: f32) -> fmt::Result {
    let m = v / PI;
    if m != 0.0 && libm::truncf(m) == m && libm::fabsf(m) < 1.0e6 && m * PI == v {
        write!(f, "{}pi", m)
    } else {
        write!(f, "{}", v)
    }
}

impl fmt::Display for DobSpec {
    /// The same syntax [`FromStr`] accepts: `idob:100`, `imp:45:20pi`,
    /// `general:b0,b1:d0,d1` (ascending powers).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            DobSpec::Idob { wn }
            | DobSpec::T1o2 { wn }
            | DobSpec::T1o3 { wn }
            | DobSpec::T2o2 { wn }
            | DobSpec::T2o3 { wn }
            | DobSpec::T3o3 { wn } => {
                write!(f, "{}:", self.name())?;
                write_freq(f, wn)
            }
            DobSpec::Imp { wn, w } | DobSpec::Mimp { wn, w } => {
                write!(f, "{}:", self.name())?;
                write_freq(f, wn)?;
                write!(f, ":")?;
                write_freq(f, w)
            }
            DobSpec::General { num, den } => {
                let deg = |p: &[f32; NCOEF]| p.iter().rposition(|c| *c != 0.0).unwrap_or(0);
                write!(f, "general:")?;
                for (i, c) in num.iter().take(deg(&num) + 1).enumerate() {
                    if i > 0 {
                        write!(f, ",")?;
                    }
                    write!(f, "{}", c)?;
                }
                write!(f, ":")?;
                for (i, c) in den.iter().take(deg(&den) + 1).enumerate() {
                    if i > 0 {
                        write!(f, ",")?;
                    }
                    write!(f, "{}", c)?;
                }
                Ok(())
            }
        }
    }
}

/// A short copy of the offending text (no heap: at most 31 bytes kept).
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Snippet {
    buf: [u8; 31],
    len: u8,
}

impl Snippet {
    fn new(s: &str) -> Snippet {
        let mut buf = [0u8; 31];
        let mut len = 0;
        for ch in s.chars() {
            let n = ch.len_utf8();
            if len + n > buf.len() {
                break;
            }
            ch.encode_utf8(&mut buf[len..len + n]);
            len += n;
        }
        Snippet {
            buf,
            len: len as u8,
        }
    }
    /// The kept text.
    pub fn as_str(&self) -> &str {
        core::str::from_utf8(&self.buf[..self.len as usize]).unwrap_or("")
    }
}

impl fmt::Debug for Snippet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

/// Why a `--dob` text did not parse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DobParseError {
    /// The name before the first `:` is not an observer.
    UnknownKind(Snippet),
    /// Wrong number of `:`-separated parts for this observer.
    Arity {
        kind: &'static str,
        expected: &'static str,
    },
    /// A part that should be a number is not one.
    BadNumber {
        /// Which parameter (e.g. `"wn"`).
        part: &'static str,
        /// The text received.
        text: Snippet,
    },
    /// More coefficients than degree 4.
    TooManyCoefs { part: &'static str },
}

impl fmt::Display for DobParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DobParseError::UnknownKind(s) => write!(
                f,
                "unknown observer `{}`: expected one of idob, t1o1, t1o2, t1o3, t2o2, t2o3, \
                 t3o3, imp, mimp, general",
                s.as_str()
            ),
            DobParseError::Arity { kind, expected } => {
                write!(f, "observer `{}` takes the form {}", kind, expected)
            }
            DobParseError::BadNumber { part, text } => write!(
                f,
                "observer parameter {} = `{}` is not a number (examples: 650, 2.5e2, 20pi)",
                part,
                text.as_str()
            ),
            DobParseError::TooManyCoefs { part } => {
                write!(f, "observer {}: at most 5 coefficients (degree 4)", part)
            }
        }
    }
}

/// Parses a number with an optional `pi` suffix: `650`, `2.5e2`, `20pi`,
/// `pi`, `0.5pi`.
pub fn parse_number(part: &'static str, text: &str) -> Result<f32, DobParseError> {
    let t = text.trim();
    let bad = || DobParseError::BadNumber {
        part,
        text: Snippet::new(text),
    };
    let lower_ends_pi = t.len() >= 2 && t[t.len() - 2..].eq_ignore_ascii_case("pi");
    let (mant, scale) = if lower_ends_pi {
        (&t[..t.len() - 2], PI)
    } else {
        (t, 1.0)
    };
    let m: f32 = if lower_ends_pi && mant.is_empty() {
        1.0
    } else {
        mant.parse().map_err(|_| bad())?
    };
    let v = m * scale;
    if v.is_nan() {
        return Err(bad());
    }
    Ok(v)
}

fn parse_coefs(part: &'static str, text: &str) -> Result<[f32; NCOEF], DobParseError> {
    let mut out = [0.0f32; NCOEF];
    for (i, c) in text.split(',').enumerate() {
        if i >= NCOEF {
            return Err(DobParseError::TooManyCoefs { part });
        }
        out[i] = parse_number(part, c)?;
    }
    Ok(out)
}

impl FromStr for DobSpec {
    type Err = DobParseError;

    /// `idob:WN`, `t1o1:WN` (= idob), `t1o2:WN`, `t1o3:WN`, `t2o2:WN`,
    /// `t2o3:WN`, `t3o3:WN`, `imp:WN:W`, `mimp:WN:W`,
    /// `general:B0,B1,…:D0,D1,…` (ascending powers of s).  Names are
    /// case-insensitive; numbers accept a `pi` suffix (`20pi` = 20π).
    /// Ranges are checked later by [`DobSpec::validate`] / [`Dob::new`];
    /// `none` is the caller's business.
    fn from_str(s: &str) -> Result<DobSpec, DobParseError> {
        let mut parts = s.trim().split(':');
        let kind = parts.next().unwrap_or("");
        let p1 = parts.next();
        let p2 = parts.next();
        let extra = parts.next().is_some();
        let lower = |k: &str| -> ([u8; 8], usize) {
            let mut buf = [0u8; 8];
            let n = k.len().min(8);
            for (i, ch) in k.bytes().take(8).enumerate() {
                buf[i] = ch.to_ascii_lowercase();
            }
            (buf, n)
        };
        let (buf, n) = lower(kind.trim());
        let key: &[u8] = if kind.trim().len() > 8 {
            b"?"
        } else {
            &buf[..n]
        };
        let one = |name: &'static str| -> Result<f32, DobParseError> {
            match (p1, p2, extra) {
                (Some(a), None, false) => parse_number("wn", a),
                _ => Err(DobParseError::Arity {
                    kind: name,
                    expected: "NAME:WN (e.g. t1o2:650)",
                }),
            }
        };
        let two = |name: &'static str| -> Result<(f32, f32), DobParseError> {
            match (p1, p2, extra) {
                (Some(a), Some(b), false) => Ok((parse_number("wn", a)?, parse_number("w", b)?)),
                _ => Err(DobParseError::Arity {
                    kind: name,
                    expected: "NAME:WN:W (e.g. imp:45:20pi)",
                }),
            }
        };
        match key {
            b"idob" | b"t1o1" => Ok(DobSpec::Idob { wn: one("idob")? }),
            b"t1o2" => Ok(DobSpec::T1o2 { wn: one("t1o2")? }),
            b"t1o3" => Ok(DobSpec::T1o3 { wn: one("t1o3")? }),
            b"t2o2" => Ok(DobSpec::T2o2 { wn: one("t2o2")? }),
            b"t2o3" => Ok(DobSpec::T2o3 { wn: one("t2o3")? }),
            b"t3o3" => Ok(DobSpec::T3o3 { wn: one("t3o3")? }),
            b"imp" => {
                let (wn, w) = two("imp")?;
                Ok(DobSpec::Imp { wn, w })
            }
            b"mimp" => {
                let (wn, w) = two("mimp")?;
                Ok(DobSpec::Mimp { wn, w })
            }
            b"general" => match (p1, p2, extra) {
                (Some(a), Some(b), false) => Ok(DobSpec::General {
                    num: parse_coefs("B (numerator)", a)?,
                    den: parse_coefs("D (denominator)", b)?,
                }),
                _ => Err(DobParseError::Arity {
                    kind: "general",
                    expected: "general:B0,B1,..:D0,D1,.. (ascending powers of s)",
                }),
            },
            _ => Err(DobParseError::UnknownKind(Snippet::new(kind))),
        }
    }
}

// ---------------------------------------------------------------------------
// Errors of construction
// ---------------------------------------------------------------------------

/// Why an observer cannot be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DobError {
    /// A scalar parameter outside its range.
    Param {
        name: &'static str,
        rule: &'static str,
        got: f32,
    },
    /// ω at or above the Nyquist frequency π/Ts.
    AboveNyquist { w: f32, nyquist: f32 },
    /// A NaN or infinite coefficient of C(s).
    NonFiniteCoef {
        which: &'static str,
        power: usize,
        got: f32,
    },
    /// D(s) is identically zero.
    ZeroDenominator,
    /// deg B > deg D.
    Improper { deg_num: usize, deg_den: usize },
    /// deg D above [`MAX_ORDER`].
    OrderTooHigh { deg_den: usize },
    /// `s·D(s) + B(s)` has a root with real part ≥ 0.
    NotHurwitz,
    /// The discrete observer loop at this Ts is unstable (or marginal).
    DiscreteUnstable,
}

impl fmt::Display for DobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            DobError::Param { name, rule, got } => {
                write!(f, "observer {} must be {}, got {}", name, rule, got)
            }
            DobError::AboveNyquist { w, nyquist } => write!(
                f,
                "observer w (internal-model frequency) must be below the Nyquist frequency \
                 pi/Ts = {} rad/s, got {}",
                nyquist, w
            ),
            DobError::NonFiniteCoef { which, power, got } => write!(
                f,
                "observer {} coefficient of s^{} must be finite, got {}",
                which, power, got
            ),
            DobError::ZeroDenominator => {
                write!(f, "observer denominator D(s) must not be identically zero")
            }
            DobError::Improper { deg_num, deg_den } => write!(
                f,
                "observer C(s) = B(s)/D(s) must be proper (deg B <= deg D), got deg B = {}, \
                 deg D = {}",
                deg_num, deg_den
            ),
            DobError::OrderTooHigh { deg_den } => write!(
                f,
                "observer denominator D(s) degree must be <= {}, got {}",
                MAX_ORDER, deg_den
            ),
            DobError::NotHurwitz => write!(
                f,
                "observer closed loop s*D(s) + B(s) is not Hurwitz (a root has real part >= 0): \
                 d-hat/d would be unstable"
            ),
            DobError::DiscreteUnstable => write!(
                f,
                "observer loop is unstable when sampled at Ts: reduce wn (or Ts); \
                 the sampled loop needs roughly wn*Ts < 1"
            ),
        }
    }
}

// ---------------------------------------------------------------------------
// Small f64 linear algebra (n <= 5, no heap)
// ---------------------------------------------------------------------------

type Mat = [[f64; NCOEF]; NCOEF];

fn degree(p: &[f64]) -> Option<usize> {
    p.iter().rposition(|c| *c != 0.0)
}

/// Inverse of the leading n×n block by Gauss–Jordan with partial pivoting.
fn invert(m: &Mat, n: usize) -> Option<Mat> {
    let mut a = *m;
    let mut inv = [[0.0; NCOEF]; NCOEF];
    for (i, row) in inv.iter_mut().enumerate().take(n) {
        row[i] = 1.0;
    }
    for col in 0..n {
        let mut piv = col;
        for r in col + 1..n {
            if libm::fabs(a[r][col]) > libm::fabs(a[piv][col]) {
                piv = r;
            }
        }
        if a[piv][col] == 0.0 {
            return None;
        }
        a.swap(col, piv);
        inv.swap(col, piv);
        let p = a[col][col];
        for c in 0..n {
            a[col][c] /= p;
            inv[col][c] /= p;
        }
        for r in 0..n {
            if r != col && a[r][col] != 0.0 {
                let fct = a[r][col];
                for c in 0..n {
                    a[r][c] -= fct * a[col][c];
                    inv[r][c] -= fct * inv[col][c];
                }
            }
        }
    }
    Some(inv)
}

fn matmul(x: &Mat, y: &Mat, n: usize) -> Mat {
    let mut out = [[0.0; NCOEF]; NCOEF];
    for i in 0..n {
        for j in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += x[i][k] * y[k][j];
            }
            out[i][j] = s;
        }
    }
    out
}

/// Characteristic polynomial det(λI − M) of the leading n×n block,
/// ascending powers (Faddeev–LeVerrier; fine for n ≤ 5).
fn char_poly(m: &Mat, n: usize) -> Poly {
    let mut c = [0.0; NCOEF + 1];
    c[n] = 1.0;
    let mut mk = [[0.0; NCOEF]; NCOEF]; // M_0 = 0
    for k in 1..=n {
        // M_k = M·M_{k−1} + c_{n−k+1}·I
        let mut next = matmul(m, &mk, n);
        for (i, row) in next.iter_mut().enumerate().take(n) {
            row[i] += c[n - k + 1];
        }
        mk = next;
        let am = matmul(m, &mk, n);
        let mut tr = 0.0;
        for (i, row) in am.iter().enumerate().take(n) {
            tr += row[i];
        }
        c[n - k] = -tr / k as f64;
    }
    c
}

/// Routh–Hurwitz: true when every root of `p` (ascending powers) has a
/// strictly negative real part.  The polynomial is frequency-scaled first
/// (s → Ω·s with Ω = |p0/pN|^(1/N)) so that coefficients are O(1).
pub fn is_hurwitz(p: &[f64]) -> bool {
    let Some(n) = degree(p) else {
        return false;
    };
    if n == 0 {
        return true;
    }
    if p.iter().any(|c| !c.is_finite()) || p[0] == 0.0 {
        return false;
    }
    let omega = libm::pow(libm::fabs(p[0] / p[n]), 1.0 / n as f64);
    let mut q = [0.0f64; 8];
    let mut scale = 1.0;
    for i in 0..=n {
        q[i] = p[i] * scale / p[0];
        scale *= omega;
    }
    // Routh table rows, highest power first.
    let mut r0 = [0.0f64; 8];
    let mut r1 = [0.0f64; 8];
    for j in 0..8 {
        if n >= 2 * j {
            r0[j] = q[n - 2 * j];
        }
        if n > 2 * j {
            r1[j] = q[n - 2 * j - 1];
        }
    }
    let sign = r0[0] > 0.0;
    let tol = 1e-12;
    for _ in 0..n {
        if (r1[0] > 0.0) != sign || libm::fabs(r1[0]) < tol {
            return false;
        }
        let mut r2 = [0.0f64; 8];
        for j in 0..7 {
            r2[j] = (r1[0] * r0[j + 1] - r0[0] * r1[j + 1]) / r1[0];
        }
        r0 = r1;
        r1 = r2;
    }
    true
}

/// True when every root of `p` (ascending powers in z) lies strictly inside
/// the unit circle: bilinear map z = (1+p)/(1−p) and Routh–Hurwitz.
pub fn is_schur(p: &[f64]) -> bool {
    let Some(n) = degree(p) else {
        return false;
    };
    if n + 1 > 8 {
        return false;
    }
    // Q(v) = Σ c_i (1+v)^i (1−v)^(n−i)
    let mut q = [0.0f64; 8];
    for (i, ci) in p.iter().enumerate().take(n + 1) {
        // (1+v)^i (1−v)^(n−i)
        let mut t = [0.0f64; 8];
        t[0] = 1.0;
        for k in 0..n {
            let sgn = if k < i { 1.0 } else { -1.0 };
            for j in (1..8).rev() {
                t[j] += sgn * t[j - 1];
            }
        }
        for j in 0..=n {
            q[j] += ci * t[j];
        }
    }
    let maxc = q.iter().fold(0.0f64, |m, c| m.max(libm::fabs(*c)));
    if maxc == 0.0 || libm::fabs(q[n]) < 1e-12 * maxc {
        return false; // root at z = −1
    }
    is_hurwitz(&q[..=n])
}

// ---------------------------------------------------------------------------
// The observer
// ---------------------------------------------------------------------------

/// The discrete compensator as it runs, in delta form (see module docs):
/// `d̂ = H·x + J·w`, `x ← x + E·x + F·w`; only the first `n` entries count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Realisation {
    /// Number of states (deg D).
    pub n: usize,
    /// `E = A_d − I`.
    pub e: [[f32; MAX_ORDER]; MAX_ORDER],
    /// Input vector.
    pub f: [f32; MAX_ORDER],
    /// Output row.
    pub h: [f32; MAX_ORDER],
    /// Feed-through.
    pub j: f32,
}

/// A DC-IDOB observer: fixed capacity (deg D ≤ 4), no heap, f32 run time.
#[derive(Debug, Clone)]
pub struct Dob {
    spec: DobSpec,
    ts: f32,
    inv_b: f32,
    a_over_b: f32,
    r: Realisation,
    x: [f32; MAX_ORDER],
    w: f32,
    y_prev: f32,
    dhat_prev: f32,
    started: bool,
}

impl Dob {
    /// Builds the observer for the model `θ̈ = −a·θ̇ + b·(u + d)` sampled at
    /// `ts` seconds.  See the module docs for the checks.
    pub fn new(spec: &DobSpec, a: f32, b: f32, ts: f32) -> Result<Dob, DobError> {
        if !a.is_finite() {
            return Err(DobError::Param {
                name: "a (model pole)",
                rule: "finite",
                got: a,
            });
        }
        if !(b.is_finite() && b > 0.0) {
            return Err(DobError::Param {
                name: "b (model gain)",
                rule: "finite and > 0 rad/(V*s^2)",
                got: b,
            });
        }
        if !(ts.is_finite() && ts > 0.0) {
            return Err(DobError::Param {
                name: "Ts (sample period)",
                rule: "finite and > 0 s",
                got: ts,
            });
        }
        spec.validate(Some(ts))?;
        let (bn, dn) = spec.compensator();
        let Some(deg_d) = degree(&dn) else {
            return Err(DobError::ZeroDenominator);
        };
        let deg_b = degree(&bn).unwrap_or(0);
        if deg_b > deg_d {
            return Err(DobError::Improper {
                deg_num: deg_b,
                deg_den: deg_d,
            });
        }
        if deg_d > MAX_ORDER {
            return Err(DobError::OrderTooHigh { deg_den: deg_d });
        }
        let (_, cl) = spec.closed_loop();
        if !is_hurwitz(&cl) {
            return Err(DobError::NotHurwitz);
        }
        let tsd = ts as f64;
        let r = realise(&bn, &dn, deg_d, spec.tustin_k(tsd)).ok_or(DobError::DiscreteUnstable)?;
        // Discrete loop stability with the coefficients as they run (f32):
        // states (w, x): w' = w − Ts·(H x + J w); x' = x + E x + F w.
        let n = r.n;
        let mut acl = [[0.0f64; NCOEF]; NCOEF];
        acl[0][0] = 1.0 - ts as f64 * r.j as f64;
        for i in 0..n {
            acl[0][i + 1] = -(ts as f64) * r.h[i] as f64;
            acl[i + 1][0] = r.f[i] as f64;
            for k in 0..n {
                acl[i + 1][k + 1] = r.e[i][k] as f64 + if i == k { 1.0 } else { 0.0 };
            }
        }
        if !is_schur(&char_poly(&acl, n + 1)) {
            return Err(DobError::DiscreteUnstable);
        }
        Ok(Dob {
            spec: *spec,
            ts,
            inv_b: 1.0 / b,
            a_over_b: a / b,
            r,
            x: [0.0; MAX_ORDER],
            w: 0.0,
            y_prev: 0.0,
            dhat_prev: 0.0,
            started: false,
        })
    }

    /// Forgets all state: the next [`Dob::step`] starts `w` from 0 again.
    pub fn reset(&mut self) {
        self.x = [0.0; MAX_ORDER];
        self.w = 0.0;
        self.y_prev = 0.0;
        self.dhat_prev = 0.0;
        self.started = false;
    }

    /// Once per sample: measured θ (rad), θ̇ (rad/s), and the voltage
    /// actually applied over the previous sample (after saturation);
    /// returns d̂ (V) for this sample.  The first call after construction or
    /// [`Dob::reset`] only records the start and returns 0.
    pub fn step(&mut self, theta: f32, omega: f32, u_applied_prev: f32) -> f32 {
        let y = omega * self.inv_b + self.a_over_b * theta;
        if !self.started {
            self.started = true;
            self.y_prev = y;
            self.w = 0.0;
        } else {
            self.w += (y - self.y_prev) - self.ts * (u_applied_prev + self.dhat_prev);
            self.y_prev = y;
        }
        let r = &self.r;
        let n = r.n;
        let w = self.w;
        let mut dhat = r.j * w;
        for i in 0..n {
            dhat += r.h[i] * self.x[i];
        }
        let mut dx = [0.0f32; MAX_ORDER];
        for (i, d) in dx.iter_mut().enumerate().take(n) {
            let mut s = r.f[i] * w;
            for k in 0..n {
                s += r.e[i][k] * self.x[k];
            }
            *d = s;
        }
        for (x, d) in self.x.iter_mut().zip(dx.iter()).take(n) {
            *x += *d;
        }
        self.dhat_prev = dhat;
        dhat
    }

    /// The position frame moved: every later θ is smaller by `dtheta` rad
    /// ([`crate::position::Frame::follow`]). Shifts the stored last input so
    /// the integral form sees no step.
    pub fn shift(&mut self, dtheta: f32) {
        self.y_prev -= self.a_over_b * dtheta;
    }

    /// The spec it was built from.
    pub fn spec(&self) -> &DobSpec {
        &self.spec
    }

    /// Sample period, s.
    pub fn ts(&self) -> f32 {
        self.ts
    }

    /// The discrete compensator coefficients as they run (f32).
    pub fn realisation(&self) -> &Realisation {
        &self.r
    }

    /// The present `w = ∫(d − d̂) dt` estimate (V·s).
    pub fn w(&self) -> f32 {
        self.w
    }

    /// The last d̂ returned (V).
    pub fn last_estimate(&self) -> f32 {
        self.dhat_prev
    }
}

/// Tustin (`s = K(z−1)/(z+1)`) delta-form realisation of B/D, deg D = n.
fn realise(bn: &Poly, dn: &Poly, n: usize, k: f64) -> Option<Realisation> {
    let lead = dn[n];
    let mut d = [0.0f64; NCOEF + 1];
    let mut b = [0.0f64; NCOEF + 1];
    for i in 0..=n {
        d[i] = dn[i] / lead;
        b[i] = bn[i] / lead;
    }
    let dfeed = b[n];
    let mut r = Realisation {
        n,
        e: [[0.0; MAX_ORDER]; MAX_ORDER],
        f: [0.0; MAX_ORDER],
        h: [0.0; MAX_ORDER],
        j: dfeed as f32,
    };
    if n == 0 {
        return Some(r);
    }
    // Controllable canonical: x' = A x + e_n u, y = c x + dfeed u.
    let mut a = [[0.0f64; NCOEF]; NCOEF];
    for (i, row) in a.iter_mut().enumerate().take(n - 1) {
        row[i + 1] = 1.0;
    }
    for j in 0..n {
        a[n - 1][j] = -d[j];
    }
    let mut c = [0.0f64; NCOEF];
    for j in 0..n {
        c[j] = b[j] - dfeed * d[j];
    }
    // Bilinear with T' = 2/K (scipy cont2discrete 'bilinear' form):
    // M = (I − A T'/2)^-1, E = A_d − I = M A T', B_d = M B T',
    // C_d = C M, D_d = D + C M B T'/2.
    let tp = 2.0 / k;
    let mut ima = [[0.0f64; NCOEF]; NCOEF];
    for i in 0..n {
        for j in 0..n {
            ima[i][j] = if i == j { 1.0 } else { 0.0 } - a[i][j] * tp / 2.0;
        }
    }
    let m = invert(&ima, n)?;
    let ma = matmul(&m, &a, n);
    for i in 0..n {
        for (ej, maj) in r.e[i].iter_mut().zip(ma[i].iter()).take(n) {
            *ej = (maj * tp) as f32;
        }
        r.f[i] = (m[i][n - 1] * tp) as f32; // M·e_n·T'
    }
    // C_d = C·M, D_d = D + C·(M·B·T')/2.
    let mut dd = dfeed;
    for j in 0..n {
        let mut s = 0.0;
        for i in 0..n {
            s += c[i] * m[i][j];
        }
        r.h[j] = s as f32;
        dd += c[j] * m[j][n - 1] * tp / 2.0;
    }
    r.j = dd as f32;
    Some(r)
}

// ---------------------------------------------------------------------------
// Tests (the system-level ones live in testbench/tests/dob_*.rs)
// ---------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;
    use std::string::ToString;

    const TS: f32 = 8192.0 / 90.0e6;

    #[test]
    fn routh_accepts_stable_and_rejects_unstable() {
        // (s+1)^3 = 1 + 3s + 3s² + s³
        assert!(is_hurwitz(&[1.0, 3.0, 3.0, 1.0]));
        // s³ + s² + s + 1 = (s+1)(s²+1): marginal
        assert!(!is_hurwitz(&[1.0, 1.0, 1.0, 1.0]));
        // (s−1)(s+2) = s² + s − 2
        assert!(!is_hurwitz(&[-2.0, 1.0, 1.0]));
        // root at 0
        assert!(!is_hurwitz(&[0.0, 1.0, 1.0]));
    }

    #[test]
    fn schur_accepts_inside_and_rejects_outside() {
        // (z − 0.5)(z − 0.9) = z² − 1.4 z + 0.45
        assert!(is_schur(&[0.45, -1.4, 1.0]));
        // (z − 1.01)(z − 0.5)
        assert!(!is_schur(&[0.505, -1.51, 1.0]));
        // (z + 1)(z − 0.5): on the circle at −1
        assert!(!is_schur(&[-0.5, 0.5, 1.0]));
    }

    #[test]
    fn parse_and_display_round_trip() {
        let s: DobSpec = "imp:45:20pi".parse().unwrap();
        assert_eq!(
            s,
            DobSpec::Imp {
                wn: 45.0,
                w: 20.0 * PI
            }
        );
        let text = format!("{}", s);
        assert_eq!(text, "imp:45:20pi");
        assert_eq!(text.parse::<DobSpec>().unwrap(), s);
        assert_eq!(
            "T1O1:100".parse::<DobSpec>().unwrap(),
            DobSpec::Idob { wn: 100.0 }
        );
        let g: DobSpec = "general:100:1".parse().unwrap();
        assert_eq!(format!("{}", g), "general:100:1");
    }

    #[test]
    fn parse_errors_name_the_part() {
        let e = "imp:45:abc".parse::<DobSpec>().unwrap_err().to_string();
        assert!(e.contains("w = `abc`"), "{e}");
        let e = "t1o2:x".parse::<DobSpec>().unwrap_err().to_string();
        assert!(e.contains("wn = `x`"), "{e}");
        let e = "foo:1".parse::<DobSpec>().unwrap_err().to_string();
        assert!(e.contains("unknown observer `foo`"), "{e}");
        let e = "imp:45".parse::<DobSpec>().unwrap_err().to_string();
        assert!(e.contains("imp:45:20pi"), "{e}");
    }

    #[test]
    fn idob_is_a_pure_gain() {
        let d = Dob::new(&DobSpec::Idob { wn: 100.0 }, 0.0, 180.5, TS).unwrap();
        assert_eq!(d.realisation().n, 0);
        assert_eq!(d.realisation().j, 100.0);
    }
}
