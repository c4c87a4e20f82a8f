//! One experiment end to end: pour, settle, measure, write.

use std::path::Path;

use geo_io::Summary;
use geo_sim::scene::pour::{PourOutcome, pour};
use geo_sim::{Progress, SceneConfig, SimError};
use geo_stress::{ExtensiveStress, PackingMeasures, measure_packing, particle_stresses};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum ExperimentError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Io(#[from] geo_io::IoError),
}

/// A settled experiment and everything measured on it.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub index: u64,
    pub outcome: PourOutcome,
    pub packing: PackingMeasures,
    pub stresses: Vec<ExtensiveStress>,
    pub summary: Summary,
}

fn setting(o: &PourOutcome, name: &str) -> f64 {
    o.settings
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, v)| *v)
        .unwrap_or(f64::NAN)
}

/// Pours, settles and measures experiment `index` with `seed`.
pub fn run_experiment(
    cfg: &SceneConfig,
    index: u64,
    seed: u64,
    observer: &mut dyn FnMut(&Progress),
) -> Result<Experiment, ExperimentError> {
    let outcome = pour(cfg, seed, observer)?;
    let s = &outcome.snapshot;
    let packing = measure_packing(s, cfg.particles.diameter);
    let stresses = particle_stresses(s);
    let summary = Summary {
        experiment: index,
        seed,
        scene: cfg.scene.name.clone(),
        backend: s.meta.backend.clone(),
        preset: cfg.backend.preset.name().into(),
        particles: s.disks.len() as u32,
        height: packing.height,
        porosity: packing.porosity,
        steps: s.meta.steps,
        sim_time: s.meta.sim_time,
        wall_time: outcome.wall_time,
        floor_reaction_over_weight: packing.floor_reaction_over_weight,
        unbalanced_force_ratio: outcome.balance.unbalanced_force_ratio,
        kinetic_energy_ratio: outcome.balance.kinetic_energy_ratio,
        mean_overlap_over_d: packing.mean_overlap_over_d,
        max_overlap_over_d: packing.max_overlap_over_d,
        coordination: packing.coordination,
        dt: setting(&outcome, "dt"),
        kn_used: setting(&outcome, "kn_used"),
        kn_physical: setting(&outcome, "kn_physical"),
    };
    Ok(Experiment {
        index,
        outcome,
        packing,
        stresses,
        summary,
    })
}

/// Writes `particles`, `contacts`, `stress` and (last) `summary` Parquet files into `dir`.
pub fn write_experiment(dir: &Path, e: &Experiment) -> Result<(), ExperimentError> {
    let s = &e.outcome.snapshot;
    let mut tables = vec![
        ("particles", geo_io::particles_frame(e.index, s)?),
        ("contacts", geo_io::contacts_frame(e.index, s)?),
        (
            "stress",
            geo_io::stress_frame(e.index, s, &e.stresses, e.packing.height)?,
        ),
        (
            "summary",
            geo_io::summary_frame(std::slice::from_ref(&e.summary))?,
        ),
    ];
    geo_io::write_experiment(dir, &mut tables)?;
    Ok(())
}
