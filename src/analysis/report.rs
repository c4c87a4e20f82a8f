//! The parts of `mesogeo analyze`'s report beyond the comparison table: packing statistics,
//! reliability figures, the spatial correlation along a row, and the Markdown that holds
//! them all (`report.md`).

use std::fmt::Write as _;

use geo_stats::compare::{Row, mean_sd};
use geo_stats::reliability::exceedance_probability;
use polars::prelude::{Column, DataFrame, NamedFrom, Series};

use super::correlation::RowCorrelation;
use geo_stats::cluster::{Estimate, Resampling, bootstrap, exceed_mean};

use super::samples::{ReportError, clustered_by_point};

/// An optional column of a table (None when it is absent).
fn column(df: &DataFrame, name: &str) -> Option<Vec<f64>> {
    geo_io::column_f64(df, name, std::path::Path::new("table")).ok()
}

/// One packing statistic over the ensemble.
#[derive(Debug, Clone, PartialEq)]
pub struct Stat {
    pub name: &'static str,
    pub unit: &'static str,
    pub mean: f64,
    pub sd: f64,
    pub n: usize,
}

/// Mean and spread over the experiments of the summary's packing columns (those present).
pub fn packing_stats(summary: &DataFrame) -> Vec<Stat> {
    [
        ("height", "m"),
        ("porosity", "-"),
        ("height_fit", "m"),
        ("porosity_fit", "-"),
        ("gamma", "N/m^3"),
        ("k0", "-"),
        ("coordination", "-"),
        ("rattler_fraction", "-"),
        ("floor_reaction_over_weight", "-"),
        ("unbalanced_force_ratio", "-"),
        ("footing_load", "N/m"),
        ("footing_settlement", "m"),
        ("sim_time", "s"),
        ("wall_time", "s"),
    ]
    .into_iter()
    .filter_map(|(name, unit)| {
        let (mean, sd, n) = mean_sd(&column(summary, name)?);
        (n > 0).then_some(Stat {
            name,
            unit,
            mean,
            sd,
            n,
        })
    })
    .collect()
}

/// `packing.parquet`: statistic, unit, mean, sd, n.
pub fn packing_frame(stats: &[Stat]) -> Result<DataFrame, ReportError> {
    let cols = vec![
        Column::from(Series::new(
            "statistic".into(),
            stats.iter().map(|s| s.name).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "unit".into(),
            stats.iter().map(|s| s.unit).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "mean".into(),
            stats.iter().map(|s| s.mean).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "sd".into(),
            stats.iter().map(|s| s.sd).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "n".into(),
            stats.iter().map(|s| s.n as u64).collect::<Vec<_>>(),
        )),
    ];
    DataFrame::new(stats.len(), cols).map_err(|e| ReportError::Table(e.to_string()))
}

/// Per point (or pooled row) and normal component, the fraction of samples above twice the
/// sample mean (the study's "how often twice the continuum value"; e^-2 = 0.135 for an
/// exponential), with its 95 % experiment-level bootstrap interval.
pub fn exceed_twice(
    samples: &DataFrame,
    key: &str,
) -> Result<Vec<(String, &'static str, Estimate)>, ReportError> {
    let mut out = Vec::new();
    for comp in ["szz", "sxx"] {
        for (name, c) in clustered_by_point(samples, key, comp)? {
            let stat = |x: &[f64]| exceed_mean(x, 2.0);
            let e = bootstrap(&c, &stat, Resampling::default()).unwrap_or(Estimate {
                value: stat(&c.pooled()),
                lo: f64::NAN,
                hi: f64::NAN,
            });
            out.push((name, comp, e));
        }
    }
    Ok(out)
}

