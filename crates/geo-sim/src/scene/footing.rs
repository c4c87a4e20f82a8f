//! Case 2: a rigid strip footing on the settled packing, loaded by one of two protocols
//! (`footing.protocol`):
//!
//! - **dead load** (default): the footing approaches at `footing.speed`, stops at its first
//!   contact, and from there moves as a rigid body under a dead load that ramps to 2 a p
//!   over `footing.ramp_time` (scene/servo.rs); it sinks while the packing gives way and
//!   the run ends when the packing carries the load at rest. The rest criterion is Case 1's
//!   (`settle`) plus, at the same successive checks, the load within
//!   `footing.load_tolerance` of its target and the footing's mean speed since the last
//!   check within Case 1's kinetic energy limit (as if it were a disk).
//! - **push** (the study's): the footing moves down at `footing.speed` throughout and the
//!   run stops at the first reading of the reaction (`footing.trigger`: one step's, or a
//!   record interval's mean) that reaches 2 a p. The packing is measured in that state,
//!   moving as it is; its distance from rest is in the outcome. A push that travels
//!   `footing.max_settlement` past the first contact, or runs `settle.max_sim_time`,
//!   without reaching 2 a p ends with that outcome and the largest load it reached.
//!
//! Settlement is measured from the top of the highest disk under the footing before it
//! was placed; travel from the footing's height at its first contact.

use geo_core::{Checkpoint, Footing, LoadRecord, Snapshot};

use crate::backend::{self, Backend, FootingReading};
use crate::config::{FootingConfig, Protocol, SimConfig, Trigger};
use crate::error::SimError;
use crate::scene::pour::{PourOutcome, deposit};
use crate::scene::servo::Servo;
use crate::settle::{Balance, FootingProgress, Progress, PushProgress, Watch, watched_snapshot};

/// Height of the footing's rectangle, in mean diameters: tall enough that the disks it
/// pushes aside meet its sides, not its top.
pub const HEIGHT_DIAMETERS: f64 = 3.0;

/// Load records per settle check.
pub const RECORDS_PER_CHECK: u64 = 5;

/// How a loading ended (the `footing_outcome` column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FootingEnd {
    /// Dead load: the packing carries 2 a p at rest.
    Held,
    /// Push: a reading of the reaction reached 2 a p.
    Triggered,
    /// Push: `footing.max_settlement` of travel without reaching 2 a p.
    TravelLimit,
    /// Push: `settle.max_sim_time` without reaching 2 a p.
    TimeLimit,
}

impl FootingEnd {
    pub fn name(self) -> &'static str {
        match self {
            FootingEnd::Held => "held",
            FootingEnd::Triggered => "triggered",
            FootingEnd::TravelLimit => "travel_limit",
            FootingEnd::TimeLimit => "time_limit",
        }
    }

    /// The outcome of a `footing_outcome` value, if it is one.
    pub fn named(name: &str) -> Option<Self> {
        [
            Self::Held,
            Self::Triggered,
            Self::TravelLimit,
            Self::TimeLimit,
        ]
        .into_iter()
        .find(|e| e.name() == name)
    }

    /// The load reached its target (at rest, or at the trigger).
    pub fn reached(self) -> bool {
        matches!(self, FootingEnd::Held | FootingEnd::Triggered)
    }
}

/// A deposited packing ready for a footing: its backend, its settled state and the
/// checkpoint a later run can load it from (`restore_bed`).
pub struct Bed {
    pub backend: Box<dyn Backend>,
    pub deposited: PourOutcome,
    pub checkpoint: Checkpoint,
}

