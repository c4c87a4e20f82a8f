//! Benchmark: the full 5000-disk Case 1 pour and settle on each rapier preset.
//!
//! ```text
//! cargo run --release --example bench_case1              # all presets, one child each
//! cargo run --release --example bench_case1 -- fast      # one preset
//! cargo run --release --example bench_case1 -- fast backend.kind=\"dem\"        # the DEM
//! cargo run --release --example bench_case1 -- --seeds 5 fast backend.kind=\"dem\"
//! ```
//! `--seeds N` runs seeds 1..N of one preset, each in its own child, and adds the mean and
//! standard deviation of the wall time and of the steps to rest: one pour's time to rest is
//! a random variable of its trajectory (round-off alone moved the DEM's seed 1 from 0.66 to
//! 1.06 s simulated), so a wall-time target is a statement about that mean.
//! Each preset runs in its own child process so that its peak memory (VmHWM) is its own.
//! Prints a Markdown table: wall time, steps, simulated time, H, porosity, floor reaction /
//! weight, unbalanced force ratio, mean overlap / D, k_n realised vs physical, peak memory.

use std::process::Command;

use mesogeo::SceneConfig;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}

fn one(preset: &str, extra: &[String]) -> Result<String, String> {
    let mut sets = vec![format!("backend.preset=\"{preset}\"")];
    sets.extend(extra.iter().cloned());
    let cfg = SceneConfig::load(std::path::Path::new(SCENE), &sets).map_err(|e| e.to_string())?;
    let e =
        mesogeo::run_experiment(&cfg, 0, cfg.scene.seed, &mut |_| {}).map_err(|e| e.to_string())?;
    let s = &e.summary;
    Ok(format!(
        "| {preset} | {:.2} | {} | {:.3} | {:.4} | {:.4} | {:.5} | {:.2e} | {:.2e} | {:.2e} / {:.2e} | {:.0} |",
        s.wall_time,
        s.steps,
        s.sim_time,
        s.height,
        s.porosity,
        s.floor_reaction_over_weight,
        s.unbalanced_force_ratio,
        s.mean_overlap_over_d,
        s.kn_used,
        s.kn_physical,
        peak_rss_mb()
    ))
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--seeds") {
        let n: u64 = args
            .get(1)
            .and_then(|s| s.parse().ok())
            .filter(|&n| n > 0)
            .unwrap_or_else(|| {
                eprintln!("bench_case1: --seeds needs a count of at least 1");
                std::process::exit(2)
            });
        args.drain(..2);
        seeds(n, &args);
        return;
    }
    if let Some(preset) = args.first() {
        match one(preset, &args[1..]) {
            Ok(row) => println!("{row}"),
            Err(e) => {
                println!("| {preset} | failed: {e} |");
                std::process::exit(1);
            }
        }
        return;
    }
    header("preset");
    let me = std::env::current_exe().expect("own path");
    for preset in ["fast", "balanced", "accurate"] {
        let out = Command::new(&me).arg(preset).output().expect("child runs");
        print!("{}", String::from_utf8_lossy(&out.stdout));
    }
}

/// The table's two header lines, `first` naming its first column (what the rows vary).
fn header(first: &str) {
    println!(
        "| {first} | wall s | steps | sim s | H m | porosity | floor/weight | unbalanced | \
         mean overlap/D | k_n used / physical N/m | peak MB |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
}

/// Seeds 1..=n of the preset in `args[0]` (with `args[1..]` set), each in a child; prints
/// their rows and the mean +- sd of wall time and steps.
fn seeds(n: u64, args: &[String]) {
    let Some(preset) = args.first() else {
        eprintln!("bench_case1: --seeds N needs a preset");
        std::process::exit(2)
    };
    header("seed");
    let me = std::env::current_exe().expect("own path");
    let (mut walls, mut steps) = (Vec::new(), Vec::new());
    for seed in 1..=n {
        let out = Command::new(&me)
            .arg(preset)
            .args(&args[1..])
            .arg(format!("scene.seed={seed}"))
            .output()
            .expect("child runs");
        let row = String::from_utf8_lossy(&out.stdout).trim().to_string();
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        // "| preset | wall | steps | ...": the seed replaces the preset.
        let inner = cells
            .get(2..cells.len().saturating_sub(1))
            .unwrap_or_default();
        println!("| {seed} | {} |", inner.join(" | "));
        if let (Some(w), Some(s)) = (
            cells.get(2).and_then(|c| c.parse::<f64>().ok()),
            cells.get(3).and_then(|c| c.parse::<f64>().ok()),
        ) {
            walls.push(w);
            steps.push(s);
        }
    }
    let (w, sw, k) = mesogeo::geo_stats::compare::mean_sd(&walls);
    let (s, ss, _) = mesogeo::geo_stats::compare::mean_sd(&steps);
    println!(
        "\n{preset}: {k} of {n} seeds at rest; wall {w:.1} +- {sw:.1} s (mean +- sd), \
         steps {s:.0} +- {ss:.0}"
    );
}
