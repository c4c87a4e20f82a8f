//! How the samples depart from the exponential, and what that means for design: the
//! exponential, Gamma and two-part laws fitted to each point's (or row's) normal extensive
//! stress and compared on the same data; the tail table an engineer reads; and the
//! reliability of a total of N neighbouring grains computed three ways (Case 1).

use std::fmt::Write as _;
use std::path::Path;

use geo_stats::cluster::{Clustered, Estimate, Resampling, bootstrap_many, exceed_mean};
use geo_stats::fit::{Family, Model, kolmogorov_pvalue};
use geo_stats::laws::{GammaFit, TwoPartFit, fit_gamma, fit_two_part, ks, preferred};
use polars::prelude::{Column, DataFrame, NamedFrom, Series};

use super::samples::ReportError;

/// The two-part law's threshold: values below this fraction of the mean are "near zero"
/// (a disk carrying little more than its own weight, or a rattler).
pub const THRESHOLD_OF_MEAN: f64 = 0.1;
/// The tail table's multiples of the mean.
pub const TAIL_MULTIPLES: [f64; 4] = [1.0, 2.0, 3.0, 4.0];
pub const LAWS: [&str; 3] = ["exponential", "gamma", "two-part"];

/// The laws of one point's (or pooled row's) normal component.
#[derive(Debug, Clone)]
pub struct PointLaws {
    pub point: String,
    pub component: &'static str,
    /// Samples fitted (> 0), and those left out: exactly zero (rattlers) and negative.
    pub n: usize,
    pub zeros: usize,
    pub negatives: usize,
    pub experiments: usize,
    pub effective_size: f64,
    pub mean: f64,
    pub gamma: GammaFit,
    pub two_part: TwoPartFit,
    /// Per law of [`LAWS`]: AIC, KS distance and its p-value at n_eff.
    pub aic: [f64; 3],
    pub ks: [f64; 3],
    pub ks_p: [f64; 3],
    pub preferred: usize,
    /// The selection accounted for: the law preferred on the even experiments, and its KS
    /// p-value (at n_eff) on the odd ones, which played no part in choosing it.
    pub split_choice: usize,
    pub split_p: f64,
    /// P(S > k mean) for k of [`TAIL_MULTIPLES`]: the sample's (BCa over experiments) and
    /// each law's.
    pub tails: Vec<(f64, Estimate, [f64; 3])>,
}

fn fits(x: &[f64], ex: &[u64]) -> Result<(f64, GammaFit, TwoPartFit, [f64; 3]), ReportError> {
    let e = Model::fit(Family::Exponential, x).map_err(ReportError::Stats)?;
    let g = fit_gamma(x, ex, 0.95).map_err(ReportError::Stats)?;
    let t = fit_two_part(x, ex, THRESHOLD_OF_MEAN * e.a, 0.95).map_err(ReportError::Stats)?;
    let aic = [2.0 - 2.0 * e.log_likelihood(x), g.aic(), t.aic()];
    Ok((e.a, g, t, aic))
}

type Cdf = Box<dyn Fn(f64) -> f64>;

fn cdfs(mean: f64, g: GammaFit, t: TwoPartFit) -> [Cdf; 3] {
    [
        Box::new(move |v: f64| 1.0 - (-v.max(0.0) / mean).exp()),
        Box::new(move |v| g.cdf(v)),
        Box::new(move |v| t.cdf(v)),
    ]
}

