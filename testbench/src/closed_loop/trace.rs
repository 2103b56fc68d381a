//! The per-sample record of a closed-loop run (floating or co-simulated).
//!
//! Row k holds the plant state at t_k, what the controller computed at t_k
//! and the plant's mean acceleration and disturbance over [t_k, t_k+1).
//! Long runs keep every `every`-th row only ([`Trace::every`]); the figures
//! then have that resolution.

use super::RAD_PER_COUNT;

/// One sample of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    /// t_k, s.
    pub t: f64,
    /// Reference (absolute), rad.
    pub r: f64,
    /// θ(t_k), rad.
    pub theta: f64,
    /// θ̇(t_k), rad/s.
    pub omega: f64,
    /// Mean acceleration over [t_k, t_k+1), rad/s².
    pub acc: f64,
    /// Nominal law output u*, V.
    pub u_star: f64,
    /// Voltage the DSP applied, V.
    pub u: f64,
    /// Mean disturbance over the period, V.
    pub d: f64,
    /// Observer estimate d̂, V.
    pub d_hat: f64,
    /// JCTOC sample-averaged ρ.
    pub rho: f64,
    /// Commanded jerk ν (TOC2: U), rad/s³.
    pub nu: f64,
    /// JCTOC integrator z, rad/s².
    pub z: f64,
    /// JCTOC E1 (TOC2: E*), rad (relative to the reference).
    pub big_e1: f64,
    /// JCTOC E2, rad/s.
    pub big_e2: f64,
    /// JCTOC S.
    pub s: f64,
    /// JCTOC mode.
    pub mode: f64,
    /// DSP output fault latched (0/1).
    pub fault: f64,
}

/// Per-sample signals of a run (row k at t_k = k·Ts, or every `every`-th).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Control period, s.
    pub ts: f64,
    /// Rows kept: every `every`-th sample (1: all).
    pub every: u32,
    /// Initial position θ0, rad.
    pub theta0: f64,
    /// End of the first move's window (repeating references), s.
    pub first_move_end: Option<f64>,
    /// Time t_k, s.
    pub t: Vec<f64>,
    /// Reference r, rad.
    pub r: Vec<f64>,
    /// Plant position θ(t_k), rad.
    pub theta: Vec<f64>,
    /// Plant velocity θ̇(t_k), rad/s.
    pub omega: Vec<f64>,
    /// Plant mean acceleration over [t_k, t_k+1), rad/s².
    pub acc: Vec<f64>,
    /// e1 = r − θ (plant), rad.
    pub e1: Vec<f64>,
    /// e2 = ṙ − θ̇ (plant), rad/s.
    pub e2: Vec<f64>,
    /// e3 = r̈ − θ̈ (plant, mean over the period), rad/s².
    pub e3: Vec<f64>,
    /// Nominal law output u*, V.
    pub u_star: Vec<f64>,
    /// Voltage applied by the DSP (after its clamp), V.
    pub u: Vec<f64>,
    /// Disturbance (mean over the period), V.
    pub d: Vec<f64>,
    /// Observer estimate d̂, V.
    pub d_hat: Vec<f64>,
    /// JCTOC sample-averaged ρ.
    pub rho: Vec<f64>,
    /// JCTOC commanded jerk ν (TOC2: U), rad/s³.
    pub nu: Vec<f64>,
    /// JCTOC integrator z, rad/s².
    pub z: Vec<f64>,
    /// JCTOC E1 (TOC2: E*), rad.
    pub big_e1: Vec<f64>,
    /// JCTOC E2, rad/s.
    pub big_e2: Vec<f64>,
    /// JCTOC S.
    pub s: Vec<f64>,
    /// JCTOC mode 0..=6 (see `jcservo_dsp::jctoc::Mode`; 5, 6: the bounded law's acceleration and velocity limits).
    pub mode: Vec<f64>,
    /// DSP output fault latched (0/1).
    pub fault: Vec<f64>,
}

