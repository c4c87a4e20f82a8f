//! The explicit soft-disk DEM backend: the accurate end of the speed/accuracy trade.
//!
//! Frictional Hookean contacts (`law`), f64 throughout, per unit thickness with
//! k_n = E t (t = 1 m, the 2D analogue of YADE's E 2 r1 r2 / (r1 + r2): see
//! `../rapier/tuning.rs`), k_t = alpha k_n, Coulomb mu = tan(phi), disk rotation. Time
//! integration is YADE's leapfrog (velocities at half steps, a symplectic scheme) with its
//! non-viscous local damping `f_k *= 1 - d sgn(f_k v_k)` on every degree of freedom.
//!
//! **Time step.** A contact is a spring of stiffness k_n with a dashpot of damping ratio
//! zeta on the effective mass m_eff, which the leapfrog integrates stably only for
//! dt < (2 / omega)(sqrt(1 + zeta^2) - zeta), omega = sqrt(k_n / m_eff) (`law::
//! damped_step_limit`: the dashpot shrinks it, to 0.41 of 2 / omega at restitution 0), and
//! likewise for its tangential spring and dashpot. A packing's stiffest mode rings faster
//! than one pair: the triangular lattice's (six contacts a disk) at sqrt(3) times the
//! pair's omega and zeta (`law::LATTICE_MODE`), which shrinks the limit by a factor that
//! grows with the damping (0.58 undamped, 0.50 at restitution 0.5, 0.37 at 0). With
//! m_eff,min = m_min / 2 (two of the lightest disks) that lattice limit is the critical
//! step and the step is `safety_factor` times it; a configured `backend.dt` above one
//! pair's limit is refused. Measured on the Case 1 pour: `fast`'s 1.0 of it at restitution
//! 0.5 (0.453 of the pair's limit) gives the packings of the earlier step, which was 0.83
//! times as long, and at restitution 0, 1.29 of it keeps a small pile jittering
//! (`docs/benchmarks/tuning.md`).
//!
//! **Steps and determinism** (`sweep`): one sweep over the disks per step, which
//! evaluates each disk's pairs, adds their forces as it goes and advances each disk once
//! its sum is complete; on several threads the disks are cut into one contiguous chunk per
//! thread and the few disks on a cut finish after the chunks; the steps between two list
//! builds run in one parallel region of one thread per chunk, whose threads wait only for
//! what they read of their neighbours (`pipeline`; under a servo, which reads the whole
//! footing after every step, with barriers: `region`). Every disk's sum adds the same
//! terms in the same order whatever the number of chunks: the result is bit-identical for
//! any number of threads (tested). A list build comes one step after the step in which a
//! disk first moved past the list's build limit (`BUILD_AT`), on every path alike.

mod build;
mod checkpoint;
mod flight;
mod kernel;
pub mod law;
pub mod neighbours;
mod state;
mod walls;

use geo_core::{Boundary, Contact, Disk, Domain, Footing, Partner, Snapshot};
use std::sync::atomic::{AtomicBool, Ordering};

use self::kernel::*;
use self::law::{LATTICE_MODE, Law, critical_step, damping_ratio, evaluate};
use self::neighbours::{Pair, build_pairs};
use self::state::{Body, DemFooting, Kin, WallState};
use self::sweep::{Balance, Layout};
use self::walls::*;
use super::rapier::tuning::THICKNESS;
use super::{Backend, FootingReading, ServoFn};
use crate::config::{Preset, Rotations, SimConfig};
use crate::error::{ConfigError, SimError};
use crate::generate::DiskInit;

/// The boundaries a disk may touch, in the order of the per-disk wall state (the footing's
/// state stays empty in scenes without one).
const BOUNDARIES: [Boundary; 4] = [
    Boundary::Floor,
    Boundary::LeftWall,
    Boundary::RightWall,
    Boundary::Footing,
];

