//! Benchmark: a reduced Case 2 in YADE (the study's engine) beside mesogeo's DEM and rapier,
//! both protocols, from one bed: the soil's reaction against the footing's travel, in one
//! table and one figure (and the dead loads' sinking in another).
//!
//! ```text
//! apt-get install -y yade                        # Debian's package, once
//! RAYON_NUM_THREADS=1 cargo run --release --example bench_case2_peers [-- OUT [DISKS WIDTH]]
//! ```
//! The scene is `examples/case2_footing.toml` reduced to DISKS (500) disks in a box WIDTH
//! (0.25 m) wide, about 19 layers, with the study's footing (2a = 0.045 m, p = 44.4 kPa,
//! frictionless, E = 1e10 Pa). mesogeo's DEM pours and settles one bed (seed 1); every
//! loading starts from it: the DEM from its checkpoint (exactly), rapier `fast` from its
//! disks (settled again on its own contacts first), YADE from its disks and velocities as
//! spheres confined to the plane (`examples/bench_case2_peers.py`: the DEM's k_n through
//! E = k_n / r_mean, the disk masses, the DEM's time step, NewtonIntegrator damping 0.2).
//! Four loadings, each ending at 30 mm of travel past the first contact at the latest:
//! a dead load of 2ap and of 0.1 x 2ap (ramped over 0.1 s, held or not within 2 s; the
//! approach and mesogeo's servo cap at 0.1 m/s) and the study's push at 0.1 and 0.01 m/s,
//! stopped at the first record-interval (4 ms) mean reaction of 2ap. A fourth engine, the
//! DEM with YADE's damping (local damping 0.2 on every disk, no contact dashpot), tells the
//! damping's part in a difference from the code's. Writes OUT/curves.csv (engine, loading,
//! time, travel, reaction), OUT/reaction.{svg,png} (the pushes: the largest record in each
//! 0.5 mm of travel) and OUT/dead_load.{svg,png} (travel against time), and prints the table.
//! With one core per code (RAYON_NUM_THREADS=1, YADE `-j 1`) the codes can share a machine.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use mesogeo::SceneConfig;
use mesogeo::geo_core::Checkpoint;
use mesogeo::geo_plot::{Figure, Layer, write_figure};
use mesogeo::geo_sim::scene::footing::{LastState, deposit_bed, load, restore_bed};
use mesogeo::geo_sim::settle::Balance;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case2_footing.toml");
const SCRIPT: &str = include_str!("bench_case2_peers.py");
/// Travel past the first contact that ends every loading, m.
const MAX_TRAVEL: f64 = 0.03;
/// The DEM with YADE's damping: its local damping 0.2 on every disk and no contact dashpot
/// (Cundall-Strack has none), to tell the law's part in a difference from the code's.
const DEM_YADE_LIKE: &str = "DEM, YADE's damping";
const YADE_LIKE: [&str; 2] = ["backend.local_damping=0.2", "particles.restitution=1.0"];
/// Travel bins of the reaction figure, m.
const BIN: f64 = 5e-4;

/// One loading of the bed.
struct Loading {
    name: &'static str,
    push: bool,
    /// Load over the study's 2ap.
    fraction: f64,
    /// Push speed, or the dead load's approach speed and mesogeo's servo cap, m/s.
    speed: f64,
    /// Simulated time allowed after the first contact, s.
    max_time: f64,
}

const LOADINGS: [Loading; 4] = [
    Loading {
        name: "dead 2ap",
        push: false,
        fraction: 1.0,
        speed: 0.1,
        max_time: 2.0,
    },
    Loading {
        name: "dead 0.1x2ap",
        push: false,
        fraction: 0.1,
        speed: 0.1,
        max_time: 2.0,
    },
    Loading {
        name: "push 0.1 m/s",
        push: true,
        fraction: 1.0,
        speed: 0.1,
        max_time: 4.0,
    },
    Loading {
        name: "push 0.01 m/s",
        push: true,
        fraction: 1.0,
        speed: 0.01,
        max_time: 4.0,
    },
];

