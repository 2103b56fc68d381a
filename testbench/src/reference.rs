//! Position references: one step, back-and-forth moves that repeat, or a
//! slow raised-cosine swing.
//!
//! ```text
//!  Step             θ0+r ┤‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾
//!                   θ0   ┘ t = 0
//!
//!  BackForth        θ0+r ┤    ┌────────┐        ┌────────┐
//!  (PERIOD, DWELL)  θ0   ┼────┘        └────────┘        └──
//!                        0  DWELL   DWELL+P/2  DWELL+P
//!
//!  Sine (PERIOD)    θ0+r ┤      .─‾─.             .─‾─.
//!                   θ0   ┼──.─'       '─.___.─'       '─.
//!                        0      P/2      P      3P/2     r(t) = θ0 + r·(1 − cos 2πt/P)/2
//! ```
//!
//! Step and BackForth are target positions for a point-to-point law (the
//! JCTOC plans the jerk-limited move itself), so they are piecewise
//! constant: ṙ = r̈ = 0. The target changes at the instants
//! [`RefKind::switch_times`] lists; the motion figures (t_s1, t_s2, t_f,
//! overshoot, …) describe the first move, up to the second switch.
//!
//! Sine is a trajectory: the law gets ṙ and r̈ with r ([`RefKind::rates`]),
//! starts at rest at θ0 (ṙ(0) = 0) and tracks; its motion figures are those
//! of the whole run read as one move, and the tracking error (max |e1|) is
//! the figure that matters. With a small r and a long period it turns the
//! encoder slowly: the rare-edge case of fast-forward.

/// The shape of the reference.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RefKind {
    /// θ0 + r from t = 0 on.
    #[default]
    Step,
    /// At rest at θ0 for `dwell` s, then a square wave between θ0 + r and θ0
    /// of period `period` s (one move every `period`/2).
    BackForth {
        /// Period of one out-and-back cycle, s.
        period: f64,
        /// Time at θ0 before the first move, s.
        dwell: f64,
    },
    /// θ0 + r·(1 − cos 2πt/`period`)/2: from θ0 to θ0 + r and back each
    /// `period` s.
    Sine {
        /// Period, s.
        period: f64,
    },
}

