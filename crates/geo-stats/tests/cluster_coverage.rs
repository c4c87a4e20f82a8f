//! Coverage of the experiment-level intervals on synthetic clustered data with a known
//! within-experiment correlation: over 1000 replications the naive interval (samples taken
//! as independent) must under-cover, the experiment-level one cover 95 +- 2 %.
//!
//! The data are seeded, so the counts are the same on every run; the bounds leave about
//! three binomial standard errors (0.7 % at 1000 replications) to the true coverage.

use geo_stats::cluster::{Clustered, Resampling, bootstrap};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use statrs::distribution::{ContinuousCDF, StudentsT};

const REPLICATIONS: usize = 1000;

fn normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    // Box-Muller.
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// G experiments of m samples: x = u_g + e, var u = icc, var e = 1 - icc (mean 0).
fn normal_clusters(rng: &mut Xoshiro256PlusPlus, g: usize, m: usize, icc: f64) -> Clustered {
    Clustered {
        groups: (0..g)
            .map(|_| {
                let u = icc.sqrt() * normal(rng);
                (0..m)
                    .map(|_| u + (1.0 - icc).sqrt() * normal(rng))
                    .collect()
            })
            .collect(),
    }
}

#[test]
fn naive_mean_interval_under_covers_and_the_cluster_one_covers() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(20261215);
    let (g, m, icc) = (30, 19, 0.3);
    let (mut naive, mut cluster) = (0, 0);
    for _ in 0..REPLICATIONS {
        let d = normal_clusters(&mut rng, g, m, icc);
        let x = d.pooled();
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let s = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let t = StudentsT::new(0.0, 1.0, n - 1.0)
            .unwrap()
            .inverse_cdf(0.975);
        if (mean.abs()) <= t * s / n.sqrt() {
            naive += 1;
        }
        if d.mean_interval(0.95).holds(0.0) {
            cluster += 1;
        }
    }
    let (naive, cluster) = (
        naive as f64 / REPLICATIONS as f64,
        cluster as f64 / REPLICATIONS as f64,
    );
    eprintln!("mean: naive coverage {naive}, experiment-level {cluster}");
    // Design effect 1 + (m - 1) icc = 6.4: the naive interval is 2.5x too narrow.
    assert!(naive < 0.85, "naive coverage {naive}");
    assert!((cluster - 0.95).abs() <= 0.02, "cluster coverage {cluster}");
}

/// P(X > 2) for X = E exp(u - s^2/2), E ~ Exp(1), u ~ N(0, s^2) (so E[X] = 1, and this is
/// P(X > 2 E[X])): the mean over u of exp(-2 exp(s^2/2 - u)), by the midpoint rule over
/// +-8 s.
fn tail_truth(s: f64) -> f64 {
    let k = 20_000;
    let (lo, hi) = (-8.0 * s, 8.0 * s);
    let h = (hi - lo) / k as f64;
    (0..k)
        .map(|i| {
            let u = lo + (i as f64 + 0.5) * h;
            let pdf = (-0.5 * (u / s).powi(2)).exp() / (s * std::f64::consts::TAU.sqrt());
            pdf * (-2.0 * (0.5 * s * s - u).exp()).exp() * h
        })
        .sum()
}

/// The fraction of samples above a fixed threshold (a tail probability at a known design
/// load). Against the sample's own mean instead the experiments' common scale cancels, and
/// the naive interval is not too narrow.
fn above(x: &[f64], t: f64) -> f64 {
    x.iter().filter(|&&v| v > t).count() as f64 / x.len() as f64
}

#[test]
fn tail_probability_bootstrap_over_experiments_covers() {
    let s = 0.4;
    let truth = tail_truth(s);
    assert!(truth > 0.1 && truth < 0.2, "{truth}");
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let (g, m) = (40, 19);
    let (mut naive, mut cluster) = (0, 0);
    for r in 0..REPLICATIONS {
        let d = Clustered {
            groups: (0..g)
                .map(|_| {
                    let scale = (s * normal(&mut rng) - 0.5 * s * s).exp();
                    (0..m)
                        .map(|_| -scale * (1.0 - rng.random::<f64>()).ln())
                        .collect()
                })
                .collect(),
        };
        let x = d.pooled();
        let p = above(&x, 2.0);
        let h = 1.96 * (p * (1.0 - p) / x.len() as f64).sqrt();
        if (p - truth).abs() <= h {
            naive += 1;
        }
        let opt = Resampling {
            reps: 999,
            seed: r as u64,
            level: 0.95,
        };
        if bootstrap(&d, &|v| above(v, 2.0), opt).unwrap().holds(truth) {
            cluster += 1;
        }
    }
    let (naive, cluster) = (
        naive as f64 / REPLICATIONS as f64,
        cluster as f64 / REPLICATIONS as f64,
    );
    eprintln!("P(S > 2 E[S]) = {truth:.4}: naive coverage {naive}, experiment-level {cluster}");
    assert!(naive < 0.90, "naive coverage {naive}");
    assert!((cluster - 0.95).abs() <= 0.02, "cluster coverage {cluster}");
}
