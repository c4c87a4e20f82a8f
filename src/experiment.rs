//! One experiment end to end: pour, settle, measure, write.

use std::path::Path;

use crate::scene::Table;
use geo_core::Checkpoint;
use geo_core::{Footing, LoadRecord, Snapshot};
use geo_io::Summary;
use geo_sim::config::Protocol;
use geo_sim::scene::footing::{
    FootingEnd, FootingOutcome, LastState, deposit_bed, keeping_last, load as load_footing,
    restore_bed,
};
use geo_sim::scene::pour::PourOutcome;
use geo_sim::{Progress, SimError};

use crate::SceneConfig;
use geo_stats::theory::unit_weight;
use geo_stress::{
    DepthReference, Envelope, ExtensiveStress, GravityFit, PackingMeasures, Sample, Slab,
    Tessellation, depth_profile, gravity_regression, measure_packing, particle_stresses,
};

use crate::points::{
    FootingInputs, PointComparison, TheoryInputs, compare_points, resolve_control_points,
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
    /// The final state (in Case 2: loaded by the footing and at rest).
    pub outcome: PourOutcome,
    pub packing: PackingMeasures,
    pub stresses: Vec<ExtensiveStress>,
    /// Per disk: depth below the local surface (m) and cell area (m^2).
    pub depth: Vec<f64>,
    pub cell_area: Vec<f64>,
    pub samples: Vec<Sample>,
    pub profile: Vec<Slab>,
    /// Gravity regression and K0: of the final packing in Case 1, of the deposited packing
    /// before the footing in Case 2 (the footing's load would bias the intercept H).
    pub gravity_fit: Option<GravityFit>,
    pub k0: f64,
    /// Homogenised stress at each control point beside the continuum.
    pub points: Vec<PointComparison>,
    pub footing: Option<FootingMeasures>,
    /// The deposited packing's checkpoint (before the footing in Case 2).
    pub bed: Checkpoint,
    pub summary: Summary,
}

/// What the footing scene measured beyond a packing.
#[derive(Debug, Clone)]
pub struct FootingMeasures {
    pub history: Vec<LoadRecord>,
    /// Final, target and peak load, N/m; settlement, m; final footing geometry.
    pub load: f64,
    pub target_load: f64,
    pub peak_load: f64,
    pub settlement: f64,
    pub geometry: Footing,
    /// How the loading ended, the reading that stopped a push (N/m), the travel since the
    /// first contact (m), the final velocity (m/s) and the travel at the peak (m).
    pub protocol: Protocol,
    pub end: FootingEnd,
    pub trigger_load: f64,
    pub travel: f64,
    pub velocity: f64,
    pub peak_travel: f64,
}

/// Where an experiment's packing comes from.
#[derive(Debug, Clone)]
pub enum Start {
    /// Poured and settled here.
    Pour,
    /// The deposited packing of another run (`--from`): its checkpoint and its folder.
    Bed {
        checkpoint: Checkpoint,
        from: String,
    },
}

impl Start {
    /// The experiment's seed: a bed's own, else `poured` (the seed of a pour here).
    pub fn seed_or(&self, poured: u64) -> u64 {
        match self {
            Start::Pour => poured,
            Start::Bed { checkpoint, .. } => checkpoint.seed,
        }
    }
}

