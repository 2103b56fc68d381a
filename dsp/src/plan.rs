//! The sampled-time plan shared by the JCTOC laws ([`crate::jctoc`],
//! [`crate::jctoc_lim`]).
//!
//! ```text
//!  (e1, e2, z0) ──► N sub-steps of length h = Ts/N, each with the constant
//!                   ρ_i = rule(x1, x2, x3, h) ∈ [−1, 1], integrated exactly:
//!                     x1 += x2·h + x3·h²/2 + k·ρ_i·h³/6
//!                     x2 += x3·h + k·ρ_i·h²/2
//!                     x3 += k·ρ_i·h
//!              ──► ν = k·mean(ρ_i),  z1 = z0 + ν·Ts,
//!                  z̄ = (1/Ts)·∫e3 dt = z0 + k·h²/Ts·Σ ρ_i·(N − i − ½)
//! ```
//!
//! # Rules
//! * The rule is called once per sub-step, on the plan's own state; its
//!   first call decides the reported mode (the law's own type `M`, e.g.
//!   [`crate::jctoc::Mode`]: the plan depends on no law).
//! * |ν| ≤ k whenever every ρ_i ∈ [−1, 1]; z never jumps; successive z̄
//!   differ by at most k·Ts (see the [`crate::jctoc`] module doc).

/// What one sample's plan yields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Plan<M> {
    /// Mean ρ over the sub-steps.
    pub rho_avg: f32,
    /// Sample-averaged jerk ν = Δz/Ts.
    pub nu: f32,
    /// z at the end of the sample.
    pub z1: f32,
    /// Mean e3 of the plan over the sample.
    pub z_bar: f32,
    /// Mode of the first sub-step.
    pub mode: M,
}

/// Integrates `rule` over one sample of length `ts` in `n` sub-steps from
/// (e1, e2, z0) with jerk bound `k`.
/// The mode is `M::default()` when `n` is 0.
pub(crate) fn plan<M, F>(e1: f32, e2: f32, z0: f32, k: f32, ts: f32, n: u32, mut rule: F) -> Plan<M>
where
    M: Copy + Default,
    F: FnMut(f32, f32, f32, f32) -> (f32, M),
{
    let h = ts / n as f32;
    let (mut x1, mut x2, mut x3) = (e1, e2, z0);
    let mut sum_rho = 0.0f32; // Σ ρ_i
    let mut sum_w = 0.0f32; // Σ ρ_i·(n − i − ½)
    let mut mode = M::default();
    let h2 = h * h * 0.5;
    let h3 = h * h * h / 6.0;
    for i in 0..n {
        let (rho, m) = rule(x1, x2, x3, h);
        if i == 0 {
            mode = m;
        }
        let nu = k * rho;
        x1 += x2 * h + x3 * h2 + nu * h3;
        x2 += x3 * h + nu * h2;
        x3 += nu * h;
        sum_rho += rho;
        sum_w += rho * ((n - i) as f32 - 0.5);
    }
    let nf = n as f32;
    let rho_avg = sum_rho / nf;
    let nu = k * rho_avg;
    Plan {
        rho_avg,
        nu,
        z1: z0 + nu * ts,
        // z̄ = z0 + Σ ν_i·h·(n − i − ½)·h / Ts
        z_bar: z0 + k * sum_w * h * h / ts,
        mode,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_jerk_plan_and_the_first_calls_mode() {
        let (k, ts, n) = (8.0, 0.5, 4);
        let mut calls = 0u8;
        let p = plan(0.0, 0.0, 1.0, k, ts, n, |_, _, _, h| {
            assert_eq!(h, ts / 4.0);
            calls += 1;
            (1.0, calls)
        });
        assert_eq!(calls, 4);
        assert_eq!(p.mode, 1, "the first sub-step's mode");
        assert_eq!((p.rho_avg, p.nu), (1.0, k));
        assert_eq!(p.z1, 1.0 + k * ts);
        // z̄ = z0 + k·Ts/2 for a constant ρ = 1
        assert!((p.z_bar - (1.0 + k * ts / 2.0)).abs() < 1e-6);
    }
}