/// How one code's loading ended, and its record-interval readings.
struct Curve {
    engine: &'static str,
    loading: &'static str,
    outcome: String,
    /// Travel past the first contact at the end, m; last and largest reading, N/m, and the
    /// travel of the largest, m.
    travel: f64,
    last: f64,
    peak: f64,
    peak_travel: f64,
    kinetic_energy_ratio: f64,
    sim_time: f64,
    wall: f64,
    /// (time since first contact s, travel m, reaction N/m)
    records: Vec<(f64, f64, f64)>,
}

fn scene(disks: usize, width: f64, kind: &str, l: &Loading, extra: &[&str]) -> SceneConfig {
    let pressure = 44.4e3 * l.fraction;
    let protocol = if l.push { "push" } else { "dead_load" };
    let mut sets = vec![
        format!("particles.count={disks}"),
        format!("domain.width={width}"),
        "control_points=[]".into(),
        format!("backend.kind=\"{kind}\""),
        format!("footing.protocol=\"{protocol}\""),
        "footing.trigger=\"record\"".into(),
        format!("footing.pressure={pressure}"),
        format!("footing.speed={}", l.speed),
        format!("footing.max_settlement={MAX_TRAVEL}"),
        format!("settle.max_sim_time={}", l.max_time),
    ];
    sets.extend(extra.iter().map(|e| e.to_string()));
    SceneConfig::load(Path::new(SCENE), &sets).expect("the reduced Case 2 scene is valid")
}

/// One loading on mesogeo's backend of `cfg`, from `bed`.
fn run_mesogeo(engine: &'static str, l: &Loading, cfg: &SceneConfig, bed: &Checkpoint) -> Curve {
    let start = Instant::now();
    let restored = restore_bed(cfg, bed.clone(), &mut |_| {}, &mut None).expect("the bed restores");
    let sim0 = restored.deposited.snapshot.meta.sim_time;
    let mut last: Option<LastState> = None;
    let res = load(cfg, restored, start, &mut |_| {}, &mut last);
    let wall = start.elapsed().as_secs_f64();
    let (outcome, history, snapshot) = match res {
        Ok(o) => (o.end.name().to_string(), o.history, o.snapshot),
        Err(e) => {
            let l = last.expect("a failed loading leaves its last state");
            (
                e.footing_failure()
                    .map_or_else(|| format!("error: {e}"), str::to_string),
                l.history,
                l.snapshot,
            )
        }
    };
    let touched: Vec<_> = history.iter().filter(|r| r.settlement >= 0.0).collect();
    let t0 = touched.first().map_or(0.0, |r| r.time);
    let records: Vec<(f64, f64, f64)> = touched
        .iter()
        .map(|r| (r.time - t0, r.settlement, r.load))
        .collect();
    let peak = records
        .iter()
        .copied()
        .fold((0.0, 0.0), |p, (_, s, f)| if f > p.0 { (f, s) } else { p });
    let end = records.last().copied().unwrap_or((0.0, 0.0, 0.0));
    Curve {
        engine,
        loading: l.name,
        outcome,
        travel: end.1,
        last: end.2,
        peak: peak.0,
        peak_travel: peak.1,
        kinetic_energy_ratio: Balance::of(&snapshot, cfg).kinetic_energy_ratio,
        sim_time: snapshot.meta.sim_time - sim0,
        wall,
        records,
    }
}

/// The bed as YADE reads it: x z r vx vz per disk.
fn write_bed(dir: &Path, bed: &Checkpoint) {
    let mut text = String::new();
    for d in &bed.disks {
        let _ = writeln!(text, "{} {} {} {} {}", d.x, d.z, d.radius, d.vx, d.vz);
    }
    std::fs::write(dir.join("bed.txt"), text).expect("write bed.txt");
    std::fs::write(dir.join("bench_case2_peers.py"), SCRIPT).expect("write the script");
}