/// The laws of every point (or row) and normal component of `samples`, grouped by `key`.
pub fn point_laws(samples: &DataFrame, key: &str) -> Result<Vec<PointLaws>, ReportError> {
    let file = Path::new("samples.parquet");
    let points = geo_io::column_str(samples, key, file)?;
    let ex_all = super::samples::experiment_ids(samples);
    let mut names = points.clone();
    names.sort();
    names.dedup();
    let mut out = Vec::new();
    for comp in ["szz", "sxx"] {
        let vals = geo_io::column_f64(samples, comp, file)?;
        for name in &names {
            let idx: Vec<usize> = (0..points.len()).filter(|&k| &points[k] == name).collect();
            let all: Vec<f64> = idx.iter().map(|&k| vals[k]).collect();
            let zeros = all.iter().filter(|v| **v == 0.0).count();
            let negatives = all.iter().filter(|v| **v < 0.0).count();
            let keep: Vec<usize> = idx.iter().copied().filter(|&k| vals[k] > 0.0).collect();
            let x: Vec<f64> = keep.iter().map(|&k| vals[k]).collect();
            let ex: Vec<u64> = keep.iter().map(|&k| ex_all[k]).collect();
            if x.len() < 20 {
                continue;
            }
            let c = Clustered::new(&x, &ex);
            let n_eff = c.effective_size();
            let (mean, g, t, aic) = fits(&x, &ex)?;
            let laws = cdfs(mean, g, t);
            let mut ks_d = [0.0; 3];
            let mut ks_p = [0.0; 3];
            for (j, f) in laws.iter().enumerate() {
                ks_d[j] = ks(&x, f);
                ks_p[j] = kolmogorov_pvalue(ks_d[j], n_eff.round().max(1.0) as usize);
            }
            let pref = preferred(&[(1, aic[0]), (2, aic[1]), (3, aic[2])]).unwrap_or(0);
            // Choose on the even experiments, test on the odd ones.
            let (even, odd): (Vec<usize>, Vec<usize>) =
                (0..x.len()).partition(|&k| ex[k].is_multiple_of(2));
            let pick = |ix: &[usize]| -> (Vec<f64>, Vec<u64>) {
                (
                    ix.iter().map(|&k| x[k]).collect(),
                    ix.iter().map(|&k| ex[k]).collect(),
                )
            };
            let ((xe, ee), (xo, eo)) = (pick(&even), pick(&odd));
            let (split_choice, split_p) = match fits(&xe, &ee) {
                Ok((m, ge, te, ae)) if xo.len() >= 10 => {
                    let choice = preferred(&[(1, ae[0]), (2, ae[1]), (3, ae[2])]).unwrap_or(0);
                    let f = &cdfs(m, ge, te)[choice];
                    let n_odd = Clustered::new(&xo, &eo).effective_size();
                    (
                        choice,
                        kolmogorov_pvalue(ks(&xo, f), n_odd.round().max(1.0) as usize),
                    )
                }
                _ => (pref, f64::NAN),
            };
            let sample_tails = bootstrap_many(
                &c,
                &|v: &[f64]| TAIL_MULTIPLES.iter().map(|&k| exceed_mean(v, k)).collect(),
                Resampling::default(),
            )
            .unwrap_or_else(|_| {
                TAIL_MULTIPLES
                    .iter()
                    .map(|&k| Estimate {
                        value: exceed_mean(&x, k),
                        lo: f64::NAN,
                        hi: f64::NAN,
                    })
                    .collect()
            });
            let tails = TAIL_MULTIPLES
                .iter()
                .zip(sample_tails)
                .map(|(&k, e)| (k, e, [0, 1, 2].map(|j| 1.0 - laws[j](k * mean))))
                .collect();
            out.push(PointLaws {
                point: name.clone(),
                component: comp,
                n: x.len(),
                zeros,
                negatives,
                experiments: c.experiments(),
                effective_size: n_eff,
                mean,
                gamma: g,
                two_part: t,
                aic,
                ks: ks_d,
                ks_p,
                preferred: pref,
                split_choice,
                split_p,
                tails,
            });
        }
    }
    Ok(out)
}

/// The reliability of a total of `n` neighbouring grains along a row: P(total > (1 + e) n
/// mean), computed three ways.
#[derive(Debug, Clone)]
pub struct Reliability {
    pub point: String,
    pub depth: f64,
    pub n: usize,
    pub exceed: f64,
    /// Independent grains: the sum of n exponentials (the study's sec. 5) and of n of the
    /// fitted Gamma (shape n k).
    pub independent_exponential: f64,
    pub independent_gamma: f64,
    /// The ensemble's own sums of n consecutive grains of the row (every window of every
    /// experiment; interval over experiments) and how many windows there were.
    pub empirical: Estimate,
    pub windows: usize,
    /// A Gamma matched to the mean and to the variance of a correlated sum,
    /// n s^2 (1 + 2 sum_l (1 - l / n) rho_l), with rho_l the measured correlation of Σzz
    /// between grains l apart in the row.
    pub correlated_gamma: f64,
    /// The variance of the sum over that of n independent grains.
    pub variance_ratio: f64,
}

