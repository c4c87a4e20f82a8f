//! Ensembles: many experiments of one scene, in parallel, resumable and sharded.
//!
//! Layout of an ensemble folder:
//! - `scene.toml`: the resolved scene (base seed included) and `ensemble.json` (mesogeo
//!   version, experiment count); a rerun with another scene in the same folder is refused;
//! - `parts/eNNNNNN/`: one complete experiment (the files of `mesogeo run`), written in a
//!   hidden temporary folder `.eNNNNNN.tmp` and renamed when complete, so a kill
//!   leaves no torn part; `.eNNNNNN.lock` is the claim of the process computing it
//!   (`claim`), so any number of processes (shards, or the same command twice) may run on
//!   one folder at once, each experiment computed once;
//! - `failed/eNNNNNN.txt`: why an experiment failed (it is retried on the next run), and with
//!   `--keep-failed` `failed/eNNNNNN/`: the last state of a pour that did not settle or a
//!   failed loading (NOT_SETTLED).
//!
//! With `--from BEDS`, experiment i starts from the bed of `BEDS/parts/eNNNNNN` (pour once,
//! load many): its seed is that bed's.
//!
//! The seed of experiment i is a function of the base seed and i alone (SplitMix64), so the
//! result does not depend on threads, shards or resumption.

pub mod claim;
pub mod shard;

use std::path::{Path, PathBuf};

use self::claim::Claim;
pub use self::shard::Shard;
use crate::SceneConfig;

use crate::{ExperimentError, Start, run_experiment_from, write_experiment, write_last_state};

/// How the experiments of an ensemble start and fail.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// An ensemble folder whose part i holds the bed experiment i starts from.
    pub from: Option<PathBuf>,
    /// Keep a failed loading's last state in `failed/eNNNNNN/`.
    pub keep_failed: bool,
}

/// The seed of experiment `i` of an ensemble with base seed `base` (SplitMix64 of both),
/// kept below 2^63 so that it is a TOML integer (each part stores its scene).
pub fn experiment_seed(base: u64, i: u64) -> u64 {
    let mut z = base
        ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0x632B_E59B_D9B4_E019);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) >> 1
}

/// What happened to one experiment.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Done,
    Skipped,
    Failed(String),
}

#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("{0}")]
    Io(String),
    #[error(
        "{dir} holds another ensemble (its scene.toml differs from this scene); use another --out or delete it"
    )]
    SceneChanged { dir: String },
}

fn io(p: &Path, e: impl std::fmt::Display) -> EnsembleError {
    EnsembleError::Io(format!("{}: {e}", p.display()))
}

pub fn part_dir(dir: &Path, i: u64) -> PathBuf {
    dir.join("parts").join(format!("e{i:06}"))
}

/// Prepares `dir` for `cfg`: stores the scene, or checks that the stored one is the same.
/// Safe when several processes prepare one folder at once: the scene is stored with a
/// no-replace link, so the first process's scene is the folder's and the others compare.
pub fn prepare(
    dir: &Path,
    cfg: &SceneConfig,
    experiments: u64,
    shard: Shard,
) -> Result<(), EnsembleError> {
    std::fs::create_dir_all(dir.join("parts")).map_err(|e| io(dir, e))?;
    let scene_path = dir.join("scene.toml");
    let text = cfg.to_toml().map_err(|e| io(&scene_path, e))?;
    if !scene_path.exists() {
        let tmp = dir.join(format!(".scene.toml.{}.tmp", std::process::id()));
        std::fs::write(&tmp, &text).map_err(|e| io(&tmp, e))?;
        let linked = std::fs::hard_link(&tmp, &scene_path);
        let _ = std::fs::remove_file(&tmp);
        match linked {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(io(&scene_path, e)),
        }
    }
    let stored = SceneConfig::load(&scene_path, &[]).map_err(|e| io(&scene_path, e))?;
    if &stored != cfg {
        return Err(EnsembleError::SceneChanged {
            dir: dir.display().to_string(),
        });
    }
    // The shard count is the ensemble's from its first sharded run on (`shard`).
    let stored = stored_shards(dir)?;
    if let Some(n) = stored
        && shard.n > 1
        && shard.n != n
    {
        return Err(EnsembleError::Io(format!(
            "{}: the ensemble has {n} shards (ensemble.json), not {}",
            dir.display(),
            shard.n
        )));
    }
    let mut meta = serde_json::json!({
        "mesogeo_version": env!("CARGO_PKG_VERSION"),
        "experiments": experiments,
    });
    if let Some(n) = stored.or((shard.n > 1).then_some(shard.n)) {
        meta["shards"] = n.into();
    }
    geo_io::write_text_atomic(&dir.join("ensemble.json"), &meta.to_string())
        .map_err(|e| io(dir, e))?;
    claim::sweep_abandoned(dir).map_err(|e| io(&dir.join("parts"), e))?;
    Ok(())
}