/// One loading in YADE, or why it could not run.
fn run_yade(dir: &Path, l: &Loading, cfg: &SceneConfig, bed: &Checkpoint) -> Result<Curve, String> {
    let ft = cfg.footing.as_ref().expect("a footing scene");
    let p = &cfg.particles;
    let n = bed.disks.len() as f64;
    let r_mean = bed.disks.iter().map(|d| d.radius).sum::<f64>() / n;
    let height = 3.0 * p.diameter;
    let args = [
        ("protocol", if l.push { "push" } else { "dead" }.to_string()),
        ("speed", l.speed.to_string()),
        ("load", (ft.pressure * ft.width).to_string()),
        ("ramp", ft.ramp_time.to_string()),
        ("max_travel", MAX_TRAVEL.to_string()),
        ("max_time", l.max_time.to_string()),
        ("record", (cfg.settle.check_interval / 5.0).to_string()),
        ("check", cfg.settle.check_interval.to_string()),
        ("tol", ft.load_tolerance.to_string()),
        ("ke", cfg.settle.kinetic_energy_ratio.to_string()),
        ("half", (0.5 * cfg.domain.width).to_string()),
        ("xf", ft.x.to_string()),
        ("half_width", (0.5 * ft.width).to_string()),
        ("height", height.to_string()),
        ("mass", (p.density * height * ft.width).to_string()),
        ("rho", p.density.to_string()),
        ("g", cfg.gravity.g.to_string()),
        ("dt", bed.dt.to_string()),
        ("gap", (ft.approach_gap * p.diameter).to_string()),
        ("diameter", p.diameter.to_string()),
        ("young", (p.youngs_modulus / r_mean).to_string()),
    ];
    let start = Instant::now();
    let out = Command::new("yade")
        .current_dir(dir)
        .args(["-n", "-x", "-j", "1", "bench_case2_peers.py"])
        .args(args.iter().map(|(k, v)| format!("{k}={v}")))
        .output()
        .map_err(|e| format!("cannot start YADE ({e}): apt-get install -y yade"))?;
    let wall = start.elapsed().as_secs_f64();
    let text = String::from_utf8_lossy(&out.stdout);
    let nums = |l: &str| -> Vec<f64> {
        l.split_whitespace()
            .filter_map(|w| w.parse().ok())
            .collect()
    };
    let records: Vec<(f64, f64, f64)> = text
        .lines()
        .filter_map(|l| l.strip_prefix("REC "))
        .map(nums)
        .filter(|v| v.len() == 3)
        .map(|v| (v[0], v[1], v[2]))
        .collect();
    let end = text
        .lines()
        .find_map(|l| l.strip_prefix("END "))
        .ok_or_else(|| {
            let err = String::from_utf8_lossy(&out.stderr);
            let tail: String = err
                .chars()
                .skip(err.chars().count().saturating_sub(400))
                .collect();
            format!("YADE gave no END line: {tail}")
        })?;
    let (outcome, rest) = end.split_once(' ').unwrap_or((end, ""));
    let v = nums(rest);
    if v.len() < 8 {
        return Err(format!("YADE's END line unreadable: {end}"));
    }
    Ok(Curve {
        engine: "YADE",
        loading: l.name,
        outcome: outcome.to_string(),
        travel: v[0],
        last: v[1],
        peak: v[2],
        peak_travel: v[3],
        kinetic_energy_ratio: v[4],
        sim_time: v[6],
        wall,
        records,
    })
}

