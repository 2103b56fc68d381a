//! PD control by pole placement (thesis §3.4, SPEC §3).
//!
//! ```text
//!  e1 = r − θ ──► Kp ──┐
//!                      (+)──► u*      Kp = ω_pd²/b,  Kd = (2·ω_pd − a)/b
//!  e2 = ṙ − θ̇ ──► Kd ──┘
//! ```
//!
//! With the model θ̈ = −a·θ̇ + b·u the closed loop is
//! s² + (a + b·Kd)·s + b·Kp = (s + ω_pd)²: a critically damped double pole.

use crate::jctoc::Reference;
use crate::params::{Model, ParamError, PdParams};

/// The PD law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pd {
    /// Proportional gain, V/rad.
    pub kp: f32,
    /// Derivative gain, V·s/rad.
    pub kd: f32,
}

impl Pd {
    /// Gains by pole placement at −ω_pd (double).
    pub fn new(p: PdParams, m: Model) -> Self {
        let w = p.omega;
        Self {
            kp: w * w / m.b,
            kd: (2.0 * w - m.a) / m.b,
        }
    }

    /// Checked constructor from a raw ω_pd.
    pub fn from_raw(omega: f32, m: Model) -> Result<Self, ParamError> {
        Ok(Self::new(PdParams::new(omega)?, m))
    }

    /// u* = Kp·e1 + Kd·e2.
    pub fn step(&self, theta: f32, omega: f32, r: &Reference) -> f32 {
        self.kp * (r.r - theta) + self.kd * (r.rd - omega)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_place_a_double_pole() {
        let m = Model::nominal();
        let pd = Pd::from_raw(18.5, m).unwrap();
        // characteristic polynomial s² + (a + b·Kd)s + b·Kp
        assert!((m.a + m.b * pd.kd - 37.0).abs() < 1e-4);
        assert!((m.b * pd.kp - 342.25).abs() < 1e-2);
        // thesis Exp 3-1: initial effort 3.79 V for r = 2
        let u = pd.step(0.0, 0.0, &Reference::step(2.0));
        assert!((u - 3.79).abs() < 0.01);
    }
}
