//! Benchmark: particle-steps per second of the DEM backend on 1 and 2 threads.
//!
//! ```text
//! cargo run --release --example bench_dem [-- STEPS [REPEATS]]
//! ```
//! Each thread count runs REPEATS times (default 5), interleaved: the table gives the best
//! and the median wall time (on a shared virtual machine single runs move by tens of per cent).
//! 5000 disks of the Case 1 grain size (E = 1e10 Pa), all of the mean diameter, start on a
//! triangular lattice with gaps of 1e-4 D, so every disk touches its six neighbours within
//! the 200 warm-up steps and the crystal compresses under gravity: a contact density above
//! that of a random pile (coordination 6 against about 4), so the figure is conservative.

use std::time::Instant;

use mesogeo::SceneConfig;
use mesogeo::geo_sim::backend::Backend;
use mesogeo::geo_sim::backend::dem::DemBackend;
use mesogeo::geo_sim::generate::triangular_lattice;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");

fn main() {
    let steps: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    let cfg = SceneConfig::load(
        std::path::Path::new(SCENE),
        &["backend.kind=\"dem\"".into()],
    )
    .expect("scene");
    let repeats: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let p = &cfg.particles;
    // All of the largest diameter (as before: D (1 + dD/D)).
    let cloud = triangular_lattice(
        p.count as usize,
        cfg.domain.width,
        2.0 * p.max_radius(),
        1e-4,
    );
    let pools: Vec<_> = [1, 2]
        .iter()
        .map(|&t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .expect("pool")
        })
        .collect();
    let mut walls = vec![Vec::new(); pools.len()];
    let (mut dt, mut contacts) = (0.0, 0);
    for _ in 0..repeats {
        for (k, pool) in pools.iter().enumerate() {
            let (wall, d, c) = pool.install(|| {
                let mut b = DemBackend::new(&cfg, &cloud, 1).expect("backend");
                b.step(200); // warm up: first contacts, first list rebuilds
                let t = Instant::now();
                b.step(steps);
                let wall = t.elapsed().as_secs_f64();
                (wall, b.dt(), b.snapshot().contacts.len())
            });
            walls[k].push(wall);
            (dt, contacts) = (d, c);
        }
    }
    println!(
        "| threads | disks | steps | dt s | best wall s | median wall s | particle-steps/s (best) | (median) | contacts at end |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (k, w) in walls.iter_mut().enumerate() {
        w.sort_by(f64::total_cmp);
        let (best, median) = (w[0], w[w.len() / 2]);
        let rate = |t: f64| cloud.len() as f64 * steps as f64 / t;
        println!(
            "| {} | {} | {steps} | {dt:.3e} | {best:.3} | {median:.3} | {:.3e} | {:.3e} | {contacts} |",
            k + 1,
            cloud.len(),
            rate(best),
            rate(median)
        );
    }
}
