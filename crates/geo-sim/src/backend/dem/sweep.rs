//! One DEM step on any number of threads: the disks' slots cut into contiguous chunks, one
//! per thread, each swept as on one thread, and the few disks on a chunk's edge finished
//! after them.
//!
//! **The sweep** (one chunk): disk i evaluates its own run of pairs (all with j > i, so both
//! ends still hold the step's start state), adds each force to itself and its opposite to
//! j's accumulator; i's sum is then complete (its j-side pairs came from earlier disks) and
//! i is advanced at once. One pass over memory, and no per-pair force buffer.
//!
//! **Chunks.** Slots are sorted along the cell grid (rows of z), so a pair's j lies within
//! about two rows of its i and a chunk's pairs reach at most into the next chunk. A disk
//! that receives a pair from an earlier chunk is a *head*: its state is read by the
//! earlier chunk's thread while its own thread runs, so no thread advances it or adds to
//! its accumulator. Pairs with a head at either end also write their force to the pair
//! buffer; after the chunks, each head gathers its forces from the buffer and is advanced.
//! Heads are the disks within about two rows of a cut: 72-95 of the Case 1 pour's 5000 disks
//! on 2 threads (2 %).
//!
//! **Determinism.** A disk's sum is the start value (gravity) plus, in pair order, its
//! j-side terms then its own run: the order the sweep adds them in, and the order a head's
//! gather reads them in. Pairs apart add nothing in the sweep and zeros in a gather: a sum
//! from +0 or -m g is unchanged by adding +-0 (round to nearest never makes it -0). So the
//! bits do not depend on the number of chunks (tested on 1, 2 and 3 threads), and one
//! parallel region per step is all the threads wait on (the earlier two passes, pairs then
//! a gather of every disk, woke the pool twice).

use rayon::prelude::*;

use super::{Adjacency, Body, DemBackend, Kin, PairForce, StepCtx, WallState, advance, pair_force};
use crate::backend::dem::neighbours::Pair;

/// How the slots are cut into chunks, for the thread count it was made for.
#[derive(Debug, Clone, Default)]
pub(super) struct Layout {
    threads: usize,
    /// Chunk c holds slots `bounds[c]..bounds[c + 1]` and pairs
    /// `pair_bounds[c]..pair_bounds[c + 1]` (those whose i it holds).
    bounds: Vec<usize>,
    pair_bounds: Vec<usize>,
    /// Per slot: a head (receives a pair from an earlier chunk).
    head: Vec<bool>,
    /// The heads' slots, ascending.
    heads: Vec<usize>,
}

impl Layout {
    /// Cuts `n` slots into at most `threads` chunks of about equal work; fewer when
    /// a pair would reach past the next chunk (a packing narrower than two rows per
    /// chunk), down to one chunk and no heads.
    pub(super) fn new(pairs: &[Pair], adj: &Adjacency, n: usize, threads: usize) -> Self {
        for t in (2..=threads.min(n / 2)).rev() {
            if let Some(l) = Self::cut(pairs, adj, n, t) {
                return Self { threads, ..l };
            }
        }
        Self {
            threads,
            bounds: vec![0, n],
            pair_bounds: vec![0, pairs.len()],
            head: vec![false; n],
            heads: Vec::new(),
        }
    }

    fn cut(pairs: &[Pair], adj: &Adjacency, n: usize, t: usize) -> Option<Self> {
        // Work of slots 0..s: their pairs plus their disks' updates (a pair and an update
        // cost about the same). Pairs alone left the falling top of a pour, many disks and
        // few pairs, to one thread (chunks of 287 and 4713 disks at first contact).
        let work = |s: usize| adj.own[s] as usize + s;
        let total = work(n);
        let mut bounds = vec![0];
        for c in 1..t {
            let want = c * total / t;
            // The first slot whose work reaches `want` (work grows with s).
            let (mut s, mut hi) = (0, n);
            while s < hi {
                let mid = (s + hi) / 2;
                if work(mid) < want {
                    s = mid + 1;
                } else {
                    hi = mid;
                }
            }
            if s <= *bounds.last()? || s >= n {
                return None;
            }
            bounds.push(s);
        }
        bounds.push(n);
        let mut chunk = vec![0u32; n];
        for c in 0..t {
            chunk[bounds[c]..bounds[c + 1]].fill(c as u32);
        }
        let mut head = vec![false; n];
        for p in pairs {
            let (ci, cj) = (chunk[p.i as usize], chunk[p.j as usize]);
            if cj > ci + 1 {
                return None;
            }
            head[p.j as usize] |= cj > ci;
        }
        let heads = (0..n).filter(|&s| head[s]).collect();
        let pair_bounds = bounds.iter().map(|&s| adj.own[s] as usize).collect();
        Some(Self {
            threads: t,
            pair_bounds,
            bounds,
            head,
            heads,
        })
    }

    /// True when made for `threads` threads.
    pub(super) fn fits(&self, threads: usize, n: usize) -> bool {
        self.threads == threads && self.head.len() == n
    }

    /// Number of chunks.
    #[cfg(test)]
    pub(super) fn chunks(&self) -> usize {
        self.bounds.len() - 1
    }

    #[cfg(test)]
    pub(super) fn heads(&self) -> &[usize] {
        &self.heads
    }
}

/// One chunk's share of the state: its slots `start..start + kin.len()` and its disks' own
/// pairs, `pair0..pair0 + pairs.len()`.
struct Chunk<'a> {
    start: usize,
    pair0: usize,
    kin: &'a mut [Kin],
    body: &'a [Body],
    walls: &'a mut [[WallState; 4]],
    touching: &'a mut [u8],
    on_footing: &'a mut [f64],
    acc: &'a mut [[f64; 3]],
    pairs: &'a mut [Pair],
    pair_force: &'a mut [PairForce],
    cn: &'a [f64],
}

