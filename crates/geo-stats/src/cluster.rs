//! Statistics of samples clustered by experiment.
//!
//! Samples taken at many points of one packing share that packing (its porosity, its force
//! network), so they are not independent: an interval that treats them as independent is
//! too narrow. Every interval and test here treats the experiment as the unit:
//!
//! - the **mean** gets the cluster-robust (CR1) standard error, `V = G / (G - 1) sum_g
//!   (sum_{i in g} (x_i - mean))^2 / n^2` over G experiments and n samples, with a Student t
//!   on G - 1 degrees of freedom (Cameron and Miller, "A practitioner's guide to
//!   cluster-robust inference", J. Human Resources 50, 2015, sec. II-III); with equal cluster
//!   sizes this is the t interval of the experiment means, exact for normal data;
//! - any other statistic (quantiles, tail probabilities, CV) gets a BCa bootstrap interval
//!   that resamples whole experiments (Davison and Hinkley, "Bootstrap methods and their
//!   application", 1997, sec. 3.8 and 5.3), with the jackknife over experiments for its
//!   acceleration;
//! - two ensembles are compared by permuting whole experiments between them (Good,
//!   "Permutation tests", 2000): exact in level whatever the within-experiment dependence;
//! - the **effective sample size** is `s^2 / V`, the number of independent samples that
//!   would give the mean the same variance (Kish's design effect, inverted).
//!
//! Verified by coverage on synthetic clustered data (`tests/cluster_coverage.rs`): over 1000
//! replications the naive interval under-covers and these cover 95 +- 2 %.

use rand::rngs::Xoshiro256PlusPlus as StdRng;
use rand::{RngExt, SeedableRng};
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::StatsError;

/// A statistic with its interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
}

impl Estimate {
    fn nan() -> Self {
        Self {
            value: f64::NAN,
            lo: f64::NAN,
            hi: f64::NAN,
        }
    }
    /// Whether the interval holds `v`.
    pub fn holds(&self, v: f64) -> bool {
        v >= self.lo && v <= self.hi
    }
}

/// Samples grouped by experiment: `groups[g]` holds experiment g's finite values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Clustered {
    pub groups: Vec<Vec<f64>>,
}

impl Clustered {
    /// Groups `values` by the parallel `experiment` labels (order of first appearance);
    /// non-finite values are dropped, experiments left empty are dropped.
    pub fn new(values: &[f64], experiment: &[u64]) -> Self {
        let mut index = std::collections::HashMap::new();
        let mut groups: Vec<Vec<f64>> = Vec::new();
        for (&v, &e) in values.iter().zip(experiment) {
            if !v.is_finite() {
                continue;
            }
            let g = *index.entry(e).or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
            groups[g].push(v);
        }
        Self { groups }
    }

    /// Experiments G.
    pub fn experiments(&self) -> usize {
        self.groups.len()
    }

    /// Samples n.
    pub fn samples(&self) -> usize {
        self.groups.iter().map(Vec::len).sum()
    }

    /// All samples in one slice.
    pub fn pooled(&self) -> Vec<f64> {
        self.groups.iter().flatten().copied().collect()
    }

    pub fn mean(&self) -> f64 {
        let n = self.samples();
        if n == 0 {
            return f64::NAN;
        }
        self.groups.iter().flatten().sum::<f64>() / n as f64
    }

    /// Cluster-robust (CR1) variance of the pooled mean; NaN with fewer than 2 experiments.
    pub fn mean_variance(&self) -> f64 {
        let g = self.experiments();
        let n = self.samples() as f64;
        if g < 2 {
            return f64::NAN;
        }
        let m = self.mean();
        let s: f64 = self
            .groups
            .iter()
            .map(|x| x.iter().map(|v| v - m).sum::<f64>().powi(2))
            .sum();
        g as f64 / (g as f64 - 1.0) * s / (n * n)
    }

    /// The pooled mean with its cluster-robust t interval at `level`.
    pub fn mean_interval(&self, level: f64) -> Estimate {
        let g = self.experiments();
        let v = self.mean_variance();
        if g < 2 || !v.is_finite() {
            return Estimate {
                value: self.mean(),
                ..Estimate::nan()
            };
        }
        let t = t_quantile(level, (g - 1) as f64);
        let m = self.mean();
        let h = t * v.sqrt();
        Estimate {
            value: m,
            lo: m - h,
            hi: m + h,
        }
    }

