//! The `mesogeo` command line: a thin layer over the workspace libraries.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use mesogeo::SceneConfig;

mod compare_cli;
mod ensemble_cli;
mod exit;
mod outdir;
mod progress;
mod stats_cli;
mod values;
mod vtk_out;
use progress::Reporter;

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
    /// Pour and settle one experiment (with a footing: then load it); write its Parquet
    /// tables (particles, contacts, stress, samples, profile, summary, bed, bed_springs;
    /// with a footing also control and footing; `[output] tables` chooses) and scene.toml
    /// into --out.
    Run(RunArgs),
    /// Run M experiments of a scene in parallel into a resumable folder (--shard K/N).
    Ensemble(ensemble_cli::EnsembleArgs),
    /// Continuum stresses at a point: gravity, plus a strip load with --pressure; principal
    /// stresses, shear ratio and rotation.
    Theory(stats_cli::TheoryArgs),
    /// Exact tails of the total load of N grains (sum of N exponentials).
    Reliability(stats_cli::ReliabilityArgs),
    /// Benchmarks: `mesogeo bench tradeoff` measures the speed/accuracy trade.
    Bench(BenchArgs),
    /// Write a run folder's packing as VTK files for ParaView (disks.vtp, contacts.vtp).
    Export(ExportArgs),
    /// Fit a distribution to a Parquet column and test the fit.
    Fit(stats_cli::FitArgs),
    /// Compare the samples of a folder of experiments with theory (comparison.parquet).
    Analyze(stats_cli::AnalyzeArgs),
    /// Several ensembles of one Case 1 scene side by side (e.g. backends and presets):
    /// statistics per row with experiment-level intervals, differences from a reference,
    /// permutation tests; compare.parquet, compare_tests.parquet, compare.md, figures.
    Compare(compare_cli::CompareArgs),
    /// Print a completion script for a shell, e.g. `mesogeo completions bash >
    /// ~/.local/share/bash-completion/completions/mesogeo`.
    Completions(CompletionsArgs),
}

#[derive(clap::Args)]
struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    shell: clap_complete::Shell,
}

fn completions(a: CompletionsArgs) -> Result<()> {
    use clap::CommandFactory;
    clap_complete::generate(
        a.shell,
        &mut Cli::command(),
        "mesogeo",
        &mut std::io::stdout(),
    );
    Ok(())
}

#[derive(clap::Args)]
struct RunArgs {
    /// Scene file (TOML), e.g. examples/case1_gravity.toml.
    scene: PathBuf,
    /// Output folder: created, or empty; with --force an earlier run's folder, whose run
    /// files are replaced (other files stay).
    #[arg(long)]
    out: PathBuf,
    /// Replace the files of an earlier run in --out (never an ensemble's folder).
    #[arg(long)]
    force: bool,
    /// Seed of the pour (default: the scene's scene.seed).
    #[arg(long)]
    seed: Option<u64>,
    #[command(flatten)]
    scene_args: SceneArgs,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
    /// Also write VTK files for ParaView: disks.vtp, contacts.vtp, box.vtp (with a footing
    /// also footing.vtp, bed_disks.vtp and the two states' run.pvd).
    #[arg(long)]
    vtk: bool,
    /// Start from the deposited packing saved in this run folder or ensemble part
    /// (bed.parquet), instead of pouring: its seed is the run's.
    #[arg(long, value_name = "DIR")]
    from: Option<PathBuf>,
    /// When the pour does not settle or the footing's loading fails, keep the last state in
    /// OUT/unsettled/ (Parquet, and VTK with --vtk), marked NOT_SETTLED.
    #[arg(long)]
    keep_failed: bool,
}

