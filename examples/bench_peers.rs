//! Benchmark: the DEM backend beside LAMMPS and YADE on the same disks, for the same steps,
//! in one run, and the ratios of their particle-steps per second.
//!
//! ```text
//! apt-get install -y lammps yade                  # Debian's packages, once
//! cargo run --release --example bench_peers [-- STEPS]
//! cargo run --release --example bench_peers -- pour [SEED ...]   # whole Case 1 pours
//! cargo run --release --example bench_peers -- pour-between [SEED ...]
//! ```
//! An argument that does not parse (or STEPS of 0) stops it with exit 2 before anything
//! runs.
//! With `pour`: the Case 1 pour of each SEED (default 5) from the same cloud, the DEM's to
//! rest at the scene's E = 1e10 Pa (`mesogeo run`'s pour, on the pool's threads) against
//! LAMMPS's set-up of docs/benchmarks/peers.md (k_n = 5e7 N/m, 500 000 steps, its pour of
//! 155 s) on 1 and 2 processes, in one run: the host's load moves the times by tens of per
//! cent, the ratios much less (LAMMPS's steps are the same in every run, the DEM's are the
//! seed's).
//! With `pour-between`: each seed's DEM pour, LAMMPS's on one process, and the DEM's again,
//! so that the two DEM pours bracket the hour LAMMPS ran in (the host's load moves a
//! two-thread pour more than one process: their mean is the fairer match), and no
//! two-process run.
//! The scene is `bench_dem`'s: 5000 disks of D = 0.01 m on a triangular lattice 1e-4 D
//! apart, compressing under gravity (every disk in contact, like a settled pile). Both codes
//! get the same stiffness k_n = 5e7 N/m (the LAMMPS set-up of docs/benchmarks/peers.md, E r), k_t = k_n / 4,
//! mu = tan(pi/6), the same time step dt = 1.211e-6 s and the same 2D masses (LAMMPS's
//! `read_data` takes a sphere density: it is set to 3 rho / (4 r) so that its sphere mass is
//! the disk mass rho pi r^2 per metre). LAMMPS runs `gran/hooke/history` with walls
//! `wall/gran`, `nve/sphere` and `enforce2d`, on 1 process and on 2 (`mpirun -np 2`), and
//! its "Loop time" is compared with the DEM's wall time on 1 and 2 threads. YADE (docs/benchmarks/peers.md's
//! set-up) gets the same disks as spheres confined to the plane (`blockedDOFs = "zXY"`),
//! `FrictMat` with E = k_n / r (its k_n = E 2 r1 r2 / (r1 + r2)) and poisson = k_t / k_n,
//! the same sphere density, walls as `utils.wall`, `Law2_ScGeom_FrictPhys_CundallStrack`,
//! `NewtonIntegrator(damping = 0.2)`, the same skin as `verletDist`, on `-j 1` and `-j 2`,
//! stepped in chunks of `O.run(2000, True)` (a PyRunner loop is ~10x slower) and
//! timed inside the script around the steps only. Without `lmp` or `yade` on the PATH their
//! cells say how to install them. The DEM keeps its own law (contact dashpots, local
//! damping 0.05): the same contacts cost the same work whatever the coefficients.

use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

use mesogeo::SceneConfig;
use mesogeo::geo_sim::backend::Backend;
use mesogeo::geo_sim::backend::dem::DemBackend;
use mesogeo::geo_sim::generate::{DiskInit, pour_cloud, triangular_lattice};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");
const KN: f64 = 5e7;
const DT: f64 = 1.211e-6;

/// The sphere density (kg/m^3) whose sphere of radius `r` has the disk's 2D mass
/// rho pi r^2 per metre: what LAMMPS's `read_data` and YADE's material are given.
fn sphere_density(rho: f64, r: f64) -> f64 {
    3.0 * rho / (4.0 * r)
}

/// The Verlet skin all three codes use, m: 0.1 D.
fn skin(cfg: &SceneConfig) -> f64 {
    0.1 * cfg.particles.diameter
}