/// The depth profile of a packing, its gravity regression (sigma_zz = gamma (H - z)) and
/// the mean K0 over the regression's slabs.
fn gravity_state(
    cfg: &SceneConfig,
    s: &Snapshot,
    tess: &Tessellation,
    stresses: &[ExtensiveStress],
    h: f64,
) -> (Vec<Slab>, Option<GravityFit>, f64) {
    let d = cfg.particles.diameter;
    let margin = (cfg.stress.wall_margin_diameters * d).min(0.25 * s.domain.width);
    let profile = depth_profile(
        tess,
        stresses,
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
    let fit = gravity_regression(&inner, cfg.particles.density, cfg.gravity.g);
    let k0 = if inner.is_empty() {
        f64::NAN
    } else {
        inner.iter().map(|sl| sl.k0).sum::<f64>() / inner.len() as f64
    };
    (profile, fit, k0)
}

/// What a simulation hands to the measurements: the final state, the footing's outcome in
/// Case 2, and the deposited packing's checkpoint (`bed.parquet`).
struct Simulated {
    outcome: PourOutcome,
    loaded: Option<FootingOutcome>,
    bed: Checkpoint,
}

/// Runs the scene's case from `start`: the pour (Case 1), or the pour then the footing
/// (Case 2). A bed in Case 1 settles again (at once, when it was at rest).
fn simulate(
    cfg: &SceneConfig,
    seed: u64,
    start: &Start,
    observer: &mut dyn FnMut(&Progress),
    last: &mut Option<LastState>,
) -> Result<Simulated, SimError> {
    let t0 = std::time::Instant::now();
    let mut bed = match start {
        Start::Pour => deposit_bed(cfg, seed, observer, last)?,
        Start::Bed { checkpoint, .. } => restore_bed(cfg, checkpoint.clone(), observer, last)?,
    };
    if cfg.footing.is_none() {
        if let Start::Bed { .. } = start {
            let settled = geo_sim::settle::settle(bed.backend.as_mut(), cfg, observer);
            let (snapshot, balance) = keeping_last(settled, bed.backend.as_ref(), last)?;
            bed.deposited.snapshot = snapshot;
            bed.deposited.balance = balance;
            bed.deposited.wall_time = t0.elapsed().as_secs_f64();
        }
        return Ok(Simulated {
            outcome: bed.deposited,
            loaded: None,
            bed: bed.checkpoint,
        });
    }
    let checkpoint = bed.checkpoint.clone();
    let f = load_footing(cfg, bed, t0, observer, last)?;
    let last = PourOutcome {
        snapshot: f.snapshot.clone(),
        balance: f.balance,
        wall_time: f.wall_time,
        settings: f.settings,
    };
    Ok(Simulated {
        outcome: last,
        loaded: Some(f),
        bed: checkpoint,
    })
}

/// Pours, settles (and loads, with a footing) and measures experiment `index` with `seed`.
pub fn run_experiment(
    cfg: &SceneConfig,
    index: u64,
    seed: u64,
    observer: &mut dyn FnMut(&Progress),
) -> Result<Experiment, ExperimentError> {
    run_experiment_from(cfg, index, seed, &Start::Pour, observer, &mut None)
}

/// `run_experiment` from `start`; a pour that does not settle or a Case 2 loading that
/// fails leaves its last state in `last` (for `--keep-failed`).
pub fn run_experiment_from(
    cfg: &SceneConfig,
    index: u64,
    seed: u64,
    start: &Start,
    observer: &mut dyn FnMut(&Progress),
    last: &mut Option<LastState>,
) -> Result<Experiment, ExperimentError> {
    // Refuse unplaceable control points before minutes of physics.
    let specs = resolve_control_points(cfg).map_err(SimError::from)?;
    let Simulated {
        outcome,
        loaded,
        bed,
    } = simulate(cfg, seed, start, observer, last)?;
    let s = &outcome.snapshot;
    let d = cfg.particles.diameter;
    let envelope = Envelope::of(s, d);
    let packing = measure_packing(s, &envelope, d);
    let stresses = particle_stresses(s);
    let tess = Tessellation::new(s, cfg.stress.cells, &envelope);
    // Case 2 measures every depth, the samples' and the theory's, from the deposited
    // packing's mean surface H0 (the study's "same depth" for O, A and B): the local
    // surface under a sunk footing is its base. Case 1 samples below the local surface.
    let deposited_env = loaded
        .as_ref()
        .map(|f| Envelope::of(&f.deposited.snapshot, d));
    let reference = match &deposited_env {
        Some(e) => DepthReference::Level(e.mean_height()),
        None => DepthReference::Local(&envelope),
    };
    let depth: Vec<f64> = s
        .disks
        .iter()
        .map(|p| reference.height_at(p.x) - p.z)
        .collect();
    let cell_area: Vec<f64> = tess.cells.iter().map(|c| c.area).collect();
    let ids: Vec<u32> = s.disks.iter().map(|p| p.id).collect();
    let samples = geo_stress::sample(&specs, &tess, &stresses, reference, &ids)?;
    let h = deposited_env
        .as_ref()
        .map_or_else(|| envelope.mean_height(), Envelope::mean_height);
    let (profile, mut gravity_fit, mut k0) = gravity_state(cfg, s, &tess, &stresses, h);
    if let (Some(f), Some(env0)) = (&loaded, &deposited_env) {
        let s0 = &f.deposited.snapshot;
        let st0 = particle_stresses(s0);
        let tess0 = Tessellation::new(s0, cfg.stress.cells, env0);
        (_, gravity_fit, k0) = gravity_state(cfg, s0, &tess0, &st0, env0.mean_height());
    }
    let gf = |f: fn(&GravityFit) -> f64| gravity_fit.as_ref().map_or(f64::NAN, f);
    let footing = loaded.map(|f| FootingMeasures {
        geometry: f.snapshot.footing.unwrap_or(Footing {
            x: 0.0,
            half_width: 0.0,
            bottom: f.surface - f.settlement,
            height: 0.0,
        }),
        history: f.history,
        load: f.load,
        target_load: f.target_load,
        peak_load: f.peak_load,
        settlement: f.settlement,
        protocol: f.protocol,
        end: f.end,
        trigger_load: f.trigger_load,
        travel: f.travel,
        velocity: f.velocity,
        peak_travel: f.peak_travel,
    });
    let inputs = TheoryInputs {
        // Without a regression (too few slabs), the unit weight of the measured porosity.
        gamma: gravity_fit.as_ref().map_or(
            unit_weight(packing.porosity, cfg.particles.density, cfg.gravity.g),
            |g| g.gamma,
        ),
        k0: if k0.is_finite() { k0 } else { 1.0 },
        height: h,
        footing: footing.as_ref().map(|f| FootingInputs {
            x: f.geometry.x,
            width: 2.0 * f.geometry.half_width,
            pressure: f.load / (2.0 * f.geometry.half_width),
            bottom: f.geometry.bottom,
        }),
    };
    let points = compare_points(
        &specs,
        &tess,
        &stresses,
        &inputs,
        cfg.stress.window_diameters * d,
    );
    let (imb, norm) = stresses.iter().fold((0.0, 0.0), |(a, b), t| {
        (a + (t.sxz - t.szx).abs(), b + t.sxx.abs() + t.szz.abs())
    });
    let ff = |g: fn(&FootingMeasures) -> f64| footing.as_ref().map_or(f64::NAN, g);
    let summary = Summary {
        experiment: index,
        seed,
        scene: cfg.scene.name.clone(),
        backend: s.meta.backend.clone(),
        preset: cfg.backend.preset().name().into(),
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
        rattler_fraction: packing.rattler_fraction,
        dt: outcome.settings.dt,
        kn_used: outcome.settings.kn_used,
        kn_physical: outcome.settings.kn_physical,
        gamma: gf(|g| g.gamma),
        gamma_se: gf(|g| g.gamma_se),
        height_fit: gf(|g| g.height),
        height_fit_se: gf(|g| g.height_se),
        porosity_fit: gf(|g| g.porosity),
        porosity_fit_se: gf(|g| g.porosity_se),
        k0,
        moment_imbalance: if norm > 0.0 { imb / norm } else { 0.0 },
        cell_area_ratio: tess.total_area() / (s.domain.width * h),
        footing_load: ff(|f| f.load),
        footing_target_load: ff(|f| f.target_load),
        footing_peak_load: ff(|f| f.peak_load),
        footing_settlement: ff(|f| f.settlement),
        footing_bottom: ff(|f| f.geometry.bottom),
        footing_protocol: footing.as_ref().map_or("", |f| f.protocol.name()).into(),
        footing_outcome: footing.as_ref().map_or("", |f| f.end.name()).into(),
        footing_trigger_load: ff(|f| f.trigger_load),
        footing_travel: ff(|f| f.travel),
        footing_velocity: ff(|f| f.velocity),
        footing_peak_travel: ff(|f| f.peak_travel),
        surface_reference: deposited_env
            .as_ref()
            .map_or(f64::NAN, Envelope::mean_height),
        bed: match start {
            Start::Pour => String::new(),
            Start::Bed { from, .. } => from.clone(),
        },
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
        k0,
        points,
        footing,
        bed,
        summary,
    })
}

