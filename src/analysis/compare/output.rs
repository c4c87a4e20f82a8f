//! The comparison written out: `compare.parquet`, `compare_tests.parquet`, the markdown
//! tables of `compare.md`, and the overlaid PDF and CDF figures.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use geo_stats::cluster::{DISTRIBUTION, Estimate};
use polars::prelude::*;

use super::{Comparison, PACKING, StatRow, TestRow};
use crate::analysis::AnalysisError;

/// `compare.parquet`: one row per ensemble, row and statistic.
pub fn stats_frame(c: &Comparison) -> Result<DataFrame, AnalysisError> {
    let s = &c.stats;
    let f = |name: &str, g: &dyn Fn(&StatRow) -> f64| {
        Column::from(Series::new(
            name.into(),
            s.iter().map(g).collect::<Vec<f64>>(),
        ))
    };
    let t = |name: &str, g: &dyn Fn(&StatRow) -> &str| {
        Column::from(Series::new(
            name.into(),
            s.iter().map(g).collect::<Vec<&str>>(),
        ))
    };
    let u = |name: &str, g: &dyn Fn(&StatRow) -> u64| {
        Column::from(Series::new(
            name.into(),
            s.iter().map(g).collect::<Vec<u64>>(),
        ))
    };
    let cols = vec![
        t("ensemble", &|r| &r.ensemble),
        t("row", &|r| &r.row),
        f("depth", &|r| r.depth),
        t("statistic", &|r| &r.statistic),
        f("value", &|r| r.estimate.value),
        f("lo", &|r| r.estimate.lo),
        f("hi", &|r| r.estimate.hi),
        f("difference", &|r| r.difference.value),
        f("difference_lo", &|r| r.difference.lo),
        f("difference_hi", &|r| r.difference.hi),
        u("experiments", &|r| r.experiments as u64),
        u("samples", &|r| r.samples as u64),
        f("effective_size", &|r| r.effective_size),
    ];
    DataFrame::new(s.len(), cols).map_err(|e| AnalysisError::Table(e.to_string()))
}

/// `compare_tests.parquet`: one row per ensemble, row and component.
pub fn tests_frame(c: &Comparison) -> Result<DataFrame, AnalysisError> {
    let s = &c.tests;
    let f = |name: &str, g: &dyn Fn(&TestRow) -> f64| {
        Column::from(Series::new(
            name.into(),
            s.iter().map(g).collect::<Vec<f64>>(),
        ))
    };
    let t = |name: &str, g: &dyn Fn(&TestRow) -> &str| {
        Column::from(Series::new(
            name.into(),
            s.iter().map(g).collect::<Vec<&str>>(),
        ))
    };
    let cols = vec![
        t("ensemble", &|r| &r.ensemble),
        t("reference", &|r| &r.reference),
        t("row", &|r| &r.row),
        t("component", &|r| &r.component),
        f("ks", &|r| r.ks),
        f("p_value", &|r| r.p_value),
        f("ks_shape", &|r| r.ks_shape),
        f("p_value_shape", &|r| r.p_value_shape),
        Column::from(Series::new(
            "permutations".into(),
            s.iter()
                .map(|r| r.permutations as u64)
                .collect::<Vec<u64>>(),
        )),
    ];
    DataFrame::new(s.len(), cols).map_err(|e| AnalysisError::Table(e.to_string()))
}

/// A number with its interval, to 3 significant digits.
fn est(e: &Estimate) -> String {
    if !e.value.is_finite() {
        return "-".into();
    }
    format!("{} [{}, {}]", g3(e.value), g3(e.lo), g3(e.hi))
}

fn g3(v: f64) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.2e}")
    } else {
        let digits = if a == 0.0 {
            3
        } else {
            (2 - a.log10().floor() as i32).max(0) as usize
        };
        format!("{v:.digits$}")
    }
}

