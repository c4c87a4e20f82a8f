//! Many steps in one parallel region without a barrier: each chunk's thread waits only for
//! what it reads from its neighbours, so the threads run up to a step apart and one
//! thread's late step is made up while the other works, instead of being waited for at
//! every step (`region`'s barriers lost 7 % of a pour to such waits, and the heads' phase
//! between them another 4.5 %: `docs/benchmarks/dem.md`).
//!
//! **A step**, chunk t's thread, after s steps of the region:
//! 1. sweep its slots before its first tail (`Layout::tail_of`: the first disk with a pair
//!    into chunk t + 1): they read and write nothing of another chunk;
//! 2. wait until chunk t + 1 has finished its heads of step s (its ghosts hold their state
//!    after s steps), and sweep the rest: the tails read those ghosts and write the pair
//!    forces that chunk t + 1's heads read;
//! 3. tell chunk t + 1 its sweep is done; wait until chunk t - 1's sweep of this step is
//!    done, finish its own heads (`finish_heads`) and write their ghosts;
//! 4. record whether any of its disks flagged a list build in this step, and tell the
//!    others it has completed the step.
//!
//! Nothing is read while it is written: chunk t rewrites its tails' pair forces (2) only
//! after chunk t + 1's heads have read them (that chunk's step s is finished), and chunk
//! t + 1 rewrites its ghosts (3) only after chunk t's tails have read them (chunk t's sweep
//! is done). The locks around the shared parts are therefore never contended; they let
//! the compiler check the sharing.
//!
//! **When it ends.** A thread starts a step only when every chunk has completed the step
//! before the last (for two chunks the waits above have already made sure of it), so it
//! knows every flag up to there: the region ends one step after the first step that
//! flagged a build (which is when `BUILD_AT` has the build), after `n` steps, or one
//! step after the first thread finds the cores held by other processes (`region`). A
//! servo reads the whole footing after every step, so scenes under one keep `region`'s
//! barriers.
//!
//! **Same bits** as the one-step path: each disk's sum and update are the same code on the
//! same values in the same order (tested through `results_do_not_depend_on_the_thread_count`).

use std::sync::RwLock;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use super::flight::Flight;
use super::region::{Contention, Park, PoisonOnPanic, Ran, RegionParts, on_threads, read, write};
use super::sweep::{Chunk, OwnForces, Reads, finish_heads, sweep_chunk};
use super::{DemBackend, PairForce, StepCtx};

/// No step yet: the value of `first_flag` and `bail_after` until one is set.
const NONE: u64 = u64::MAX;