impl Trace {
    /// An empty trace.
    pub fn new(ts: f64, every: u32, theta0: f64, first_move_end: Option<f64>) -> Self {
        Self {
            ts,
            every: every.max(1),
            theta0,
            first_move_end,
            ..Self::default()
        }
    }

    /// Reserves room for `n` rows.
    pub fn reserve(&mut self, n: usize) {
        for v in self.vecs_mut() {
            v.reserve(n);
        }
    }

    fn vecs_mut(&mut self) -> [&mut Vec<f64>; 20] {
        [
            &mut self.t,
            &mut self.r,
            &mut self.theta,
            &mut self.omega,
            &mut self.acc,
            &mut self.e1,
            &mut self.e2,
            &mut self.e3,
            &mut self.u_star,
            &mut self.u,
            &mut self.d,
            &mut self.d_hat,
            &mut self.rho,
            &mut self.nu,
            &mut self.z,
            &mut self.big_e1,
            &mut self.big_e2,
            &mut self.s,
            &mut self.mode,
            &mut self.fault,
        ]
    }

    /// Appends one row (e2, e3 from a step reference: ṙ = r̈ = 0).
    pub fn push(&mut self, w: &Row) {
        self.t.push(w.t);
        self.r.push(w.r);
        self.theta.push(w.theta);
        self.omega.push(w.omega);
        self.acc.push(w.acc);
        self.e1.push(w.r - w.theta);
        self.e2.push(-w.omega);
        self.e3.push(-w.acc);
        self.u_star.push(w.u_star);
        self.u.push(w.u);
        self.d.push(w.d);
        self.d_hat.push(w.d_hat);
        self.rho.push(w.rho);
        self.nu.push(w.nu);
        self.z.push(w.z);
        self.big_e1.push(w.big_e1);
        self.big_e2.push(w.big_e2);
        self.s.push(w.s);
        self.mode.push(w.mode);
        self.fault.push(w.fault);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// No samples?
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Final target (last r), rad.
    pub fn target(&self) -> f64 {
        self.r.last().copied().unwrap_or(0.0)
    }

    /// The rows with t < `t_end` (all when `None`), as a trace of their own.
    pub fn until(&self, t_end: Option<f64>) -> Trace {
        let Some(te) = t_end else {
            return self.clone();
        };
        let n = self.t.partition_point(|&t| t < te);
        let mut out = Trace::new(self.ts, self.every, self.theta0, None);
        for (dst, s) in out.vecs_mut().into_iter().zip(self.vecs()) {
            dst.extend_from_slice(&s[..n]);
        }
        out
    }

    fn vecs(&self) -> [&Vec<f64>; 20] {
        [
            &self.t,
            &self.r,
            &self.theta,
            &self.omega,
            &self.acc,
            &self.e1,
            &self.e2,
            &self.e3,
            &self.u_star,
            &self.u,
            &self.d,
            &self.d_hat,
            &self.rho,
            &self.nu,
            &self.z,
            &self.big_e1,
            &self.big_e2,
            &self.s,
            &self.mode,
            &self.fault,
        ]
    }

    /// The first move: the rows before [`Trace::first_move_end`].
    pub fn first_move(&self) -> Trace {
        self.until(self.first_move_end)
    }

    /// e1 in encoder counts.
    pub fn e1_counts(&self) -> Vec<f64> {
        self.e1.iter().map(|e| e / RAD_PER_COUNT).collect()
    }

    /// Columns with their CSV names, in a fixed order.
    pub fn columns(&self) -> Vec<(&'static str, &[f64])> {
        const NAMES: [&str; 20] = [
            "t", "r", "theta", "omega", "acc", "e1", "e2", "e3", "u_star", "u", "d", "d_hat",
            "rho", "nu", "z", "E1", "E2", "S", "mode", "fault",
        ];
        NAMES
            .iter()
            .copied()
            .zip(self.vecs().map(|v| v.as_slice()))
            .collect()
    }
}
