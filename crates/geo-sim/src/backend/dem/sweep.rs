//! One DEM step on any number of threads: the disks' slots cut into contiguous chunks, one
//! per thread, each swept as on one thread, and the few disks on a chunk's edge finished
//! after them.
//!
//! **The sweep** (one chunk): disk i evaluates its own run of pairs (all with j > i, so both
//! ends still hold the step's start state), adds each force to itself and its opposite to
//! j's accumulator; i's sum is then complete (its j-side pairs came from earlier disks) and
//! i is advanced at once. One pass over memory, and no per-pair force buffer. A disk in
//! free flight (no pair listed and no boundary within reach until the next list build:
//! most of a pour's falling cloud) takes `kernel::fly`, the same update without its
//! tests; inside a region the falling ones are moved in blocks of steps instead
//! (`flight`), and the sweep skips them.
//!
//! **Chunks.** Slots are sorted along the cell grid (rows of z), so a pair's j lies within
//! about two rows of its i and a chunk's pairs reach at most into the next chunk. A disk
//! that receives a pair from an earlier chunk is a *head*: its state is read by the
//! earlier chunk's thread while its own thread runs, so no thread advances it or adds to
//! its accumulator. Pairs with a head at either end also write their force to the pair
//! buffer; after the chunks, each head gathers its forces from the buffer and is advanced.
//! Heads are the disks within about two rows of a cut, a few per cent of the disks.
//!
//! **Determinism.** A disk's sum is the start value (gravity) plus, in pair order, its
//! j-side terms then its own run: the order the sweep adds them in, and the order a head's
//! gather reads them in. Pairs apart add nothing in the sweep and zeros in a gather: a sum
//! from +0 or -m g is unchanged by adding +-0 (round to nearest never makes it -0). So the
//! bits do not depend on the number of chunks (tested on 1, 2 and 3 threads). A single
//! step forks the chunks on the pool; longer runs keep one thread per chunk for all the
//! steps up to the next list build (`region`).

use rayon::prelude::*;

use super::{
    Adjacency, Body, DemBackend, Kin, PairForce, StepCtx, WallState, advance, fly, pair_force,
};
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
    pub(super) head: Vec<bool>,
    /// Per slot: a head, or a disk with a pair to a head or into the next chunk; the
    /// others take the sweep's plain path (no head or chunk-end tests per pair).
    edge: Vec<bool>,
    /// The heads' slots, ascending.
    heads: Vec<usize>,
    /// Per chunk, its first *tail* (a disk with a pair into the next chunk) as a slot and
    /// as a pair index, both counted from the chunk's start (its end when it has none):
    /// the part of its sweep that reads the next chunk's ghosts and writes the pair forces
    /// that chunk's heads read starts there (`region`).
    tail_slot: Vec<usize>,
    tail_pair: Vec<usize>,
    /// Per chunk, its estimated work (`work_before`, uncorrected), and the height (m) of
    /// the first disk of each chunk after the first: what `Balance` learns from.
    work: Vec<f64>,
    cut_z: Vec<f64>,
}

/// How much longer than its estimated work each band of the last layout's chunks took to
/// sweep, per unit: the next layout cuts at equal estimated work times this. The count
/// model alone left a pour's threads 10-45 % apart (`docs/benchmarks/dem.md`): the floor
/// chunk's contacts cost more than it says while grains fall, the upper chunk's disks more
/// at rest, for no reason the counts show. The cut never changes the bits, so neither do
/// the timings it learns from.
#[derive(Debug, Clone, Default)]
pub(super) struct Balance {
    /// Heights (m) between the bands, ascending, and one cost per band (ns per unit).
    cut_z: Vec<f64>,
    cost: Vec<f64>,
}

/// A free disk's update (`kernel::fly`) in units of a disk's update (`work_before`): the
/// first 0.1 s of a pour (nine disks in ten flying) took 0.64 of the time on one thread.
const FLY_WORK: f64 = 0.6;

/// Regions shorter than this teach `Balance` nothing (their times are mostly noise).
const BALANCE_MIN_STEPS: u64 = 32;

