//! Benchmark: the DEM backend beside LAMMPS on the same disks, for the same steps, in one
//! run, and the ratio of their particle-steps per second.
//!
//! ```text
//! apt-get install -y lammps                       # Debian's package (PEERS.md), once
//! cargo run --release --example bench_peers [-- STEPS]
//! ```
//! The scene is `bench_dem`'s: 5000 disks of D = 0.01 m on a triangular lattice 1e-4 D
//! apart, compressing under gravity (every disk in contact, like a settled pile). Both codes
//! get the same stiffness k_n = 5e7 N/m (PEERS.md's LAMMPS run, E r), k_t = k_n / 4,
//! mu = tan(pi/6), the same time step dt = 1.211e-6 s and the same 2D masses (LAMMPS's
//! `read_data` takes a sphere density: it is set to 3 rho / (4 r) so that its sphere mass is
//! the disk mass rho pi r^2 per metre). LAMMPS runs `gran/hooke/history` with walls
//! `wall/gran`, `nve/sphere` and `enforce2d`, on 1 process and on 2 (`mpirun -np 2`), and
//! its "Loop time" is compared with the DEM's wall time on 1 and 2 threads. Without `lmp`
//! on the PATH the LAMMPS rows say how to install it.

use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

use mesogeo::geo_sim::SceneConfig;
use mesogeo::geo_sim::backend::Backend;
use mesogeo::geo_sim::backend::dem::DemBackend;
use mesogeo::geo_sim::generate::{DiskInit, triangular_lattice};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");
const KN: f64 = 5e7;
const DT: f64 = 1.211e-6;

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
        // Sphere density giving the disk's 2D mass rho pi r^2.
        let dens = 3.0 * rho / (4.0 * c.radius);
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
        skin = 0.1 * cfg.particles.diameter,
        lo = -half,
        hi = half,
    );
    std::fs::write(dir.join("in.bench"), input).expect("write input");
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
    let out = cmd
        .args(["-in", "in.bench", "-log", "none"])
        .current_dir(dir)
        .output()
        .map_err(|e| format!("cannot start LAMMPS ({e}): apt-get install -y lammps"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines()
        .find_map(|l| l.strip_prefix("Loop time of "))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .ok_or_else(|| {
            let tail: String = String::from_utf8_lossy(&out.stderr)
                .chars()
                .take(300)
                .collect();
            format!(
                "LAMMPS gave no loop time: {tail} {}",
                text.lines().last().unwrap_or("")
            )
        })
}

fn run_dem(cfg: &SceneConfig, cloud: &[DiskInit], steps: u64, threads: usize) -> f64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut b = DemBackend::new(cfg, cloud, 1).expect("backend");
        let t = Instant::now();
        b.step(steps);
        t.elapsed().as_secs_f64()
    })
}

fn main() {
    let steps: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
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
    let cloud = triangular_lattice(
        cfg.particles.count as usize,
        cfg.domain.width,
        cfg.particles.diameter,
        1e-4,
    );
    let dir = tempfile::tempdir().expect("temp dir");
    lammps_files(dir.path(), &cloud, &cfg, steps);
    let n = cloud.len() as f64 * steps as f64;
    println!(
        "machine: nproc = {}; {} disks, {steps} steps, dt = {DT} s, k_n = {KN} N/m",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        cloud.len()
    );
    println!(
        "| workers | LAMMPS s | LAMMPS p-steps/s | mesogeo dem s | dem p-steps/s | dem / LAMMPS |"
    );
    println!("|---|---|---|---|---|---|");
    for w in [1, 2] {
        let dem = run_dem(&cfg, &cloud, steps, w);
        match run_lammps(dir.path(), w) {
            Ok(l) => println!(
                "| {w} | {l:.2} | {:.3e} | {dem:.2} | {:.3e} | {:.2} |",
                n / l,
                n / dem,
                l / dem
            ),
            Err(e) => println!("| {w} | {e} | - | {dem:.2} | {:.3e} | - |", n / dem),
        }
    }
}