pub struct DemBackend {
    /// Per slot: the disk's state, its constants and its id (its index in the cloud). Slots
    /// are re-sorted along the cell grid at every list build, so that the disks a pair or
    /// a gather reads sit near each other in memory (a shuffled lattice ran 1.7x slower on
    /// 2 threads); the outside sees ids only.
    kin: Vec<Kin>,
    body: Vec<Body>,
    id: Vec<u32>,
    pairs: Vec<Pair>,
    /// Per pair: the normal dashpot 2 zeta sqrt(m_eff k_n), N s/m, fixed at list builds.
    pair_cn: Vec<f64>,
    /// Per pair, the last force of those with a chunk's head at either end, in pair order
    /// (what a head's gather reads; `sweep`). Zeros while the pair is apart.
    pair_force: Vec<PairForce>,
    adjacency: Adjacency,
    /// The slots' cut into one chunk per thread, and the copy of the heads' start state
    /// the chunk before theirs reads (`sweep`); reset at list builds.
    layout: Layout,
    /// What the regions measured of their chunks' sweep times, for the next cut.
    balance: Balance,
    ghost: Vec<Kin>,
    /// `sweep`'s per-disk sums (x, z force and tangential force, N/m), each reset to
    /// gravity once its disk has advanced; emptied at list builds (slots move).
    acc: Vec<[f64; 3]>,
    /// The last step's z force of the footing on each disk, N/m (a reused buffer).
    on_footing: Vec<f64>,
    /// Per disk, its contact state with each of `BOUNDARIES`, and bit k set in `touching`
    /// when state k is a live contact (apart, so that the update of a disk far from every
    /// boundary reads one byte, not the four states).
    walls: Vec<[WallState; 4]>,
    touching: Vec<u8>,
    /// Set by the update when a disk has moved past `build_limit` since the list build
    /// (cleared after each step).
    rebuild_due: AtomicBool,
    /// The distance from its place at the list build past which a disk flags a build, m
    /// (`BUILD_AT`): set at each build and stiffness change, from the fastest disk then.
    build_limit: f64,
    /// The last step flagged a build: it comes after the next step (`BUILD_AT`).
    build_pending: bool,
    /// The step after a flag has run: the list is rebuilt before the next.
    build_now: bool,
    /// Verlet list builds so far (LAMMPS's "Neighbor list builds").
    builds: u64,
    law: Law,
    /// The scene's law and step, which `set_stiffness_scale` scales from.
    full: (Law, f64),
    dt: f64,
    /// Simulated time, s (the step changes with the stiffness scale).
    time: f64,
    dt_critical: f64,
    dt_critical_pair: f64,
    safety: f64,
    local_damping: f64,
    skin: f64,
    rotations: bool,
    gravity: f64,
    domain: Domain,
    steps: u64,
    seed: u64,
    footing: Option<DemFooting>,
    /// The most chunks run as a region (`region`): the cores. Its barriers wait on every
    /// thread each step, so more threads than cores would stall; a pool of more threads
    /// forks each step instead.
    region_threads: usize,
    /// Until then, one chunk: the last region found the cores held by other processes
    /// (`region::CONTENDED_SLEEPS`).
    solo_until: Option<std::time::Instant>,
    /// Whether a contended region sends the backend to one chunk (`solo_until`); false
    /// only in a test that must run every region on its threads' chunks, on a loaded
    /// machine too.
    contention_fallback: bool,
    /// Disks without neighbours take `kernel::fly` (the same bits); false only in the
    /// tests that compare the two paths.
    free_flight: bool,
    /// The sweep takes its AVX-512 build (`sweep::wide`, the same bits): where the processor
    /// has it, unless `MESOGEO_DEM_SWEEP=generic` (or a test) says otherwise.
    wide: bool,
}