#[derive(clap::Args)]
struct BenchArgs {
    /// What to measure.
    #[arg(value_enum)]
    what: values::BenchTarget,
    /// A small scene (200 disks, two seeds, E = 1e8 Pa for the DEM): a few minutes.
    #[arg(long)]
    quick: bool,
    /// Scene to pour (default: examples/case1_gravity.toml with 400 disks in 0.2 m).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Seeds, one packing each (default 1,2,3,4,5; with --quick 1,2): the intervals are over
    /// these packings.
    #[arg(long, value_delimiter = ',')]
    seeds: Option<Vec<u64>>,
    /// Folder for tradeoff.parquet.
    #[arg(long, default_value = "tradeoff")]
    out: PathBuf,
    /// Override any scene value (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Print the rows and the figure list as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

const CASE1: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");

fn bench(a: BenchArgs) -> Result<()> {
    let values::BenchTarget::Tradeoff = a.what;
    let mut sets: Vec<String> = if a.quick {
        vec![
            "particles.count=200".into(),
            "domain.width=0.15".into(),
            "particles.youngs_modulus=1e8".into(),
        ]
    } else {
        vec!["particles.count=400".into(), "domain.width=0.2".into()]
    };
    sets.push("control_points=[]".into());
    sets.extend(a.sets.iter().cloned());
    let path = a.scene.clone().unwrap_or_else(|| PathBuf::from(CASE1));
    let cfg = SceneConfig::load(&path, &sets)?;
    let seeds = a.seeds.clone().unwrap_or_else(|| {
        if a.quick {
            vec![1, 2]
        } else {
            (1..=5).collect()
        }
    });
    let rows =
        mesogeo::tradeoff::tradeoff(&cfg, &mesogeo::tradeoff::ALL, &seeds, &mut |b, p, s| {
            eprintln!("mesogeo: bench tradeoff: {b} / {p}, seed {s}");
        })?;
    let mut df = mesogeo::tradeoff::frame(&rows)?;
    std::fs::create_dir_all(&a.out).with_context(|| exit::Writing(a.out.display().to_string()))?;
    mesogeo::geo_io::write_parquet_atomic(&mut df, &a.out.join("tradeoff.parquet"))?;
    let figures = mesogeo::tradeoff::pareto_figures(&rows, &a.out)?;
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "rows": rows,
                "particles": cfg.particles.count,
                "seeds": seeds,
                "figures": figures.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
            })
        );
    } else {
        println!("{}", mesogeo::tradeoff::markdown(&rows));
        println!(
            "wrote {} and the Pareto figures pareto_porosity, pareto_cv, pareto_sigma (SVG + PNG)",
            a.out.join("tradeoff.parquet").display()
        );
    }
    Ok(())
}

#[derive(clap::Args)]
struct ExportArgs {
    /// A run folder (or an ensemble part) holding particles/contacts/stress.parquet.
    dir: PathBuf,
    /// Write VTK PolyData (disks.vtp, contacts.vtp, box.vtp, footing.vtp): the default and
    /// only format, accepted for scripts that name it.
    #[arg(long)]
    vtk: bool,
}

fn export(a: ExportArgs) -> Result<()> {
    let _vtk_is_the_format = a.vtk;
    let (disks, contacts, stresses) = mesogeo::geo_io::read_run(&a.dir)?;
    // The box and the footing come from the run's stored scene and footing history.
    let scene = a.dir.join("scene.toml");
    let cfg = SceneConfig::load(&scene, &[])
        .with_context(|| format!("{}: the run's scene (for the box)", a.dir.display()))?;
    let history = a.dir.join("footing.parquet");
    let footing = match (&cfg.footing, history.exists()) {
        (Some(f), true) => {
            let df = mesogeo::geo_io::read_parquet(&history)?;
            let bottom = mesogeo::geo_io::column_f64(&df, "bottom", &history)?;
            bottom.last().map(|&b| mesogeo::geo_core::Footing {
                x: f.x,
                half_width: 0.5 * f.width,
                bottom: b,
                height: mesogeo::geo_sim::scene::footing::HEIGHT_DIAMETERS * cfg.particles.diameter,
            })
        }
        _ => None,
    };
    vtk_out::write_state(
        &a.dir,
        &vtk_out::State {
            disks: &disks,
            contacts: &contacts,
            stresses: stresses.as_deref(),
            width: cfg.domain.width,
            footing,
        },
    )?;
    println!(
        "wrote {0}/disks.vtp ({1} disks), {0}/contacts.vtp ({2} contacts), {0}/box.vtp{3}",
        a.dir.display(),
        disks.len(),
        contacts.len(),
        if footing.is_some() {
            " and footing.vtp"
        } else {
            ""
        }
    );
    Ok(())
}

