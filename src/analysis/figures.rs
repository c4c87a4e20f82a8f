//! The study's figures for an ensemble report (`mesogeo analyze`), per control point:
//! - `POINT_szz_pdf` / `POINT_sxx_pdf`: histogram density of the extensive stress against the
//!   fitted exponential PDF (eq. 2), linear axes; `..._pdf_log`: the same on a log density
//!   axis, where an exponential is a straight line (the study's Figs. 2 and 4);
//! - `POINT_szz_qq` / `POINT_sxx_qq`: sample quantiles against the exponential's;
//! - `POINT_k0`: the ratio S_xx / S_zz of each sample against eq. 9's density
//!   mu / (mu + K)^2, with mu fitted (it is the median: docs/conventions.md).
//!
//! Histograms and Q-Q points come from `geo_stats::tables`, fits from `geo_stats::fit`:
//! this module only turns them into `geo_plot::Figure`s.

use std::path::{Path, PathBuf};

use geo_plot::{Figure, Layer, write_figure};
use geo_stats::fit::{Family, Model};
use geo_stats::tables::{pdf_table, qq_table};
use polars::prelude::DataFrame;

use super::correlation::RowCorrelation;
use super::samples::{ReportError, by_point};

/// Column `name` of an in-memory table (`table` names it in the error).
fn column(df: &DataFrame, name: &str) -> Result<Vec<f64>, ReportError> {
    Ok(geo_io::column_f64(df, name, Path::new("table"))?)
}

/// The histogram table's bars (lo, hi, density).
fn bins(df: &DataFrame) -> Result<Vec<(f64, f64, f64)>, ReportError> {
    let (lo, hi, d) = (
        column(df, "bin_lo")?,
        column(df, "bin_hi")?,
        column(df, "density")?,
    );
    Ok(lo
        .iter()
        .zip(&hi)
        .zip(&d)
        .map(|((a, b), h)| (*a, *b, *h))
        .collect())
}

/// A smooth model curve over [0, hi].
fn curve(model: &Model, hi: f64) -> Vec<(f64, f64)> {
    (0..=200)
        .map(|k| {
            let x = hi * k as f64 / 200.0;
            (x, model.ln_pdf(x).exp())
        })
        .filter(|(_, y)| y.is_finite())
        .collect()
}

fn stress_figures(
    point: &str,
    comp: &str,
    x: &[f64],
    out: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let pos: Vec<f64> = x.iter().map(|v| v.max(0.0)).collect();
    let model = Model::fit(Family::Exponential, &pos).map_err(ReportError::Stats)?;
    let n = pos.len();
    let nbins = ((n as f64).sqrt().round() as usize).clamp(5, 40);
    let table = pdf_table(&pos, nbins, &model).map_err(ReportError::Stats)?;
    let bars = bins(&table)?;
    let hi = bars.last().map_or(1.0, |b| b.1);
    let label = format!("S_{} (J/m)", &comp[1..]);
    let fitted = format!("exponential, mean {:.3e} J/m", model.a);
    let mut files = Vec::new();
    for log in [false, true] {
        let fig = Figure {
            title: format!("{point}: S_{} of {n} experiments", &comp[1..]),
            x_label: label.clone(),
            y_label: "probability density (m/J)".into(),
            log_x: false,
            log_y: log,
            layers: vec![
                Layer::Bars {
                    bins: bars.clone(),
                    label: "ensemble".into(),
                },
                Layer::Line {
                    points: curve(&model, hi),
                    label: fitted.clone(),
                },
            ],
        };
        let stem = if log { "pdf_log" } else { "pdf" };
        files.extend(write_figure(
            &fig,
            &out.join(format!("{point}_{comp}_{stem}")),
        )?);
    }
    let qq = qq_table(&pos, &model).map_err(ReportError::Stats)?;
    let (s, m) = (column(&qq, "sample")?, column(&qq, "model")?);
    let top = s.iter().chain(&m).copied().fold(0.0, f64::max);
    let fig = Figure {
        title: format!("{point}: Q-Q of S_{} against the exponential", &comp[1..]),
        x_label: format!("exponential quantile of S_{} (J/m)", &comp[1..]),
        y_label: format!("sample quantile of S_{} (J/m)", &comp[1..]),
        log_x: false,
        log_y: false,
        layers: vec![
            Layer::Points {
                points: m.iter().zip(&s).map(|(a, b)| (*a, *b)).collect(),
                label: "ensemble".into(),
            },
            Layer::Line {
                points: vec![(0.0, 0.0), (top, top)],
                label: "y = x".into(),
            },
        ],
    };
    files.extend(write_figure(&fig, &out.join(format!("{point}_{comp}_qq")))?);
    Ok(files)
}