    /// Effective sample size s^2 / V (s^2 the ordinary sample variance): n for independent
    /// samples, near G when samples of one experiment are alike, above n when they are
    /// anti-correlated.
    pub fn effective_size(&self) -> f64 {
        let x = self.pooled();
        let n = x.len();
        if n < 2 {
            return n as f64;
        }
        let m = self.mean();
        let s2 = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1) as f64;
        let v = self.mean_variance();
        if v > 0.0 && v.is_finite() {
            s2 / v
        } else {
            f64::NAN
        }
    }

    /// One bootstrap replicate: G experiments drawn with replacement, pooled into `buf`.
    fn resample_into(&self, rng: &mut StdRng, buf: &mut Vec<f64>) {
        buf.clear();
        let g = self.groups.len();
        for _ in 0..g {
            buf.extend_from_slice(&self.groups[rng.random_range(0..g)]);
        }
    }
}

/// The fraction k / n of independent experiments with a property (a footing that reached
/// its load, a packing that held it), with the Wilson score interval at `level` (Wilson,
/// JASA 22, 1927; Agresti and Coull, Am. Stat. 52, 1998: near nominal coverage down to k = 0
/// or n, where the Wald interval collapses). Checked against Agresti and Coull's table
/// (unit test).
pub fn proportion(k: usize, n: usize, level: f64) -> Estimate {
    use statrs::distribution::Normal;
    if n == 0 || k > n {
        return Estimate::nan();
    }
    let z = Normal::new(0.0, 1.0)
        .map(|d| d.inverse_cdf(0.5 + 0.5 * level))
        .unwrap_or(f64::NAN);
    let (nf, p) = (n as f64, k as f64 / n as f64);
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * nf)) / (1.0 + z2 / nf);
    let half = z / (1.0 + z2 / nf) * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    Estimate {
        value: p,
        lo: (centre - half).max(0.0),
        hi: (centre + half).min(1.0),
    }
}

/// The Student t quantile (1 + level) / 2 with `dof` degrees of freedom.
fn t_quantile(level: f64, dof: f64) -> f64 {
    StudentsT::new(0.0, 1.0, dof)
        .map(|t| t.inverse_cdf(0.5 + 0.5 * level))
        .unwrap_or(f64::NAN)
}

fn percentile_interval(mut reps: Vec<f64>, value: f64, level: f64) -> Estimate {
    reps.retain(|v| v.is_finite());
    if reps.is_empty() {
        return Estimate {
            value,
            ..Estimate::nan()
        };
    }
    reps.sort_by(f64::total_cmp);
    let a = 0.5 * (1.0 - level);
    Estimate {
        value,
        lo: quantile_sorted(&reps, a),
        hi: quantile_sorted(&reps, 1.0 - a),
    }
}

/// Options of the resampling procedures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resampling {
    /// Replicates (bootstrap) or permutations.
    pub reps: usize,
    pub seed: u64,
    /// Confidence level of the intervals.
    pub level: f64,
}

impl Default for Resampling {
    fn default() -> Self {
        Self {
            reps: 999,
            seed: 1,
            level: 0.95,
        }
    }
}

/// The ratio of two means, sum x / sum z over paired samples grouped by `experiment`, with
/// its cluster-robust interval: the ratio estimator's linearised variance over clusters,
/// V = G / (G - 1) sum_g (x_g - R z_g)^2 / (sum z)^2 with x_g, z_g the experiments' sums
/// (Cochran, *Sampling Techniques*, 3rd ed. 1977, sec. 6.3 and 11.7), and t on G - 1 dof.
/// Verified against the bootstrap of whole experiments in the tests.
pub fn ratio_of_means(x: &[f64], z: &[f64], experiment: &[u64], level: f64) -> Estimate {
    let mut sums: std::collections::BTreeMap<u64, (f64, f64)> = Default::default();
    for ((a, b), e) in x.iter().zip(z).zip(experiment) {
        let s = sums.entry(*e).or_default();
        s.0 += a;
        s.1 += b;
    }
    let (sx, sz) = sums
        .values()
        .fold((0.0, 0.0), |a, v| (a.0 + v.0, a.1 + v.1));
    let r = sx / sz;
    let g = sums.len();
    if g < 2 || sz == 0.0 {
        return Estimate {
            value: r,
            ..Estimate::nan()
        };
    }
    let gf = g as f64;
    let v =
        gf / (gf - 1.0) * sums.values().map(|(a, b)| (a - r * b).powi(2)).sum::<f64>() / (sz * sz);
    let h = t_quantile(level, gf - 1.0) * v.sqrt();
    Estimate {
        value: r,
        lo: r - h,
        hi: r + h,
    }
}