/// The step's constants of a `DemBackend`, borrowing its fields one by one (a method
/// would borrow all of it, and the step writes the disks meanwhile).
macro_rules! step_ctx {
    ($b:expr) => {
        StepCtx {
            law: $b.law,
            dt: $b.dt,
            domain: $b.domain,
            footing: $b.footing.as_ref().map(|f| (f.geometry, f.mu, f.vz)),
            g: $b.gravity,
            d: $b.local_damping,
            rotations: $b.rotations,
            build_limit2: $b.build_limit.powi(2),
            due: &$b.rebuild_due,
            wide: $b.wide,
        }
    };
}

// After the macro, which they use.
mod pipeline;
mod region;
mod sweep;

/// A disk that has moved farther than this many skins since the list build, less twice the
/// step's reach of the fastest disk at the build, flags a build (`DemBackend::build_limit`),
/// which comes one step later, after the step that follows the flag. That step lets the
/// threads of a region start a step before they know every disk's flag from the step
/// before (`pipeline`). The list stays valid while no centre has moved more than half a
/// skin when forces are evaluated: a disk that has not flagged is within half a skin after
/// the next step unless it then moves more than twice the fastest reach at the build plus
/// 0.05 skins (50 um at the default skin of 0.1 D with D = 1 cm, 5 times what a grain
/// falling 1 m moves in a step of the Case 1 pour: 9.7 um at 4.4 m/s and 2.2 us).
/// LAMMPS's `neigh_modify delay` takes the same kind of lag.
pub(super) const BUILD_AT: f64 = 0.45;

/// Steps left in a `step` call from which several chunks run in one region (`region`)
/// rather than a fork of the pool per step (its threads' spawn is worth a few steps).
const REGION_MIN_STEPS: u64 = 4;

impl DemBackend {
    /// Runs 1 to `left` steps, with `servo` after each (`Backend::step_servo`): one sweep,
    /// or on several chunks and enough steps left a region up to the next list build.
    /// Returns the steps run and whether the servo stopped them.
    fn some_steps(&mut self, left: u64, servo: Option<&mut ServoFn>) -> (u64, bool) {
        self.maybe_rebuild();
        self.on_footing.resize(self.kin.len(), 0.0);
        let chunks = self.chunks_now();
        // (A build pending after the next step: that one step alone, then the build.)
        let region = chunks > 1 && chunks <= self.region_threads && !self.build_pending;
        if left >= REGION_MIN_STEPS && region {
            // A servo reads the whole footing after every step: the barriers' region.
            let ran = match servo {
                Some(servo) if self.footing.is_some() => self.region(left, Some(servo)),
                _ => self.pipelined(left),
            };
            if ran.contended {
                if self.contention_fallback {
                    self.solo_until = Some(std::time::Instant::now() + region::SOLO_FOR);
                }
            } else {
                // (The times of a region whose threads waited for the cores say nothing of
                // its chunks.)
                self.balance.learn(&self.layout, &ran.sweep_ns, ran.steps);
            }
            match ran.flagged {
                Some(f) if f < ran.steps => self.build_now = true,
                Some(_) => self.build_pending = true,
                None => {}
            }
            if let (Some(f), Some((geometry, vz))) = (self.footing.as_mut(), ran.footing) {
                // The region's threads advanced their copies as a single step does.
                (f.geometry, f.vz) = (geometry, vz);
            }
            self.read_footing();
            for _ in 0..ran.steps {
                self.count_step();
            }
            return (ran.steps, ran.stopped);
        }
        self.sweep();
        if let Some(f) = self.footing.as_mut() {
            f.geometry.bottom += f.vz * self.dt;
        }
        self.read_footing();
        self.count_step();
        self.after_step_flags();
        let Some(servo) = servo else {
            return (1, false);
        };
        let next = self.footing().and_then(|r| servo(&r, self.time));
        match (next, self.footing.as_mut()) {
            (Some(v), Some(f)) => {
                f.vz = v;
                (1, false)
            }
            _ => (1, true),
        }
    }

