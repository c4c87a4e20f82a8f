//! Figures of an ensemble report, each written twice: `STEM.svg` and `STEM.png`.
//!
//! A [`Figure`] is plain data (layers of numbers with labels); drawing it is the only job of
//! this crate. Log axes are drawn in log10 space with ticks labelled as powers of ten, so
//! every figure uses one coordinate type. PNG text is rendered from DejaVu Sans, embedded
//! (`fonts/`, its licence beside it): no system font is needed.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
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
}

/// A 2D figure: title, axis labels with units, optional log axes, layers with a legend.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub layers: Vec<Layer>,
}

const WIDTH: u32 = 800;
const HEIGHT: u32 = 600;
const FONT: &str = "sans-serif";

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

fn power_label(v: &f64) -> String {
    let r = v.round();
    if r == 0.0 && v.abs() < 1e-9 {
        "1".into()
    } else if (v - r).abs() < 1e-9 {
        format!("1e{r:.0}")
    } else {
        format!("{:.3}", 10f64.powf(*v))
    }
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

fn draw<DB: DrawingBackend>(fig: &Figure, root: &DrawingArea<DB, Shift>) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let ((x0, x1), (y0, y1)) = fig.extent().ok_or("no finite data")?;
    let mut chart = ChartBuilder::on(root)
        .caption(&fig.title, (FONT, 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    let xf = if fig.log_x { power_label } else { number_label };
    let yf = if fig.log_y { power_label } else { number_label };
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(e)?;
    let bar = RGBColor(120, 160, 210);
    let colours = [
        RED,
        BLACK,
        RGBColor(0, 120, 0),
        MAGENTA,
        RGBColor(230, 140, 0),
        BLUE,
        RGBColor(0, 150, 150),
        RGBColor(120, 60, 0),
    ];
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
                        Rectangle::new([(x, y - 5), (x + 16, y + 5)], bar.filled())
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
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(e)?
                    .label(label.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 16, y)], c.stroke_width(2))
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
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                    .map_err(e)?
                    .label(label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 3, c.filled()));
            }
            Layer::ErrorBars { points, label } => {
                let c = colours[next % colours.len()];
                next += 1;
                let mut bars = Vec::new();
                let mut dots = Vec::new();
                for &(x, y, lo, hi) in points {
                    let (Some(x), Some(y)) = (fig.tx(x), fig.ty(y)) else {
                        continue;
                    };
                    dots.push((x, y));
                    if let (Some(lo), Some(hi)) = (fig.ty(lo), fig.ty(hi)) {
                        bars.push(PathElement::new([(x, lo), (x, hi)], c.stroke_width(1)));
                    }
                }
                chart.draw_series(bars).map_err(e)?;
                chart
                    .draw_series(dots.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                    .map_err(e)?
                    .label(label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 3, c.filled()));
            }
        }
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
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
        draw(fig, &root).map_err(|m| err(&svg, m))?;
    }
    // The PNG encoder picks the format from the extension: draw to a hidden .png name.
    let tmp_png = stem.with_file_name(format!(
        ".{}.tmp.png",
        stem.file_name()
            .map_or("figure".into(), |n| n.to_string_lossy())
    ));
    {
        let root = BitMapBackend::new(&tmp_png, (WIDTH, HEIGHT)).into_drawing_area();
        draw(fig, &root).map_err(|m| err(&png, m))?;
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
