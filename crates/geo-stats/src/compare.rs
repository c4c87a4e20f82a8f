//! The comparison table of the study's Results section: per control point and component,
//! the expected mean of the extensive stress with its uncertainty interval beside the sample
//! mean with its confidence interval, the fitted distribution and its tests.
//!
//! **Expected mean** (gravity, eqs. 2-5): mu_zz = gamma z V^c, mu_xx = K0 mu_zz, mu_xz = 0,
//! with gamma = (1 - n) rho_s g, n the ensemble mean of the regression porosity (the bulk
//! porosity for experiments too shallow for the regression), K0 the
//! ensemble mean of the per-experiment K0, z the point's depth and V^c its control area.
//! **Interval**: the relative uncertainties of (1 - n) (the ensemble spread of n) and of the
//! depth (D/2: the point may lie up to half a diameter from the centre of the particle
//! sampled, sec. 3.2) added in quadrature. With n = 0.22 +- 0.01, z = 0.29 m and D = 0.01 m
//! this gives +-2.1 %, the paper's (19.68 +- 0.42) 10^-2 J/m. For the shear component the
//! interval is the normal-theory 95 % interval of a zero mean, +-1.96 sd / sqrt(N).
//! **Within**: the sample mean lies inside the expected interval (the paper's criterion).

use polars::prelude::*;

use crate::StatsError;
use crate::fit::{Family, FitOptions, FitReport, fit_report};

/// Material and geometry the expected means need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompareParams {
    /// Solid density rho_s, kg/m^3, gravity g, m/s^2, mean diameter D, m.
    pub density: f64,
    pub g: f64,
    pub diameter: f64,
    pub fit: FitOptions,
}

fn err(m: String) -> StatsError {
    StatsError::Sample {
        what: "comparison",
        message: m,
    }
}

