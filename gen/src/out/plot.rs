//! PNG figures: stacked time-series panels and a spectrum plot.
//!
//! ```text
//!  Figure::new(1100)                                 ┌──────── title ────────┐
//!    .panel("control effort", "V", [Series::line(…), │ ┌legend┐              │ V
//!            Series::steps(…)])                      │ └──────┘              │
//!    .panel("second half", "counts", […]).zoomed()   ├──────── title ────────┤
//!    .render()  ──► PNG bytes, 1100 × (260·panels+20)│  (own time range)     │
//!                                                    └───────── t (s) ───────┘
//!  spectrum(1100, title, ylabel, freq_hz, amplitude, f_max) ──► PNG, 1100 × 360
//! ```
//!
//! # Rules
//! * Panels are stacked top to bottom, equally high ([`PANEL_HEIGHT`] px
//!   each, plus [`MARGIN_HEIGHT`]). Every [`Figure::panel`] shares one time
//!   axis: the union of the time ranges of those panels (over every sample,
//!   not only the decimated ones), so the same instant stands at the same x
//!   in each. A panel marked [`Figure::zoomed`] keeps its own range (a
//!   close-up).
//! * Both axes carry their quantity with its unit: the x axis `t (s)` (or
//!   `f (Hz)` for a spectrum), the y axis the panel's `ylabel`. The y range is the panel's data ± 5 %.
//! * A panel with more than one series draws a legend inside the plot area.
//!   Colours follow a fixed palette in series order.
//! * A series longer than 2 × [`DECIMATION_BUCKETS`] samples is decimated by
//!   keeping each bucket's minimum and maximum, so spikes stay visible.
//!   Points that are not finite are left out.
//! * [`Series::line`] joins the samples by straight lines; [`Series::steps`]
//!   holds each value until the next sample (a zero-order hold, as a DAC
//!   output or a register does).
//! * Text uses the Hack font compiled into the program, so rendering needs
//!   no system font and gives the same bytes on every machine.
//! * The width is checked ([`MIN_WIDTH`]..=[`MAX_WIDTH`]), as are the panel
//!   count (1..=[`MAX_PANELS`]) and each series' lengths; errors name them.

use plotters::coord::Shift;
use plotters::prelude::*;

/// Height of one panel, px.
pub(crate) const PANEL_HEIGHT: u32 = 260;
/// Extra height of a figure below its panels, px.
pub(crate) const MARGIN_HEIGHT: u32 = 20;
/// Height of a spectrum plot, px.
pub(crate) const SPECTRUM_HEIGHT: u32 = 360;
/// Narrowest figure, px.
pub(crate) const MIN_WIDTH: u32 = 200;
/// Widest figure, px.
pub(crate) const MAX_WIDTH: u32 = 8000;
/// Most panels in one figure.
pub(crate) const MAX_PANELS: usize = 16;
/// Buckets of the min/max decimation (about 1.4 per pixel at 1100 px).
pub(crate) const DECIMATION_BUCKETS: usize = 1500;

pub(crate) const PALETTE: [RGBColor; 4] = [
    RGBColor(0, 90, 181),
    RGBColor(220, 50, 32),
    RGBColor(0, 140, 70),
    RGBColor(120, 60, 160),
];

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub(crate) enum PlotError {
    /// A bad argument (the message names it and its rule).
    #[error("{0}")]
    Invalid(String),
    /// plotters failed while drawing.
    #[error("drawing: {0}")]
    Draw(String),
    /// The PNG encoder failed.
    #[error("PNG encoding: {0}")]
    Encode(String),
}

fn draw_err(e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// How a series joins its samples.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum Style {
    /// Straight lines between samples.
    Line,
    /// Each value held until the next sample.
    Steps,
}

/// One named signal y(t) of a panel.
#[derive(Clone, Debug)]
pub(crate) struct Series<'a> {
    name: String,
    t: &'a [f64],
    y: &'a [f64],
    style: Style,
}

impl<'a> Series<'a> {
    /// `y` against `t`, joined by straight lines.
    pub(crate) fn line(name: impl Into<String>, t: &'a [f64], y: &'a [f64]) -> Series<'a> {
        Series {
            name: name.into(),
            t,
            y,
            style: Style::Line,
        }
    }

    /// `y` against `t`, each value held until the next sample.
    pub(crate) fn steps(name: impl Into<String>, t: &'a [f64], y: &'a [f64]) -> Series<'a> {
        Series {
            style: Style::Steps,
            ..Series::line(name, t, y)
        }
    }

    /// Bounds of every finite sample (not only the decimated ones, so the
    /// axis ends at the last sample).
    fn bounds(&self) -> Option<[f64; 4]> {
        bounds(self.t.iter().copied().zip(self.y.iter().copied()))
    }

    /// The points to draw: decimated, finite, staircased for [`Style::Steps`].
    fn points(&self) -> Vec<(f64, f64)> {
        let p: Vec<(f64, f64)> = decimate(self.t, self.y, DECIMATION_BUCKETS)
            .into_iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        match self.style {
            Style::Line => p,
            Style::Steps => stairs(&p),
        }
    }
}

