//! Figures of an ensemble report, each written twice: `STEM.svg` (vector, for a paper) and
//! `STEM.png` (2000 x 1500 px: 300 dpi at 6.7 x 5 in).
//!
//! A [`Figure`] is plain data (layers of numbers with labels); drawing it is the only job of
//! this crate. Log axes are drawn in log10 space, so every figure uses one coordinate type,
//! with ticks of our own: a labelled one per decade (10^k, superscript) and minor ones at 2..9
//! times it. Labels use the docs' symbols (`sym`): Σzz, σxx, K₀, ρ, γ; the SVG sets the
//! components after Σ and σ as true subscripts. The legend goes to the corner with the least
//! data under it. PNG text is rendered from DejaVu Sans, embedded (`fonts/`, its licence
//! beside it): no system font is needed.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum PlotError {
    #[error("figure {path}: {message}")]
    Draw { path: String, message: String },
    #[error("figure {title:?}: no finite data to draw")]
    Empty { title: String },
}

/// One layer of a figure.
#[derive(Debug, Clone, PartialEq)]
pub enum Layer {
    /// Histogram bars (lo, hi, height).
    Bars {
        bins: Vec<(f64, f64, f64)>,
        label: String,
    },
    /// A curve through the points, in order.
    Line {
        points: Vec<(f64, f64)>,
        label: String,
    },
    /// Markers.
    Points {
        points: Vec<(f64, f64)>,
        label: String,
    },
    /// Markers with vertical intervals: (x, y, lo, hi).
    ErrorBars {
        points: Vec<(f64, f64, f64, f64)>,
        label: String,
    },
    /// Markers with horizontal intervals: (x, y, lo, hi), lo and hi along x.
    ErrorBarsX {
        points: Vec<(f64, f64, f64, f64)>,
        label: String,
    },
}

/// A 2D figure: title, axis labels with units, optional log axes, layers with a legend.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    /// y grows downwards (a depth axis: the surface at the top).
    pub flip_y: bool,
    pub layers: Vec<Layer>,
}

/// The SVG's size in user units; the PNG is `PNG_SCALE` times it in pixels.
const WIDTH: u32 = 800;
const HEIGHT: u32 = 600;
const PNG_SCALE: f64 = 2.5;
const FONT: &str = "sans-serif";

/// The symbols the docs use, for figure labels: the extensive stress Σij (J/m), the stress
/// σij (Pa), K₀, ρ, γ.
pub mod sym {
    /// The extensive stress component `comp` (`zz`, `xx`, `xz`, `szz` or `sxx`): Σzz.
    pub fn extensive(comp: &str) -> String {
        format!("Σ{}", comp.trim_start_matches('s'))
    }
    /// The stress component: σzz.
    pub fn stress(comp: &str) -> String {
        format!("σ{}", comp.trim_start_matches('s'))
    }
    pub const K0: &str = "K₀";
    pub const RHO: &str = "ρ";
    pub const GAMMA: &str = "γ";
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid: a failure would only leave PNG text undrawn.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            include_bytes!("../fonts/DejaVuSans.ttf"),
        );
    });
}

impl Figure {
    fn tx(&self, v: f64) -> Option<f64> {
        transform(v, self.log_x)
    }
    fn ty(&self, v: f64) -> Option<f64> {
        transform(v, self.log_y)
    }

    /// The drawn extent, in drawing (possibly log10) space.
    fn extent(&self) -> Option<((f64, f64), (f64, f64))> {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for l in &self.layers {
            match l {
                Layer::Bars { bins, .. } => {
                    for &(a, b, h) in bins {
                        xs.extend([self.tx(a), self.tx(b)].into_iter().flatten());
                        ys.extend(self.ty(h));
                    }
                }
                Layer::Line { points, .. } | Layer::Points { points, .. } => {
                    for &(x, y) in points {
                        if let (Some(x), Some(y)) = (self.tx(x), self.ty(y)) {
                            xs.push(x);
                            ys.push(y);
                        }
                    }
                }
                Layer::ErrorBars { points, .. } => {
                    for &(x, y, lo, hi) in points {
                        if let (Some(x), Some(y)) = (self.tx(x), self.ty(y)) {
                            xs.push(x);
                            ys.push(y);
                            ys.extend([self.ty(lo), self.ty(hi)].into_iter().flatten());
                        }
                    }
                }
                Layer::ErrorBarsX { points, .. } => {
                    for &(x, y, lo, hi) in points {
                        if let (Some(x), Some(y)) = (self.tx(x), self.ty(y)) {
                            xs.push(x);
                            ys.push(y);
                            xs.extend([self.tx(lo), self.tx(hi)].into_iter().flatten());
                        }
                    }
                }
            }
        }
        let span = |v: &[f64]| {
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (lo.is_finite() && hi.is_finite()).then(|| {
                let pad = if hi > lo { 0.04 * (hi - lo) } else { 0.5 };
                (lo - pad, hi + pad)
            })
        };
        let (x, mut y) = (span(&xs)?, span(&ys)?);
        if !self.log_y && y.0 > 0.0 && self.layers.iter().any(|l| matches!(l, Layer::Bars { .. })) {
            // Linear bars stand on zero.
            y.0 = 0.0;
        }
        Some((x, y))
    }
}

