//! Laws beyond the exponential for a normal extensive stress: the Gamma law and a two-part
//! law (a fraction w of near-zero values below a stated threshold t, uniform there, and a
//! Gamma truncated at t for the rest), fitted by maximum likelihood, with cluster-robust
//! (sandwich) intervals over experiments, their tail probabilities and CDFs.
//!
//! The Gamma MLE solves ln k - psi(k) = ln mean(x) - mean(ln x) by Newton from Minka's
//! start (Minka, *Estimating a Gamma distribution*, 2002); theta = mean / k. The sandwich
//! V = H^-1 B H^-1 takes B from the experiments' summed scores (Liang & Zeger 1986), so a
//! shape interval is as wide as the packings make it. Verified on synthetic samples in the
//! tests: each law recovers its parameters within its interval and wins the AIC on its data.

use statrs::distribution::{ContinuousCDF, Gamma};
use statrs::function::gamma::{digamma, gamma_ur, ln_gamma};

use crate::StatsError;
use crate::cluster::Estimate;

fn err(message: String) -> StatsError {
    StatsError::Sample {
        what: "laws",
        message,
    }
}

fn trigamma(k: f64) -> f64 {
    let h = 1e-5 * k.max(1e-3);
    (digamma(k + h) - digamma(k - h)) / (2.0 * h)
}

/// The t quantile on `dof` degrees of freedom (a normal one past 1000).
fn t_q(level: f64, dof: f64) -> f64 {
    use statrs::distribution::StudentsT;
    StudentsT::new(0.0, 1.0, dof.max(1.0))
        .map(|t| t.inverse_cdf(0.5 + level / 2.0))
        .unwrap_or(1.96)
}

/// Summed per-experiment scores: B = G / (G - 1) sum_g s_g s_g^T for 2 parameters.
fn meat(scores: &[[f64; 2]], experiment: &[u64]) -> ([[f64; 2]; 2], usize) {
    let mut by: std::collections::BTreeMap<u64, [f64; 2]> = Default::default();
    for (s, e) in scores.iter().zip(experiment) {
        let a = by.entry(*e).or_default();
        a[0] += s[0];
        a[1] += s[1];
    }
    let g = by.len();
    let f = if g > 1 {
        g as f64 / (g as f64 - 1.0)
    } else {
        1.0
    };
    let mut b = [[0.0; 2]; 2];
    for s in by.values() {
        for i in 0..2 {
            for j in 0..2 {
                b[i][j] += f * s[i] * s[j];
            }
        }
    }
    (b, g)
}

/// The cluster-robust interval of the first parameter `value` of a two-parameter fit:
/// the sandwich H^-1 B H^-1 from the log-likelihood's Hessian `h` and the per-sample
/// `scores` summed by experiment, with a t quantile on G - 1 degrees of freedom.
fn robust_estimate(
    value: f64,
    h: [[f64; 2]; 2],
    scores: &[[f64; 2]],
    experiment: &[u64],
    level: f64,
) -> Estimate {
    let (b, g) = meat(scores, experiment);
    let half = t_q(level, g as f64 - 1.0) * sandwich_00(h, b).max(0.0).sqrt();
    Estimate {
        value,
        lo: value - half,
        hi: value + half,
    }
}

/// The (0, 0) entry of H^-1 B H^-1 for 2 x 2 matrices.
fn sandwich_00(h: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> f64 {
    let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
    let inv = [
        [h[1][1] / det, -h[0][1] / det],
        [-h[1][0] / det, h[0][0] / det],
    ];
    let mut v = 0.0;
    for i in 0..2 {
        for j in 0..2 {
            v += inv[0][i] * b[i][j] * inv[j][0];
        }
    }
    v
}

/// The Gamma law of shape k and scale theta (statrs takes the rate 1 / theta).
fn gamma_law(shape: f64, scale: f64) -> Option<Gamma> {
    Gamma::new(shape, 1.0 / scale).ok()
}

/// A Gamma law fitted to positive values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GammaFit {
    /// Shape k (with its 95 % cluster-robust interval) and scale theta (J/m).
    pub shape: Estimate,
    pub scale: f64,
    pub log_likelihood: f64,
    pub n: usize,
}