/// The shard count stored in `dir/ensemble.json` by the ensemble's first sharded run.
pub fn stored_shards(dir: &Path) -> Result<Option<u64>, EnsembleError> {
    let p = dir.join("ensemble.json");
    let text = match std::fs::read_to_string(&p) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io(&p, e)),
    };
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| io(&p, e))?;
    Ok(v.get("shards").and_then(serde_json::Value::as_u64))
}

/// Runs (or skips, when complete) experiment `i` into its part folder, if no other process
/// holds it; `None` when one does (the caller retries with [`run_claimed`] and waits).
pub fn try_run_one(dir: &Path, cfg: &SceneConfig, i: u64, opts: &Options) -> Option<Outcome> {
    if part_dir(dir, i).join("summary.parquet").exists() {
        return Some(Outcome::Skipped);
    }
    match Claim::try_take(dir, i) {
        Ok(Some(c)) => Some(run_claimed(dir, cfg, i, opts, &c)),
        Ok(None) => None,
        Err(e) => Some(Outcome::Failed(format!(
            "experiment {i}: claiming {}: {e}",
            claim::lock_path(dir, i).display()
        ))),
    }
}

/// Runs (or skips, when complete) experiment `i`, waiting for another process that holds
/// it: when this returns, the experiment is complete or failed (by this process or the
/// other), or its holder died and this process computed it.
pub fn run_one(dir: &Path, cfg: &SceneConfig, i: u64, opts: &Options) -> Outcome {
    if part_dir(dir, i).join("summary.parquet").exists() {
        return Outcome::Skipped;
    }
    let asked = std::time::SystemTime::now();
    match Claim::take(dir, i) {
        Ok(c) => failed_since(dir, i, asked).unwrap_or_else(|| run_claimed(dir, cfg, i, opts, &c)),
        Err(e) => Outcome::Failed(format!(
            "experiment {i}: claiming {}: {e}",
            claim::lock_path(dir, i).display()
        )),
    }
}

/// The failure another process recorded for experiment `i` since `t` (while this one
/// waited for its claim): the same seed would fail the same way, so it is not redone.
fn failed_since(dir: &Path, i: u64, t: std::time::SystemTime) -> Option<Outcome> {
    let f = dir.join("failed").join(format!("e{i:06}.txt"));
    let modified = std::fs::metadata(&f).and_then(|m| m.modified()).ok()?;
    if modified < t {
        return None;
    }
    let text = std::fs::read_to_string(&f).ok()?;
    Some(Outcome::Failed(text.trim_end().to_string()))
}

/// Experiment `i` under its claim: whatever temporary folder of `i` exists is abandoned
/// (its writer held the claim and is gone), and so is a final folder without a summary.
fn run_claimed(dir: &Path, cfg: &SceneConfig, i: u64, opts: &Options, _claim: &Claim) -> Outcome {
    let final_dir = part_dir(dir, i);
    if final_dir.join("summary.parquet").exists() {
        return Outcome::Skipped;
    }
    // One path, not a listing of `parts/` per experiment (which grows with the ensemble);
    // an earlier version's `.eNNNNNN.<pid>.tmp` goes with the sweep at the next start.
    let tmp = claim::temporary_path(dir, i);
    let _ = std::fs::remove_dir_all(&tmp);
    if final_dir.exists() {
        let _ = std::fs::remove_dir_all(&final_dir);
    }
    let failed = dir.join("failed").join(format!("e{i:06}.txt"));
    let kept = dir.join("failed").join(format!("e{i:06}"));
    let mut last = None;
    let mut seed = experiment_seed(cfg.scene.seed, i);
    let res: Result<(), String> = (|| {
        let start = match &opts.from {
            Some(beds) => {
                let bed = part_dir(beds, i);
                crate::bed::bed_from(&bed, cfg)
                    .map_err(|e| format!("bed {}: {e}", bed.display()))?
            }
            None => Start::Pour,
        };
        seed = start.seed_or(seed);
        let mut c = cfg.clone();
        c.scene.seed = seed;
        let e = run_experiment_from(&c, i, seed, &start, &mut |_| {}, &mut last)
            .map_err(|e| e.to_string())?;
        write_experiment(&tmp, &c, &e).map_err(|e: ExperimentError| e.to_string())?;
        Ok(())
    })();
    match res {
        Ok(()) => match std::fs::rename(&tmp, &final_dir) {
            Ok(()) => {
                let _ = std::fs::remove_file(&failed);
                let _ = std::fs::remove_dir_all(&kept);
                Outcome::Done
            }
            Err(e) => Outcome::Failed(format!("renaming {}: {e}", tmp.display())),
        },
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            let reason = format!("experiment {i} (seed {seed}): {e}");
            let _ = std::fs::create_dir_all(dir.join("failed"));
            let _ = geo_io::write_text_atomic(&failed, &format!("{reason}\n"));
            if let (true, Some(l)) = (opts.keep_failed, &last) {
                let _ = write_last_state(&kept, i, l, &reason);
            }
            Outcome::Failed(reason)
        }
    }
}