/// Cuts `v` into the mutable parts `bounds[k]..bounds[k + 1]` (increasing, from
/// `bounds[0]`, which is v's start).
fn split_at_all<'a, T>(mut v: &'a mut [T], bounds: &[usize]) -> Vec<&'a mut [T]> {
    let mut parts = Vec::with_capacity(bounds.len());
    let mut done = bounds[0];
    for &b in &bounds[1..] {
        let (part, rest) = v.split_at_mut(b - done);
        parts.push(part);
        v = rest;
        done = b;
    }
    parts
}

impl DemBackend {
    /// Advances every disk by one step (module docs).
    pub(super) fn sweep(&mut self) {
        let n = self.kin.len();
        let threads = rayon::current_num_threads();
        if !self.layout.fits(threads, n) {
            self.layout = Layout::new(&self.pairs, &self.adjacency, n, threads);
        }
        if self.acc.len() != n {
            let g = self.gravity;
            self.acc = self.body.iter().map(|b| b.start_sum(g)).collect();
        }
        // The heads' start state, which the chunk before theirs reads while their own
        // chunk's thread advances the rest.
        self.ghost.resize(n, Kin::default());
        for &h in &self.layout.heads {
            self.ghost[h] = self.kin[h];
        }
        let ctx = step_ctx!(self);
        let layout = &self.layout;
        let (bounds, pair_bounds) = (&layout.bounds, &layout.pair_bounds);
        let parts = split_at_all(&mut self.kin, bounds)
            .into_iter()
            .zip(split_at_all(&mut self.walls, bounds))
            .zip(split_at_all(&mut self.touching, bounds))
            .zip(split_at_all(&mut self.on_footing, bounds))
            .zip(split_at_all(&mut self.acc, bounds))
            .zip(split_at_all(&mut self.pairs, pair_bounds))
            .zip(split_at_all(&mut self.pair_force, pair_bounds))
            .enumerate();
        let chunks: Vec<Chunk> = parts
            .map(
                |(c, ((((((kin, walls), touching), on_footing), acc), pairs), pair_force))| Chunk {
                    start: bounds[c],
                    pair0: pair_bounds[c],
                    kin,
                    body: &self.body[bounds[c]..bounds[c + 1]],
                    walls,
                    touching,
                    on_footing,
                    acc,
                    pairs,
                    pair_force,
                    cn: &self.pair_cn[pair_bounds[c]..pair_bounds[c + 1]],
                },
            )
            .collect();
        let (adj, ghost) = (&self.adjacency, &self.ghost);
        if chunks.len() == 1 {
            for c in chunks {
                sweep_chunk::<false>(&ctx, adj, &layout.head, ghost, c);
            }
        } else {
            chunks
                .into_par_iter()
                .for_each(|c| sweep_chunk::<true>(&ctx, adj, &layout.head, ghost, c));
        }
        let pf = &self.pair_force;
        for &h in &layout.heads {
            let b = &self.body[h];
            let mut f = b.start_sum(ctx.g);
            for &q in adj.other(h) {
                let c = &pf[q as usize];
                f[0] -= c.f[0];
                f[1] -= c.f[1];
                f[2] += c.ft;
            }
            for c in &pf[adj.own(h)] {
                f[0] += c.f[0];
                f[1] += c.f[1];
                f[2] += c.ft;
            }
            advance(
                &ctx,
                &mut self.kin[h],
                b,
                &mut self.walls[h],
                &mut self.touching[h],
                &mut self.on_footing[h],
                f,
            );
        }
    }
}

/// The sweep over one chunk: every pair whose i is in it, every disk in it but its heads.
/// `CUT` false: the only chunk, without heads; compiled apart so that its inner loop tests
/// neither heads nor chunk ends (they cost one thread 10 %).
fn sweep_chunk<const CUT: bool>(
    ctx: &StepCtx,
    adj: &Adjacency,
    head: &[bool],
    ghost: &[Kin],
    c: Chunk,
) {
    let (law, dt) = (ctx.law, ctx.dt);
    let end = c.start + c.kin.len();
    for li in 0..c.kin.len() {
        let i = li + c.start;
        let a = c.kin[li];
        let hi = CUT && head[i];
        for q in adj.own(i) {
            let lq = q - c.pair0;
            let p = &mut c.pairs[lq];
            let j = p.j as usize;
            // j > i: still at the step's start, in this chunk or a head of the next.
            let b = if !CUT || j < end {
                &c.kin[j - c.start]
            } else {
                &ghost[j]
            };
            let hj = CUT && head[j];
            // A head's pairs go to the buffer its gather reads; the rest to the sums only
            // (not writing the buffer saved 10-15 % on one thread).
            let mut local = PairForce::default();
            let out = if hi || hj {
                &mut c.pair_force[lq]
            } else {
                &mut local
            };
            if pair_force(&law, dt, &a, b, p, c.cn[lq], out) {
                if !hi {
                    c.acc[li][0] += out.f[0];
                    c.acc[li][1] += out.f[1];
                    c.acc[li][2] += out.ft;
                }
                if !hj {
                    // Not a head: j is in this chunk.
                    let aj = &mut c.acc[j - c.start];
                    aj[0] -= out.f[0];
                    aj[1] -= out.f[1];
                    aj[2] += out.ft;
                }
            }
        }
        if hi {
            continue;
        }
        let b = &c.body[li];
        let f = std::mem::replace(&mut c.acc[li], b.start_sum(ctx.g));
        advance(
            ctx,
            &mut c.kin[li],
            b,
            &mut c.walls[li],
            &mut c.touching[li],
            &mut c.on_footing[li],
            f,
        );
    }
}