/// Runs a peer code in `dir` and returns the rest of the first stdout line that starts
/// with `prefix`; otherwise an error naming the package to install, or the end of its
/// stderr and its last stdout line.
fn run_peer(
    mut cmd: Command,
    dir: &std::path::Path,
    name: &str,
    package: &str,
    prefix: &str,
) -> Result<String, String> {
    let out = cmd
        .current_dir(dir)
        .output()
        .map_err(|e| format!("cannot start {name} ({e}): apt-get install -y {package}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    if let Some(rest) = text.lines().find_map(|l| l.strip_prefix(prefix)) {
        return Ok(rest.to_string());
    }
    let err = String::from_utf8_lossy(&out.stderr);
    let tail: String = err
        .chars()
        .skip(err.chars().count().saturating_sub(300))
        .collect();
    Err(format!(
        "{name} gave no \"{}\": {tail} {}",
        prefix.trim(),
        text.lines().last().unwrap_or("")
    ))
}

fn lammps_files(dir: &std::path::Path, cloud: &[DiskInit], cfg: &SceneConfig, steps: u64) {
    let top = cloud.iter().map(|c| c.z + c.radius).fold(0.0, f64::max) + 0.1;
    let half = 0.5 * cfg.domain.width;
    let rho = cfg.particles.density;
    let mut data = format!(
        "mesogeo lattice\n\n{} atoms\n1 atom types\n\n{} {} xlo xhi\n0.0 {top} ylo yhi\n\
         -0.005 0.005 zlo zhi\n\nAtoms # sphere\n\n",
        cloud.len(),
        -half,
        half
    );
    for (k, c) in cloud.iter().enumerate() {
        let dens = sphere_density(rho, c.radius);
        let _ = writeln!(
            data,
            "{} 1 {} {dens} {} {} 0.0",
            k + 1,
            2.0 * c.radius,
            c.x,
            c.z
        );
    }
    std::fs::write(dir.join("cloud.data"), data).expect("write data");
    let mu = cfg.particles.friction_coefficient();
    // Normal damping per unit effective mass giving e = 0.5 for the mean pair.
    let m = rho * std::f64::consts::PI * 0.25 * cfg.particles.diameter.powi(2);
    let zeta = 0.2155;
    let gn = 2.0 * zeta * (KN / (0.5 * m)).sqrt();
    let kt = 0.25 * KN;
    let law = format!("{KN} {kt} {gn} {} {mu} 1", 0.5 * gn);
    let input = format!(
        "units si\ndimension 2\natom_style sphere\nboundary f fm p\ncomm_modify vel yes\n\
         read_data cloud.data\npair_style gran/hooke/history {law}\npair_coeff * *\n\
         neighbor {skin} bin\nneigh_modify delay 0\nfix 1 all nve/sphere\n\
         fix 2 all gravity 9.81 vector 0 -1 0\nfix 3 all enforce2d\n\
         fix 4 all wall/gran hooke/history {law} xplane {lo} {hi}\n\
         fix 5 all wall/gran hooke/history {law} yplane 0.0 NULL\n\
         timestep {DT}\nthermo {steps}\nrun {steps}\n",
        skin = skin(cfg),
        lo = -half,
        hi = half,
    );
    std::fs::write(dir.join("in.bench"), input).expect("write input");
}

/// YADE's script: reads `cloud.txt` (x z r per line, m), steps `steps` times, prints the
/// wall time of the steps and the real contacts at the end.
const YADE_SCRIPT: &str = r#"import math, sys, time
steps, young, mu, dens, dt, skin = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6])
half = float(sys.argv[7])
mat = O.materials.append(FrictMat(young=young, poisson=0.25, frictionAngle=math.atan(mu), density=dens))
for line in open('cloud.txt'):
    x, z, r = map(float, line.split())
    b = O.bodies.append(utils.sphere((x, z, 0.0), r, material=mat))
    O.bodies[b].state.blockedDOFs = 'zXY'
for pos, axis in ((-half, 0), (half, 0), (0.0, 1)):
    O.bodies.append(utils.wall(pos, axis, material=mat))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist=skin),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=0.2, gravity=(0.0, -9.81, 0.0)),
]
O.dt = dt
t, done = time.time(), 0
while done < steps:
    n = min(2000, steps - done)
    O.run(n, True)
    done += n
print("YADE_LOOP_TIME", time.time() - t, O.interactions.countReal())
"#;

fn yade_files(dir: &std::path::Path, cloud: &[DiskInit]) {
    let mut text = String::new();
    for c in cloud {
        let _ = writeln!(text, "{} {} {}", c.x, c.z, c.radius);
    }
    std::fs::write(dir.join("cloud.txt"), text).expect("write cloud");
    std::fs::write(dir.join("bench.py"), YADE_SCRIPT).expect("write script");
}

