//! Snapshot and summaries -> polars DataFrames.

use geo_core::Snapshot;
use geo_stress::{ExtensiveStress, Sample, Slab};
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

/// `stress.parquet`: experiment, id, x, z, depth (below the local surface, m), cell_area
/// (m^2), sxx, szz, sxz, szx (extensive, J/m).
pub fn stress_frame(
    experiment: u64,
    s: &Snapshot,
    stresses: &[ExtensiveStress],
    depth: &[f64],
    cell_area: &[f64],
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
            col("depth", depth.to_vec()),
            col("cell_area", cell_area.to_vec()),
            col("sxx", g(|s| s.sxx)),
            col("szz", g(|s| s.szz)),
            col("sxz", g(|s| s.sxz)),
            col("szx", g(|s| s.szx)),
        ],
    )
}

/// `samples.parquet`: experiment, point, x, depth, z, id (particle sampled), cell_area,
/// control_area (m^2), distance (point to particle centre, m), sxx, szz, sxz, szx (J/m).
pub fn samples_frame(experiment: u64, samples: &[Sample]) -> Result<DataFrame, IoError> {
    let f = |g: fn(&Sample) -> f64| samples.iter().map(g).collect::<Vec<f64>>();
    frame(
        "samples",
        samples.len(),
        vec![
            col("experiment", vec![experiment; samples.len()]),
            col(
                "point",
                samples
                    .iter()
                    .map(|s| s.point.as_str())
                    .collect::<Vec<&str>>(),
            ),
            col(
                "set",
                samples
                    .iter()
                    .map(|s| s.set.as_str())
                    .collect::<Vec<&str>>(),
            ),
            col(
                "row",
                samples
                    .iter()
                    .map(|s| s.row.as_str())
                    .collect::<Vec<&str>>(),
            ),
            col("x", f(|s| s.x)),
            col("depth", f(|s| s.depth)),
            col("z", f(|s| s.z)),
            col("id", samples.iter().map(|s| s.id).collect::<Vec<u32>>()),
            col("cell_area", f(|s| s.cell_area)),
            col("control_area", f(|s| s.control_area)),
            col("distance", f(|s| s.distance)),
            col("sxx", f(|s| s.stress.sxx)),
            col("szz", f(|s| s.stress.szz)),
            col("sxz", f(|s| s.stress.sxz)),
            col("szx", f(|s| s.stress.szx)),
        ],
    )
}

/// `profile.parquet`: experiment, z_lo, z_hi (m), depth (below H, m), area (m^2 covered),
/// sxx, szz, sxz, szx (mean stress, Pa), k0 = sxx / szz.
pub fn profile_frame(experiment: u64, slabs: &[Slab]) -> Result<DataFrame, IoError> {
    let f = |g: fn(&Slab) -> f64| slabs.iter().map(g).collect::<Vec<f64>>();
    frame(
        "profile",
        slabs.len(),
        vec![
            col("experiment", vec![experiment; slabs.len()]),
            col("z_lo", f(|s| s.z_lo)),
            col("z_hi", f(|s| s.z_hi)),
            col("depth", f(|s| s.depth)),
            col("area", f(|s| s.stress.area)),
            col("sxx", f(|s| s.stress.sxx)),
            col("szz", f(|s| s.stress.szz)),
            col("sxz", f(|s| s.stress.sxz)),
            col("szx", f(|s| s.stress.szx)),
            col("k0", f(|s| s.k0)),
        ],
    )
}

/// One row of `summary.parquet` (also the `--json` object of `mesogeo run`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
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
    /// Fraction of disks with fewer than two force-carrying contacts.
    pub rattler_fraction: f64,
    /// Time step, s; contact stiffness realised and implied by E, N/m.
    pub dt: f64,
    pub kn_used: f64,
    pub kn_physical: f64,
    /// Gravity regression (sigma_zz = gamma (H - z)): gamma (N/m^3), H (m), n, with standard
    /// errors; NaN when too few slabs.
    pub gamma: f64,
    pub gamma_se: f64,
    pub height_fit: f64,
    pub height_fit_se: f64,
    pub porosity_fit: f64,
    pub porosity_fit_se: f64,
    /// Mean K0 over the slabs of the regression.
    pub k0: f64,
    /// Sum of |S_xz - S_zx| over the sum of |S_xx| + |S_zz| (moment imbalance).
    pub moment_imbalance: f64,
    /// Sum of cell areas over L H.
    pub cell_area_ratio: f64,
    /// Footing scene (NaN in Case 1): final and target load 2 a p (N/m), the largest load
    /// on the way (N/m), settlement below the first-contact height (m).
    pub footing_load: f64,
    pub footing_target_load: f64,
    pub footing_peak_load: f64,
    pub footing_settlement: f64,
    /// Final height of the footing base above the floor, m (NaN in Case 1).
    pub footing_bottom: f64,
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
            col("rattler_fraction", f(|r| r.rattler_fraction)),
            col("dt", f(|r| r.dt)),
            col("kn_used", f(|r| r.kn_used)),
            col("kn_physical", f(|r| r.kn_physical)),
            col("gamma", f(|r| r.gamma)),
            col("gamma_se", f(|r| r.gamma_se)),
            col("height_fit", f(|r| r.height_fit)),
            col("height_fit_se", f(|r| r.height_fit_se)),
            col("porosity_fit", f(|r| r.porosity_fit)),
            col("porosity_fit_se", f(|r| r.porosity_fit_se)),
            col("k0", f(|r| r.k0)),
            col("moment_imbalance", f(|r| r.moment_imbalance)),
            col("cell_area_ratio", f(|r| r.cell_area_ratio)),
            col("footing_load", f(|r| r.footing_load)),
            col("footing_target_load", f(|r| r.footing_target_load)),
            col("footing_peak_load", f(|r| r.footing_peak_load)),
            col("footing_settlement", f(|r| r.footing_settlement)),
            col("footing_bottom", f(|r| r.footing_bottom)),
        ],
    )
}

/// `footing.parquet` (footing scene): the load history, experiment, time (s since the
/// footing was placed), bottom (m above the floor), settlement (m), load (N/m),
/// velocity (m/s, negative down), contacts.
pub fn footing_frame(experiment: u64, h: &[geo_core::LoadRecord]) -> Result<DataFrame, IoError> {
    let f = |g: fn(&geo_core::LoadRecord) -> f64| h.iter().map(g).collect::<Vec<f64>>();
    frame(
        "footing",
        h.len(),
        vec![
            col("experiment", vec![experiment; h.len()]),
            col("time", f(|r| r.time)),
            col("bottom", f(|r| r.bottom)),
            col("settlement", f(|r| r.settlement)),
            col("load", f(|r| r.load)),
            col("velocity", f(|r| r.velocity)),
            col(
                "contacts",
                h.iter().map(|r| r.contacts).collect::<Vec<u32>>(),
            ),
        ],
    )
}