/// A loaded packing and how it got there.
#[derive(Debug, Clone)]
pub struct FootingOutcome {
    /// The settled packing before the footing (K0 after deposition is measured on it) and
    /// its checkpoint.
    pub deposited: PourOutcome,
    pub bed: Checkpoint,
    /// The loaded packing as the loading ended: its footing contacts have j = -4.
    pub snapshot: Snapshot,
    pub balance: Balance,
    pub history: Vec<LoadRecord>,
    pub protocol: Protocol,
    pub end: FootingEnd,
    /// Target 2 a p and final load, N/m: the reaction the snapshot's footing contacts
    /// carry (the output's stresses see this load).
    pub target_load: f64,
    pub load: f64,
    /// The reading that ended a push (one step's load or a record's mean, N/m); NaN for
    /// the dead load and for a push that did not trigger.
    pub trigger_load: f64,
    /// Final settlement, m, and the first-contact height it is measured from, m.
    pub settlement: f64,
    pub surface: f64,
    /// The footing's descent since its first contact, m, and its final velocity, m/s.
    pub travel: f64,
    pub velocity: f64,
    /// The largest reading on the way, N/m (dead load and `record`: record means; `step`:
    /// single steps), and the travel at which it came, m.
    pub peak_load: f64,
    pub peak_travel: f64,
    /// Wall time of the whole scene (pour, if this run poured, and load), s.
    pub wall_time: f64,
    pub settings: crate::backend::Settings,
}

/// The state a failed run (a pour that did not settle, or a loading) ended in, for
/// inspection: not a packing at rest.
#[derive(Debug, Clone)]
pub struct LastState {
    pub snapshot: Snapshot,
    pub history: Vec<LoadRecord>,
}

impl LastState {
    /// The state `b` is in, with the loading's `history` so far (empty before a footing).
    pub fn of(b: &dyn Backend, history: &[LoadRecord]) -> Self {
        Self {
            snapshot: b.snapshot(),
            history: history.to_vec(),
        }
    }
}

/// `result` as it is; an error leaves the state `b` ended in (no loading history) in `last`.
pub fn keeping_last<T>(
    result: Result<T, SimError>,
    b: &dyn Backend,
    last: &mut Option<LastState>,
) -> Result<T, SimError> {
    if result.is_err() {
        *last = Some(LastState::of(b, &[]));
    }
    result
}

/// Pours, settles and loads one experiment with `seed`.
pub fn footing(
    cfg: &SimConfig,
    seed: u64,
    observer: &mut dyn FnMut(&Progress),
) -> Result<FootingOutcome, SimError> {
    let start = std::time::Instant::now();
    let bed = deposit_bed(cfg, seed, observer, &mut None)?;
    load(cfg, bed, start, observer, &mut None)
}

/// Pours and settles one experiment with `seed` and takes its checkpoint; a pour that does
/// not settle leaves its last state in `last`.
pub fn deposit_bed(
    cfg: &SimConfig,
    seed: u64,
    observer: &mut dyn FnMut(&Progress),
    last: &mut Option<LastState>,
) -> Result<Bed, SimError> {
    let (mut backend, deposited) = deposit(cfg, seed, observer, last)?;
    // Always, so that a run from a saved bed and a run that poured its own continue alike
    // (the DEM rebuilds its list here: `Backend::checkpoint`).
    let checkpoint = backend.checkpoint();
    Ok(Bed {
        backend,
        deposited,
        checkpoint,
    })
}

/// A bed from a checkpoint of a deposited packing (`--from`): the packing as it was
/// saved, on the scene's backend. A checkpoint without contact state (rapier's) settles
/// again first: its solver starts without the impulses that held the packing, and the
/// first step shakes it (kinetic energy ratio 5e-6 to 3e-4 on a 300-disk bed, back to rest
/// within 200 steps). The DEM's continues exactly as saved. A bed that does not settle again
/// leaves its last state in `last`.
pub fn restore_bed(
    cfg: &SimConfig,
    checkpoint: Checkpoint,
    observer: &mut dyn FnMut(&Progress),
    last: &mut Option<LastState>,
) -> Result<Bed, SimError> {
    let start = std::time::Instant::now();
    let mut backend = backend::restore(cfg, &checkpoint)?;
    let exact = !(checkpoint.springs.is_empty() && checkpoint.walls.is_empty());
    let (snapshot, balance) = if exact {
        let s = backend.snapshot();
        let b = Balance::of(&s, cfg);
        (s, b)
    } else {
        let settled = crate::settle::settle(backend.as_mut(), cfg, observer);
        keeping_last(settled, backend.as_ref(), last)?
    };
    let checkpoint = if exact {
        checkpoint
    } else {
        backend.checkpoint()
    };
    let deposited = PourOutcome {
        balance,
        snapshot,
        wall_time: start.elapsed().as_secs_f64(),
        settings: backend.settings(),
    };
    Ok(Bed {
        backend,
        deposited,
        checkpoint,
    })
}

