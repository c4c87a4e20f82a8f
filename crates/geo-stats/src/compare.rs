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
//!
//! **Case 2** (a footing): the expected stress is gravity plus the strip load (eqs. 6-8,
//! corrected: `theory::strip_load`) of the ensemble-mean applied pressure (footing_load / 2a)
//! acting at the ensemble-mean footing base, evaluated at the point's x and its depth below
//! the base; the shear mean is no longer zero. The interval adds in quadrature the change of
//! the expected value when n, the depth (by D/2), the base height and the pressure each move
//! by their ensemble spread: for gravity alone this is exactly the relative formula above.

use geo_core::schema::{samples, summary};
use polars::prelude::*;

use crate::StatsError;
use crate::cluster::Clustered;
use crate::fit::{Family, FitOptions, FitReport, fit_report, kolmogorov_pvalue};

/// Material and geometry the expected means need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompareParams {
    /// Solid density rho_s, kg/m^3, gravity g, m/s^2, mean diameter D, m.
    pub density: f64,
    pub g: f64,
    pub diameter: f64,
    pub fit: FitOptions,
    /// The strip footing of Case 2, if any.
    pub footing: Option<FootingParams>,
}

/// Where the footing is and how wide, m (its load and base height come from the summary).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootingParams {
    pub x: f64,
    pub width: f64,
}

/// The ensemble state the expected means are evaluated at.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    porosity: f64,
    k0: f64,
    /// Point depth below the free surface and mean surface height H, m.
    depth: f64,
    height: f64,
    /// Footing base height (m) and pressure (Pa).
    bottom: f64,
    pressure: f64,
}

