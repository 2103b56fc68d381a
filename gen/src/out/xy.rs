//! PNG figures of y against x (not time): phase planes, spectra, Bode plots.
//!
//! ```text
//!  XyFigure::new(1100, "ω (rad/s)").log_x()
//!    .panel("|d̂/d|", "dB", [XySeries::new("T1O2 discrete", pts), …])
//!    .panel("∠ d̂/d", "deg", […])
//!    .render() ──► PNG, 1100 × (260·panels + 20), every panel on one x axis
//! ```
//!
//! # Rules
//! * Panels are stacked and share one x axis (the union of their finite
//!   points' x), labelled with the figure's `xlabel`; each y axis carries
//!   its panel's `ylabel` (quantity and unit). y spans the data ± 5 %.
//! * [`XyFigure::log_x`] draws x on a logarithmic scale; points with x ≤ 0
//!   are then left out. Points that are not finite are always left out.
//! * Series are joined in the order given (a trajectory is drawn as it
//!   went); more than one series gets a legend inside the plot area; the
//!   palette and font are [`super::plot`]'s, so the bytes are the same on
//!   every machine.
//! * The width is checked like [`super::plot::Figure`]'s, as are the panel
//!   count and that every panel has a series; errors name the panel.

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::plot::{self, PlotError, MARGIN_HEIGHT, MAX_PANELS, PANEL_HEIGHT};

/// One named curve of points (x, y).
#[derive(Clone, Debug)]
pub(crate) struct XySeries {
    name: String,
    pts: Vec<(f64, f64)>,
}

impl XySeries {
    /// The curve `pts`, drawn in order.
    pub(crate) fn new(name: impl Into<String>, pts: Vec<(f64, f64)>) -> XySeries {
        XySeries {
            name: name.into(),
            pts,
        }
    }
}

struct XyPanel {
    title: String,
    ylabel: String,
    series: Vec<XySeries>,
}

/// Stacked panels over one x axis.
pub(crate) struct XyFigure {
    width: u32,
    xlabel: String,
    log_x: bool,
    panels: Vec<XyPanel>,
}

impl XyFigure {
    /// An empty figure `width` px wide whose x axis is `xlabel`.
    pub(crate) fn new(width: u32, xlabel: impl Into<String>) -> XyFigure {
        XyFigure {
            width,
            xlabel: xlabel.into(),
            log_x: false,
            panels: Vec::new(),
        }
    }

    /// x on a logarithmic scale.
    pub(crate) fn log_x(mut self) -> XyFigure {
        self.log_x = true;
        self
    }

    /// Adds a panel below the others.
    pub(crate) fn panel(
        mut self,
        title: impl Into<String>,
        ylabel: impl Into<String>,
        series: impl IntoIterator<Item = XySeries>,
    ) -> XyFigure {
        self.panels.push(XyPanel {
            title: title.into(),
            ylabel: ylabel.into(),
            series: series.into_iter().collect(),
        });
        self
    }

    /// Height of the image, px.
    pub(crate) fn height(&self) -> u32 {
        PANEL_HEIGHT * self.panels.len() as u32 + MARGIN_HEIGHT
    }

    fn keep(&self, p: (f64, f64)) -> bool {
        p.0.is_finite() && p.1.is_finite() && (!self.log_x || p.0 > 0.0)
    }

