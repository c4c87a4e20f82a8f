//! The `mesogeo` command line: a thin layer over the workspace libraries.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use mesogeo::geo_sim::{Progress, SceneConfig};

#[derive(Parser)]
#[command(
    name = "mesogeo",
    version,
    about = "Mesoscale geotechnics: DEM ensembles, extensive stresses, statistics"
)]
struct Cli {
    #[command(subcommand)]
    verb: Verb,
}

#[derive(Subcommand)]
enum Verb {
    /// Pour and settle one experiment; write particles, contacts, stress and summary Parquet
    /// files into --out.
    Run(RunArgs),
}

#[derive(clap::Args)]
struct RunArgs {
    /// Scene file (TOML), e.g. examples/case1_gravity.toml.
    scene: PathBuf,
    /// Output folder (created; existing files of the same names are replaced).
    #[arg(long)]
    out: PathBuf,
    /// Seed of the pour (default: the scene's scene.seed).
    #[arg(long)]
    seed: Option<u64>,
    /// Backend: rapier (same as --set backend.kind=...).
    #[arg(long)]
    backend: Option<String>,
    /// Fidelity preset: fast, balanced, accurate (same as --set backend.preset=...).
    #[arg(long)]
    preset: Option<String>,
    /// Override any scene value: --set particles.count=500 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res = match cli.verb {
        Verb::Run(a) => run(a),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("mesogeo: error: {}", chain.join(": "));
            ExitCode::from(2)
        }
    }
}

/// Reports progress on stderr: a bar on a terminal, a log line every few seconds otherwise.
struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    last_log: Instant,
}

impl Reporter {
    fn new(max_sim_time: f64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new((max_sim_time * 1000.0).ceil() as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} t={msg} [{bar:30}] {elapsed_precise}, at most {eta} left",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        Self {
            bar,
            last_log: Instant::now(),
        }
    }

    fn progress(&mut self, p: &Progress) {
        let msg = format!(
            "{:.3}s unbalanced={:.2e} ke={:.2e} net={:.2e}",
            p.sim_time, p.unbalanced_force_ratio, p.kinetic_energy_ratio, p.net_force_ratio
        );
        match &self.bar {
            Some(b) => {
                b.set_position((p.sim_time * 1000.0) as u64);
                b.set_message(msg);
            }
            None => {
                if self.last_log.elapsed() >= Duration::from_secs(2) {
                    self.last_log = Instant::now();
                    eprintln!(
                        "mesogeo: step {} t={msg} wall={:.1}s (cap {:.1}s simulated)",
                        p.steps, p.wall_time, p.max_sim_time
                    );
                }
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

fn run(a: RunArgs) -> Result<()> {
    let mut sets = Vec::new();
    if let Some(b) = &a.backend {
        sets.push(format!("backend.kind=\"{b}\""));
    }
    if let Some(p) = &a.preset {
        sets.push(format!("backend.preset=\"{p}\""));
    }
    sets.extend(a.sets.iter().cloned());
    let cfg = SceneConfig::load(&a.scene, &sets)?;
    let seed = a.seed.unwrap_or(cfg.scene.seed);
    let mut rep = Reporter::new(cfg.settle.max_sim_time);
    let res = mesogeo::run_experiment(&cfg, 0, seed, &mut |p| rep.progress(p));
    rep.finish();
    let e = res.with_context(|| format!("experiment with seed {seed}"))?;
    mesogeo::write_experiment(&a.out, &e)
        .with_context(|| format!("writing {}", a.out.display()))?;
    let s = &e.summary;
    if a.json {
        let v = serde_json::json!({
            "out": a.out.display().to_string(),
            "experiment": s.experiment,
            "seed": s.seed,
            "scene": s.scene,
            "backend": s.backend,
            "preset": s.preset,
            "particles": s.particles,
            "height": s.height,
            "porosity": s.porosity,
            "steps": s.steps,
            "sim_time": s.sim_time,
            "wall_time": s.wall_time,
            "floor_reaction_over_weight": s.floor_reaction_over_weight,
            "unbalanced_force_ratio": s.unbalanced_force_ratio,
            "kinetic_energy_ratio": s.kinetic_energy_ratio,
            "mean_overlap_over_d": s.mean_overlap_over_d,
            "max_overlap_over_d": s.max_overlap_over_d,
            "coordination": s.coordination,
            "dt": s.dt,
            "kn_used": s.kn_used,
            "kn_physical": s.kn_physical,
        });
        println!("{v}");
    } else {
        println!(
            "settled {} disks ({} / {}) in {:.2} s wall, {} steps, {:.3} s simulated\n\
             H = {:.4} m, porosity n = {:.4}, floor reaction / weight = {:.5}, \
             unbalanced force ratio = {:.2e}\nwrote {}/{{particles,contacts,stress,summary}}.parquet",
            s.particles,
            s.backend,
            s.preset,
            s.wall_time,
            s.steps,
            s.sim_time,
            s.height,
            s.porosity,
            s.floor_reaction_over_weight,
            s.unbalanced_force_ratio,
            a.out.display()
        );
    }
    Ok(())
}
