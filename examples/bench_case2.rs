//! Benchmark: the full 5000-disk Case 2 (pour, footing, load held, rest) per backend and
//! preset, against Flamant + gravity at O, A and B.
//!
//! ```text
//! cargo run --release --example bench_case2                         # rapier fast, balanced, accurate
//! cargo run --release --example bench_case2 -- dem/fast             # chosen rows (the DEM: ~hours)
//! cargo run --release --example bench_case2 -- rapier/fast footing.pressure=4000.0
//! ```
//! Arguments with `=` are `--set` overrides applied to every row. Prints one Markdown row per
//! run: wall time, how it ended, final and peak load over the target, settlement, and at each
//! control point sigma_zz, the shear ratio s and the principal rotation, measured (3 D
//! window) / theory (evaluated with the run's gamma, H, K0, load and footing position).

use mesogeo::SceneConfig;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case2_footing.toml");

fn row(kind: &str, preset: &str, sets: &[String]) -> String {
    let mut all = vec![
        format!("backend.kind=\"{kind}\""),
        format!("backend.preset=\"{preset}\""),
    ];
    all.extend(sets.iter().cloned());
    let cfg = match SceneConfig::load(std::path::Path::new(SCENE), &all) {
        Ok(c) => c,
        Err(e) => return format!("| {kind} | {preset} | - | bad scene: {e} |"),
    };
    let start = std::time::Instant::now();
    let mut peak_load = 0.0f64;
    let res = mesogeo::run_experiment(&cfg, 0, cfg.scene.seed, &mut |p| {
        if let Some(f) = p.footing {
            peak_load = peak_load.max(f.load_ratio);
        }
    });
    let wall = start.elapsed().as_secs_f64();
    match res {
        Err(e) => format!(
            "| {kind} | {preset} | {wall:.1} | {e} (largest load at a check: {peak_load:.3} of 2ap) |"
        ),
        Ok(e) => {
            let f = e.footing.as_ref().expect("the footing scene");
            let mut out = format!(
                "| {kind} | {preset} | {wall:.1} | held | {:.4} | {:.4} | {:.4} |",
                f.load / f.target_load,
                f.peak_load / f.target_load,
                f.settlement
            );
            for p in &e.points {
                let (m, t) = (p.measured.principal(), p.theory.principal());
                out.push_str(&format!(
                    " {}: szz {:.0}/{:.0} Pa, s {:.3}/{:.3}, rot {:.1}/{:.1} deg |",
                    p.name,
                    p.measured.szz,
                    p.theory.szz,
                    m.shear_ratio,
                    t.shear_ratio,
                    m.rotation_deg,
                    t.rotation_deg
                ));
            }
            out
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (sets, rows): (Vec<String>, Vec<String>) = args.into_iter().partition(|a| a.contains('='));
    let rows = if rows.is_empty() {
        vec![
            "rapier/fast".into(),
            "rapier/balanced".into(),
            "rapier/accurate".into(),
        ]
    } else {
        rows
    };
    println!(
        "machine: nproc = {}",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    println!(
        "| backend | preset | wall s | end | load/2ap | peak/2ap | settlement m | points: measured/theory |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for r in rows {
        let (kind, preset) = r.split_once('/').unwrap_or((r.as_str(), "fast"));
        println!("{}", row(kind, preset, &sets));
    }
}
