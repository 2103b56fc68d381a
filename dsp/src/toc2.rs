//! Time-optimal control of the second-order plant (thesis §2.3, eqs. 4–6),
//! used to identify the plant pole.
//!
//! ```text
//!  U = k_SO·sgn(e1 − E*)   off the curve,   E* = −e2·|e2|/(2·k_SO)
//!  U = k_SO·sgn(e2)        on the curve
//!  u = (U + a·θ̇)/b        → θ̈ = U for an exact model
//! ```
//!
//! "On the curve" is |e1 − E*| ≤ band, where band = |e2|·Ts is how far e1
//! moves in one sample (the sampled law can never hit the curve exactly).

use crate::jctoc::Reference;
use crate::params::{Model, ParamError, Toc2Params};

/// The second-order TOC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Toc2 {
    p: Toc2Params,
    m: Model,
    /// U of the last sample, rad/s².
    pub last_u_cap: f32,
    /// E* of the last sample, rad.
    pub last_e_star: f32,
}

#[inline]
fn sgn(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Toc2 {
    /// A TOC for validated parameters.
    pub fn new(p: Toc2Params, m: Model) -> Self {
        Self {
            p,
            m,
            last_u_cap: 0.0,
            last_e_star: 0.0,
        }
    }

    /// Checked constructor.
    pub fn from_raw(k_so: f32, m: Model) -> Result<Self, ParamError> {
        Ok(Self::new(Toc2Params::new(k_so)?, m))
    }

    /// One sample: u = (U + a·θ̇)/b.
    pub fn step(&mut self, theta: f32, omega: f32, r: &Reference) -> f32 {
        let k = self.p.k_so;
        let e1 = r.r - theta;
        let e2 = r.rd - omega;
        let e_star = -e2 * libm::fabsf(e2) / (2.0 * k);
        let d = e1 - e_star;
        let band = libm::fabsf(e2) * self.m.ts;
        let u_cap = if libm::fabsf(d) > band {
            k * sgn(d)
        } else {
            k * sgn(e2)
        };
        self.last_u_cap = u_cap;
        self.last_e_star = e_star;
        (u_cap + self.m.a * omega) / self.m.b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accelerates_toward_target_then_brakes_on_the_curve() {
        let m = Model::nominal();
        let mut t = Toc2::from_raw(32.0, m).unwrap();
        assert!(t.step(0.0, 0.0, &Reference::step(2.0)) > 0.0);
        // on the braking curve: e2 = −4 → E* = 16/64 = 0.25; e1 = 0.25
        let u = t.step(1.75, 4.0, &Reference::step(2.0));
        assert!((t.last_u_cap + 32.0).abs() < 1e-6, "{u}");
    }
}
