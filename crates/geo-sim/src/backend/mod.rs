//! The one interface every physics backend implements.
//!
//! A backend owns its engine state and turns it into backend-neutral [`Snapshot`]s; the scenes
//! (pour, later footing) drive it through this trait only, so stresses and statistics never
//! see an engine's types and cannot tell backends apart except by `Snapshot::meta.backend`.

pub mod dem;
pub mod rapier;

use geo_core::{Checkpoint, Disk, Footing, Snapshot};

use crate::config::{BackendKind, SimConfig, out_of_range};
use crate::error::SimError;
use crate::generate::DiskInit;

/// What a scene needs from a physics engine.
pub trait Backend: Send {
    /// The `backend` column: `rapier` or `dem`.
    fn name(&self) -> &'static str;
    /// Time step, s.
    fn dt(&self) -> f64;
    /// Advances `n` steps.
    fn step(&mut self, n: u64);
    /// Steps taken so far and simulated time, s.
    fn steps(&self) -> u64;
    fn sim_time(&self) -> f64;
    /// The disks' current state (cheap: no contacts).
    fn disks(&self) -> Vec<Disk>;
    /// The full state: disks and every force-carrying contact, per the sign rule of
    /// `geo_core::Contact`.
    fn snapshot(&self) -> Snapshot;
    /// The numerical settings in force, for the summary and the docs.
    fn settings(&self) -> Settings;
    /// Adds the rigid footing with friction coefficient `mu` against the disks. It is
    /// kinematic: it moves only at the velocity it is given, whatever the soil pushes.
    fn add_footing(&mut self, footing: Footing, mu: f64);
    /// Sets the footing's vertical velocity for the coming steps, m/s (negative: down).
    fn set_footing_velocity(&mut self, vz: f64);
    /// The footing as the last step left it; None before `add_footing`.
    fn footing(&self) -> Option<FootingReading>;
    /// Steps up to `n` times under a load servo: after each step `servo` reads the footing
    /// and the simulated time (s) and returns the footing's velocity for the next step
    /// (m/s), or None to stop there. Returns the steps taken. The default steps one at a
    /// time; the DEM runs them in one parallel region, so that its threads stay awake
    /// across the servo's steps (`dem::region`).
    fn step_servo(&mut self, n: u64, servo: &mut ServoFn) -> u64 {
        for k in 1..=n {
            self.step(1);
            let Some(r) = self.footing() else {
                return k;
            };
            match servo(&r, self.sim_time()) {
                Some(v) => self.set_footing_velocity(v),
                None => return k,
            }
        }
        n
    }
    /// The state a run can continue from (`restore`), without the footing. The DEM builds
    /// its Verlet list first, so that a backend restored from it continues bit for bit.
    fn checkpoint(&mut self) -> Checkpoint;
    /// Runs the contact springs at `scale` x the scene's stiffness (the step follows), for
    /// a soft deposition (`pour.deposition_stiffness`). Only the DEM has springs to scale;
    /// the config refuses the option for the others, so this default is never reached.
    fn set_stiffness_scale(&mut self, _scale: f64) {}
}

/// The numerical settings a backend runs with: what every backend has, then its own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Time step, s.
    pub dt: f64,
    /// Normal contact stiffness implied by E (k_n = E x 1 m) and realised, N/m.
    pub kn_physical: f64,
    pub kn_used: f64,
    /// Damping ratio of the normal contact (rapier: of its constraint regularisation).
    pub damping_ratio: f64,
    pub detail: BackendSettings,
}

/// The settings only one backend has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BackendSettings {
    Rapier {
        /// Solver iterations (substeps) per step.
        iterations: u32,
        /// Contact natural frequency handed to rapier, Hz.
        natural_frequency: f64,
        /// kn_used / kn_physical.
        stiffness_ratio: f64,
        /// 2 pi f dt / iterations: rapier is stable while it stays below about 4.
        stiffness_number: f64,
        /// Factors on the Coulomb coefficients handed to rapier: between disks, and
        /// against the floor and the walls.
        friction_scale: f64,
        boundary_friction_scale: f64,
    },
    Dem {
        /// Damped critical step of a packing's stiffest mode (`dem::law::LATTICE_MODE`), s,
        /// and dt over it.
        dt_critical: f64,
        safety_factor: f64,
        /// Tangential stiffness, N/m; tangential over normal dashpot; local damping.
        kt: f64,
        tangential_damping: f64,
        local_damping: f64,
        /// Verlet list builds so far and pairs in the list.
        list_builds: u64,
        verlet_pairs: u64,
    },
}

