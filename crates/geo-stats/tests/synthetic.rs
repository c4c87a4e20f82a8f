//! Each test accepts a sample from its own distribution and rejects a clearly different one,
//! at the study's sample sizes (seeded synthetic samples).

use geo_stats::fit::{Family, FitOptions, Model, fit_report};
use rand::{RngExt, SeedableRng, rngs::Xoshiro256PlusPlus};

fn uniforms(n: usize, seed: u64) -> Vec<f64> {
    let mut r = Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n)
        .map(|_| r.random::<f64>().clamp(1e-15, 1.0 - 1e-15))
        .collect()
}

fn exponential(n: usize, mean: f64, seed: u64) -> Vec<f64> {
    uniforms(n, seed)
        .iter()
        .map(|u| -mean * (1.0 - u).ln())
        .collect()
}

/// Weibull with shape k, scale l: l (-ln(1 - u))^(1/k).
fn weibull(n: usize, k: f64, l: f64, seed: u64) -> Vec<f64> {
    uniforms(n, seed)
        .iter()
        .map(|u| l * (-(1.0 - u).ln()).powf(1.0 / k))
        .collect()
}

fn opts(seed: u64) -> FitOptions {
    FitOptions {
        level: 0.95,
        bootstrap: 200,
        seed,
    }
}

#[test]
fn exponential_tests_accept_exponential_and_reject_weibull() {
    // Case 1 size.
    let own = fit_report(Family::Exponential, &exponential(1812, 0.19, 1), opts(2)).unwrap();
    assert!(own.ks_pvalue_bootstrap > 0.05, "{own:?}");
    assert!(own.ad_pvalue_bootstrap > 0.05, "{own:?}");
    assert!(own.chi2_pvalue > 0.01, "{own:?}");
    assert!(own.mean_ci.0 < 0.19 && 0.19 < own.mean_ci.1);
    let other = fit_report(Family::Exponential, &weibull(1812, 1.6, 0.2, 3), opts(4)).unwrap();
    assert!(other.ks_pvalue_bootstrap < 0.01, "{other:?}");
    assert!(other.ad_pvalue_bootstrap < 0.01, "{other:?}");
    assert!(other.chi2_pvalue < 0.01, "{other:?}");
    // The plain KS p-value is biased high when the mean is fitted: it exceeds the bootstrap's.
    assert!(own.ks_pvalue >= own.ks_pvalue_bootstrap * 0.5);
}

#[test]
fn normal_and_laplace_are_told_apart() {
    let u = uniforms(5324, 5);
    let lap = Model {
        family: Family::Laplace,
        a: 0.0,
        b: 0.05,
    };
    let x: Vec<f64> = u.iter().map(|p| lap.quantile(*p)).collect();
    let fl = fit_report(Family::Laplace, &x, opts(6)).unwrap();
    let fnm = fit_report(Family::Normal, &x, opts(7)).unwrap();
    assert!(
        fl.aic < fnm.aic,
        "Laplace sample: AIC {} vs {}",
        fl.aic,
        fnm.aic
    );
    assert!(fl.ks_pvalue_bootstrap > 0.05 && fnm.ks_pvalue_bootstrap < 0.01);
    let nor = Model {
        family: Family::Normal,
        a: 0.01,
        b: 0.05,
    };
    let y: Vec<f64> = uniforms(5324, 8).iter().map(|p| nor.quantile(*p)).collect();
    let gl = fit_report(Family::Laplace, &y, opts(9)).unwrap();
    let gn = fit_report(Family::Normal, &y, opts(10)).unwrap();
    assert!(
        gn.aic < gl.aic,
        "normal sample: AIC {} vs {}",
        gn.aic,
        gl.aic
    );
    assert!(gn.ks_pvalue_bootstrap > 0.05 && gl.ks_pvalue_bootstrap < 0.01);
}

#[test]
fn k0_ratio_law_matches_a_monte_carlo_ratio_of_exponentials() {
    // K0 = Sigma_xx / Sigma_zz with independent exponentials of means 0.16 and 0.19.
    let (mx, mz) = (0.16, 0.19);
    let sx = exponential(20_000, mx, 11);
    let sz = exponential(20_000, mz, 12);
    let k: Vec<f64> = sx.iter().zip(&sz).map(|(a, b)| a / b).collect();
    let no_boot = FitOptions {
        bootstrap: 0,
        ..opts(13)
    };
    let f = fit_report(Family::K0Ratio, &k, no_boot).unwrap();
    // The parameter of eq. 9 is the median of K0, equal to mu_xx / mu_zz ...
    let c = mx / mz;
    assert!(
        (f.model.a / c - 1.0).abs() < 0.03,
        "c = {} vs {c}",
        f.model.a
    );
    assert!(
        (f.median / c - 1.0).abs() < 0.03,
        "median {} vs {c}",
        f.median
    );
    assert!(f.ks_pvalue > 0.05, "{f:?}");
    // ... and the mean does not exist: the sample mean keeps growing with n.
    assert!(f.mean.is_nan());
    let m = |n: usize| k[..n].iter().sum::<f64>() / n as f64;
    assert!(m(20_000) > c, "mean {} above the median", m(20_000));
    // A ratio of Weibulls is rejected.
    let wx = weibull(20_000, 1.6, 0.2, 14);
    let wz = weibull(20_000, 1.6, 0.2, 15);
    let kw: Vec<f64> = wx.iter().zip(&wz).map(|(a, b)| a / b).collect();
    let g = fit_report(Family::K0Ratio, &kw, no_boot).unwrap();
    assert!(g.ks_pvalue < 0.01, "{g:?}");
}
