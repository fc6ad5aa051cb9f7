//! Minimal SVG line plots for the CLI and the examples (no plotting dependency).

use std::fmt::Write;

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values (non-finite points break the line).
    pub y: Vec<f64>,
}

/// One axes box.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Title above the box.
    pub title: String,
    /// x-axis label.
    pub xlabel: String,
    /// y-axis label.
    pub ylabel: String,
    /// The lines.
    pub series: Vec<Series>,
    /// x intervals to shade (e.g. the admissible region).
    pub shade: Vec<(f64, f64)>,
    /// Vertical markers with a label.
    pub markers: Vec<(f64, String)>,
}

const COLORS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
];

fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-300);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Renders panels stacked vertically into one SVG document.
pub fn render(panels: &[Panel]) -> String {
    let (w, ph) = (900.0, 320.0);
    let (ml, mr, mt, mb) = (80.0, 170.0, 30.0, 45.0);
    let height = ph * panels.len() as f64;
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{height}" viewBox="0 0 {w} {height}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
    );
    for (pi, p) in panels.iter().enumerate() {
        let y0 = pi as f64 * ph;
        let (bx, by, bw, bh) = (ml, y0 + mt, w - ml - mr, ph - mt - mb);
        let pts = p.series.iter().flat_map(|se| se.x.iter().zip(&se.y));
        let (mut xl, mut xh, mut yl, mut yh) =
            (f64::INFINITY, -f64::INFINITY, f64::INFINITY, -f64::INFINITY);
        for (x, y) in pts {
            if x.is_finite() && y.is_finite() {
                xl = xl.min(*x);
                xh = xh.max(*x);
                yl = yl.min(*y);
                yh = yh.max(*y);
            }
        }
        if !xl.is_finite() {
            (xl, xh, yl, yh) = (0.0, 1.0, 0.0, 1.0);
        }
        if yh - yl < 1e-300 {
            yl -= 1.0;
            yh += 1.0;
        }
        let pad = 0.05 * (yh - yl);
        let (yl, yh) = (yl - pad, yh + pad);
        let sx = |x: f64| bx + (x - xl) / (xh - xl).max(1e-300) * bw;
        let sy = |y: f64| by + bh - (y - yl) / (yh - yl) * bh;
        for (a, b) in &p.shade {
            let (a, b) = (a.max(xl), b.min(xh));
            if b > a {
                let _ = write!(
                    s,
                    r##"<rect x="{:.2}" y="{by:.2}" width="{:.2}" height="{bh:.2}" fill="#2ca02c" fill-opacity="0.15"/>"##,
                    sx(a),
                    sx(b) - sx(a)
                );
            }
        }
        let _ = write!(
            s,
            r#"<rect x="{bx}" y="{by}" width="{bw}" height="{bh}" fill="none" stroke="black"/>"#
        );
        for t in nice_ticks(xl, xh) {
            let _ = write!(
                s,
                r##"<line x1="{0:.2}" x2="{0:.2}" y1="{1:.2}" y2="{2:.2}" stroke="#ddd"/><text x="{0:.2}" y="{3:.2}" text-anchor="middle">{4}</text>"##,
                sx(t),
                by,
                by + bh,
                by + bh + 15.0,
                fmt_tick(t)
            );
        }
        for t in nice_ticks(yl, yh) {
            let _ = write!(
                s,
                r##"<line x1="{1:.2}" x2="{2:.2}" y1="{0:.2}" y2="{0:.2}" stroke="#ddd"/><text x="{3:.2}" y="{4:.2}" text-anchor="end">{5}</text>"##,
                sy(t),
                bx,
                bx + bw,
                bx - 5.0,
                sy(t) + 4.0,
                fmt_tick(t)
            );
        }
        let _ = write!(
            s,
            r#"<text x="{:.2}" y="{:.2}" text-anchor="middle" font-weight="bold">{}</text><text x="{:.2}" y="{:.2}" text-anchor="middle">{}</text><text transform="translate({:.2},{:.2}) rotate(-90)" text-anchor="middle">{}</text>"#,
            bx + bw / 2.0,
            by - 10.0,
            esc(&p.title),
            bx + bw / 2.0,
            by + bh + 35.0,
            esc(&p.xlabel),
            bx - 60.0,
            by + bh / 2.0,
            esc(&p.ylabel)
        );
        for (i, se) in p.series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let mut d = String::new();
            let mut pen_up = true;
            for (x, y) in se.x.iter().zip(&se.y) {
                if !(x.is_finite() && y.is_finite()) {
                    pen_up = true;
                    continue;
                }
                let _ = write!(
                    d,
                    "{}{:.2},{:.2} ",
                    if pen_up { "M" } else { "L" },
                    sx(*x),
                    sy(*y)
                );
                pen_up = false;
            }
            let _ = write!(
                s,
                r#"<path d="{d}" fill="none" stroke="{color}" stroke-width="1.5"/><line x1="{:.2}" x2="{:.2}" y1="{:.2}" y2="{:.2}" stroke="{color}" stroke-width="3"/><text x="{:.2}" y="{:.2}">{}</text>"#,
                bx + bw + 10.0,
                bx + bw + 30.0,
                by + 15.0 + 18.0 * i as f64,
                by + 15.0 + 18.0 * i as f64,
                bx + bw + 35.0,
                by + 19.0 + 18.0 * i as f64,
                esc(&se.name)
            );
        }
        for (x, label) in &p.markers {
            let _ = write!(
                s,
                r#"<line x1="{0:.2}" x2="{0:.2}" y1="{1:.2}" y2="{2:.2}" stroke="black" stroke-dasharray="4 3"/><text x="{3:.2}" y="{4:.2}">{5}</text>"#,
                sx(*x),
                by,
                by + bh,
                sx(*x) + 4.0,
                by + 14.0,
                esc(label)
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

fn fmt_tick(t: f64) -> String {
    if t != 0.0 && (t.abs() >= 1e4 || t.abs() < 1e-3) {
        format!("{t:.1e}")
    } else {
        let s = format!("{t:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The seed's Figs. 2/3: sigma_min(M(h)) with the admissible intervals shaded and h*
/// marked, over the sign of the largest zero real part (-1 admissible, +1 not).
pub fn design_figure(
    title: &str,
    sweep: &[crate::design::DesignPoint],
    intervals: &[(f64, f64)],
    h_opt: Option<f64>,
) -> Vec<Panel> {
    let h: Vec<f64> = sweep.iter().map(|p| p.h).collect();
    vec![
        Panel {
            title: title.to_string(),
            xlabel: "gauge position h [m]".into(),
            ylabel: "sigma_min".into(),
            series: vec![Series {
                name: "sigma_min".into(),
                x: h.clone(),
                y: sweep.iter().map(|p| p.sigma_min).collect(),
            }],
            shade: intervals.to_vec(),
            markers: h_opt
                .map(|h| (h, format!("h* = {h:.4} m")))
                .into_iter()
                .collect(),
        },
        Panel {
            title: "sign of the largest real part of the zeros of G(s) (-1: admissible)".into(),
            xlabel: "gauge position h [m]".into(),
            ylabel: "sign max Re(z)".into(),
            series: vec![Series {
                name: "sign".into(),
                x: h,
                y: sweep
                    .iter()
                    .map(|p| if p.admissible { -1.0 } else { 1.0 })
                    .collect(),
            }],
            shade: intervals.to_vec(),
            markers: Vec::new(),
        },
    ]
}