/// `stat` of the pooled samples with its experiment-level percentile bootstrap interval.
pub fn bootstrap(
    data: &Clustered,
    stat: &dyn Fn(&[f64]) -> f64,
    opt: Resampling,
) -> Result<Estimate, StatsError> {
    Ok(bootstrap_many(data, &|x| vec![stat(x)], opt)?[0])
}

/// Several statistics of one resample at once (`stats` returns them in a fixed order), each
/// with its experiment-level percentile bootstrap interval: one sort serves all quantiles.
pub fn bootstrap_many(
    data: &Clustered,
    stats: &dyn Fn(&[f64]) -> Vec<f64>,
    opt: Resampling,
) -> Result<Vec<Estimate>, StatsError> {
    need_experiments(data, 2)?;
    let values = stats(&data.pooled());
    let mut rng = StdRng::seed_from_u64(opt.seed);
    let mut buf = Vec::with_capacity(data.samples() * 2);
    let mut reps = vec![Vec::with_capacity(opt.reps); values.len()];
    for _ in 0..opt.reps {
        data.resample_into(&mut rng, &mut buf);
        for (r, v) in reps.iter_mut().zip(stats(&buf)) {
            r.push(v);
        }
    }
    // Jackknife over experiments (each left out once) for BCa's acceleration.
    let g = data.groups.len();
    let mut jack = vec![Vec::with_capacity(g); values.len()];
    for leave in 0..g {
        buf.clear();
        for (k, grp) in data.groups.iter().enumerate() {
            if k != leave {
                buf.extend_from_slice(grp);
            }
        }
        for (j, v) in jack.iter_mut().zip(stats(&buf)) {
            j.push(v);
        }
    }
    Ok(values
        .iter()
        .zip(reps)
        .zip(jack)
        .map(|((&v, r), j)| bca_interval(r, &j, v, opt.level))
        .collect())
}

/// The bias-corrected and accelerated (BCa) percentile interval (Efron, JASA 82, 1987;
/// Davison and Hinkley sec. 5.3.2) from the bootstrap replicates `reps` and the jackknife
/// values `jack` (one per experiment left out): second-order accurate where the plain
/// percentile interval under-covers a skewed statistic from a few dozen experiments.
fn bca_interval(mut reps: Vec<f64>, jack: &[f64], value: f64, level: f64) -> Estimate {
    use statrs::distribution::Normal;
    reps.retain(|v| v.is_finite());
    let jack: Vec<f64> = jack.iter().copied().filter(|v| v.is_finite()).collect();
    let Ok(n) = Normal::new(0.0, 1.0) else {
        return percentile_interval(reps, value, level);
    };
    if reps.is_empty() || jack.len() < 2 || !value.is_finite() {
        return percentile_interval(reps, value, level);
    }
    reps.sort_by(f64::total_cmp);
    let b = reps.len() as f64;
    let below = reps.iter().filter(|&&r| r < value).count() as f64;
    let ties = reps.iter().filter(|&&r| r == value).count() as f64;
    let p0 = ((below + 0.5 * ties) / b).clamp(0.5 / b, 1.0 - 0.5 / b);
    let z0 = n.inverse_cdf(p0);
    let mj = jack.iter().sum::<f64>() / jack.len() as f64;
    let (s2, s3) = jack.iter().fold((0.0, 0.0), |(a, c), &v| {
        let d = mj - v;
        (a + d * d, c + d * d * d)
    });
    let acc = if s2 > 0.0 {
        s3 / (6.0 * s2.powf(1.5))
    } else {
        0.0
    };
    let at = |alpha: f64| {
        let z = n.inverse_cdf(alpha);
        let q = n.cdf(z0 + (z0 + z) / (1.0 - acc * (z0 + z)));
        quantile_sorted(&reps, if q.is_finite() { q } else { alpha })
    };
    let a = 0.5 * (1.0 - level);
    Estimate {
        value,
        lo: at(a),
        hi: at(1.0 - a),
    }
}

