//! Benchmark: what the host does to two threads in lockstep, without the DEM.
//!
//! ```text
//! cargo run --release --example bench_host [-- STEPS [WORK_US]]
//! ```
//! Two threads each do WORK_US microseconds (default 73.5, about a two-thread DEM step) of
//! fixed arithmetic a step, then meet at a spin barrier, for STEPS steps (default 200 000).
//! The table gives the wall time a step, each thread's work a step, the share of the time
//! each waited at the barrier, the waits by length, and how many steps' work stayed within
//! 1.5 times its median. Arithmetic on registers needs no memory, so what moves its steps
//! is the host: set beside `bench_dem`'s rows, it tells the host's noise from the DEM's own
//! (`docs/benchmarks/dem.md`, "What the busy host takes from a two-thread pour").

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// A dependent chain of multiply-adds, `n` long: the same work every time.
fn work(n: u64, x: f64) -> f64 {
    let mut x = x;
    for _ in 0..n {
        x = x * 1.000_000_1 + 1e-9;
    }
    std::hint::black_box(x)
}

/// A thread's record: its work per step, ns, and its barrier waits, ns.
struct Record {
    work: Vec<u64>,
    waits: Vec<u64>,
}

fn main() {
    let usage = || -> ! {
        eprintln!(
            "bench_host: STEPS must be a whole number of at least 1, WORK_US a number in (0, 1e6)"
        );
        std::process::exit(2);
    };
    let arg = |k: usize| std::env::args().nth(k);
    let steps: usize = arg(1)
        .map_or(Some(200_000), |s| s.parse().ok())
        .filter(|&n| n >= 1)
        .unwrap_or_else(|| usage());
    let work_us: f64 = arg(2)
        .map_or(Some(73.5), |s| s.parse().ok())
        .filter(|&w| w > 0.0 && w < 1e6)
        .unwrap_or_else(|| usage());
    // Iterations for WORK_US, from the best of a few timings on this thread.
    let probe = 1_000_000;
    let best = (0..5)
        .map(|_| {
            let t = Instant::now();
            work(probe, 1.0);
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let n = (work_us * 1e-6 / best * probe as f64).round().max(1.0) as u64;
    let arrived = AtomicUsize::new(0);
    let generation = AtomicUsize::new(0);
    let run = |id: usize| {
        let mut rec = Record {
            work: Vec::with_capacity(steps),
            waits: Vec::with_capacity(steps),
        };
        let mut x = 1.0 + id as f64;
        for _ in 0..steps {
            let t0 = Instant::now();
            x = work(n, x);
            let t1 = Instant::now();
            let g = generation.load(Ordering::Acquire);
            if arrived.fetch_add(1, Ordering::AcqRel) == 1 {
                arrived.store(0, Ordering::Relaxed);
                generation.store(g + 1, Ordering::Release);
            } else {
                while generation.load(Ordering::Acquire) == g {
                    std::hint::spin_loop();
                }
            }
            rec.work.push((t1 - t0).as_nanos() as u64);
            rec.waits.push(t1.elapsed().as_nanos() as u64);
        }
        rec
    };
    let t = Instant::now();
    let records: Vec<Record> = std::thread::scope(|s| {
        let other = s.spawn(|| run(1));
        let mine = run(0);
        vec![mine, other.join().expect("thread")]
    });
    let wall = t.elapsed().as_secs_f64();
    println!(
        "{steps} steps of {work_us} us of arithmetic ({n} multiply-adds), two threads, a \
         spin barrier each step: {:.2} us a step",
        wall / steps as f64 * 1e6
    );
    println!();
    println!(
        "| thread | work a step, us | waiting, share of the time | steps within 1.5 x the median work | waits under 10 us, s | 10-100 us, s | 0.1-1 ms, s | over 1 ms, s |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (id, r) in records.iter().enumerate() {
        let mut w = r.work.clone();
        w.sort_unstable();
        let median = w[w.len() / 2] as f64;
        let within = r
            .work
            .iter()
            .filter(|&&v| (v as f64) <= 1.5 * median)
            .count();
        let mut bins = [0.0f64; 4];
        for &v in &r.waits {
            let b = match v {
                0..10_000 => 0,
                10_000..100_000 => 1,
                100_000..1_000_000 => 2,
                _ => 3,
            };
            bins[b] += v as f64 * 1e-9;
        }
        let waited: f64 = bins.iter().sum();
        println!(
            "| {id} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            r.work.iter().sum::<u64>() as f64 / steps as f64 * 1e-3,
            waited / wall,
            within as f64 / steps as f64,
            bins[0],
            bins[1],
            bins[2],
            bins[3]
        );
    }
}