    /// The disks in slot order (the storage order, which a checkpoint keeps).
    fn disks_in_slots(&self) -> Vec<Disk> {
        self.kin
            .iter()
            .zip(&self.body)
            .zip(&self.id)
            .map(|((k, b), &id)| Disk {
                id,
                x: k.x[0],
                z: k.x[1],
                radius: k.r,
                mass: b.m,
                vx: k.v[0],
                vz: k.v[1],
                omega: k.omega,
            })
            .collect()
    }

    /// The footing's reaction and contacts as the last step left them.
    fn read_footing(&mut self) {
        if let Some(f) = self.footing.as_mut() {
            f.load = footing_load(self.on_footing.iter().copied());
            f.contacts = self
                .touching
                .iter()
                .filter(|&&t| t & FOOTING_BIT != 0)
                .count();
        }
    }

    /// After one step of the one-step path: a flag raised in it makes the build pending,
    /// and the step after a flag makes it due (`BUILD_AT`).
    fn after_step_flags(&mut self) {
        let flagged = self.rebuild_due.swap(false, Ordering::Relaxed);
        if std::mem::take(&mut self.build_pending) {
            self.build_now = true;
        } else if flagged {
            self.build_pending = true;
        }
    }

    /// One step more: the count and the time (by one addition per step, whatever ran it).
    fn count_step(&mut self) {
        self.steps += 1;
        self.time += self.dt;
    }
}

impl Backend for DemBackend {
    fn name(&self) -> &'static str {
        "dem"
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    fn step(&mut self, n: u64) {
        // The whole loop on a thread of the pool (a scope entered from outside runs there),
        // which sets the thread count. A run of a few steps or more goes by regions
        // (`region`); a single step forks its chunks from a worker, which hands them to the
        // others through their queues, instead of being injected from the caller's thread,
        // which sleeps on a lock until the pool has finished (perf on the Case 1 pour: 8 %
        // of samples on the caller, plus futex wake-ups, every step).
        rayon::scope(|_| {
            let mut left = n;
            while left > 0 {
                left -= self.some_steps(left, None).0;
            }
        });
    }

