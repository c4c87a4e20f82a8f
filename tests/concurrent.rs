//! Several `mesogeo ensemble` processes on one folder at once: shards started together,
//! the same command twice, a shard killed and rerun in a loop while another runs. Each
//! ends with every experiment written once, none lost or torn, no temporary entry left,
//! and results byte-identical to a clean run.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const EXPERIMENTS: u64 = 8;

/// 300 disks in a 0.15 m box: long enough (a fraction of a second) for kills to land mid-run.
fn scene(dir: &Path) -> String {
    let text = common::scene_toml("conc", 5, 300, 0.15) + &common::control_point(0.04);
    common::scene_file(dir, "s.toml", &text)
}

fn start(scene: &str, out: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_mesogeo"))
        .args(["ensemble", scene, "--experiments"])
        .arg(EXPERIMENTS.to_string())
        .arg("--out")
        .arg(out)
        .args(["--threads", "1", "--json"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mesogeo starts")
}

/// Waits for `c`, which must succeed; its JSON counts.
fn finish(c: Child) -> serde_json::Value {
    let o = c.wait_with_output().expect("mesogeo ends");
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

use common::part_entries as entries;

/// The clean run every scenario is compared with.
fn reference(tmp: &Path, scene: &str) -> PathBuf {
    let r = tmp.join("clean");
    finish(start(scene, &r, &[]));
    r
}

/// Exactly parts e000000..e000007 and nothing hidden (no temporary folder, no lock file),
/// each part's deterministic tables byte-identical to the clean run's, and nothing failed.
fn assert_same_as(out: &Path, clean: &Path) {
    let want: Vec<String> = (0..EXPERIMENTS).map(|i| format!("e{i:06}")).collect();
    assert_eq!(entries(out), want, "{}", out.display());
    for n in &want {
        for f in [
            "particles.parquet",
            "contacts.parquet",
            "samples.parquet",
            "scene.toml",
        ] {
            let (a, b) = (
                std::fs::read(out.join("parts").join(n).join(f)).unwrap(),
                std::fs::read(clean.join("parts").join(n).join(f)).unwrap(),
            );
            assert!(a == b, "{n}/{f} differs from the clean run");
        }
    }
    assert!(
        !out.join("failed").exists() || std::fs::read_dir(out.join("failed")).unwrap().count() == 0
    );
}

fn done(v: &serde_json::Value) -> u64 {
    v["done"].as_u64().unwrap()
}

#[test]
fn concurrent_writers_lose_nothing_and_compute_each_experiment_once() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scene(tmp.path());
    let clean = reference(tmp.path(), &s);

    // Three shards started together.
    let out = tmp.path().join("shards");
    let kids: Vec<Child> = (0..3)
        .map(|k| start(&s, &out, &["--shard", &format!("{k}/3")]))
        .collect();
    let counts: Vec<u64> = kids.into_iter().map(|c| done(&finish(c))).collect();
    assert_eq!(counts.iter().sum::<u64>(), EXPERIMENTS, "{counts:?}");
    assert_same_as(&out, &clean);

    // Three shards staggered.
    let out = tmp.path().join("staggered");
    let mut kids = Vec::new();
    for k in 0..3 {
        kids.push(start(&s, &out, &["--shard", &format!("{k}/3")]));
        std::thread::sleep(Duration::from_millis(300));
    }
    let counts: Vec<u64> = kids.into_iter().map(|c| done(&finish(c))).collect();
    assert_eq!(counts.iter().sum::<u64>(), EXPERIMENTS, "{counts:?}");
    assert_same_as(&out, &clean);

    // The same command twice at once: each experiment computed by one of them only, and
    // both return only when the whole ensemble is complete.
    let out = tmp.path().join("twice");
    let (a, b) = (start(&s, &out, &[]), start(&s, &out, &[]));
    let (a, b) = (finish(a), finish(b));
    assert_eq!(done(&a) + done(&b), EXPERIMENTS, "{a} {b}");
    assert_eq!(
        a["skipped"].as_u64().unwrap() + b["skipped"].as_u64().unwrap(),
        EXPERIMENTS
    );
    assert_same_as(&out, &clean);
}

#[test]
fn a_shard_killed_and_rerun_while_another_runs_loses_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scene(tmp.path());
    let clean = reference(tmp.path(), &s);
    let out = tmp.path().join("loop");
    // The whole ensemble in one process, and shard 0/2 started, SIGKILLed at staggered
    // moments and restarted beside it.
    let whole = start(&s, &out, &[]);
    let t = Instant::now();
    let mut kills = 0;
    for delay in [150u64, 400, 250, 700, 100, 550] {
        let mut c = start(&s, &out, &["--shard", "0/2"]);
        std::thread::sleep(Duration::from_millis(delay));
        if c.try_wait().unwrap().is_none() {
            c.kill().unwrap(); // SIGKILL
            kills += 1;
        }
        c.wait().unwrap();
        assert!(t.elapsed() < Duration::from_secs(240), "too slow");
    }
    let last = finish(start(&s, &out, &["--shard", "0/2"]));
    let whole = finish(whole);
    assert!(kills >= 1, "no kill landed mid-run");
    assert!(done(&whole) + done(&last) <= EXPERIMENTS, "{whole} {last}");
    assert_same_as(&out, &clean);
    // A reader sees the eight, and nothing else.
    let v = common::json_of(&["analyze", out.to_str().unwrap(), "--json"]);
    assert_eq!(v["experiments"], EXPERIMENTS, "{v}");
}
