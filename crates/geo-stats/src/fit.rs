//! Maximum-likelihood fits and goodness of fit of extensive-stress samples.
//!
//! Models: the exponential of normal extensive stresses (eq. 2), the normal and Laplace
//! candidates for shear components (both maximum-entropy: the study leaves the choice open),
//! and the ratio distribution of K0 (eq. 9). Each fit gives the log-likelihood and AIC, the
//! Kolmogorov-Smirnov statistic with its asymptotic p-value and a parametric-bootstrap
//! p-value (the asymptotic one is biased high when parameters are fitted: Lilliefors 1969),
//! a chi-square test on equiprobable bins, and for the exponential the Anderson-Darling
//! statistic (Stephens 1974).

use rand::{RngExt, SeedableRng, rngs::Xoshiro256PlusPlus};
use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};

use crate::StatsError;

/// A distribution family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Family {
    Exponential,
    Normal,
    Laplace,
    /// K = X / Z for independent exponentials: f(k) = c / (c + k)^2 (eq. 9), where
    /// c = mu_X / mu_Z is the **median** of K; the mean of K is infinite.
    K0Ratio,
}

impl Family {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "exponential" => Some(Family::Exponential),
            "normal" => Some(Family::Normal),
            "laplace" => Some(Family::Laplace),
            "k0ratio" => Some(Family::K0Ratio),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Family::Exponential => "exponential",
            Family::Normal => "normal",
            Family::Laplace => "laplace",
            Family::K0Ratio => "k0ratio",
        }
    }

    fn n_params(self) -> usize {
        match self {
            Family::Exponential | Family::K0Ratio => 1,
            Family::Normal | Family::Laplace => 2,
        }
    }
}

/// A fitted model: a family and its parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Model {
    pub family: Family,
    /// Exponential: mean. Normal: mean, sd. Laplace: location, scale. K0Ratio: c.
    pub a: f64,
    pub b: f64,
}

impl Model {
    pub fn cdf(&self, x: f64) -> f64 {
        match self.family {
            Family::Exponential => {
                if x <= 0.0 {
                    0.0
                } else {
                    1.0 - (-x / self.a).exp()
                }
            }
            Family::Normal => {
                0.5 * statrs::function::erf::erfc(-(x - self.a) / (self.b * 2f64.sqrt()))
            }
            Family::Laplace => {
                let z = (x - self.a) / self.b;
                if z < 0.0 {
                    0.5 * z.exp()
                } else {
                    1.0 - 0.5 * (-z).exp()
                }
            }
            Family::K0Ratio => {
                if x <= 0.0 {
                    0.0
                } else {
                    x / (x + self.a)
                }
            }
        }
    }

    pub fn ln_pdf(&self, x: f64) -> f64 {
        match self.family {
            Family::Exponential => {
                if x < 0.0 {
                    f64::NEG_INFINITY
                } else {
                    -self.a.ln() - x / self.a
                }
            }
            Family::Normal => {
                let z = (x - self.a) / self.b;
                -0.5 * z * z - self.b.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
            }
            Family::Laplace => -(2.0 * self.b).ln() - (x - self.a).abs() / self.b,
            Family::K0Ratio => {
                if x < 0.0 {
                    f64::NEG_INFINITY
                } else {
                    self.a.ln() - 2.0 * (self.a + x).ln()
                }
            }
        }
    }

    /// Quantile function.
    pub fn quantile(&self, p: f64) -> f64 {
        match self.family {
            Family::Exponential => -self.a * (1.0 - p).ln(),
            Family::Normal => {
                self.a - self.b * 2f64.sqrt() * statrs::function::erf::erfc_inv(2.0 * p)
            }
            Family::Laplace => {
                if p < 0.5 {
                    self.a + self.b * (2.0 * p).ln()
                } else {
                    self.a - self.b * (2.0 - 2.0 * p).ln()
                }
            }
            Family::K0Ratio => self.a * p / (1.0 - p),
        }
    }

