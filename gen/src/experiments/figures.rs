//! The figures of one experiment, thesis style, from the co-simulated runs.
//!
//! ```text
//!  response.png   error e1 (rad) | nominal control effort u* (V), one series per run,
//!                 shared time axis (+ e1 in counts for t ≥ 1.2 s when the run gets there)
//!  switching.png  JCTOC: ρ per run against the ideal ρ (−, +, − at 0, t_s1, t_s2, t_f)
//!  phase.png      2-1: θ̇ against θ − r with the TOC switching curve (Fig 2-6/2-7's axes)
//!  spectrum.png   4-x: |E1(f)| for t ≥ 1.2 s, Gaussian window, both runs
//!  bode.png       4-x: d̂/d of each observer, the DSP's discrete one against C/(s + C)
//! ```
//!
//! Every figure is [`PLOT_WIDTH`] px wide; legends are inside the plot
//! areas, the axes carry their units. Text inside the PNGs avoids combining
//! accents (θ̇, d̂), which the compiled-in font cannot draw: `dθ/dt`, `d_hat`.

use jcservo_dsp::dob::Dob;
use jcservo_testbench::closed_loop::{Trace, RAD_PER_COUNT};
use jcservo_testbench::experiments::catalogue::ideal_ts1;
use jcservo_testbench::experiments::{Experiment, Plot, RunSpec};
use jcservo_testbench::indices;

use crate::out::plot::{Figure, PlotError, Series};
use crate::out::xy::{XyFigure, XySeries};

/// Width of every figure, px.
pub(crate) const PLOT_WIDTH: u32 = 1100;

/// One rendered figure.
pub(crate) struct Png {
    /// File name in the experiment's directory.
    pub name: &'static str,
    /// What it shows.
    pub caption: String,
    /// PNG bytes.
    pub bytes: Vec<u8>,
}

/// The figures of `e`, with `traces[i]` the co-simulated trace of `e.runs[i]`.
pub(crate) fn figures(e: &Experiment, traces: &[&Trace]) -> Result<Vec<Png>, PlotError> {
    let mut out = Vec::new();
    for p in &e.plots {
        let (name, caption, bytes) = match p {
            Plot::Response => (
                "response.png",
                format!(
                    "Exp {}: error and nominal control effort (co-simulation)",
                    e.id
                ),
                response(e, traces)?,
            ),
            Plot::Switching => (
                "switching.png",
                format!(
                    "Exp {}: switching function ρ against the ideal instants",
                    e.id
                ),
                switching(e, traces)?,
            ),
            Plot::PhasePlane => (
                "phase.png",
                format!("Exp {}: phase plane with the TOC switching curve", e.id),
                phase(e, traces)?,
            ),
            Plot::Spectrum => (
                "spectrum.png",
                format!(
                    "Exp {}: steady-state error spectrum (t ≥ 1.2 s, Gaussian window)",
                    e.id
                ),
                spectrum(e, traces)?,
            ),
            Plot::Bode => (
                "bode.png",
                format!(
                    "Exp {}: observers' d̂/d, discrete (DSP, Tustin) against continuous C/(s + C)",
                    e.id
                ),
                bode(e)?,
            ),
        };
        out.push(Png {
            name,
            caption,
            bytes,
        });
    }
    Ok(out)
}

fn response(e: &Experiment, traces: &[&Trace]) -> Result<Vec<u8>, PlotError> {
    let err: Vec<Series> = e
        .runs
        .iter()
        .zip(traces)
        .map(|(r, t)| Series::line(r.label.clone(), &t.t, &t.e1))
        .collect();
    let eff: Vec<Series> = e
        .runs
        .iter()
        .zip(traces)
        .map(|(r, t)| Series::line(r.label.clone(), &t.t, &t.u_star))
        .collect();
    let mut f = Figure::new(PLOT_WIDTH)
        .panel("error", "e1 = r − θ (rad)", err)
        .panel("nominal control effort", "u* (V)", eff);
    let ss = indices::STEADY_STATE_FROM;
    let tails: Vec<(usize, Vec<f64>)> = traces
        .iter()
        .filter_map(|t| {
            let k0 = t.t.iter().position(|x| *x >= ss)?;
            Some((k0, t.e1[k0..].iter().map(|x| x / RAD_PER_COUNT).collect()))
        })
        .collect();
    if tails.len() == traces.len() && !tails.is_empty() {
        let s: Vec<Series> = e
            .runs
            .iter()
            .zip(traces)
            .zip(&tails)
            .map(|((r, t), (k0, c))| Series::line(r.label.clone(), &t.t[*k0..], c))
            .collect();
        f = f
            .panel("steady state, t ≥ 1.2 s", "e1 (counts)", s)
            .zoomed();
    }
    f.render()
}

/// The ideal ρ of a rest-to-rest step: s, −s, s from 0, t_s1, t_s2, 0 from t_f.
fn ideal_rho(t: &[f64], t1: f64, s: f64) -> Vec<f64> {
    t.iter()
        .map(|&x| match x {
            x if x < t1 => s,
            x if x < 3.0 * t1 => -s,
            x if x < 4.0 * t1 => s,
            _ => 0.0,
        })
        .collect()
}