use geo_stats::laws::gamma_sf_over_mean as gamma_sf;

/// The three reliability figures for every row depth and `ns`, from the per-disk extensive
/// Σzz of `stress` in a band one D thick at each depth, `margin` m from the walls.
#[allow(clippy::too_many_arguments)]
pub fn reliability(
    stress: &DataFrame,
    points: &[(String, f64)],
    laws: &[PointLaws],
    diameter: f64,
    width: f64,
    margin: f64,
    ns: &[usize],
    exceed: f64,
) -> Result<Vec<Reliability>, ReportError> {
    let need = |n: &str| geo_io::column_f64(stress, n, Path::new("stress.parquet"));
    let (exp, x, depth, szz) = (
        need("experiment")?,
        need("x")?,
        need("depth")?,
        need("szz")?,
    );
    let half = 0.5 * width - margin;
    let mut out = Vec::new();
    for (name, d0) in points {
        let mut rows: std::collections::BTreeMap<u64, Vec<(f64, f64)>> = Default::default();
        for k in 0..x.len() {
            if (depth[k] - d0).abs() <= 0.5 * diameter && x[k].abs() <= half {
                rows.entry(exp[k] as u64).or_default().push((x[k], szz[k]));
            }
        }
        for r in rows.values_mut() {
            r.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let all: Vec<f64> = rows.values().flatten().map(|p| p.1).collect();
        if all.len() < 2 {
            continue;
        }
        let mean = all.iter().sum::<f64>() / all.len() as f64;
        let var = all.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / all.len() as f64;
        let rows_v: Vec<Vec<(f64, f64)>> = rows.values().cloned().collect();
        let table =
            geo_stats::correlation::row_correlation(&rows_v, diameter, (2.0 * half).min(width));
        let rho = |l: usize| {
            table
                .iter()
                .min_by(|a, b| {
                    (a.lag - l as f64 * diameter)
                        .abs()
                        .total_cmp(&(b.lag - l as f64 * diameter).abs())
                })
                .filter(|t| (t.lag - l as f64 * diameter).abs() <= 0.5 * diameter)
                .map_or(0.0, |t| if t.rho.is_finite() { t.rho } else { 0.0 })
        };
        let shape_k = laws
            .iter()
            .find(|p| &p.point == name && p.component == "szz")
            .map(|p| p.gamma.shape.value);
        for &n in ns {
            let mut hits = Vec::new();
            let mut groups = Vec::new();
            for (g, r) in rows.iter() {
                if r.len() < n {
                    continue;
                }
                let mut s: f64 = r[..n].iter().map(|p| p.1).sum();
                let t = (1.0 + exceed) * n as f64 * mean;
                for w in 0..=(r.len() - n) {
                    if w > 0 {
                        s += r[w + n - 1].1 - r[w - 1].1;
                    }
                    hits.push(if s > t { 1.0 } else { 0.0 });
                    groups.push(*g);
                }
            }
            let empirical = if hits.is_empty() {
                Estimate {
                    value: f64::NAN,
                    lo: f64::NAN,
                    hi: f64::NAN,
                }
            } else {
                Clustered::new(&hits, &groups).mean_interval(0.95)
            };
            let nf = n as f64;
            let ratio = 1.0 + 2.0 * (1..n).map(|l| (1.0 - l as f64 / nf) * rho(l)).sum::<f64>();
            let var_sum = nf * var * ratio;
            let shape = (nf * mean).powi(2) / var_sum;
            out.push(Reliability {
                point: name.clone(),
                depth: *d0,
                n,
                exceed,
                independent_exponential: gamma_sf(nf, 1.0 + exceed),
                independent_gamma: shape_k.map_or(f64::NAN, |k| gamma_sf(nf * k, 1.0 + exceed)),
                empirical,
                windows: hits.len(),
                correlated_gamma: if shape.is_finite() && shape > 0.0 {
                    gamma_sf(shape, 1.0 + exceed)
                } else {
                    f64::NAN
                },
                variance_ratio: ratio,
            });
        }
    }
    Ok(out)
}

fn est(e: &Estimate) -> String {
    if e.lo.is_finite() {
        format!("{:.4} [{:.4}, {:.4}]", e.value, e.lo, e.hi)
    } else if e.value.is_finite() {
        format!("{:.4}", e.value)
    } else {
        "-".into()
    }
}

/// The report's sections: the laws compared, the tail table, the reliability figures.
pub fn markdown(laws: &[PointLaws], rel: &[Reliability]) -> String {
    let mut s = String::new();
    if laws.is_empty() {
        s.push_str(
            "\n## Which law the data prefer\n\nNo point or row has the 20 positive samples a \
             comparison of laws needs.\n",
        );
    } else {
        let _ = writeln!(
            s,
            "\n## Which law the data prefer\n\n\
             Fitted by maximum likelihood to the same samples (those > 0; exact zeros, \
             rattlers, and negative values are counted and left out): the **exponential** \
             (mean m; the study's eq. 2), the **Gamma** (shape k, scale theta; k = 1 is the \
             exponential; k with its cluster-robust 95 % interval) and the **two-part** law \
             (a fraction w of values below t = {THRESHOLD_OF_MEAN} x the sample mean, uniform there, and a \
             Gamma truncated at t above). The preferred law is the simplest within 2 AIC of \
             the least. KS p-values at n_eff. The choice is accounted for: the law preferred \
             on the even experiments is tested on the odd ones (\"held-out KS p\").\n\n\
             | point | comp | n | zeros | < 0 | AIC exp / Gamma / two-part | KS p exp / Gamma / two-part | k [95 % CI] | w [95 % CI] | two-part k | preferred | held-out: chosen, KS p |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for p in laws {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {:.1} / {:.1} / {:.1} | {:.3} / {:.3} / {:.3} | {} | {} | {:.3} | **{}** | {}, {:.3} |",
                p.point,
                p.component,
                p.n,
                p.zeros,
                p.negatives,
                p.aic[0],
                p.aic[1],
                p.aic[2],
                p.ks_p[0],
                p.ks_p[1],
                p.ks_p[2],
                est(&p.gamma.shape),
                est(&p.two_part.w),
                p.two_part.shape.value,
                LAWS[p.preferred],
                LAWS[p.split_choice],
                p.split_p
            );
        }
        let _ = writeln!(
            s,
            "\n## Tails: P(S > k mean)\n\nThe sample's exceedance with its 95 % interval \
             over experiments (BCa), beside each law's (exponential: e^-k).\n\n\
             | point | comp | k | sample [95 % CI] | exponential | Gamma | two-part |\n\
             |---|---|---|---|---|---|---|"
        );
        for p in laws {
            for (k, e, l) in &p.tails {
                let _ = writeln!(
                    s,
                    "| {} | {} | {k} | {} | {:.4} | {:.4} | {:.4} |",
                    p.point,
                    p.component,
                    est(e),
                    l[0],
                    l[1],
                    l[2]
                );
            }
        }
    }
    if !rel.is_empty() {
        let _ = writeln!(
            s,
            "\n## Reliability of N neighbouring grains\n\n\
             P(total of N consecutive grains of a row > (1 + e) N mean), Σzz per disk in a \
             band one D thick at the row's depth. **Independent** takes the grains as \
             independent: the sum of N exponentials (the study's sec. 5) or of N of the \
             fitted Gamma. **Empirical** counts the ensemble's own sums over every window of \
             N consecutive grains (95 % over experiments). **Correlated** matches a Gamma to \
             the mean and to the variance of the correlated sum, N s² (1 + 2 Σ (1 - l/N) \
             ρ_l), with ρ_l the row's measured correlation between grains l apart (\"var \
             ratio\" is that variance over N s²). For a footing or a wall block touched by N \
             grains side by side, the empirical and correlated figures apply; the \
             independent ones apply only to grains far enough apart to be uncorrelated.\n\n\
             | point | depth (m) | N | e | independent exp | independent Gamma | empirical [95 % CI] | windows | correlated Gamma | var ratio |\n\
             |---|---|---|---|---|---|---|---|---|---|"
        );
        for r in rel {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.3e} | {:.3e} | {} | {} | {:.3e} | {:.3} |",
                r.point,
                r.depth,
                r.n,
                r.exceed,
                r.independent_exponential,
                r.independent_gamma,
                est(&r.empirical),
                r.windows,
                r.correlated_gamma,
                r.variance_ratio
            );
        }
    }
    s
}