fn f64s(df: &DataFrame, name: &str, table: &str) -> Result<Vec<f64>, StatsError> {
    let c = df
        .column(name)
        .map_err(|_| err(format!("{table} has no column {name:?}")))?
        .cast(&DataType::Float64)
        .map_err(|e| err(format!("{table}.{name}: {e}")))?;
    let ca = c
        .f64()
        .map_err(|e| err(format!("{table}.{name}: {e}")))?
        .clone();
    Ok(ca.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

fn strings(df: &DataFrame, name: &str, table: &str) -> Result<Vec<String>, StatsError> {
    let c = df
        .column(name)
        .map_err(|_| err(format!("{table} has no column {name:?}")))?;
    let ca = c
        .str()
        .map_err(|e| err(format!("{table}.{name}: {e}")))?
        .clone();
    Ok(ca.iter().map(|v| v.unwrap_or("").to_string()).collect())
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    (m, sd)
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub point: String,
    pub component: &'static str,
    pub n: usize,
    pub expected_mean: f64,
    pub expected_lo: f64,
    pub expected_hi: f64,
    pub sample_mean: f64,
    pub sample_lo: f64,
    pub sample_hi: f64,
    pub within: bool,
    pub fit: FitReport,
    /// For shear components, the AIC of the other candidate (normal vs Laplace).
    pub aic_other: f64,
    /// Ensemble spread (sd) of the surface height H, m: reported beside the interval, not
    /// in it, because depths are measured from each experiment's own surface.
    pub height_sd: f64,
}

/// Builds the comparison rows from `samples` (the concatenated `samples.parquet` of an
/// ensemble) and `summary` (its `summary.parquet` rows).
pub fn comparison_rows(
    samples: &DataFrame,
    summary: &DataFrame,
    p: &CompareParams,
) -> Result<Vec<Row>, StatsError> {
    // The regression porosity where the regression exists, else the bulk porosity (a
    // packing too shallow for the regression's slabs).
    let fitted = f64s(summary, "porosity_fit", "summary")?;
    let bulk =
        f64s(summary, "porosity", "summary").unwrap_or_else(|_| vec![f64::NAN; fitted.len()]);
    let porosity: Vec<f64> = fitted
        .iter()
        .zip(&bulk)
        .map(|(f, b)| if f.is_finite() { *f } else { *b })
        .collect();
    let k0s = f64s(summary, "k0", "summary")?;
    let (n_mean, n_sd) = mean_sd(&porosity);
    let (k0, _) = mean_sd(&k0s);
    let (_, height_sd) = mean_sd(&f64s(summary, "height", "summary").unwrap_or_default());
    if !n_mean.is_finite() {
        return Err(err("summary has no finite porosity_fit or porosity".into()));
    }
    let points = strings(samples, "point", "samples")?;
    let depth = f64s(samples, "depth", "samples")?;
    let area = f64s(samples, "control_area", "samples")?;
    let comps = [
        ("sxx", f64s(samples, "sxx", "samples")?),
        ("szz", f64s(samples, "szz", "samples")?),
        ("sxz", f64s(samples, "sxz", "samples")?),
    ];
    let mut names: Vec<String> = points.clone();
    names.sort();
    names.dedup();
    let gamma = (1.0 - n_mean) * p.density * p.g;
    let mut rows = Vec::new();
    for name in &names {
        let idx: Vec<usize> = (0..points.len()).filter(|&k| &points[k] == name).collect();
        let (z, _) = mean_sd(&idx.iter().map(|&k| depth[k]).collect::<Vec<_>>());
        let (vc, _) = mean_sd(&idx.iter().map(|&k| area[k]).collect::<Vec<_>>());
        let rel = ((n_sd / (1.0 - n_mean)).powi(2) + (0.5 * p.diameter / z).powi(2)).sqrt();
        for (comp, vals) in &comps {
            let x: Vec<f64> = idx.iter().map(|&k| vals[k]).collect();
            let nn = x.len();
            let (m, sd) = mean_sd(&x);
            let expected = match *comp {
                "szz" => gamma * z * vc,
                "sxx" => k0 * gamma * z * vc,
                _ => 0.0,
            };
            let (lo, hi) = if *comp == "sxz" {
                let h = 1.96 * sd / (nn as f64).sqrt();
                (-h, h)
            } else {
                (expected * (1.0 - rel), expected * (1.0 + rel))
            };
            let (family, other) = if *comp == "sxz" {
                (Family::Normal, Some(Family::Laplace))
            } else {
                (Family::Exponential, None)
            };
            // Normal components: a few slightly tensile values cannot enter an exponential.
            let xf: Vec<f64> = if family == Family::Exponential {
                x.iter().map(|v| v.max(0.0)).collect()
            } else {
                x.clone()
            };
            let mut fit = fit_report(family, &xf, p.fit)?;
            let mut aic_other = f64::NAN;
            if let Some(o) = other {
                let alt = fit_report(o, &xf, p.fit)?;
                aic_other = alt.aic;
                if alt.aic < fit.aic {
                    aic_other = fit.aic;
                    fit = alt;
                }
            }
            rows.push(Row {
                point: name.clone(),
                component: comp,
                n: nn,
                expected_mean: expected,
                expected_lo: lo,
                expected_hi: hi,
                sample_mean: m,
                sample_lo: fit.mean_ci.0,
                sample_hi: fit.mean_ci.1,
                within: m >= lo && m <= hi,
                fit,
                aic_other,
                height_sd,
            });
        }
    }
    Ok(rows)
}

/// The rows as a DataFrame (one row per point and component).
pub fn comparison_frame(rows: &[Row]) -> Result<DataFrame, StatsError> {
    let f = |g: fn(&Row) -> f64| {
        Column::from(Series::new(
            "".into(),
            rows.iter().map(g).collect::<Vec<f64>>(),
        ))
    };
    let named = |c: Column, n: &str| c.with_name(n.into());
    let cols = vec![
        Column::from(Series::new(
            "point".into(),
            rows.iter().map(|r| r.point.as_str()).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "component".into(),
            rows.iter().map(|r| r.component).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "n".into(),
            rows.iter().map(|r| r.n as u64).collect::<Vec<_>>(),
        )),
        named(f(|r| r.expected_mean), "expected_mean"),
        named(f(|r| r.expected_lo), "expected_lo"),
        named(f(|r| r.expected_hi), "expected_hi"),
        named(f(|r| r.sample_mean), "sample_mean"),
        named(f(|r| r.sample_lo), "sample_ci_lo"),
        named(f(|r| r.sample_hi), "sample_ci_hi"),
        Column::from(Series::new(
            "within".into(),
            rows.iter().map(|r| r.within).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "dist".into(),
            rows.iter().map(|r| r.fit.family.name()).collect::<Vec<_>>(),
        )),
        named(f(|r| r.fit.model.a), "param_a"),
        named(f(|r| r.fit.model.b), "param_b"),
        named(f(|r| r.fit.ks_statistic), "ks_statistic"),
        named(f(|r| r.fit.ks_pvalue), "ks_pvalue"),
        named(f(|r| r.fit.ks_pvalue_bootstrap), "ks_pvalue_bootstrap"),
        named(f(|r| r.fit.ad_statistic), "ad_statistic"),
        named(f(|r| r.fit.chi2_pvalue), "chi2_pvalue"),
        named(f(|r| r.fit.aic), "aic"),
        named(f(|r| r.aic_other), "aic_other"),
        named(f(|r| r.height_sd), "height_sd"),
    ];
    DataFrame::new(rows.len(), cols).map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn col(name: &str, v: Vec<f64>) -> Column {
        Column::from(Series::new(name.into(), v))
    }

    #[test]
    fn interval_reproduces_the_papers_relative_uncertainty() {
        // n = 0.22 +- 0.01 over the ensemble, z = 0.29 m, D = 0.01 m, V^c = 2.5e-5 m^2.
        let summary = DataFrame::new(
            3,
            vec![
                col("porosity_fit", vec![0.21, 0.22, 0.23]),
                col("k0", vec![0.8, 0.83, 0.86]),
            ],
        )
        .unwrap();
        let n = 400;
        let szz: Vec<f64> = (0..n)
            .map(|i| -0.144 * (1.0 - (i as f64 + 0.5) / n as f64).ln())
            .collect();
        let sxz: Vec<f64> = (0..n)
            .map(|i| ((i * 37) % 101) as f64 / 1000.0 - 0.05)
            .collect();
        let samples = DataFrame::new(
            n,
            vec![
                Column::from(Series::new("point".into(), vec!["C"; n])),
                col("depth", vec![0.29; n]),
                col("control_area", vec![2.5e-5; n]),
                col("sxx", szz.iter().map(|v| 0.83 * v).collect()),
                col("szz", szz.clone()),
                col("sxz", sxz),
            ],
        )
        .unwrap();
        let p = CompareParams {
            density: 2600.0,
            g: 9.81,
            diameter: 0.01,
            fit: FitOptions {
                bootstrap: 0,
                ..Default::default()
            },
        };
        let rows = comparison_rows(&samples, &summary, &p).unwrap();
        let zz = rows.iter().find(|r| r.component == "szz").unwrap();
        let expected = 0.78 * 2600.0 * 9.81 * 0.29 * 2.5e-5;
        assert!((zz.expected_mean - expected).abs() < 1e-12);
        let half = (zz.expected_hi - zz.expected_lo) / 2.0 / zz.expected_mean;
        // Paper: (19.68 +- 0.42) 10^-2, i.e. +-2.13 %.
        assert!((half - 0.0215).abs() < 0.0003, "{half}");
        assert!(zz.within, "{zz:?}");
        assert_eq!(zz.fit.family, Family::Exponential);
        let df = comparison_frame(&rows).unwrap();
        assert_eq!(df.height(), 3);
        assert!(df.column("ks_pvalue_bootstrap").is_ok());
    }
}
