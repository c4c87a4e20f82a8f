//! The contact kernel: a pair's force, a disk's update (and a free disk's, `fly`), the
//! pairs' dashpots and the per-disk index of its pairs.

use geo_core::{Domain, Footing};
use std::sync::atomic::{AtomicBool, Ordering};

use super::*;

/// The bit of `DemBackend::touching` for a live footing contact (`BOUNDARIES[3]`).
pub(super) const FOOTING_BIT: u8 = 1 << 3;

/// The soil's reaction on the footing, N/m (up positive), from the footing's z forces on
/// the disks in slot order: a fixed order, so the same bits on any number of threads.
/// Zeros (disks off the footing) are skipped: the region's threads pass only the rest.
pub(super) fn footing_load(on_disks: impl Iterator<Item = f64>) -> f64 {
    -on_disks.filter(|&f| f != 0.0).fold(0.0, |sum, f| sum + f)
}

/// What advancing a disk needs besides the disk: the step's constants.
#[derive(Clone)]
pub(super) struct StepCtx<'a> {
    pub(super) law: Law,
    pub(super) dt: f64,
    pub(super) domain: Domain,
    pub(super) footing: Option<(Footing, f64, f64)>,
    /// Gravity, m/s^2; YADE's local damping d.
    pub(super) g: f64,
    pub(super) d: f64,
    pub(super) rotations: bool,
    /// The square of the list's build limit (`DemBackend::build_limit`), m^2: a disk that
    /// has moved farther since the list build flags `due`.
    pub(super) build_limit2: f64,
    pub(super) due: &'a AtomicBool,
    /// The sweep compiled for AVX-512 (`sweep::wide`): true only where the processor has
    /// its features.
    pub(super) wide: bool,
}