impl RefKind {
    /// Checks the numbers; the error names the parameter and its rule.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            RefKind::Step => Ok(()),
            RefKind::BackForth { period, dwell } => {
                if !(period.is_finite() && period > 0.0) {
                    return Err(format!(
                        "reference backforth PERIOD must be finite and > 0 s, got {period}"
                    ));
                }
                if !(dwell.is_finite() && dwell >= 0.0) {
                    return Err(format!(
                        "reference backforth DWELL must be finite and >= 0 s, got {dwell}"
                    ));
                }
                Ok(())
            }
            RefKind::Sine { period } => {
                if !(period.is_finite() && period > 0.0) {
                    return Err(format!(
                        "reference sine PERIOD must be finite and > 0 s, got {period}"
                    ));
                }
                Ok(())
            }
        }
    }

    /// The target's offset from θ0 at time t (0 or r for the steps).
    pub fn offset(&self, r: f64, t: f64) -> f64 {
        match *self {
            RefKind::Step => r,
            RefKind::BackForth { period, dwell } => {
                if t < dwell {
                    0.0
                } else {
                    let phase = ((t - dwell) / period).fract();
                    if phase < 0.5 {
                        r
                    } else {
                        0.0
                    }
                }
            }
            RefKind::Sine { period } => {
                r * 0.5 * (1.0 - (std::f64::consts::TAU * t / period).cos())
            }
        }
    }

    /// (ṙ, r̈) at time t for an offset of amplitude r: zero for the steps.
    pub fn rates(&self, r: f64, t: f64) -> (f64, f64) {
        match *self {
            RefKind::Step | RefKind::BackForth { .. } => (0.0, 0.0),
            RefKind::Sine { period } => {
                let w = std::f64::consts::TAU / period;
                let ph = w * t;
                (r * 0.5 * w * ph.sin(), r * 0.5 * w * w * ph.cos())
            }
        }
    }

    /// Instants at which the target changes, up to `until` s.
    pub fn switch_times(&self, until: f64) -> Vec<f64> {
        match *self {
            RefKind::Step | RefKind::Sine { .. } => vec![0.0],
            RefKind::BackForth { period, dwell } => {
                let mut v = Vec::new();
                let mut k = 0u64;
                loop {
                    let t = dwell + k as f64 * period / 2.0;
                    if t > until {
                        break;
                    }
                    v.push(t);
                    k += 1;
                }
                v
            }
        }
    }

    /// End of the first move's window (the second switch), if any.
    pub fn first_move_end(&self) -> Option<f64> {
        match *self {
            RefKind::Step | RefKind::Sine { .. } => None,
            RefKind::BackForth { period, dwell } => Some(dwell + period / 2.0),
        }
    }

    /// Start of the first move.
    pub fn first_move_start(&self) -> f64 {
        match *self {
            RefKind::Step | RefKind::Sine { .. } => 0.0,
            RefKind::BackForth { dwell, .. } => dwell,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn back_and_forth_alternates_after_the_dwell() {
        let k = RefKind::BackForth {
            period: 2.0,
            dwell: 0.5,
        };
        assert_eq!(k.offset(3.0, 0.0), 0.0);
        assert_eq!(k.offset(3.0, 0.5), 3.0);
        assert_eq!(k.offset(3.0, 1.49), 3.0);
        assert_eq!(k.offset(3.0, 1.5), 0.0);
        assert_eq!(k.offset(3.0, 2.5), 3.0);
        assert_eq!(k.switch_times(2.6), vec![0.5, 1.5, 2.5]);
        assert_eq!(k.first_move_end(), Some(1.5));
        assert_eq!(RefKind::Step.offset(3.0, 0.0), 3.0);
    }

    #[test]
    fn sine_starts_at_rest_peaks_at_half_period_and_its_rates_are_its_derivatives() {
        let k = RefKind::Sine { period: 4.0 };
        assert_eq!(k.offset(2.0, 0.0), 0.0);
        assert_eq!(k.rates(2.0, 0.0).0, 0.0);
        assert!((k.offset(2.0, 2.0) - 2.0).abs() < 1e-12);
        assert!((k.offset(2.0, 1.0) - 1.0).abs() < 1e-12);
        // central differences against the closed form
        let h = 1e-5;
        for t in [0.3, 1.0, 2.7, 3.9] {
            let (rd, rdd) = k.rates(2.0, t);
            let d1 = (k.offset(2.0, t + h) - k.offset(2.0, t - h)) / (2.0 * h);
            let d2 = (k.rates(2.0, t + h).0 - k.rates(2.0, t - h).0) / (2.0 * h);
            assert!((rd - d1).abs() < 1e-8, "t {t}: {rd} vs {d1}");
            assert!((rdd - d2).abs() < 1e-8, "t {t}: {rdd} vs {d2}");
        }
        assert_eq!(k.first_move_end(), None);
        assert_eq!(
            RefKind::Sine { period: 0.0 }.validate().unwrap_err(),
            "reference sine PERIOD must be finite and > 0 s, got 0"
        );
    }

    #[test]
    fn bad_numbers_are_named() {
        let e = RefKind::BackForth {
            period: 0.0,
            dwell: 0.0,
        }
        .validate()
        .unwrap_err();
        assert_eq!(
            e,
            "reference backforth PERIOD must be finite and > 0 s, got 0"
        );
        let e = RefKind::BackForth {
            period: 1.0,
            dwell: -1.0,
        }
        .validate()
        .unwrap_err();
        assert_eq!(
            e,
            "reference backforth DWELL must be finite and >= 0 s, got -1"
        );
    }
}