impl Balance {
    /// The cost factor of a disk at height `z`, m (1 before anything was measured).
    fn factor(&self, z: f64) -> f64 {
        self.cost
            .get(self.cut_z.partition_point(|&c| c <= z))
            .copied()
            .unwrap_or(1.0)
    }

    /// Learns from a region of `steps` steps on `layout`, whose chunk c's sweeps took
    /// `sweep_ns[c]` in all.
    pub(super) fn learn(&mut self, layout: &Layout, sweep_ns: &[u64], steps: u64) {
        if steps < BALANCE_MIN_STEPS || sweep_ns.len() != layout.work.len() {
            return;
        }
        let cost: Vec<f64> = sweep_ns
            .iter()
            .zip(&layout.work)
            .map(|(&ns, &w)| ns as f64 / w.max(1.0))
            .collect();
        if cost.iter().any(|c| !c.is_finite() || *c <= 0.0) {
            return;
        }
        self.cost = cost;
        self.cut_z = layout.cut_z.clone();
    }
}

/// Per slot s, the estimated sweep work of slots 0..s (`work[n]` the total): a disk's
/// update and a touching pair cost about one unit each, a pair apart (a distance test)
/// a fifth, a disk in free flight (`kernel::fly`) `FLY_WORK`: pairs alone would leave the
/// falling top of a pour (many disks, few pairs) to one thread, and pairs without their
/// contacts a compressed bottom more work than the top.
fn work_before(pairs: &[Pair], adj: &Adjacency, kin: &[Kin]) -> Vec<f64> {
    let mut per: Vec<f64> = (0..kin.len())
        .map(|d| {
            if adj.free.get(d) == Some(&true) {
                FLY_WORK
            } else {
                1.0
            }
        })
        .collect();
    for p in pairs {
        let (a, b) = (&kin[p.i as usize], &kin[p.j as usize]);
        let d2 = (b.x[0] - a.x[0]).powi(2) + (b.x[1] - a.x[1]).powi(2);
        per[p.i as usize] += if d2 < (a.r + b.r).powi(2) { 1.0 } else { 0.2 };
    }
    prefix_sums(per)
}

/// `[0, w0, w0 + w1, ...]`.
fn prefix_sums(per: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let per = per.into_iter();
    let mut work = Vec::with_capacity(per.size_hint().0 + 1);
    let mut sum = 0.0;
    work.push(0.0);
    for w in per {
        sum += w;
        work.push(sum);
    }
    work
}

impl Layout {
    /// Cuts `n` slots into at most `threads` chunks of about equal work; fewer when
    /// a pair would reach past the next chunk (a packing narrower than two rows per
    /// chunk), down to one chunk and no heads.
    /// The cut is at equal estimated work times `balance`'s measured cost of its height.
    pub(super) fn new(
        pairs: &[Pair],
        adj: &Adjacency,
        kin: &[Kin],
        threads: usize,
        balance: &Balance,
    ) -> Self {
        let n = kin.len();
        if threads >= 2 && n >= 4 {
            let raw = work_before(pairs, adj, kin);
            let work = prefix_sums(
                raw.windows(2)
                    .zip(kin)
                    .map(|(w, k)| (w[1] - w[0]) * balance.factor(k.x[1])),
            );
            for t in (2..=threads.min(n / 2)).rev() {
                if let Some(mut l) = Self::cut(pairs, adj, &work, t) {
                    l.work = l.bounds.windows(2).map(|b| raw[b[1]] - raw[b[0]]).collect();
                    l.cut_z = l.bounds[1..t].iter().map(|&s| kin[s].x[1]).collect();
                    return Self { threads, ..l };
                }
            }
        }
        Self {
            threads,
            bounds: vec![0, n],
            pair_bounds: vec![0, pairs.len()],
            head: vec![false; n],
            edge: vec![false; n],
            heads: Vec::new(),
            tail_slot: vec![n],
            tail_pair: vec![pairs.len()],
            work: Vec::new(),
            cut_z: Vec::new(),
        }
    }