/// The largest reaction in each `bin` of travel (m): (bin centre m, reaction N/m).
fn binned_max(records: &[(f64, f64, f64)], bin: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for &(_, s, f) in records {
        let centre = ((s / bin).floor() + 0.5) * bin;
        match out.last_mut() {
            Some(last) if (last.0 - centre).abs() < 0.25 * bin => last.1 = last.1.max(f),
            _ => out.push((centre, f)),
        }
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(
        args.first()
            .map_or("target/bench_case2_peers", String::as_str),
    );
    let disks: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(500);
    let width: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.25);
    std::fs::create_dir_all(&out).expect("create the output folder");
    println!(
        "machine: nproc = {}; {disks} disks, box {width} m, travel limit {} mm",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        1e3 * MAX_TRAVEL
    );
    let dem0 = scene(disks, width, "dem", &LOADINGS[0], &[]);
    let t = Instant::now();
    let bed =
        deposit_bed(&dem0, dem0.scene.seed, &mut |_| {}, &mut None).expect("the DEM bed settles");
    let target = dem0.footing.as_ref().map_or(0.0, |f| f.pressure * f.width);
    println!(
        "bed: DEM pour and settle {:.1} s wall, {} steps, dt = {:.3e} s, top {:.4} m",
        t.elapsed().as_secs_f64(),
        bed.checkpoint.steps,
        bed.checkpoint.dt,
        bed.checkpoint
            .disks
            .iter()
            .map(|d| d.z + d.radius)
            .fold(0.0, f64::max)
    );
    write_bed(&out, &bed.checkpoint);
    // rapier continues from the DEM's disks only (it carries no contact state), its clock
    // from zero (the DEM's steps are not rapier's).
    let mut rapier_bed = bed.checkpoint.clone();
    rapier_bed.backend = "rapier".into();
    rapier_bed.steps = 0;
    rapier_bed.sim_time = 0.0;
    rapier_bed.list_builds = 0;
    rapier_bed.walls.clear();
    rapier_bed.touching.clear();
    rapier_bed.springs.clear();
    let mut curves = Vec::new();
    for l in &LOADINGS {
        match run_yade(
            &out,
            l,
            &scene(disks, width, "dem", l, &[]),
            &bed.checkpoint,
        ) {
            Ok(c) => curves.push(c),
            Err(e) => println!("YADE, {}: {e}", l.name),
        }
        let dem = scene(disks, width, "dem", l, &[]);
        curves.push(run_mesogeo("DEM", l, &dem, &bed.checkpoint));
        let yade_like = scene(disks, width, "dem", l, &YADE_LIKE);
        curves.push(run_mesogeo(DEM_YADE_LIKE, l, &yade_like, &bed.checkpoint));
        let rapier = scene(disks, width, "rapier", l, &[]);
        curves.push(run_mesogeo("rapier", l, &rapier, &rapier_bed));
        eprintln!("{}: done ({:.0} s)", l.name, t.elapsed().as_secs_f64());
    }
    println!(
        "| loading | engine | outcome | travel at end mm | reaction at end / 2ap | peak / 2ap | \
         peak at mm | KE ratio at end | sim s after contact | wall s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut csv = String::from("engine,loading,time_s,travel_m,reaction_n_per_m\n");
    for c in &curves {
        println!(
            "| {} | {} | {} | {:.2} | {:.3} | {:.3} | {:.2} | {:.1e} | {:.3} | {:.1} |",
            c.loading,
            c.engine,
            c.outcome,
            1e3 * c.travel,
            c.last / target,
            c.peak / target,
            1e3 * c.peak_travel,
            c.kinetic_energy_ratio,
            c.sim_time,
            c.wall
        );
        for &(t, s, f) in &c.records {
            let _ = writeln!(csv, "{},{},{t},{s},{f}", c.engine, c.loading);
        }
    }
    std::fs::write(out.join("curves.csv"), csv).expect("write curves.csv");
    // The pushes: the largest record in each bin of travel (what the trigger reads); the
    // dead loads: how far each footing sank, and when.
    let pushes = Figure {
        title: format!("Reduced Case 2 ({disks} disks), pushed: largest reaction per 0.5 mm"),
        x_label: "travel past the first contact, mm".into(),
        y_label: "largest record-interval mean reaction / 2ap".into(),
        log_x: false,
        log_y: false,
        flip_y: false,
        layers: curves
            .iter()
            .filter(|c| c.loading.starts_with("push"))
            .map(|c| Layer::Line {
                points: binned_max(&c.records, BIN)
                    .into_iter()
                    .map(|(s, f)| (1e3 * s, f / target))
                    .collect(),
                label: format!("{}, {}", c.engine, c.loading),
            })
            .collect(),
    };
    let dead = Figure {
        title: format!("Reduced Case 2 ({disks} disks), dead loads: the footing sinks"),
        x_label: "time since the first contact, s".into(),
        y_label: "travel past the first contact, mm".into(),
        log_x: false,
        log_y: false,
        flip_y: false,
        layers: curves
            .iter()
            .filter(|c| c.loading.starts_with("dead"))
            .map(|c| Layer::Line {
                points: c.records.iter().map(|&(t, s, _)| (t, 1e3 * s)).collect(),
                label: format!("{}, {}", c.engine, c.loading),
            })
            .collect(),
    };
    write_figure(&pushes, &out.join("reaction")).expect("write the pushes' figure");
    write_figure(&dead, &out.join("dead_load")).expect("write the dead loads' figure");
    println!(
        "wrote {}, reaction.{{svg,png}} and dead_load.{{svg,png}} beside it",
        out.join("curves.csv").display()
    );
}
