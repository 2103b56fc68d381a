//! Matched disturbances d(t) in volts (added to the driver input, SPEC §1).
//!
//! ```text
//!  Step      d = amp            for t ≥ t0, else 0
//!  Sine      d = amp·sin(ω·t + phase)
//!  Triangle  d = offset + amp·tri(f·t),  tri: 0 at t = 0, rising, peak +1 at ¼ period,
//!            −1 at ¾ period (the thesis's: 10 Hz, amp 0.2 V, offset −0.2 V)
//!  Sum       d = Σ parts
//! ```
//!
//! The plant evaluates d at the midpoint of each of its sub-steps and holds
//! it over the sub-step (see [`crate::plant`]).

/// A disturbance signal, volts.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Disturbance {
    /// d = 0.
    #[default]
    None,
    /// d = amp for t ≥ t0.
    Step {
        /// Onset, s.
        t0: f64,
        /// Size, V.
        amp: f64,
    },
    /// d = amp·sin(ω·t + phase).
    Sine {
        /// Amplitude, V.
        amp: f64,
        /// Angular frequency, rad/s.
        omega: f64,
        /// Phase, rad.
        phase: f64,
    },
    /// d = offset + amp·tri(freq·t).
    Triangle {
        /// Frequency, Hz.
        freq: f64,
        /// Amplitude, V.
        amp: f64,
        /// Offset, V.
        offset: f64,
    },
    /// Sum of several.
    Sum(Vec<Disturbance>),
}

/// Unit triangle wave of the phase x (periods): 0 at x = 0, +1 at ¼, −1 at ¾.
pub fn tri(x: f64) -> f64 {
    let p = rem_euclid_1(x - 0.25);
    4.0 * (p - 0.5).abs() - 1.0
}

/// `y.rem_euclid(1.0)`, bit for bit, without the software `fmod` below
/// 2⁵² in magnitude: there trunc(y) is `y as i64` and y − trunc(y) is
/// exact (the fraction of y is representable), which is fmod(y, 1) up
/// to the sign of a zero (fmod keeps y's).
fn rem_euclid_1(y: f64) -> f64 {
    if y.abs() < 4_503_599_627_370_496.0 {
        let r = (y - (y as i64) as f64).copysign(y);
        if r < 0.0 {
            r + 1.0
        } else {
            r
        }
    } else {
        y.rem_euclid(1.0) // NaN, ±inf, integers
    }
}

impl Disturbance {
    /// The thesis's triangle (Exp 4-x): 10 Hz, amplitude 0.2 V, offset −0.2 V.
    pub fn thesis_triangle() -> Self {
        Disturbance::Triangle {
            freq: 10.0,
            amp: 0.2,
            offset: -0.2,
        }
    }

    /// d(t), V.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Disturbance::None => 0.0,
            Disturbance::Step { t0, amp } => {
                if t >= *t0 {
                    *amp
                } else {
                    0.0
                }
            }
            Disturbance::Sine { amp, omega, phase } => amp * (omega * t + phase).sin(),
            Disturbance::Triangle { freq, amp, offset } => offset + amp * tri(freq * t),
            Disturbance::Sum(v) => v.iter().map(|d| d.at(t)).sum(),
        }
    }

    /// A triangle's corners, `(first, every)`: d turns at `first + k·every`
    /// (k ≥ 0), the peak at ¼ period and every half period after it. None
    /// for every other kind.
    pub fn corners(&self) -> Option<(f64, f64)> {
        match self {
            Disturbance::Triangle { freq, .. } => Some((0.25 / freq, 0.5 / freq)),
            _ => None,
        }
    }

    /// True if d is constant within every sample (no sub-stepping needed).
    pub fn is_piecewise_constant(&self) -> bool {
        match self {
            Disturbance::None | Disturbance::Step { .. } => true,
            Disturbance::Sum(v) => v.iter().all(|d| d.is_piecewise_constant()),
            _ => false,
        }
    }

    /// Checks every number; the error names the field and its rule.
    pub fn validate(&self) -> Result<(), String> {
        fn fin(name: &str, v: f64) -> Result<(), String> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("disturbance {name} must be finite, got {v}"))
            }
        }
        match self {
            Disturbance::None => Ok(()),
            Disturbance::Step { t0, amp } => {
                fin("step t0", *t0)?;
                fin("step amp", *amp)
            }
            Disturbance::Sine { amp, omega, phase } => {
                fin("sine amp", *amp)?;
                fin("sine omega", *omega)?;
                fin("sine phase", *phase)
            }
            Disturbance::Triangle { freq, amp, offset } => {
                fin("triangle amp", *amp)?;
                fin("triangle offset", *offset)?;
                if freq.is_finite() && *freq > 0.0 {
                    Ok(())
                } else {
                    Err(format!(
                        "disturbance triangle freq must be finite and > 0 Hz, got {freq}"
                    ))
                }
            }
            Disturbance::Sum(v) => v.iter().try_for_each(|d| d.validate()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rem_euclid_1_is_the_standard_librarys_bit_for_bit() {
        let mut ys = vec![
            0.0, -0.0, 1.0, -1.0, -0.25, 0.75, 1e-300, -1e-300, 4.5e15, -4.5e15,
        ];
        ys.extend([
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            2f64.powi(52) - 0.5,
        ]);
        let mut rng = fastrand::Rng::with_seed(0x9e37_79b9_7f4a_7c15);
        for _ in 0..200_000 {
            let y = (rng.f64() - 0.5) * 10f64.powi(rng.i32(-20..20));
            ys.extend([y, y.round(), -y.round()]);
        }
        for y in ys {
            let (a, b) = (rem_euclid_1(y), y.rem_euclid(1.0));
            assert!(
                a.to_bits() == b.to_bits() || a.is_nan() && b.is_nan(),
                "{y:e}: {a:e} vs {b:e}"
            );
        }
    }

    #[test]
    fn thesis_triangle_shape() {
        let d = Disturbance::thesis_triangle();
        assert!((d.at(0.0) + 0.2).abs() < 1e-12);
        assert!((d.at(0.025) - 0.0).abs() < 1e-12); // peak: −0.2 + 0.2
        assert!((d.at(0.075) + 0.4).abs() < 1e-12); // trough
        assert!((d.at(0.0125) + 0.1).abs() < 1e-12); // halfway up
        assert!((d.at(0.1) - d.at(0.0)).abs() < 1e-12);
    }

    #[test]
    fn corners_are_where_the_triangle_turns() {
        // ground truth: d's slope changes sign there, and nowhere between
        let d = Disturbance::Triangle {
            freq: 7.0,
            amp: 0.3,
            offset: 0.1,
        };
        let (first, every) = d.corners().unwrap();
        let turns = |t: f64| (d.at(t) - d.at(t - 1e-5)) * (d.at(t + 1e-5) - d.at(t)) < 0.0;
        for k in 0..4 {
            let c = first + k as f64 * every;
            assert!(turns(c), "no turn at {c} s");
            assert!(!turns(c + 0.5 * every), "a turn between corners at {c} s");
        }
        assert_eq!(
            Disturbance::thesis_triangle().corners(),
            Some((0.025, 0.05))
        );
        assert_eq!(Disturbance::None.corners(), None);
    }

    #[test]
    fn validation_names_the_field() {
        let d = Disturbance::Triangle {
            freq: 0.0,
            amp: 0.2,
            offset: 0.0,
        };
        assert_eq!(
            d.validate().unwrap_err(),
            "disturbance triangle freq must be finite and > 0 Hz, got 0"
        );
    }
}