/// One pair's force from its two disks' states into `out`, advancing its tangential
/// spring; true when the disks touch. A pair apart holds zeros. Always inlined, as is
/// `advance`: left to the compiler, neither was inlined into `sweep`, which lost its gain.
#[inline(always)]
pub(super) fn pair_force(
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
pub(super) fn advance(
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
    let tq = k.r * f[2];
    // Most disks are far from every boundary: skip the four tests.
    let (fw, tw, ff) = if *live == 0 && clear(&ctx.domain, ctx.footing, k.x, k.r) {
        ([0.0; 2], 0.0, 0.0)
    } else {
        let disk = (k.x, k.v, k.omega, k.r, b.m);
        boundary_forces(&ctx.law, &ctx.domain, ctx.footing, wall, live, disk, dt)
    };
    *fz_footing = ff;
    let fx = damp(d, dt, f[0] + fw[0], k.v[0], b.inv_m);
    let fz = damp(d, dt, f[1] + fw[1], k.v[1], b.inv_m);
    k.v[0] += dt * fx * b.inv_m;
    k.v[1] += dt * fz * b.inv_m;
    k.x[0] += dt * k.v[0];
    k.x[1] += dt * k.v[1];
    flag_build(ctx, k, b);
    if ctx.rotations {
        let t = damp(d, dt, tq + tw, k.omega, b.inv_inertia);
        k.omega += dt * t * b.inv_inertia;
    }
}

/// YADE's `cundallDamping2nd` on one degree of freedom: the force `f` less d of it when it
/// drives the motion. The sign is taken against the on-step velocity
/// v(t) ~ v(t - dt/2) + a dt / 2, not the half-step one, which lags a fast oscillation by
/// half a step and damps it less. `inv` is 1/m or 1/I. (`copysign`, not `signum`: the
/// same for every number, without signum's NaN test.)
#[inline(always)]
fn damp(d: f64, dt: f64, f: f64, v: f64, inv: f64) -> f64 {
    f * (1.0 - d * 1f64.copysign(f * (v + 0.5 * dt * f * inv)))
}

/// Flags a list build (`BUILD_AT`) when the disk is past `past_build_limit`.
#[inline(always)]
fn flag_build(ctx: &StepCtx, k: &Kin, b: &Body) {
    if past_build_limit(ctx, k.x, b.x_at_build) {
        ctx.due.store(true, Ordering::Relaxed);
    }
}

/// True when a centre at `x` lies farther from `x0`, its place at the list build (m), than
/// the list's build limit: the test of every update, `flight`'s blocks included.
#[inline(always)]
pub(super) fn past_build_limit(ctx: &StepCtx, x: [f64; 2], x0: [f64; 2]) -> bool {
    (x[0] - x0[0]).powi(2) + (x[1] - x0[1]).powi(2) > ctx.build_limit2
}

/// A free disk's z force before damping, N/m: gravity, plus the +0 of the boundaries that
/// `advance` adds.
#[inline(always)]
fn free_force(ctx: &StepCtx, b: &Body) -> f64 {
    b.start_sum(ctx.g)[1] + 0.0
}

/// `advance` for a disk in free flight (`Adjacency::free`: no pair listed, no boundary
/// within reach before the next list build): its sum is gravity alone and it meets no
/// boundary, so the x force, the torque and the footing's force are +0 and only the z
/// force is damped. The same operations on the same values as `advance` (x + 0.0 is kept:
/// it turns -0 into +0), so the same bits, without the tests: the falling cloud of a pour
/// is most of its disks for a third of its steps (`docs/benchmarks/dem.md`, "Free flight").
#[inline(always)]
pub(super) fn fly(ctx: &StepCtx, k: &mut Kin, b: &Body, fz_footing: &mut f64) {
    let dt = ctx.dt;
    *fz_footing = 0.0;
    // damp(+0, v) = +0 (1 -+ d) = +0, and dt * +0 * inv = +0.
    let fz = damp(ctx.d, dt, free_force(ctx, b), k.v[1], b.inv_m);
    k.v[0] += 0.0;
    k.v[1] += dt * fz * b.inv_m;
    k.x[0] += dt * k.v[0];
    k.x[1] += dt * k.v[1];
    flag_build(ctx, k, b);
    if ctx.rotations {
        k.omega += 0.0;
    }
}

/// The z velocity `fly` adds to a free disk at every step from now on, when that is one
/// number (else None): gravity alone, damped with the same sign every step. With the
/// force f < 0 that holds once the on-step velocity v + dt f / (2 m) is below zero,
/// since each step's increment lowers it (and rounding is monotone); with f = +0, always.
#[inline]
pub(super) fn fly_increment(ctx: &StepCtx, k: &Kin, b: &Body) -> Option<f64> {
    let dt = ctx.dt;
    let f = free_force(ctx, b);
    let settled =
        (f < 0.0 && k.v[1] + 0.5 * dt * f * b.inv_m < 0.0) || (f == 0.0 && f.is_sign_positive());
    // `fly`'s increment at the present velocity: the same at every later one.
    settled.then(|| dt * damp(ctx.d, dt, f, k.v[1], b.inv_m) * b.inv_m)
}

/// Per pair, the normal dashpot 2 zeta sqrt(m_eff k_n), N s/m.
pub(super) fn pair_dashpots(pairs: &[Pair], body: &[Body], law: &Law) -> Vec<f64> {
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
pub(super) struct PairForce {
    /// Force on i, N/m (j gets its opposite).
    pub(super) f: [f64; 2],
    pub(super) fn_: f64,
    pub(super) ft: f64,
    /// m, > 0 for a contact.
    pub(super) overlap: f64,
}

/// For each disk, the pairs it belongs to: those where it is i form one run of the list
/// (sorted by i), those where it is j an index list in pair order. The gather reads the
/// first without a branch on the side (which was mispredicted half the time).
#[derive(Debug, Clone, Default)]
pub(super) struct Adjacency {
    /// Pairs `own[d]..own[d + 1]` have i = d.
    pub(super) own: Vec<u32>,
    /// `other[start[d]..start[d + 1]]` are the pairs with j = d.
    pub(super) start: Vec<u32>,
    pub(super) other: Vec<u32>,
    /// Per disk: in free flight until the next list build (`mark_free`); empty when none
    /// may be.
    pub(super) free: Vec<bool>,
}

impl Adjacency {
    pub(super) fn of(pairs: &[Pair], n: usize) -> Self {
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
        Self {
            own,
            start,
            other,
            free: Vec::new(),
        }
    }

    /// Marks the disks in free flight: no pair listed, no live boundary contact, and more
    /// than `margin` (m) from the floor and both walls. The list is rebuilt before any disk
    /// has moved skin / 2 (`BUILD_AT`), so with a margin of at least that no pair, wall or
    /// floor can reach them before. (Not for a scene with a footing, which moves.)
    pub(super) fn mark_free(&mut self, kin: &[Kin], touching: &[u8], domain: &Domain, margin: f64) {
        self.free = kin
            .iter()
            .zip(touching)
            .enumerate()
            .map(|(d, (k, &live))| {
                live == 0
                    && self.own(d).is_empty()
                    && self.other(d).is_empty()
                    && k.x[1] - k.r > margin
                    && k.x[0] - k.r - domain.left() > margin
                    && domain.right() - k.x[0] - k.r > margin
            })
            .collect();
    }

    pub(super) fn own(&self, i: usize) -> std::ops::Range<usize> {
        self.own[i] as usize..self.own[i + 1] as usize
    }

    pub(super) fn other(&self, i: usize) -> &[u32] {
        &self.other[self.start[i] as usize..self.start[i + 1] as usize]
    }
}
