//! Case 2: a rigid strip footing lowered onto the settled packing and loaded to 2 a p, then
//! held under that load while the packing comes to rest.
//!
//! The footing is kinematic (both backends): it moves at the velocity the servo
//! (scene/servo.rs) sets after every step. It approaches at `footing.speed`, stops at its
//! first contact, and from there moves as a rigid body under a dead load that ramps to 2 a p
//! over `footing.ramp_time`: it sinks while the packing gives way and stops when the
//! packing carries the load.
//!
//! The rest criterion is Case 1's (`settle`) plus, at the same successive checks, the load
//! within `footing.load_tolerance` of its target and the footing's mean speed since the last
//! check within Case 1's kinetic energy limit (as if it were a disk). Settlement is measured
//! from the top of the highest disk under the footing before it was placed (where the first
//! contact happens).

use geo_core::{Footing, LoadRecord, Snapshot};

use crate::backend::FootingReading;
use crate::config::{FootingConfig, SimConfig};
use crate::error::SimError;
use crate::scene::pour::{PourOutcome, deposit};
use crate::scene::servo::Servo;
use crate::settle::{Balance, FootingProgress, Progress, Watch, watched_snapshot};

/// Height of the footing's rectangle, in mean diameters: tall enough that the disks it
/// pushes aside meet its sides, not its top.
const HEIGHT_DIAMETERS: f64 = 3.0;

/// A loaded packing at rest and how it got there.
#[derive(Debug, Clone)]
pub struct FootingOutcome {
    /// The settled packing before the footing (K0 after deposition is measured on it).
    pub deposited: PourOutcome,
    /// The loaded packing at rest: its footing contacts have j = -4.
    pub snapshot: Snapshot,
    pub balance: Balance,
    pub history: Vec<LoadRecord>,
    /// Target 2 a p and final load, N/m: the reaction the snapshot's footing contacts
    /// carry (the output's stresses see this load).
    pub target_load: f64,
    pub load: f64,
    /// Final settlement, m, and the first-contact height it is measured from, m.
    pub settlement: f64,
    pub surface: f64,
    /// The largest load of the history (each averaged over its record interval), N/m.
    pub peak_load: f64,
    /// Wall time of the whole scene (pour + load), s.
    pub wall_time: f64,
    pub settings: crate::backend::Settings,
}