    fn cut(pairs: &[Pair], adj: &Adjacency, work: &[f64], t: usize) -> Option<Self> {
        let n = work.len() - 1;
        let total = work[n];
        let mut bounds = vec![0];
        for c in 1..t {
            let want = c as f64 * total / t as f64;
            // The first slot whose work reaches `want` (work grows with s).
            let s = work.partition_point(|&w| w < want).min(n);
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
        let mut edge = head.clone();
        let mut first_tail: Vec<usize> = bounds[1..].to_vec();
        for p in pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            edge[i] |= head[j] || chunk[j] != chunk[i];
            if chunk[j] != chunk[i] {
                let f = &mut first_tail[chunk[i] as usize];
                *f = (*f).min(i);
            }
        }
        let heads = (0..n).filter(|&s| head[s]).collect();
        let pair_bounds: Vec<usize> = bounds.iter().map(|&s| adj.own[s] as usize).collect();
        let tail_slot = (0..t).map(|c| first_tail[c] - bounds[c]).collect();
        // (`own` has n + 1 entries: a chunk without a tail ends at its last pair.)
        let tail_pair = (0..t)
            .map(|c| adj.own[first_tail[c]] as usize - pair_bounds[c])
            .collect();
        Some(Self {
            threads: t,
            pair_bounds,
            bounds,
            head,
            edge,
            heads,
            tail_slot,
            tail_pair,
            work: Vec::new(),
            cut_z: Vec::new(),
        })
    }

    /// Number of chunks.
    pub(super) fn chunks(&self) -> usize {
        self.bounds.len() - 1
    }

    /// True when made for `threads` threads.
    pub(super) fn fits(&self, threads: usize, n: usize) -> bool {
        self.threads == threads && self.head.len() == n
    }

    /// The heads of chunk `c`, ascending.
    pub(super) fn heads_of(&self, c: usize) -> &[usize] {
        let (lo, hi) = (self.bounds[c], self.bounds[c + 1]);
        let a = self.heads.partition_point(|&h| h < lo);
        let b = self.heads.partition_point(|&h| h < hi);
        &self.heads[a..b]
    }

    /// Chunk `c`'s first tail, as a slot and as a pair index from the chunk's start.
    pub(super) fn tail_of(&self, c: usize) -> (usize, usize) {
        (self.tail_slot[c], self.tail_pair[c])
    }

    #[cfg(test)]
    pub(super) fn heads(&self) -> &[usize] {
        &self.heads
    }
}

/// One chunk's share of the state: its slots `start..start + kin.len()` and its disks' own
/// pairs from `pair0` (their forces are apart, in `Parts::pair_force`).
pub(super) struct Chunk<'a> {
    pub(super) start: usize,
    pair0: usize,
    pub(super) kin: &'a mut [Kin],
    pub(super) body: &'a [Body],
    walls: &'a mut [[WallState; 4]],
    pub(super) touching: &'a mut [u8],
    pub(super) on_footing: &'a mut [f64],
    acc: &'a mut [[f64; 3]],
    pairs: &'a mut [Pair],
    cn: &'a [f64],
    /// Some of its disks are in free flight (`Adjacency::free`): the sweep tests each.
    pub(super) fly: bool,
}

impl Chunk<'_> {
    /// Advances the chunk's disk `li` by the step from its force sum `f` (`advance`).
    #[inline(always)]
    fn advance(&mut self, ctx: &StepCtx, li: usize, f: [f64; 3]) {
        advance(
            ctx,
            &mut self.kin[li],
            &self.body[li],
            &mut self.walls[li],
            &mut self.touching[li],
            &mut self.on_footing[li],
            f,
        );
    }
}

