//! K₀ at the control points, reported as it should be: the ratio Σxx / Σzz of two
//! (nearly independent, nearly exponential) stresses has no finite mean (eq. 9 of the
//! study: f(K) = c / (c + K)^2), so its sample mean estimates nothing. Three K₀ that do
//! exist are set side by side, each named: the slab K₀ (summed σxx over summed σzz of the
//! horizontal slabs, per packing), the median of the point ratio (eq. 9's c), and the ratio
//! of the point's sample means Σ̄xx / Σ̄zz, all with experiment-level intervals.

use std::fmt::Write as _;
use std::path::Path;

use geo_stats::cluster::{Clustered, Estimate, Resampling, bootstrap, ratio_of_means};
use polars::prelude::DataFrame;

use super::samples::ReportError;

/// The K₀ of one point (or pooled row).
#[derive(Debug, Clone)]
pub struct K0Row {
    pub point: String,
    /// Pairs with Σxx >= 0 and Σzz > 0, and the experiments they come from.
    pub pairs: usize,
    pub experiments: usize,
    pub median_ratio: Estimate,
    pub ratio_of_means: Estimate,
}

/// Per point: the median of the ratio (experiment-level bootstrap) and the ratio of means
/// (cluster-robust ratio estimator).
pub fn k0_rows(samples: &DataFrame, key: &str) -> Result<Vec<K0Row>, ReportError> {
    let file = Path::new("samples.parquet");
    let points = geo_io::column_str(samples, key, file)?;
    let sxx = geo_io::column_f64(samples, "sxx", file)?;
    let szz = geo_io::column_f64(samples, "szz", file)?;
    let ex = super::samples::experiment_ids(samples);
    let mut names = points.clone();
    names.sort();
    names.dedup();
    let mut out = Vec::new();
    for name in names {
        let idx: Vec<usize> = (0..points.len())
            .filter(|&k| points[k] == name && sxx[k] >= 0.0 && szz[k] > 0.0)
            .collect();
        let ratios: Vec<f64> = idx.iter().map(|&k| sxx[k] / szz[k]).collect();
        let e: Vec<u64> = idx.iter().map(|&k| ex[k]).collect();
        let c = Clustered::new(&ratios, &e);
        let median = |x: &[f64]| geo_stats::cluster::quantile(x, 0.5);
        let median_ratio = bootstrap(&c, &median, Resampling::default()).unwrap_or(Estimate {
            value: median(&ratios),
            lo: f64::NAN,
            hi: f64::NAN,
        });
        let x: Vec<f64> = idx.iter().map(|&k| sxx[k]).collect();
        let z: Vec<f64> = idx.iter().map(|&k| szz[k]).collect();
        out.push(K0Row {
            point: name,
            pairs: idx.len(),
            experiments: c.experiments(),
            median_ratio,
            ratio_of_means: ratio_of_means(&x, &z, &e, 0.95),
        });
    }
    Ok(out)
}

/// The slab K₀ of the summary (one per packing) with its t interval over packings.
pub fn slab_k0(summary: &DataFrame) -> Result<Estimate, ReportError> {
    let k: Vec<f64> = geo_io::column_f64(summary, "k0", Path::new("summary.parquet"))?
        .into_iter()
        .filter(|v| v.is_finite())
        .collect();
    let ids: Vec<u64> = (0..k.len() as u64).collect();
    Ok(Clustered::new(&k, &ids).mean_interval(0.95))
}

fn est(e: &Estimate) -> String {
    if e.lo.is_finite() {
        format!("{:.3} [{:.3}, {:.3}]", e.value, e.lo, e.hi)
    } else {
        format!("{:.3}", e.value)
    }
}

/// The report's K₀ section.
pub fn markdown(slab: &Estimate, rows: &[K0Row]) -> String {
    let mut s = String::from(
        "\n## K₀ at the control points\n\nThe point ratio K = Σxx / Σzz has no finite \
         mean (eq. 9: a ratio of two exponentials), so its sample mean is not reported. \
         Three K₀ that exist, each with its 95 % interval over experiments:\n\n\
         - **slab K₀**: summed σxx over summed σzz in the horizontal slabs of each packing \
         (the at-rest coefficient a continuum model takes; t over packings);\n\
         - **median of K**: the median of the point ratio, eq. 9's c = mean Σxx / mean Σzz \
         if both are exponential and independent (experiment bootstrap, BCa);\n\
         - **ratio of means**: mean Σxx / mean Σzz at the point (cluster-robust ratio \
         estimator).\n\n",
    );
    let _ = writeln!(s, "Slab K₀: {}.\n", est(slab));
    s.push_str(
        "| point | pairs | experiments | median of K [95 % CI] | ratio of means [95 % CI] |\n\
         |---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            r.point,
            r.pairs,
            r.experiments,
            est(&r.median_ratio),
            est(&r.ratio_of_means)
        );
    }
    s
}