/// How a scene file is read: the overrides every simulating verb takes.
#[derive(clap::Args)]
pub struct SceneArgs {
    /// Backend (same as --set backend.kind=...).
    #[arg(long, value_enum)]
    backend: Option<values::BackendArg>,
    /// Fidelity preset (same as --set backend.preset=...).
    #[arg(long, value_enum)]
    preset: Option<values::PresetArg>,
    /// Override any scene value: --set particles.count=500 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

impl SceneArgs {
    /// Loads and validates `path` with these overrides.
    pub fn load(&self, path: &std::path::Path) -> Result<SceneConfig> {
        let mut sets = Vec::new();
        if let Some(b) = &self.backend {
            sets.push(format!("backend.kind=\"{}\"", values::name(b)));
        }
        if let Some(p) = &self.preset {
            sets.push(format!("backend.preset=\"{}\"", values::name(p)));
        }
        sets.extend(self.sets.iter().cloned());
        let cfg = SceneConfig::load(path, &sets)?;
        let unread = cfg.backend.unread_keys();
        if !unread.is_empty() {
            eprintln!(
                "mesogeo: note: the {} backend does not read {} (the other backend's \
                 settings): they have no effect on this run",
                cfg.backend.kind.name(),
                unread.join(", ")
            );
        }
        if cfg.control_points.is_empty() && cfg.control_rows.is_empty() {
            eprintln!(
                "mesogeo: note: {} has no [[control_points]] or [[control_rows]]: the runs \
                 write packings and per-disk stresses, and samples.parquet has no rows",
                path.display()
            );
        }
        Ok(cfg)
    }
}

/// Parses the command line. A negative number after a flag is that flag's value (refused by
/// its type with the flag named: `--seed -1`), not an unknown argument.
fn parse() -> Result<Cli, clap::Error> {
    use clap::{CommandFactory, FromArgMatches};
    let cmd = Cli::command().mut_subcommands(|c| c.allow_negative_numbers(true));
    Cli::from_arg_matches(&cmd.try_get_matches()?)
}

fn main() -> ExitCode {
    let cli = match parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind::{DisplayHelp, DisplayVersion};
            if matches!(e.kind(), DisplayHelp | DisplayVersion) {
                e.exit();
            }
            // One line naming the argument; `--help` has the rest.
            let text = e.render().to_string();
            let head: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let first = head.join(" ");
            let first = first.trim_start_matches("error: ");
            // clap's suggestion ("tip: a similar argument exists: '--seed'") is worth keeping.
            let tips: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| l.starts_with("tip:"))
                .collect();
            let tip = if tips.is_empty() {
                String::new()
            } else {
                format!("; {}", tips.join("; "))
            };
            eprintln!("mesogeo: error: {first}{tip} (see --help)");
            return ExitCode::from(exit::USAGE);
        }
    };
    let res = match cli.verb {
        Verb::Run(a) => run(a),
        Verb::Ensemble(a) => ensemble_cli::ensemble(a),
        Verb::Theory(a) => stats_cli::theory(a),
        Verb::Reliability(a) => stats_cli::reliability(a),
        Verb::Fit(a) => stats_cli::fit(a),
        Verb::Export(a) => export(a),
        Verb::Bench(a) => bench(a),
        Verb::Analyze(a) => stats_cli::analyze(a),
        Verb::Compare(a) => compare_cli::run(a),
        Verb::Completions(a) => completions(a),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("mesogeo: error: {}", one_line(&e));
            ExitCode::from(exit::code(&e))
        }
    }
}

/// The error's chain on one line, each cause once: an I/O error's text is already in the
/// message of the error that carries it.
fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for c in e.chain() {
        let t = c.to_string();
        if out.contains(&t) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&t);
    }
    out.replace('\n', " ")
}

