//! Benchmark: particle-steps per second of the DEM backend on 1 and 2 threads.
//!
//! ```text
//! cargo run --release --example bench_dem [-- STEPS [REPEATS [POUR_S [KEY=VALUE ...]]]]
//! ```
//! Each thread count runs REPEATS times (default 5), interleaved: the table gives the best
//! and the median wall time (on a shared virtual machine single runs move by tens of per cent).
//! A third row runs two one-thread copies of the same steps at once, one per core: against
//! the first row it measures what the host takes from each core when both are busy, which a
//! two-thread run pays too, and the second row's time against half of it is what the two
//! threads' waits for each other cost. Those ratios are taken in each round (whose runs
//! follow one another) and given as their median and range.
//! 5000 disks of the Case 1 grain size (E = 1e10 Pa). Without POUR_S, all of the mean
//! diameter start on a triangular lattice with gaps of 1e-4 D, so every disk touches its
//! six neighbours within the 200 warm-up steps and the crystal compresses under gravity.
//! With POUR_S, the steps start from the Case 1 pour of seed 1 at POUR_S simulated seconds
//! (0.45: into the final creep, where a pour spends most of its steps): a random pile,
//! whose pairs are a mix of contacts and gaps, steps more slowly than the crystal although
//! it has fewer contacts (coordination about 3.2 against 6). That pile is kept in the
//! temporary folder (`mesogeo_bench_dem_pile_POUR_S`), so that the builds compared step the
//! same pile: delete it to pour it anew. KEY=VALUE: scene overrides,
//! as `--set` takes them (POUR_S `-` for the crystal).
//! An argument that does not parse, or lies outside its range (STEPS and REPEATS at least
//! 1, POUR_S in (0, 10] s), stops the benchmark with exit 2 before anything runs.

use std::time::Instant;

use mesogeo::SceneConfig;
use mesogeo::geo_io;
use mesogeo::geo_sim::backend::Backend;
use mesogeo::geo_sim::backend::dem::DemBackend;
use mesogeo::geo_sim::generate::{pour_cloud, triangular_lattice};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");

