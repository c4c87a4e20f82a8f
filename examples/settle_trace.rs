//! Diagnostic: how a DEM pour of the Case 1 scene approaches rest, one line per check.
//!
//! ```text
//! cargo run --release --example settle_trace -- T_END [--soft S] [--ramp-steps N] [--damping-from T D] [key=value ...]
//! cargo run --release --example settle_trace -- 2.0                          # E = 1e10, 5000 disks
//! cargo run --release --example settle_trace -- 3.0 particles.youngs_modulus=1e8
//! cargo run --release --example settle_trace -- 1.5 --soft 0.01             # pour at E / 100, then stiffen
//! ```
//! Steps the DEM backend on `examples/case1_gravity.toml` (with the `key=value` overrides)
//! to T_END simulated seconds and prints at every `settle.check_interval`: the three rest
//! ratios of `geo_sim::settle` (unbalanced, kinetic energy over m g D, net force over the
//! weight), the kinetic energy of the spins, floor reaction over weight, the contact count,
//! the fraction of disk-disk contacts at the Coulomb cap, the height of the mass centre (m:
//! a pile that still compacts shows it falling), the Verlet list builds so far, the list's
//! pairs and the wall time.
//!
//! `--soft S` pours at S x the stiffness (the step grows by 1 / sqrt(S)) until the rest
//! criterion holds at `settle.consecutive_checks` checks, then raises the stiffness
//! geometrically to the scene's over N steps (`--ramp-steps`, default 30 000), keeping the
//! tangential forces, and goes on at full stiffness. `--damping-from T D` sets the local
//! damping to D from simulated time T on (a heavy damping after the grains have landed).
//! `docs/benchmarks/dem-settle.md` holds what these traces showed.

use std::time::Instant;

use mesogeo::SceneConfig;
use mesogeo::geo_sim::backend::dem::DemBackend;
use mesogeo::geo_sim::backend::{Backend, BackendSettings};
use mesogeo::geo_sim::generate::pour_cloud;
use mesogeo::geo_sim::scene::pour::stiffen;
use mesogeo::geo_sim::settle::Balance;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");
const USAGE: &str =
    "usage: settle_trace T_END [--soft S] [--ramp-steps N] [--damping-from T D] [key=value ...]";

struct Args {
    t_end: f64,
    soft: f64,
    ramp_steps: u64,
    damping_from: Option<(f64, f64)>,
    sets: Vec<String>,
}

fn parse() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let t_end = it
        .next()
        .and_then(|s| s.parse().ok())
        .ok_or("T_END (simulated seconds) first")?;
    let mut a = Args {
        t_end,
        soft: 1.0,
        ramp_steps: 30_000,
        damping_from: None,
        sets: vec!["backend.kind=\"dem\"".into()],
    };
    while let Some(s) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or(format!("{name} takes a number"))
        };
        match s.as_str() {
            "--soft" => a.soft = value("--soft")?,
            "--ramp-steps" => a.ramp_steps = value("--ramp-steps")? as u64,
            "--damping-from" => {
                let t = value("--damping-from")?;
                let d = value("--damping-from")?;
                if !(0.0..1.0).contains(&d) {
                    return Err(format!("--damping-from {t} {d}: allowed 0 <= D < 1"));
                }
                a.damping_from = Some((t, d));
            }
            _ if s.contains('=') => a.sets.push(s),
            _ => return Err(format!("unknown argument {s}")),
        }
    }
    if !(a.soft > 0.0 && a.soft <= 1.0) {
        return Err(format!("--soft = {}: allowed 0 < S <= 1", a.soft));
    }
    Ok(a)
}

/// The DEM's list builds and Verlet pairs so far.
fn list_counts(b: &DemBackend) -> (u64, u64) {
    match b.settings().detail {
        BackendSettings::Dem {
            list_builds,
            verlet_pairs,
            ..
        } => (list_builds, verlet_pairs),
        BackendSettings::Rapier { .. } => (0, 0),
    }
}

fn main() {
    let a = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}\n{USAGE}");
            std::process::exit(2);
        }
    };
    let cfg = match SceneConfig::load(std::path::Path::new(SCENE), &a.sets) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let cloud = pour_cloud(&cfg, cfg.scene.seed).expect("cloud");
    let mut b = DemBackend::new(&cfg, &cloud, cfg.scene.seed).expect("backend");
    let p = &cfg.particles;
    let energy = p.mean_mass() * cfg.gravity.g * p.diameter;
    let mu = p.friction_coefficient();
    println!(
        "{} disks, E = {:.1e} Pa, dt = {:.3e} s at full stiffness, soft = {}",
        cloud.len(),
        p.youngs_modulus,
        b.dt(),
        a.soft
    );
    println!(
        "| t s | unbalanced | KE/(m g D) | spin KE | net/W | floor/W | contacts | at cap | z mass centre m | list builds | Verlet pairs | wall s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let start = Instant::now();
    let mut soft = a.soft < 1.0;
    b.set_stiffness_scale(a.soft);
    let mut held = 0;
    while b.sim_time() < a.t_end {
        let chunk = ((cfg.settle.check_interval / b.dt()).round() as u64).max(1);
        if let Some((_, d)) = a.damping_from.filter(|(t, _)| b.sim_time() >= *t) {
            b.set_local_damping(d);
        }
        b.step(chunk);
        let s = b.snapshot();
        let bal = Balance::of(&s, &cfg);
        let n = s.disks.len() as f64;
        let spin: f64 = s
            .disks
            .iter()
            .map(|d| 0.25 * d.mass * d.radius * d.radius * d.omega * d.omega)
            .sum::<f64>()
            / n
            / energy;
        let mass: f64 = s.disks.iter().map(|d| d.mass).sum();
        let zc = s.disks.iter().map(|d| d.mass * d.z).sum::<f64>() / mass;
        let pairs: Vec<_> = s.contacts.iter().filter(|c| c.j.code() >= 0).collect();
        let at_cap = pairs
            .iter()
            .filter(|c| c.fn_ > 0.0 && c.ft.abs() >= 0.999 * mu * c.fn_)
            .count() as f64
            / pairs.len().max(1) as f64;
        let (builds, verlet) = list_counts(&b);
        println!(
            "| {:.3} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.4} | {} | {:.3} | {:.6} | {} | {} | {:.1} |",
            b.sim_time(),
            bal.unbalanced_force_ratio,
            bal.kinetic_energy_ratio,
            spin,
            bal.net_force_ratio,
            s.floor_reaction() / s.weight(),
            s.contacts.len(),
            at_cap,
            zc,
            builds,
            verlet,
            start.elapsed().as_secs_f64()
        );
        held = if bal.holds(&cfg) { held + 1 } else { 0 };
        if soft && held >= cfg.settle.consecutive_checks {
            println!(
                "(at rest at S = {}: stiffening over {} steps)",
                a.soft, a.ramp_steps
            );
            // The scene option's stiffening, rescaled every step.
            stiffen(&mut b, a.soft, a.ramp_steps, 1);
            soft = false;
        }
    }
    for (k, v) in b.settings().pairs() {
        println!("{k} = {v:.4e}");
    }
}