    fn step_servo(&mut self, n: u64, servo: &mut ServoFn) -> u64 {
        if self.footing.is_none() {
            // What the default does: a step, then no footing to read.
            self.step(1);
            return 1;
        }
        // As `step`, with the servo's steps in the regions too.
        rayon::scope(|_| {
            let mut done = 0;
            while done < n {
                let (k, stopped) = self.some_steps(n - done, Some(&mut *servo));
                done += k;
                if stopped {
                    break;
                }
            }
            done
        })
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn sim_time(&self) -> f64 {
        self.time
    }

    fn disks(&self) -> Vec<Disk> {
        let mut d = self.disks_in_slots();
        d.sort_unstable_by_key(|d| d.id);
        d
    }

    fn snapshot(&self) -> Snapshot {
        let disks = self.disks();
        let mut contacts = Vec::new();
        // The forces at the positions and velocities the snapshot shows: those the next
        // step will apply, evaluated on copies of the springs (nothing advances). So every
        // contact and every disk of a snapshot belong to one configuration, and the steps
        // need not keep the forces they applied (`sweep` does not).
        let ctx = step_ctx!(self);
        for (q, p) in self.pairs.iter().enumerate() {
            let (i, j) = (p.i as usize, p.j as usize);
            let (a, b) = (&self.kin[i], &self.kin[j]);
            let (mut spring, mut c) = (*p, PairForce::default());
            if !pair_force(&ctx.law, ctx.dt, a, b, &mut spring, self.pair_cn[q], &mut c)
                || (c.fn_ == 0.0 && c.ft == 0.0)
            {
                continue;
            }
            let (dx, dz) = (b.x[0] - a.x[0], b.x[1] - a.x[1]);
            let dist = dx.hypot(dz);
            let (nx, nz) = (dx / dist, dz / dist);
            let s = a.r - 0.5 * c.overlap;
            // Seen from the lower id (the normal flips with the order; fn, ft do not).
            let (a_id, b_id) = (self.id[i], self.id[j]);
            let (lo, hi, sign) = if a_id < b_id {
                (a_id, b_id, 1.0)
            } else {
                (b_id, a_id, -1.0)
            };
            contacts.push(Contact {
                i: lo,
                j: Partner::Disk(hi),
                px: a.x[0] + s * nx,
                pz: a.x[1] + s * nz,
                nx: sign * nx,
                nz: sign * nz,
                fn_: c.fn_,
                ft: c.ft,
                overlap: c.overlap,
            });
        }
        for (i, (k, b)) in self.kin.iter().zip(&self.body).enumerate() {
            if clear(&ctx.domain, ctx.footing, k.x, k.r) {
                continue;
            }
            let (mut walls, mut live) = (self.walls[i], self.touching[i]);
            let disk = (k.x, k.v, k.omega, k.r, b.m);
            boundary_forces(
                &ctx.law,
                &ctx.domain,
                ctx.footing,
                &mut walls,
                &mut live,
                disk,
                ctx.dt,
            );
            for (w, bd) in walls.iter().zip(BOUNDARIES) {
                if w.overlap <= 0.0 || (w.fn_ == 0.0 && w.ft == 0.0) {
                    continue;
                }
                let towards = match (bd, ctx.footing) {
                    (Boundary::Footing, Some((g, _, _))) => g.towards(k.x, k.r),
                    (Boundary::Footing, None) => None,
                    _ => self.domain.towards(bd, k.x),
                };
                let Some(([nx, nz], _)) = towards else {
                    continue;
                };
                let gap = k.r - w.overlap;
                contacts.push(Contact {
                    i: self.id[i],
                    j: Partner::Boundary(bd),
                    px: k.x[0] + gap * nx,
                    pz: k.x[1] + gap * nz,
                    nx,
                    nz,
                    fn_: w.fn_,
                    ft: w.ft,
                    overlap: w.overlap,
                });
            }
        }
        contacts.sort_by_key(|c| (c.i, c.j.code()));
        super::snapshot_of(self, disks, contacts, self.domain, self.gravity, self.seed)
    }

    fn settings(&self) -> super::Settings {
        super::Settings {
            dt: self.dt,
            kn_physical: self.law.kn,
            kn_used: self.law.kn,
            damping_ratio: self.law.zeta,
            detail: super::BackendSettings::Dem {
                dt_critical: self.dt_critical,
                safety_factor: self.safety,
                kt: self.law.kt,
                tangential_damping: self.law.tangential_damping,
                local_damping: self.local_damping,
                list_builds: self.builds,
                verlet_pairs: self.pairs.len() as u64,
            },
        }
    }

    fn add_footing(&mut self, footing: Footing, mu: f64) {
        self.rotations |= mu > 0.0;
        // No disk flies free past a footing (`Adjacency::mark_free`).
        self.adjacency.free.clear();
        for (w, t) in self.walls.iter_mut().zip(&mut self.touching) {
            w[3] = WallState::default();
            *t &= !FOOTING_BIT;
        }
        self.footing = Some(DemFooting {
            geometry: footing,
            vz: 0.0,
            mu,
            load: 0.0,
            contacts: 0,
        });
    }

    fn set_footing_velocity(&mut self, vz: f64) {
        if let Some(f) = self.footing.as_mut() {
            f.vz = vz;
        }
    }

    fn set_stiffness_scale(&mut self, scale: f64) {
        self.scale_stiffness(scale);
    }

    fn checkpoint(&mut self) -> geo_core::Checkpoint {
        DemBackend::checkpoint(self)
    }

    fn footing(&self) -> Option<FootingReading> {
        self.footing.as_ref().map(|f| FootingReading {
            geometry: f.geometry,
            load: f.load,
            contacts: f.contacts,
        })
    }
}

#[cfg(test)]
mod tests;