    /// Fits `family` to `x` by maximum likelihood.
    pub fn fit(family: Family, x: &[f64]) -> Result<Model, StatsError> {
        let err = |m: String| StatsError::Sample {
            what: "fit",
            message: m,
        };
        if x.len() < 2 {
            return Err(err(format!("{} needs at least 2 values", family.name())));
        }
        if let Some(v) = x.iter().find(|v| !v.is_finite()) {
            return Err(err(format!("non-finite value {v}")));
        }
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        match family {
            Family::Exponential | Family::K0Ratio => {
                if let Some(v) = x.iter().find(|v| **v < 0.0) {
                    return Err(err(format!("{} needs values >= 0, got {v}", family.name())));
                }
                if mean <= 0.0 {
                    return Err(err("all values are zero".into()));
                }
            }
            _ => {}
        }
        Ok(match family {
            Family::Exponential => Model {
                family,
                a: mean,
                b: 0.0,
            },
            Family::Normal => {
                let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
                if var <= 0.0 {
                    return Err(err("all values are equal".into()));
                }
                Model {
                    family,
                    a: mean,
                    b: var.sqrt(),
                }
            }
            Family::Laplace => {
                let med = median(x);
                let b = x.iter().map(|v| (v - med).abs()).sum::<f64>() / n;
                if b <= 0.0 {
                    return Err(err("all values are equal".into()));
                }
                Model { family, a: med, b }
            }
            Family::K0Ratio => Model {
                family,
                a: fit_ratio_parameter(x),
                b: 0.0,
            },
        })
    }

    pub fn log_likelihood(&self, x: &[f64]) -> f64 {
        x.iter().map(|v| self.ln_pdf(*v)).sum()
    }

    fn sample(&self, n: usize, rng: &mut Xoshiro256PlusPlus) -> Vec<f64> {
        (0..n)
            .map(|_| {
                // Open interval (0, 1): no infinite quantile.
                let u = (rng.random::<f64>() + f64::EPSILON).min(1.0 - f64::EPSILON);
                self.quantile(u)
            })
            .collect()
    }
}

/// Median of a sample.
pub fn median(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// ML estimate of c in f(k) = c / (c + k)^2: the root of n / c = 2 sum 1 / (c + k_i), which
/// is unique (the left side minus the right decreases in c) and lies between the smallest and
/// the largest positive k. Bisection in log c.
fn fit_ratio_parameter(k: &[f64]) -> f64 {
    let n = k.len() as f64;
    let score = |c: f64| n / c - 2.0 * k.iter().map(|v| 1.0 / (c + v)).sum::<f64>();
    let pos: Vec<f64> = k.iter().copied().filter(|v| *v > 0.0).collect();
    let lo0 = pos.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi0 = pos.iter().cloned().fold(0.0, f64::max);
    let (mut lo, mut hi) = ((lo0 * 1e-3).ln(), (hi0 * 1e3).ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if score(mid.exp()) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// A fit with its goodness-of-fit figures.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FitReport {
    pub family: Family,
    pub n: usize,
    /// Sample mean and its confidence interval (exact chi-square for the exponential,
    /// Student t otherwise; NaN for the K0 ratio, whose mean is infinite).
    pub mean: f64,
    pub mean_ci: (f64, f64),
    pub median: f64,
    pub model: Model,
    pub log_likelihood: f64,
    pub aic: f64,
    pub ks_statistic: f64,
    pub ks_pvalue: f64,
    pub ks_pvalue_bootstrap: f64,
    /// Anderson-Darling A^2 (exponential only; NaN otherwise) and its bootstrap p-value.
    pub ad_statistic: f64,
    pub ad_pvalue_bootstrap: f64,
    pub chi2_statistic: f64,
    pub chi2_dof: usize,
    pub chi2_pvalue: f64,
}

/// Options of [`fit_report`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Confidence level of the mean's interval.
    pub level: f64,
    /// Parametric-bootstrap replicates (0: no bootstrap, p-values NaN).
    pub bootstrap: usize,
    pub seed: u64,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            level: 0.95,
            bootstrap: 200,
            seed: 1,
        }
    }
}