/// Runs the experiments of `shard` among 0..experiments on as many worker threads as the
/// current rayon pool has, calling `progress` after each one (from the workers).
///
/// The workers are plain threads taking the next index from a shared counter, not rayon
/// tasks: a rayon worker that blocks in polars' own pool (every Parquet write does) steals
/// more work from its pool meanwhile, so experiments piled up simulated but unwritten, one
/// stack frame each, until the queue ran dry (seen: 62 unwritten parts and one core busy on
/// a Case 1 ensemble). A plain thread just waits: at most one experiment per worker is in
/// flight, which is what bounds memory and what a kill can lose.
///
/// Each worker runs its experiments inside a rayon pool of one thread of its own: the
/// DEM's two parallel loops per step would otherwise be injected into the global pool from
/// outside it, twice per step per worker, all workers contending for the same threads,
/// while the ensemble already keeps every core busy with experiments. The DEM's results
/// do not depend on the thread count (tested), so neither do the ensemble's.
pub fn run_ensemble(
    dir: &Path,
    cfg: &SceneConfig,
    experiments: u64,
    shard: Shard,
    opts: &Options,
    progress: &(dyn Fn(u64, &Outcome) + Sync),
) -> Result<Vec<(u64, Outcome)>, EnsembleError> {
    prepare(dir, cfg, experiments, shard)?;
    let ids: Vec<u64> = (0..experiments).filter(|&i| shard.contains(i)).collect();
    let workers = rayon::current_num_threads().clamp(1, ids.len().max(1));
    let done = std::sync::Mutex::new(Vec::with_capacity(ids.len()));
    let deferred = std::sync::Mutex::new(Vec::new());
    // First the experiments nobody holds, then those another process held, waiting for it:
    // a process returns when every experiment of its shard is complete or failed.
    let try_pass = |i: u64| match try_run_one(dir, cfg, i, opts) {
        Some(o) => Some(o),
        None => {
            if let Ok(mut d) = deferred.lock() {
                d.push(i);
            }
            None
        }
    };
    run_workers(&ids, workers, &try_pass, progress, &done);
    let mut later = deferred.into_inner().unwrap_or_default();
    later.sort_unstable();
    run_workers(
        &later,
        workers,
        &|i| Some(run_one(dir, cfg, i, opts)),
        progress,
        &done,
    );
    let _ = claim::sweep_abandoned(dir);
    let mut out = done.into_inner().unwrap_or_default();
    out.sort_by_key(|(i, _)| *i);
    Ok(out)
}

/// Runs `job` over `ids` on `workers` plain threads taking the next index from a shared
/// counter (see [`run_ensemble`] for why not rayon tasks), each inside a rayon pool of
/// one thread of its own; an index whose job returns `None` is left to a later pass.
fn run_workers(
    ids: &[u64],
    workers: usize,
    job: &(dyn Fn(u64) -> Option<Outcome> + Sync),
    progress: &(dyn Fn(u64, &Outcome) + Sync),
    done: &std::sync::Mutex<Vec<(u64, Outcome)>>,
) {
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                let own = rayon::ThreadPoolBuilder::new().num_threads(1).build().ok();
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&i) = ids.get(k) else { break };
                    let o = match &own {
                        Some(pool) => pool.install(|| job(i)),
                        None => job(i),
                    };
                    let Some(o) = o else { continue };
                    progress(i, &o);
                    if let Ok(mut d) = done.lock() {
                        d.push((i, o));
                    }
                }
            });
        }
    });
}
