//! The PNG plots of one closed-loop run (`jcservo step`, and `jcservo cosim`
//! beside its own `dac.png`).
//!
//! ```text
//!  Trace ──► error.png      e1 (rad); e1 in counts over the second half
//!        ├─► effort.png     u*, u applied (held steps); d and d-hat
//!        ├─► switching.png  JCTOC: rho, nu, e1 - E1, e2 - E2, S; TOC2: U, e1 - E*
//!        └─► spectrum.png   Gaussian-window spectrum of e1 for t >= 1.2 s
//! ```

use jcservo_testbench::closed_loop::{Trace, RAD_PER_COUNT};
use jcservo_testbench::indices;

use super::args::ControllerKind;
use crate::out::plot::{self, Figure, Series};

/// Width of every plot, px.
pub(crate) const PLOT_WIDTH: u32 = 1100;

/// Renders the PNG plots of a trace: (file name, PNG bytes); `switching.png`
/// only for JCTOC and TOC2, `spectrum.png` only when the run reaches
/// [`indices::STEADY_STATE_FROM`].
pub(crate) fn plots(
    tr: &Trace,
    kind: ControllerKind,
) -> Result<Vec<(&'static str, Vec<u8>)>, plot::PlotError> {
    let mut files = vec![
        ("error.png", error_png(tr)?),
        ("effort.png", effort_png(tr)?),
    ];
    if let Some(png) = switching_png(tr, kind)? {
        files.push(("switching.png", png));
    }
    if let Some(png) = spectrum_png(tr)? {
        files.push(("spectrum.png", png));
    }
    Ok(files)
}

/// `error.png`: e1 in rad, and in counts over the second half.
fn error_png(tr: &Trace) -> Result<Vec<u8>, plot::PlotError> {
    let t = &tr.t;
    let half = tr.len() / 2;
    let counts: Vec<f64> = tr.e1.iter().map(|e| e / RAD_PER_COUNT).collect();
    Figure::new(PLOT_WIDTH)
        .panel(
            "position error e1 = r - theta",
            "e1 (rad)",
            [Series::line("e1", t, &tr.e1)],
        )
        .panel(
            "e1 over the second half of the run",
            "e1 (counts)",
            [Series::line("e1", &t[half..], &counts[half..])],
        )
        .zoomed()
        .render()
}

/// `effort.png`: u* and u applied; d and d-hat.
fn effort_png(tr: &Trace) -> Result<Vec<u8>, plot::PlotError> {
    let t = &tr.t;
    Figure::new(PLOT_WIDTH)
        .panel(
            "control effort",
            "V",
            [
                Series::line("u* (law)", t, &tr.u_star),
                Series::steps("u (applied)", t, &tr.u),
            ],
        )
        .panel(
            "disturbance and its estimate",
            "V",
            [
                Series::line("d (mean per sample)", t, &tr.d),
                Series::line("d-hat", t, &tr.d_hat),
            ],
        )
        .render()
}

/// `switching.png`: the JCTOC's switching variables, or TOC2's; none for PD.
fn switching_png(tr: &Trace, kind: ControllerKind) -> Result<Option<Vec<u8>>, plot::PlotError> {
    let t = &tr.t;
    let diff = |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x - y).collect() };
    let (de1, de2) = (diff(&tr.e1, &tr.big_e1), diff(&tr.e2, &tr.big_e2));
    let figure = match kind {
        ControllerKind::Jctoc | ControllerKind::JctocLim => Some(
            Figure::new(PLOT_WIDTH)
                .panel(
                    "rho (sample average)",
                    "rho",
                    [Series::line("rho", t, &tr.rho)],
                )
                .panel(
                    "commanded jerk nu",
                    "rad/s^3",
                    [Series::line("nu", t, &tr.nu)],
                )
                .panel("e1 - E1(e2, e3)", "rad", [Series::line("e1 - E1", t, &de1)])
                .panel("e2 - E2(e3)", "rad/s", [Series::line("e2 - E2", t, &de2)])
                .panel(
                    "S = e3 + 2 lambda e2 + lambda^2 e1",
                    "rad/s^2",
                    [Series::line("S", t, &tr.s)],
                ),
        ),
        ControllerKind::Toc2 => Some(
            Figure::new(PLOT_WIDTH)
                .panel("TOC output U", "rad/s^2", [Series::line("U", t, &tr.nu)])
                .panel("e1 - E*(e2)", "rad", [Series::line("e1 - E*", t, &de1)]),
        ),
        ControllerKind::Pd => None,
    };
    figure.map(|f| f.render()).transpose()
}

/// `spectrum.png`, when the run reaches the steady-state window.
fn spectrum_png(tr: &Trace) -> Result<Option<Vec<u8>>, plot::PlotError> {
    let Some(sp) = indices::steady_state_spectrum(&tr.t, &tr.e1, tr.ts, indices::STEADY_STATE_FROM)
    else {
        return Ok(None);
    };
    let amp: Vec<f64> = sp.amplitude.iter().map(|a| a / RAD_PER_COUNT).collect();
    Ok(Some(plot::spectrum(
        PLOT_WIDTH,
        "spectrum of e1 for t >= 1.2 s (Gaussian window)",
        "amplitude (counts)",
        &sp.freq_hz,
        &amp,
        100.0,
    )?))
}
