//! Benchmark: what "model only what a scene requires" saves, each saving against the same
//! work done without it, in one run.
//!
//! ```text
//! cargo run --release --example bench_savings
//! ```
//! 1. Rotations of frictionless disks (Case 2 grains): rapier locks them, the DEM skips
//!    their integration; against `backend.rotations = "always"`. rapier: the 5000-disk
//!    Case 2 pour to rest; DEM: 2000 steps of bench_dem's 5000-disk crystal.
//! 2. Per-disk tables an ensemble does not need: an experiment's Parquet written in full
//!    against `[output] tables = ["samples"]` (bytes and write time).

use std::time::Instant;

use mesogeo::SceneConfig;
use mesogeo::geo_sim::backend::Backend;
use mesogeo::geo_sim::backend::dem::DemBackend;
use mesogeo::geo_sim::generate::triangular_lattice;
use mesogeo::geo_sim::scene::pour::pour;

const CASE1: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");

fn scene(extra: &[&str]) -> SceneConfig {
    let sets: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    SceneConfig::load(std::path::Path::new(CASE1), &sets).expect("scene")
}

fn dir_bytes(d: &std::path::Path) -> u64 {
    std::fs::read_dir(d)
        .map(|r| {
            r.filter_map(|e| e.ok()?.metadata().ok())
                .map(|m| m.len())
                .sum()
        })
        .unwrap_or(0)
}

fn main() {
    println!(
        "machine: nproc = {}",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    println!("| saving | with it | without it | ratio |\n|---|---|---|---|");
    // 1a. rapier, frictionless pour.
    let mut t = [0.0; 2];
    for (k, rot) in ["auto", "always"].iter().enumerate() {
        let cfg = scene(&[
            "particles.friction_angle=0.0",
            &format!("backend.rotations=\"{rot}\""),
        ]);
        let o = pour(&cfg, 1, &mut |_| {}).expect("pour");
        t[k] = o.wall_time / o.snapshot.meta.steps as f64;
    }
    println!(
        "| rapier: no rotations for frictionless disks (ms per step, 5000-disk pour) | {:.2} | {:.2} | {:.2} |",
        1e3 * t[0],
        1e3 * t[1],
        t[1] / t[0]
    );
    // 1b. DEM, frictionless crystal.
    for (k, rot) in ["auto", "always"].iter().enumerate() {
        let cfg = scene(&[
            "backend.kind=\"dem\"",
            "particles.friction_angle=0.0",
            &format!("backend.rotations=\"{rot}\""),
        ]);
        let p = &cfg.particles;
        let cloud = triangular_lattice(p.count as usize, cfg.domain.width, p.diameter, 1e-4);
        let mut b = DemBackend::new(&cfg, &cloud, 1).expect("dem");
        b.step(200);
        let s = Instant::now();
        b.step(2000);
        t[k] = s.elapsed().as_secs_f64() / 2000.0;
    }
    println!(
        "| dem: no rotations for frictionless disks (ms per step, 5000-disk crystal) | {:.3} | {:.3} | {:.2} |",
        1e3 * t[0],
        1e3 * t[1],
        t[1] / t[0]
    );
    // 2. Output tables.
    let cfg = scene(&[]);
    let e = mesogeo::run_experiment(&cfg, 0, 1, &mut |_| {}).expect("experiment");
    let tmp = tempfile::tempdir().expect("tmp");
    let mut w = [(0.0, 0u64); 2];
    for (k, tables) in [
        "[\"particles\", \"contacts\", \"stress\", \"samples\", \"profile\", \"control\"]",
        "[\"samples\"]",
    ]
    .iter()
    .enumerate()
    {
        let c = scene(&[&format!("output.tables={tables}")]);
        let d = tmp.path().join(format!("t{k}"));
        let s = Instant::now();
        mesogeo::write_experiment(&d, &c, &e).expect("write");
        w[k] = (s.elapsed().as_secs_f64(), dir_bytes(&d));
    }
    println!(
        "| output: samples only, not every table (bytes per experiment) | {} | {} | {:.0} |",
        w[1].1,
        w[0].1,
        w[0].1 as f64 / w[1].1 as f64
    );
    println!(
        "| output: samples only (write time per experiment, ms) | {:.1} | {:.1} | {:.1} |",
        1e3 * w[1].0,
        1e3 * w[0].0,
        w[0].0 / w[1].0
    );
}
