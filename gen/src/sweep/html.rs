//! `sweep.html`: one self-contained page (inline SVG, no scripts, no
//! external files): the yield table, a histogram per figure, each figure
//! against each swept parameter, and the worst runs with their command
//! lines.
//!
//! The figures are the criteria's keys and `t_f`, `overshoot`,
//! `max_ss_error` where the summary has them. The plots are drawn here as
//! SVG rather than with `plotters`' PNGs: a sweep page holds tens of small
//! plots, and SVG keeps it small, sharp and diffable.

use std::fmt::Write as _;

use super::results::{values, At, Summary};
use super::runs::{numeric, Row};
use super::spec::Spec;
use crate::experiments::report::{esc, sig};

const W: f64 = 360.0;
const H: f64 = 200.0;
/// Left margin (the y labels), and the other margins.
const PAD: f64 = 56.0;
const BINS: usize = 20;

const STYLE: &str = "body{font-family:sans-serif;margin:2em;max-width:80em}\
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px}\
td.n{text-align:right}.fail{color:#b00}.ok{color:#070}code{font-size:90%}\
figure{display:inline-block;margin:4px}svg{background:#fafafa}";

/// The figures of a sweep: the criteria's keys, then the usual ones.
pub(crate) fn figures(spec: &Spec, keys: &[String]) -> Vec<String> {
    let mut f: Vec<String> = Vec::new();
    for c in &spec.criteria {
        if !f.contains(&c.key) {
            f.push(c.key.clone());
        }
    }
    for k in ["t_f", "overshoot", "max_ss_error"] {
        if keys.iter().any(|x| x == k) && !f.iter().any(|x| x == k) {
            f.push(k.to_string());
        }
    }
    f
}

/// `sweep.html`.
pub(crate) fn page(spec: &Spec, rows: &[Row], keys: &[String], s: &Summary) -> String {
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>jcservo sweep</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <h1>jcservo sweep: {} runs of jcservo {}</h1>\n<p>{} passed every criterion \
         (yield {:.1} %), {} errored.</p>\n",
        s.runs,
        s.command,
        s.passed,
        100.0 * s.yield_,
        s.errors
    );
    yield_table(&mut h, s);
    groups_table(&mut h, s);
    let figs = figures(spec, keys);
    h.push_str("<h2>Distributions</h2>\n");
    for f in &figs {
        let v: Vec<f64> = values(rows, f).iter().map(|a| a.value).collect();
        let _ = writeln!(
            h,
            "<figure>{}<figcaption>{}</figcaption></figure>",
            histogram(&v),
            esc(f)
        );
    }
    for p in spec.swept() {
        let xs: Vec<Option<f64>> = rows.iter().map(|r| param(r, &p)).collect();
        if xs.iter().all(Option::is_none) {
            continue;
        }
        let _ = writeln!(h, "<h2>Against {}</h2>", esc(&p));
        for f in &figs {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .zip(&xs)
                .filter_map(|(r, x)| Some(((*x)?, numeric(r.get(f)?)?)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            let _ = writeln!(
                h,
                "<figure>{}<figcaption>{} against {}</figcaption></figure>",
                scatter(&pts),
                esc(f),
                esc(&p)
            );
        }
    }
    worst_runs(&mut h, s, rows);
    h.push_str("</body>\n</html>\n");
    h
}

/// A swept parameter's value in `r` as a number, if it is one.
fn param(r: &Row, name: &str) -> Option<f64> {
    let v = r.params.iter().find(|(n, _)| n == name)?;
    v.1.parse().ok()
}

fn yield_table(h: &mut String, s: &Summary) {
    h.push_str("<h2>Yield</h2>\n<table><thead><tr><th>criterion</th><th>passed</th><th>yield</th><th>worst run</th><th>its value</th></tr></thead><tbody>\n");
    for c in &s.criteria {
        let (run, val) = match &c.worst {
            Some(At { run, value }) => (format!("<a href=\"#run-{run}\">{run}</a>"), sig(*value)),
            None => ("–".into(), "–".into()),
        };
        let cls = if c.passed == s.runs { "ok" } else { "fail" };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"n {cls}\">{}/{}</td><td class=\"n\">{:.1} %</td><td class=\"n\">{run}</td><td class=\"n\">{val}</td></tr>",
            esc(&c.criterion),
            c.passed,
            s.runs,
            100.0 * c.yield_
        );
    }
    h.push_str("</tbody></table>\n");
}