/// The backend's arrays cut along a layout: per chunk its state, its pairs' force buffer
/// and its heads' ghost copy (apart, because the neighbouring chunks read those two).
pub(super) struct Parts<'a> {
    pub(super) chunks: Vec<Chunk<'a>>,
    pub(super) pair_force: Vec<&'a mut [PairForce]>,
    pub(super) ghost: Vec<&'a mut [Kin]>,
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
    /// Fits the layout, the sums and the heads' ghosts to the present list and thread
    /// count, then cuts the arrays along the layout. The layout comes back beside the
    /// parts, which borrow the rest of the backend, with the step's constants.
    pub(super) fn parts(&mut self) -> (Parts<'_>, &Layout, &Adjacency, StepCtx<'_>) {
        let n = self.kin.len();
        self.chunks_now();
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
        let Self {
            kin,
            body,
            walls,
            touching,
            on_footing,
            acc,
            pairs,
            pair_cn,
            pair_force,
            ghost,
            layout,
            adjacency,
            ..
        } = self;
        let (bounds, pair_bounds) = (&layout.bounds, &layout.pair_bounds);
        let chunks = split_at_all(kin, bounds)
            .into_iter()
            .zip(split_at_all(walls, bounds))
            .zip(split_at_all(touching, bounds))
            .zip(split_at_all(on_footing, bounds))
            .zip(split_at_all(acc, bounds))
            .zip(split_at_all(pairs, pair_bounds))
            .enumerate()
            .map(
                |(c, (((((kin, walls), touching), on_footing), acc), pairs))| Chunk {
                    start: bounds[c],
                    pair0: pair_bounds[c],
                    kin,
                    body: &body[bounds[c]..bounds[c + 1]],
                    walls,
                    touching,
                    on_footing,
                    acc,
                    pairs,
                    cn: &pair_cn[pair_bounds[c]..pair_bounds[c + 1]],
                    fly: adjacency
                        .free
                        .get(bounds[c]..bounds[c + 1])
                        .is_some_and(|f| f.contains(&true)),
                },
            )
            .collect();
        let parts = Parts {
            chunks,
            pair_force: split_at_all(pair_force, pair_bounds),
            ghost: split_at_all(ghost, bounds),
        };
        (parts, layout, adjacency, step_ctx!(self))
    }

    /// The number of chunks of the layout for the present list and thread count (made
    /// anew when either has changed): one while the cores are held by other processes
    /// (`region::SOLO_FOR`).
    pub(super) fn chunks_now(&mut self) -> usize {
        if self
            .solo_until
            .is_some_and(|t| std::time::Instant::now() >= t)
        {
            self.solo_until = None;
        }
        let threads = match self.solo_until {
            Some(_) => 1,
            None => rayon::current_num_threads(),
        };
        let n = self.kin.len();
        if !self.layout.fits(threads, n) {
            self.layout = Layout::new(
                &self.pairs,
                &self.adjacency,
                &self.kin,
                threads,
                &self.balance,
            );
        }
        self.layout.chunks()
    }

    /// Advances every disk by one step (module docs).
    pub(super) fn sweep(&mut self) {
        let (mut parts, layout, adj, ctx) = self.parts();
        if parts.chunks.len() == 1 {
            let r = Reads {
                ctx: &ctx,
                layout,
                adj,
                next_ghost: &[],
                skip: &[],
            };
            let all = 0..parts.chunks[0].kin.len();
            sweep_chunk::<false>(&r, &mut parts.chunks[0], parts.pair_force[0], 0, all);
            return;
        }
        let Parts {
            chunks,
            pair_force,
            ghost,
        } = &mut parts;
        let ghost_of_next = ghost.iter().skip(1).map(|g| &**g).chain([&[][..]]);
        chunks
            .par_iter_mut()
            .zip(pair_force.par_iter_mut())
            .zip(ghost_of_next.collect::<Vec<_>>())
            .for_each(|((c, pf), next_ghost)| {
                let r = Reads {
                    ctx: &ctx,
                    layout,
                    adj,
                    next_ghost,
                    skip: &[],
                };
                let all = 0..c.kin.len();
                sweep_chunk::<true>(&r, c, pf, 0, all)
            });
        for t in 1..chunks.len() {
            let (before, own) = pair_force.split_at_mut(t);
            let pf = (&*before[t - 1], OwnForces::whole(own[0]));
            finish_heads(&ctx, adj, layout.heads_of(t), &mut chunks[t], pf, ghost[t]);
        }
    }
}

/// A chunk's pair forces, held in two parts: the pairs before its first tail (`lo`, which
/// only its own heads read) and from there on (`hi`, which the next chunk's heads read).
pub(super) struct OwnForces<'a> {
    pub(super) lo: &'a [PairForce],
    pub(super) hi: &'a [PairForce],
}