fn transform(v: f64, log: bool) -> Option<f64> {
    if !v.is_finite() {
        return None;
    }
    if log {
        (v > 0.0).then(|| v.log10())
    } else {
        Some(v)
    }
}

/// `10` with the exponent `k` in superscript digits: 10⁻³.
fn decade_label(k: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    if k == 0 {
        return "1".into();
    }
    let mut s = String::from("10");
    if k < 0 {
        s.push('⁻');
    }
    for d in k.unsigned_abs().to_string().chars() {
        s.push(SUP[d.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// The ticks of a log axis over [lo, hi] (log10 space): (position, label, major). A
/// labelled tick per decade and minor ticks at 2..9 times it; an axis holding at most one
/// decade tick labels its 2 and 5 minor ticks too.
fn log_ticks(lo: f64, hi: f64) -> Vec<(f64, String, bool)> {
    let mut t = Vec::new();
    let (k0, k1) = (lo.floor() as i32, hi.ceil() as i32);
    let decades = (k0..=k1)
        .filter(|&k| (lo..=hi).contains(&f64::from(k)))
        .count();
    for k in k0..=k1 {
        for m in 1..10 {
            let v = f64::from(k) + f64::from(m).log10();
            if !(lo..=hi).contains(&v) {
                continue;
            }
            let label = if m == 1 {
                decade_label(k)
            } else if decades <= 1 && matches!(m, 2 | 5) {
                number_label(&(f64::from(m) * 10f64.powi(k)))
            } else {
                String::new()
            };
            t.push((v, label, m == 1));
        }
    }
    t
}

fn number_label(v: &f64) -> String {
    let a = v.abs();
    // A tick at zero reached by adding steps carries round-off (3.5e-18): print it as 0.
    if a < 1e-12 {
        return "0".into();
    }
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else {
        format!("{v:.3}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

/// Which corner the legend goes to: the one whose legend-sized box covers the fewest data
/// points (a legend hid a point of the Pareto plot).
fn legend_corner(fig: &Figure, ext: ((f64, f64), (f64, f64))) -> SeriesLabelPosition {
    let ((x0, x1), (y0, y1)) = ext;
    let labelled = fig.layers.len().max(1) as f64;
    let (w, h) = (0.45 * (x1 - x0), (0.08 * labelled).min(0.6) * (y1 - y0));
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for l in &fig.layers {
        match l {
            Layer::Bars { bins, .. } => pts.extend(
                bins.iter()
                    .filter_map(|&(a, b, hh)| Some((fig.tx(0.5 * (a + b))?, fig.ty(hh)?))),
            ),
            Layer::Line { points, .. } | Layer::Points { points, .. } => pts.extend(
                points
                    .iter()
                    .filter_map(|&(x, y)| Some((fig.tx(x)?, fig.ty(y)?))),
            ),
            Layer::ErrorBars { points, .. } | Layer::ErrorBarsX { points, .. } => pts.extend(
                points
                    .iter()
                    .filter_map(|&(x, y, _, _)| Some((fig.tx(x)?, fig.ty(y)?))),
            ),
        }
    }
    let corners = [
        (SeriesLabelPosition::UpperRight, x1 - w, y1 - h),
        (SeriesLabelPosition::UpperLeft, x0, y1 - h),
        (SeriesLabelPosition::LowerRight, x1 - w, y0),
        (SeriesLabelPosition::LowerLeft, x0, y0),
    ];
    let under = |(cx, cy): (f64, f64)| {
        pts.iter()
            .filter(|&&(x, y)| x >= cx && x <= cx + w && y >= cy && y <= cy + h)
            .count()
    };
    let best = corners
        .into_iter()
        .min_by_key(|&(_, cx, cy)| under((cx, cy)))
        .map_or(SeriesLabelPosition::UpperRight, |c| c.0);
    // On a flipped axis the data's top is the screen's bottom.
    match (fig.flip_y, best) {
        (true, SeriesLabelPosition::UpperRight) => SeriesLabelPosition::LowerRight,
        (true, SeriesLabelPosition::UpperLeft) => SeriesLabelPosition::LowerLeft,
        (true, SeriesLabelPosition::LowerRight) => SeriesLabelPosition::UpperRight,
        (true, SeriesLabelPosition::LowerLeft) => SeriesLabelPosition::UpperLeft,
        (_, p) => p,
    }
}

fn draw<DB: DrawingBackend>(
    fig: &Figure,
    root: &DrawingArea<DB, Shift>,
    scale: f64,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let px = |v: f64| (v * scale).round() as i32;
    let pxu = |v: f64| (v * scale).round().max(1.0) as u32;
    root.fill(&WHITE).map_err(e)?;
    let ext = fig.extent().ok_or("no finite data")?;
    let ((x0, x1), (y0, y1)) = ext;
    // A flipped axis runs from its top value down: plotters maps a reversed range.
    let yr = if fig.flip_y { y1..y0 } else { y0..y1 };
    let mut chart = ChartBuilder::on(root)
        .caption(&fig.title, (FONT, px(20.0)))
        .margin(px(16.0))
        .x_label_area_size(px(52.0))
        .y_label_area_size(px(76.0))
        .build_cartesian_2d(x0..x1, yr)
        .map_err(e)?;
    let label_font = (FONT, px(15.0));
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .x_label_formatter(&number_label)
        .y_label_formatter(&number_label)
        .label_style(label_font)
        .axis_desc_style((FONT, px(17.0)))
        .axis_style(BLACK.stroke_width(pxu(1.0)))
        .set_all_tick_mark_size(px(5.0))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08).stroke_width(pxu(0.8)));
    // Log axes get their own ticks (below): none from plotters, whose uniform steps in
    // log space fell at 10^1.6 = 39.811.
    if fig.log_x {
        mesh.x_labels(0);
    }
    if fig.log_y {
        mesh.y_labels(0);
    }
    mesh.draw().map_err(e)?;
    let tick = BLACK.stroke_width(pxu(1.0));
    let text = |anchor| {
        TextStyle::from((FONT, px(15.0)).into_font())
            .color(&BLACK)
            .pos(anchor)
    };
    if fig.log_x {
        for (v, label, major) in log_ticks(x0, x1) {
            let (bx, by) = chart.backend_coord(&(v, y0));
            let len = px(if major { 6.0 } else { 3.0 });
            root.draw(&PathElement::new(vec![(bx, by), (bx, by - len)], tick))
                .map_err(e)?;
            if !label.is_empty() {
                let style = text(Pos::new(HPos::Center, VPos::Top));
                root.draw(&Text::new(label, (bx, by + px(5.0)), style))
                    .map_err(e)?;
            }
        }
    }
    if fig.log_y {
        for (v, label, major) in log_ticks(y0, y1) {
            let (bx, by) = chart.backend_coord(&(x0, v));
            let len = px(if major { 6.0 } else { 3.0 });
            root.draw(&PathElement::new(vec![(bx, by), (bx + len, by)], tick))
                .map_err(e)?;
            if !label.is_empty() {
                let style = text(Pos::new(HPos::Right, VPos::Center));
                root.draw(&Text::new(label, (bx - px(5.0), by), style))
                    .map_err(e)?;
            }
        }
    }
    let bar = RGBColor(120, 160, 210);
    let colours = [
        RGBColor(200, 30, 30),
        BLACK,
        RGBColor(0, 120, 0),
        RGBColor(150, 0, 150),
        RGBColor(230, 140, 0),
        RGBColor(0, 70, 200),
        RGBColor(0, 150, 150),
        RGBColor(120, 60, 0),
    ];
    let line_w = pxu(1.4);
    let dot = px(2.6).max(1);
    let key = px(16.0);
    let mut next = 0;
    for l in &fig.layers {
        match l {
            Layer::Bars { bins, label } => {
                // Bars stand on the axis floor in log space, on zero otherwise.
                let base = if fig.log_y { y0 } else { y0.max(0.0) };
                let rects: Vec<_> = bins
                    .iter()
                    .filter_map(|&(a, b, h)| {
                        let (a, b, h) = (fig.tx(a)?, fig.tx(b)?, fig.ty(h)?);
                        Some(Rectangle::new([(a, base), (b, h)], bar.filled()))
                    })
                    .collect();
                chart
                    .draw_series(rects)
                    .map_err(e)?
                    .label(label.as_str())
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - key / 3), (x + key, y + key / 3)], bar.filled())
                    });
            }
            Layer::Line { points, label } => {
                let c = colours[next % colours.len()];
                next += 1;
                let pts: Vec<(f64, f64)> = points
                    .iter()
                    .filter_map(|&(x, y)| Some((fig.tx(x)?, fig.ty(y)?)))
                    .filter(|&(_, y)| y >= y0)
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(line_w)))
                    .map_err(e)?
                    .label(label.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + key, y)], c.stroke_width(line_w))
                    });
            }
            Layer::Points { points, label } => {
                let c = colours[next % colours.len()];
                next += 1;
                let pts: Vec<(f64, f64)> = points
                    .iter()
                    .filter_map(|&(x, y)| Some((fig.tx(x)?, fig.ty(y)?)))
                    .collect();
                chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, dot, c.filled())))
                    .map_err(e)?
                    .label(label.as_str())
                    .legend(move |(x, y)| Circle::new((x + key / 2, y), dot, c.filled()));
            }
            Layer::ErrorBars { points, label } | Layer::ErrorBarsX { points, label } => {
                let horizontal = matches!(l, Layer::ErrorBarsX { .. });
                let c = colours[next % colours.len()];
                next += 1;
                let mut bars = Vec::new();
                let mut dots = Vec::new();
                for &(x, y, lo, hi) in points {
                    let (Some(x), Some(y)) = (fig.tx(x), fig.ty(y)) else {
                        continue;
                    };
                    dots.push((x, y));
                    let ends = if horizontal {
                        fig.tx(lo).zip(fig.tx(hi)).map(|(a, b)| [(a, y), (b, y)])
                    } else {
                        fig.ty(lo).zip(fig.ty(hi)).map(|(a, b)| [(x, a), (x, b)])
                    };
                    if let Some(ends) = ends {
                        bars.push(PathElement::new(ends, c.stroke_width(pxu(1.0))));
                    }
                }
                chart.draw_series(bars).map_err(e)?;
                chart
                    .draw_series(dots.into_iter().map(|p| Circle::new(p, dot, c.filled())))
                    .map_err(e)?
                    .label(label.as_str())
                    .legend(move |(x, y)| Circle::new((x + key / 2, y), dot, c.filled()));
            }
        }
    }
    chart
        .configure_series_labels()
        .label_font(label_font)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.stroke_width(pxu(0.8)))
        .margin(px(8.0))
        .legend_area_size(px(22.0))
        .position(legend_corner(fig, ext))
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// The SVG's labels with true subscripts: the component letters after Σ and σ.
fn svg_subscripts(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len() + 256);
    let mut chars = svg.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        out.push(c);
        if c != 'Σ' && c != 'σ' {
            continue;
        }
        let rest = &svg[i + c.len_utf8()..];
        let n = rest
            .chars()
            .take_while(|ch| matches!(ch, 'x' | 'z' | '1' | '3'))
            .count();
        if (1..=2).contains(&n) {
            out.push_str("<tspan baseline-shift=\"sub\" font-size=\"75%\">");
            out.push_str(&rest[..n]);
            out.push_str("</tspan>");
            for _ in 0..n {
                chars.next();
            }
        }
    }
    out
}