/// Fits `family` to `x` and tests the fit.
pub fn fit_report(family: Family, x: &[f64], opt: FitOptions) -> Result<FitReport, StatsError> {
    if !(opt.level > 0.0 && opt.level < 1.0) {
        return Err(StatsError::Sample {
            what: "fit",
            message: format!("confidence level {}: allowed 0 < level < 1", opt.level),
        });
    }
    let model = Model::fit(family, x)?;
    let n = x.len();
    let nf = n as f64;
    let mean = x.iter().sum::<f64>() / nf;
    let a = 0.5 * (1.0 - opt.level);
    let mean_ci = match family {
        Family::Exponential => {
            let chi = ChiSquared::new(2.0 * nf).map_err(|e| StatsError::Sample {
                what: "fit",
                message: e.to_string(),
            })?;
            (
                2.0 * nf * mean / chi.inverse_cdf(1.0 - a),
                2.0 * nf * mean / chi.inverse_cdf(a),
            )
        }
        Family::K0Ratio => (f64::NAN, f64::NAN),
        _ => {
            let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt();
            let t = StudentsT::new(0.0, 1.0, nf - 1.0)
                .map(|t| t.inverse_cdf(1.0 - a))
                .unwrap_or(1.96);
            (mean - t * sd / nf.sqrt(), mean + t * sd / nf.sqrt())
        }
    };
    let ll = model.log_likelihood(x);
    let ks = ks_statistic(x, |v| model.cdf(v));
    let ad = if family == Family::Exponential {
        anderson_darling(x, |v| model.cdf(v))
    } else {
        f64::NAN
    };
    let (ks_b, ad_b) = if opt.bootstrap > 0 {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(opt.seed);
        let (mut ks_hits, mut ad_hits) = (0usize, 0usize);
        for _ in 0..opt.bootstrap {
            let y = model.sample(n, &mut rng);
            let m = Model::fit(family, &y)?;
            if ks_statistic(&y, |v| m.cdf(v)) >= ks {
                ks_hits += 1;
            }
            if family == Family::Exponential && anderson_darling(&y, |v| m.cdf(v)) >= ad {
                ad_hits += 1;
            }
        }
        let b = opt.bootstrap as f64;
        (
            (ks_hits as f64 + 1.0) / (b + 1.0),
            if family == Family::Exponential {
                (ad_hits as f64 + 1.0) / (b + 1.0)
            } else {
                f64::NAN
            },
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    let (chi2, dof, chi2_p) = chi_square(x, &model);
    Ok(FitReport {
        family,
        n,
        mean: if family == Family::K0Ratio {
            f64::NAN
        } else {
            mean
        },
        mean_ci,
        median: median(x),
        model,
        log_likelihood: ll,
        aic: 2.0 * family.n_params() as f64 - 2.0 * ll,
        ks_statistic: ks,
        ks_pvalue: kolmogorov_pvalue(ks, n),
        ks_pvalue_bootstrap: ks_b,
        ad_statistic: ad,
        ad_pvalue_bootstrap: ad_b,
        chi2_statistic: chi2,
        chi2_dof: dof,
        chi2_pvalue: chi2_p,
    })
}

/// The one-sample KS statistic sup |F_n - F| of `x` against the CDF `cdf`.
pub fn ks_statistic(x: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let mut v: Vec<f64> = x.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    v.iter().enumerate().fold(0.0, |d, (i, &xi)| {
        let f = cdf(xi);
        d.max(f - i as f64 / n).max((i + 1) as f64 / n - f)
    })
}

/// Asymptotic p-value of the KS statistic `d` for a sample of `n` (Kolmogorov's series with
/// Stephens' small-sample correction, Numerical Recipes 3rd ed. section 14.3.3).
pub fn kolmogorov_pvalue(d: f64, n: usize) -> f64 {
    let sn = (n as f64).sqrt();
    let lambda = (sn + 0.12 + 0.11 / sn) * d;
    if lambda < 1e-3 {
        return 1.0;
    }
    let mut sum = 0.0;
    for k in 1..=200 {
        let k = k as f64;
        let term = 2.0 * (-1f64).powi(k as i32 - 1) * (-2.0 * k * k * lambda * lambda).exp();
        sum += term;
        if term.abs() < 1e-12 {
            break;
        }
    }
    sum.clamp(0.0, 1.0)
}

/// Anderson-Darling A^2 = -n - (1/n) sum (2i - 1) [ln F(x_i) + ln(1 - F(x_{n+1-i}))].
pub fn anderson_darling(x: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let mut v: Vec<f64> = x.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let f: Vec<f64> = v
        .iter()
        .map(|x| cdf(*x).clamp(1e-300, 1.0 - 1e-16))
        .collect();
    let s: f64 = (0..n)
        .map(|i| (2 * i + 1) as f64 * (f[i].ln() + (1.0 - f[n - 1 - i]).ln()))
        .sum();
    -(n as f64) - s / n as f64
}

/// Pearson's chi-square on k = max(5, ceil(2 n^0.4)) bins equiprobable under the model;
/// dof = k - 1 - fitted parameters.
pub fn chi_square(x: &[f64], model: &Model) -> (f64, usize, f64) {
    let n = x.len();
    let k = ((2.0 * (n as f64).powf(0.4)).ceil() as usize).max(5);
    let mut counts = vec![0usize; k];
    for v in x {
        let b = ((model.cdf(*v) * k as f64).floor() as usize).min(k - 1);
        counts[b] += 1;
    }
    let e = n as f64 / k as f64;
    let stat: f64 = counts.iter().map(|c| (*c as f64 - e).powi(2) / e).sum();
    let dof = k.saturating_sub(1 + model.family.n_params()).max(1);
    let p = ChiSquared::new(dof as f64)
        .map(|c| c.sf(stat))
        .unwrap_or(f64::NAN);
    (stat, dof, p)
}

/// Exponential fit of a positive sample (eq. 2 of the study): a shortcut for the common case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentialFit {
    pub n: usize,
    pub mean: f64,
    pub mean_ci: (f64, f64),
    pub ks_statistic: f64,
    pub ks_pvalue: f64,
}

/// Fits an exponential to `x` with a `level` (e.g. 0.95) confidence interval of the mean.
pub fn exponential(x: &[f64], level: f64) -> Result<ExponentialFit, StatsError> {
    let r = fit_report(
        Family::Exponential,
        x,
        FitOptions {
            level,
            bootstrap: 0,
            seed: 0,
        },
    )?;
    Ok(ExponentialFit {
        n: r.n,
        mean: r.mean,
        mean_ci: r.mean_ci,
        ks_statistic: r.ks_statistic,
        ks_pvalue: r.ks_pvalue,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exponential quantiles at evenly spaced probabilities: a sample with no noise.
    fn exp_quantiles(mean: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| -mean * (1.0 - (i as f64 + 0.5) / n as f64).ln())
            .collect()
    }

    #[test]
    fn fit_recovers_the_mean_and_accepts_its_own_distribution() {
        let x = exp_quantiles(0.2, 1812);
        let f = exponential(&x, 0.95).unwrap();
        assert!((f.mean / 0.2 - 1.0).abs() < 0.01);
        assert!(f.mean_ci.0 < 0.2 && 0.2 < f.mean_ci.1);
        // The CI of an exponential mean at n = 1812 is about +-4.6 %.
        assert!(
            (f.mean_ci.1 / f.mean - 1.0 - 0.047).abs() < 0.005,
            "{:?}",
            f.mean_ci
        );
        assert!(f.ks_pvalue > 0.5, "p = {}", f.ks_pvalue);
    }

    #[test]
    fn kolmogorov_pvalue_matches_tables() {
        // Large-n critical values: P(sqrt(n) D > 1.36) = 0.05, > 1.63 = 0.01.
        let n = 1_000_000;
        let p05 = kolmogorov_pvalue(1.358 / (n as f64).sqrt(), n);
        let p01 = kolmogorov_pvalue(1.628 / (n as f64).sqrt(), n);
        assert!((p05 - 0.05).abs() < 1e-3, "{p05}");
        assert!((p01 - 0.01).abs() < 5e-4, "{p01}");
    }

    #[test]
    fn quantile_inverts_cdf() {
        for m in [
            Model {
                family: Family::Exponential,
                a: 0.3,
                b: 0.0,
            },
            Model {
                family: Family::Normal,
                a: -1.0,
                b: 2.0,
            },
            Model {
                family: Family::Laplace,
                a: 0.5,
                b: 0.2,
            },
            Model {
                family: Family::K0Ratio,
                a: 0.8,
                b: 0.0,
            },
        ] {
            for p in [0.01, 0.3, 0.5, 0.77, 0.99] {
                let q = m.quantile(p);
                assert!((m.cdf(q) - p).abs() < 1e-9, "{m:?} p={p}");
            }
        }
    }

    #[test]
    fn anderson_darling_of_a_perfect_sample_is_small() {
        let x = exp_quantiles(1.0, 1000);
        let a = anderson_darling(&x, |v| 1.0 - (-v).exp());
        assert!(a < 0.1, "{a}");
    }

    #[test]
    fn bad_samples_are_refused() {
        assert!(exponential(&[1.0], 0.95).is_err());
        assert!(exponential(&[1.0, -1.0], 0.95).is_err());
        assert!(exponential(&[1.0, f64::NAN], 0.95).is_err());
        assert!(Model::fit(Family::Normal, &[2.0, 2.0]).is_err());
    }
}

/// The two-sample Kolmogorov-Smirnov statistic sup |F_a - F_b| (the distance between two
/// empirical distributions).
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    let mut x = a.to_vec();
    let mut y = b.to_vec();
    x.sort_by(f64::total_cmp);
    y.sort_by(f64::total_cmp);
    let (na, nb) = (x.len() as f64, y.len() as f64);
    let (mut i, mut j, mut d) = (0usize, 0usize, 0.0f64);
    while i < x.len() && j < y.len() {
        let v = x[i].min(y[j]);
        while i < x.len() && x[i] <= v {
            i += 1;
        }
        while j < y.len() && y[j] <= v {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    d
}

#[cfg(test)]
mod two_sample_tests {
    use super::*;

    #[test]
    fn two_sample_statistic() {
        let a: Vec<f64> = (0..100).map(|i| i as f64).collect();
        assert_eq!(ks_two_sample(&a, &a), 0.0);
        let b: Vec<f64> = (50..150).map(|i| i as f64).collect();
        assert!((ks_two_sample(&a, &b) - 0.5).abs() < 1e-12);
    }
}