fn main() {
    let usage = || -> ! {
        eprintln!(
            "bench_dem: STEPS and REPEATS must be whole numbers of at least 1, POUR_S `-` or \
             a number of seconds in (0, 10]"
        );
        std::process::exit(2);
    };
    let arg = |k: usize| std::env::args().nth(k);
    let steps: u64 = arg(1)
        .map_or(Some(3000), |s| s.parse().ok())
        .filter(|&n| n >= 1)
        .unwrap_or_else(|| usage());
    let repeats: usize = arg(2)
        .map_or(Some(5), |s| s.parse().ok())
        .filter(|&n| n >= 1)
        .unwrap_or_else(|| usage());
    let pour_s: Option<f64> = match arg(3).as_deref() {
        None | Some("-") => None,
        Some(s) => Some(
            s.parse()
                .ok()
                .filter(|t: &f64| *t > 0.0 && *t <= 10.0)
                .unwrap_or_else(|| usage()),
        ),
    };
    // Further arguments are scene overrides (`key=value`, as `--set` takes them).
    let sets: Vec<String> = ["backend.kind=\"dem\"".to_string()]
        .into_iter()
        .chain(std::env::args().skip(4))
        .collect();
    let cfg = SceneConfig::load(std::path::Path::new(SCENE), &sets).unwrap_or_else(|e| {
        eprintln!("bench_dem: {e}");
        std::process::exit(2);
    });
    let p = &cfg.particles;
    // All of the largest diameter (as before: D (1 + dD/D)).
    let cloud = match pour_s {
        Some(_) => pour_cloud(&cfg.sim, 1).expect("cloud"),
        None => triangular_lattice(
            p.count as usize,
            cfg.domain.width,
            2.0 * p.max_radius(),
            1e-4,
        ),
    };
    let pools: Vec<_> = [1, 2]
        .iter()
        .map(|&t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .expect("pool")
        })
        .collect();
    // The pour's state at POUR_S, kept as a bed in the temporary folder, so that builds
    // compared start from one pile (a pour's bits, and so its pile, move with any change of
    // rounding).
    let start = pour_s.map(|t| {
        let dir = std::env::temp_dir().join(format!("mesogeo_bench_dem_pile_{t}"));
        if let Ok(c) = geo_io::read_bed(&dir) {
            eprintln!("pile from {}", dir.display());
            return c;
        }
        // Poured once on the 2-thread pool (the same bits on any) by the scene as shipped:
        // overrides of the kernel's settings (the skin) then start from the same pile.
        let shipped = SceneConfig::load(std::path::Path::new(SCENE), &sets[..1]).expect("scene");
        let c = pools[1].install(|| {
            let mut b = DemBackend::new(&shipped.sim, &cloud, 1).expect("backend");
            while b.sim_time() < t {
                b.step(1000);
            }
            b.checkpoint()
        });
        // As a run writes its bed; `bed` renamed last, so a killed write leaves no pile
        // that `read_bed` takes for whole.
        let (disks, springs) = geo_io::bed_frames(&c).expect("bed");
        geo_io::write_experiment(&dir, &mut [("bed_springs", springs), ("bed", disks)])
            .expect("pile");
        c
    });
    // The steps on one pool, timed after a warm-up (first contacts, first list rebuilds).
    let run = |pool: &rayon::ThreadPool| {
        pool.install(|| {
            let mut b = match &start {
                Some(c) => DemBackend::restore(&cfg.sim, c).expect("restore"),
                None => DemBackend::new(&cfg.sim, &cloud, 1).expect("backend"),
            };
            b.step(200);
            let t = Instant::now();
            b.step(steps);
            let wall = t.elapsed().as_secs_f64();
            (wall, b.dt(), b.snapshot().contacts.len())
        })
    };
    let other = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    // Per row: 1 thread, 2 threads, and the two one-thread copies at once (the slower).
    let mut walls = vec![Vec::new(); 3];
    let (mut dt, mut contacts) = (0.0, 0);
    for _ in 0..repeats {
        for (k, pool) in pools.iter().enumerate() {
            let (wall, d, c) = run(pool);
            walls[k].push(wall);
            (dt, contacts) = (d, c);
        }
        let (a, b) = std::thread::scope(|s| {
            let a = s.spawn(|| run(&pools[0]).0);
            let b = run(&other).0;
            (a.join().expect("copy"), b)
        });
        walls[2].push(a.max(b));
    }
    println!(
        "| threads | disks | steps | dt s | best wall s | median wall s | particle-steps/s (best) | (median) | contacts at end |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    // Per round, whose three runs came one after another: the host's drift between rounds
    // cancels in these ratios.
    let per_round = |f: &dyn Fn(usize) -> f64| {
        let mut v: Vec<f64> = (0..repeats).map(f).collect();
        v.sort_by(f64::total_cmp);
        format!("{:.3} ({:.3}-{:.3})", v[v.len() / 2], v[0], v[v.len() - 1])
    };
    let share = per_round(&|r| walls[2][r] / walls[0][r]);
    let waits = per_round(&|r| walls[1][r] / (0.5 * walls[2][r]));
    let both = per_round(&|r| walls[1][r] / (0.5 * walls[0][r]));
    for w in walls.iter_mut() {
        w.sort_by(f64::total_cmp);
    }
    for (k, w) in walls.iter().enumerate() {
        let (best, median) = (w[0], w[w.len() / 2]);
        // Two copies at once do twice the particle-steps.
        let copies = if k == 2 { 2.0 } else { 1.0 };
        let rate = |t: f64| copies * cloud.len() as f64 * steps as f64 / t;
        let label = ["1", "2", "1, two copies at once"][k];
        println!(
            "| {label} | {} | {steps} | {dt:.3e} | {best:.3} | {median:.3} | {:.3e} | {:.3e} | {contacts} |",
            cloud.len(),
            rate(best),
            rate(median)
        );
    }
    println!(
        "\nper round, median (range): two copies at once / one alone {share} (the host's share \
         of a core when both are busy); two threads / half the two copies' time {waits} (the \
         threads' waits); two threads / half of one alone {both} (both)"
    );
}
