//! One collision of two disks of the Case 1 grain, on either backend: how much of the
//! approach speed comes back.
//!
//! ```text
//! cargo run --release --example rebound -- BACKEND SPEED GAP [floor] [KEY=VALUE ...]
//! ```
//! Disk A (D = 0.01 m, the Case 1 grain) moves at SPEED (m/s) towards disk B, at rest,
//! across a gap of GAP (m). Without `floor` both fly at mid-height under g = 1e-3 m/s^2:
//! they fall together, so their collision is that of a free pair. With `floor` both rest
//! on the floor under the scene's gravity and A rolls without slip, as the pile's floor
//! rollers do (`docs/benchmarks/tuning.md`, "Where the rattlers are"). Printed: the
//! separation speed over the approach speed when the contact opens, and both velocities
//! then and 0.05 s later. BACKEND is `rapier` or `dem`, each with its default preset;
//! KEY=VALUE are scene overrides, as `--set` takes them. Arguments that do not parse stop
//! it with exit 2.

use mesogeo::SceneConfig;
use mesogeo::geo_core::{Partner, Snapshot};
use mesogeo::geo_sim::backend::{build, restore};
use mesogeo::geo_sim::generate::DiskInit;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");

fn fail(msg: &str) -> ! {
    eprintln!("rebound: {msg}");
    std::process::exit(2);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: rebound BACKEND SPEED GAP [floor] [KEY=VALUE ...]: BACKEND rapier \
                 or dem, SPEED in (0, 10] m/s, GAP in [0, 0.01] m";
    let kind = match args.first().map(String::as_str) {
        Some(k @ ("rapier" | "dem")) => k.to_string(),
        _ => fail(usage),
    };
    let number = |k: usize| args.get(k).and_then(|s| s.parse::<f64>().ok());
    let speed = number(1)
        .filter(|&v| v > 0.0 && v <= 10.0)
        .unwrap_or_else(|| fail(usage));
    let gap = number(2)
        .filter(|&g| (0.0..=0.01).contains(&g))
        .unwrap_or_else(|| fail(usage));
    let floor = args.get(3).map(String::as_str) == Some("floor");
    let mut sets = vec![
        format!("backend.kind=\"{kind}\""),
        "particles.count=2".to_string(),
    ];
    if !floor {
        sets.push("gravity.g=0.001".to_string());
    }
    sets.extend(args.iter().skip(if floor { 4 } else { 3 }).cloned());
    let cfg = SceneConfig::load(std::path::Path::new(SCENE), &sets)
        .unwrap_or_else(|e| fail(&e.to_string()));

    let r = 0.5 * cfg.particles.diameter;
    let z = if floor { r } else { 0.5 };
    let cloud = [-r - 0.5 * gap, r + 0.5 * gap].map(|x| DiskInit { x, z, radius: r });
    // The backend's own checkpoint of the two disks at rest (the DEM's carries its step and
    // contact state), with A set moving.
    let mut start = build(&cfg.sim, &cloud, 1)
        .unwrap_or_else(|e| fail(&e.to_string()))
        .checkpoint();
    start.disks[0].vx = speed;
    if floor {
        // Rolling without slip: omega r = -vx (counter-clockwise positive).
        start.disks[0].omega = -speed / r;
    }
    let mut b = restore(&cfg.sim, &start).unwrap_or_else(|e| fail(&e.to_string()));

    let touching = |s: &Snapshot| {
        let (a, c) = (&s.disks[0], &s.disks[1]);
        let apart = (c.x - a.x).hypot(c.z - a.z) >= 2.0 * r;
        let loaded = s
            .contacts
            .iter()
            .any(|k| matches!(k.j, Partner::Disk(_)) && k.fn_ > 0.0);
        !apart || loaded
    };
    // Ten times the time to close the gap, and at least 0.1 s.
    let max_steps = ((10.0 * gap / speed).max(0.1) / b.dt()) as u64;
    let (mut steps, mut in_contact) = (0u64, 0u64);
    while steps < max_steps {
        b.step(1);
        steps += 1;
        let s = b.snapshot();
        if touching(&s) {
            in_contact += 1;
        } else if in_contact > 0 {
            let (va, vb) = (s.disks[0].vx, s.disks[1].vx);
            b.step((0.05 / b.dt()) as u64);
            let later = b.snapshot();
            println!(
                "{kind}{}: approach {speed:e} m/s across {gap:e} m; separation / approach \
                 {:.4} when the contact opens (A {va:.3e}, B {vb:.3e} m/s); 0.05 s later A \
                 {:.3e}, B {:.3e} m/s; {in_contact} steps in contact after {} (dt {:.3e} s)",
                if floor { " on the floor" } else { "" },
                (vb - va) / speed,
                later.disks[0].vx,
                later.disks[1].vx,
                steps - in_contact,
                b.dt()
            );
            return;
        }
    }
    fail(&format!(
        "no collision ended within {steps} steps ({in_contact} in contact)"
    ));
}
