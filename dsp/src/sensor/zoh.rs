//! Exact zero-order-hold discretisation of the controller's plant model
//! θ̈ = −a·θ̇ + b·v, in f64 (computed once at construction).
//!
//! ```text
//!  x = (θ, θ̇),  v held over h:   x(t+h) = Φ(h)·x(t) + γ(h)·v
//!  Φ(h) = [1  f(h)      ]      f(h)  = (1 − e^{−a·h})/a      (→ h for a → 0)
//!         [0  e^{−a·h}  ]      γ(h)  = (b·(h − f(h))/a,  b·f(h))
//! ```
//!
//! For a·h < 1e-4 the series f = h·(1 − ah/2 + (ah)²/6) and
//! γ₁ = b·h²·(½ − ah/6 + (ah)²/24) are used, which are exact to f64 there.

/// Φ(h) and γ(h) of the model (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zoh {
    /// Φ₁₂ = f(h).
    pub m12: f64,
    /// Φ₂₂ = e^{−a·h}.
    pub m22: f64,
    /// γ₁, the position response to a unit input held over h.
    pub g1: f64,
    /// γ₂, the velocity response to a unit input held over h.
    pub g2: f64,
}

impl Zoh {
    /// Discretise over h ≥ 0 (a ≥ 0, finite b; the caller validates).
    pub fn new(a: f64, b: f64, h: f64) -> Self {
        let ah = a * h;
        let m22 = libm::exp(-ah);
        let (m12, g1) = if ah < 1e-4 {
            (
                h * (1.0 - ah / 2.0 + ah * ah / 6.0),
                b * h * h * (0.5 - ah / 6.0 + ah * ah / 24.0),
            )
        } else {
            let f = -libm::expm1(-ah) / a;
            (f, b * (h - f) / a)
        };
        Self {
            m12,
            m22,
            g1,
            g2: b * m12,
        }
    }

    /// Φ(h)·v for a 2-vector v.
    pub fn apply(&self, v: [f64; 2]) -> [f64; 2] {
        [v[0] + self.m12 * v[1], self.m22 * v[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact solution as power series in h (independent of the code's
    /// closed form and its small-a switch): with s = −a,
    /// f = Σ_{n≥1} sⁿ⁻¹hⁿ/n!, γ₁/b = Σ_{n≥2} sⁿ⁻²hⁿ/n!, e^{−ah} = Σ sⁿhⁿ/n!.
    fn series(a: f64, h: f64) -> (f64, f64, f64) {
        let (mut f, mut g, mut e) = (0.0, 0.0, 1.0);
        let mut term = 1.0; // hⁿ/n!
        for n in 1..40 {
            term *= h / n as f64;
            f += (-a).powi(n - 1) * term;
            e += (-a).powi(n) * term;
            if n >= 2 {
                g += (-a).powi(n - 2) * term;
            }
        }
        (f, g, e)
    }

    #[test]
    fn matches_the_exact_series_solution() {
        for (a, h) in [
            (2.0f64, 0.01f64),
            (0.001642, 9.1e-5),
            (0.5, 2e-4),
            (0.0, 1e-3),
        ] {
            let b = 180.5;
            let z = Zoh::new(a, b, h);
            let (f, g, e) = series(a, h);
            assert!((z.m12 - f).abs() <= 1e-13 * f, "a={a}: f {} vs {f}", z.m12);
            assert!((z.m22 - e).abs() <= 1e-15, "a={a}");
            assert!(
                (z.g1 - b * g).abs() <= 1e-12 * b * g,
                "a={a}: g1 {} vs {}",
                z.g1,
                b * g
            );
            assert!((z.g2 - b * f).abs() <= 1e-12 * b * f, "a={a}");
            let x = z.apply([0.3, -1.2]);
            assert!((x[0] - (0.3 - 1.2 * f)).abs() < 1e-15 && (x[1] + 1.2 * e).abs() < 1e-15);
        }
    }
}
