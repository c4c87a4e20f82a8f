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
use crate::config::SimConfig;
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
    /// A push's distance to its end and its speed: what its time left depends on (the rest
    /// criterion does not end a push).
    pub push: Option<PushProgress>,
}

/// How far a push has to go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushProgress {
    /// Travel left to `footing.max_settlement` (with the approach still to come before the
    /// first contact), m.
    pub travel_left: f64,
    /// Push speed, m/s.
    pub speed: f64,
}

/// The state of the criterion at one check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balance {
    pub unbalanced_force_ratio: f64,
    pub kinetic_energy_ratio: f64,
    pub net_force_ratio: f64,
}

impl Balance {
    pub fn of(s: &Snapshot, cfg: &SimConfig) -> Self {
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

    pub fn holds(&self, cfg: &SimConfig) -> bool {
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

/// Whether a state at rest is physically sane, else the quantity that is not: the floor
/// carries the weight plus `footing_load` (N/m) to within `settle.floor_tolerance`, no
/// contact overlaps by more than `settle.max_overlap` D, and the bulk porosity (the box's
/// area up to the top of the highest disk less the disks' area, over it) lies in (0, 1).
/// A soft contact law or a step too coarse for g can meet every rest criterion with grains
/// sunk into each other (E = 1e3 Pa: overlaps of 1.35 D, porosity -1.5): not a packing.
pub fn sanity(s: &Snapshot, cfg: &SimConfig, footing_load: f64) -> Result<(), SimError> {
    let st = &cfg.settle;
    let d = cfg.particles.diameter;
    let bad = |quantity: &str, value: f64, allowed: String, hint: &str| SimError::Unphysical {
        quantity: quantity.into(),
        value,
        allowed,
        hint: hint.into(),
    };
    let carried = s.weight() + footing_load;
    if carried > 0.0 {
        let r = s.floor_reaction() / carried;
        if r.is_nan() || (r - 1.0).abs() > st.floor_tolerance {
            return Err(bad(
                "floor reaction / (weight + footing load)",
                r,
                format!("1 +- settle.floor_tolerance = {}", st.floor_tolerance),
                "the packing is not at rest on the floor (tighten the settle limits, or \
                 raise settle.max_sim_time)",
            ));
        }
    }
    let deepest = s.contacts.iter().map(|c| c.overlap).fold(0.0, f64::max) / d;
    if deepest.is_nan() || deepest > st.max_overlap {
        return Err(bad(
            "largest overlap / D",
            deepest,
            format!("at most settle.max_overlap = {}", st.max_overlap),
            "the grains sink into each other: raise particles.youngs_modulus, or lower \
             backend.dt or gravity.g",
        ));
    }
    let top = s.disks.iter().map(|k| k.z + k.radius).fold(0.0, f64::max);
    if top > 0.0 {
        let solid: f64 = s
            .disks
            .iter()
            .map(|k| std::f64::consts::PI * k.radius * k.radius)
            .sum();
        let porosity = 1.0 - solid / (s.domain.width * top);
        if !(porosity > 0.0 && porosity < 1.0) {
            return Err(bad(
                "bulk porosity",
                porosity,
                "0 < porosity < 1".into(),
                "the disks overlap more than they fill: raise particles.youngs_modulus",
            ));
        }
    }
    Ok(())
}

/// Fails once a stage that began at `start` has run past `settle.max_wall_time`.
pub fn wall_clock(
    cfg: &SimConfig,
    stage: &'static str,
    start: std::time::Instant,
    backend: &dyn Backend,
) -> Result<(), SimError> {
    let wall = start.elapsed().as_secs_f64();
    if wall > cfg.settle.max_wall_time {
        return Err(SimError::WallTime {
            stage,
            wall,
            limit: cfg.settle.max_wall_time,
            sim_time: backend.sim_time(),
            steps: backend.steps(),
        });
    }
    Ok(())
}

/// Steps `backend` until the criterion holds, or fails at the simulated-time cap; a state
/// at rest must then pass [`sanity`].
pub fn settle(
    backend: &mut dyn Backend,
    cfg: &SimConfig,
    observer: &mut dyn FnMut(&Progress),
) -> Result<(Snapshot, Balance), SimError> {
    let (snap, bal) = settle_to_rest(backend, cfg, observer)?;
    let load = backend.footing().map_or(0.0, |f| f.load);
    sanity(&snap, cfg, load)?;
    Ok((snap, bal))
}

/// [`settle`] without the sanity check: for a stage that is not the scene's own grains (a
/// soft deposition, whose overlaps are those of a softer law).
pub(crate) fn settle_to_rest(
    backend: &mut dyn Backend,
    cfg: &SimConfig,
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
        wall_clock(cfg, "the settle", start, backend)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::{BackendSettings, FootingReading, Settings};
    use geo_core::{Boundary, Contact, Domain, Footing, Partner, SnapshotMeta};

    const G: f64 = 9.81;

    fn cfg() -> SimConfig {
        let text = "[particles]\ncount = 1\ndiameter = 0.01\ndensity = 2600\n\
                    youngs_modulus = 1e10\n[domain]\nwidth = 0.1\n\
                    [settle]\ncheck_interval = 0.01\nmax_sim_time = 0.1\n";
        SimConfig::from_toml_str(text, "t", &[]).unwrap()
    }

    /// One disk of the scene's mean size on the floor, moving at `v` m/s, with the floor
    /// pushing up by `support` times its weight.
    fn one_disk(v: f64, support: f64) -> Snapshot {
        let c = cfg();
        let (r, m) = (0.005, c.particles.mean_mass());
        Snapshot {
            disks: vec![Disk {
                id: 0,
                x: 0.0,
                z: r,
                radius: r,
                mass: m,
                vx: v,
                vz: 0.0,
                omega: 0.0,
            }],
            contacts: vec![Contact {
                i: 0,
                j: Partner::Boundary(Boundary::Floor),
                px: 0.0,
                pz: 0.0,
                nx: 0.0,
                nz: -1.0,
                fn_: support * m * G,
                ft: 0.0,
                overlap: 0.0,
            }],
            domain: Domain { width: 0.1 },
            footing: None,
            gravity: G,
            meta: SnapshotMeta {
                backend: "mock".into(),
                seed: 0,
                steps: 0,
                sim_time: 0.0,
            },
        }
    }

    /// Each guard alone refuses a state at rest, naming its quantity: the floor carrying
    /// 0.9 of the weight, an overlap of 0.1 D, disks sunk into each other (porosity < 0).
    #[test]
    fn the_sanity_guards_refuse_an_unphysical_rest() {
        let c = cfg();
        assert_eq!(sanity(&one_disk(0.0, 1.0), &c, 0.0), Ok(()));
        let msg = |s: &Snapshot, load: f64| sanity(s, &c, load).unwrap_err().to_string();
        let m = msg(&one_disk(0.0, 0.9), 0.0);
        assert!(
            m.contains("floor reaction") && m.contains("9.0000e-1"),
            "{m}"
        );
        // Under a footing load of half the weight the floor must carry 1.5 W.
        let w = one_disk(0.0, 1.0).weight();
        let m = msg(&one_disk(0.0, 1.0), 0.5 * w);
        assert!(m.contains("floor reaction"), "{m}");
        assert_eq!(sanity(&one_disk(0.0, 1.5), &c, 0.5 * w), Ok(()));
        let mut deep = one_disk(0.0, 1.0);
        deep.contacts[0].overlap = 0.1 * c.particles.diameter;
        let m = msg(&deep, 0.0);
        assert!(m.contains("largest overlap / D = 1.0000e-1"), "{m}");
        let mut sunk = one_disk(0.0, 1.0);
        sunk.domain.width = 0.005;
        let m = msg(&sunk, 0.0);
        assert!(m.contains("bulk porosity"), "{m}");
    }

    #[test]
    fn a_disk_at_rest_on_the_floor_meets_every_limit() {
        let b = Balance::of(&one_disk(0.0, 1.0), &cfg());
        assert!(
            b.unbalanced_force_ratio < 1e-12 && b.net_force_ratio < 1e-12,
            "{b:?}"
        );
        assert_eq!(b.kinetic_energy_ratio, 0.0);
        assert!(b.holds(&cfg()));
    }

    #[test]
    fn each_limit_alone_can_refuse_rest() {
        // Half the weight carried: the net force ratio is 1/2.
        let b = Balance::of(&one_disk(0.0, 0.5), &cfg());
        assert!((b.net_force_ratio - 0.5).abs() < 1e-12, "{b:?}");
        assert!(!b.holds(&cfg()));
        // At rest in force but moving: kinetic energy over m g D = v^2 / (2 g D).
        let v = 0.05;
        let b = Balance::of(&one_disk(v, 1.0), &cfg());
        let want = 0.5 * v * v / (G * 0.01);
        assert!((b.kinetic_energy_ratio / want - 1.0).abs() < 1e-12, "{b:?}");
        assert!(!b.holds(&cfg()));
    }

    #[test]
    fn the_watch_sees_nan_and_energy_growth_but_allows_work() {
        let s = one_disk(0.0, 1.0);
        let mut w = Watch::new(&s.disks, G);
        assert!(w.check(&s.disks, 1, 0.0).is_ok());
        let mut nan = s.disks.clone();
        nan[0].vz = f64::NAN;
        assert!(
            w.check(&nan, 7, 0.1)
                .unwrap_err()
                .to_string()
                .contains("non-finite")
        );
        let mut fast = s.disks.clone();
        fast[0].vx = 1.0;
        assert!(w.check(&fast, 7, 0.1).is_err());
        w.allow(1.0);
        assert!(w.check(&fast, 7, 0.1).is_ok());
    }

    /// A backend that replays a script: the disk's speed after each step.
    struct Scripted {
        speed: Box<dyn Fn(u64) -> f64 + Send>,
        steps: u64,
    }

    impl Backend for Scripted {
        fn name(&self) -> &'static str {
            "mock"
        }
        fn dt(&self) -> f64 {
            0.001
        }
        fn step(&mut self, n: u64) {
            self.steps += n;
        }
        fn steps(&self) -> u64 {
            self.steps
        }
        fn sim_time(&self) -> f64 {
            self.steps as f64 * self.dt()
        }
        fn disks(&self) -> Vec<Disk> {
            self.snapshot().disks
        }
        fn snapshot(&self) -> Snapshot {
            // Starts fast and slows down, never gaining energy.
            let mut s = one_disk((self.speed)(self.steps), 1.0);
            s.meta.steps = self.steps;
            s
        }
        fn settings(&self) -> Settings {
            Settings {
                dt: self.dt(),
                kn_physical: 0.0,
                kn_used: 0.0,
                damping_ratio: 0.0,
                detail: BackendSettings::Rapier {
                    iterations: 1,
                    natural_frequency: 0.0,
                    stiffness_ratio: 0.0,
                    stiffness_number: 0.0,
                    friction_scale: 1.0,
                    boundary_friction_scale: 1.0,
                },
            }
        }
        fn checkpoint(&mut self) -> geo_core::Checkpoint {
            unreachable!("the settle tests take no checkpoint")
        }
        fn add_footing(&mut self, _: Footing, _: f64) {}
        fn set_footing_velocity(&mut self, _: f64) {}
        fn footing(&self) -> Option<FootingReading> {
            None
        }
    }

    #[test]
    fn rest_needs_the_consecutive_checks_and_the_cap_ends_a_run() {
        // At rest from step 40 on: checks every 10 steps, so the third held check is at 60.
        let mut b = Scripted {
            speed: Box::new(|s| {
                if s < 40 {
                    0.05 * (1.0 - s as f64 / 40.0) + 1e-3
                } else {
                    0.0
                }
            }),
            steps: 0,
        };
        let mut seen = 0;
        let (snap, bal) = settle(&mut b, &cfg(), &mut |_| seen += 1).unwrap();
        assert!(bal.holds(&cfg()));
        assert_eq!(snap.meta.steps, 60, "{seen} checks");
        // A disk that keeps moving hits max_sim_time (0.1 s = 100 steps): DidNotSettle,
        // with the limit that failed.
        let mut b = Scripted {
            speed: Box::new(|_| 0.05),
            steps: 0,
        };
        let e = settle(&mut b, &cfg(), &mut |_| {}).unwrap_err();
        assert!(
            matches!(e, SimError::DidNotSettle { steps: 100, .. }),
            "{e}"
        );
    }
}