impl GammaFit {
    pub fn aic(&self) -> f64 {
        4.0 - 2.0 * self.log_likelihood
    }
    pub fn cdf(&self, x: f64) -> f64 {
        gamma_law(self.shape.value, self.scale).map_or(f64::NAN, |g| g.cdf(x.max(0.0)))
    }
    /// P(X > x).
    pub fn sf(&self, x: f64) -> f64 {
        gamma_law(self.shape.value, self.scale).map_or(f64::NAN, |g| g.sf(x.max(0.0)))
    }
}

fn gamma_mle(x: &[f64]) -> Result<(f64, f64), StatsError> {
    let n = x.len() as f64;
    if x.len() < 2 || x.iter().any(|v| !(*v > 0.0 && v.is_finite())) {
        return Err(err(
            "a Gamma fit needs at least 2 positive finite values".into()
        ));
    }
    let mean = x.iter().sum::<f64>() / n;
    let s = mean.ln() - x.iter().map(|v| v.ln()).sum::<f64>() / n;
    if s.is_nan() || s <= 0.0 {
        return Err(err("a Gamma fit needs values that are not all equal".into()));
    }
    let mut k = (3.0 - s + ((s - 3.0).powi(2) + 24.0 * s).sqrt()) / (12.0 * s);
    for _ in 0..50 {
        let f = k.ln() - digamma(k) - s;
        let d = 1.0 / k - trigamma(k);
        let next = (k - f / d).max(k / 10.0);
        if (next - k).abs() < 1e-12 * k {
            k = next;
            break;
        }
        k = next;
    }
    Ok((k, mean / k))
}

/// The Gamma MLE of `x` (all positive) with the shape's cluster-robust interval over the
/// experiments `experiment` (one label per value).
pub fn fit_gamma(x: &[f64], experiment: &[u64], level: f64) -> Result<GammaFit, StatsError> {
    let (k, th) = gamma_mle(x)?;
    let n = x.len() as f64;
    let ll = x
        .iter()
        .map(|v| (k - 1.0) * v.ln() - v / th - k * th.ln() - ln_gamma(k))
        .sum::<f64>();
    let scores: Vec<[f64; 2]> = x
        .iter()
        .map(|v| [v.ln() - th.ln() - digamma(k), v / (th * th) - k / th])
        .collect();
    let h = [[-n * trigamma(k), -n / th], [-n / th, -n * k / (th * th)]];
    Ok(GammaFit {
        shape: robust_estimate(k, h, &scores, experiment, level),
        scale: th,
        log_likelihood: ll,
        n: x.len(),
    })
}

/// The two-part law: values below `threshold` t (J/m) with probability w, uniform on
/// [0, t); above it a Gamma(k, theta) truncated at t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoPartFit {
    pub threshold: f64,
    /// w with its cluster-robust interval (the experiments' proportions).
    pub w: Estimate,
    pub shape: Estimate,
    pub scale: f64,
    pub log_likelihood: f64,
    pub n: usize,
}

impl TwoPartFit {
    /// Three fitted parameters (t is stated, not fitted).
    pub fn aic(&self) -> f64 {
        6.0 - 2.0 * self.log_likelihood
    }
    pub fn cdf(&self, x: f64) -> f64 {
        let t = self.threshold;
        if x < t {
            return self.w.value * x.max(0.0) / t;
        }
        gamma_law(self.shape.value, self.scale).map_or(f64::NAN, |g| {
            let above = (g.cdf(x) - g.cdf(t)) / g.sf(t);
            self.w.value + (1.0 - self.w.value) * above
        })
    }
    pub fn sf(&self, x: f64) -> f64 {
        1.0 - self.cdf(x)
    }
}