/// `stat(a) - stat(b)` with the percentile interval of independent experiment-level
/// bootstraps of the two ensembles.
pub fn bootstrap_difference(
    a: &Clustered,
    b: &Clustered,
    stat: &dyn Fn(&[f64]) -> f64,
    opt: Resampling,
) -> Result<Estimate, StatsError> {
    Ok(bootstrap_difference_many(a, b, &|x| vec![stat(x)], opt)?[0])
}

/// `bootstrap_many` for the differences `stats(a) - stats(b)` of two ensembles.
pub fn bootstrap_difference_many(
    a: &Clustered,
    b: &Clustered,
    stats: &dyn Fn(&[f64]) -> Vec<f64>,
    opt: Resampling,
) -> Result<Vec<Estimate>, StatsError> {
    need_experiments(a, 2)?;
    need_experiments(b, 2)?;
    let diff = |x: Vec<f64>, y: Vec<f64>| x.iter().zip(&y).map(|(p, q)| p - q).collect();
    let values: Vec<f64> = diff(stats(&a.pooled()), stats(&b.pooled()));
    let mut rng = StdRng::seed_from_u64(opt.seed);
    let (mut ba, mut bb) = (Vec::new(), Vec::new());
    let mut reps = vec![Vec::with_capacity(opt.reps); values.len()];
    for _ in 0..opt.reps {
        a.resample_into(&mut rng, &mut ba);
        b.resample_into(&mut rng, &mut bb);
        let d: Vec<f64> = diff(stats(&ba), stats(&bb));
        for (r, v) in reps.iter_mut().zip(d) {
            r.push(v);
        }
    }
    Ok(values
        .iter()
        .zip(reps)
        .map(|(&v, r)| percentile_interval(r, v, opt.level))
        .collect())
}

/// Difference of the pooled means with the cluster-robust interval of each (Welch's
/// degrees of freedom on the experiment counts).
pub fn mean_difference(a: &Clustered, b: &Clustered, level: f64) -> Estimate {
    let (va, vb) = (a.mean_variance(), b.mean_variance());
    let d = a.mean() - b.mean();
    let v = va + vb;
    if !v.is_finite() {
        return Estimate {
            value: d,
            ..Estimate::nan()
        };
    }
    let (ga, gb) = ((a.experiments() - 1) as f64, (b.experiments() - 1) as f64);
    let dof = v * v / (va * va / ga + vb * vb / gb);
    let h = t_quantile(level, dof.max(1.0)) * v.sqrt();
    Estimate {
        value: d,
        lo: d - h,
        hi: d + h,
    }
}

/// A permutation test of two ensembles: `stat(a, b)` (larger = more different) against its
/// distribution when whole experiments are shuffled between the two. Returns the
/// statistic and the p-value (1 + #{perm >= observed}) / (1 + reps).
pub fn permutation_test(
    a: &Clustered,
    b: &Clustered,
    stat: &dyn Fn(&[f64], &[f64]) -> f64,
    opt: Resampling,
) -> Result<(f64, f64), StatsError> {
    need_experiments(a, 1)?;
    need_experiments(b, 1)?;
    let observed = stat(&a.pooled(), &b.pooled());
    let all: Vec<&Vec<f64>> = a.groups.iter().chain(&b.groups).collect();
    let ga = a.groups.len();
    let mut order: Vec<usize> = (0..all.len()).collect();
    let mut rng = StdRng::seed_from_u64(opt.seed);
    let (mut xa, mut xb) = (Vec::new(), Vec::new());
    let mut above = 0usize;
    for _ in 0..opt.reps {
        // Fisher-Yates: the first ga experiments of the shuffle play ensemble a.
        for i in (1..order.len()).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
        xa.clear();
        xb.clear();
        for (k, &g) in order.iter().enumerate() {
            if k < ga {
                xa.extend_from_slice(all[g]);
            } else {
                xb.extend_from_slice(all[g]);
            }
        }
        if stat(&xa, &xb) >= observed {
            above += 1;
        }
    }
    Ok((observed, (1 + above) as f64 / (1 + opt.reps) as f64))
}

