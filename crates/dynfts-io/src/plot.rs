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
    sweep: &[dynfts_core::design::DesignPoint],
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

/// A heat map (SVG) of `log10 values` over the grid `x` (columns) by `y` (rows), values
/// row-major `values[row * x.len() + col]`; cells where `mask` is false are drawn grey
/// and hatched (inadmissible), and `mark` is circled. At most 120 x 120 cells are drawn
/// (a larger grid is subsampled evenly).
pub fn heat_map(
    title: &str,
    labels: (&str, &str),
    x: &[f64],
    y: &[f64],
    values: &[f64],
    mask: &[bool],
    mark: Option<(f64, f64)>,
) -> String {
    let (nx, ny) = (x.len(), y.len());
    let step = |n: usize| n.div_ceil(120).max(1);
    let (sx, sy) = (step(nx), step(ny));
    let cols: Vec<usize> = (0..nx).step_by(sx).collect();
    let rows: Vec<usize> = (0..ny).step_by(sy).collect();
    let logs: Vec<f64> = values
        .iter()
        .zip(mask)
        .filter(|(v, m)| **m && **v > 0.0)
        .map(|(v, _)| v.log10())
        .collect();
    // The colour range from the 5th percentile up: the near-coincident gauges of the
    // diagonal would otherwise take most of it.
    let mut sorted = logs.clone();
    sorted.sort_by(f64::total_cmp);
    let lo = sorted.get(sorted.len() / 20).copied().unwrap_or(0.0);
    let hi = sorted.last().copied().unwrap_or(1.0);
    let (w, h, left, top) = (560.0, 560.0, 80.0, 50.0);
    let (cw, ch) = (w / cols.len() as f64, h / rows.len() as f64);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <defs><pattern id=\"hatch\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" patternTransform=\"rotate(45)\">\
         <rect width=\"6\" height=\"6\" fill=\"#bbbbbb\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" stroke=\"#888888\" stroke-width=\"2\"/></pattern></defs>\n\
         <text x=\"{}\" y=\"25\" font-size=\"14\">{}</text>\n",
        left + w + 220.0,
        top + h + 60.0,
        left,
        esc(title)
    );
    let colour = |t: f64| {
        // A perceptual ramp from dark blue through green to yellow.
        let t = t.clamp(0.0, 1.0);
        let r = (255.0 * (0.27 + t * (0.99 - 0.27) * t)).round();
        let g = (255.0 * (0.0 + 0.9 * t)).round();
        let b = (255.0 * (0.33 + 0.3 * (1.0 - t) - 0.3 * t * t))
            .round()
            .max(0.0);
        format!("rgb({r},{g},{b})")
    };
    for (ri, &r) in rows.iter().enumerate() {
        for (ci, &c) in cols.iter().enumerate() {
            let k = r * nx + c;
            let fill = if mask[k] && values[k] > 0.0 && hi > lo {
                colour((values[k].log10() - lo) / (hi - lo))
            } else if mask[k] {
                colour(0.5)
            } else {
                "url(#hatch)".into()
            };
            svg.push_str(&format!(
                "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{fill}\"/>\n",
                left + ci as f64 * cw,
                top + h - (ri + 1) as f64 * ch,
                cw + 0.05,
                ch + 0.05
            ));
        }
    }
    let (x0, x1, y0, y1) = (x[0], x[nx - 1], y[0], y[ny - 1]);
    let px = |v: f64| left + (v - x0) / (x1 - x0).max(f64::MIN_POSITIVE) * w;
    let py = |v: f64| top + h - (v - y0) / (y1 - y0).max(f64::MIN_POSITIVE) * h;
    if let Some((mx, my)) = mark {
        svg.push_str(&format!(
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"7\" fill=\"none\" stroke=\"red\" stroke-width=\"2.5\"/>\n",
            px(mx),
            py(my)
        ));
    }
    for i in 0..=4 {
        let f = i as f64 / 4.0;
        let (vx, vy) = (x0 + f * (x1 - x0), y0 + f * (y1 - y0));
        svg.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{vx:.3}</text>\n<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{vy:.3}</text>\n",
            px(vx),
            top + h + 18.0,
            left - 6.0,
            py(vy) + 4.0
        ));
    }
    svg.push_str(&format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n<text x=\"20\" y=\"{:.1}\" transform=\"rotate(-90 20 {:.1})\" text-anchor=\"middle\">{}</text>\n",
        left + w / 2.0,
        top + h + 40.0,
        esc(labels.0),
        top + h / 2.0,
        top + h / 2.0,
        esc(labels.1)
    ));
    // The colour bar.
    for i in 0..50 {
        let t = i as f64 / 49.0;
        svg.push_str(&format!(
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"18\" height=\"{:.2}\" fill=\"{}\"/>\n",
            left + w + 20.0,
            top + h - (i + 1) as f64 * h / 50.0,
            h / 50.0 + 0.05,
            colour(t)
        ));
    }
    svg.push_str(&format!(
        "<text x=\"{:.1}\" y=\"{:.1}\">log10 sigma_min {hi:.2}</text>\n<text x=\"{:.1}\" y=\"{:.1}\">{lo:.2} and below</text>\n\
         <rect x=\"{:.1}\" y=\"{:.1}\" width=\"18\" height=\"12\" fill=\"url(#hatch)\"/><text x=\"{:.1}\" y=\"{:.1}\">not minimum phase</text>\n</svg>\n",
        left + w + 42.0,
        top + 10.0,
        left + w + 42.0,
        top + h,
        left + w + 20.0,
        top + h + 30.0,
        left + w + 42.0,
        top + h + 40.0
    ));
    svg
}