impl<'a> OwnForces<'a> {
    /// All of a chunk's pair forces in one part.
    pub(super) fn whole(all: &'a [PairForce]) -> Self {
        Self { lo: all, hi: &[] }
    }

    /// Pair `lq`, counted from the chunk's first.
    #[inline(always)]
    fn get(&self, lq: usize) -> &PairForce {
        match self.lo.get(lq) {
            Some(p) => p,
            None => &self.hi[lq - self.lo.len()],
        }
    }
}

/// Advances chunk `c`'s heads (slots `heads`), once every chunk has been swept: each sums
/// its forces from the pair buffer of the chunk before (`pf.0`, the part from its first
/// tail on, which ends where this chunk's pairs begin) and its own (`pf.1`), in pair
/// order, and leaves its new state in the chunk's ghost copy for the next step.
pub(super) fn finish_heads(
    ctx: &StepCtx,
    adj: &Adjacency,
    heads: &[usize],
    c: &mut Chunk,
    pf: (&[PairForce], OwnForces),
    ghost: &mut [Kin],
) {
    let (before, own) = pf;
    let own0 = c.pair0;
    let before0 = own0 - before.len();
    for &h in heads {
        let lh = h - c.start;
        let b = &c.body[lh];
        let mut f = b.start_sum(ctx.g);
        for &q in adj.other(h) {
            let q = q as usize;
            let p = if q < own0 {
                &before[q - before0]
            } else {
                own.get(q - own0)
            };
            f[0] -= p.f[0];
            f[1] -= p.f[1];
            f[2] += p.ft;
        }
        for q in adj.own(h) {
            let p = own.get(q - own0);
            f[0] += p.f[0];
            f[1] += p.f[1];
            f[2] += p.ft;
        }
        c.advance(ctx, lh, f);
        ghost[lh] = c.kin[lh];
    }
}

/// The sweep over the chunk's slots `slots` (counted from its start): every pair whose i
/// is one of them, every one of them but the heads. `forces` holds the chunk's pair
/// forces from its pair `f0` on (the whole chunk's, or a part of it that holds those
/// slots' pairs). `CUT` false: the only chunk, without heads. With `CUT`, only the disks
/// on an edge (`Layout::edge`) take the path that tests heads and the chunk's end per
/// pair, which would otherwise cost every pair. The loop is `wide`'s where the step says
/// so (`StepCtx::wide`).
pub(super) fn sweep_chunk<const CUT: bool>(
    r: &Reads,
    c: &mut Chunk,
    forces: &mut [PairForce],
    f0: usize,
    slots: std::ops::Range<usize>,
) {
    #[cfg(target_arch = "x86_64")]
    if r.ctx.wide {
        // SAFETY: `wide` is set only where the processor has every feature that
        // `wide::sweep_disks` is compiled for (`wide::available`).
        #[allow(unsafe_code)]
        unsafe {
            if c.fly {
                wide::sweep_disks::<CUT, true>(r, c, forces, f0, slots);
            } else {
                wide::sweep_disks::<CUT, false>(r, c, forces, f0, slots);
            }
        }
        return;
    }
    // The test for free flight only where some disk flies: it cost the settling pile,
    // which has none, 2-5 % of its step.
    if c.fly {
        sweep_disks::<CUT, true>(r, c, forces, f0, slots);
    } else {
        sweep_disks::<CUT, false>(r, c, forces, f0, slots);
    }
}