fn need_experiments(d: &Clustered, k: usize) -> Result<(), StatsError> {
    if d.experiments() < k {
        return Err(StatsError::Sample {
            what: "experiment-level resampling",
            message: format!(
                "needs at least {k} experiments with finite samples, has {}",
                d.experiments()
            ),
        });
    }
    Ok(())
}

/// Two-sample Kolmogorov-Smirnov distance sup |F_a - F_b| of the finite values.
pub fn ks_distance(a: &[f64], b: &[f64]) -> f64 {
    let finite = |v: &[f64]| {
        v.iter()
            .copied()
            .filter(|x| x.is_finite())
            .collect::<Vec<_>>()
    };
    crate::fit::ks_two_sample(&finite(a), &finite(b))
}

/// KS distance between the two samples each divided by its own mean: a test of the shape
/// of the distributions (CV, tails) whatever their scale.
pub fn ks_distance_scaled(a: &[f64], b: &[f64]) -> f64 {
    let scale = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
        v.iter().map(|x| x / m).collect::<Vec<f64>>()
    };
    ks_distance(&scale(a), &scale(b))
}

/// Linear-interpolation quantile (Hyndman and Fan's type 7, numpy's default) of sorted data.
pub fn quantile_sorted(x: &[f64], q: f64) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let h = (x.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    x[lo] + (h - lo as f64) * (x[hi] - x[lo])
}

/// Quantile q of unsorted data.
pub fn quantile(x: &[f64], q: f64) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    quantile_sorted(&v, q)
}

/// Mean of the data.
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Coefficient of variation sd / mean (sd with n - 1).
pub fn cv(x: &[f64]) -> f64 {
    let n = x.len();
    if n < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    let s2 = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1) as f64;
    s2.sqrt() / m
}

/// Fraction of the samples above k times their own mean, P(S > k mean).
pub fn exceed_mean(x: &[f64], k: f64) -> f64 {
    let t = k * mean(x);
    x.iter().filter(|&&v| v > t).count() as f64 / x.len() as f64
}

/// The distribution summary an engineer reads, in [`DISTRIBUTION`]'s order: mean, CV,
/// quantiles 0.5 / 0.9 / 0.99, P(S > 2 mean), P(S > 3 mean). One sort serves them all.
pub fn distribution(x: &[f64]) -> Vec<f64> {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    vec![
        mean(&v),
        cv(&v),
        quantile_sorted(&v, 0.5),
        quantile_sorted(&v, 0.9),
        quantile_sorted(&v, 0.99),
        exceed_mean(&v, 2.0),
        exceed_mean(&v, 3.0),
    ]
}

/// Names of [`distribution`]'s statistics.
pub const DISTRIBUTION: [&str; 7] = [
    "mean",
    "cv",
    "q50",
    "q90",
    "q99",
    "p_gt_2mean",
    "p_gt_3mean",
];

#[cfg(test)]
mod ratio_tests {
    use super::*;

