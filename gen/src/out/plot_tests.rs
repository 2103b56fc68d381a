//! Tests of [`super`]: decimation, the hold path, the shared axis, the
//! checks, and rendered PNGs decoded back with the `image` crate.

use super::*;

fn decode(png: &[u8]) -> image::RgbImage {
    image::load_from_memory_with_format(png, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8()
}

fn count(img: &image::RgbImage, c: RGBColor) -> usize {
    img.pixels().filter(|p| p.0 == [c.0, c.1, c.2]).count()
}

fn non_white(img: &image::RgbImage) -> usize {
    img.pixels().filter(|p| p.0 != [255, 255, 255]).count()
}

fn ramp(n: usize) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
    let y: Vec<f64> = t.iter().map(|t| (20.0 * t).sin()).collect();
    (t, y)
}

#[test]
fn decimation_keeps_extremes() {
    let t: Vec<f64> = (0..10000).map(|k| k as f64).collect();
    let mut y = vec![0.0; 10000];
    y[4321] = 7.0;
    y[8000] = -3.0;
    let p = decimate(&t, &y, 100);
    assert!(p.len() <= 202);
    assert!(p.contains(&(4321.0, 7.0)) && p.contains(&(8000.0, -3.0)));
    // short series pass unchanged
    assert_eq!(decimate(&t[..5], &y[..5], 100).len(), 5);
}

