//! Maximum-likelihood fits and goodness of fit.

use statrs::distribution::{ChiSquared, ContinuousCDF};

use crate::StatsError;

/// Exponential fit of a positive sample (eq. 2 of paper.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentialFit {
    pub n: usize,
    /// Maximum-likelihood mean (the sample mean).
    pub mean: f64,
    /// Exact confidence interval of the mean: 2 n xbar / mu ~ chi^2(2n).
    pub mean_ci: (f64, f64),
    /// Kolmogorov-Smirnov statistic against Exp(mean) and its asymptotic p-value
    /// (biased high because the mean is fitted: see the parametric bootstrap of issue 4).
    pub ks_statistic: f64,
    pub ks_pvalue: f64,
}

/// Fits an exponential to `x` with a `level` (e.g. 0.95) confidence interval of the mean.
pub fn exponential(x: &[f64], level: f64) -> Result<ExponentialFit, StatsError> {
    let err = |m: &str| StatsError::Sample {
        what: "exponential fit",
        message: m.to_string(),
    };
    if x.len() < 2 {
        return Err(err("needs at least 2 values"));
    }
    if x.iter().any(|v| !v.is_finite() || *v < 0.0) {
        return Err(err("values must be finite and >= 0"));
    }
    if !(level > 0.0 && level < 1.0) {
        return Err(err("confidence level must be in (0, 1)"));
    }
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    if mean <= 0.0 {
        return Err(err("all values are zero"));
    }
    let chi = ChiSquared::new(2.0 * n as f64).map_err(|e| err(&e.to_string()))?;
    let a = 0.5 * (1.0 - level);
    let lo = 2.0 * n as f64 * mean / chi.inverse_cdf(1.0 - a);
    let hi = 2.0 * n as f64 * mean / chi.inverse_cdf(a);
    let ks_statistic = ks_statistic(x, |v| 1.0 - (-v / mean).exp());
    Ok(ExponentialFit {
        n,
        mean,
        mean_ci: (lo, hi),
        ks_statistic,
        ks_pvalue: kolmogorov_pvalue(ks_statistic, n),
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
    fn fit_rejects_a_uniform_sample() {
        let x: Vec<f64> = (0..1812).map(|i| (i as f64 + 0.5) / 1812.0).collect();
        let f = exponential(&x, 0.95).unwrap();
        assert!(f.ks_pvalue < 1e-6, "p = {}", f.ks_pvalue);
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
    fn bad_samples_are_refused() {
        assert!(exponential(&[1.0], 0.95).is_err());
        assert!(exponential(&[1.0, -1.0], 0.95).is_err());
        assert!(exponential(&[1.0, f64::NAN], 0.95).is_err());
    }
}
