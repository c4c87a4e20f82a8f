//! Tables for plots, as polars DataFrames: empirical PDF, log-binned histogram, Q-Q.

use polars::prelude::*;

use crate::StatsError;
use crate::fit::Model;

fn frame(cols: Vec<Column>, height: usize) -> Result<DataFrame, StatsError> {
    DataFrame::new(height, cols).map_err(|e| StatsError::Sample {
        what: "table",
        message: e.to_string(),
    })
}

fn col(name: &str, v: Vec<f64>) -> Column {
    Column::from(Series::new(name.into(), v))
}

/// Histogram density with `bins` equal bins over [min, max]: columns bin_lo, bin_hi, center,
/// count, density (counts / (n width)) and the model's density at the centre.
pub fn pdf_table(x: &[f64], bins: usize, model: &Model) -> Result<DataFrame, StatsError> {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let bins = bins.max(1);
    let w = if hi > lo {
        (hi - lo) / bins as f64
    } else {
        1.0
    };
    let edges: Vec<f64> = (0..=bins).map(|k| lo + k as f64 * w).collect();
    histogram(x, &edges, model)
}

/// Histogram with logarithmic bins, `per_decade` per decade, over the positive values.
pub fn log_histogram(x: &[f64], per_decade: usize, model: &Model) -> Result<DataFrame, StatsError> {
    let pos: Vec<f64> = x.iter().copied().filter(|v| *v > 0.0).collect();
    let (lo, hi) = pos
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    if pos.is_empty() {
        return histogram(&pos, &[0.0, 1.0], model);
    }
    let (l0, l1) = (
        lo.log10().floor(),
        hi.log10().ceil().max(lo.log10().floor() + 1.0),
    );
    let n = ((l1 - l0) * per_decade.max(1) as f64).round() as usize;
    let edges: Vec<f64> = (0..=n)
        .map(|k| 10f64.powf(l0 + (l1 - l0) * k as f64 / n as f64))
        .collect();
    histogram(&pos, &edges, model)
}

fn histogram(x: &[f64], edges: &[f64], model: &Model) -> Result<DataFrame, StatsError> {
    let nb = edges.len() - 1;
    let mut counts = vec![0f64; nb];
    for v in x {
        let k = edges.partition_point(|e| e <= v);
        let k = k.saturating_sub(1).min(nb - 1);
        if *v >= edges[0] && *v <= edges[nb] {
            counts[k] += 1.0;
        }
    }
    let n = x.len().max(1) as f64;
    let lo: Vec<f64> = edges[..nb].to_vec();
    let hi: Vec<f64> = edges[1..].to_vec();
    let center: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (a + b)).collect();
    let density: Vec<f64> = counts
        .iter()
        .zip(lo.iter().zip(&hi))
        .map(|(c, (a, b))| c / (n * (b - a)))
        .collect();
    let model_density: Vec<f64> = center.iter().map(|c| model.ln_pdf(*c).exp()).collect();
    frame(
        vec![
            col("bin_lo", lo),
            col("bin_hi", hi),
            col("center", center),
            col("count", counts),
            col("density", density),
            col("model_density", model_density),
        ],
        nb,
    )
}

/// Q-Q table: plotting positions p = (i - 0.5) / n, sample and model quantiles.
pub fn qq_table(x: &[f64], model: &Model) -> Result<DataFrame, StatsError> {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let p: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
    let q: Vec<f64> = p.iter().map(|p| model.quantile(*p)).collect();
    frame(vec![col("p", p), col("sample", v), col("model", q)], n)
}