    /// The ratio estimator's interval agrees with the bootstrap of whole experiments: 60
    /// experiments of 19 pairs whose scale varies from experiment to experiment.
    #[test]
    fn the_ratio_of_means_interval_matches_the_experiment_bootstrap() {
        let mut rng = StdRng::seed_from_u64(3);
        let (mut x, mut z, mut ex) = (Vec::new(), Vec::new(), Vec::new());
        for g in 0..60u64 {
            let scale = 0.5 + rng.random::<f64>();
            for _ in 0..19 {
                z.push(-scale * (1.0 - rng.random::<f64>()).ln());
                x.push(-0.8 * scale * (1.0 - rng.random::<f64>()).ln());
                ex.push(g);
            }
        }
        let e = ratio_of_means(&x, &z, &ex, 0.95);
        assert!((e.value - 0.8).abs() < 0.1, "{e:?}");
        // The bootstrap: resample experiments, recompute the ratio.
        let groups: Vec<Vec<usize>> = (0..60u64)
            .map(|g| (0..ex.len()).filter(|&k| ex[k] == g).collect())
            .collect();
        let mut reps: Vec<f64> = (0..2000)
            .map(|_| {
                let (mut a, mut b) = (0.0, 0.0);
                for _ in 0..60 {
                    for &k in &groups[rng.random_range(0..60)] {
                        a += x[k];
                        b += z[k];
                    }
                }
                a / b
            })
            .collect();
        reps.sort_by(f64::total_cmp);
        let (blo, bhi) = (reps[50], reps[1949]);
        let (w, bw) = (e.hi - e.lo, bhi - blo);
        assert!(
            (w / bw - 1.0).abs() < 0.15,
            "delta {w} against bootstrap {bw}"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wilson_interval_matches_its_textbook_values() {
        // 95 %: 8 of 10 gives [0.490, 0.943]; 0 of 200 gives [0, 0.0188].
        let e = proportion(8, 10, 0.95);
        assert!(
            (e.lo - 0.4902).abs() < 1e-3 && (e.hi - 0.9433).abs() < 1e-3,
            "{e:?}"
        );
        let e = proportion(0, 200, 0.95);
        assert!(e.lo == 0.0 && (e.hi - 0.01884).abs() < 1e-4, "{e:?}");
        assert!(proportion(3, 2, 0.95).value.is_nan());
    }

    #[test]
    fn equal_clusters_give_the_t_interval_of_cluster_means() {
        let groups = vec![vec![1.0, 2.0], vec![4.0, 6.0], vec![0.0, 1.0]];
        let c = Clustered { groups };
        let means = [1.5, 5.0, 0.5];
        let m = means.iter().sum::<f64>() / 3.0;
        let s2 = means.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 2.0;
        let want = t_quantile(0.95, 2.0) * (s2 / 3.0).sqrt();
        let e = c.mean_interval(0.95);
        assert!((e.value - m).abs() < 1e-12);
        assert!((e.hi - e.value - want).abs() < 1e-12, "{e:?} {want}");
    }

    #[test]
    fn grouping_drops_non_finite_values_and_keeps_order() {
        let c = Clustered::new(&[1.0, f64::NAN, 2.0, 3.0], &[7, 7, 3, 7]);
        assert_eq!(c.groups, vec![vec![1.0, 3.0], vec![2.0]]);
        assert_eq!((c.experiments(), c.samples()), (2, 3));
    }

    #[test]
    fn ks_distance_of_known_samples() {
        assert_eq!(ks_distance(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]), 0.0);
        assert_eq!(ks_distance(&[1.0, 2.0], &[3.0, 4.0]), 1.0);
        // F_a(2) = 2/3 against F_b(2) = 1/3.
        assert!((ks_distance(&[1.0, 2.0, 5.0], &[2.0, 3.0, 4.0]) - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(ks_distance_scaled(&[1.0, 2.0], &[10.0, 20.0]), 0.0);
    }

    #[test]
    fn quantiles_match_numpy() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&x, 0.5), 2.5);
        assert!((quantile(&x, 0.9) - 3.7).abs() < 1e-12);
        assert_eq!(exceed_mean(&x, 1.0), 0.5);
    }

    #[test]
    fn permutation_of_identical_ensembles_is_not_significant() {
        let mk = |off: u64| Clustered {
            groups: (0..20)
                .map(|g| (0..5).map(|i| ((g * 5 + i + off) % 7) as f64).collect())
                .collect(),
        };
        let (d, p) = permutation_test(&mk(0), &mk(0), &ks_distance, Resampling::default()).unwrap();
        assert_eq!(d, 0.0);
        assert_eq!(p, 1.0);
        let far = Clustered {
            groups: mk(0)
                .groups
                .iter()
                .map(|g| g.iter().map(|v| v + 10.0).collect())
                .collect(),
        };
        let (_, p) = permutation_test(&mk(0), &far, &ks_distance, Resampling::default()).unwrap();
        assert!(p <= 0.002, "{p}");
    }
}