/// `sweep_chunk`'s loop (`sweep_body`) as a function of its own, with the attributes given
/// (`wide`'s features); `FLY`: some disks are in free flight. Not inlined: each variant is
/// then compiled as the one loop it is.
macro_rules! loop_fn {
    ($(#[$attr:meta])* $vis:vis fn $name:ident) => {
        #[inline(never)]
        $(#[$attr])*
        $vis fn $name<const CUT: bool, const FLY: bool>(
            r: &Reads,
            c: &mut Chunk,
            forces: &mut [PairForce],
            f0: usize,
            slots: std::ops::Range<usize>,
        ) {
            sweep_body::<CUT, FLY>(r, c, forces, f0, slots)
        }
    };
}
loop_fn!(fn sweep_disks);

/// `sweep_disks` compiled for x86-64-v4 (AVX-512 encodings), chosen at run time: the same
/// operations in the same order, so the same bits (no multiply and add is fused without
/// `mul_add`), with 32 vector registers instead of 16, which spares the loop's spills
/// (`docs/benchmarks/dem.md`, "The sweep compiled for AVX-512, chosen at run time").
#[cfg(target_arch = "x86_64")]
pub(super) mod wide {
    use super::*;

    /// `available` and `sweep_disks` from one list of features.
    macro_rules! compiled_for {
        ($($feature:tt),*) => {
            /// True when this processor has every feature `sweep_disks` is compiled for.
            pub(in super::super) fn available() -> bool {
                true $(&& std::arch::is_x86_feature_detected!($feature))*
            }

            loop_fn!($(#[target_feature(enable = $feature)])* pub(super) fn sweep_disks);
        };
    }

    // x86-64-v4's features.
    compiled_for!(
        "avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl", "avx2", "fma", "bmi1", "bmi2",
        "lzcnt", "popcnt"
    );
}

/// The loop of both `sweep_disks`.
#[inline(always)]
fn sweep_body<const CUT: bool, const FLY: bool>(
    r: &Reads,
    c: &mut Chunk,
    forces: &mut [PairForce],
    f0: usize,
    slots: std::ops::Range<usize>,
) {
    // Within the chunk, so that the compiler drops its bounds checks (4 % of a step).
    let slots = slots.start..slots.end.min(c.kin.len());
    for li in slots {
        let i = li + c.start;
        if FLY && r.adj.free[i] {
            if r.skip.get(li) != Some(&true) {
                fly(r.ctx, &mut c.kin[li], &c.body[li], &mut c.on_footing[li]);
            }
            continue;
        }
        if CUT && r.layout.edge[i] {
            disk_pairs::<true>(r, c, forces, f0, li);
            if r.layout.head[i] {
                continue;
            }
        } else {
            disk_pairs::<false>(r, c, forces, f0, li);
        }
        let f = std::mem::replace(&mut c.acc[li], c.body[li].start_sum(r.ctx.g));
        c.advance(r.ctx, li, f);
    }
}

/// What a chunk's sweep reads besides the chunk: the step's constants, the cut, the
/// list's index and the ghosts of the next chunk's heads (empty for the last chunk).
#[derive(Clone, Copy)]
pub(super) struct Reads<'a> {
    pub(super) ctx: &'a StepCtx<'a>,
    pub(super) layout: &'a Layout,
    pub(super) adj: &'a Adjacency,
    pub(super) next_ghost: &'a [Kin],
    /// Per slot of the chunk: a free disk that `flight::Flight` moves in blocks of steps
    /// (empty: none).
    pub(super) skip: &'a [bool],
}

/// Disk `li`'s own pairs into the sums. `EDGE`: it or a partner may be a head, and a
/// partner may lie in the next chunk (read through its ghost). `forces` starts at the
/// chunk's pair `f0`.
#[inline(always)]
fn disk_pairs<const EDGE: bool>(
    r: &Reads,
    c: &mut Chunk,
    forces: &mut [PairForce],
    f0: usize,
    li: usize,
) {
    let Reads {
        ctx,
        layout,
        adj,
        next_ghost,
        ..
    } = *r;
    let (law, dt) = (ctx.law, ctx.dt);
    let end = c.start + c.kin.len();
    let i = li + c.start;
    let a = c.kin[li];
    let hi = EDGE && layout.head[i];
    for q in adj.own(i) {
        let lq = q - c.pair0;
        let p = &mut c.pairs[lq];
        let j = p.j as usize;
        // j > i: still at the step's start, in this chunk or a head of the next.
        let b = if !EDGE || j < end {
            &c.kin[j - c.start]
        } else {
            &next_ghost[j - end]
        };
        let hj = EDGE && layout.head[j];
        // A head's pairs go to the buffer its gather reads; the rest to the sums only
        // (not writing the buffer saved 10-15 % on one thread).
        let mut local = PairForce::default();
        let out = if hi || hj {
            &mut forces[lq - f0]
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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` touching disks in a chain along x (radius 0.5, centres 1 apart): pairs (i, i+1),
    /// and optionally one long pair from 0 to `far`.
    fn chain(n: usize, far: Option<u32>) -> (Vec<Kin>, Vec<Pair>) {
        let kin = (0..n)
            .map(|i| Kin {
                x: [i as f64 * 0.99, 0.0],
                r: 0.5,
                ..Kin::default()
            })
            .collect();
        let mut pairs: Vec<Pair> = (0..n as u32 - 1)
            .map(|i| Pair {
                i,
                j: i + 1,
                us: 0.0,
            })
            .collect();
        if let Some(j) = far {
            pairs.push(Pair { i: 0, j, us: 0.0 });
            pairs.sort_by_key(|p| (p.i, p.j));
        }
        (kin, pairs)
    }

    #[test]
    fn chunks_cover_the_slots_at_equal_work_and_mark_the_heads() {
        let (kin, pairs) = chain(100, None);
        let adj = Adjacency::of(&pairs, kin.len());
        let l = Layout::new(&pairs, &adj, &kin, 2, &Balance::default());
        assert_eq!(l.chunks(), 2);
        // Work per slot is 1 (the disk) + 1 (its touching pair), the last disk 1: the cut
        // is in the middle, and the first disk of the second chunk is its only head.
        assert_eq!(l.bounds, vec![0, 50, 100]);
        assert_eq!(l.heads(), &[50]);
        assert!(l.edge[49] && l.edge[50] && !l.edge[10] && !l.edge[90]);
        assert_eq!(l.pair_bounds, vec![0, 50, 99]);
        // Three chunks: two cuts, two heads.
        let l3 = Layout::new(&pairs, &adj, &kin, 3, &Balance::default());
        assert_eq!((l3.chunks(), l3.heads().len()), (3, 2));
    }

    /// A chunk that swept twice as slowly per unit of estimated work gets less of it at
    /// the next cut, which then equalises the measured times; a short region is ignored.
    #[test]
    fn the_cut_follows_the_measured_sweep_times() {
        // The chain stood up along z, so that the bands are heights.
        let (mut kin, pairs) = chain(100, None);
        for k in &mut kin {
            k.x = [0.0, k.x[0]];
        }
        let adj = Adjacency::of(&pairs, kin.len());
        let l = Layout::new(&pairs, &adj, &kin, 2, &Balance::default());
        assert_eq!(
            (l.bounds.clone(), l.work.clone()),
            (vec![0, 50, 100], vec![100.0, 99.0])
        );
        let mut balance = Balance::default();
        balance.learn(&l, &[100_000, 198_000], BALANCE_MIN_STEPS - 1);
        assert!(balance.cost.is_empty());
        balance.learn(&l, &[100_000, 198_000], BALANCE_MIN_STEPS);
        let next = Layout::new(&pairs, &adj, &kin, 2, &balance);
        // Slots 0..50 cost 2 units at 1 each, the rest 2 units at 2 (the last 1 unit): the
        // measured halves are 100 and 198, so the cut moves to 63 (152 against 146).
        assert_eq!(next.bounds, vec![0, 63, 100]);
        assert!(next.head[63] && next.heads().len() == 1);
    }

    #[test]
    fn a_pair_reaching_past_the_next_chunk_means_fewer_chunks() {
        // A pair from slot 0 to slot 60 skips the second of three chunks: three cannot be
        // cut, two can (60 lies in the next chunk).
        let (kin, pairs) = chain(90, Some(60));
        let adj = Adjacency::of(&pairs, kin.len());
        let l = Layout::new(&pairs, &adj, &kin, 3, &Balance::default());
        assert_eq!(l.chunks(), 2, "{:?}", l.bounds);
        assert!(l.head[60]);
        // One thread: one chunk, no heads.
        let one = Layout::new(&pairs, &adj, &kin, 1, &Balance::default());
        assert_eq!((one.chunks(), one.heads().len()), (1, 0));
    }
}