/// Runs YADE on `threads` threads; returns the steps' wall time in seconds and the contacts.
fn run_yade(
    dir: &std::path::Path,
    cfg: &SceneConfig,
    r: f64,
    steps: u64,
    threads: usize,
) -> Result<(f64, usize), String> {
    let args = [
        steps.to_string(),
        (KN / r).to_string(),
        cfg.particles.friction_coefficient().to_string(),
        sphere_density(cfg.particles.density, r).to_string(),
        DT.to_string(),
        skin(cfg).to_string(),
        (0.5 * cfg.domain.width).to_string(),
    ];
    let mut cmd = Command::new("yade");
    cmd.args(["-n", "-x", "-j", &threads.to_string(), "bench.py"])
        .args(args);
    let rest = run_peer(cmd, dir, "YADE", "yade", "YADE_LOOP_TIME ")?;
    let mut w = rest.split_whitespace();
    w.next()
        .and_then(|t| t.parse().ok())
        .zip(w.next().and_then(|c| c.parse().ok()))
        .ok_or_else(|| format!("YADE's loop time line unreadable: {rest}"))
}

/// Runs LAMMPS and returns its "Loop time" in seconds.
fn run_lammps(dir: &std::path::Path, procs: usize) -> Result<f64, String> {
    let mut cmd = if procs == 1 {
        Command::new("lmp")
    } else {
        let mut c = Command::new("mpirun");
        c.args([
            "--allow-run-as-root",
            "--oversubscribe",
            "-np",
            &procs.to_string(),
            "lmp",
        ]);
        c
    };
    cmd.args(["-in", "in.bench", "-log", "none"]);
    let rest = run_peer(cmd, dir, "LAMMPS", "lammps", "Loop time of ")?;
    rest.split_whitespace()
        .next()
        .and_then(|t| t.parse().ok())
        .ok_or_else(|| format!("LAMMPS's loop time line unreadable: {rest}"))
}

/// The DEM's wall time for `steps` steps, s, and its contacts at the end.
fn run_dem(cfg: &SceneConfig, cloud: &[DiskInit], steps: u64, threads: usize) -> (f64, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut b = DemBackend::new(cfg, cloud, 1).expect("backend");
        let t = Instant::now();
        b.step(steps);
        let wall = t.elapsed().as_secs_f64();
        (wall, b.snapshot().contacts.len())
    })
}

/// LAMMPS's steps for a whole pour: where the set-up of docs/benchmarks/peers.md reached an
/// rms speed below 1e-3 m/s.
const POUR_STEPS: u64 = 500_000;

/// The Case 1 scene on the DEM, after printing the machine and both codes' set-ups.
fn pour_scene() -> SceneConfig {
    let cfg = SceneConfig::load(
        std::path::Path::new(SCENE),
        &["backend.kind=\"dem\"".into()],
    )
    .expect("scene");
    println!(
        "machine: nproc = {}; {} disks; the DEM at E = {:e} Pa to rest, LAMMPS at k_n = {KN} N/m \
         for {POUR_STEPS} steps of {DT} s",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        cfg.particles.count,
        cfg.particles.youngs_modulus
    );
    cfg
}

/// Whole Case 1 pours of `seeds`, the DEM's to rest against LAMMPS's `POUR_STEPS`, from the
/// same cloud.
fn pours(lammps_cfg: &SceneConfig, seeds: &[u64]) {
    let cfg = pour_scene();
    println!(
        "| seed | DEM s (pool threads) | DEM steps | LAMMPS 1 process s | LAMMPS 2 processes s | \
         LAMMPS 1 / DEM | LAMMPS 2 / DEM |"
    );
    println!("|---|---|---|---|---|---|---|");
    for &seed in seeds {
        let cloud = pour_cloud(&cfg, seed).expect("cloud");
        let dir = tempfile::tempdir().expect("temp dir");
        lammps_files(dir.path(), &cloud, lammps_cfg, POUR_STEPS);
        let dem = mesogeo::geo_sim::scene::pour::pour(&cfg, seed, &mut |_| {}).expect("pour");
        let cell = |procs| match run_lammps(dir.path(), procs) {
            Ok(l) => (format!("{l:.1}"), format!("{:.2}", l / dem.wall_time)),
            Err(e) => (e, "-".into()),
        };
        let ((l1, r1), (l2, r2)) = (cell(1), cell(2));
        println!(
            "| {seed} | {:.2} | {} | {l1} | {l2} | {r1} | {r2} |",
            dem.wall_time, dem.snapshot.meta.steps
        );
    }
}

