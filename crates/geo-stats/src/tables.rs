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
    let mut edges: Vec<f64> = (0..=bins).map(|k| lo + k as f64 * w).collect();
    // The last edge is the maximum itself, not lo + bins w rounded below it.
    edges[bins] = edges[bins].max(hi);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::Family;

    fn exp_sample(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| -(1.0 - (i as f64 + 0.5) / n as f64).ln())
            .collect()
    }

    #[test]
    fn histograms_integrate_to_one_and_follow_the_model() {
        let x = exp_sample(20_000);
        let m = Model {
            family: Family::Exponential,
            a: 1.0,
            b: 0.0,
        };
        for df in [
            pdf_table(&x, 40, &m).unwrap(),
            log_histogram(&x, 5, &m).unwrap(),
        ] {
            let lo = df.column("bin_lo").unwrap().f64().unwrap().clone();
            let hi = df.column("bin_hi").unwrap().f64().unwrap().clone();
            let d = df.column("density").unwrap().f64().unwrap().clone();
            let md = df.column("model_density").unwrap().f64().unwrap().clone();
            let count: f64 = df.column("count").unwrap().f64().unwrap().sum().unwrap();
            assert_eq!(count, 20_000.0);
            let mut integral = 0.0;
            for k in 0..df.height() {
                let w = hi.get(k).unwrap() - lo.get(k).unwrap();
                let dk = d.get(k).unwrap();
                integral += dk * w;
                // Where bins hold many values the histogram follows the density.
                if dk * w * 20_000.0 > 500.0 {
                    let rel = (dk / md.get(k).unwrap() - 1.0).abs();
                    assert!(rel < 0.1, "bin {k}: {dk} vs {}", md.get(k).unwrap());
                }
            }
            assert!((integral - 1.0).abs() < 1e-9, "{integral}");
        }
    }

    #[test]
    fn qq_of_a_model_sample_is_the_diagonal() {
        let x = exp_sample(1000);
        let m = Model {
            family: Family::Exponential,
            a: 1.0,
            b: 0.0,
        };
        let q = qq_table(&x, &m).unwrap();
        let s = q.column("sample").unwrap().f64().unwrap().clone();
        let t = q.column("model").unwrap().f64().unwrap().clone();
        for k in 0..q.height() {
            assert!((s.get(k).unwrap() - t.get(k).unwrap()).abs() < 1e-9);
        }
    }
}
