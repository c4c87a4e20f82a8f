//! The explicit soft-disk DEM backend: the accurate end of the speed/accuracy trade.
//!
//! Frictional Hookean contacts (`law`), f64 throughout, per unit thickness with
//! k_n = E t (t = 1 m, the 2D analogue of YADE's E 2 r1 r2 / (r1 + r2): see
//! `../rapier/tuning.rs`), k_t = alpha k_n, Coulomb mu = tan(phi), disk rotation. Time
//! integration is YADE's leapfrog (velocities at half steps, a symplectic scheme) with its
//! non-viscous local damping `f_k *= 1 - d sgn(f_k v_k)` on every degree of freedom.
//!
//! **Time step.** A contact is a spring of stiffness k_n on the effective mass m_eff, which
//! the leapfrog integrates stably only for dt < 2 / omega = 2 sqrt(m_eff / k_n). With
//! m_eff,min = m_min / 2 (two of the lightest disks) this is the critical step; the step is
//! `safety_factor` times it, and a configured `backend.dt` above it is refused.
//!
//! **Steps and determinism** (`sweep`): one sweep over the disks per step, which
//! evaluates each disk's pairs, adds their forces as it goes and advances each disk once
//! its sum is complete; on several threads the disks are cut into one contiguous chunk per
//! thread and the few disks on a cut finish after the chunks; the steps between two list
//! builds run in one parallel region of one thread per chunk (`region`). Every disk's sum
//! adds the same terms in the same order whatever the number of chunks: the result is
//! bit-identical for any number of threads (tested).

pub mod law;
pub mod neighbours;

use geo_core::{Boundary, Contact, Disk, Domain, Footing, Partner, Snapshot};
use std::sync::atomic::{AtomicBool, Ordering};

use self::law::{Law, damping_ratio, evaluate};
use self::neighbours::{Pair, build_pairs};
use self::sweep::Layout;
use super::rapier::tuning::THICKNESS;
use super::{Backend, FootingReading, ServoFn};
use crate::config::{Preset, Rotations, SceneConfig};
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

/// Last wall contact of one disk with one boundary.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct WallState {
    us: f64,
    fn_: f64,
    ft: f64,
    overlap: f64,
}

/// What a pair evaluation reads of a disk, in one record (one cache line, not four arrays).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Kin {
    /// Centre, m; velocity, m/s (at the last half step); spin, rad/s; radius, m.
    x: [f64; 2],
    v: [f64; 2],
    omega: f64,
    r: f64,
}

/// A disk's constants for the update, and its centre at the last list build.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Body {
    /// Mass, kg/m; 1 / m and 1 / I (a multiply in the update, not a divide).
    m: f64,
    inv_m: f64,
    inv_inertia: f64,
    x_at_build: [f64; 2],
}

impl Body {
    /// What a disk's force sum starts from before its pair forces are added: gravity
    /// (x, z force, N/m) and no tangential force. One expression for both paths, whose
    /// bits must agree (`sweep`).
    #[inline(always)]
    fn start_sum(&self, g: f64) -> [f64; 3] {
        [0.0, -self.m * g, 0.0]
    }
}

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
    /// Set by the update when a disk has moved more than skin / 2 since the list build.
    rebuild_due: AtomicBool,
    /// Verlet list builds so far (LAMMPS's "Neighbor list builds").
    builds: u64,
    law: Law,
    /// The scene's law and step, which `set_stiffness_scale` scales from.
    full: (Law, f64),
    dt: f64,
    /// Simulated time, s (the step changes with the stiffness scale).
    time: f64,
    dt_critical: f64,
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
}

/// The kinematic footing and its contacts (one state per disk, like a wall).
struct DemFooting {
    geometry: Footing,
    vz: f64,
    mu: f64,
    /// From the last step: the soil's reaction (N/m) and the number of disks touching.
    load: f64,
    contacts: usize,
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
            half_skin2: (0.5 * $b.skin).powi(2),
            due: &$b.rebuild_due,
        }
    };
}

