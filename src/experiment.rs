//! One experiment end to end: pour, settle, measure, write.

use std::path::Path;

use geo_io::Summary;
use geo_sim::config::CellsKind;
use geo_sim::scene::pour::{PourOutcome, pour};
use geo_sim::{Progress, SceneConfig, SimError};
use geo_stress::{
    CellKind, ControlPointSpec, Envelope, ExtensiveStress, GravityFit, PackingMeasures, Sample,
    Slab, Tessellation, depth_profile, gravity_regression, measure_packing, particle_stresses,
};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum ExperimentError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Io(#[from] geo_io::IoError),
    #[error(transparent)]
    Control(#[from] geo_stress::ControlError),
}

/// A settled experiment and everything measured on it.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub index: u64,
    pub outcome: PourOutcome,
    pub packing: PackingMeasures,
    pub stresses: Vec<ExtensiveStress>,
    /// Per disk: depth below the local surface (m) and cell area (m^2).
    pub depth: Vec<f64>,
    pub cell_area: Vec<f64>,
    pub samples: Vec<Sample>,
    pub profile: Vec<Slab>,
    pub gravity_fit: Option<GravityFit>,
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
    let d = cfg.particles.diameter;
    let envelope = Envelope::of(s, d);
    let packing = measure_packing(s, &envelope, d);
    let stresses = particle_stresses(s);
    let kind = match cfg.stress.cells {
        CellsKind::Voronoi => CellKind::Voronoi,
        CellsKind::Radical => CellKind::Radical,
    };
    let tess = Tessellation::new(s, kind, &envelope);
    let depth: Vec<f64> = s
        .disks
        .iter()
        .map(|p| envelope.height_at(p.x) - p.z)
        .collect();
    let cell_area: Vec<f64> = tess.cells.iter().map(|c| c.area).collect();
    let specs: Vec<ControlPointSpec> = cfg
        .control_points
        .iter()
        .map(|c| ControlPointSpec {
            name: c.name.clone(),
            x: c.x,
            depth: c.depth,
            area: c.area,
        })
        .collect();
    let ids: Vec<u32> = s.disks.iter().map(|p| p.id).collect();
    let samples = geo_stress::sample(&specs, &tess, &stresses, &envelope, &ids)?;
    let h = envelope.mean_height();
    let margin = (cfg.stress.wall_margin_diameters * d).min(0.25 * s.domain.width);
    let profile = depth_profile(
        &tess,
        &stresses,
        s.domain.left(),
        s.domain.right(),
        h,
        cfg.stress.slab_diameters * d,
        margin,
    );
    let rm = cfg.stress.regression_margin_diameters * d;
    let inner: Vec<Slab> = profile
        .iter()
        .copied()
        .filter(|sl| sl.z_lo >= rm && sl.z_hi <= h - rm)
        .collect();
    let gravity_fit = gravity_regression(&inner, cfg.particles.density, cfg.gravity.g);
    let k0 = if inner.is_empty() {
        f64::NAN
    } else {
        inner.iter().map(|sl| sl.k0).sum::<f64>() / inner.len() as f64
    };
    let (imb, norm) = stresses.iter().fold((0.0, 0.0), |(a, b), t| {
        (a + (t.sxz - t.szx).abs(), b + t.sxx.abs() + t.szz.abs())
    });
    let gf = |f: fn(&GravityFit) -> f64| gravity_fit.as_ref().map_or(f64::NAN, f);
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
        gamma: gf(|g| g.gamma),
        gamma_se: gf(|g| g.gamma_se),
        height_fit: gf(|g| g.height),
        height_fit_se: gf(|g| g.height_se),
        porosity_fit: gf(|g| g.porosity),
        porosity_fit_se: gf(|g| g.porosity_se),
        k0,
        moment_imbalance: if norm > 0.0 { imb / norm } else { 0.0 },
        cell_area_ratio: tess.total_area() / (s.domain.width * h),
    };
    Ok(Experiment {
        index,
        outcome,
        packing,
        stresses,
        depth,
        cell_area,
        samples,
        profile,
        gravity_fit,
        summary,
    })
}

/// Writes `particles`, `contacts`, `stress`, `samples`, `profile` and (last) `summary`
/// Parquet files into `dir`.
pub fn write_experiment(
    dir: &Path,
    cfg: &SceneConfig,
    e: &Experiment,
) -> Result<(), ExperimentError> {
    let s = &e.outcome.snapshot;
    // The resolved scene (file plus overrides) travels with the data: analyze reads it.
    std::fs::create_dir_all(dir).map_err(|source| geo_io::IoError::File {
        path: dir.display().to_string(),
        source,
    })?;
    let scene = toml::to_string(cfg).map_err(|e| geo_io::IoError::Frame {
        table: "scene",
        message: e.to_string(),
    })?;
    geo_io::write_text_atomic(&dir.join("scene.toml"), &scene)?;
    let mut tables = vec![
        ("particles", geo_io::particles_frame(e.index, s)?),
        ("contacts", geo_io::contacts_frame(e.index, s)?),
        (
            "stress",
            geo_io::stress_frame(e.index, s, &e.stresses, &e.depth, &e.cell_area)?,
        ),
        ("samples", geo_io::samples_frame(e.index, &e.samples)?),
        ("profile", geo_io::profile_frame(e.index, &e.profile)?),
        (
            "summary",
            geo_io::summary_frame(std::slice::from_ref(&e.summary))?,
        ),
    ];
    geo_io::write_experiment(dir, &mut tables)?;
    Ok(())
}
