//! `mesogeo ensemble`: sharded equals unsharded, a SIGKILL mid-run resumes cleanly.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use polars::prelude::*;

/// The test scene: 120 disks in a 0.1 m box, one control point.
fn scene_text() -> String {
    common::scene_toml("ens", 3, 120, 0.1) + &common::control_point(0.04)
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mesogeo"))
}

fn ensemble(scene: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    bin()
        .args(["ensemble", scene, "--experiments", "6", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .expect("runs")
}

fn read(p: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(p).unwrap())
        .finish()
        .unwrap()
}

use common::part_entries as parts;

#[test]
fn shards_together_give_exactly_the_unsharded_result() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("s.toml");
    std::fs::write(&scene, scene_text()).unwrap();
    let s = scene.display().to_string();
    let (a, b) = (tmp.path().join("all"), tmp.path().join("sharded"));
    assert!(ensemble(&s, &a, &["--threads", "2"]).status.success());
    for k in 0..3 {
        let o = ensemble(&s, &b, &["--shard", &format!("{k}/3"), "--threads", "1"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let names = parts(&a);
    assert_eq!(
        names,
        (0..6).map(|i| format!("e{i:06}")).collect::<Vec<_>>()
    );
    assert_eq!(parts(&b), names);
    for n in &names {
        for f in ["particles.parquet", "contacts.parquet", "samples.parquet"] {
            let (x, y) = (
                read(&a.join("parts").join(n).join(f)),
                read(&b.join("parts").join(n).join(f)),
            );
            assert!(
                x.equals(&y),
                "{n}/{f} differs between sharded and unsharded"
            );
        }
    }
    // SLURM's array variables select the shard when --shard is absent.
    let c = tmp.path().join("slurm");
    let o = bin()
        .args(["ensemble", &s, "--experiments", "6", "--out"])
        .arg(&c)
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(
        parts(&c),
        vec!["e000001".to_string(), "e000004".to_string()]
    );
    // Another scene in the same folder is refused.
    let o = ensemble(&s, &a, &["--set", "particles.count=121"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("another ensemble"));
}

#[test]
fn a_killed_ensemble_resumes_without_torn_or_duplicated_parts() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("s.toml");
    // Bigger experiments, so that the kill lands mid-run.
    let text = common::scene_toml("ens", 3, 400, 0.2) + &common::control_point(0.04);
    std::fs::write(&scene, text).unwrap();
    let s = scene.display().to_string();
    let out = tmp.path().join("e");
    let mut child = bin()
        .args([
            "ensemble",
            &s,
            "--experiments",
            "6",
            "--threads",
            "1",
            "--out",
        ])
        .arg(&out)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while !out.join("parts/e000000/summary.parquet").exists() {
        assert!(t.elapsed() < Duration::from_secs(120), "no part appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(150));
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let first = std::fs::metadata(out.join("parts/e000000/summary.parquet"))
        .unwrap()
        .modified()
        .unwrap();
    let before = parts(&out);
    assert!(before.len() < 7, "{before:?}");
    // Every part under a final name is complete.
    for n in before.iter().filter(|n| !n.starts_with('.')) {
        assert!(
            out.join("parts").join(n).join("summary.parquet").exists(),
            "{n} torn"
        );
    }
    let o = ensemble(&s, &out, &["--threads", "2", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["skipped"].as_u64().unwrap() >= 1);
    assert_eq!(
        parts(&out),
        (0..6).map(|i| format!("e{i:06}")).collect::<Vec<_>>(),
        "exactly 0..5, no temporary folder left"
    );
    for i in 0..6u64 {
        let df = read(&out.join(format!("parts/e{i:06}/summary.parquet")));
        assert_eq!(df.height(), 1);
        let e = df.column("experiment").unwrap().u64().unwrap().get(0);
        assert_eq!(e, Some(i));
    }
    // The part finished before the kill was not redone.
    let again = std::fs::metadata(out.join("parts/e000000/summary.parquet"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(first, again);
}

/// At most one experiment per worker is in flight: when an experiment completes, no more
/// unwritten parts exist than there are workers (rayon workers blocked in polars' pool used
/// to steal experiments and pile them up unwritten).
#[test]
fn in_flight_experiments_are_bounded_by_the_workers() {
    let tmp = tempfile::tempdir().unwrap();
    let text = scene_text();
    let cfg = mesogeo::SceneConfig::from_toml_str(&text, "ens", &[]).unwrap();
    let dir = tmp.path().join("ens");
    let workers = 2;
    let max_in_flight = std::sync::atomic::AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .build()
        .unwrap();
    let res = pool.install(|| {
        mesogeo::ensemble::run_ensemble(
            &dir,
            &cfg,
            10,
            mesogeo::ensemble::Shard { k: 0, n: 1 },
            &Default::default(),
            &|_, _| {
                let n = std::fs::read_dir(dir.join("parts"))
                    .map(|d| {
                        d.filter_map(|e| e.ok())
                            .filter(|e| {
                                let n = e.file_name().to_string_lossy().into_owned();
                                n.starts_with('.') && n.ends_with(".tmp")
                            })
                            .count()
                    })
                    .unwrap_or(0);
                max_in_flight.fetch_max(n, std::sync::atomic::Ordering::Relaxed);
            },
        )
    });
    assert_eq!(res.unwrap().len(), 10);
    let m = max_in_flight.into_inner();
    assert!(m <= workers, "{m} unwritten parts with {workers} workers");
    assert_eq!(parts(&dir).len(), 10);
}

/// What a killed run left (a temporary folder of this version's name, one of an earlier
/// version's with a process id) is removed, not carried into the parts.
#[test]
fn abandoned_temporary_folders_are_removed_and_their_experiments_run() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("s.toml");
    std::fs::write(&scene, scene_text()).unwrap();
    let a = tmp.path().join("ens");
    let left = [".e000000.tmp", ".e000001.4242.tmp"];
    for t in left {
        std::fs::create_dir_all(a.join("parts").join(t)).unwrap();
        std::fs::write(a.join("parts").join(t).join("stale.txt"), "torn").unwrap();
    }
    let o = bin()
        .args([
            "ensemble",
            scene.to_str().unwrap(),
            "--experiments",
            "2",
            "--out",
        ])
        .arg(&a)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for t in left {
        assert!(!a.join("parts").join(t).exists(), "{t} left");
    }
    assert_eq!(parts(&a).len(), 2);
    // Written in a folder emptied first: nothing of the torn run moved into the part.
    assert!(!a.join("parts/e000000/stale.txt").exists());
}

/// A part still being written sits in a hidden folder: readers must not count it.
#[test]
fn readers_skip_the_hidden_folders_of_parts_in_flight() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("s.toml");
    std::fs::write(&scene, scene_text()).unwrap();
    let s = scene.display().to_string();
    let a = tmp.path().join("ens");
    let o = bin()
        .args(["ensemble", &s, "--experiments", "2", "--out"])
        .arg(&a)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // A copy of a finished part under a hidden name, as an experiment in flight leaves it.
    let hidden = a.join("parts").join(".e000007.tmp");
    std::fs::create_dir_all(&hidden).unwrap();
    for f in ["samples.parquet", "summary.parquet", "scene.toml"] {
        std::fs::copy(a.join("parts/e000000").join(f), hidden.join(f)).unwrap();
    }
    // A part under a final name without its summary (cut short by hand), and a failure.
    let cut = a.join("parts").join("e000005");
    std::fs::create_dir_all(&cut).unwrap();
    std::fs::copy(
        a.join("parts/e000000/samples.parquet"),
        cut.join("samples.parquet"),
    )
    .unwrap();
    std::fs::create_dir_all(a.join("failed")).unwrap();
    std::fs::write(
        a.join("failed/e000001.txt"),
        "experiment 1: did not settle\n",
    )
    .unwrap();
    let found = mesogeo::geo_io::find_parts(&a, "summary.parquet").unwrap();
    assert_eq!(found.len(), 2, "{found:?}");
    let samples = mesogeo::geo_io::find_parts(&a, "samples.parquet").unwrap();
    assert_eq!(samples.len(), 2, "{samples:?}");
    let o = common::mesogeo(&["analyze", a.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["experiments"], 2, "{v}");
    assert_eq!(v["asked"], 2, "{v}");
    assert_eq!(v["complete"], 2, "{v}");
    assert_eq!(v["failed"], 1, "{v}");
    assert_eq!(v["skipped_temporary"], 1, "{v}");
    assert_eq!(v["skipped_incomplete"], 1, "{v}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("1 temporary folders") && err.contains("1 failed"),
        "{err}"
    );
    let report = std::fs::read_to_string(a.join("report/report.md")).unwrap();
    assert!(
        report.contains("Asked for 2 experiments: 2 complete, 1 failed"),
        "{report}"
    );
}

/// Runs the ensemble as Slurm array task `id` of `min..=max` (step `step`, `count` tasks).
fn slurm_task(
    s: &str,
    out: &Path,
    (id, count, min, max, step): (u64, u64, u64, u64, u64),
) -> std::process::Output {
    bin()
        .args(["ensemble", s, "--experiments", "6", "--out"])
        .arg(out)
        .env("SLURM_ARRAY_TASK_ID", id.to_string())
        .env("SLURM_ARRAY_TASK_COUNT", count.to_string())
        .env("SLURM_ARRAY_TASK_MIN", min.to_string())
        .env("SLURM_ARRAY_TASK_MAX", max.to_string())
        .env("SLURM_ARRAY_TASK_STEP", step.to_string())
        .output()
        .expect("runs")
}

/// A 1-based array covers every experiment; one index resubmitted alone keeps the
/// ensemble's shard count and redoes only its shard; a stepped array that would run one
/// shard twice is refused before any work.
#[test]
fn slurm_arrays_as_users_write_them() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("s.toml");
    std::fs::write(&scene, scene_text()).unwrap();
    let s = scene.display().to_string();
    let out = tmp.path().join("one_based");
    for id in 1..=3 {
        let o = slurm_task(&s, &out, (id, 3, 1, 3, 1));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let all: Vec<String> = (0..6).map(|i| format!("e{i:06}")).collect();
    assert_eq!(parts(&out), all);
    let meta = std::fs::read_to_string(out.join("ensemble.json")).unwrap();
    assert!(meta.contains("\"shards\":3"), "{meta}");
    // `sbatch --array=2`: Slurm says one task; the shard stays 2 of 3 (e2 and e5).
    std::fs::remove_dir_all(out.join("parts/e000005")).unwrap();
    let o = slurm_task(&s, &out, (2, 1, 2, 2, 1));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("shard 2/3: 1 run, 1 already complete"),
        "{text}"
    );
    assert_eq!(parts(&out), all);
    // Tasks 0 and 2 of a stepped array over 2 shards would share shard 0.
    let fresh = tmp.path().join("stepped");
    let o = slurm_task(&s, &fresh, (0, 2, 0, 2, 2));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("tasks 0 and 2 the same shard 0"), "{err}");
    assert!(!fresh.exists(), "refused before any work");
}
