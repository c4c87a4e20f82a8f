//! The rest criterion and the blow-up watch, shared by every backend.
//!
//! YADE-like: the unbalanced force ratio (mean resultant force on a disk over the mean
//! contact force, `Snapshot::unbalanced_force_ratio`), the kinetic energy ratio (mean
//! kinetic energy per disk over m g D) and the net force ratio (|total resultant| / weight)
//! must all be below their limits at `settle.consecutive_checks` successive checks.
//! The watch enforces what a dissipative pour must obey: kinetic plus potential energy never
//! exceeds its initial value (elastic energy is positive), and every number stays finite.

use geo_core::{Disk, Snapshot};

use crate::backend::Backend;
use crate::config::SceneConfig;
use crate::error::SimError;

/// What a running scene reports at each check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    pub steps: u64,
    /// Simulated time and its cap, s.
    pub sim_time: f64,
    pub max_sim_time: f64,
    pub unbalanced_force_ratio: f64,
    pub kinetic_energy_ratio: f64,
    pub net_force_ratio: f64,
    /// Wall time since the scene started, s.
    pub wall_time: f64,
    /// The footing's state, while a footing is loading.
    pub footing: Option<FootingProgress>,
}

/// What a loading footing reports at each check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootingProgress {
    /// The last record interval's mean load over the target.
    pub load_ratio: f64,
    /// Settlement below the first contact, m.
    pub settlement: f64,
}

/// The state of the criterion at one check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balance {
    pub unbalanced_force_ratio: f64,
    pub kinetic_energy_ratio: f64,
    pub net_force_ratio: f64,
}

impl Balance {
    pub fn of(s: &Snapshot, cfg: &SceneConfig) -> Self {
        let p = &cfg.particles;
        let scale = p.mean_mass() * s.gravity * p.diameter;
        let net = s
            .resultant_forces()
            .iter()
            .fold([0.0, 0.0], |a, f| [a[0] + f[0], a[1] + f[1]]);
        let weight = s.weight();
        Self {
            unbalanced_force_ratio: s.unbalanced_force_ratio(),
            kinetic_energy_ratio: s.mean_kinetic_energy() / scale,
            net_force_ratio: if weight > 0.0 {
                net[0].hypot(net[1]) / weight
            } else {
                f64::INFINITY
            },
        }
    }

    pub fn holds(&self, cfg: &SceneConfig) -> bool {
        self.unbalanced_force_ratio < cfg.settle.unbalanced_force_ratio
            && self.kinetic_energy_ratio < cfg.settle.kinetic_energy_ratio
            && self.net_force_ratio < cfg.settle.net_force_ratio
    }
}

/// Kinetic plus potential energy of the disks, J/m.
fn mechanical_energy(disks: &[Disk], g: f64) -> f64 {
    disks
        .iter()
        .map(|d| d.kinetic_energy() + d.mass * g * d.z)
        .sum()
}

/// Watches a run for NaN and for energy growth.
pub struct Watch {
    initial: f64,
    tolerance: f64,
    g: f64,
}

impl Watch {
    pub fn new(disks: &[Disk], g: f64) -> Self {
        let initial = mechanical_energy(disks, g);
        // The energy a pour can release: down to every disk resting on the floor.
        let floor: f64 = disks.iter().map(|d| d.mass * g * d.radius).sum();
        Self {
            initial,
            tolerance: 0.05 * (initial - floor).abs() + 1e-12 * initial.abs(),
            g,
        }
    }

    /// Raises the bound by `work` J/m done on the disks from outside (a footing pushing).
    pub fn allow(&mut self, work: f64) {
        self.initial += work.max(0.0);
    }

    pub fn check(&self, disks: &[Disk], step: u64, sim_time: f64) -> Result<(), SimError> {
        if let Some(d) = disks
            .iter()
            .find(|d| !(d.x.is_finite() && d.z.is_finite() && d.vx.is_finite() && d.vz.is_finite()))
        {
            return Err(SimError::Unstable {
                what: format!("disk {} has a non-finite position or velocity", d.id),
                step,
                sim_time,
            });
        }
        let e = mechanical_energy(disks, self.g);
        if e > self.initial + self.tolerance {
            return Err(SimError::Unstable {
                what: format!(
                    "energy grew: kinetic + potential = {e:.4e} J/m > initial {:.4e} J/m",
                    self.initial
                ),
                step,
                sim_time,
            });
        }
        Ok(())
    }
}

/// The backend's snapshot, refused when the watch sees a blow-up (energy growth, NaN in a
/// disk or in a contact force), with the step where it appeared.
pub fn watched_snapshot(backend: &dyn Backend, watch: &Watch) -> Result<Snapshot, SimError> {
    let snap = backend.snapshot();
    watch.check(&snap.disks, backend.steps(), backend.sim_time())?;
    if !snap.is_finite() {
        return Err(SimError::Unstable {
            what: "a contact force is not finite".into(),
            step: backend.steps(),
            sim_time: backend.sim_time(),
        });
    }
    Ok(snap)
}

/// Steps `backend` until the criterion holds, or fails at the simulated-time cap.
pub fn settle(
    backend: &mut dyn Backend,
    cfg: &SceneConfig,
    observer: &mut dyn FnMut(&Progress),
) -> Result<(Snapshot, Balance), SimError> {
    let start = std::time::Instant::now();
    let watch = Watch::new(&backend.disks(), cfg.gravity.g);
    let chunk = ((cfg.settle.check_interval / backend.dt()).round() as u64).max(1);
    // The cap is on simulated time: the step may have changed since the start of the run
    // (a soft deposition, `scene::pour`).
    let left = |b: &dyn Backend| ((cfg.settle.max_sim_time - b.sim_time()) / b.dt()).ceil();
    let mut held = 0u32;
    loop {
        let n = chunk.min(left(backend).max(1.0) as u64);
        backend.step(n);
        let snap = watched_snapshot(backend, &watch)?;
        let bal = Balance::of(&snap, cfg);
        observer(&Progress {
            steps: backend.steps(),
            sim_time: backend.sim_time(),
            max_sim_time: cfg.settle.max_sim_time,
            unbalanced_force_ratio: bal.unbalanced_force_ratio,
            kinetic_energy_ratio: bal.kinetic_energy_ratio,
            net_force_ratio: bal.net_force_ratio,
            wall_time: start.elapsed().as_secs_f64(),
            footing: None,
        });
        held = if bal.holds(cfg) { held + 1 } else { 0 };
        if held >= cfg.settle.consecutive_checks {
            return Ok((snap, bal));
        }
        if left(backend) < 1.0 {
            return Err(SimError::DidNotSettle {
                sim_time: backend.sim_time(),
                steps: backend.steps(),
                unbalanced: bal.unbalanced_force_ratio,
                unbalanced_limit: cfg.settle.unbalanced_force_ratio,
                kinetic: bal.kinetic_energy_ratio,
                kinetic_limit: cfg.settle.kinetic_energy_ratio,
                net: bal.net_force_ratio,
                net_limit: cfg.settle.net_force_ratio,
            });
        }
    }
}
