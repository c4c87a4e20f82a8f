//! Benchmark: does a soft deposition (`pour.deposition_stiffness`) change the packing and its
//! stress statistics? The same seeds poured directly at the scene's stiffness and softly
//! (at S x k_n, then stiffened), on the DEM, side by side.
//!
//! ```text
//! cargo run --release --example bench_deposition [-- SEEDS [S [key=value ...]]]
//! cargo run --release --example bench_deposition -- 20 0.01     # the README's run
//! ```
//! The scene is Case 1 (`examples/case1_gravity.toml`, E = 1e10 Pa) narrowed to 1000 disks
//! in a 0.2 m box (the same height, ~0.49 m, so the same stresses and the same fall), on the
//! DEM backend; `key=value` overrides it further. Per variant the table gives the means and
//! their standard errors over the seeds of the wall time, steps, simulated time, H, n, K0 and
//! sigma_zz / gamma z in the mid-depth band (`mesogeo::tradeoff::measure`), and Welch's t of
//! the differences. The band's per-disk S_zz and S_xx of all packings are compared by the
//! two-sample Kolmogorov-Smirnov distance, with a p-value from a permutation test that
//! exchanges whole packings between the variants (the disks of one packing are correlated,
//! `geo_stats::correlation`: a disk-level p-value would be too small).

use mesogeo::SceneConfig;
use mesogeo::geo_stats::compare::mean_sd;
use mesogeo::geo_stats::fit::ks_two_sample;
use mesogeo::tradeoff::{Measured, measure};
use rand::seq::SliceRandom;
use rand::{SeedableRng, rngs::Xoshiro256PlusPlus};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");
const PERMUTATIONS: usize = 2000;

/// Mean and its standard error.
fn mean_se(v: &[f64]) -> (f64, f64) {
    let (m, sd, n) = mean_sd(v);
    (m, sd / (n as f64).sqrt())
}

/// Welch's t of the difference of two means.
fn welch(a: &[f64], b: &[f64]) -> f64 {
    let ((ma, sa), (mb, sb)) = (mean_se(a), mean_se(b));
    (ma - mb) / (sa * sa + sb * sb).sqrt()
}

/// KS distance between the pooled values of two groups of packings, and the fraction of
/// random re-labellings of whole packings giving at least that distance.
fn ks_permutation(a: &[Vec<f64>], b: &[Vec<f64>], seed: u64) -> (f64, f64) {
    let pool = |g: &[&Vec<f64>]| g.iter().flat_map(|v| v.iter().copied()).collect::<Vec<_>>();
    let all: Vec<&Vec<f64>> = a.iter().chain(b).collect();
    let d0 = ks_two_sample(&pool(&all[..a.len()]), &pool(&all[a.len()..]));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut idx = all.clone();
    let hits = (0..PERMUTATIONS)
        .filter(|_| {
            idx.shuffle(&mut rng);
            ks_two_sample(&pool(&idx[..a.len()]), &pool(&idx[a.len()..])) >= d0
        })
        .count();
    (d0, (hits + 1) as f64 / (PERMUTATIONS + 1) as f64)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds: u64 = args.first().map_or(Ok(20), |s| s.parse())?;
    let soft: f64 = args.get(1).map_or(Ok(0.01), |s| s.parse())?;
    let mut sets = vec![
        "backend.kind=\"dem\"".to_string(),
        "particles.count=1000".into(),
        "domain.width=0.2".into(),
    ];
    sets.extend(args.iter().skip(2).cloned());
    let direct = SceneConfig::load(std::path::Path::new(SCENE), &sets)?;
    sets.push(format!("pour.deposition_stiffness={soft}"));
    let softly = SceneConfig::load(std::path::Path::new(SCENE), &sets)?;
    println!(
        "machine: nproc = {}; {} disks, width {} m, E = {:.1e} Pa, {seeds} seeds, soft = {soft}",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        direct.particles.count,
        direct.domain.width,
        direct.particles.youngs_modulus
    );
    let mut runs: [Vec<Measured>; 2] = [Vec::new(), Vec::new()];
    for seed in 1..=seeds {
        for (k, cfg) in [&direct, &softly].into_iter().enumerate() {
            let m = measure(cfg, seed)?;
            eprintln!(
                "seed {seed} {}: {:.1} s wall, {} steps, n {:.4}",
                ["direct", "soft"][k],
                m.wall,
                m.steps,
                m.porosity
            );
            runs[k].push(m);
        }
    }
    type Field = fn(&Measured) -> f64;
    let fields: [(&str, Field); 7] = [
        ("wall time, s", |m| m.wall),
        ("steps", |m| m.steps),
        ("simulated time, s", |m| m.sim),
        ("H, m", |m| m.height),
        ("porosity n", |m| m.porosity),
        ("K0", |m| m.k0),
        ("abs(sigma_zz / gamma z - 1)", |m| m.sigma),
    ];
    println!("| quantity | direct (mean +- se) | soft | Welch t |");
    println!("|---|---|---|---|");
    for (name, f) in fields {
        let [a, b] = [&runs[0], &runs[1]].map(|r| r.iter().map(f).collect::<Vec<_>>());
        let ((ma, sa), (mb, sb)) = (mean_se(&a), mean_se(&b));
        println!(
            "| {name} | {ma:.4e} +- {sa:.1e} | {mb:.4e} +- {sb:.1e} | {:.2} |",
            welch(&a, &b)
        );
    }
    println!(
        "| band sample | disks direct / soft | mean ratio soft / direct | KS D | p (packings permuted) |"
    );
    println!("|---|---|---|---|---|");
    type Sample = fn(&Measured) -> &Vec<f64>;
    let samples: [(&str, Sample); 2] = [("S_zz", |m| &m.szz), ("S_xx", |m| &m.sxx)];
    for (name, f) in samples {
        let [a, b] =
            [&runs[0], &runs[1]].map(|r| r.iter().map(|m| f(m).clone()).collect::<Vec<_>>());
        let flat = |g: &[Vec<f64>]| g.iter().flatten().copied().collect::<Vec<f64>>();
        let (fa, fb) = (flat(&a), flat(&b));
        let (d, p) = ks_permutation(&a, &b, 7);
        println!(
            "| {name} | {} / {} | {:.4} | {d:.4} | {p:.3} |",
            fa.len(),
            fb.len(),
            mean_sd(&fb).0 / mean_sd(&fa).0
        );
    }
    Ok(())
}
