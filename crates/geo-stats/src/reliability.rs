//! Reliability of a structure loaded by N grains (the study's sec. 5).
//!
//! A structure of width B touched by N = B / D particles carries the sum of N independent
//! extensive stresses, each exponential with the same mean mu (eq. 2). The sum is
//! Gamma(shape N, scale mu) (the Erlang distribution), so with e the relative excess,
//! `P(total > (1 + e) N mu) = Q(N, N (1 + e))`, the regularised upper incomplete gamma
//! function; it does not depend on mu. Exact, no normal approximation. The horizontal force
//! on a block of a retaining wall touched by N grains is the same sum of N horizontal
//! extensive stresses, so the same two functions apply to it.

use statrs::distribution::{ContinuousCDF, Gamma};

use crate::StatsError;

fn erlang(n: u64) -> Result<Gamma, StatsError> {
    if n == 0 {
        return Err(StatsError::Sample {
            what: "reliability",
            message: "--particles must be at least 1".into(),
        });
    }
    Gamma::new(n as f64, n as f64).map_err(|e| StatsError::Sample {
        what: "reliability",
        message: e.to_string(),
    })
}

/// Probability that the total load of `n` grains exceeds (1 + `exceed`) times its mean.
pub fn exceedance_probability(n: u64, exceed: f64) -> Result<f64, StatsError> {
    if !(exceed.is_finite() && exceed > -1.0) {
        return Err(StatsError::Sample {
            what: "reliability",
            message: format!("--exceed = {exceed}: allowed > -1"),
        });
    }
    // The total over its mean is Gamma(shape n, rate n).
    Ok(erlang(n)?.sf(1.0 + exceed))
}

/// The relative excess e exceeded with probability `probability`.
pub fn exceedance_factor(n: u64, probability: f64) -> Result<f64, StatsError> {
    if !(probability > 0.0 && probability < 1.0) {
        return Err(StatsError::Sample {
            what: "reliability",
            message: format!("--probability = {probability}: allowed 0 < q < 1"),
        });
    }
    let g = erlang(n)?;
    // Bisection on the survival function, which is monotone: exact to 1e-12 and robust in
    // the far tail where a generic inverse CDF loses digits.
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while g.sf(hi) > probability {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g.sf(mid) > probability {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi) - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// P(X > x) for X ~ Gamma(n, rate n) by Simpson integration of the density, in logs.
    fn tail_by_integration(n: u64, x: f64) -> f64 {
        let nf = n as f64;
        let ln_norm = nf * nf.ln() - statrs::function::gamma::ln_gamma(nf);
        let pdf = |t: f64| (ln_norm + (nf - 1.0) * t.ln() - nf * t).exp();
        let (a, b) = (x, x + 60.0 / nf.sqrt() + 40.0);
        let m = 200_000;
        let h = (b - a) / m as f64;
        let mut s = pdf(a) + pdf(b);
        for k in 1..m {
            s += pdf(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }

    #[test]
    fn probabilities_match_the_integrated_gamma_density() {
        for (n, e) in [(1u64, 1.0), (10, 0.5), (100, 0.2), (100, 0.1), (1000, 0.05)] {
            let p = exceedance_probability(n, e).unwrap();
            let q = tail_by_integration(n, 1.0 + e);
            assert!(
                (p - q).abs() < 1e-7 * q.max(1e-3),
                "N={n} e={e}: {p} vs {q}"
            );
        }
        // One grain: exponential, P(X > 2 mu) = e^-2.
        assert!((exceedance_probability(1, 1.0).unwrap() - (-2f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn factor_inverts_the_probability() {
        for (n, q) in [(1u64, 0.05), (100, 0.05), (100, 0.01), (5000, 0.001)] {
            let e = exceedance_factor(n, q).unwrap();
            let back = exceedance_probability(n, e).unwrap();
            assert!(
                (back / q - 1.0).abs() < 1e-9,
                "N={n} q={q}: e={e} gives {back}"
            );
        }
        // The paper's example: 100 grains, 5 % of cases: about 17 % above the mean
        // (the paper rounds to 20 %); a normal approximation would give 16.4 %.
        let e = exceedance_factor(100, 0.05).unwrap();
        assert!((e - 0.17).abs() < 0.005, "{e}");
    }

    #[test]
    fn bad_arguments_are_refused() {
        assert!(exceedance_probability(0, 0.1).is_err());
        assert!(exceedance_probability(10, -1.0).is_err());
        assert!(exceedance_factor(10, 0.0).is_err());
        assert!(exceedance_factor(10, 1.0).is_err());
    }
}
