//! `mesogeo ensemble`: the CLI over `mesogeo::ensemble`.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use mesogeo::ensemble::shard::{self, SlurmArray};
use mesogeo::ensemble::{Outcome, Shard, run_ensemble};

#[derive(clap::Args)]
pub struct EnsembleArgs {
    /// Scene file (TOML).
    scene: PathBuf,
    /// Number of experiments M (indices 0..M).
    #[arg(long)]
    experiments: u64,
    /// Ensemble folder: rerunning the same command resumes it.
    #[arg(long)]
    out: PathBuf,
    /// Run only the experiments i with i mod N == K (default in a Slurm array:
    /// K = SLURM_ARRAY_TASK_ID mod N, N from --shards, the ensemble's ensemble.json or
    /// SLURM_ARRAY_TASK_COUNT; else all).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// The ensemble's shard count N, for Slurm array tasks (fixed by the ensemble's first
    /// sharded run and stored in ensemble.json; resubmitted indices keep it).
    #[arg(long, value_name = "N")]
    shards: Option<u64>,
    /// Experiments run in parallel (default: the number of cores).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    scene_args: crate::SceneArgs,
    /// Start experiment i from the bed of DIR/parts/eNNNNNN (an earlier ensemble of the
    /// same grains, box and backend) instead of pouring: pour once, load many.
    #[arg(long, value_name = "DIR")]
    from: Option<PathBuf>,
    /// Keep the last state of a pour that did not settle or a failed loading in
    /// OUT/failed/eNNNNNN/ (marked NOT_SETTLED).
    #[arg(long)]
    keep_failed: bool,
    /// Print one JSON object with the counts.
    #[arg(long)]
    json: bool,
}

fn shard_from(a: &EnsembleArgs) -> Result<Shard> {
    let array = SlurmArray::from_env(|k| std::env::var(k).ok())
        .map_err(|e| anyhow::Error::new(crate::exit::BadInput(e)))?;
    let stored = mesogeo::ensemble::stored_shards(&a.out)?;
    shard::resolve(a.shard.as_deref(), a.shards, stored, array.as_ref())
        .map_err(|e| anyhow::Error::new(crate::exit::BadInput(e)))
}

pub fn ensemble(a: EnsembleArgs) -> Result<()> {
    if a.experiments == 0 {
        crate::exit::bad_input!("--experiments = 0 is out of range: allowed at least 1");
    }
    let cfg = a.scene_args.load(&a.scene)?;
    crate::outdir::check_ensemble_dir(&a.out)?;
    let shard = shard_from(&a)?;
    let threads = a.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    if threads == 0 {
        crate::exit::bad_input!("--threads = 0 is out of range: allowed at least 1");
    }
    let mine = (0..a.experiments).filter(|&i| shard.contains(i)).count() as u64;
    // The bar, its rate and its ETA count the experiments this invocation runs: parts
    // complete before it started (a resumed ensemble) are not its work.
    let before: std::collections::HashSet<u64> = (0..a.experiments)
        .filter(|&i| shard.contains(i))
        .filter(|&i| {
            mesogeo::ensemble::part_dir(&a.out, i)
                .join("summary.parquet")
                .exists()
        })
        .collect();
    let complete = before.len() as u64;
    let todo = mine - complete;
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(todo);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "[{bar:30}] {pos}/{len} experiments to run, {per_sec}, {eta} left {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        if complete > 0 {
            b.set_message(format!("({complete} complete before)"));
        }
        // Drawn from the start, not when the first experiment ends.
        b.enable_steady_tick(Duration::from_millis(500));
        b
    });
    let start = Instant::now();
    let log = Mutex::new((Instant::now(), 0u64, todo));
    let progress = |i: u64, o: &Outcome| {
        if before.contains(&i) {
            return;
        }
        let skipped = *o == Outcome::Skipped;
        if let Some(b) = &bar {
            // Skipped now: completed by another process meanwhile; not this one's work.
            if skipped {
                b.dec_length(1);
            } else {
                b.inc(1);
            }
            if let Outcome::Failed(r) = o {
                b.println(format!("mesogeo: failed: {r}"));
            }
            return;
        }
        let Ok(mut g) = log.lock() else { return };
        if skipped {
            g.2 = g.2.saturating_sub(1);
        } else {
            g.1 += 1;
        }
        if let Outcome::Failed(r) = o {
            eprintln!("mesogeo: failed: {r}");
        }
        if !skipped && (g.0.elapsed() >= Duration::from_secs(2) || g.1 == g.2) {
            g.0 = Instant::now();
            let el = start.elapsed().as_secs_f64();
            let rate = g.1 as f64 / el.max(1e-9);
            eprintln!(
                "mesogeo: {}/{} experiments run (last {i}), {rate:.3}/s, ~{:.0} s left",
                g.1,
                g.2,
                g.2.saturating_sub(g.1) as f64 / rate.max(1e-9)
            );
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("thread pool")?;
    let opts = mesogeo::ensemble::Options {
        from: a.from.clone(),
        keep_failed: a.keep_failed,
    };
    if let Some(beds) = &opts.from
        && !beds.join("parts").is_dir()
    {
        crate::exit::bad_input!(
            "--from {}: no parts/ folder (an ensemble folder of beds is needed)",
            beds.display()
        );
    }
    let res =
        pool.install(|| run_ensemble(&a.out, &cfg, a.experiments, shard, &opts, &progress))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let done = res.iter().filter(|r| r.1 == Outcome::Done).count();
    let skipped = res.iter().filter(|r| r.1 == Outcome::Skipped).count();
    let failed: Vec<u64> = res
        .iter()
        .filter(|r| matches!(r.1, Outcome::Failed(_)))
        .map(|r| r.0)
        .collect();
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "out": a.out.display().to_string(), "shard": format!("{}/{}", shard.k, shard.n),
                "done": done, "skipped": skipped, "failed": failed,
                "wall_time": start.elapsed().as_secs_f64(),
            })
        );
    } else {
        println!(
            "shard {}/{}: {done} run, {skipped} already complete, {} failed in {:.1} s; parts in {}",
            shard.k,
            shard.n,
            failed.len(),
            start.elapsed().as_secs_f64(),
            a.out.join("parts").display()
        );
    }
    if !failed.is_empty() {
        return Err(crate::exit::ExperimentsFailed {
            failed: failed.len(),
            dir: a.out.join("failed").display().to_string(),
        }
        .into());
    }
    Ok(())
}