/// The Markdown report.
pub fn markdown(
    provenance: &str,
    inventory: &super::inventory::Inventory,
    rows: &[Row],
    twice: &[(String, &'static str, Estimate)],
    stats: &[Stat],
    corr: &[RowCorrelation],
    figures: &[std::path::PathBuf],
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Ensemble report\n\n{provenance}\n{}",
        inventory.markdown()
    );
    let _ = writeln!(s, "## Extensive stress at the control points (J/m)\n");
    let _ = writeln!(
        s,
        "Samples of one experiment are not independent: the sample mean's interval is the \
         cluster-robust t interval over experiments (whatever law fits the samples), n_eff is \
         the effective sample size, and \"KS p (n_eff)\" is the KS p-value at n_eff (the \
         others take samples as independent). \"boot KS p\" and \"boot AD p\" are \
         parametric-bootstrap p-values of the Kolmogorov-Smirnov and Anderson-Darling \
         statistics with the law's parameters refitted to each replicate; with B replicates \
         none can be below 1/(B+1), printed \"<= 1/(B+1)\". A normal component's negative \
         samples (\"< 0\", slightly tensile cells) are in its mean but left out of the \
         exponential's fit and tests.\n\n\
         The expected interval is the continuum's mean moved by the uncertainty of its inputs: \
         the ensemble's spread of the porosity, the point's depth and horizontal position \
         known to D/2, and under a footing its level and load. **within** says whether the \
         sample mean falls inside that interval: whether theory and ensemble agree to within \
         what the inputs allow. It is not a test of the mean (the sample mean's own \
         interval is beside it; a mean can be within while its interval is wide, or outside \
         while the inputs are known too well).\n\n\
         | point | comp | experiments | samples | < 0 | n_eff | expected mean [interval] | sample mean [95 % CI] | within | law | KS p | KS p (n_eff) | boot KS p | boot AD p |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.1} | {:.4e} [{:.4e}, {:.4e}] | {:.4e} [{:.4e}, {:.4e}] | {} | {} | {:.3} | {:.3} | {} | {} |",
            r.point,
            r.component,
            r.experiments,
            r.n,
            r.negatives,
            r.effective_size,
            r.expected_mean,
            r.expected_lo,
            r.expected_hi,
            r.sample_mean,
            r.sample_lo,
            r.sample_hi,
            if r.within { "yes" } else { "no" },
            r.fit.family.name(),
            r.fit.ks_pvalue,
            r.ks_pvalue_clustered,
            boot_p(r.fit.ks_pvalue_bootstrap, r.bootstrap),
            boot_p(r.fit.ad_pvalue_bootstrap, r.bootstrap)
        );
    }
    let _ = writeln!(
        s,
        "\n## Packing\n\n| statistic | unit | mean | sd | n |\n|---|---|---|---|---|"
    );
    for st in stats {
        let _ = writeln!(
            s,
            "| {} | {} | {:.5} | {:.5} | {} |",
            st.name, st.unit, st.mean, st.sd, st.n
        );
    }
    let _ = writeln!(
        s,
        "\n## Reliability\n\nHow often the stress exceeds its mean: for one grain (eq. 2) and for the \
         total of N grains (Gamma tails, `mesogeo reliability`), beside the ensemble's own \
         frequency for one grain (with its 95 % interval over experiments).\n\n| point | comp | sample P(S > 2 mean) [95 % CI] | exponential e^-2 | N = 10: P(total > 1.2 N mean) | N = 100: P(total > 1.2 N mean) |\n|---|---|---|---|---|---|"
    );
    let p10 = exceedance_probability(10, 0.2).unwrap_or(f64::NAN);
    let p100 = exceedance_probability(100, 0.2).unwrap_or(f64::NAN);
    for (point, comp, e) in twice {
        let _ = writeln!(
            s,
            "| {point} | {comp} | {:.4} [{:.4}, {:.4}] | {:.4} | {p10:.4} | {p100:.4} |",
            e.value,
            e.lo,
            e.hi,
            (-2.0f64).exp()
        );
    }
    if !corr.is_empty() {
        let _ = writeln!(
            s,
            "\n## Spatial correlation of sigma_zz along a row\n\nPer-disk sigma_zz in a slab one \
             D thick at the point's depth, pooled over experiments (`correlation.parquet`). \
             n_eff: independent samples carried by m points s apart across the row."
        );
        for c in corr {
            let _ = writeln!(
                s,
                "\n**{}** (depth {} m, {:.0} disks per row): rho falls below 1/e at {}.\n\n| spacing s (m) | points m | n_eff |\n|---|---|---|",
                c.point,
                c.depth,
                c.disks_per_row,
                c.length
                    .map_or("no lag measured".to_string(), |l| format!("{l:.4} m"))
            );
            for (sp, m, n) in &c.effective {
                let _ = writeln!(s, "| {sp:.3} | {m} | {n:.1} |");
            }
        }
    }
    let _ = writeln!(s, "\n## Figures\n");
    for f in figures
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
    {
        if let Some(n) = f.file_name() {
            let n = n.to_string_lossy();
            let _ = writeln!(s, "![{n}]({n})");
        }
    }
    s
}

/// A bootstrap p-value of `b` replicates: at its floor 1/(b+1) it says only that much.
pub fn boot_p(p: f64, b: usize) -> String {
    if b == 0 || !p.is_finite() {
        return "-".into();
    }
    let floor = 1.0 / (b as f64 + 1.0);
    if p <= floor * (1.0 + 1e-9) {
        format!("<= {floor:.3}")
    } else {
        format!("{p:.3}")
    }
}

#[cfg(test)]
mod boot_tests {
    #[test]
    fn a_bootstrap_p_value_at_its_floor_says_so() {
        assert_eq!(super::boot_p(1.0 / 201.0, 200), "<= 0.005");
        assert_eq!(super::boot_p(0.25, 200), "0.250");
        assert_eq!(super::boot_p(f64::NAN, 200), "-");
        assert_eq!(super::boot_p(0.5, 0), "-");
    }
}
