//! Case 2: a rigid strip footing pushed into the settled packing until the soil's reaction
//! equals 2 a p, then held there by a servo while the packing comes to rest.
//!
//! The footing is kinematic (both backends): it moves at the velocity the servo sets after
//! every step. The servo is YADE's stress-controlled wall (`TriaxialStressController`):
//! per step it corrects the fraction `footing.servo_gain` of the load error through the
//! stiffness of the footing's contacts, `dz = gain (F_target - F) / sum k_n`, capped at
//! `footing.speed`. The contacts' stiffness bounds the packing's from above (the grains
//! behind them are springs in series), so each correction undershoots: the load creeps up on
//! the target from below instead of passing it, and a load drop (a grain giving way) is
//! answered by moving on. Before the first contact the footing approaches at full speed;
//! within 20 % of the target its top speed falls in proportion to the remaining error.
//!
//! The rest criterion is Case 1's (`settle`) plus the load within `footing.load_tolerance`
//! of its target at the same successive checks. Settlement is measured from the top of the
//! highest disk under the footing before it was placed (where the first contact happens).

use geo_core::{Footing, LoadRecord, Snapshot};

use crate::config::{FootingConfig, SceneConfig};
use crate::error::SimError;
use crate::scene::pour::{PourOutcome, deposit};
use crate::settle::{Balance, Progress, Watch, watched_snapshot};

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
    /// Target 2 a p and final load, N/m.
    pub target_load: f64,
    pub load: f64,
    /// Final settlement, m, and the first-contact height it is measured from, m.
    pub settlement: f64,
    pub surface: f64,
    /// The largest load of the history (each averaged over its record interval), N/m.
    pub peak_load: f64,
    /// Wall time of the whole scene (pour + load), s.
    pub wall_time: f64,
    pub settings: Vec<(&'static str, f64)>,
}