// After the macro, which they use.
mod region;
mod sweep;

/// Steps left in a `step` call from which several chunks run in one region (`region`)
/// rather than a fork of the pool per step (its threads' spawn is worth a few steps).
const REGION_MIN_STEPS: u64 = 4;

impl DemBackend {
    pub fn new(cfg: &SceneConfig, cloud: &[DiskInit], seed: u64) -> Result<Self, SimError> {
        let p = &cfg.particles;
        let b = &cfg.backend;
        let kn = p.youngs_modulus * THICKNESS;
        let mu = p.friction_coefficient();
        let law = Law {
            kn,
            kt: b.tangential_ratio.unwrap_or(0.25) * kn,
            zeta: damping_ratio(p.restitution),
            mu,
            mu_floor: cfg.domain.floor_friction_angle.map_or(mu, f64::tan),
            mu_wall: cfg.domain.wall_friction_angle.tan(),
            tangential_damping: b.tangential_damping.unwrap_or(0.5),
        };
        let r: Vec<f64> = cloud.iter().map(|d| d.radius).collect();
        let m: Vec<f64> = r
            .iter()
            .map(|r| p.density * std::f64::consts::PI * r * r * THICKNESS)
            .collect();
        let m_min = m.iter().cloned().fold(f64::INFINITY, f64::min);
        let dt_critical = 2.0 * (0.5 * m_min / kn).sqrt();
        let safety = b.safety_factor.unwrap_or(match b.preset {
            Preset::Fast => 0.3,
            Preset::Balanced => 0.2,
            Preset::Accurate => 0.1,
        });
        let dt = match b.dt {
            Some(dt) if dt > dt_critical => {
                return Err(ConfigError::OutOfRange {
                    field: "backend.dt".into(),
                    value: dt.to_string(),
                    allowed: format!(
                        "at most the critical step 2 sqrt(m_eff / k_n) = {dt_critical:.3e} s \
                         for the dem backend at this E and D"
                    ),
                }
                .into());
            }
            Some(dt) => dt,
            None => safety * dt_critical,
        };
        let kin: Vec<Kin> = cloud
            .iter()
            .map(|d| Kin {
                x: [d.x, d.z],
                r: d.radius,
                ..Kin::default()
            })
            .collect();
        let body = kin
            .iter()
            .zip(&m)
            .map(|(k, &m)| Body {
                m,
                inv_m: 1.0 / m,
                inv_inertia: 1.0 / (0.5 * m * k.r * k.r),
                x_at_build: k.x,
            })
            .collect();
        let skin = b.skin.unwrap_or(0.1) * p.diameter;
        let mut b = Self {
            walls: vec![[WallState::default(); 4]; kin.len()],
            touching: vec![0; kin.len()],
            rebuild_due: AtomicBool::new(false),
            builds: 0,
            id: (0..kin.len() as u32).collect(),
            kin,
            body,
            pairs: Vec::new(),
            pair_cn: Vec::new(),
            pair_force: Vec::new(),
            adjacency: Adjacency::default(),
            layout: Layout::default(),
            ghost: Vec::new(),
            acc: Vec::new(),
            on_footing: Vec::new(),
            law,
            full: (law, dt),
            dt,
            time: 0.0,
            dt_critical,
            safety,
            local_damping: b.local_damping.unwrap_or(0.05),
            skin,
            rotations: mu > 0.0
                || law.mu_floor > 0.0
                || law.mu_wall > 0.0
                || b.rotations == Rotations::Always,
            gravity: cfg.gravity.g,
            domain: Domain {
                width: cfg.domain.width,
            },
            steps: 0,
            seed,
            footing: None,
            region_threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        b.rebuild();
        Ok(b)
    }

    /// The critical step at the scene's stiffness, s.
    pub fn dt_critical(&self) -> f64 {
        self.dt_critical
    }

    /// Sets YADE's local damping coefficient d (0 <= d < 1).
    pub fn set_local_damping(&mut self, d: f64) {
        self.local_damping = d;
    }

    /// Runs with k_n, k_t = `scale` x the scene's, their dashpots at the same damping
    /// ratios (c ~ sqrt(k)) and the step at the same fraction of the critical step
    /// (dt ~ 1 / sqrt(k)). Tangential springs keep their force, not their displacement:
    /// in a packing at rest the forces are set by equilibrium, and a spring force scaled
    /// with k would pass the Coulomb cap and make the packing slip.
    fn scale_stiffness(&mut self, scale: f64) {
        let (law, dt) = self.full;
        let keep = self.law.kt / (law.kt * scale);
        if keep.is_finite() && keep != 1.0 {
            self.pairs.iter_mut().for_each(|p| p.us *= keep);
            self.walls.iter_mut().flatten().for_each(|w| w.us *= keep);
        }
        self.law.kn = law.kn * scale;
        self.law.kt = law.kt * scale;
        self.dt = dt / scale.sqrt();
        self.pair_cn = pair_dashpots(&self.pairs, &self.body, &self.law);
    }

    fn maybe_rebuild(&mut self) {
        if self.rebuild_due.swap(false, Ordering::Relaxed) {
            self.rebuild();
        }
    }

    /// New Verlet list, its per-pair constants and the per-disk index of its pairs.
    fn rebuild(&mut self) {
        self.builds += 1;
        self.sort_slots();
        let x: Vec<[f64; 2]> = self.kin.iter().map(|k| k.x).collect();
        let r: Vec<f64> = self.kin.iter().map(|k| k.r).collect();
        self.pairs = build_pairs(&x, &r, self.skin, &self.pairs);
        for (b, x) in self.body.iter_mut().zip(x) {
            b.x_at_build = x;
        }
        self.pair_cn = pair_dashpots(&self.pairs, &self.body, &self.law);
        self.adjacency = Adjacency::of(&self.pairs, self.kin.len());
        self.layout = Layout::default();
        self.acc.clear();
        // Zeros: a pair apart leaves its slot untouched (see `sweep`).
        self.pair_force.clear();
        self.pair_force
            .resize(self.pairs.len(), PairForce::default());
    }

    /// Puts the slots in the order of the cells of side 2 r_max + skin (rows of z, then x),
    /// carrying every per-slot array and the pairs' springs along. A pair whose ends swap
    /// order flips its normal and tangent, but not its spring: the sliding velocity
    /// (v_j - v_i) . t - spin is the same seen from either end (`law`, tested).
    fn sort_slots(&mut self) {
        let n = self.kin.len();
        if n < 2 {
            return;
        }
        let h = 2.0 * self.kin.iter().map(|k| k.r).fold(0.0, f64::max) + self.skin;
        let x0 = self
            .kin
            .iter()
            .map(|k| k.x[0])
            .fold(f64::INFINITY, f64::min);
        let z0 = self
            .kin
            .iter()
            .map(|k| k.x[1])
            .fold(f64::INFINITY, f64::min);
        let cell = |k: &Kin| {
            (
                ((k.x[1] - z0) / h).floor() as i64,
                ((k.x[0] - x0) / h).floor() as i64,
            )
        };
        let mut perm: Vec<u32> = (0..n as u32).collect();
        perm.sort_by_key(|&s| (cell(&self.kin[s as usize]), s));
        if perm.iter().enumerate().all(|(q, &s)| q == s as usize) {
            return;
        }
        let mut inv = vec![0u32; n];
        for (q, &s) in perm.iter().enumerate() {
            inv[s as usize] = q as u32;
        }
        fn gather<T: Copy>(v: &[T], perm: &[u32]) -> Vec<T> {
            perm.iter().map(|&s| v[s as usize]).collect()
        }
        self.kin = gather(&self.kin, &perm);
        self.body = gather(&self.body, &perm);
        self.id = gather(&self.id, &perm);
        self.walls = gather(&self.walls, &perm);
        self.touching = gather(&self.touching, &perm);
        for p in &mut self.pairs {
            let (a, b) = (inv[p.i as usize], inv[p.j as usize]);
            (p.i, p.j) = (a.min(b), a.max(b));
        }
        self.pairs.sort_unstable_by_key(|p| (p.i, p.j));
    }

    /// Runs 1 to `left` steps, with `servo` after each (`Backend::step_servo`): one sweep,
    /// or on several chunks and enough steps left a region up to the next list build.
    /// Returns the steps run and whether the servo stopped them.
    fn some_steps(&mut self, left: u64, servo: Option<&mut ServoFn>) -> (u64, bool) {
        self.maybe_rebuild();
        self.on_footing.resize(self.kin.len(), 0.0);
        let chunks = self.chunks_now();
        if left >= REGION_MIN_STEPS && chunks > 1 && chunks <= self.region_threads {
            let ran = self.region(left, servo);
            if ran.due {
                self.rebuild_due.store(true, Ordering::Relaxed);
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

    /// One step more: the count and the time (by one addition per step, whatever ran it).
    fn count_step(&mut self) {
        self.steps += 1;
        self.time += self.dt;
    }
}

/// The bit of `DemBackend::touching` for a live footing contact (`BOUNDARIES[3]`).
const FOOTING_BIT: u8 = 1 << 3;

/// The soil's reaction on the footing, N/m (up positive), from the footing's z forces on
/// the disks in slot order: a fixed order, so the same bits on any number of threads.
/// Zeros (disks off the footing) are skipped: the region's threads pass only the rest.
fn footing_load(on_disks: impl Iterator<Item = f64>) -> f64 {
    -on_disks.filter(|&f| f != 0.0).fold(0.0, |sum, f| sum + f)
}

/// What advancing a disk needs besides the disk: the step's constants.
#[derive(Clone)]
struct StepCtx<'a> {
    law: Law,
    dt: f64,
    domain: Domain,
    footing: Option<(Footing, f64, f64)>,
    /// Gravity, m/s^2; YADE's local damping d.
    g: f64,
    d: f64,
    rotations: bool,
    /// (skin / 2)^2, m^2: a disk that moved farther since the list build flags `due`.
    half_skin2: f64,
    due: &'a AtomicBool,
}

/// One pair's force from its two disks' states into `out`, advancing its tangential
/// spring; true when the disks touch. A pair apart holds zeros. Always inlined, as is
/// `advance`: left to the compiler, neither was in `sweep`, which then ran no faster than
/// the two passes (perf: both as calls, measured in interleaved runs).
#[inline(always)]
fn pair_force(
    law: &Law,
    dt: f64,
    a: &Kin,
    b: &Kin,
    p: &mut Pair,
    cn: f64,
    out: &mut PairForce,
) -> bool {
    let d = [b.x[0] - a.x[0], b.x[1] - a.x[1]];
    // Most listed pairs are apart: test the squared distance before any root (libm's
    // hypot was a quarter of the step time).
    let d2 = d[0] * d[0] + d[1] * d[1];
    let reach = a.r + b.r;
    if d2 >= reach * reach || d2 <= 0.0 {
        // Apart (or coincident): not a contact. Most listed pairs are, step after step:
        // write only what changes (memory traffic is the cost). A contact always had an
        // overlap > 0.
        if out.overlap != 0.0 || p.us != 0.0 {
            p.us = 0.0;
            *out = PairForce::default();
        }
        return false;
    }
    let dist = d2.sqrt();
    let overlap = reach - dist;
    let nrm = [d[0] / dist, d[1] / dist];
    let vrel = [b.v[0] - a.v[0], b.v[1] - a.v[1]];
    let spin = a.omega * a.r + b.omega * b.r;
    let c = evaluate(law, law.mu, nrm, overlap, vrel, spin, cn, &mut p.us, dt);
    *out = PairForce {
        f: c.f,
        fn_: c.fn_,
        ft: c.ft,
        overlap,
    };
    true
}

/// Advances one disk by a step from the sum `f` of its pair forces (x, z, N/m) and of
/// their tangential components (N/m, for the torque): its walls and footing, local
/// damping and the leapfrog update, flagging the next list build.
#[inline(always)]
fn advance(
    ctx: &StepCtx,
    k: &mut Kin,
    b: &Body,
    wall: &mut [WallState; 4],
    live: &mut u8,
    fz_footing: &mut f64,
    f: [f64; 3],
) {
    let dt = ctx.dt;
    let d = ctx.d;
    // YADE's `cundallDamping2nd`: the sign is taken against the on-step velocity
    // v(t) ~ v(t - dt/2) + a dt / 2, not the half-step one, which lags a fast oscillation
    // by half a step and damps it less. `inv` is 1/m or 1/I.
    let damp = |f: f64, v: f64, inv: f64| f * (1.0 - d * (f * (v + 0.5 * dt * f * inv)).signum());
    let tq = k.r * f[2];
    // Most disks are far from every boundary: skip the four tests.
    let (fw, tw, ff) = if *live == 0 && clear(&ctx.domain, ctx.footing, k.x, k.r) {
        ([0.0; 2], 0.0, 0.0)
    } else {
        let disk = (k.x, k.v, k.omega, k.r, b.m);
        boundary_forces(&ctx.law, &ctx.domain, ctx.footing, wall, live, disk, dt)
    };
    *fz_footing = ff;
    let fx = damp(f[0] + fw[0], k.v[0], b.inv_m);
    let fz = damp(f[1] + fw[1], k.v[1], b.inv_m);
    k.v[0] += dt * fx * b.inv_m;
    k.v[1] += dt * fz * b.inv_m;
    k.x[0] += dt * k.v[0];
    k.x[1] += dt * k.v[1];
    let x0 = b.x_at_build;
    if (k.x[0] - x0[0]).powi(2) + (k.x[1] - x0[1]).powi(2) > ctx.half_skin2 {
        ctx.due.store(true, Ordering::Relaxed);
    }
    if ctx.rotations {
        let t = damp(tq + tw, k.omega, b.inv_inertia);
        k.omega += dt * t * b.inv_inertia;
    }
}

/// Per pair, the normal dashpot 2 zeta sqrt(m_eff k_n), N s/m.
fn pair_dashpots(pairs: &[Pair], body: &[Body], law: &Law) -> Vec<f64> {
    pairs
        .iter()
        .map(|p| {
            let (mi, mj) = (body[p.i as usize].m, body[p.j as usize].m);
            2.0 * law.zeta * (mi * mj / (mi + mj) * law.kn).sqrt()
        })
        .collect()
}

/// One pair's force of the last step, in pair order (zeros while the pair is apart).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct PairForce {
    /// Force on i, N/m (j gets its opposite).
    f: [f64; 2],
    fn_: f64,
    ft: f64,
    /// m, > 0 for a contact.
    overlap: f64,
}

/// For each disk, the pairs it belongs to: those where it is i form one run of the list
/// (sorted by i), those where it is j an index list in pair order. The gather reads the
/// first without a branch on the side (which was mispredicted half the time).
#[derive(Debug, Clone, Default)]
struct Adjacency {
    /// Pairs `own[d]..own[d + 1]` have i = d.
    own: Vec<u32>,
    /// `other[start[d]..start[d + 1]]` are the pairs with j = d.
    start: Vec<u32>,
    other: Vec<u32>,
}

impl Adjacency {
    fn of(pairs: &[Pair], n: usize) -> Self {
        let mut own = vec![0u32; n + 1];
        let mut start = vec![0u32; n + 1];
        for p in pairs {
            own[p.i as usize + 1] += 1;
            start[p.j as usize + 1] += 1;
        }
        for k in 0..n {
            own[k + 1] += own[k];
            start[k + 1] += start[k];
        }
        let mut fill: Vec<u32> = start[..n].to_vec();
        let mut other = vec![0u32; pairs.len()];
        for (k, p) in pairs.iter().enumerate() {
            let at = &mut fill[p.j as usize];
            other[*at as usize] = k as u32;
            *at += 1;
        }
        Self { own, start, other }
    }

    fn own(&self, i: usize) -> std::ops::Range<usize> {
        self.own[i] as usize..self.own[i + 1] as usize
    }

    fn other(&self, i: usize) -> &[u32] {
        &self.other[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// True when a disk (centre `x`, radius `r`, m) cannot touch the floor, a wall or the
/// footing: a cheap box test before `boundary_forces`.
#[inline]
fn clear(domain: &Domain, footing: Option<(Footing, f64, f64)>, x: [f64; 2], r: f64) -> bool {
    let box_clear = x[1] > r && x[0] - r > domain.left() && x[0] + r < domain.right();
    box_clear
        && footing.is_none_or(|(g, _, _)| {
            x[0] + r < g.x - g.half_width
                || x[0] - r > g.x + g.half_width
                || x[1] + r < g.bottom
                || x[1] - r > g.bottom + g.height
        })
}

/// The walls' and the footing's force (N/m) and torque on one disk, updating its contact
/// states; the third value is the z force of the footing on the disk (N/m).
#[inline]
fn boundary_forces(
    law: &Law,
    domain: &Domain,
    footing: Option<(Footing, f64, f64)>,
    walls: &mut [WallState; 4],
    touching: &mut u8,
    (x, v, omega, r, m): ([f64; 2], [f64; 2], f64, f64, f64),
    dt: f64,
) -> ([f64; 2], f64, f64) {
    let mut fsum = [0.0; 2];
    let mut tsum = 0.0;
    let mut on_footing = 0.0;
    for (k, b) in BOUNDARIES.iter().enumerate() {
        let (towards, mu, vb) = match b {
            Boundary::Footing => match footing {
                Some((g, mu, vz)) => (g.towards(x, r), mu, vz),
                None => continue,
            },
            Boundary::Floor => (domain.towards(*b, x), law.mu_floor, 0.0),
            _ => (domain.towards(*b, x), law.mu_wall, 0.0),
        };
        let overlap = towards.map_or(f64::NEG_INFINITY, |(_, gap)| r - gap);
        let bit = 1u8 << k;
        let Some((nrm, _)) = towards.filter(|_| overlap > 0.0) else {
            // Apart: a contact no more. The state is touched only when it was one: most
            // disks never meet a wall, and reading or rewriting four states per disk per
            // step is memory traffic (the `touching` bits say which are live).
            if *touching & bit != 0 {
                walls[k] = WallState::default();
                *touching &= !bit;
            }
            continue;
        };
        *touching |= bit;
        let w = &mut walls[k];
        // The boundary is a partner of infinite mass moving at its own velocity.
        let vrel = [-v[0], vb - v[1]];
        w.overlap = overlap;
        let cn = 2.0 * law.zeta * (m * law.kn).sqrt();
        let c = evaluate(law, mu, nrm, overlap, vrel, omega * r, cn, &mut w.us, dt);
        w.fn_ = c.fn_;
        w.ft = c.ft;
        fsum[0] += c.f[0];
        fsum[1] += c.f[1];
        tsum += r * c.ft;
        if *b == Boundary::Footing {
            on_footing = c.f[1];
        }
    }
    (fsum, tsum, on_footing)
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
        let mut d: Vec<Disk> = self
            .kin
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
            .collect();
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

    fn settings(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("dt", self.dt),
            ("dt_critical", self.dt_critical),
            ("safety_factor", self.safety),
            ("kn_physical", self.law.kn),
            ("kn_used", self.law.kn),
            ("kt", self.law.kt),
            ("damping_ratio", self.law.zeta),
            ("tangential_damping", self.law.tangential_damping),
            ("local_damping", self.local_damping),
            ("list_builds", self.builds as f64),
            ("verlet_pairs", self.pairs.len() as f64),
        ]
    }

    fn add_footing(&mut self, footing: Footing, mu: f64) {
        self.rotations |= mu > 0.0;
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

    fn footing(&self) -> Option<FootingReading> {
        self.footing.as_ref().map(|f| FootingReading {
            geometry: f.geometry,
            load: f.load,
            contacts: f.contacts,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::pour_cloud;

    fn scene(extra: &[&str]) -> SceneConfig {
        let text = "[particles]\ncount = 2\ndiameter = 0.01\ndensity = 2600\n\
                    youngs_modulus = 1e7\nfriction_angle = 0.5235987755982988\n\
                    [domain]\nwidth = 0.2\n[backend]\nkind = \"dem\"\n";
        let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        SceneConfig::from_toml_str(text, "t", &o).unwrap()
    }

    /// Rebound over approach speed of two disks meeting head-on without gravity.
    fn head_on(e: f64, safety: f64) -> f64 {
        let cfg = scene(&[
            "gravity.g=0.001",
            &format!("particles.restitution={e}"),
            "backend.local_damping=0.0",
            &format!("backend.safety_factor={safety}"),
        ]);
        let cloud = [
            DiskInit {
                x: -0.0051,
                z: 0.1,
                radius: 0.005,
            },
            DiskInit {
                x: 0.0051,
                z: 0.1,
                radius: 0.005,
            },
        ];
        let mut b = DemBackend::new(&cfg, &cloud, 0).unwrap();
        b.kin[0].v = [0.5, 0.0];
        b.kin[1].v = [-0.5, 0.0];
        // Contact lasts pi / omega_d ~ 1e-3 s: 0.01 s sees it through.
        let steps = (0.01 / b.dt) as u64;
        b.step(steps);
        b.kin[1].v[0] - b.kin[0].v[0]
    }

    /// The rebound matches the restitution the dashpot was built from, with a first-order
    /// error in dt (the leapfrog's dashpot sees the half-step velocity): within 4 % at
    /// dt = 0.02 dt_crit and 0.5 % at 0.002 dt_crit.
    #[test]
    fn head_on_collision_restitution_matches_the_damping() {
        for e in [0.2, 0.5, 0.9] {
            let coarse = head_on(e, 0.02);
            let fine = head_on(e, 0.002);
            assert!(
                (coarse / e - 1.0).abs() < 0.04,
                "e = {e}: {coarse} at 0.02 dt_c"
            );
            assert!(
                (fine / e - 1.0).abs() < 0.005,
                "e = {e}: {fine} at 0.002 dt_c"
            );
        }
    }

    #[test]
    fn a_step_above_the_critical_one_is_refused() {
        let cfg = scene(&[]);
        let cloud = pour_cloud(&cfg, 1).unwrap();
        let crit = DemBackend::new(&cfg, &cloud, 1).unwrap().dt_critical();
        let bad = scene(&[&format!("backend.dt={}", 2.0 * crit)]);
        let e = DemBackend::new(&bad, &cloud, 1).err().unwrap().to_string();
        assert!(e.contains("backend.dt") && e.contains("critical"), "{e}");
    }

    /// Scaling the stiffness keeps the tangential force a contact carries, scales the step
    /// as 1 / sqrt(k), and the simulated time runs on with the new step.
    #[test]
    fn a_stiffness_scale_keeps_tangential_forces_and_the_step_fraction() {
        let cfg = scene(&["gravity.g=0.001"]);
        let cloud = [
            DiskInit {
                x: -0.004999,
                z: 0.1,
                radius: 0.005,
            },
            DiskInit {
                x: 0.004999,
                z: 0.1,
                radius: 0.005,
            },
        ];
        let mut b = DemBackend::new(&cfg, &cloud, 0).unwrap();
        assert_eq!(b.pairs.len(), 1);
        b.pairs[0].us = 1e-9;
        let (dt, ft) = (b.dt(), b.law.kt * b.pairs[0].us);
        b.scale_stiffness(0.01);
        assert!((b.dt() / dt - 10.0).abs() < 1e-12);
        assert!((b.law.kt * b.pairs[0].us / ft - 1.0).abs() < 1e-12);
        b.step(3);
        assert!((b.sim_time() - 3.0 * b.dt()).abs() < 1e-15);
        b.scale_stiffness(1.0);
        assert!((b.dt() / dt - 1.0).abs() < 1e-12);
        assert!((b.law.kn - cfg.particles.youngs_modulus * THICKNESS).abs() < 1e-6);
    }

    /// Forces are summed in a fixed order: one chunk and two or three (`sweep`), stepped one
    /// at a time or in regions (`region`), give the same bits, through list builds,
    /// frictional walls, a footing pushed into the pile and a servo reading every step.
    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        let cfg = scene(&[
            "particles.count=600",
            "domain.width=0.6",
            "domain.wall_friction_angle=0.3",
        ]);
        let cloud = pour_cloud(&cfg, 3).unwrap();
        // `region`: whether runs of steps go by regions (on any machine) or fork per step.
        let run = |threads: usize, region: bool| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let mut b = DemBackend::new(&cfg, &cloud, 3).unwrap();
                    b.region_threads = if region { usize::MAX } else { 1 };
                    b.step(4000);
                    // Onto the landed disks under it.
                    let top = b
                        .disks()
                        .iter()
                        .filter(|d| d.x.abs() < 0.05)
                        .map(|d| d.z + d.radius)
                        .fold(0.0, f64::max);
                    let footing = Footing {
                        x: 0.0,
                        half_width: 0.05,
                        bottom: top,
                        height: 0.02,
                    };
                    b.add_footing(footing, 0.2);
                    b.set_footing_velocity(-0.2);
                    // Single steps (a fork of the pool each), then a region per list build.
                    for _ in 0..50 {
                        b.step(1);
                    }
                    b.step(1450);
                    // Under a servo that reacts to every step's reading, stopped by it.
                    let l0 = b.footing().map_or(0.0, |f| f.load);
                    let mut seen = Vec::new();
                    let ran = b.step_servo(1500, &mut |r, t| {
                        seen.push((r.load, r.contacts, r.geometry.bottom, t));
                        (seen.len() < 1200).then_some(if r.load > l0 { 0.02 } else { -0.1 })
                    });
                    assert_eq!((ran, seen.len()), (1200, 1200), "the servo stopped it");
                    let cut = (b.layout.chunks(), b.layout.heads().len());
                    (
                        b.snapshot(),
                        (b.footing().map(|f| f.load), seen),
                        b.builds,
                        cut,
                    )
                })
        };
        let (a, a_load, a_builds, a_cut) = run(1, true);
        assert_eq!(a_cut, (1, 0), "one thread, one chunk");
        assert!(!a.contacts.is_empty(), "the cloud has landed");
        assert!(a_builds > 3, "the list was rebuilt: {a_builds}");
        assert!(
            a.contacts
                .iter()
                .any(|c| c.j == Partner::Boundary(Boundary::Footing)),
            "the footing touches the pile"
        );
        for (threads, region) in [(2, true), (3, true), (2, false)] {
            let (c, c_load, _, (chunks, heads)) = run(threads, region);
            // The cut path ran: a chunk per thread, heads finished after them.
            assert_eq!(chunks, threads);
            assert!(heads > 0 && heads < 600 / 3, "{heads} heads");
            assert_eq!(a.disks, c.disks, "{threads} threads, region {region}");
            assert_eq!(a.contacts, c.contacts, "{threads} threads, region {region}");
            assert_eq!(a_load, c_load, "{threads} threads, region {region}");
        }
    }
}