/// The continuum stress of the state at horizontal position x, Pa.
fn expected_stress(p: &CompareParams, st: &State, x: f64) -> crate::theory::Stress2 {
    use crate::theory::{gravity, strip_load, unit_weight};
    let gamma = unit_weight(st.porosity, p.density, p.g);
    let g = gravity(gamma, st.depth, st.k0);
    match p.footing {
        None => g,
        Some(f) => {
            let z = st.height - st.depth;
            let below = (st.bottom - z).max(1e-9);
            let half = 0.5 * f.width;
            g + strip_load(st.pressure, f.x - half, f.x + half, x, below)
        }
    }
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

/// Mean, sample standard deviation (n - 1; 0 for one value) and count of the finite values
/// of `v`; NaN, NaN, 0 when there are none.
pub fn mean_sd(v: &[f64]) -> (f64, f64, usize) {
    let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    if n == 0 {
        return (f64::NAN, f64::NAN, 0);
    }
    let m = v.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    (m, sd, n)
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
    /// Experiments the samples come from, and the effective sample size (`cluster`): the
    /// sample mean's interval is the cluster-robust one, so it is as wide as the
    /// experiments make it, not the samples.
    pub experiments: usize,
    pub effective_size: f64,
    /// KS p-value at the effective sample size (a first-order design-effect correction,
    /// Rao and Scott, JASA 76, 1981): the fit's own `ks_pvalue` takes the samples as
    /// independent, which pooled points of one packing are not.
    pub ks_pvalue_clustered: f64,
    pub fit: FitReport,
    /// For shear components, the AIC of the other candidate (normal vs Laplace).
    pub aic_other: f64,
    /// Ensemble spread (sd) of the surface height H, m: reported beside the interval, not
    /// in it, because depths are measured from each experiment's own surface.
    pub height_sd: f64,
    /// Samples below zero (slightly tensile cells) of a normal component: kept in the mean,
    /// left out of the exponential's fit and tests (which clipping them to zero would bias:
    /// an atom at zero inflates Anderson-Darling).
    pub negatives: usize,
    /// Parametric-bootstrap replicates of the p-values: a bootstrap p-value cannot go below
    /// 1 / (B + 1).
    pub bootstrap: usize,
}

/// What the samples of an ensemble are grouped by: in Case 1 the points of a row are pooled
/// (the field is horizontally homogeneous); under a footing every point has its own theory,
/// so points stay apart. Samples written without a `row` column group by point.
pub fn group_key(samples: &DataFrame, footing: bool) -> &'static str {
    if !footing && samples.column(samples::ROW).is_ok() {
        samples::ROW
    } else {
        samples::POINT
    }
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
    let fitted = f64s(summary, summary::POROSITY_FIT, summary::NAME)?;
    let bulk = f64s(summary, summary::POROSITY, summary::NAME)
        .unwrap_or_else(|_| vec![f64::NAN; fitted.len()]);
    let porosity: Vec<f64> = fitted
        .iter()
        .zip(&bulk)
        .map(|(f, b)| if f.is_finite() { *f } else { *b })
        .collect();
    let k0s = f64s(summary, summary::K0, summary::NAME)?;
    let (n_mean, n_sd, _) = mean_sd(&porosity);
    let (k0, _, _) = mean_sd(&k0s);
    // Under a footing depths are measured from the deposited surface (`surface_reference`);
    // files without that column measured them from the final one.
    let reference = f64s(summary, summary::SURFACE_REFERENCE, summary::NAME)
        .ok()
        .filter(|v| p.footing.is_some() && v.iter().any(|x| x.is_finite()));
    let heights = reference
        .unwrap_or_else(|| f64s(summary, summary::HEIGHT, summary::NAME).unwrap_or_default());
    let (height, height_sd, _) = mean_sd(&heights);
    if !n_mean.is_finite() {
        return Err(err("summary has no finite porosity_fit or porosity".into()));
    }
    let (bottom, bottom_sd, pressure, pressure_sd) = match p.footing {
        None => (f64::NAN, 0.0, 0.0, 0.0),
        Some(f) => {
            let (b, b_sd, _) = mean_sd(&f64s(summary, summary::FOOTING_BOTTOM, summary::NAME)?);
            let (l, l_sd, _) = mean_sd(&f64s(summary, summary::FOOTING_LOAD, summary::NAME)?);
            (b, b_sd, l / f.width, l_sd / f.width)
        }
    };
    let key = group_key(samples, p.footing.is_some());
    let points = strings(samples, key, samples::NAME)?;
    let experiment: Vec<u64> = match samples.column(samples::EXPERIMENT) {
        Ok(c) => c
            .cast(&DataType::UInt64)
            .map_err(|e| err(format!("samples.experiment: {e}")))?
            .u64()
            .map_err(|e| err(format!("samples.experiment: {e}")))?
            .iter()
            .map(|v| v.unwrap_or(u64::MAX))
            .collect(),
        // Without experiment labels every sample is its own experiment.
        Err(_) => (0..points.len() as u64).collect(),
    };
    let xs = f64s(samples, samples::X, samples::NAME).unwrap_or_else(|_| vec![0.0; points.len()]);
    let depth = f64s(samples, samples::DEPTH, samples::NAME)?;
    let area = f64s(samples, samples::CONTROL_AREA, samples::NAME)?;
    let comps = [
        ("sxx", f64s(samples, samples::SXX, samples::NAME)?),
        ("szz", f64s(samples, samples::SZZ, samples::NAME)?),
        ("sxz", f64s(samples, samples::SXZ, samples::NAME)?),
    ];
    let mut names: Vec<String> = points.clone();
    names.sort();
    names.dedup();
    let mut rows = Vec::new();
    for name in &names {
        let idx: Vec<usize> = (0..points.len()).filter(|&k| &points[k] == name).collect();
        let (z, _, _) = mean_sd(&idx.iter().map(|&k| depth[k]).collect::<Vec<_>>());
        let (vc, _, _) = mean_sd(&idx.iter().map(|&k| area[k]).collect::<Vec<_>>());
        let (x_pt, _, _) = mean_sd(&idx.iter().map(|&k| xs[k]).collect::<Vec<_>>());
        let base = State {
            porosity: n_mean,
            k0,
            depth: z,
            height,
            bottom,
            pressure,
        };
        let centre = expected_stress(p, &base, x_pt);
        // One state per source of uncertainty, each moved by its spread.
        // The point's horizontal position is known to D/2 (the particle sampled is the
        // nearest one): where the stress varies along x (under a footing) that moves it.
        let shifted_x = x_pt + 0.5 * p.diameter;
        let moved = [
            State {
                porosity: n_mean + n_sd,
                ..base
            },
            State {
                depth: z + 0.5 * p.diameter,
                ..base
            },
            State {
                bottom: bottom + bottom_sd,
                ..base
            },
            State {
                pressure: pressure + pressure_sd,
                ..base
            },
        ];
        let pick = |s: &crate::theory::Stress2, comp: &str| match comp {
            "szz" => s.szz,
            "sxx" => s.sxx,
            _ => s.sxz,
        };
        for (comp, vals) in &comps {
            let x: Vec<f64> = idx.iter().map(|&k| vals[k]).collect();
            let nn = x.len();
            let (m, sd, _) = mean_sd(&x);
            let expected = pick(&centre, comp) * vc;
            let along_x = pick(&expected_stress(p, &base, shifted_x), comp) * vc - expected;
            let spread = (moved
                .iter()
                .map(|m| (pick(&expected_stress(p, m, x_pt), comp) * vc - expected).powi(2))
                .sum::<f64>()
                + along_x.powi(2))
            .sqrt();
            let (lo, hi) = if *comp == "sxz" {
                // The normal-theory 95 % interval of the mean about the expected shear.
                let h = (1.96 * sd / (nn as f64).sqrt()).max(spread);
                (expected - h, expected + h)
            } else {
                (expected - spread, expected + spread)
            };
            let (family, other) = if *comp == "sxz" {
                (Family::Normal, Some(Family::Laplace))
            } else {
                (Family::Exponential, None)
            };
            // Normal components: a few slightly tensile values cannot enter an exponential;
            // they are counted and left out of its fit, not clipped to zero.
            let (xf, negatives): (Vec<f64>, usize) = if family == Family::Exponential {
                let kept: Vec<f64> = x.iter().copied().filter(|v| *v >= 0.0).collect();
                let dropped = x.len() - kept.len();
                (kept, dropped)
            } else {
                (x.clone(), 0)
            };
            let ex: Vec<u64> = idx.iter().map(|&k| experiment[k]).collect();
            let clustered = Clustered::new(&x, &ex);
            let mean_ci = clustered.mean_interval(p.fit.level);
            let n_eff = clustered.effective_size();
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
                sample_lo: mean_ci.lo,
                sample_hi: mean_ci.hi,
                experiments: clustered.experiments(),
                effective_size: n_eff,
                ks_pvalue_clustered: if n_eff.is_finite() {
                    kolmogorov_pvalue(fit.ks_statistic, n_eff.round().max(1.0) as usize)
                } else {
                    f64::NAN
                },
                within: m >= lo && m <= hi,
                negatives,
                bootstrap: p.fit.bootstrap,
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
            "experiments".into(),
            rows.iter()
                .map(|r| r.experiments as u64)
                .collect::<Vec<_>>(),
        )),
        named(f(|r| r.effective_size), "effective_size"),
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
        named(f(|r| r.ks_pvalue_clustered), "ks_pvalue_clustered"),
        named(f(|r| r.fit.ad_statistic), "ad_statistic"),
        named(f(|r| r.fit.ad_pvalue_bootstrap), "ad_pvalue_bootstrap"),
        Column::from(Series::new(
            "negatives".into(),
            rows.iter().map(|r| r.negatives as u64).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "bootstrap".into(),
            rows.iter().map(|r| r.bootstrap as u64).collect::<Vec<_>>(),
        )),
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
            footing: None,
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

    /// Case 2: the expected means are gravity plus the strip load of the mean applied
    /// pressure at the mean footing base, and the shear beside the footing is not zero.
    #[test]
    fn footing_means_add_the_strip_load_at_the_footing_base() {
        use crate::theory::{gravity, strip_load, unit_weight};
        let summary = DataFrame::new(
            3,
            vec![
                col("porosity_fit", vec![0.14, 0.15, 0.16]),
                col("k0", vec![0.9, 0.95, 1.0]),
                col("height", vec![0.46; 3]),
                col("footing_bottom", vec![0.454, 0.455, 0.456]),
                col("footing_load", vec![1998.0; 3]),
            ],
        )
        .unwrap();
        let n = 200;
        let v: Vec<f64> = (0..n)
            .map(|i| -0.3 * (1.0 - (i as f64 + 0.5) / n as f64).ln())
            .collect();
        let samples = DataFrame::new(
            2 * n,
            vec![
                Column::from(Series::new(
                    "point".into(),
                    [vec!["O"; n], vec!["A"; n]].concat(),
                )),
                col("x", [vec![0.0; n], vec![-0.05; n]].concat()),
                col("depth", vec![0.10; 2 * n]),
                col("control_area", vec![2.5e-5; 2 * n]),
                col("sxx", [v.clone(), v.clone()].concat()),
                col("szz", [v.clone(), v.clone()].concat()),
                col(
                    "sxz",
                    (0..2 * n).map(|i| ((i * 37) % 101) as f64 * 1e-4).collect(),
                ),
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
            footing: Some(FootingParams {
                x: 0.0,
                width: 0.045,
            }),
        };
        let rows = comparison_rows(&samples, &summary, &p).unwrap();
        let get = |pt: &str, c: &str| {
            rows.iter()
                .find(|r| r.point == pt && r.component == c)
                .unwrap()
                .clone()
        };
        let gamma = unit_weight(0.15, 2600.0, 9.81);
        // The point is 0.10 m below H = 0.46, 0.095 m below the base at 0.455.
        let strip = strip_load(44_400.0, -0.0225, 0.0225, 0.0, 0.095);
        let want = (gravity(gamma, 0.10, 0.95) + strip).szz * 2.5e-5;
        let o = get("O", "szz");
        assert!((o.expected_mean / want - 1.0).abs() < 1e-12, "{o:?}");
        assert!(strip.szz > 4.0 * gamma * 0.10, "the load dominates at O");
        // Beside the footing the shear is the strip load's, left of the strip positive
        // in the z-up frame.
        let a = get("A", "sxz");
        let sa = strip_load(44_400.0, -0.0225, 0.0225, -0.05, 0.095).sxz * 2.5e-5;
        assert!(
            (a.expected_mean - sa).abs() < 1e-15 && sa.abs() > 0.0,
            "{a:?}"
        );
        assert!(a.expected_lo < a.expected_mean && a.expected_hi > a.expected_mean);
        // The interval holds the depth, porosity, base and pressure spreads.
        let rel = (o.expected_hi - o.expected_lo) / 2.0 / o.expected_mean;
        assert!(rel > 0.01 && rel < 0.2, "{rel}");
    }
}
