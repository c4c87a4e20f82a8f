//! Snapshot and summaries -> polars DataFrames.

use geo_core::Snapshot;
use geo_core::schema::{
    Dtype, Table, contacts, footing, particles, profile, samples, stress, summary,
};
use geo_stress::{ExtensiveStress, Sample, Slab};
use polars::prelude::*;

use crate::IoError;

/// A frame of `table`'s columns, refused unless they are the schema's names and dtypes in
/// its order (a writer that drifts from `geo_core::schema` fails its tests, not a reader).
pub fn frame(table: &Table, height: usize, cols: Vec<Column>) -> Result<DataFrame, IoError> {
    let err = |message: String| IoError::Frame {
        table: table.name,
        message,
    };
    if cols.len() != table.columns.len() {
        return Err(err(format!(
            "{} columns, the schema has {}",
            cols.len(),
            table.columns.len()
        )));
    }
    for (c, s) in cols.iter().zip(table.columns) {
        let want = match s.dtype {
            Dtype::U32 => DataType::UInt32,
            Dtype::U64 => DataType::UInt64,
            Dtype::I64 => DataType::Int64,
            Dtype::F64 => DataType::Float64,
            Dtype::Str => DataType::String,
        };
        if c.name().as_str() != s.name || c.dtype() != &want {
            return Err(err(format!(
                "column {:?} ({}) where the schema has {:?} ({want})",
                c.name(),
                c.dtype(),
                s.name
            )));
        }
    }
    DataFrame::new(height, cols).map_err(|e| err(e.to_string()))
}

pub(crate) fn col<T: ?Sized, V>(name: &str, v: V) -> Column
where
    Series: NamedFrom<V, T>,
{
    Column::from(Series::new(name.into(), v))
}

/// The disk columns `particles.parquet` and `bed.parquet` share (id, x, z, radius, mass,
/// vx, vz, omega), in row order: what `read::disks_of` reads back from either.
pub(crate) fn disk_columns(d: &[geo_core::Disk]) -> Vec<Column> {
    let f = |g: fn(&geo_core::Disk) -> f64| d.iter().map(g).collect::<Vec<f64>>();
    vec![
        col(particles::ID, d.iter().map(|d| d.id).collect::<Vec<u32>>()),
        col(particles::X, f(|d| d.x)),
        col(particles::Z, f(|d| d.z)),
        col(particles::RADIUS, f(|d| d.radius)),
        col(particles::MASS, f(|d| d.mass)),
        col(particles::VX, f(|d| d.vx)),
        col(particles::VZ, f(|d| d.vz)),
        col(particles::OMEGA, f(|d| d.omega)),
    ]
}

/// `particles.parquet`: experiment, id, x, z, radius, mass, vx, vz, omega (SI).
pub fn particles_frame(experiment: u64, s: &Snapshot) -> Result<DataFrame, IoError> {
    let d = &s.disks;
    let mut cols = vec![col(particles::EXPERIMENT, vec![experiment; d.len()])];
    cols.extend(disk_columns(d));
    frame(&particles::TABLE, d.len(), cols)
}

