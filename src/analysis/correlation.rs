//! The spatial correlation of sigma_zz along a row of an ensemble (Case 1), from the
//! per-disk stresses (`stress.parquet`): `correlation.parquet` and the report's table.

use geo_stats::correlation::{LagRow, correlation_length, effective_samples, row_correlation};
use polars::prelude::{Column, DataFrame, NamedFrom, Series};

use super::samples::ReportError;

/// The correlation of sigma_zz along a row at one depth.
#[derive(Debug, Clone, PartialEq)]
pub struct RowCorrelation {
    pub point: String,
    pub depth: f64,
    /// Disks per experiment in the row, on average.
    pub disks_per_row: f64,
    pub table: Vec<LagRow>,
    /// Separation where rho falls below 1/e, m.
    pub length: Option<f64>,
    /// (spacing m, points per row, effective independent samples).
    pub effective: Vec<(f64, usize, f64)>,
}

/// Row correlation of the per-disk sigma_zz (= S_zz / cell area) in a slab one diameter
/// thick at each point's depth, away from the walls by `margin` m, from the concatenated
/// `stress.parquet` of an ensemble.
pub fn row_correlations(
    stress: &DataFrame,
    points: &[(String, f64)],
    diameter: f64,
    width: f64,
    margin: f64,
) -> Result<Vec<RowCorrelation>, ReportError> {
    let need = |n: &str| geo_io::column_f64(stress, n, std::path::Path::new("stress.parquet"));
    let (exp, x, depth, szz, area) = (
        need("experiment")?,
        need("x")?,
        need("depth")?,
        need("szz")?,
        need("cell_area")?,
    );
    let half = 0.5 * width - margin;
    let max_lag = (2.0 * half).min(0.5 * width);
    let mut out = Vec::new();
    for (name, d0) in points {
        let mut rows: std::collections::BTreeMap<u64, Vec<(f64, f64)>> = Default::default();
        for k in 0..x.len() {
            if (depth[k] - d0).abs() <= 0.5 * diameter && x[k].abs() <= half && area[k] > 0.0 {
                rows.entry(exp[k] as u64)
                    .or_default()
                    .push((x[k], szz[k] / area[k]));
            }
        }
        let rows: Vec<Vec<(f64, f64)>> = rows.into_values().collect();
        let disks = rows.iter().map(Vec::len).sum::<usize>() as f64 / rows.len().max(1) as f64;
        let table = row_correlation(&rows, diameter, max_lag);
        let effective = [1.0, 2.0, 5.0, 10.0, 20.0]
            .iter()
            .map(|k| {
                let s = k * diameter;
                let m = ((2.0 * half) / s).floor() as usize + 1;
                (s, m, effective_samples(&table, m, s))
            })
            .collect();
        out.push(RowCorrelation {
            point: name.clone(),
            depth: *d0,
            disks_per_row: disks,
            length: correlation_length(&table),
            table,
            effective,
        });
    }
    Ok(out)
}

/// `correlation.parquet`: point, lag (m), width (m), pairs, rho.
pub fn correlation_frame(rows: &[RowCorrelation]) -> Result<DataFrame, ReportError> {
    let flat: Vec<(&str, &LagRow)> = rows
        .iter()
        .flat_map(|r| r.table.iter().map(move |t| (r.point.as_str(), t)))
        .collect();
    let f = |g: fn(&LagRow) -> f64| flat.iter().map(|(_, t)| g(t)).collect::<Vec<f64>>();
    let cols = vec![
        Column::from(Series::new(
            "point".into(),
            flat.iter().map(|(p, _)| *p).collect::<Vec<_>>(),
        )),
        Column::from(Series::new("lag".into(), f(|t| t.lag))),
        Column::from(Series::new("width".into(), f(|t| t.width))),
        Column::from(Series::new(
            "pairs".into(),
            flat.iter().map(|(_, t)| t.pairs).collect::<Vec<u64>>(),
        )),
        Column::from(Series::new("rho".into(), f(|t| t.rho))),
    ];
    DataFrame::new(flat.len(), cols).map_err(|e| ReportError::Table(e.to_string()))
}