/// Pours, settles, loads and settles again one experiment with `seed`.
pub fn footing(
    cfg: &SimConfig,
    seed: u64,
    observer: &mut dyn FnMut(&Progress),
) -> Result<FootingOutcome, SimError> {
    let start = std::time::Instant::now();
    let ft = cfg
        .footing
        .as_ref()
        .ok_or_else(|| SimError::Footing("the scene has no [footing] group".into()))?;
    let (mut b, deposited) = deposit(cfg, seed, observer)?;
    let d = cfg.particles.diameter;
    let surface = surface_under(&deposited.snapshot, ft).ok_or_else(|| {
        SimError::Footing(format!(
            "no disk under the footing (x = {} m, width {} m)",
            ft.x, ft.width
        ))
    })?;
    let geometry = Footing {
        x: ft.x,
        half_width: 0.5 * ft.width,
        bottom: surface + ft.approach_gap * d,
        height: HEIGHT_DIAMETERS * d,
    };
    // The footing's mass: its rectangle at the grains' density (a block of the same
    // material; it sets how fast the footing follows the packing, not the load).
    let mass = cfg.particles.density * geometry.height * 2.0 * geometry.half_width;
    b.add_footing(geometry, ft.friction_angle.tan());
    let mut watch = Watch::new(&b.disks(), cfg.gravity.g);
    let target = ft.target_load();
    let dt = b.dt();
    let t0 = b.sim_time();
    let check = ((cfg.settle.check_interval / dt).round() as u64).max(1);
    // A record is what a load cell filtered at 5 / check_interval reads: shorter means
    // carry the rattling of single grains (+-2 % on a 300-disk DEM packing at rest).
    let record = (check / RECORDS_PER_CHECK).max(1);
    let max_steps = (cfg.settle.max_sim_time / dt).ceil() as u64;
    let floor_limit = 2.0 * cfg.particles.max_radius();
    let mut history = Vec::new();
    let mut servo = Servo::new(ft, mass);
    let (mut v, mut held, mut peak) = (servo.velocity(), 0u32, 0.0f64);
    // The load averaged over each record interval: what a load cell reads. A single step's
    // load carries the impacts of rattling grains (spikes of 15 % on the DEM), which are
    // not the servo passing its target.
    let (mut load_sum, mut load_n, mut mean) = (0.0, 0u32, 0.0);
    // Held means every record since the last check was within the tolerance, not only the
    // load at the check: a load swinging through the band between checks is not held.
    let mut records_ok = true;
    // Settlement at the previous check: the footing is at rest when its mean speed over a
    // check has the kinetic energy per m g D a disk may have (its velocity at a single step
    // rattles with the grains under a dead load: 1e-3 m/s on rapier's soft contacts).
    let mut last_settlement = f64::NAN;
    b.set_footing_velocity(v);
    let lost = || SimError::Footing("the backend lost the footing".into());
    let mut k = 0u64;
    loop {
        // Up to the next check, the servo after every step (in one parallel region on the
        // DEM); a punch-through or the floor stops it.
        let (mut failed, mut last) = (None, None);
        let to_check = check - k % check;
        let mut each = |r: &FootingReading, time: f64| {
            k += 1;
            // Work done by the footing on the disks this step (it moved by v dt).
            watch.allow(-r.load * v * dt);
            load_sum += r.load;
            load_n += 1;
            let settlement = surface - r.geometry.bottom;
            if settlement > ft.max_settlement() {
                failed = Some(SimError::FootingPunched {
                    settlement,
                    limit: ft.max_settlement(),
                    load: r.load / target,
                    target,
                });
                return None;
            }
            if r.geometry.bottom < floor_limit {
                failed = Some(SimError::FootingOnFloor {
                    bottom: r.geometry.bottom,
                    load: r.load / target,
                    target,
                });
                return None;
            }
            v = servo.step(r.load, r.contacts, dt);
            if k.is_multiple_of(record) {
                mean = load_sum / f64::from(load_n);
                (load_sum, load_n) = (0.0, 0);
                peak = peak.max(mean);
                records_ok &= (mean / target - 1.0).abs() < ft.load_tolerance;
                history.push(LoadRecord {
                    time: time - t0,
                    bottom: r.geometry.bottom,
                    settlement,
                    load: mean,
                    velocity: v,
                    contacts: r.contacts as u32,
                });
            }
            last = Some((*r, settlement));
            Some(v)
        };
        b.step_servo(to_check, &mut each);
        if let Some(e) = failed {
            return Err(e);
        }
        let (r, settlement) = last.ok_or_else(lost)?;
        if !k.is_multiple_of(check) {
            // Stopped between checks without a failure: the footing went missing.
            return Err(lost());
        }
        let snap = watched_snapshot(b.as_ref(), &watch)?;
        let bal = Balance::of(&snap, cfg);
        observer(&Progress {
            steps: b.steps(),
            sim_time: b.sim_time() - t0,
            max_sim_time: cfg.settle.max_sim_time,
            unbalanced_force_ratio: bal.unbalanced_force_ratio,
            kinetic_energy_ratio: bal.kinetic_energy_ratio,
            net_force_ratio: bal.net_force_ratio,
            wall_time: start.elapsed().as_secs_f64(),
            footing: Some(FootingProgress {
                load_ratio: mean / target,
                settlement,
            }),
        });
        let load_ok = records_ok && (r.load / target - 1.0).abs() < ft.load_tolerance;
        records_ok = true;
        let speed = (settlement - last_settlement) / cfg.settle.check_interval;
        last_settlement = settlement;
        let still = 0.5 * speed * speed / (cfg.gravity.g * d) < cfg.settle.kinetic_energy_ratio;
        held = if load_ok && still && bal.holds(cfg) {
            held + 1
        } else {
            0
        };
        if held >= cfg.settle.consecutive_checks {
            return Ok(FootingOutcome {
                deposited,
                load: snap.footing_reaction(),
                snapshot: snap,
                balance: bal,
                history,
                target_load: target,
                settlement,
                surface,
                peak_load: peak,
                wall_time: start.elapsed().as_secs_f64(),
                settings: b.settings(),
            });
        }
        if k >= max_steps {
            return Err(SimError::FootingNotHeld {
                sim_time: b.sim_time() - t0,
                load: r.load,
                target,
                tolerance: ft.load_tolerance,
                unbalanced: bal.unbalanced_force_ratio,
                unbalanced_limit: cfg.settle.unbalanced_force_ratio,
            });
        }
    }
}

/// Load records per settle check.
pub const RECORDS_PER_CHECK: u64 = 5;

/// Top of the highest disk whose centre lies within a radius of the footing's span, m.
fn surface_under(s: &Snapshot, ft: &FootingConfig) -> Option<f64> {
    let (lo, hi) = (ft.x - 0.5 * ft.width, ft.x + 0.5 * ft.width);
    s.disks
        .iter()
        .filter(|p| p.x + p.radius > lo && p.x - p.radius < hi)
        .map(|p| p.z + p.radius)
        .reduce(f64::max)
}