impl Settings {
    /// Every setting as (name, value), for traces and docs.
    pub fn pairs(&self) -> Vec<(&'static str, f64)> {
        let mut v = vec![
            ("dt", self.dt),
            ("kn_physical", self.kn_physical),
            ("kn_used", self.kn_used),
            ("damping_ratio", self.damping_ratio),
        ];
        match self.detail {
            BackendSettings::Rapier {
                iterations,
                natural_frequency,
                stiffness_ratio,
                stiffness_number,
                friction_scale,
                boundary_friction_scale,
            } => v.extend([
                ("iterations", f64::from(iterations)),
                ("natural_frequency", natural_frequency),
                ("stiffness_ratio", stiffness_ratio),
                ("stiffness_number", stiffness_number),
                ("friction_scale", friction_scale),
                ("boundary_friction_scale", boundary_friction_scale),
            ]),
            BackendSettings::Dem {
                dt_critical,
                safety_factor,
                kt,
                tangential_damping,
                local_damping,
                list_builds,
                verlet_pairs,
            } => v.extend([
                ("dt_critical", dt_critical),
                ("safety_factor", safety_factor),
                ("kt", kt),
                ("tangential_damping", tangential_damping),
                ("local_damping", local_damping),
                ("list_builds", list_builds as f64),
                ("verlet_pairs", verlet_pairs as f64),
            ]),
        }
        v
    }
}

/// A load servo as `Backend::step_servo` calls it: the footing after a step and the
/// simulated time (s) in, the footing's next velocity (m/s) or a stop out.
pub type ServoFn<'a> = dyn FnMut(&FootingReading, f64) -> Option<f64> + Send + 'a;

/// What a load servo reads from the footing after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootingReading {
    pub geometry: Footing,
    /// Vertical reaction of the soil on the footing, N/m (upward positive).
    pub load: f64,
    /// Disks touching it.
    pub contacts: usize,
}

/// Wraps a backend's disks and contacts into a snapshot with its metadata.
pub(crate) fn snapshot_of(
    b: &dyn Backend,
    disks: Vec<Disk>,
    contacts: Vec<geo_core::Contact>,
    domain: geo_core::Domain,
    gravity: f64,
    seed: u64,
) -> Snapshot {
    Snapshot {
        footing: b.footing().map(|f| f.geometry),
        disks,
        contacts,
        domain,
        gravity,
        meta: geo_core::SnapshotMeta {
            backend: b.name().into(),
            seed,
            steps: b.steps(),
            sim_time: b.sim_time(),
        },
    }
}

/// The configured backend in the state of a checkpoint written by the same backend kind.
pub fn restore(cfg: &SimConfig, c: &Checkpoint) -> Result<Box<dyn Backend>, SimError> {
    if c.backend != cfg.backend.kind.name() {
        return Err(out_of_range(
            "backend.kind",
            cfg.backend.kind.name(),
            &format!("{} (the backend that wrote the checkpoint)", c.backend),
        )
        .into());
    }
    let b: Box<dyn Backend> = match cfg.backend.kind {
        BackendKind::Rapier => Box::new(rapier::RapierBackend::restore(cfg, c)?),
        BackendKind::Dem => Box::new(dem::DemBackend::restore(cfg, c)?),
    };
    check_steps(cfg, b.dt())?;
    Ok(b)
}

/// Builds the configured backend around an initial cloud.
/// Refused before any step when its step cap `settle.max_sim_time / dt` passes
/// `settle.max_steps`: the estimate of a run's length that needs no clock.
pub fn build(cfg: &SimConfig, cloud: &[DiskInit], seed: u64) -> Result<Box<dyn Backend>, SimError> {
    let b: Box<dyn Backend> = match cfg.backend.kind {
        BackendKind::Rapier => Box::new(rapier::RapierBackend::new(cfg, cloud, seed)?),
        BackendKind::Dem => Box::new(dem::DemBackend::new(cfg, cloud, seed)?),
    };
    check_steps(cfg, b.dt())?;
    Ok(b)
}

/// The step cap of a run at step `dt` against `settle.max_steps`.
pub fn check_steps(cfg: &SimConfig, dt: f64) -> Result<(), SimError> {
    let steps = (cfg.settle.max_sim_time / dt).ceil();
    if steps > cfg.settle.max_steps {
        return Err(SimError::TooManySteps {
            max_sim_time: cfg.settle.max_sim_time,
            dt,
            steps,
            limit: cfg.settle.max_steps,
        });
    }
    Ok(())
}