fn k0_figure(
    point: &str,
    sxx: &[f64],
    szz: &[f64],
    out: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let k: Vec<f64> = sxx
        .iter()
        .zip(szz)
        .filter(|(a, b)| **a >= 0.0 && **b > 0.0)
        .map(|(a, b)| a / b)
        .collect();
    let model = Model::fit(Family::K0Ratio, &k).map_err(ReportError::Stats)?;
    // The law has a heavy tail (no mean): show up to its 95 % quantile.
    let cut = model.quantile(0.95);
    let shown: Vec<f64> = k.iter().copied().filter(|v| *v <= cut).collect();
    let table = pdf_table(
        &shown,
        ((shown.len() as f64).sqrt() as usize).clamp(5, 40),
        &model,
    )
    .map_err(ReportError::Stats)?;
    let mut bars = bins(&table)?;
    // Densities of the whole sample, not of the part shown.
    let f = shown.len() as f64 / k.len().max(1) as f64;
    for b in &mut bars {
        b.2 *= f;
    }
    let fig = Figure {
        title: format!("{point}: K0 = S_xx / S_zz of {} experiments", k.len()),
        x_label: "K0 = S_xx / S_zz (-)".into(),
        y_label: "probability density (-)".into(),
        log_x: false,
        log_y: false,
        layers: vec![
            Layer::Bars {
                bins: bars,
                label: "ensemble".into(),
            },
            Layer::Line {
                points: curve(&model, cut),
                label: format!("eq. 9, median mu = {:.3}", model.a),
            },
        ],
    };
    Ok(write_figure(&fig, &out.join(format!("{point}_k0")))?.to_vec())
}

/// `POINT_correlation`: rho of sigma_zz against the horizontal separation.
pub fn correlation_figure(c: &RowCorrelation, out: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let pts: Vec<(f64, f64)> = std::iter::once((0.0, 1.0))
        .chain(
            c.table
                .iter()
                .filter(|t| t.lag > 0.0 && t.rho.is_finite())
                .map(|t| (t.lag, t.rho)),
        )
        .collect();
    let fig = Figure {
        title: format!(
            "{}: correlation of sigma_zz along a row at depth {} m",
            c.point, c.depth
        ),
        x_label: "horizontal separation (m)".into(),
        y_label: "correlation coefficient rho (-)".into(),
        log_x: false,
        log_y: false,
        layers: vec![
            Layer::Line {
                points: pts.clone(),
                label: "ensemble, one-D bins".into(),
            },
            Layer::Line {
                points: vec![
                    (0.0, (-1.0f64).exp()),
                    (pts.last().map_or(1.0, |p| p.0), (-1.0f64).exp()),
                ],
                label: "1/e".into(),
            },
        ],
    };
    Ok(write_figure(&fig, &out.join(format!("{}_correlation", c.point)))?.to_vec())
}

/// Every figure of every control point in `samples` (the concatenated `samples.parquet`),
/// written into `out`; returns the files written.
pub fn report_figures(
    samples: &DataFrame,
    key: &str,
    out: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    for ((name, xx), (_, zz)) in by_point(samples, key, "sxx")?
        .into_iter()
        .zip(by_point(samples, key, "szz")?)
    {
        files.extend(stress_figures(&name, "szz", &zz, out)?);
        files.extend(stress_figures(&name, "sxx", &xx, out)?);
        files.extend(k0_figure(&name, &xx, &zz, out)?);
    }
    Ok(files)
}
