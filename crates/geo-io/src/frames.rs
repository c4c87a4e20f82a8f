//! Snapshot and summaries -> polars DataFrames.

use geo_core::Snapshot;
use geo_stress::ExtensiveStress;
use polars::prelude::*;

use crate::IoError;

fn frame(table: &'static str, height: usize, cols: Vec<Column>) -> Result<DataFrame, IoError> {
    DataFrame::new(height, cols).map_err(|e| IoError::Frame {
        table,
        message: e.to_string(),
    })
}

fn col<T: ?Sized, V>(name: &str, v: V) -> Column
where
    Series: NamedFrom<V, T>,
{
    Column::from(Series::new(name.into(), v))
}

/// `particles.parquet`: experiment, id, x, z, radius, mass, vx, vz, omega (SI).
pub fn particles_frame(experiment: u64, s: &Snapshot) -> Result<DataFrame, IoError> {
    let d = &s.disks;
    let f = |g: fn(&geo_core::Disk) -> f64| d.iter().map(g).collect::<Vec<f64>>();
    frame(
        "particles",
        d.len(),
        vec![
            col("experiment", vec![experiment; d.len()]),
            col("id", d.iter().map(|d| d.id).collect::<Vec<u32>>()),
            col("x", f(|d| d.x)),
            col("z", f(|d| d.z)),
            col("radius", f(|d| d.radius)),
            col("mass", f(|d| d.mass)),
            col("vx", f(|d| d.vx)),
            col("vz", f(|d| d.vz)),
            col("omega", f(|d| d.omega)),
        ],
    )
}

/// `contacts.parquet`: experiment, i, j (j < 0: -1 floor, -2 left wall, -3 right wall,
/// -4 footing), px, pz, nx, nz, fn, ft, overlap (SI; `F_on_i = -fn n + ft t`).
pub fn contacts_frame(experiment: u64, s: &Snapshot) -> Result<DataFrame, IoError> {
    let c = &s.contacts;
    let f = |g: fn(&geo_core::Contact) -> f64| c.iter().map(g).collect::<Vec<f64>>();
    frame(
        "contacts",
        c.len(),
        vec![
            col("experiment", vec![experiment; c.len()]),
            col("i", c.iter().map(|c| c.i).collect::<Vec<u32>>()),
            col("j", c.iter().map(|c| c.j.code()).collect::<Vec<i64>>()),
            col("px", f(|c| c.px)),
            col("pz", f(|c| c.pz)),
            col("nx", f(|c| c.nx)),
            col("nz", f(|c| c.nz)),
            col("fn", f(|c| c.fn_)),
            col("ft", f(|c| c.ft)),
            col("overlap", f(|c| c.overlap)),
        ],
    )
}

/// `stress.parquet`: experiment, id, x, z, depth, sxx, szz, sxz, szx (extensive, J/m).
/// `cell_area` joins when the Voronoi cells exist (issue "geo-stress").
pub fn stress_frame(
    experiment: u64,
    s: &Snapshot,
    stresses: &[ExtensiveStress],
    height: f64,
) -> Result<DataFrame, IoError> {
    let d = &s.disks;
    let g = |h: fn(&ExtensiveStress) -> f64| stresses.iter().map(h).collect::<Vec<f64>>();
    frame(
        "stress",
        d.len(),
        vec![
            col("experiment", vec![experiment; d.len()]),
            col("id", d.iter().map(|d| d.id).collect::<Vec<u32>>()),
            col("x", d.iter().map(|d| d.x).collect::<Vec<f64>>()),
            col("z", d.iter().map(|d| d.z).collect::<Vec<f64>>()),
            col(
                "depth",
                d.iter().map(|d| height - d.z).collect::<Vec<f64>>(),
            ),
            col("sxx", g(|s| s.sxx)),
            col("szz", g(|s| s.szz)),
            col("sxz", g(|s| s.sxz)),
            col("szx", g(|s| s.szx)),
        ],
    )
}

/// One row of `summary.parquet`.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub experiment: u64,
    pub seed: u64,
    pub scene: String,
    pub backend: String,
    pub preset: String,
    pub particles: u32,
    /// Free-surface height H, m, and porosity n.
    pub height: f64,
    pub porosity: f64,
    pub steps: u64,
    /// Simulated and wall time, s.
    pub sim_time: f64,
    pub wall_time: f64,
    pub floor_reaction_over_weight: f64,
    pub unbalanced_force_ratio: f64,
    pub kinetic_energy_ratio: f64,
    pub mean_overlap_over_d: f64,
    pub max_overlap_over_d: f64,
    pub coordination: f64,
    /// Time step, s; contact stiffness realised and implied by E, N/m.
    pub dt: f64,
    pub kn_used: f64,
    pub kn_physical: f64,
}

/// `summary.parquet`, one row per experiment.
pub fn summary_frame(rows: &[Summary]) -> Result<DataFrame, IoError> {
    let f = |g: fn(&Summary) -> f64| rows.iter().map(g).collect::<Vec<f64>>();
    let u = |g: fn(&Summary) -> u64| rows.iter().map(g).collect::<Vec<u64>>();
    let s = |g: fn(&Summary) -> &str| rows.iter().map(g).collect::<Vec<&str>>();
    frame(
        "summary",
        rows.len(),
        vec![
            col("experiment", u(|r| r.experiment)),
            col("seed", u(|r| r.seed)),
            col("scene", s(|r| &r.scene)),
            col("backend", s(|r| &r.backend)),
            col("preset", s(|r| &r.preset)),
            col(
                "particles",
                rows.iter().map(|r| r.particles).collect::<Vec<u32>>(),
            ),
            col("height", f(|r| r.height)),
            col("porosity", f(|r| r.porosity)),
            col("steps", u(|r| r.steps)),
            col("sim_time", f(|r| r.sim_time)),
            col("wall_time", f(|r| r.wall_time)),
            col(
                "floor_reaction_over_weight",
                f(|r| r.floor_reaction_over_weight),
            ),
            col("unbalanced_force_ratio", f(|r| r.unbalanced_force_ratio)),
            col("kinetic_energy_ratio", f(|r| r.kinetic_energy_ratio)),
            col("mean_overlap_over_d", f(|r| r.mean_overlap_over_d)),
            col("max_overlap_over_d", f(|r| r.max_overlap_over_d)),
            col("coordination", f(|r| r.coordination)),
            col("dt", f(|r| r.dt)),
            col("kn_used", f(|r| r.kn_used)),
            col("kn_physical", f(|r| r.kn_physical)),
        ],
    )
}
