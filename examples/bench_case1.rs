//! Benchmark: the full 5000-disk Case 1 pour and settle on each rapier preset.
//!
//! ```text
//! cargo run --release --example bench_case1              # all presets, one child each
//! cargo run --release --example bench_case1 -- fast      # one preset
//! ```
//! Each preset runs in its own child process so that its peak memory (VmHWM) is its own.
//! Prints a Markdown table: wall time, steps, simulated time, H, porosity, floor reaction /
//! weight, unbalanced force ratio, mean overlap / D, k_n realised vs physical, peak memory.

use std::process::Command;

use mesogeo::geo_sim::SceneConfig;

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
    let args: Vec<String> = std::env::args().skip(1).collect();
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
    println!(
        "| preset | wall s | steps | sim s | H m | porosity | floor/weight | unbalanced | \
         mean overlap/D | k_n used / physical N/m | peak MB |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let me = std::env::current_exe().expect("own path");
    for preset in ["fast", "balanced", "accurate"] {
        let out = Command::new(&me).arg(preset).output().expect("child runs");
        print!("{}", String::from_utf8_lossy(&out.stdout));
    }
}