/// `laws.parquet`: per point, component and law, its parameters, AIC and KS.
pub fn laws_frame(laws: &[PointLaws]) -> Result<DataFrame, ReportError> {
    let mut point = Vec::new();
    let mut comp = Vec::new();
    let mut law = Vec::new();
    let (mut a, mut a_lo, mut a_hi, mut b, mut w, mut aic, mut ksd, mut ksp, mut pref) = (
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
    );
    for p in laws {
        for (j, name) in LAWS.iter().enumerate() {
            point.push(p.point.clone());
            comp.push(p.component);
            law.push(*name);
            let (pa, pb, pw) = match j {
                0 => (
                    Estimate {
                        value: p.mean,
                        lo: f64::NAN,
                        hi: f64::NAN,
                    },
                    f64::NAN,
                    f64::NAN,
                ),
                1 => (p.gamma.shape, p.gamma.scale, f64::NAN),
                _ => (p.two_part.shape, p.two_part.scale, p.two_part.w.value),
            };
            a.push(pa.value);
            a_lo.push(pa.lo);
            a_hi.push(pa.hi);
            b.push(pb);
            w.push(pw);
            aic.push(p.aic[j]);
            ksd.push(p.ks[j]);
            ksp.push(p.ks_p[j]);
            pref.push(p.preferred == j);
        }
    }
    let cols = vec![
        Column::from(Series::new("point".into(), point)),
        Column::from(Series::new("component".into(), comp)),
        Column::from(Series::new("law".into(), law)),
        Column::from(Series::new("param_a".into(), a)),
        Column::from(Series::new("param_a_lo".into(), a_lo)),
        Column::from(Series::new("param_a_hi".into(), a_hi)),
        Column::from(Series::new("param_b".into(), b)),
        Column::from(Series::new("w".into(), w)),
        Column::from(Series::new("aic".into(), aic)),
        Column::from(Series::new("ks_statistic".into(), ksd)),
        Column::from(Series::new("ks_pvalue_neff".into(), ksp)),
        Column::from(Series::new("preferred".into(), pref)),
    ];
    let n = cols[0].len();
    DataFrame::new(n, cols).map_err(|e| ReportError::Table(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of 100 grains whose Σzz is a moving sum of four exponentials (correlation 0.75,
    /// 0.5, 0.25 at lags 1-3, none beyond; the marginal a Gamma of shape 4): the variance
    /// ratio of 10 neighbours is 1 + 2 (0.9 0.75 + 0.8 0.5 + 0.7 0.25) = 3.5, and the
    /// ensemble's own sums exceed 1.2 N mean about as often as the correlated Gamma says,
    /// far more often than 10 independent grains of that marginal would.
    #[test]
    fn correlated_neighbours_are_summed_as_measured() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let (d, width) = (0.01, 1.02);
        let (mut ex, mut x, mut depth, mut szz) = (vec![], vec![], vec![], vec![]);
        for g in 0..200u64 {
            let e: Vec<f64> = (0..103)
                .map(|_| -(1.0 - rng.random::<f64>()).ln())
                .collect();
            for i in 0..100 {
                ex.push(g as f64);
                x.push(-0.495 + i as f64 * d);
                depth.push(0.29);
                szz.push(e[i..i + 4].iter().sum());
            }
        }
        let col = |n: &str, v: Vec<f64>| Column::from(Series::new(n.into(), v));
        let stress = DataFrame::new(
            x.len(),
            vec![
                col("experiment", ex),
                col("x", x),
                col("depth", depth),
                col("szz", szz),
            ],
        )
        .unwrap();
        let r = reliability(
            &stress,
            &[("R".into(), 0.29)],
            &[],
            d,
            width,
            0.0,
            &[10],
            0.2,
        )
        .unwrap();
        let r = &r[0];
        assert!((r.variance_ratio - 3.5).abs() < 0.2, "{r:?}");
        assert!(r.windows > 10_000, "{r:?}");
        let (lo, hi) = (r.empirical.lo, r.empirical.hi);
        assert!(
            (r.correlated_gamma - r.empirical.value).abs() < 0.03,
            "correlated {} against empirical [{lo}, {hi}]",
            r.correlated_gamma
        );
        let independent = gamma_sf(40.0, 1.2);
        assert!(independent < lo, "independent {independent}: {r:?}");
    }
}
