//! The plant θ̈ = −a·θ̇ + b·(sat(u) + d − f), integrated exactly with a
//! zero-order hold (f64).
//!
//! ```text
//!  u ──► sat ±u_max ──►(+)──► b/(s(s+a)) ──► θ
//!                   d ──►│  ▲ f = Coulomb friction (voltage equivalent)
//! ```
//!
//! # Integration
//! Each control period Ts is split into `substeps` sub-steps of h = Ts/N.
//! Over a sub-step the input v = sat(u) + d(t_mid) − f is held and the
//! state x = (θ, θ̇) advances exactly: x ← Φ·x + Γ·v with
//! [Φ Γ; 0 1] = exp([A B; 0 0]·h), A = [0 1; 0 −a], B = [0; b] (nalgebra's
//! matrix exponential).  Disturbances that vary within a sample are thus
//! sampled at N points per Ts (the default N = 16); for a piecewise-constant
//! input the result is exact for any N.
//!
//! # Position far from 0
//! θ is kept as θ0 + (θ − θ0): the integration runs on the displacement
//! from the start, so its arithmetic is that of the same run at θ0 = 0 and
//! a start at 10⁶ revolutions costs only the final sum's rounding
//! (≈ 5e-10 rad at 2π·10⁶), not a rounding of the absolute θ at every
//! sub-step.
//!
//! # Friction
//! * viscous: an extra pole term, a_total = a + viscous;
//! * Coulomb: a voltage-equivalent f = Fc·sgn(θ̇) opposing motion.  At rest
//!   (θ̇ = 0) the plant sticks while |sat(u) + d| ≤ Fc; otherwise it breaks
//!   away with f = Fc·sgn(sat(u) + d).  If a sub-step would reverse θ̇ the
//!   velocity is set to 0 there (it stops; it may break away on the next
//!   sub-step), an O(h) approximation of the stopping instant.
//!
//! # What [`Plant::advance`] reports
//! The mean acceleration over the period, (θ̇(t+Ts) − θ̇(t))/Ts.  With a ZOH
//! input the acceleration is (almost) constant within a period and jumps at
//! the sample instants, so the physically meaningful jerk of a sampled servo
//! is the change of this mean from one period to the next divided by Ts.

use nalgebra::{Matrix2, Matrix3, Vector2};

/// Plant options.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantConfig {
    /// Pole a, 1/s.
    pub a: f64,
    /// Gain b, rad/(V·s²).
    pub b: f64,
    /// Driver saturation, V.
    pub u_max: f64,
    /// Coulomb friction, voltage equivalent, V (≥ 0).
    pub coulomb: f64,
    /// Extra viscous friction added to a, 1/s (≥ 0).
    pub viscous: f64,
    /// Sub-steps per control period (1..=1024).
    pub substeps: u32,
    /// Initial position, rad.
    pub theta0: f64,
    /// Initial velocity, rad/s.
    pub omega0: f64,
}

impl Default for PlantConfig {
    /// The thesis's nominal plant (a = 0.001642, b = 180.5, ±5.5 V), no friction, 16 sub-steps.
    fn default() -> Self {
        Self {
            a: 0.001642,
            b: 180.5,
            u_max: 5.5,
            coulomb: 0.0,
            viscous: 0.0,
            substeps: 16,
            theta0: 0.0,
            omega0: 0.0,
        }
    }
}

impl PlantConfig {
    /// Checks every field; the error names it and its rule.
    pub fn validate(&self) -> Result<(), String> {
        let chk = |name: &str, v: f64, ok: bool, rule: &str| {
            if v.is_finite() && ok {
                Ok(())
            } else if rule.is_empty() {
                Err(format!("plant {name} must be finite, got {v}"))
            } else {
                Err(format!("plant {name} must be finite and {rule}, got {v}"))
            }
        };
        chk("a", self.a, self.a >= 0.0, ">= 0")?;
        chk("b", self.b, self.b > 0.0, "> 0")?;
        chk("u_max", self.u_max, self.u_max > 0.0, "> 0")?;
        chk("coulomb", self.coulomb, self.coulomb >= 0.0, ">= 0")?;
        chk("viscous", self.viscous, self.viscous >= 0.0, ">= 0")?;
        chk("theta0", self.theta0, true, "")?;
        chk("omega0", self.omega0, true, "")?;
        if !(1..=1024).contains(&self.substeps) {
            return Err(format!(
                "plant substeps must be in 1..=1024, got {}",
                self.substeps
            ));
        }
        Ok(())
    }
}

/// The simulated plant.
#[derive(Debug, Clone)]
pub struct Plant {
    cfg: PlantConfig,
    ts: f64,
    h: f64,
    phi: Matrix2<f64>,
    gamma: Vector2<f64>,
    /// (θ − θ0, θ̇).
    x: Vector2<f64>,
    t: f64,
}

/// What happened over one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Mean acceleration over the period, rad/s².
    pub mean_acc: f64,
    /// Mean disturbance over the period, V.
    pub mean_d: f64,
    /// Voltage after the driver's saturation, V.
    pub u_sat: f64,
}

/// Exact ZOH discretisation of θ̈ = −a·θ̇ + b·v over h: (Φ, Γ).
pub fn zoh(a: f64, b: f64, h: f64) -> (Matrix2<f64>, Vector2<f64>) {
    let m = Matrix3::new(0.0, 1.0, 0.0, 0.0, -a, b, 0.0, 0.0, 0.0) * h;
    let e = m.exp();
    (
        Matrix2::new(e[(0, 0)], e[(0, 1)], e[(1, 0)], e[(1, 1)]),
        Vector2::new(e[(0, 2)], e[(1, 2)]),
    )
}