fn jctoc_k(r: &RunSpec) -> Option<f64> {
    match r.lp.law {
        jcservo_testbench::closed_loop::LawConfig::Jctoc { k, .. } => Some(k),
        _ => None,
    }
}

fn switching(e: &Experiment, traces: &[&Trace]) -> Result<Vec<u8>, PlotError> {
    let ideal: Vec<Option<Vec<f64>>> = e
        .runs
        .iter()
        .zip(traces)
        .map(|(r, t)| {
            let k = jctoc_k(r)?;
            let s = t
                .rho
                .iter()
                .copied()
                .find(|x| *x != 0.0)
                .map_or(1.0, f64::signum);
            Some(ideal_rho(&t.t, ideal_ts1(r.lp.r, k), s))
        })
        .collect();
    let mut f = Figure::new(PLOT_WIDTH);
    for ((r, t), id) in e.runs.iter().zip(traces).zip(&ideal) {
        // the ideal first, so that the measured ρ is drawn over it
        let mut s: Vec<Series> = id
            .iter()
            .map(|id| Series::steps("ideal", &t.t, id))
            .collect();
        s.push(Series::steps("ρ (sample mean)", &t.t, &t.rho));
        f = f.panel(format!("switching, {}", r.label), "ρ", s);
    }
    f.render()
}

fn phase(e: &Experiment, traces: &[&Trace]) -> Result<Vec<u8>, PlotError> {
    let mut s: Vec<XySeries> = e
        .runs
        .iter()
        .zip(traces)
        .map(|(r, t)| {
            XySeries::new(
                r.label.clone(),
                t.e1.iter().zip(&t.omega).map(|(e1, w)| (-e1, *w)).collect(),
            )
        })
        .collect();
    if let Some(k) = e.runs.iter().find_map(|r| match r.lp.law {
        jcservo_testbench::closed_loop::LawConfig::Toc2 { k_so } => Some(k_so),
        _ => None,
    }) {
        let top = traces
            .iter()
            .flat_map(|t| t.omega.iter())
            .fold(0.0f64, |m, w| m.max(w.abs()));
        let curve = (0..=200).map(|i| {
            let y = top * f64::from(i) / 200.0;
            (-y * y / (2.0 * k), y)
        });
        s.push(XySeries::new(
            "switching curve θ − r = −(dθ/dt)²/(2k_SO)",
            curve.collect(),
        ));
    }
    XyFigure::new(PLOT_WIDTH, "θ − r (rad)")
        .panel("phase plane", "dθ/dt (rad/s)", s)
        .render()
}

fn spectrum(e: &Experiment, traces: &[&Trace]) -> Result<Vec<u8>, PlotError> {
    let s: Vec<XySeries> = e
        .runs
        .iter()
        .zip(traces)
        .filter_map(|(r, t)| {
            let sp = indices::steady_state_spectrum(&t.t, &t.e1, t.ts, indices::STEADY_STATE_FROM)?;
            let pts = sp
                .freq_hz
                .iter()
                .zip(&sp.amplitude)
                .filter(|(f, _)| **f <= 50.0)
                .map(|(f, a)| (*f, a / RAD_PER_COUNT))
                .collect();
            Some(XySeries::new(r.label.clone(), pts))
        })
        .collect();
    if s.is_empty() {
        return Err(PlotError::Invalid(
            "spectrum: no run reaches t = 1.2 s".into(),
        ));
    }
    XyFigure::new(PLOT_WIDTH, "f (Hz)")
        .panel("error spectrum, t ≥ 1.2 s", "|E1| (counts)", s)
        .render()
}

fn bode(e: &Experiment) -> Result<Vec<u8>, PlotError> {
    let w = indices::logspace(1.0, 2.0e4, 300);
    let mut mag = Vec::new();
    let mut ph = Vec::new();
    for r in &e.runs {
        let Some(spec) = &r.lp.observer else { continue };
        let lp = &r.lp;
        let dob = Dob::new(spec, lp.model_a as f32, lp.model_b as f32, lp.ts as f32)
            .map_err(|x| PlotError::Invalid(format!("bode, {}: {x}", r.label)))?;
        let pts = indices::observer_bode(&dob, &w);
        let name = r.label.clone();
        mag.push(XySeries::new(
            format!("{name}, discrete"),
            pts.iter().map(|p| (p.omega, p.discrete_db)).collect(),
        ));
        mag.push(XySeries::new(
            format!("{name}, continuous"),
            pts.iter().map(|p| (p.omega, p.continuous_db)).collect(),
        ));
        ph.push(XySeries::new(
            format!("{name}, discrete"),
            pts.iter().map(|p| (p.omega, p.discrete_deg)).collect(),
        ));
        ph.push(XySeries::new(
            format!("{name}, continuous"),
            pts.iter().map(|p| (p.omega, p.continuous_deg)).collect(),
        ));
    }
    if mag.is_empty() {
        return Err(PlotError::Invalid(format!(
            "bode: experiment {} has no observer",
            e.id
        )));
    }
    XyFigure::new(PLOT_WIDTH, "ω (rad/s)")
        .log_x()
        .panel("|d_hat/d|", "magnitude (dB)", mag)
        .panel("arg d_hat/d", "phase (deg)", ph)
        .render()
}