/// Per grid value: its runs, how many passed, and each criterion's yield
/// and worst value.
fn groups_table(h: &mut String, s: &Summary) {
    if s.groups.is_empty() {
        return;
    }
    h.push_str(
        "<h2>By grid value</h2>\n<table><thead><tr><th>parameter</th><th>value</th><th>passed</th>",
    );
    for c in &s.criteria {
        let _ = write!(h, "<th>{} (worst)</th>", esc(&c.criterion));
    }
    h.push_str("</tr></thead><tbody>\n");
    for g in &s.groups {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td class=\"n\">{}/{}</td>",
            esc(&g.param),
            esc(&g.value),
            g.passed,
            g.runs
        );
        for c in &g.criteria {
            let worst = c.worst.as_ref().map_or("–".to_string(), |w| sig(w.value));
            let _ = write!(
                h,
                "<td class=\"n\">{:.1} % ({worst})</td>",
                100.0 * c.yield_
            );
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody></table>\n");
}

/// The worst runs of every criterion and the first failed runs, each with
/// the command line that repeats it.
fn worst_runs(h: &mut String, s: &Summary, rows: &[Row]) {
    let mut ids: Vec<usize> = s
        .criteria
        .iter()
        .filter_map(|c| c.worst.as_ref().map(|w| w.run))
        .collect();
    ids.extend(rows.iter().filter(|r| !r.pass).map(|r| r.i).take(10));
    ids.sort_unstable();
    ids.dedup();
    h.push_str("<h2>Worst and failed runs</h2>\n<table><thead><tr><th>run</th><th>pass</th><th>reason</th><th>command line</th></tr></thead><tbody>\n");
    for r in rows.iter().filter(|r| ids.contains(&r.i)) {
        let _ = writeln!(
            h,
            "<tr id=\"run-{}\"><td class=\"n\">{}</td><td class=\"{}\">{}</td><td>{}</td><td><code>{}</code></td></tr>",
            r.i,
            r.i,
            if r.pass { "ok" } else { "fail" },
            r.pass,
            esc(&r.reason),
            esc(&r.command)
        );
    }
    h.push_str("</tbody></table>\n");
}

/// The range of `v`, widened when it is one value.
fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if lo == hi {
        // one value: a unit-wide range around it (or ±half of it)
        let w = if lo == 0.0 { 0.5 } else { 0.5 * lo.abs() };
        (lo - w, hi + w)
    } else {
        (lo, hi)
    }
}

/// The frame, and the axis ends as labels.
fn frame(s: &mut String, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) {
    let _ = write!(
        s,
        "<rect x=\"{PAD}\" y=\"4\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888\"/>\
         <text x=\"{PAD}\" y=\"{}\" font-size=\"10\">{}</text>\
         <text x=\"{}\" y=\"{}\" font-size=\"10\" text-anchor=\"end\">{}</text>\
         <text x=\"{}\" y=\"{}\" font-size=\"10\" text-anchor=\"end\">{}</text>\
         <text x=\"{}\" y=\"14\" font-size=\"10\" text-anchor=\"end\">{}</text>",
        W - PAD - 4.0,
        H - PAD,
        H - PAD + 16.0,
        sig(x0),
        W - 4.0,
        H - PAD + 16.0,
        sig(x1),
        PAD - 2.0,
        H - PAD + 4.0,
        sig(y0),
        PAD - 2.0,
        sig(y1)
    );
}

/// Pixel of x in [lo, hi] across the plot area.
fn px(x: f64, (lo, hi): (f64, f64)) -> f64 {
    PAD + (x - lo) / (hi - lo) * (W - PAD - 4.0)
}

/// Pixel of y in [lo, hi] up the plot area.
fn py(y: f64, (lo, hi): (f64, f64)) -> f64 {
    4.0 + (H - PAD) * (1.0 - (y - lo) / (hi - lo))
}

fn svg(body: &str) -> String {
    format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\">{body}</svg>")
}

/// A histogram of `v` in [`BINS`] bins.
fn histogram(v: &[f64]) -> String {
    let xr = range(v.iter().copied());
    let mut bins = [0usize; BINS];
    for &x in v {
        let b = ((x - xr.0) / (xr.1 - xr.0) * BINS as f64) as usize;
        bins[b.min(BINS - 1)] += 1;
    }
    let yr = (0.0, bins.iter().copied().max().unwrap_or(1).max(1) as f64);
    let mut s = String::new();
    frame(&mut s, xr, yr);
    let bw = (W - PAD - 4.0) / BINS as f64;
    for (b, &n) in bins.iter().enumerate() {
        if n > 0 {
            let (y, y0) = (py(n as f64, yr), py(0.0, yr));
            let _ = write!(
                s,
                "<rect x=\"{:.1}\" y=\"{y:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#4a7ab5\"/>",
                PAD + bw * b as f64,
                bw - 1.0,
                y0 - y
            );
        }
    }
    svg(&s)
}

/// `pts` as dots.
fn scatter(pts: &[(f64, f64)]) -> String {
    let xr = range(pts.iter().map(|p| p.0));
    let yr = range(pts.iter().map(|p| p.1));
    let mut s = String::new();
    frame(&mut s, xr, yr);
    for &(x, y) in pts {
        let _ = write!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"2\" fill=\"#b5504a\" fill-opacity=\"0.6\"/>",
            px(x, xr),
            py(y, yr)
        );
    }
    svg(&s)
}