/// Writes `stem.svg` and `stem.png`; returns their paths. Each file is drawn under a
/// temporary name and renamed, so a figure on disk is always complete.
pub fn write_figure(fig: &Figure, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
    register_font();
    if fig.extent().is_none() {
        return Err(PlotError::Empty {
            title: fig.title.clone(),
        });
    }
    // Appended, not `with_extension`: a stem may hold dots (a row named `R@0.29`).
    let with = |ext: &str| {
        let mut s = stem.as_os_str().to_os_string();
        s.push(".");
        s.push(ext);
        PathBuf::from(s)
    };
    let svg = with("svg");
    let png = with("png");
    let err = |p: &Path, message: String| PlotError::Draw {
        path: p.display().to_string(),
        message,
    };
    let tmp_svg = with("svg.tmp");
    {
        let root = SVGBackend::new(&tmp_svg, (WIDTH, HEIGHT)).into_drawing_area();
        draw(fig, &root, 1.0).map_err(|m| err(&svg, m))?;
    }
    let text = std::fs::read_to_string(&tmp_svg).map_err(|e| err(&svg, e.to_string()))?;
    std::fs::write(&tmp_svg, svg_subscripts(&text)).map_err(|e| err(&svg, e.to_string()))?;
    // The PNG encoder picks the format from the extension: draw to a hidden .png name.
    let tmp_png = stem.with_file_name(format!(
        ".{}.tmp.png",
        stem.file_name()
            .map_or("figure".into(), |n| n.to_string_lossy())
    ));
    {
        let size = (
            (f64::from(WIDTH) * PNG_SCALE) as u32,
            (f64::from(HEIGHT) * PNG_SCALE) as u32,
        );
        let root = BitMapBackend::new(&tmp_png, size).into_drawing_area();
        draw(fig, &root, PNG_SCALE).map_err(|m| err(&png, m))?;
    }
    for (tmp, out) in [(&tmp_svg, &svg), (&tmp_png, &png)] {
        std::fs::rename(tmp, out).map_err(|e| err(out, e.to_string()))?;
    }
    Ok([svg, png])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Figure {
        let bins: Vec<(f64, f64, f64)> = (0..20)
            .map(|k| {
                let (a, b) = (k as f64 * 0.1, (k + 1) as f64 * 0.1);
                (a, b, (-(a + b) / 2.0).exp())
            })
            .collect();
        Figure {
            title: "test".into(),
            x_label: "S_zz (J/m)".into(),
            y_label: "density (m/J)".into(),
            log_x: false,
            log_y: true,
            flip_y: false,
            layers: vec![
                Layer::Bars {
                    bins,
                    label: "sample".into(),
                },
                Layer::Line {
                    points: (0..50)
                        .map(|k| (k as f64 * 0.04, (-(k as f64) * 0.04).exp()))
                        .collect(),
                    label: "exponential".into(),
                },
            ],
        }
    }

    #[test]
    fn writes_a_complete_svg_and_png() {
        let dir = std::env::temp_dir().join(format!("geo-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for log_y in [false, true] {
            let fig = Figure { log_y, ..sample() };
            let [svg, png] = write_figure(&fig, &dir.join(format!("f{log_y}"))).unwrap();
            let text = std::fs::read_to_string(&svg).unwrap();
            assert!(text.contains("<svg") && text.contains("exponential") && text.contains("S_zz"));
            let bytes = std::fs::read(&png).unwrap();
            assert_eq!(&bytes[1..4], b"PNG");
            assert!(bytes.len() > 5000, "a drawn PNG: {} bytes", bytes.len());
        }
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_empty_figure_is_an_error() {
        let fig = Figure {
            layers: vec![],
            ..sample()
        };
        assert!(write_figure(&fig, Path::new("/nonexistent/x")).is_err());
    }
}

#[cfg(test)]
mod axis_tests {
    use super::*;

    /// A log axis is labelled at decades (10⁻¹, 1, 10¹, 10²), never at 10^1.6 = 39.811,
    /// with minor ticks between; an axis inside one decade labels 2 and 5 times it too.
    #[test]
    fn log_ticks_fall_on_decades() {
        let t = log_ticks(-1.2, 2.3);
        let labels: Vec<&str> = t
            .iter()
            .filter(|x| !x.1.is_empty())
            .map(|x| x.1.as_str())
            .collect();
        assert_eq!(labels, ["10⁻¹", "1", "10¹", "10²"]);
        assert!(t.iter().filter(|x| !x.2).count() > 20, "minor ticks");
        let narrow: Vec<String> = log_ticks(1.1, 1.9)
            .into_iter()
            .filter(|x| !x.1.is_empty())
            .map(|x| x.1)
            .collect();
        assert_eq!(narrow, ["20", "50"]);
    }

    #[test]
    fn svg_labels_get_true_subscripts() {
        let s = svg_subscripts("<text>Σzz / σxx and Σ alone, K₀</text>");
        assert_eq!(
            s,
            "<text>Σ<tspan baseline-shift=\"sub\" font-size=\"75%\">zz</tspan> / \
             σ<tspan baseline-shift=\"sub\" font-size=\"75%\">xx</tspan> and Σ alone, K₀</text>"
        );
    }

    /// The legend goes where there are no data: points filling the upper right push it to
    /// the lower left's empty corner.
    #[test]
    fn the_legend_avoids_the_data() {
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|k| {
                let x = 0.5 + 0.5 * (k as f64 / 50.0);
                (x, x)
            })
            .chain([(0.0, 1.0), (1.0, 0.0)])
            .collect();
        let fig = Figure {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            log_x: false,
            log_y: false,
            flip_y: false,
            layers: vec![Layer::Points {
                points: pts,
                label: "a".into(),
            }],
        };
        let ext = fig.extent().unwrap();
        assert!(matches!(
            legend_corner(&fig, ext),
            SeriesLabelPosition::LowerLeft | SeriesLabelPosition::UpperLeft
        ));
    }
}