impl DemBackend {
    /// Runs 1 to `n` steps in one region of one thread per chunk (the layout must have two
    /// or more), without a servo (module docs).
    pub(super) fn pipelined(&mut self, n: u64) -> Ran {
        let (parts, layout, adj, ctx) = self.region_parts(n);
        let RegionParts {
            chunks,
            pair_force,
            ghosts,
            dues,
        } = parts;
        let threads = chunks.len();
        // Each chunk's pair forces cut at its first tail's first pair: the part before is
        // its thread's alone, the rest is read by the next chunk's heads too.
        let mut items = Vec::with_capacity(threads);
        let mut tails = Vec::with_capacity(threads);
        for ((t, c), pf) in chunks.into_iter().enumerate().zip(pair_force) {
            let (lo, hi) = pf.split_at_mut(layout.tail_of(t).1);
            items.push((c, lo));
            tails.push(RwLock::new(hi));
        }
        // Per chunk: steps swept, and steps completed (heads finished, flags recorded).
        let swept: Vec<AtomicU64> = (0..threads).map(|_| AtomicU64::new(0)).collect();
        let done: Vec<AtomicU64> = (0..threads).map(|_| AtomicU64::new(0)).collect();
        // The first step (counted from 1) that flagged a build, and the step after which
        // the region gives up its threads.
        let first_flag = AtomicU64::new(NONE);
        let bail_after = AtomicU64::new(NONE);
        let park = Park::default();
        let run = |t: usize, (mut c, lo): (Chunk, &mut [PairForce])| -> Ran {
            let _poison = PoisonOnPanic(&park);
            // Each thread's own build flag and its own copy of the footing.
            let mut ctx = StepCtx {
                due: &dues[t],
                ..ctx.clone()
            };
            let heads = layout.heads_of(t);
            let (tail_slot, tail_pair) = layout.tail_of(t);
            let len = c.kin.len();
            let last = t + 1 == threads;
            let mut s = 0u64;
            let mut contention = Contention::default();
            let mut work_ns = 0u64;
            let mut flight = Flight::default();
            loop {
                if s > 1 {
                    park.wait(|| done.iter().all(|d| d.load(Ordering::SeqCst) >= s - 1));
                }
                let flagged = first_flag.load(Ordering::SeqCst);
                if s == n || (flagged != NONE && s > flagged) {
                    break;
                }
                if s >= bail_after.load(Ordering::SeqCst) {
                    break;
                }
                if flight.ended(s) {
                    flight.begin(&ctx, adj, &mut c, s, n - s);
                }
                // (1) The slots before the first tail.
                let t0 = Instant::now();
                let mut r = Reads {
                    ctx: &ctx,
                    layout,
                    adj,
                    next_ghost: &[],
                    skip: &flight.skip,
                };
                sweep_chunk::<true>(&r, &mut c, lo, 0, 0..tail_slot);
                work_ns += t0.elapsed().as_nanos() as u64;
                // (2) The tails, once the next chunk's heads have their state after s steps.
                if !last {
                    park.wait(|| done[t + 1].load(Ordering::SeqCst) >= s);
                    let t0 = Instant::now();
                    let mut hi = write(&tails[t]);
                    let next = read(&ghosts[t + 1]);
                    r.next_ghost = &next;
                    sweep_chunk::<true>(&r, &mut c, &mut hi, tail_pair, tail_slot..len);
                    work_ns += t0.elapsed().as_nanos() as u64;
                }
                swept[t].store(s + 1, Ordering::SeqCst);
                park.notify();
                // (3) The heads, once the chunk before has swept this step.
                if t > 0 {
                    park.wait(|| swept[t - 1].load(Ordering::SeqCst) > s);
                    let t0 = Instant::now();
                    let before = read(&tails[t - 1]);
                    let own = read(&tails[t]);
                    let mut g = write(&ghosts[t]);
                    let pf = (&before[..], OwnForces { lo: &*lo, hi: &own });
                    finish_heads(&ctx, adj, heads, &mut c, pf, &mut g);
                    work_ns += t0.elapsed().as_nanos() as u64;
                }
                s += 1;
                if let Some((f, _, vz)) = ctx.footing.as_mut() {
                    f.bottom += *vz * ctx.dt;
                }
                // (4) This step's flags, then the step done.
                if flight.flags_build_at(s) | dues[t].swap(false, Ordering::Relaxed) {
                    first_flag.fetch_min(s, Ordering::SeqCst);
                }
                done[t].store(s, Ordering::SeqCst);
                park.notify();
                if t == 0 && contention.held(&park, s) {
                    bail_after.fetch_min(s + 1, Ordering::SeqCst);
                }
            }
            flight.finish(&ctx, &mut c, s);
            Ran {
                steps: s,
                flagged: None,
                stopped: false,
                contended: false,
                footing: ctx.footing.map(|(f, _, vz)| (f, vz)),
                sweep_ns: vec![work_ns],
            }
        };
        let mut ran = on_threads(&park, items, &run);
        // Read after every thread has joined: a flag of the last step may come from any.
        let flagged = first_flag.load(Ordering::SeqCst);
        ran.flagged = (flagged <= ran.steps).then_some(flagged);
        ran.contended = bail_after.load(Ordering::SeqCst) != NONE;
        ran
    }
}