/// The markdown tables: packing, then per statistic a table of rows x ensembles (value
/// [interval], and the difference from the reference), then the permutation tests.
pub fn markdown(c: &Comparison) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Reference: **{}**. Every interval is 95 % over experiments (cluster-robust t for \
         means, experiment-level BCa bootstrap otherwise; percentile bootstrap for \
         differences other than of means); a difference is the ensemble's minus the \
         reference's. G: experiments, n: samples, n_eff: effective sample size.\n",
        c.reference
    );
    for (l, (dir, inv)) in c.labels.iter().zip(&c.folders) {
        let _ = write!(s, "- **{l}** (`{}`): {}", dir.display(), inv.markdown());
    }
    s.push('\n');
    let cell = |ens: &str, row: &str, stat: &str| {
        c.stats
            .iter()
            .find(|r| r.ensemble == ens && r.row == row && r.statistic == stat)
    };
    let header = |s: &mut String, first: &str| {
        let _ = write!(s, "| {first} |");
        for l in &c.labels {
            let _ = write!(s, " {l} |");
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "|---|{}", "---|".repeat(c.labels.len()));
    };
    let _ = writeln!(s, "## Packing (one value per experiment)\n");
    header(&mut s, "statistic");
    for stat in PACKING {
        let _ = write!(s, "| {stat} |");
        for l in &c.labels {
            let txt = cell(l, "", stat).map_or("-".to_string(), |r| {
                let d = if r.difference.value.is_finite() {
                    format!("<br>diff {}", est(&r.difference))
                } else {
                    String::new()
                };
                format!("{} (G = {}){d}", est(&r.estimate), r.experiments)
            });
            let _ = write!(s, " {txt} |");
        }
        let _ = writeln!(s);
    }
    let mut names: Vec<String> = vec!["szz_over_gamma_z".into(), "k0_slab".into()];
    for comp in ["szz", "sxx"] {
        names.extend(DISTRIBUTION.iter().map(|n| format!("{comp}_{n}")));
    }
    for stat in &names {
        let _ = writeln!(s, "\n## {stat}\n");
        header(&mut s, "row (depth m)");
        for (row, depth) in &c.rows {
            let _ = write!(s, "| {row} ({depth}) |");
            for l in &c.labels {
                let txt = cell(l, row, stat).map_or("-".to_string(), |r| {
                    let d = if r.difference.value.is_finite() {
                        format!("<br>diff {}", est(&r.difference))
                    } else {
                        String::new()
                    };
                    format!(
                        "{} (G {}, n {}, n_eff {:.0}){d}",
                        est(&r.estimate),
                        r.experiments,
                        r.samples,
                        r.effective_size
                    )
                });
                let _ = write!(s, " {txt} |");
            }
            let _ = writeln!(s);
        }
    }
    let _ = writeln!(
        s,
        "\n## Permutation tests of the whole distribution against {}\n\nWhole experiments \
         shuffled between the two ensembles; KS = sup |F - F_ref| of the samples, shape = \
         the same of the samples over their own ensemble's mean.\n\n| ensemble | row | \
         component | KS | p | KS shape | p shape |\n|---|---|---|---|---|---|---|",
        c.reference
    );
    for t in &c.tests {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3} | {:.4} | {:.3} | {:.4} |",
            t.ensemble, t.row, t.component, t.ks, t.p_value, t.ks_shape, t.p_value_shape
        );
    }
    s
}

/// Overlaid PDF (log density) and survival function P(S / mean > s) (log axis: the CDF
/// seen from its tail) per row and component, one curve per ensemble, with the exponential
/// (eq. 2) for reference.
pub fn figures(c: &Comparison, out: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    use geo_plot::{Figure, Layer, write_figure};
    let mut files = Vec::new();
    for (r, (row, depth)) in c.rows.iter().enumerate() {
        for (k, comp) in ["zz", "xx"].iter().enumerate() {
            let (mut pdf, mut cdf) = (Vec::new(), Vec::new());
            let hi = 6.0;
            let nb = 30;
            for (i, label) in c.labels.iter().enumerate() {
                let x = &c.scaled[r][i][k];
                if x.is_empty() {
                    continue;
                }
                let n = x.len() as f64;
                let w = hi / nb as f64;
                let mut counts = vec![0usize; nb];
                for v in x {
                    if *v >= 0.0 && *v < hi {
                        counts[(*v / w) as usize] += 1;
                    }
                }
                pdf.push(Layer::Line {
                    points: counts
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| **c > 0)
                        .map(|(b, c)| ((b as f64 + 0.5) * w, *c as f64 / (n * w)))
                        .collect(),
                    label: format!("{label} ({} samples)", x.len()),
                });
                let mut v = x.clone();
                v.sort_by(f64::total_cmp);
                // The survival function P(S > s): the tail an engineer reads, on a log axis.
                cdf.push(Layer::Line {
                    points: v
                        .iter()
                        .enumerate()
                        .filter(|(_, s)| **s <= hi)
                        .map(|(j, s)| (*s, (n - (j + 1) as f64) / n))
                        .collect(),
                    label: label.clone(),
                });
            }
            let expo = |f: &dyn Fn(f64) -> f64| {
                (0..=120)
                    .map(|j| {
                        let x = hi * j as f64 / 120.0;
                        (x, f(x))
                    })
                    .collect::<Vec<_>>()
            };
            pdf.push(Layer::Line {
                points: expo(&|x: f64| (-x).exp()),
                label: "exponential (eq. 2)".into(),
            });
            cdf.push(Layer::Line {
                points: expo(&|x: f64| (-x).exp()),
                label: "exponential (eq. 2)".into(),
            });
            let stem = format!("{}_s{comp}", row.replace('@', "_"));
            let s = geo_plot::sym::extensive(comp);
            let fig = Figure {
                title: format!("{s} / mean, row {row} (depth {depth} m)"),
                x_label: format!("{s} / mean {s} (-)"),
                y_label: "probability density (-)".into(),
                log_x: false,
                log_y: true,
                flip_y: false,
                layers: pdf,
            };
            files.extend(write_figure(&fig, &out.join(format!("{stem}_pdf")))?);
            let fig = Figure {
                title: format!("P({s} / mean > r), row {row} (depth {depth} m)"),
                x_label: format!("r = {s} / mean {s} (-)"),
                y_label: format!("P({s} / mean > r) (-)"),
                log_x: false,
                log_y: true,
                flip_y: false,
                layers: cdf,
            };
            files.extend(write_figure(&fig, &out.join(format!("{stem}_tail")))?);
        }
    }
    Ok(files)
}
