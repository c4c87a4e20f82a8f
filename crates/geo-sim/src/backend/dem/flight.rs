//! Free disks moved in blocks of steps inside a region (`region`), not one step at a time in
//! the sweep.
//!
//! A free disk (`Adjacency::mark_free`) falling with a settled sign of its local damping
//! (its on-step velocity below zero, so `kernel::fly` damps gravity the same way every step)
//! gains the same velocity increment every step. Its thread moves all such disks of its
//! chunk up to `BLOCK` steps ahead at once, in one tight loop over their positions and
//! velocities (the same additions in the same order, so the same bits), and the sweep skips
//! them meanwhile: nothing reads a free disk during a region. The block stops at the step
//! at which the first of them has moved past the list's build limit (`BUILD_AT`), and the
//! thread flags the build at that step, as the update would have. A region that ends
//! inside a block (another disk's build, the servo, the cores taken) moves them again from
//! the block's start by the steps it ran.

use super::kernel::{fly_increment, past_build_limit};
use super::sweep::Chunk;
use super::{Adjacency, StepCtx};

/// Steps a block runs at most: long enough to pay its setup, short enough that a region
/// ending inside it redoes little.
const BLOCK: u64 = 64;

/// One thread's free disks of its chunk and the block they are in.
#[derive(Default)]
pub(super) struct Flight {
    /// Per slot of the chunk: moved by the block (what `Reads::skip` hands the sweep).
    pub(super) skip: Vec<bool>,
    /// The block's disks: slot in the chunk, state at the block's start (x, z, vx, vz),
    /// z velocity increment per step, centre at the list build.
    slots: Vec<usize>,
    start: Vec<[f64; 4]>,
    inc: Vec<f64>,
    built: Vec<[f64; 2]>,
    /// The block's first and last step (region steps), and whether its last step flags a
    /// list build.
    from: u64,
    to: u64,
    flags_build: bool,
}

impl Flight {
    /// True when the block is over by region step `k`: the next starts there.
    pub(super) fn ended(&self, k: u64) -> bool {
        k >= self.to
    }

    /// True when step `k` (counted from 1) is the block's last and flags a list build.
    pub(super) fn flags_build_at(&self, k: u64) -> bool {
        self.flags_build && k == self.to
    }

    /// Starts a block at region step `k` with `left` steps left in the region: picks the
    /// chunk's free disks whose damping sign is settled, and moves them to the block's end.
    pub(super) fn begin(
        &mut self,
        ctx: &StepCtx,
        adj: &Adjacency,
        c: &mut Chunk,
        k: u64,
        left: u64,
    ) {
        self.slots.clear();
        self.start.clear();
        self.inc.clear();
        self.built.clear();
        self.skip.clear();
        self.from = k;
        if !c.fly {
            // No free disk in the chunk until the next list build: no blocks.
            (self.to, self.flags_build) = (u64::MAX, false);
            return;
        }
        self.skip.resize(c.kin.len(), false);
        for li in 0..c.kin.len() {
            if !adj.free[c.start + li] {
                continue;
            }
            let (kin, body) = (&c.kin[li], &c.body[li]);
            if let Some(inc) = fly_increment(ctx, kin, body) {
                self.skip[li] = true;
                self.slots.push(li);
                self.start.push([kin.x[0], kin.x[1], kin.v[0], kin.v[1]]);
                self.inc.push(inc);
                self.built.push(body.x_at_build);
            }
        }
        let (steps, flags) = self.run(ctx, c, BLOCK.min(left), true);
        self.to = k + steps;
        self.flags_build = flags;
    }

    /// At the region's end after step `k`: the block's disks to that step.
    pub(super) fn finish(&mut self, ctx: &StepCtx, c: &mut Chunk, k: u64) {
        if k < self.to && !self.slots.is_empty() {
            self.run(ctx, c, k - self.from, false);
        }
    }

    /// Moves the block's disks from its start by up to `steps` steps into the chunk,
    /// stopping after the first step at which one has moved past the build limit
    /// when `stop` (the steps run and whether it stopped so).
    fn run(&self, ctx: &StepCtx, c: &mut Chunk, steps: u64, stop: bool) -> (u64, bool) {
        if self.slots.is_empty() {
            return (steps, false);
        }
        let dt = ctx.dt;
        let mut s: Vec<[f64; 4]> = self.start.clone();
        let mut done = 0;
        let mut flags = false;
        while done < steps {
            // `kernel::fly`'s operations: v_z += its increment, then x += dt v.
            let mut due = false;
            for ((d, inc), b) in s.iter_mut().zip(&self.inc).zip(&self.built) {
                d[2] += 0.0;
                d[3] += inc;
                d[0] += dt * d[2];
                d[1] += dt * d[3];
                due |= past_build_limit(ctx, [d[0], d[1]], *b);
            }
            done += 1;
            if stop && due {
                flags = true;
                break;
            }
        }
        for (&li, d) in self.slots.iter().zip(&s) {
            let k = &mut c.kin[li];
            (k.x, k.v) = ([d[0], d[1]], [d[2], d[3]]);
            if done > 0 {
                // What `fly` does to them every step, once is the same.
                if ctx.rotations {
                    k.omega += 0.0;
                }
                c.on_footing[li] = 0.0;
            }
        }
        (done, flags)
    }
}