/// `pours` with the DEM run before and after LAMMPS's one-process pour (module docs).
fn pours_between(lammps_cfg: &SceneConfig, seeds: &[u64]) {
    let cfg = pour_scene();
    println!(
        "| seed | DEM steps | DEM before s | LAMMPS 1 process s | DEM after s | same bits | \
         LAMMPS / mean DEM |"
    );
    println!("|---|---|---|---|---|---|---|");
    for &seed in seeds {
        let cloud = pour_cloud(&cfg, seed).expect("cloud");
        let dir = tempfile::tempdir().expect("temp dir");
        lammps_files(dir.path(), &cloud, lammps_cfg, POUR_STEPS);
        let pour = || mesogeo::geo_sim::scene::pour::pour(&cfg, seed, &mut |_| {}).expect("pour");
        let before = pour();
        let lammps = run_lammps(dir.path(), 1);
        let after = pour();
        let same = before.snapshot.disks == after.snapshot.disks;
        let mean = 0.5 * (before.wall_time + after.wall_time);
        let (l, ratio) = match lammps {
            Ok(l) => (format!("{l:.1}"), format!("{:.3}", l / mean)),
            Err(e) => (e, "-".into()),
        };
        println!(
            "| {seed} | {} | {:.2} | {l} | {:.2} | {same} | {ratio} |",
            before.snapshot.meta.steps, before.wall_time, after.wall_time
        );
    }
}

fn main() {
    // k_n = E t with t = 1 m: E = 5e7 Pa gives LAMMPS's k_n.
    let cfg = SceneConfig::load(
        std::path::Path::new(SCENE),
        &[
            "backend.kind=\"dem\"".into(),
            format!("particles.youngs_modulus={KN}"),
            format!("backend.dt={DT}"),
            "particles.dispersion=0.0".into(),
        ],
    )
    .expect("scene");
    let usage = || -> ! {
        eprintln!(
            "bench_peers: STEPS must be a whole number of at least 1, and each SEED after \
             `pour` or `pour-between` a whole number of at least 0"
        );
        std::process::exit(2);
    };
    let mode = std::env::args().nth(1);
    if matches!(mode.as_deref(), Some("pour" | "pour-between")) {
        let seeds: Vec<u64> = std::env::args()
            .skip(2)
            .map(|s| s.parse().unwrap_or_else(|_| usage()))
            .collect();
        let seeds = if seeds.is_empty() { vec![5] } else { seeds };
        if mode.as_deref() == Some("pour") {
            pours(&cfg, &seeds);
        } else {
            pours_between(&cfg, &seeds);
        }
        return;
    }
    let steps: u64 = mode
        .map_or(Some(20_000), |s| s.parse().ok())
        .filter(|&n| n >= 1)
        .unwrap_or_else(|| usage());
    let cloud = triangular_lattice(
        cfg.particles.count as usize,
        cfg.domain.width,
        cfg.particles.diameter,
        1e-4,
    );
    let dir = tempfile::tempdir().expect("temp dir");
    lammps_files(dir.path(), &cloud, &cfg, steps);
    yade_files(dir.path(), &cloud);
    let n = cloud.len() as f64 * steps as f64;
    println!(
        "machine: nproc = {}; {} disks, {steps} steps, dt = {DT} s, k_n = {KN} N/m",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        cloud.len()
    );
    let rate = |wall: f64| format!("{:.3e}", n / wall);
    println!(
        "| workers | mesogeo dem s | dem p-steps/s | dem contacts | LAMMPS s | LAMMPS p-steps/s | \
         dem / LAMMPS | YADE s | YADE p-steps/s | YADE contacts | dem / YADE |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for w in [1, 2] {
        let (dem, contacts) = run_dem(&cfg, &cloud, steps, w);
        let lammps = match run_lammps(dir.path(), w) {
            Ok(l) => format!("{l:.2} | {} | {:.2}", rate(l), l / dem),
            Err(e) => format!("{e} | - | -"),
        };
        let yade = match run_yade(dir.path(), &cfg, cloud[0].radius, steps, w) {
            Ok((y, c)) => format!("{y:.2} | {} | {c} | {:.2}", rate(y), y / dem),
            Err(e) => format!("{e} | - | - | -"),
        };
        println!(
            "| {w} | {dem:.2} | {} | {contacts} | {lammps} | {yade} |",
            rate(dem)
        );
    }
}