    /// Draws the figure and encodes it as PNG.
    pub(crate) fn render(&self) -> Result<Vec<u8>, PlotError> {
        plot::check_width(self.width)?;
        if self.panels.is_empty() || self.panels.len() > MAX_PANELS {
            return Err(PlotError::Invalid(format!(
                "a figure holds 1 to {MAX_PANELS} panels, got {}",
                self.panels.len()
            )));
        }
        if let Some(p) = self.panels.iter().find(|p| p.series.is_empty()) {
            return Err(PlotError::Invalid(format!(
                "panel `{}` needs at least one series",
                p.title
            )));
        }
        let pts: Vec<Vec<Vec<(f64, f64)>>> = self
            .panels
            .iter()
            .map(|p| {
                p.series
                    .iter()
                    .map(|s| s.pts.iter().copied().filter(|q| self.keep(*q)).collect())
                    .collect()
            })
            .collect();
        let all = || pts.iter().flatten().flatten();
        let (mut x0, mut x1) =
            all().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
        if x0 > x1 {
            (x0, x1) = (1.0, 10.0);
        }
        if x1 <= x0 {
            x1 = if self.log_x { x0 * 10.0 } else { x0 + 1.0 };
        }
        plot::bitmap(self.width, self.height(), |root| {
            let areas = root.split_evenly((self.panels.len(), 1));
            for ((area, p), series) in areas.iter().zip(&self.panels).zip(&pts) {
                let (y0, y1) = series
                    .iter()
                    .flatten()
                    .fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.1), b.max(q.1)));
                let (y0, y1) = if y0 > y1 { (-1.0, 1.0) } else { (y0, y1) };
                let span = y1 - y0;
                let pad = if span > 0.0 {
                    0.05 * span
                } else {
                    0.5 * y0.abs().max(1e-9)
                };
                let yr = (y0 - pad)..(y1 + pad);
                if self.log_x {
                    draw(area, p, series, (x0..x1).log_scale(), yr, &self.xlabel)?;
                } else {
                    draw(area, p, series, x0..x1, yr, &self.xlabel)?;
                }
            }
            Ok(())
        })
    }
}

fn draw<X>(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    p: &XyPanel,
    series: &[Vec<(f64, f64)>],
    x: X,
    y: std::ops::Range<f64>,
    xlabel: &str,
) -> Result<(), PlotError>
where
    X: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
{
    let err = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(78)
        .build_cartesian_2d(x, y)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(&p.ylabel)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| err(&e))?;
    for (i, (s, pts)) in p.series.iter().zip(series).enumerate() {
        let c = plot::PALETTE[i % plot::PALETTE.len()];
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(1)))
            .map_err(|e| err(&e))?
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
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(png: &[u8]) -> image::RgbImage {
        image::load_from_memory(png).unwrap().to_rgb8()
    }

    #[test]
    fn renders_stacked_panels_at_the_stated_size_with_ink() {
        let line: Vec<(f64, f64)> = (1..200).map(|k| (k as f64, (k as f64).ln())).collect();
        let f = XyFigure::new(640, "ω (rad/s)")
            .log_x()
            .panel("a", "dB", [XySeries::new("one", line.clone())])
            .panel(
                "b",
                "deg",
                [
                    XySeries::new("one", line),
                    XySeries::new("two", vec![(1.0, 0.0), (100.0, 1.0)]),
                ],
            );
        let img = decode(&f.render().unwrap());
        assert_eq!(
            (img.width(), img.height()),
            (640, 2 * PANEL_HEIGHT + MARGIN_HEIGHT)
        );
        let dark = img
            .pixels()
            .filter(|p| p.0.iter().all(|c| *c < 128))
            .count();
        assert!(dark > 1000, "{dark} dark pixels");
        // the first palette colour is drawn (the series)
        assert!(img.pixels().any(|p| p.0 == [0, 90, 181]));
    }

    #[test]
    fn bad_figures_are_named() {
        let e = XyFigure::new(640, "x").render().unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("a figure holds 1 to {MAX_PANELS} panels, got 0")
        );
        let e = XyFigure::new(640, "x")
            .panel("p", "y", [])
            .render()
            .unwrap_err();
        assert_eq!(e.to_string(), "panel `p` needs at least one series");
        let e = XyFigure::new(10, "x")
            .panel("p", "y", [XySeries::new("s", vec![])])
            .render()
            .unwrap_err();
        assert!(e.to_string().starts_with("figure width must be in"), "{e}");
    }
}