/// ln Q(k, t / theta): the log of the Gamma's survival at t.
fn ln_q(k: f64, th: f64, t: f64) -> f64 {
    gamma_ur(k, t / th).ln()
}

/// Negative log-likelihood of the truncated Gamma over `above` (all >= t).
fn truncated_nll(above: &[f64], sum_ln: f64, sum: f64, k: f64, th: f64, t: f64) -> f64 {
    let n = above.len() as f64;
    -((k - 1.0) * sum_ln - sum / th - n * (k * th.ln() + ln_gamma(k)) - n * ln_q(k, th, t))
}

/// Nelder-Mead on (ln k, ln theta) for the truncated Gamma, from the plain fit.
fn truncated_mle(above: &[f64], t: f64) -> Result<(f64, f64), StatsError> {
    let (k0, th0) = gamma_mle(above)?;
    let sum_ln: f64 = above.iter().map(|v| v.ln()).sum();
    let sum: f64 = above.iter().sum();
    let f = |p: [f64; 2]| {
        let v = truncated_nll(above, sum_ln, sum, p[0].exp(), p[1].exp(), t);
        if v.is_finite() { v } else { f64::INFINITY }
    };
    let mut s = [
        [k0.ln(), th0.ln()],
        [k0.ln() + 0.1, th0.ln()],
        [k0.ln(), th0.ln() + 0.1],
    ];
    let mut fs = s.map(f);
    for _ in 0..2000 {
        let mut o = [0, 1, 2];
        o.sort_by(|&a, &b| fs[a].total_cmp(&fs[b]));
        let (bi, mi, wi) = (o[0], o[1], o[2]);
        if (fs[wi] - fs[bi]).abs() < 1e-12 * (1.0 + fs[bi].abs()) {
            break;
        }
        let c = [0.5 * (s[bi][0] + s[mi][0]), 0.5 * (s[bi][1] + s[mi][1])];
        let at = |a: f64| [c[0] + a * (s[wi][0] - c[0]), c[1] + a * (s[wi][1] - c[1])];
        let r = at(-1.0);
        let fr = f(r);
        if fr < fs[bi] {
            let e = at(-2.0);
            let fe = f(e);
            (s[wi], fs[wi]) = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < fs[mi] {
            (s[wi], fs[wi]) = (r, fr);
        } else {
            let k = at(0.5);
            let fk = f(k);
            if fk < fs[wi] {
                (s[wi], fs[wi]) = (k, fk);
            } else {
                for j in [mi, wi] {
                    s[j] = [0.5 * (s[j][0] + s[bi][0]), 0.5 * (s[j][1] + s[bi][1])];
                    fs[j] = f(s[j]);
                }
            }
        }
    }
    let best = (0..3).min_by(|&a, &b| fs[a].total_cmp(&fs[b])).unwrap_or(0);
    Ok((s[best][0].exp(), s[best][1].exp()))
}

/// The two-part law fitted to `x` (all >= 0) with threshold `threshold`.
pub fn fit_two_part(
    x: &[f64],
    experiment: &[u64],
    threshold: f64,
    level: f64,
) -> Result<TwoPartFit, StatsError> {
    let t = threshold;
    if t.is_nan() || t <= 0.0 {
        return Err(err(format!("two-part threshold {t}: allowed > 0")));
    }
    let below: Vec<f64> = x.iter().map(|v| if *v < t { 1.0 } else { 0.0 }).collect();
    let w = crate::cluster::Clustered::new(&below, experiment).mean_interval(level);
    let (above, ex_above): (Vec<f64>, Vec<u64>) = x
        .iter()
        .zip(experiment)
        .filter(|(v, _)| **v >= t)
        .map(|(v, e)| (*v, *e))
        .unzip();
    let (k, th) = truncated_mle(&above, t)?;
    let n_b = x.len() - above.len();
    let wv = w.value;
    let sum_ln: f64 = above.iter().map(|v| v.ln()).sum();
    let sum: f64 = above.iter().sum();
    let ll_above = -truncated_nll(&above, sum_ln, sum, k, th, t);
    let ll = if n_b > 0 {
        n_b as f64 * (wv / t).ln()
    } else {
        0.0
    } + above.len() as f64 * (1.0 - wv).ln()
        + ll_above;
    // The shape's sandwich: per-value scores of the truncated Gamma, the truncation's
    // terms common to all (by finite differences), and its Hessian by differences too.
    let hk = 1e-5 * k;
    let hth = 1e-5 * th;
    let dq_k = (ln_q(k + hk, th, t) - ln_q(k - hk, th, t)) / (2.0 * hk);
    let dq_th = (ln_q(k, th + hth, t) - ln_q(k, th - hth, t)) / (2.0 * hth);
    let scores: Vec<[f64; 2]> = above
        .iter()
        .map(|v| {
            [
                v.ln() - th.ln() - digamma(k) - dq_k,
                v / (th * th) - k / th - dq_th,
            ]
        })
        .collect();
    let nll = |a: f64, b: f64| truncated_nll(&above, sum_ln, sum, a, b, t);
    let h = {
        let f0 = nll(k, th);
        let kk = (nll(k + hk, th) - 2.0 * f0 + nll(k - hk, th)) / (hk * hk);
        let tt = (nll(k, th + hth) - 2.0 * f0 + nll(k, th - hth)) / (hth * hth);
        let kt = (nll(k + hk, th + hth) - nll(k + hk, th - hth) - nll(k - hk, th + hth)
            + nll(k - hk, th - hth))
            / (4.0 * hk * hth);
        [[-kk, -kt], [-kt, -tt]]
    };
    Ok(TwoPartFit {
        threshold: t,
        w,
        shape: robust_estimate(k, h, &scores, &ex_above, level),
        scale: th,
        log_likelihood: ll,
        n: x.len(),
    })
}

/// The law the data prefer among candidates given as (parameters, AIC), in order of
/// increasing complexity: the simplest whose AIC is within 2 of the least (differences
/// below 2 do not separate laws: Burnham & Anderson, *Model Selection and Multimodel
/// Inference*, 2nd ed. 2002, sec. 2.6). Returns its index.
pub fn preferred(candidates: &[(usize, f64)]) -> Option<usize> {
    let best = candidates
        .iter()
        .map(|c| c.1)
        .filter(|a| a.is_finite())
        .fold(f64::INFINITY, f64::min);
    candidates
        .iter()
        .position(|c| c.1.is_finite() && c.1 <= best + 2.0)
}

/// P(X > x_over_mean x mean) for X ~ Gamma(shape) (any scale): the survival of a sum of
/// grains over its mean.
pub fn gamma_sf_over_mean(shape: f64, x_over_mean: f64) -> f64 {
    Gamma::new(shape, shape)
        .map(|g| g.sf(x_over_mean))
        .unwrap_or(f64::NAN)
}

/// The Kolmogorov-Smirnov distance between `x` and a CDF.
pub fn ks(x: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    crate::fit::ks_statistic(x, cdf)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::Xoshiro256PlusPlus as StdRng;
    use rand::{RngExt, SeedableRng};

    /// Gamma(k, 1) by Marsaglia and Tsang (k >= 1).
    fn gamma_draw(rng: &mut StdRng, k: f64) -> f64 {
        let d = k - 1.0 / 3.0;
        let c = 1.0 / (9.0 * d).sqrt();
        loop {
            let (u1, u2): (f64, f64) = (rng.random(), rng.random());
            let z = (-2.0 * u1.max(1e-300).ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            let v = (1.0 + c * z).powi(3);
            if v > 0.0
                && rng.random::<f64>().max(1e-300).ln() < 0.5 * z * z + d - d * v + d * v.ln()
            {
                return d * v;
            }
        }
    }

    fn expo(rng: &mut StdRng) -> f64 {
        -(1.0 - rng.random::<f64>()).ln()
    }

    /// 60 experiments of 19 values each, each experiment's scale drawn about 1.
    fn sample(law: &str, seed: u64) -> (Vec<f64>, Vec<u64>) {
        let mut rng = StdRng::seed_from_u64(seed);
        let (mut x, mut ex) = (Vec::new(), Vec::new());
        for g in 0..60u64 {
            let scale = 0.9 + 0.2 * rng.random::<f64>();
            for _ in 0..19 {
                let v = match law {
                    "exponential" => expo(&mut rng),
                    "gamma" => gamma_draw(&mut rng, 1.7) / 1.7,
                    _ => {
                        if rng.random::<f64>() < 0.1 {
                            0.1 * rng.random::<f64>()
                        } else {
                            // Gamma(1.7) above 0.1 by rejection.
                            loop {
                                let v = gamma_draw(&mut rng, 1.7) / 1.7;
                                if v >= 0.1 {
                                    break v;
                                }
                            }
                        }
                    }
                };
                x.push(scale * v);
                ex.push(g);
            }
        }
        (x, ex)
    }

    fn choice(x: &[f64], ex: &[u64]) -> usize {
        let a = aics(x, ex);
        preferred(&[(1, a[0]), (2, a[1]), (3, a[2])]).unwrap()
    }

    fn aics(x: &[f64], ex: &[u64]) -> [f64; 3] {
        let e = crate::fit::Model::fit(crate::fit::Family::Exponential, x).unwrap();
        let g = fit_gamma(x, ex, 0.95).unwrap();
        let t = fit_two_part(x, ex, 0.1, 0.95).unwrap();
        [2.0 - 2.0 * e.log_likelihood(x), g.aic(), t.aic()]
    }

    #[test]
    fn the_gamma_recovers_its_shape_and_wins_on_its_data() {
        let (x, ex) = sample("gamma", 1);
        let g = fit_gamma(&x, &ex, 0.95).unwrap();
        assert!(g.shape.lo < 1.7 && 1.7 < g.shape.hi, "{:?}", g.shape);
        assert!(g.shape.hi - g.shape.lo < 0.5, "{:?}", g.shape);
        assert_eq!(choice(&x, &ex), 1, "{:?}", aics(&x, &ex));
    }

    #[test]
    fn the_two_part_law_recovers_its_fraction_and_shape_and_wins_on_its_data() {
        let (x, ex) = sample("two-part", 2);
        let t = fit_two_part(&x, &ex, 0.1, 0.95).unwrap();
        assert!(t.w.lo < 0.1 && 0.1 < t.w.hi, "{:?}", t.w);
        assert!(t.shape.lo < 1.7 && 1.7 < t.shape.hi, "{:?}", t.shape);
        assert_eq!(choice(&x, &ex), 2, "{:?}", aics(&x, &ex));
    }

    #[test]
    fn the_exponential_wins_on_exponential_data() {
        let (x, ex) = sample("exponential", 3);
        let g = fit_gamma(&x, &ex, 0.95).unwrap();
        assert!(g.shape.lo < 1.0 && 1.0 < g.shape.hi, "{:?}", g.shape);
        assert_eq!(choice(&x, &ex), 0, "{:?}", aics(&x, &ex));
    }

    #[test]
    fn the_two_part_cdf_is_a_cdf() {
        let (x, ex) = sample("two-part", 4);
        let t = fit_two_part(&x, &ex, 0.1, 0.95).unwrap();
        let mut last = 0.0;
        for k in 0..400 {
            let c = t.cdf(k as f64 * 0.02);
            assert!(c >= last - 1e-12 && c <= 1.0 + 1e-12, "{k}: {c}");
            last = c;
        }
        assert!((t.cdf(0.1) - t.w.value).abs() < 1e-9);
    }
}
