//! The samples of an ensemble grouped for the report: by point, or by row in Case 1.

use std::path::Path;

use polars::prelude::DataFrame;

/// Why a report table or figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("samples table: {0}")]
    Table(String),
    #[error(transparent)]
    Stats(geo_stats::StatsError),
    #[error(transparent)]
    Plot(#[from] geo_plot::PlotError),
    #[error(transparent)]
    Io(#[from] geo_io::IoError),
}

pub use geo_stats::compare::group_key;

/// The finite values of component `comp` of `samples` (the concatenated `samples.parquet`)
/// per value of column `key` (`point` or `row`), in name order, each group clustered by
/// experiment for experiment-level intervals (samples without an `experiment` column are
/// each their own experiment).
/// The `experiment` label of every row of `samples` (each row its own experiment when the
/// column is missing).
pub fn experiment_ids(samples: &DataFrame) -> Vec<u64> {
    let file = Path::new("samples.parquet");
    match geo_io::column_f64(samples, geo_core::schema::samples::EXPERIMENT, file) {
        Ok(v) => v.into_iter().map(|e| e as u64).collect(),
        Err(_) => (0..samples.height() as u64).collect(),
    }
}

pub fn clustered_by_point(
    samples: &DataFrame,
    key: &str,
    comp: &str,
) -> Result<Vec<(String, geo_stats::cluster::Clustered)>, ReportError> {
    let file = Path::new("samples.parquet");
    let points = geo_io::column_str(samples, key, file)?;
    let values = geo_io::column_f64(samples, comp, file)?;
    let ex = experiment_ids(samples);
    let mut names = points.clone();
    names.sort();
    names.dedup();
    Ok(names
        .into_iter()
        .map(|name| {
            let idx: Vec<usize> = (0..points.len()).filter(|&k| points[k] == name).collect();
            let v: Vec<f64> = idx.iter().map(|&k| values[k]).collect();
            let e: Vec<u64> = idx.iter().map(|&k| ex[k]).collect();
            (name, geo_stats::cluster::Clustered::new(&v, &e))
        })
        .collect())
}

/// The pooled values of [`clustered_by_point`]'s groups.
pub fn by_point(
    samples: &DataFrame,
    key: &str,
    comp: &str,
) -> Result<Vec<(String, Vec<f64>)>, ReportError> {
    Ok(clustered_by_point(samples, key, comp)?
        .into_iter()
        .map(|(name, c)| (name, c.pooled()))
        .collect())
}

/// Under a footing, only experiments whose load reached its target (`held` at rest or a
/// push `triggered`) are the study's: the rows of `samples` and `summary` of the others
/// are dropped. Returns the kept frames and how many experiments were dropped; frames
/// without a `footing_outcome` column (Case 1, older files) are kept whole.
pub fn reached_only(
    samples: DataFrame,
    summary: DataFrame,
) -> Result<(DataFrame, DataFrame, usize), ReportError> {
    use geo_core::schema::{samples as sa, summary as su};
    let file = Path::new("summary.parquet");
    let Ok(outcome) = geo_io::column_str(&summary, su::FOOTING_OUTCOME, file) else {
        return Ok((samples, summary, 0));
    };
    let ex = geo_io::column_u64(&summary, su::EXPERIMENT, file)?;
    let keep: std::collections::HashSet<u64> = ex
        .iter()
        .zip(&outcome)
        .filter(|(_, o)| o.is_empty() || super::outcomes::reached(o))
        .map(|(e, _)| *e)
        .collect();
    let dropped = ex.len() - keep.len();
    if dropped == 0 {
        return Ok((samples, summary, 0));
    }
    let mask = |df: &DataFrame, col: &str| -> Result<DataFrame, ReportError> {
        let e = geo_io::column_u64(df, col, file)?;
        let m: polars::prelude::BooleanChunked = e.iter().map(|x| Some(keep.contains(x))).collect();
        df.filter(&m)
            .map_err(|e| ReportError::Table(format!("dropping unreached experiments: {e}")))
    };
    Ok((
        mask(&samples, sa::EXPERIMENT)?,
        mask(&summary, su::EXPERIMENT)?,
        dropped,
    ))
}