/// Min/max decimation to about `buckets` buckets, keeping spikes visible.
pub(crate) fn decimate(t: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(y.len());
    if n <= 2 * buckets {
        return (0..n).map(|k| (t[k], y[k])).collect();
    }
    let per = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for start in (0..n).step_by(per) {
        let end = (start + per).min(n);
        let (mut lo, mut hi) = (start, start);
        for k in start..end {
            if y[k] < y[lo] {
                lo = k;
            }
            if y[k] > y[hi] {
                hi = k;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((t[a], y[a]));
        if b != a {
            out.push((t[b], y[b]));
        }
    }
    out
}

/// The zero-order-hold path through `p`: each value held until the next x.
fn stairs(p: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * p.len());
    for w in p.windows(2) {
        out.push(w[0]);
        out.push((w[1].0, w[0].1));
    }
    out.extend(p.last());
    out
}

/// (x0, x1, y0, y1) of the finite points, None when there is none.
fn bounds(pts: impl IntoIterator<Item = (f64, f64)>) -> Option<[f64; 4]> {
    let mut b = [f64::MAX, f64::MIN, f64::MAX, f64::MIN];
    for (x, y) in pts {
        if x.is_finite() && y.is_finite() {
            b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
        }
    }
    (b[0] <= b[1]).then_some(b)
}

/// The smallest box holding both.
fn union(a: Option<[f64; 4]>, b: Option<[f64; 4]>) -> Option<[f64; 4]> {
    match (a, b) {
        (Some(a), Some(b)) => Some([
            a[0].min(b[0]),
            a[1].max(b[1]),
            a[2].min(b[2]),
            a[3].max(b[3]),
        ]),
        (a, None) => a,
        (None, b) => b,
    }
}

struct Panel<'a> {
    title: String,
    ylabel: String,
    series: Vec<Series<'a>>,
    own_axis: bool,
}

/// A figure of stacked panels over time, rendered to PNG.
pub(crate) struct Figure<'a> {
    width: u32,
    panels: Vec<Panel<'a>>,
}

impl<'a> Figure<'a> {
    /// An empty figure `width` px wide.
    pub(crate) fn new(width: u32) -> Figure<'a> {
        Figure {
            width,
            panels: Vec::new(),
        }
    }

    /// Adds a panel below the others, on the shared time axis; `ylabel` is
    /// the quantity and unit of its y axis.
    pub(crate) fn panel(
        mut self,
        title: impl Into<String>,
        ylabel: impl Into<String>,
        series: impl IntoIterator<Item = Series<'a>>,
    ) -> Figure<'a> {
        self.panels.push(Panel {
            title: title.into(),
            ylabel: ylabel.into(),
            series: series.into_iter().collect(),
            own_axis: false,
        });
        self
    }

    /// Gives the panel added last its own time range (a close-up of part of
    /// the run) instead of the shared one.
    pub(crate) fn zoomed(mut self) -> Figure<'a> {
        if let Some(p) = self.panels.last_mut() {
            p.own_axis = true;
        }
        self
    }

    /// Height of the rendered image, px.
    pub(crate) fn height(&self) -> u32 {
        PANEL_HEIGHT * self.panels.len() as u32 + MARGIN_HEIGHT
    }

    fn check(&self) -> Result<(), PlotError> {
        check_width(self.width)?;
        if self.panels.is_empty() || self.panels.len() > MAX_PANELS {
            return Err(PlotError::Invalid(format!(
                "a figure holds 1 to {MAX_PANELS} panels, got {}",
                self.panels.len()
            )));
        }
        for p in &self.panels {
            if p.series.is_empty() {
                return Err(PlotError::Invalid(format!(
                    "panel `{}` needs at least one series",
                    p.title
                )));
            }
            for s in &p.series {
                if s.t.len() != s.y.len() {
                    return Err(PlotError::Invalid(format!(
                        "series `{}` of panel `{}`: t has {} samples, y has {}",
                        s.name,
                        p.title,
                        s.t.len(),
                        s.y.len()
                    )));
                }
            }
        }
        Ok(())
    }

    /// Draws the figure and encodes it as PNG.
    pub(crate) fn render(&self) -> Result<Vec<u8>, PlotError> {
        self.check()?;
        let pts: Vec<Vec<Vec<(f64, f64)>>> = self
            .panels
            .iter()
            .map(|p| p.series.iter().map(Series::points).collect())
            .collect();
        let own: Vec<Option<[f64; 4]>> = self
            .panels
            .iter()
            .map(|p| p.series.iter().map(Series::bounds).fold(None, union))
            .collect();
        let shared = self
            .panels
            .iter()
            .zip(&own)
            .filter(|(p, _)| !p.own_axis)
            .fold(None, |acc, (_, b)| union(acc, *b));
        let (w, h) = (self.width, self.height());
        bitmap(w, h, |root| {
            let areas = root.split_evenly((self.panels.len(), 1));
            for (((area, p), series), own) in areas.iter().zip(&self.panels).zip(&pts).zip(&own) {
                let x = if p.own_axis { *own } else { shared };
                draw_panel(area, p, series, x, own.map(|b| [b[2], b[3]]))?;
            }
            Ok(())
        })
    }
}