#[test]
fn steps_hold_each_value_until_the_next_sample() {
    // zero-order hold of (0,0), (1,2), (3,-1): 0 on [0,1), 2 on [1,3), then -1
    let p = stairs(&[(0.0, 0.0), (1.0, 2.0), (3.0, -1.0)]);
    assert_eq!(
        p,
        [(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (3.0, 2.0), (3.0, -1.0)]
    );
    assert!(stairs(&[]).is_empty());
    let t = [0.0, 1.0, f64::NAN, 2.0];
    let y = [5.0, 6.0, 7.0, 8.0];
    // the non-finite sample is dropped before the hold path is made
    assert_eq!(
        Series::steps("s", &t, &y).points(),
        [(0.0, 5.0), (1.0, 5.0), (1.0, 6.0), (2.0, 6.0), (2.0, 8.0)]
    );
}

#[test]
fn bounds_cover_finite_points_only() {
    let p = [
        (1.0, -2.0),
        (f64::NAN, 100.0),
        (3.0, 4.0),
        (2.0, f64::INFINITY),
    ];
    assert_eq!(bounds(p), Some([1.0, 3.0, -2.0, 4.0]));
    assert_eq!(bounds([(f64::NAN, 0.0)]), None);
    let a = Some([0.0, 1.0, -1.0, 1.0]);
    let b = Some([0.5, 3.0, -0.5, 2.0]);
    assert_eq!(union(a, b), Some([0.0, 3.0, -1.0, 2.0]));
    assert_eq!(union(None, b), b);
    assert_eq!(union(a, None), a);
}

/// The axis ends at the last sample even when decimation drops it.
#[test]
fn axis_bounds_use_every_sample() {
    let n = 10 * DECIMATION_BUCKETS;
    let t: Vec<f64> = (0..n).map(|k| k as f64).collect();
    let y: Vec<f64> = (0..n).map(|k| if k == n / 2 { 1.0 } else { 0.0 }).collect();
    let s = Series::line("s", &t, &y);
    assert_eq!(s.bounds(), Some([0.0, (n - 1) as f64, 0.0, 1.0]));
    // the decimated points alone would end earlier
    assert!(s.points().last().unwrap().0 < (n - 1) as f64);
}

/// A panel's data drawn on the shared axis moves with the other panels'
/// range; on its own axis (zoom) it does not. Ground truth: pixel columns
/// of the series colour in a 2-panel figure.
#[test]
fn panels_share_the_time_axis_unless_zoomed() {
    // horizontal lines, so that their pixels have the exact series colour
    let (t1, y1) = (vec![0.0, 10.0], vec![1.0, 1.0]);
    let (t2, y2) = (vec![5.0, 10.0], vec![1.0, 1.0]);
    let cols = |png: &[u8], panel: u32| -> (u32, u32) {
        let img = decode(png);
        let (mut lo, mut hi) = (u32::MAX, 0);
        for (x, y, p) in img.enumerate_pixels() {
            let inside = y >= panel * PANEL_HEIGHT && y < (panel + 1) * PANEL_HEIGHT;
            if inside && p.0 == [PALETTE[0].0, PALETTE[0].1, PALETTE[0].2] {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        (lo, hi)
    };
    let shared = Figure::new(600)
        .panel("a", "y (V)", [Series::line("a", &t1, &y1)])
        .panel("b", "y (V)", [Series::line("b", &t2, &y2)])
        .render()
        .unwrap();
    let zoomed = Figure::new(600)
        .panel("a", "y (V)", [Series::line("a", &t1, &y1)])
        .panel("b", "y (V)", [Series::line("b", &t2, &y2)])
        .zoomed()
        .render()
        .unwrap();
    let (a_lo, a_hi) = cols(&shared, 0);
    let (b_lo, b_hi) = cols(&shared, 1);
    // shared: b spans the right half of a's width (t = 5..10 of 0..10)
    assert!((b_hi as i64 - a_hi as i64).abs() <= 2, "{a_hi} {b_hi}");
    let mid = (a_lo + a_hi) / 2;
    assert!((b_lo as i64 - mid as i64).abs() <= 3, "{b_lo} vs {mid}");
    // zoomed: b spans the whole plot width like a
    let (z_lo, z_hi) = cols(&zoomed, 1);
    assert!((z_lo as i64 - a_lo as i64).abs() <= 2, "{z_lo} {a_lo}");
    assert!((z_hi as i64 - a_hi as i64).abs() <= 2, "{z_hi} {a_hi}");
}

#[test]
fn rendered_figure_decodes_with_its_size_and_draws_each_series() {
    let (t, y) = ramp(5000);
    let y2: Vec<f64> = y.iter().map(|v| 0.5 * v).collect();
    let draw = || {
        Figure::new(700)
            .panel(
                "two series",
                "u (V)",
                [Series::line("a", &t, &y), Series::steps("b", &t, &y2)],
            )
            .panel("one", "e (rad)", [Series::line("e", &t, &y)])
            .panel("three", "x (m)", [Series::line("x", &t, &y)])
            .render()
            .unwrap()
    };
    let png = draw();
    let img = decode(&png);
    assert_eq!(img.dimensions(), (700, 3 * PANEL_HEIGHT + MARGIN_HEIGHT));
    // not blank: axes, text and both series colours are drawn
    assert!(non_white(&img) > 5000, "{}", non_white(&img));
    assert!(count(&img, PALETTE[0]) > 500);
    assert!(count(&img, PALETTE[1]) > 300);
    // the same data gives the same bytes
    let again = draw();
    assert_eq!(png, again);
}

#[test]
fn spectrum_decodes_with_its_size_and_is_not_blank() {
    let f: Vec<f64> = (0..400).map(|k| k as f64 * 0.5).collect();
    let a: Vec<f64> = f
        .iter()
        .map(|f| (-(f - 40.0).powi(2) / 8.0).exp())
        .collect();
    let png = spectrum(900, "spectrum", "amplitude (counts)", &f, &a, 100.0).unwrap();
    let img = decode(&png);
    assert_eq!(img.dimensions(), (900, SPECTRUM_HEIGHT));
    assert!(count(&img, PALETTE[0]) > 200);
    assert!(non_white(&img) > 3000);
}

#[test]
fn bad_arguments_are_named() {
    let (t, y) = ramp(10);
    let one = |w| Figure::new(w).panel("p", "y", [Series::line("s", &t, &y)]);
    let err = |r: Result<Vec<u8>, PlotError>| r.unwrap_err().to_string();
    assert_eq!(
        err(one(10).render()),
        "figure width must be in 200..=8000 px, got 10"
    );
    assert_eq!(
        err(one(9000).render()),
        "figure width must be in 200..=8000 px, got 9000"
    );
    assert_eq!(
        err(Figure::new(400).render()),
        "a figure holds 1 to 16 panels, got 0"
    );
    let mut many = Figure::new(400);
    for _ in 0..17 {
        many = many.panel("p", "y", [Series::line("s", &t, &y)]);
    }
    assert_eq!(err(many.render()), "a figure holds 1 to 16 panels, got 17");
    assert_eq!(
        err(Figure::new(400).panel("empty", "y", []).render()),
        "panel `empty` needs at least one series"
    );
    assert_eq!(
        err(Figure::new(400)
            .panel("p", "y", [Series::line("e1", &t, &y[..9])])
            .render()),
        "series `e1` of panel `p`: t has 10 samples, y has 9"
    );
    assert_eq!(
        err(spectrum(400, "s", "a", &t, &y[..3], 100.0)),
        "spectrum: freq_hz has 10 values, amplitude has 3"
    );
    assert_eq!(
        err(spectrum(400, "s", "a", &t, &y, f64::NAN)),
        "spectrum f_max must be finite and > 0 Hz, got NaN"
    );
    assert_eq!(
        err(spectrum(100, "s", "a", &t, &y, 1.0)),
        "figure width must be in 200..=8000 px, got 100"
    );
}