/// The footing's drive: the dead-load servo's velocity, or the push's constant one.
enum Drive {
    Servo(Servo),
    Push(f64),
}

impl Drive {
    fn step(&mut self, load: f64, contacts: usize, dt: f64) -> f64 {
        match self {
            Drive::Servo(s) => s.step(load, contacts, dt),
            Drive::Push(v) => *v,
        }
    }
}

/// Why a push stopped inside a check interval.
enum Stop {
    Failed(SimError),
    Ended(FootingEnd),
}

/// Loads `bed` with the scene's footing and protocol; `start` is when the scene began (its
/// wall time runs from there). A loading that fails leaves its last state in `last`.
pub fn load(
    cfg: &SimConfig,
    bed: Bed,
    start: std::time::Instant,
    observer: &mut dyn FnMut(&Progress),
    last: &mut Option<LastState>,
) -> Result<FootingOutcome, SimError> {
    let ft = cfg
        .footing
        .as_ref()
        .ok_or_else(|| SimError::Footing("the scene has no [footing] group".into()))?;
    let Bed {
        backend: mut b,
        deposited,
        checkpoint,
    } = bed;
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
    let push = ft.protocol == Protocol::Push;
    let step_trigger = push && ft.trigger == Trigger::Step;
    let mut drive = if push {
        Drive::Push(-ft.speed)
    } else {
        Drive::Servo(Servo::new(ft, mass))
    };
    let mut history = Vec::new();
    let mut v = -ft.speed;
    let mut held = 0u32;
    let (mut peak, mut peak_travel) = (0.0f64, 0.0f64);
    let mut trigger_load = f64::NAN;
    let mut first_contact: Option<f64> = None;
    // The load averaged over each record interval: what a load cell reads. A single step's
    // load carries the impacts of rattling grains (spikes of 15 % on the DEM), which are
    // not the servo passing its target.
    let (mut load_sum, mut load_n, mut mean) = (0.0, 0u32, 0.0);
    // Held means every record since the last check was within the tolerance, not only the
    // load at the check: a load swinging through the band between checks is not held. The
    // largest relative error among them says by how much it was not.
    let mut worst = 0.0f64;
    // Settlement at the previous check: the footing is at rest when its mean speed over a
    // check has the kinetic energy per m g D a disk may have (its velocity at a single step
    // rattles with the grains under a dead load: 1e-3 m/s on rapier's soft contacts).
    let mut last_settlement = f64::NAN;
    b.set_footing_velocity(v);
    let lost = || SimError::Footing("the backend lost the footing".into());
    let loading = std::time::Instant::now();
    let mut k = 0u64;
    let (end, snap, balance, settlement, travel) = loop {
        // Up to the next check, the drive after every step (in one parallel region on the
        // DEM); a punch-through, the floor, the trigger or the travel limit stops it.
        let (mut stop, mut reading) = (None, None);
        let to_check = check - k % check;
        let mut each = |r: &FootingReading, time: f64| {
            k += 1;
            // Work done by the footing on the disks this step (it moved by v dt).
            watch.allow(-r.load * v * dt);
            load_sum += r.load;
            load_n += 1;
            let settlement = surface - r.geometry.bottom;
            if first_contact.is_none() && r.contacts > 0 {
                first_contact = Some(r.geometry.bottom);
            }
            let travel = first_contact.map_or(0.0, |b0| b0 - r.geometry.bottom);
            reading = Some((*r, settlement, travel));
            let mut record_now = |time: f64| {
                mean = load_sum / f64::from(load_n);
                (load_sum, load_n) = (0.0, 0);
                worst = worst.max((mean / target - 1.0).abs());
                history.push(LoadRecord {
                    time: time - t0,
                    bottom: r.geometry.bottom,
                    settlement,
                    load: mean,
                    velocity: v,
                    contacts: r.contacts as u32,
                });
            };
            if step_trigger && r.load > peak {
                (peak, peak_travel) = (r.load, travel);
            }
            if step_trigger && r.load >= target {
                trigger_load = r.load;
                record_now(time);
                stop = Some(Stop::Ended(FootingEnd::Triggered));
                return None;
            }
            if k.is_multiple_of(record) {
                record_now(time);
                if !step_trigger && mean > peak {
                    (peak, peak_travel) = (mean, travel);
                }
                if push && mean >= target {
                    trigger_load = mean;
                    stop = Some(Stop::Ended(FootingEnd::Triggered));
                    return None;
                }
            }
            if push && travel > ft.max_settlement() {
                stop = Some(Stop::Ended(FootingEnd::TravelLimit));
                return None;
            }
            if !push && settlement > ft.max_settlement() {
                stop = Some(Stop::Failed(SimError::FootingPunched {
                    settlement,
                    limit: ft.max_settlement(),
                    load: r.load / target,
                    target,
                }));
                return None;
            }
            if r.geometry.bottom < floor_limit {
                stop = Some(Stop::Failed(SimError::FootingOnFloor {
                    bottom: r.geometry.bottom,
                    load: r.load / target,
                    target,
                }));
                return None;
            }
            v = drive.step(r.load, r.contacts, dt);
            Some(v)
        };
        b.step_servo(to_check, &mut each);
        let (r, settlement, travel) = reading.ok_or_else(lost)?;
        let end = match stop {
            Some(Stop::Failed(e)) => {
                *last = Some(LastState::of(b.as_ref(), &history));
                return Err(e);
            }
            Some(Stop::Ended(end)) => Some(end),
            None if push && k >= max_steps => Some(FootingEnd::TimeLimit),
            None => None,
        };
        if end.is_none() && !k.is_multiple_of(check) {
            // Stopped between checks without a reason: the footing went missing.
            return Err(lost());
        }
        let snap = match watched_snapshot(b.as_ref(), &watch) {
            Ok(s) => s,
            Err(e) => {
                *last = Some(LastState::of(b.as_ref(), &history));
                return Err(e);
            }
        };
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
                push: push.then(|| PushProgress {
                    // Before the first contact (travel 0, settlement below zero) the
                    // footing still has its gap to close.
                    travel_left: (ft.max_settlement()
                        - if travel > 0.0 {
                            travel
                        } else {
                            settlement.min(0.0)
                        })
                    .max(0.0),
                    speed: ft.speed,
                }),
            }),
        });
        if let Some(end) = end {
            break (end, snap, bal, settlement, travel);
        }
        if let Err(e) = crate::settle::wall_clock(cfg, "the footing's loading", loading, b.as_ref())
        {
            *last = Some(LastState::of(b.as_ref(), &history));
            return Err(e);
        }
        if push {
            continue;
        }
        let load_err = (r.load / target - 1.0).abs();
        let load_ok = worst < ft.load_tolerance && load_err < ft.load_tolerance;
        let speed = (settlement - last_settlement) / cfg.settle.check_interval;
        last_settlement = settlement;
        let footing_ke = 0.5 * speed * speed / (cfg.gravity.g * d);
        let still = footing_ke < cfg.settle.kinetic_energy_ratio;
        held = if load_ok && still && bal.holds(cfg) {
            held + 1
        } else {
            0
        };
        if held >= cfg.settle.consecutive_checks {
            crate::settle::sanity(&snap, cfg, r.load)?;
            break (FootingEnd::Held, snap, bal, settlement, travel);
        }
        if k >= max_steps {
            let failing =
                failing_criteria(cfg, ft, (worst, load_err), (speed, footing_ke), &bal, held);
            *last = Some(LastState::of(b.as_ref(), &history));
            return Err(SimError::FootingNotHeld {
                sim_time: b.sim_time() - t0,
                failing,
                load: mean,
                target,
            });
        }
        worst = 0.0;
    };
    Ok(FootingOutcome {
        deposited,
        bed: checkpoint,
        load: snap.footing_reaction(),
        snapshot: snap,
        balance,
        history,
        protocol: ft.protocol,
        end,
        target_load: target,
        trigger_load,
        settlement,
        surface,
        travel,
        velocity: v,
        peak_load: peak,
        peak_travel,
        wall_time: start.elapsed().as_secs_f64(),
        settings: b.settings(),
    })
}