pub(crate) fn check_width(width: u32) -> Result<(), PlotError> {
    if (MIN_WIDTH..=MAX_WIDTH).contains(&width) {
        Ok(())
    } else {
        Err(PlotError::Invalid(format!(
            "figure width must be in {MIN_WIDTH}..={MAX_WIDTH} px, got {width}"
        )))
    }
}

type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;

/// Registers the compiled-in font as `sans-serif` (once per process).
fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Hack Regular from epaint_default_fonts (MIT/Bitstream), so text
        // renders without any system font.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::HACK_REGULAR,
        );
    });
}

/// A white `w` × `h` RGB canvas, drawn by `draw`, encoded as PNG.
pub(crate) fn bitmap(
    w: u32,
    h: u32,
    draw: impl FnOnce(&Area<'_>) -> Result<(), PlotError>,
) -> Result<Vec<u8>, PlotError> {
    register_font();
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    let mut out = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut out),
        &buf,
        w,
        h,
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|e| PlotError::Encode(e.to_string()))?;
    Ok(out)
}

/// One panel: x range `x` (x0, x1, …) or 0..1, y range `y` ± 5 % or −1..1.
fn draw_panel(
    area: &Area<'_>,
    p: &Panel<'_>,
    series: &[Vec<(f64, f64)>],
    x: Option<[f64; 4]>,
    y: Option<[f64; 2]>,
) -> Result<(), PlotError> {
    let (x0, mut x1) = x.map_or((0.0, 1.0), |b| (b[0], b[1]));
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let [y0, y1] = y.unwrap_or([-1.0, 1.0]);
    let span = y1 - y0;
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        0.5 * y0.abs().max(1e-9)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(&p.ylabel)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(draw_err)?;
    for (i, (s, pts)) in p.series.iter().zip(series).enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(1)))
            .map_err(draw_err)?
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    if p.series.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// An amplitude spectrum as PNG (`width` × [`SPECTRUM_HEIGHT`]): amplitude
/// against frequency for 0 ≤ f ≤ `f_max` Hz, y from 0; `ylabel` is the
/// amplitude's quantity and unit.
pub(crate) fn spectrum(
    width: u32,
    title: &str,
    ylabel: &str,
    freq_hz: &[f64],
    amplitude: &[f64],
    f_max: f64,
) -> Result<Vec<u8>, PlotError> {
    check_width(width)?;
    if freq_hz.len() != amplitude.len() {
        return Err(PlotError::Invalid(format!(
            "spectrum: freq_hz has {} values, amplitude has {}",
            freq_hz.len(),
            amplitude.len()
        )));
    }
    if !(f_max.is_finite() && f_max > 0.0) {
        return Err(PlotError::Invalid(format!(
            "spectrum f_max must be finite and > 0 Hz, got {f_max}"
        )));
    }
    let pts: Vec<(f64, f64)> = freq_hz
        .iter()
        .zip(amplitude)
        .filter(|(f, a)| **f <= f_max && f.is_finite() && a.is_finite())
        .map(|(f, a)| (*f, *a))
        .collect();
    let ymax = pts.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-6) * 1.05;
    bitmap(width, SPECTRUM_HEIGHT, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(78)
            .build_cartesian_2d(0.0..f_max, 0.0..ymax)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("f (Hz)")
            .y_desc(ylabel)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(draw_err)?;
        chart
            .draw_series(LineSeries::new(pts, PALETTE[0].stroke_width(1)))
            .map_err(draw_err)?;
        Ok(())
    })
}

#[cfg(test)]
#[path = "plot_tests.rs"]
mod tests;