/// Writes `particles`, `contacts`, `stress`, `samples`, `profile`, `control`, with a footing
/// `footing`, and (last) `summary` Parquet files into `dir`.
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
    let scene = cfg.to_toml().map_err(|e| geo_io::IoError::Frame {
        table: "scene",
        message: e.to_string(),
    })?;
    geo_io::write_text_atomic(&dir.join("scene.toml"), &scene)?;
    // Only the tables the scene asks for are built at all (`[output] tables`).
    let out = &cfg.output;
    let mut tables = Vec::new();
    if out.writes(Table::Particles) {
        tables.push(("particles", geo_io::particles_frame(e.index, s)?));
    }
    if out.writes(Table::Contacts) {
        tables.push(("contacts", geo_io::contacts_frame(e.index, s)?));
    }
    if out.writes(Table::Stress) {
        let df = geo_io::stress_frame(e.index, s, &e.stresses, &e.depth, &e.cell_area)?;
        tables.push(("stress", df));
    }
    if out.writes(Table::Samples) {
        tables.push(("samples", geo_io::samples_frame(e.index, &e.samples)?));
    }
    if out.writes(Table::Profile) {
        tables.push(("profile", geo_io::profile_frame(e.index, &e.profile)?));
    }
    if out.writes(Table::Control) {
        tables.push(("control", crate::points::control_frame(e.index, &e.points)?));
    }
    if let Some(f) = e.footing.as_ref().filter(|_| out.writes(Table::Footing)) {
        tables.push(("footing", geo_io::footing_frame(e.index, &f.history)?));
    }
    if out.writes(Table::Bed) {
        let (disks, springs) = geo_io::bed_frames(&e.bed)?;
        tables.push(("bed", disks));
        tables.push(("bed_springs", springs));
    }
    // Last: a summary marks a complete experiment.
    tables.push((
        "summary",
        geo_io::summary_frame(std::slice::from_ref(&e.summary))?,
    ));
    geo_io::write_experiment(dir, &mut tables)?;
    Ok(())
}

/// Writes the last state of a run that failed (a pour that did not settle, or a loading)
/// into `dir`, for inspection: its
/// `particles`, `contacts` and `footing` tables and `NOT_SETTLED.txt` with `reason`, never a
/// summary (no reader takes the folder for a complete experiment).
pub fn write_last_state(
    dir: &Path,
    index: u64,
    last: &LastState,
    reason: &str,
) -> Result<(), ExperimentError> {
    let s = &last.snapshot;
    let mut tables = vec![
        ("particles", geo_io::particles_frame(index, s)?),
        ("contacts", geo_io::contacts_frame(index, s)?),
        ("footing", geo_io::footing_frame(index, &last.history)?),
    ];
    geo_io::write_experiment(dir, &mut tables)?;
    geo_io::write_text_atomic(
        &dir.join("NOT_SETTLED.txt"),
        &format!(
            "NOT SETTLED: the state a failed run ended in (a pour that did not settle, or a \
             footing's loading), kept for inspection; not a packing at rest and not an \
             experiment.\n{reason}\n"
        ),
    )?;
    Ok(())
}