impl Plant {
    /// A plant for control period ts (s).
    pub fn new(cfg: &PlantConfig, ts: f64) -> Result<Self, String> {
        cfg.validate()?;
        if !(ts.is_finite() && ts > 0.0) {
            return Err(format!(
                "ts (sample period) must be finite and > 0 s, got {ts}"
            ));
        }
        let h = ts / cfg.substeps as f64;
        let (phi, gamma) = zoh(cfg.a + cfg.viscous, cfg.b, h);
        Ok(Self {
            cfg: cfg.clone(),
            ts,
            h,
            phi,
            gamma,
            x: Vector2::new(0.0, cfg.omega0),
            t: 0.0,
        })
    }

    /// Position θ, rad.
    pub fn theta(&self) -> f64 {
        self.cfg.theta0 + self.x[0]
    }
    /// Velocity θ̇, rad/s.
    pub fn omega(&self) -> f64 {
        self.x[1]
    }
    /// Time, s.
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Configuration.
    pub fn config(&self) -> &PlantConfig {
        &self.cfg
    }

    /// Advance one control period with u held and disturbance d(t).
    pub fn advance(&mut self, u: f64, d: &dyn Fn(f64) -> f64) -> Interval {
        let u_sat = u.clamp(-self.cfg.u_max, self.cfg.u_max);
        let w0 = self.x[1];
        let n = self.cfg.substeps;
        let fc = self.cfg.coulomb;
        let mut dsum = 0.0;
        for i in 0..n {
            let tm = self.t + (i as f64 + 0.5) * self.h;
            let di = d(tm);
            dsum += di;
            let drive = u_sat + di;
            let w = self.x[1];
            if fc > 0.0 && w == 0.0 && drive.abs() <= fc {
                continue; // stuck
            }
            let dir = if w != 0.0 { w.signum() } else { drive.signum() };
            let v = drive - fc * dir;
            let nx = self.phi * self.x + self.gamma * v;
            self.x = nx;
            if fc > 0.0 && self.x[1] * dir < 0.0 {
                self.x[1] = 0.0; // friction stopped it within the sub-step
            }
        }
        self.t += self.ts;
        Interval {
            mean_acc: (self.x[1] - w0) / self.ts,
            mean_d: dsum / n as f64,
            u_sat,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_matches_closed_form() {
        // θ̈ = −aθ̇ + b·v from rest with constant v: θ̇(h) = (b v/a)(1 − e^{−ah})
        let (a, b, h) = (2.0, 180.5, 0.01);
        let (phi, g) = zoh(a, b, h);
        let w = b / a * (1.0 - (-a * h).exp());
        let th = b / a * (h - (1.0 - (-a * h).exp()) / a);
        assert!((g[1] - w).abs() < 1e-12 && (g[0] - th).abs() < 1e-12);
        assert!((phi[(1, 1)] - (-a * h).exp()).abs() < 1e-14);
        assert!((phi[(0, 1)] - (1.0 - (-a * h).exp()) / a).abs() < 1e-14);
    }

    #[test]
    fn coulomb_sticks_below_breakaway() {
        let cfg = PlantConfig {
            coulomb: 0.3,
            ..PlantConfig::default()
        };
        let mut p = Plant::new(&cfg, 1e-4).unwrap();
        for _ in 0..100 {
            p.advance(0.25, &|_| 0.0);
        }
        assert_eq!(p.theta(), 0.0);
        for _ in 0..100 {
            p.advance(0.35, &|_| 0.0);
        }
        assert!(p.omega() > 0.0);
        // net 0.05 V·b for 0.01 s (a ≈ 0)
        assert!((p.omega() - 0.05 * 180.5 * 0.01).abs() < 1e-3);
    }

    #[test]
    fn a_far_start_moves_as_a_start_at_zero() {
        // ground truth: the same inputs from θ0 = 0; far away only the final
        // sum θ0 + Δθ rounds (within one f64 spacing at θ0), where
        // integrating the absolute θ drifts by ~1e-6 rad over this run
        let u = |k: usize| 2.0 * ((k as f64) * 0.01).sin();
        let d = |t: f64| 0.1 * (30.0 * t).cos();
        for th0 in [
            std::f64::consts::TAU * 1e6,
            -std::f64::consts::TAU * 1e6,
            12.5,
        ] {
            let far = PlantConfig {
                theta0: th0,
                ..PlantConfig::default()
            };
            let mut p0 = Plant::new(&PlantConfig::default(), 1e-4).unwrap();
            let mut p1 = Plant::new(&far, 1e-4).unwrap();
            let ulp = f64::from_bits(th0.abs().to_bits() + 1) - th0.abs();
            for k in 0..5000 {
                p0.advance(u(k), &d);
                p1.advance(u(k), &d);
                assert_eq!(p1.omega(), p0.omega(), "θ0 {th0}, step {k}");
                assert!(
                    (p1.theta() - (th0 + p0.theta())).abs() <= ulp,
                    "θ0 {th0}, step {k}: {} vs {}",
                    p1.theta(),
                    th0 + p0.theta()
                );
            }
            assert!(p0.theta().abs() > 1.0, "the run moved");
        }
    }

    #[test]
    fn saturates() {
        let mut p = Plant::new(&PlantConfig::default(), 1e-3).unwrap();
        let i = p.advance(9.0, &|_| 0.0);
        assert_eq!(i.u_sat, 5.5);
        assert!((i.mean_acc - 5.5 * 180.5).abs() < 0.01);
    }
}