/// Pours, settles, loads and settles again one experiment with `seed`.
pub fn footing(
    cfg: &SceneConfig,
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
    b.add_footing(geometry, ft.friction_angle.tan());
    let mut watch = Watch::new(&b.disks(), cfg.gravity.g);
    let target = ft.target_load();
    let dt = b.dt();
    let t0 = b.sim_time();
    let first_step = b.steps();
    let check = ((cfg.settle.check_interval / dt).round() as u64).max(1);
    // A record is what a load cell filtered at 5 / check_interval reads: shorter means
    // carry the rattling of single grains (+-2 % on a 300-disk DEM packing at rest).
    let record = (check / RECORDS_PER_CHECK).max(1);
    let max_steps = (cfg.settle.max_sim_time / dt).ceil() as u64;
    let floor_limit = 2.0 * cfg.particles.max_radius();
    let mut history = Vec::new();
    let (mut v, mut held, mut peak) = (-ft.speed, 0u32, 0.0f64);
    // The load averaged over each record interval: what a load cell reads. A single step's
    // load carries the impacts of rattling grains (spikes of 15 % on the DEM), which are
    // not the servo passing its target.
    let (mut load_sum, mut load_n) = (0.0, 0u32);
    // Held means every record since the last check was within the tolerance, not only the
    // load at the check: a load swinging through the band between checks is not held.
    let mut records_ok = true;
    b.set_footing_velocity(v);
    loop {
        b.step(1);
        let k = b.steps() - first_step;
        let r = b
            .footing()
            .ok_or_else(|| SimError::Footing("the backend lost the footing".into()))?;
        // Work done by the footing on the disks this step (it moved by v dt).
        watch.allow(-r.load * v * dt);
        load_sum += r.load;
        load_n += 1;
        let settlement = surface - r.geometry.bottom;
        if settlement > ft.max_settlement() {
            return Err(SimError::FootingPunched {
                settlement,
                limit: ft.max_settlement(),
                load: r.load / target,
                target,
            });
        }
        if r.geometry.bottom < floor_limit {
            return Err(SimError::FootingOnFloor {
                bottom: r.geometry.bottom,
                load: r.load / target,
                target,
            });
        }
        v = servo_velocity(ft, target, r.load, r.stiffness, r.contacts, dt);
        b.set_footing_velocity(v);
        if k % record == 0 {
            let mean = load_sum / f64::from(load_n);
            (load_sum, load_n) = (0.0, 0);
            peak = peak.max(mean);
            records_ok &= (mean / target - 1.0).abs() < ft.load_tolerance;
            history.push(LoadRecord {
                time: b.sim_time() - t0,
                bottom: r.geometry.bottom,
                settlement,
                load: mean,
                velocity: v,
                contacts: r.contacts as u32,
            });
        }
        if k % check != 0 {
            continue;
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
            load_ratio: Some(r.load / target),
        });
        let load_ok = records_ok && (r.load / target - 1.0).abs() < ft.load_tolerance;
        records_ok = true;
        held = if load_ok && bal.holds(cfg) {
            held + 1
        } else {
            0
        };
        if held >= cfg.settle.consecutive_checks {
            return Ok(FootingOutcome {
                deposited,
                snapshot: snap,
                balance: bal,
                history,
                target_load: target,
                load: r.load,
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

/// The servo: full approach speed until a contact, then a fraction of the load error
/// through the contacts' stiffness per step, never faster than `footing.speed`.
pub fn servo_velocity(
    ft: &FootingConfig,
    target: f64,
    load: f64,
    stiffness: f64,
    contacts: usize,
    dt: f64,
) -> f64 {
    if contacts == 0 || stiffness <= 0.0 {
        return -ft.speed;
    }
    let err = target - load;
    // Within half the tolerance the footing holds still: the load of a packing at rest
    // rattles by a few per cent (grains settling under the footing), and a servo chasing
    // that noise pumps it (measured on the DEM: interval means 4 % over the target).
    if err.abs() < 0.5 * ft.load_tolerance * target {
        return 0.0;
    }
    // Within `SLOWDOWN` of the target the top speed falls with the error: grains pushed at
    // full speed carry momentum that would otherwise pass the target when the footing
    // stops (measured on the DEM: +2.8 % without it).
    let cap = ft.speed * (err.abs() / (SLOWDOWN * target)).min(1.0);
    let down = ft.servo_gain * err / stiffness / dt;
    -down.clamp(-cap, cap)
}

/// Load records per settle check.
pub const RECORDS_PER_CHECK: u64 = 5;

/// The fraction of the target load over which the servo slows down.
const SLOWDOWN: f64 = 0.2;

/// Top of the highest disk whose centre lies within a radius of the footing's span, m.
fn surface_under(s: &Snapshot, ft: &FootingConfig) -> Option<f64> {
    let (lo, hi) = (ft.x - 0.5 * ft.width, ft.x + 0.5 * ft.width);
    s.disks
        .iter()
        .filter(|p| p.x + p.radius > lo && p.x - p.radius < hi)
        .map(|p| p.z + p.radius)
        .reduce(f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> FootingConfig {
        FootingConfig {
            width: 0.045,
            pressure: 44_400.0,
            speed: 0.01,
            x: 0.0,
            friction_angle: 0.0,
            load_tolerance: 0.02,
            approach_gap: 0.2,
            max_settlement: None,
            servo_gain: 0.5,
            reference_porosity: 0.15,
        }
    }

    #[test]
    fn the_servo_approaches_then_corrects_a_fraction_of_the_error() {
        let f = cfg();
        assert_eq!(servo_velocity(&f, 100.0, 0.0, 0.0, 0, 1e-3), -0.01);
        // Half of the 10 N/m error through 1e6 N/m in 1 ms: 5e-6 m / 1e-3 s = 5 mm/s down,
        // within the cap of half the top speed (10 % error over the 20 % slow-down band).
        let v = servo_velocity(&f, 100.0, 90.0, 1e6, 3, 1e-3);
        assert!((v + 0.005).abs() < 1e-12, "{v}");
        // Nearer the target the cap rules: 2 % error, 10 % of the top speed.
        let v = servo_velocity(&f, 100.0, 98.0, 1e3, 3, 1e-3);
        assert!((v + 0.001).abs() < 1e-12, "{v}");
        // Over the target: up, and never faster than the top speed.
        assert!(servo_velocity(&f, 100.0, 110.0, 1e6, 3, 1e-3) > 0.0);
        assert_eq!(servo_velocity(&f, 100.0, 1000.0, 1e6, 3, 1e-3), 0.01);
    }
}