/// `contacts.parquet`: experiment, i, j (j < 0: -1 floor, -2 left wall, -3 right wall,
/// -4 footing), px, pz, nx, nz, fn, ft, overlap (SI; `F_on_i = -fn n + ft t`).
pub fn contacts_frame(experiment: u64, s: &Snapshot) -> Result<DataFrame, IoError> {
    let c = &s.contacts;
    let f = |g: fn(&geo_core::Contact) -> f64| c.iter().map(g).collect::<Vec<f64>>();
    frame(
        &contacts::TABLE,
        c.len(),
        vec![
            col(contacts::EXPERIMENT, vec![experiment; c.len()]),
            col(contacts::I, c.iter().map(|c| c.i).collect::<Vec<u32>>()),
            col(
                contacts::J,
                c.iter().map(|c| c.j.code()).collect::<Vec<i64>>(),
            ),
            col(contacts::PX, f(|c| c.px)),
            col(contacts::PZ, f(|c| c.pz)),
            col(contacts::NX, f(|c| c.nx)),
            col(contacts::NZ, f(|c| c.nz)),
            col(contacts::FN, f(|c| c.fn_)),
            col(contacts::FT, f(|c| c.ft)),
            col(contacts::OVERLAP, f(|c| c.overlap)),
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
        &stress::TABLE,
        d.len(),
        vec![
            col(stress::EXPERIMENT, vec![experiment; d.len()]),
            col(stress::ID, d.iter().map(|d| d.id).collect::<Vec<u32>>()),
            col(stress::X, d.iter().map(|d| d.x).collect::<Vec<f64>>()),
            col(stress::Z, d.iter().map(|d| d.z).collect::<Vec<f64>>()),
            col(stress::DEPTH, depth.to_vec()),
            col(stress::CELL_AREA, cell_area.to_vec()),
            col(stress::SXX, g(|s| s.sxx)),
            col(stress::SZZ, g(|s| s.szz)),
            col(stress::SXZ, g(|s| s.sxz)),
            col(stress::SZX, g(|s| s.szx)),
        ],
    )
}

/// `samples.parquet`: experiment, point, x, depth, z, id (particle sampled), cell_area,
/// control_area (m^2), distance (point to particle centre, m), sxx, szz, sxz, szx (J/m).
pub fn samples_frame(experiment: u64, samples: &[Sample]) -> Result<DataFrame, IoError> {
    let f = |g: fn(&Sample) -> f64| samples.iter().map(g).collect::<Vec<f64>>();
    frame(
        &samples::TABLE,
        samples.len(),
        vec![
            col(samples::EXPERIMENT, vec![experiment; samples.len()]),
            col(
                samples::POINT,
                samples
                    .iter()
                    .map(|s| s.point.as_str())
                    .collect::<Vec<&str>>(),
            ),
            col(
                samples::SET,
                samples
                    .iter()
                    .map(|s| s.set.as_str())
                    .collect::<Vec<&str>>(),
            ),
            col(
                samples::ROW,
                samples
                    .iter()
                    .map(|s| s.row.as_str())
                    .collect::<Vec<&str>>(),
            ),
            col(samples::X, f(|s| s.x)),
            col(samples::DEPTH, f(|s| s.depth)),
            col(samples::Z, f(|s| s.z)),
            col(
                samples::ID,
                samples.iter().map(|s| s.id).collect::<Vec<u32>>(),
            ),
            col(samples::CELL_AREA, f(|s| s.cell_area)),
            col(samples::CONTROL_AREA, f(|s| s.control_area)),
            col(samples::DISTANCE, f(|s| s.distance)),
            col(samples::SXX, f(|s| s.stress.sxx)),
            col(samples::SZZ, f(|s| s.stress.szz)),
            col(samples::SXZ, f(|s| s.stress.sxz)),
            col(samples::SZX, f(|s| s.stress.szx)),
        ],
    )
}

/// `profile.parquet`: experiment, z_lo, z_hi (m), depth (below H, m), area (m^2 covered),
/// sxx, szz, sxz, szx (mean stress, Pa), k0 = sxx / szz.
pub fn profile_frame(experiment: u64, slabs: &[Slab]) -> Result<DataFrame, IoError> {
    let f = |g: fn(&Slab) -> f64| slabs.iter().map(g).collect::<Vec<f64>>();
    frame(
        &profile::TABLE,
        slabs.len(),
        vec![
            col(profile::EXPERIMENT, vec![experiment; slabs.len()]),
            col(profile::Z_LO, f(|s| s.z_lo)),
            col(profile::Z_HI, f(|s| s.z_hi)),
            col(profile::DEPTH, f(|s| s.depth)),
            col(profile::AREA, f(|s| s.stress.area)),
            col(profile::SXX, f(|s| s.stress.sxx)),
            col(profile::SZZ, f(|s| s.stress.szz)),
            col(profile::SXZ, f(|s| s.stress.sxz)),
            col(profile::SZX, f(|s| s.stress.szx)),
            col(profile::K0, f(|s| s.k0)),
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
    /// Footing scene ("" and NaN in Case 1): `dead_load` or `push`; `held`, `triggered`,
    /// `travel_limit` or `time_limit`; the reading that stopped a push (N/m); the travel
    /// since first contact (m); the final footing velocity (m/s); the travel at the peak
    /// load (m).
    pub footing_protocol: String,
    pub footing_outcome: String,
    pub footing_trigger_load: f64,
    pub footing_travel: f64,
    pub footing_velocity: f64,
    pub footing_peak_travel: f64,
    /// Height the samples' and the theory's depths are measured from, m: in Case 2 the mean
    /// surface of the deposited packing, before the footing; in Case 1 NaN (samples are
    /// taken below the local surface).
    pub surface_reference: f64,
    /// The folder whose bed this run was loaded from (`--from`); "" when it poured its own.
    pub bed: String,
}

/// `summary.parquet`, one row per experiment.
pub fn summary_frame(rows: &[Summary]) -> Result<DataFrame, IoError> {
    let f = |g: fn(&Summary) -> f64| rows.iter().map(g).collect::<Vec<f64>>();
    let u = |g: fn(&Summary) -> u64| rows.iter().map(g).collect::<Vec<u64>>();
    let s = |g: fn(&Summary) -> &str| rows.iter().map(g).collect::<Vec<&str>>();
    frame(
        &summary::TABLE,
        rows.len(),
        vec![
            col(summary::EXPERIMENT, u(|r| r.experiment)),
            col(summary::SEED, u(|r| r.seed)),
            col(summary::SCENE, s(|r| &r.scene)),
            col(summary::BACKEND, s(|r| &r.backend)),
            col(summary::PRESET, s(|r| &r.preset)),
            col(
                summary::PARTICLES,
                rows.iter().map(|r| r.particles).collect::<Vec<u32>>(),
            ),
            col(summary::HEIGHT, f(|r| r.height)),
            col(summary::POROSITY, f(|r| r.porosity)),
            col(summary::STEPS, u(|r| r.steps)),
            col(summary::SIM_TIME, f(|r| r.sim_time)),
            col(summary::WALL_TIME, f(|r| r.wall_time)),
            col(
                summary::FLOOR_REACTION_OVER_WEIGHT,
                f(|r| r.floor_reaction_over_weight),
            ),
            col(
                summary::UNBALANCED_FORCE_RATIO,
                f(|r| r.unbalanced_force_ratio),
            ),
            col(summary::KINETIC_ENERGY_RATIO, f(|r| r.kinetic_energy_ratio)),
            col(summary::MEAN_OVERLAP_OVER_D, f(|r| r.mean_overlap_over_d)),
            col(summary::MAX_OVERLAP_OVER_D, f(|r| r.max_overlap_over_d)),
            col(summary::COORDINATION, f(|r| r.coordination)),
            col(summary::RATTLER_FRACTION, f(|r| r.rattler_fraction)),
            col(summary::DT, f(|r| r.dt)),
            col(summary::KN_USED, f(|r| r.kn_used)),
            col(summary::KN_PHYSICAL, f(|r| r.kn_physical)),
            col(summary::GAMMA, f(|r| r.gamma)),
            col(summary::GAMMA_SE, f(|r| r.gamma_se)),
            col(summary::HEIGHT_FIT, f(|r| r.height_fit)),
            col(summary::HEIGHT_FIT_SE, f(|r| r.height_fit_se)),
            col(summary::POROSITY_FIT, f(|r| r.porosity_fit)),
            col(summary::POROSITY_FIT_SE, f(|r| r.porosity_fit_se)),
            col(summary::K0, f(|r| r.k0)),
            col(summary::MOMENT_IMBALANCE, f(|r| r.moment_imbalance)),
            col(summary::CELL_AREA_RATIO, f(|r| r.cell_area_ratio)),
            col(summary::FOOTING_LOAD, f(|r| r.footing_load)),
            col(summary::FOOTING_TARGET_LOAD, f(|r| r.footing_target_load)),
            col(summary::FOOTING_PEAK_LOAD, f(|r| r.footing_peak_load)),
            col(summary::FOOTING_SETTLEMENT, f(|r| r.footing_settlement)),
            col(summary::FOOTING_BOTTOM, f(|r| r.footing_bottom)),
            col(summary::FOOTING_PROTOCOL, s(|r| &r.footing_protocol)),
            col(summary::FOOTING_OUTCOME, s(|r| &r.footing_outcome)),
            col(summary::FOOTING_TRIGGER_LOAD, f(|r| r.footing_trigger_load)),
            col(summary::FOOTING_TRAVEL, f(|r| r.footing_travel)),
            col(summary::FOOTING_VELOCITY, f(|r| r.footing_velocity)),
            col(summary::FOOTING_PEAK_TRAVEL, f(|r| r.footing_peak_travel)),
            col(summary::SURFACE_REFERENCE, f(|r| r.surface_reference)),
            col(summary::BED, s(|r| &r.bed)),
        ],
    )
}

/// `footing.parquet` (footing scene): the load history, experiment, time (s since the
/// footing was placed), bottom (m above the floor), settlement (m), load (N/m),
/// velocity (m/s, negative down), contacts.
pub fn footing_frame(experiment: u64, h: &[geo_core::LoadRecord]) -> Result<DataFrame, IoError> {
    let f = |g: fn(&geo_core::LoadRecord) -> f64| h.iter().map(g).collect::<Vec<f64>>();
    frame(
        &footing::TABLE,
        h.len(),
        vec![
            col(footing::EXPERIMENT, vec![experiment; h.len()]),
            col(footing::TIME, f(|r| r.time)),
            col(footing::BOTTOM, f(|r| r.bottom)),
            col(footing::SETTLEMENT, f(|r| r.settlement)),
            col(footing::LOAD, f(|r| r.load)),
            col(footing::VELOCITY, f(|r| r.velocity)),
            col(
                footing::CONTACTS,
                h.iter().map(|r| r.contacts).collect::<Vec<u32>>(),
            ),
        ],
    )
}