fn run(a: RunArgs) -> Result<()> {
    let cfg = a.scene_args.load(&a.scene)?;
    outdir::check_run_dir(&a.out, a.force)?;
    let start = match &a.from {
        Some(dir) => mesogeo::bed::bed_from(dir, &cfg)
            .with_context(|| format!("--from {}", dir.display()))?,
        None => mesogeo::Start::Pour,
    };
    let seed = start.seed_or(a.seed.unwrap_or(cfg.scene.seed));
    if let Some(s) = a.seed.filter(|&s| s != seed) {
        crate::exit::usage!(
            "--seed {s} with --from: the bed was poured with seed {seed}; drop --seed"
        );
    }
    let mut cfg = cfg;
    cfg.scene.seed = seed;
    let mut rep = Reporter::new(&cfg.settle);
    let mut last = None;
    let res =
        mesogeo::run_experiment_from(&cfg, 0, seed, &start, &mut |p| rep.progress(p), &mut last);
    rep.finish();
    let e = match res {
        Ok(e) => e,
        Err(err) => {
            if let (true, Some(l)) = (a.keep_failed, &last) {
                let dir = a.out.join("unsettled");
                mesogeo::write_last_state(&dir, 0, l, &err.to_string())
                    .with_context(|| exit::Writing(dir.display().to_string()))?;
                if a.vtk {
                    let s = &l.snapshot;
                    vtk_out::write_state(
                        &dir,
                        &vtk_out::State {
                            disks: &s.disks,
                            contacts: &s.contacts,
                            stresses: None,
                            width: s.domain.width,
                            footing: s.footing,
                        },
                    )?;
                }
                eprintln!(
                    "mesogeo: the failed run's last state (not settled) is in {}",
                    dir.display()
                );
            }
            return Err(err).with_context(|| format!("experiment with seed {seed}"));
        }
    };
    if a.force {
        outdir::clear_run_files(&a.out)?;
    }
    mesogeo::write_experiment(&a.out, &cfg, &e)
        .with_context(|| exit::Writing(a.out.display().to_string()))?;
    if cfg.output.writes(mesogeo::scene::Table::Profile) {
        // The figure of the frames just written, built again in memory (not read back).
        mesogeo::analysis::figures::profile_figure(
            &mesogeo::geo_io::profile_frame(e.index, &e.profile)?,
            &mesogeo::geo_io::summary_frame(std::slice::from_ref(&e.summary))?,
            &cfg.scene.name,
            &a.out.join("profile"),
        )
        .with_context(|| exit::Writing(a.out.join("profile.svg").display().to_string()))?;
    }
    if a.vtk {
        let snap = &e.outcome.snapshot;
        vtk_out::write_state(
            &a.out,
            &vtk_out::State {
                disks: &snap.disks,
                contacts: &snap.contacts,
                stresses: Some(&e.stresses),
                width: snap.domain.width,
                footing: snap.footing,
            },
        )?;
        if snap.footing.is_some() {
            vtk_out::write_bed_series(&a.out, &e.bed.disks, e.bed.sim_time, snap.meta.sim_time)?;
        }
    }
    let s = &e.summary;
    if a.json {
        let mut v = serde_json::to_value(s).context("summary as JSON")?;
        if let Some(o) = v.as_object_mut() {
            o.insert("out".into(), a.out.display().to_string().into());
        }
        println!("{v}");
    } else {
        println!(
            "{} {} disks ({} / {}) in {:.2} s wall, {} steps, {:.3} s simulated\n\
             H = {:.4} m, porosity n = {:.4}, floor reaction / weight = {:.5}, \
             unbalanced force ratio = {:.2e}\nwrote {}/{{particles,contacts,stress,samples,profile,summary}}.parquet and scene.toml",
            match &e.footing {
                // A push is measured where it stopped, moving: not a packing at rest.
                Some(f) if f.end != mesogeo::geo_sim::scene::footing::FootingEnd::Held => {
                    "stopped the footing on"
                }
                _ => "settled",
            },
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
        if let Some(f) = &e.footing {
            println!(
                "footing ({}): {}, load {:.4e} N/m = {:.3} x 2ap after {:.2} mm of travel \
                 (settlement {:.2} mm), footing velocity {:.3e} m/s, kinetic energy ratio {:.2e}",
                f.protocol.name(),
                f.end.name(),
                f.load,
                f.load / f.target_load,
                1e3 * f.travel,
                1e3 * f.settlement,
                f.velocity,
                s.kinetic_energy_ratio
            );
        }
    }
    Ok(())
}