/// The criteria of a dead load's rest that failed at the last check, each with its value
/// and the limit it is held to (the fields to change are named).
fn failing_criteria(
    cfg: &SimConfig,
    ft: &FootingConfig,
    (record_err, step_err): (f64, f64),
    (speed, footing_ke): (f64, f64),
    bal: &Balance,
    held: u32,
) -> String {
    let s = &cfg.settle;
    let mut out = Vec::new();
    for (what, err) in [
        ("a record-mean load since the check before", record_err),
        ("the load at the check", step_err),
    ] {
        if err >= ft.load_tolerance || !err.is_finite() {
            out.push(format!(
                "{what} was {:.1} % off 2ap (footing.load_tolerance = {} %)",
                100.0 * err,
                100.0 * ft.load_tolerance
            ));
        }
    }
    if footing_ke >= s.kinetic_energy_ratio || !footing_ke.is_finite() {
        out.push(format!(
            "the footing still moved at {speed:.3e} m/s (kinetic energy ratio {footing_ke:.3e}, \
             settle.kinetic_energy_ratio = {:.3e})",
            s.kinetic_energy_ratio
        ));
    }
    for (name, field, value, limit) in [
        (
            "unbalanced force ratio",
            "settle.unbalanced_force_ratio",
            bal.unbalanced_force_ratio,
            s.unbalanced_force_ratio,
        ),
        (
            "kinetic energy ratio",
            "settle.kinetic_energy_ratio",
            bal.kinetic_energy_ratio,
            s.kinetic_energy_ratio,
        ),
        (
            "net force ratio",
            "settle.net_force_ratio",
            bal.net_force_ratio,
            s.net_force_ratio,
        ),
    ] {
        if value >= limit || !value.is_finite() {
            out.push(format!(
                "the packing's {name} was {value:.3e} ({field} = {limit:.3e})"
            ));
        }
    }
    if out.is_empty() {
        out.push(format!(
            "every criterion held, at only {held} of settle.consecutive_checks = {} successive \
             checks",
            s.consecutive_checks
        ));
    }
    out.join("; ")
}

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

    fn scene() -> SimConfig {
        let text = "[particles]\ncount = 100\ndiameter = 0.01\ndensity = 2600.0\n\
                    youngs_modulus = 1e10\nfriction_angle = 0.0\n[domain]\nwidth = 0.2\n\
                    [footing]\nwidth = 0.04\npressure = 5000.0\n";
        SimConfig::from_toml_str(text, "test", &[]).expect("valid scene")
    }

    /// A dead load not held names the criterion that failed, with its value and the field
    /// that sets its limit, and not those that held.
    #[test]
    fn a_load_not_held_names_the_failing_criterion() {
        let cfg = scene();
        let ft = cfg.footing.as_ref().expect("footing");
        let bal = Balance {
            unbalanced_force_ratio: 1e-3,
            kinetic_energy_ratio: 1e-7,
            net_force_ratio: 4.2e-2,
        };
        let m = failing_criteria(&cfg, ft, (0.001, 0.003), (0.0, 0.0), &bal, 0);
        assert!(
            m.contains("net force ratio was 4.200e-2") && m.contains("settle.net_force_ratio"),
            "{m}"
        );
        assert!(!m.contains("unbalanced") && !m.contains("% off"), "{m}");
        let m = failing_criteria(&cfg, ft, (0.05, 0.003), (2e-3, 1.0), &bal, 0);
        assert!(
            m.contains("a record-mean load") && m.contains("5.0 % off"),
            "{m}"
        );
        assert!(m.contains("footing still moved at 2.000e-3 m/s"), "{m}");
        let calm = Balance {
            net_force_ratio: 1e-4,
            ..bal
        };
        let m = failing_criteria(&cfg, ft, (0.001, 0.001), (0.0, 0.0), &calm, 2);
        assert!(
            m.contains("at only 2 of settle.consecutive_checks = 3"),
            "{m}"
        );
    }
}
