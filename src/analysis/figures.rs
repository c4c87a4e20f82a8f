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

use geo_plot::{Figure, Layer, sym, write_figure};
use geo_stats::fit::{Family, Model};
use geo_stats::tables::{pdf_table, qq_table};
use polars::prelude::DataFrame;

use geo_core::ControlPointSpec;
use geo_stats::compare::Row;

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
    let label = format!("{} (J/m)", sym::extensive(comp));
    let fitted = format!("exponential, mean {:.3e} J/m", model.a);
    let mut files = Vec::new();
    for log in [false, true] {
        let fig = Figure {
            title: format!("{point}: {} of {n} experiments", sym::extensive(comp)),
            x_label: label.clone(),
            y_label: "probability density (m/J)".into(),
            log_x: false,
            log_y: log,
            flip_y: false,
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
        title: format!(
            "{point}: Q-Q of {} against the exponential",
            sym::extensive(comp)
        ),
        x_label: format!("exponential quantile of {} (J/m)", sym::extensive(comp)),
        y_label: format!("sample quantile of {} (J/m)", sym::extensive(comp)),
        log_x: false,
        log_y: false,
        flip_y: false,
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
    if k.len() < 2 {
        // No law to fit to fewer than two ratios (a point of a few experiments whose cell
        // carried no vertical stress): no figure, rather than no report.
        return Ok(Vec::new());
    }
    let model = Model::fit(Family::K0Ratio, &k).map_err(ReportError::Stats)?;
    // The ratio has no mean and a tail that spans decades (eq. 9): a log axis, with the
    // density per decade, g(K) = f(K) K ln 10, so that equal areas are equal probabilities.
    let mut sorted = k.clone();
    sorted.sort_by(f64::total_cmp);
    let q =
        |p: f64| sorted[((p * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)];
    let (lo, hi) = (q(0.005).log10(), q(0.995).log10());
    let nb = ((k.len() as f64).sqrt() as usize).clamp(5, 40);
    let w = (hi - lo).max(1e-9) / nb as f64;
    let mut counts = vec![0usize; nb];
    for v in &k {
        let u = v.log10();
        if (lo..=hi).contains(&u) {
            counts[(((u - lo) / w) as usize).min(nb - 1)] += 1;
        }
    }
    let n = k.len() as f64;
    let bars: Vec<(f64, f64, f64)> = counts
        .iter()
        .enumerate()
        .map(|(j, &c)| {
            let a = lo + j as f64 * w;
            (10f64.powf(a), 10f64.powf(a + w), c as f64 / (n * w))
        })
        .collect();
    let per_decade = |x: f64| model.ln_pdf(x).exp() * x * std::f64::consts::LN_10;
    let line: Vec<(f64, f64)> = (0..=200)
        .map(|j| {
            let x = 10f64.powf(lo + (hi - lo) * j as f64 / 200.0);
            (x, per_decade(x))
        })
        .filter(|(_, y)| y.is_finite())
        .collect();
    let fig = Figure {
        title: format!(
            "{point}: {} = Σxx / Σzz of {} experiments",
            sym::K0,
            k.len()
        ),
        x_label: format!("{} = Σxx / Σzz (-)", sym::K0),
        y_label: "probability density per decade (-)".into(),
        log_x: true,
        log_y: false,
        flip_y: false,
        layers: vec![
            Layer::Bars {
                bins: bars,
                label: "ensemble".into(),
            },
            Layer::Line {
                points: line,
                label: format!("eq. 9, median {:.3}", model.a),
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
            "{}: correlation of σzz along a row at depth {} m",
            c.point, c.depth
        ),
        x_label: "horizontal separation (m)".into(),
        y_label: format!("correlation coefficient {} (-)", sym::RHO),
        log_x: false,
        log_y: false,
        flip_y: false,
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
    only: Option<&[String]>,
    out: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    for ((name, xx), (_, zz)) in by_point(samples, key, "sxx")?
        .into_iter()
        .zip(by_point(samples, key, "szz")?)
        .filter(|((name, _), _)| only.is_none_or(|o| o.contains(name)))
    {
        files.extend(stress_figures(&name, "szz", &zz, out)?);
        files.extend(stress_figures(&name, "sxx", &xx, out)?);
        files.extend(k0_figure(&name, &xx, &zz, out)?);
    }
    Ok(files)
}

/// One row of a field figure: its depth (m), name, and (x, ratio, lo, hi) per point.
type RowSeries = (f64, String, Vec<(f64, f64, f64, f64)>);

/// Under a footing, the field along each row of points: the measured mean of each point's
/// extensive stress over the theory's (gravity plus Flamant's strip load at each
/// experiment's measured load and base, `geo_stats::compare`) against x, one series per row
/// depth, with the measured mean's experiment-level 95 % interval over the same theory mean.
/// `FIELD_szz` and `FIELD_sxx`, one pair per point set.
pub fn field_figures(
    rows: &[Row],
    points: &[ControlPointSpec],
    out: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut sets: Vec<&str> = points
        .iter()
        .filter(|p| p.set != p.name)
        .map(|p| p.set.as_str())
        .collect();
    sets.dedup();
    let mut files = Vec::new();
    for set in sets {
        for comp in ["szz", "sxx"] {
            let mut series: Vec<RowSeries> = Vec::new();
            for p in points.iter().filter(|p| p.set == set) {
                let Some(r) = rows
                    .iter()
                    .find(|r| r.point == p.name && r.component == comp)
                else {
                    continue;
                };
                let e = r.expected_mean;
                let v = (p.x, r.sample_mean / e, r.sample_lo / e, r.sample_hi / e);
                match series.iter_mut().find(|s| s.1 == p.row) {
                    Some(s) => s.2.push(v),
                    None => series.push((p.depth, p.row.clone(), vec![v])),
                }
            }
            if series.is_empty() {
                continue;
            }
            series.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut layers: Vec<Layer> = series
                .into_iter()
                .map(|(depth, _, points)| Layer::ErrorBars {
                    points,
                    label: format!("depth {:.3} m below H0", depth),
                })
                .collect();
            let xs: Vec<f64> = points
                .iter()
                .filter(|p| p.set == set)
                .map(|p| p.x)
                .collect();
            let (lo, hi) = xs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            layers.push(Layer::Line {
                points: vec![(lo, 1.0), (hi, 1.0)],
                label: "theory".into(),
            });
            let c = if comp == "szz" { "zz" } else { "xx" };
            let fig = Figure {
                title: format!(
                    "{set}: mean {} over gravity + Flamant, along rows (95 % over experiments)",
                    sym::extensive(c)
                ),
                x_label: "x from the footing centre (m)".into(),
                y_label: format!("measured / theory mean {} (-)", sym::extensive(c)),
                log_x: false,
                log_y: false,
                flip_y: false,
                layers,
            };
            files.extend(write_figure(&fig, &out.join(format!("{set}_{comp}")))?);
        }
    }
    Ok(files)
}

/// `profile`: the depth profile a geotechnical reader asks for first: σzz and σxx of the
/// horizontal slabs (`profile.parquet`) against the continuum's γz and K₀γz, with γ and K₀
/// the ensemble's own (the summary's regression and slab K₀, averaged), depth downwards.
/// Over several experiments each point is the mean of its depth bin with its 95 % interval
/// over experiments (cluster-robust t); one experiment's slabs are drawn as they are.
pub fn profile_figure(
    profile: &DataFrame,
    summary: &DataFrame,
    title: &str,
    stem: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let (depth, sxx, szz) = (
        column(profile, "depth")?,
        column(profile, "sxx")?,
        column(profile, "szz")?,
    );
    let (z_lo, z_hi) = (column(profile, "z_lo")?, column(profile, "z_hi")?);
    let ids: Vec<u64> = column(profile, "experiment")?
        .into_iter()
        .map(|v| v as u64)
        .collect();
    let mean = |v: Vec<f64>| {
        let f: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
        (!f.is_empty()).then(|| f.iter().sum::<f64>() / f.len() as f64)
    };
    let (Some(gamma), Some(k0)) = (
        mean(column(summary, "gamma")?),
        mean(column(summary, "k0")?),
    ) else {
        return Ok(Vec::new());
    };
    let mut thick: Vec<f64> = z_hi.iter().zip(&z_lo).map(|(h, l)| h - l).collect();
    thick.sort_by(f64::total_cmp);
    let Some(&h) = thick.get(thick.len() / 2).filter(|h| **h > 0.0) else {
        return Ok(Vec::new());
    };
    // Depth bins one slab thick: experiments' slabs sit at slightly different depths.
    let mut bins: std::collections::BTreeMap<i64, Vec<usize>> = Default::default();
    for (k, d) in depth.iter().enumerate() {
        if d.is_finite() && *d >= 0.0 {
            bins.entry((d / h).round() as i64).or_default().push(k);
        }
    }
    let kpa = 1e-3;
    let layer = |v: &[f64]| -> Vec<(f64, f64, f64, f64)> {
        bins.values()
            .filter_map(|rows| {
                let vals: Vec<f64> = rows.iter().map(|&r| v[r]).collect();
                let exps: Vec<u64> = rows.iter().map(|&r| ids[r]).collect();
                let z = rows.iter().map(|&r| depth[r]).sum::<f64>() / rows.len() as f64;
                let est = geo_stats::cluster::Clustered::new(&vals, &exps).mean_interval(0.95);
                est.value
                    .is_finite()
                    .then_some((kpa * est.value, z, kpa * est.lo, kpa * est.hi))
            })
            .collect()
    };
    let deepest = depth
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max);
    let line = |f: f64| vec![(0.0, 0.0), (kpa * f * deepest, deepest)];
    let experiments = {
        let mut e = ids.clone();
        e.sort_unstable();
        e.dedup();
        e.len()
    };
    let fig = Figure {
        title: if experiments == 1 {
            format!("{title}: depth profile")
        } else {
            format!("{title}: depth profile, mean of {experiments} experiments")
        },
        x_label: "stress (kPa)".into(),
        y_label: "depth below the surface (m)".into(),
        log_x: false,
        log_y: false,
        flip_y: true,
        layers: vec![
            Layer::ErrorBarsX {
                points: layer(&szz),
                label: if experiments == 1 {
                    format!("{}, horizontal slabs", sym::stress("zz"))
                } else {
                    format!("{}, slabs (95 % over experiments)", sym::stress("zz"))
                },
            },
            Layer::ErrorBarsX {
                points: layer(&sxx),
                label: format!("{}, slabs", sym::stress("xx")),
            },
            Layer::Line {
                points: line(gamma),
                label: format!("{}z, {} = {:.0} N/m³", sym::GAMMA, sym::GAMMA, gamma),
            },
            Layer::Line {
                points: line(k0 * gamma),
                label: format!("{}{}z, {} = {:.3}", sym::K0, sym::GAMMA, sym::K0, k0),
            },
        ],
    };
    Ok(write_figure(&fig, stem)?.to_vec())
}
