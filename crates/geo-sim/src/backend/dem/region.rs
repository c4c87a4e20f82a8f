//! Many steps in one parallel region: one thread per chunk for all the steps between two
//! list builds, with two barriers per step, instead of a fork and join of the pool per step.
//! Regions under a servo run here; the others run without barriers (`pipeline`), with
//! this module's waits (`Park`), thread spawn and contention rule.
//!
//! **Why.** A fork and join of the pool per step (waking the idle worker, stealing its
//! chunk, the caller's wait) costs a good part of a step of ~100 us, and on a virtual
//! machine a sleeping worker's core halts and wakes slowly (`SPIN_FOR`); the measurements
//! are in `docs/benchmarks/dem.md`. A barrier that spins meets the other thread within a
//! microsecond; it yields the core as it spins and sleeps after 2 ms, so that an
//! oversubscribed machine (tests beside each other) still progresses. When its waits sleep
//! (`CONTENDED_SLEEPS`), other processes hold the cores and each step waits for the
//! scheduler: the region ends and the backend steps on one thread for a while (`SOLO_FOR`),
//! with the same bits.
//!
//! **A step in the region**, chunk t's thread: (1) sweep chunk t (`sweep_chunk`, the same
//! code as the one-step path); barrier; (2) finish chunk t's heads (`finish_heads`: their
//! sums read the pair buffers of chunks t - 1 and t, and their new state goes to chunk t's
//! ghost copy, which chunk t - 1 reads in the next sweep); barrier, which also tells every
//! thread whether any disk flagged a list build. Under a load servo (Case 2,
//! `Backend::step_servo`) each chunk also leaves its footing terms for the first thread,
//! which sums them in slot order, calls the servo and passes its velocity on through a
//! third barrier. Each thread moves its chunk's falling free disks in blocks of steps
//! (`flight`), flagging the build at the step the first of them is due for one. The region
//! ends one step after a step that flags a build (`BUILD_AT`), after a step that the servo
//! stops, or after `n` steps; the caller rebuilds when the build is due and opens the next
//! one. The two shared buffers (pair forces and ghosts) sit behind one lock per chunk,
//! which the barriers leave uncontended (a lock is taken and released inside a phase,
//! never held across a barrier), so the sharing is checked by the compiler and costs four
//! uncontended lock pairs per step.
//!
//! **Same bits** as the one-step path: each disk's sum and update are the same code on the
//! same values in the same order, and the footing's position advances by the same
//! additions (tested through `results_do_not_depend_on_the_thread_count`).
//!
//! The threads are the process's own (`std::thread::scope`), not the pool's: a region's
//! threads must all run at once, which a pool whose other workers are busy (an ensemble)
//! does not promise, and a barrier would then wait for a task queued behind itself. The
//! spawn (~20-50 us) is paid once per list build (every 200-500 steps in a pour). A pool of
//! more threads than cores forks per step instead (`DemBackend::region_threads`): a barrier
//! waits for the slowest thread every step, and with more threads than cores some thread
//! is always off its core.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{
    Condvar, Mutex, MutexGuard, PoisonError, RwLock, RwLockReadGuard, RwLockWriteGuard,
};
use std::time::{Duration, Instant};

use geo_core::Footing;

use super::flight::Flight;
use super::sweep::{Chunk, Layout, OwnForces, Parts, Reads, finish_heads, sweep_chunk};
use super::{Adjacency, DemBackend, FOOTING_BIT, Kin, PairForce, StepCtx, footing_load};
use crate::backend::{FootingReading, ServoFn};

/// How long a barrier wait spins (yielding the core every few microseconds, so that a
/// thread of the region waiting for it on an oversubscribed machine gets to run) before it
/// sleeps. Long: a virtual core that sleeps halts, and on a busy host waking it again
/// takes far longer than a step (`docs/benchmarks/dem.md`).
const SPIN_FOR: Duration = Duration::from_millis(2);

/// Barrier waits that sleep within `CONTENDED_WINDOW` steps before a region ends and the
/// backend steps on one thread for `SOLO_FOR`. With the cores held by other processes, a
/// thread that waits for its partner waits for the scheduler to run it, nearly every step:
/// the first 0.1 s of the Case 1 pour took 48 s on two threads beside two busy loops, 2.6 s
/// on one (`docs/benchmarks/dem.md`). On an otherwise idle shared machine the host's own
/// preemptions make a wait sleep a few times in thousands of steps, which is no reason to
/// give a thread up: a count over the whole region ended five regions of one quiet pour.
/// The results are the same bits on any number of threads, so the switch changes nothing
/// else.
const CONTENDED_SLEEPS: usize = 8;

/// Steps over which `CONTENDED_SLEEPS` are counted.
const CONTENDED_WINDOW: u64 = 64;

/// How long a backend whose region found the cores held steps on one thread before it
/// tries two again.
pub(super) const SOLO_FOR: Duration = Duration::from_secs(1);

/// How a region's threads wait for each other: spin, yielding the core every few
/// microseconds, for `SPIN_FOR`, then sleep on a condition variable until a thread that
/// changed what they wait for calls `notify`. A panic in one thread (`PoisonOnPanic`)
/// releases the others.
#[derive(Default)]
pub(super) struct Park {
    /// Set when a thread of the region panicked: the others stop waiting for it.
    poisoned: AtomicBool,
    /// Threads asleep on `wake`; `notify` takes `lock` only when some are.
    sleepers: AtomicUsize,
    /// Waits that went to sleep so far: each waited `SPIN_FOR` for a thread that a step
    /// keeps busy for about 0.1 ms, so some other process holds the cores.
    slept: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
}

impl Park {
    /// Returns once `ready()` holds. What it reads must be stored with `SeqCst` before the
    /// storing thread calls `notify`: either a sleeper sees it before it sleeps, or
    /// `notify` sees the sleeper counted and wakes it under the lock.
    pub(super) fn wait(&self, ready: impl Fn() -> bool) {
        let start = Instant::now();
        let mut spins = 0u32;
        while !ready() {
            self.check_poison();
            spins += 1;
            std::hint::spin_loop();
            if spins.is_multiple_of(64) {
                if start.elapsed() > SPIN_FOR {
                    self.sleep_until(&ready);
                    return;
                }
                std::thread::yield_now();
            }
        }
    }

    fn sleep_until(&self, ready: &impl Fn() -> bool) {
        self.slept.fetch_add(1, Ordering::Relaxed);
        let mut l = self.lock.lock().unwrap_or_else(PoisonError::into_inner);
        self.sleepers.fetch_add(1, Ordering::SeqCst);
        while !ready() {
            self.check_poison();
            // Timed: a poisoning thread does not notify.
            l = self
                .wake
                .wait_timeout(l, Duration::from_millis(1))
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
        self.sleepers.fetch_sub(1, Ordering::SeqCst);
    }

    /// Wakes the sleepers after a `SeqCst` store of what they wait for.
    pub(super) fn notify(&self) {
        if self.sleepers.load(Ordering::SeqCst) > 0 {
            let _l = self.lock.lock().unwrap_or_else(PoisonError::into_inner);
            self.wake.notify_all();
        }
    }

    fn check_poison(&self) {
        if self.poisoned.load(Ordering::Relaxed) {
            panic!("a thread of the DEM's parallel region panicked");
        }
    }
}

/// A reusable barrier for a region's threads that combines one flag per wait (the OR over
/// the threads, the same answer to each).
struct SpinBarrier {
    threads: usize,
    arrived: AtomicUsize,
    generation: AtomicUsize,
    /// The flag of wait g in `flags[g % 2]`: the other slot is cleared for the next wait
    /// only by its last arrival, once every thread has read this one.
    flags: [AtomicBool; 2],
    park: Park,
}

impl SpinBarrier {
    fn new(threads: usize) -> Self {
        Self {
            threads,
            arrived: AtomicUsize::new(0),
            generation: AtomicUsize::new(0),
            flags: [AtomicBool::new(false), AtomicBool::new(false)],
            park: Park::default(),
        }
    }

    /// Waits for every thread; true when any of them passed `flag` true.
    fn wait(&self, flag: bool) -> bool {
        let g = self.generation.load(Ordering::SeqCst);
        if flag {
            self.flags[g % 2].store(true, Ordering::Relaxed);
        }
        // AcqRel: the last arrival sees every flag stored before an arrival.
        if self.arrived.fetch_add(1, Ordering::AcqRel) + 1 == self.threads {
            self.arrived.store(0, Ordering::Relaxed);
            self.flags[(g + 1) % 2].store(false, Ordering::Relaxed);
            self.generation.store(g + 1, Ordering::SeqCst);
            self.park.notify();
        } else {
            self.park
                .wait(|| self.generation.load(Ordering::SeqCst) != g);
        }
        self.flags[g % 2].load(Ordering::Relaxed)
    }
}

/// Poisons the park when its thread unwinds, so that the others do not wait forever.
pub(super) struct PoisonOnPanic<'a>(pub(super) &'a Park);

impl Drop for PoisonOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.poisoned.store(true, Ordering::Relaxed);
        }
    }
}

/// The contention rule of the first thread of a region: the sleeps of its `Park` counted
/// over windows of `CONTENDED_WINDOW` steps.
#[derive(Default)]
pub(super) struct Contention {
    /// The sleeps counted before the present window.
    slept_before: usize,
}

impl Contention {
    /// After `steps` steps of the region: true when `CONTENDED_SLEEPS` waits have slept
    /// in the present window (other processes hold the cores).
    pub(super) fn held(&mut self, park: &Park, steps: u64) -> bool {
        let slept = park.slept.load(Ordering::Relaxed);
        let held = slept - self.slept_before >= CONTENDED_SLEEPS;
        if steps.is_multiple_of(CONTENDED_WINDOW) {
            self.slept_before = slept;
        }
        held
    }
}

/// What a region's threads share, cut for them: the chunks, their pair forces, the heads'
/// ghosts behind one lock per chunk (which the waits leave uncontended), and one build
/// flag per thread.
pub(super) struct RegionParts<'a> {
    pub(super) chunks: Vec<Chunk<'a>>,
    pub(super) pair_force: Vec<&'a mut [PairForce]>,
    pub(super) ghosts: Vec<RwLock<&'a mut [Kin]>>,
    pub(super) dues: Vec<AtomicBool>,
}

impl DemBackend {
    /// `parts`, cut for a region of `n` steps on two or more chunks.
    pub(super) fn region_parts(
        &mut self,
        n: u64,
    ) -> (RegionParts<'_>, &Layout, &Adjacency, StepCtx<'_>) {
        let (parts, layout, adj, ctx) = self.parts();
        let Parts {
            chunks,
            pair_force,
            ghost,
        } = parts;
        debug_assert!(chunks.len() > 1 && n > 0);
        let dues = chunks.iter().map(|_| AtomicBool::new(false)).collect();
        let parts = RegionParts {
            chunks,
            pair_force,
            ghosts: ghost.into_iter().map(RwLock::new).collect(),
            dues,
        };
        (parts, layout, adj, ctx)
    }
}

/// Runs `run(t, item)` for each of `items` on a thread of its own (the first on this
/// one) and returns the first thread's answer with every thread's sweep times in order.
pub(super) fn on_threads<T: Send>(
    park: &Park,
    items: Vec<T>,
    run: &(impl Fn(usize, T) -> Ran + Sync),
) -> Ran {
    std::thread::scope(|s| {
        // A spawn that fails (panics) must not leave the threads spawned before it
        // waiting for this one.
        let _poison = PoisonOnPanic(park);
        let mut items = items.into_iter();
        let first = items.next();
        let others: Vec<_> = items
            .enumerate()
            .map(|(t, c)| s.spawn(move || run(t + 1, c)))
            .collect();
        let mut mine = first.map(|c| run(0, c)).unwrap_or(Ran {
            steps: 0,
            flagged: None,
            stopped: false,
            contended: false,
            footing: None,
            sweep_ns: Vec::new(),
        });
        // The other chunks' sweep times after this thread's, in chunk order.
        for h in others {
            match h.join() {
                Ok(r) => mine.sweep_ns.extend(r.sweep_ns),
                Err(e) => std::panic::resume_unwind(e),
            }
        }
        mine
    })
}

// A poisoned lock means a panic in another thread of the region, which the scope
// re-raises; the data are not read after it.
pub(super) fn read<'a, T>(l: &'a RwLock<T>) -> RwLockReadGuard<'a, T> {
    l.read().unwrap_or_else(PoisonError::into_inner)
}

pub(super) fn write<'a, T>(l: &'a RwLock<T>) -> RwLockWriteGuard<'a, T> {
    l.write().unwrap_or_else(PoisonError::into_inner)
}

fn lock<T>(l: &Mutex<T>) -> MutexGuard<'_, T> {
    l.lock().unwrap_or_else(PoisonError::into_inner)
}

/// What a region ran: its steps, whether a list build is due after them, whether the
/// servo stopped it, whether it gave up its threads to a machine whose cores other
/// processes hold (`CONTENDED_SLEEPS` in a window), and the footing (geometry, velocity) as the last
/// step left it.
pub(super) struct Ran {
    pub(super) steps: u64,
    /// The first of its steps (counted from 1) that flagged a list build, if any: the
    /// region ends one step after it (`BUILD_AT`).
    pub(super) flagged: Option<u64>,
    pub(super) stopped: bool,
    pub(super) contended: bool,
    pub(super) footing: Option<(Footing, f64)>,
    /// Per chunk, its thread's time in the sweeps, ns (what `sweep::Balance` learns from).
    pub(super) sweep_ns: Vec<u64>,
}

/// A chunk's footing reaction terms after a step, in slot order (its nonzero `on_footing`
/// values), and its disks touching the footing: what the servo's thread sums.
#[derive(Default)]
struct OnFooting {
    values: Vec<f64>,
    touching: usize,
}

impl DemBackend {
    /// Runs 1 to `n` steps in one region of one thread per chunk (the layout must have two
    /// or more), ending one step after the first step that flags a list build or after the
    /// step after which `servo` (called on this thread after every step, as
    /// `Backend::step_servo` does) returns None.
    pub(super) fn region(&mut self, n: u64, servo: Option<&mut ServoFn>) -> Ran {
        let time0 = self.time;
        let (parts, layout, adj, ctx) = self.region_parts(n);
        let RegionParts {
            chunks,
            pair_force,
            ghosts,
            dues,
        } = parts;
        let threads = chunks.len();
        let forces: Vec<RwLock<&mut [PairForce]>> =
            pair_force.into_iter().map(RwLock::new).collect();
        let barrier = SpinBarrier::new(threads);
        let servo = servo.filter(|_| ctx.footing.is_some()).map(Mutex::new);
        let on_footing: Vec<Mutex<OnFooting>> = (0..threads).map(|_| Mutex::default()).collect();
        // The servo's next footing velocity (f64 bits), set between the step's second and
        // third barriers.
        let next_vz = AtomicU64::new(0);
        let run = |t: usize, mut c: Chunk| -> Ran {
            let _poison = PoisonOnPanic(&barrier.park);
            // Each thread's own build flag and its own copy of the footing.
            let mut ctx = StepCtx {
                due: &dues[t],
                ..ctx.clone()
            };
            let heads = layout.heads_of(t);
            let (mut k, mut time): (u64, f64) = (0, time0);
            let mut contention = Contention::default();
            let mut sweep_ns = 0u64;
            let mut flight = Flight::default();
            let mut flagged = None;
            loop {
                if flight.ended(k) {
                    flight.begin(&ctx, adj, &mut c, k, n - k);
                }
                {
                    let mut own = write(&forces[t]);
                    let next = ghosts.get(t + 1).map(read);
                    let next_ghost: &[Kin] = next.as_ref().map_or(&[], |g| &g[..]);
                    let r = Reads {
                        ctx: &ctx,
                        layout,
                        adj,
                        next_ghost,
                        skip: &flight.skip,
                    };
                    let t0 = Instant::now();
                    let all = 0..c.kin.len();
                    sweep_chunk::<true>(&r, &mut c, &mut own, 0, all);
                    sweep_ns += t0.elapsed().as_nanos() as u64;
                }
                // The first thread alone decides, and the barrier tells every thread.
                let bail = t == 0 && contention.held(&barrier.park, k + 1);
                let contended = barrier.wait(bail);
                if t > 0 {
                    let (before, own) = (read(&forces[t - 1]), read(&forces[t]));
                    let mut g = write(&ghosts[t]);
                    let pf = (&before[..], OwnForces::whole(&own));
                    finish_heads(&ctx, adj, heads, &mut c, pf, &mut g);
                }
                k += 1;
                time += ctx.dt;
                if let Some((f, _, vz)) = ctx.footing.as_mut() {
                    f.bottom += *vz * ctx.dt;
                }
                if servo.is_some() {
                    let mut mine = lock(&on_footing[t]);
                    mine.values.clear();
                    mine.values
                        .extend(c.on_footing.iter().copied().filter(|&f| f != 0.0));
                    mine.touching = c.touching.iter().filter(|&&b| b & FOOTING_BIT != 0).count();
                }
                if flight.flags_build_at(k) {
                    dues[t].store(true, Ordering::Relaxed);
                }
                if barrier.wait(dues[t].swap(false, Ordering::Relaxed)) && flagged.is_none() {
                    flagged = Some(k);
                }
                let mut stopped = false;
                if let Some(servo) = &servo {
                    if t == 0 {
                        // Every chunk's terms, in slot order: the one-sweep path's sum.
                        let parts: Vec<_> = on_footing.iter().map(lock).collect();
                        let load =
                            footing_load(parts.iter().flat_map(|p| p.values.iter().copied()));
                        let contacts = parts.iter().map(|p| p.touching).sum();
                        drop(parts);
                        // (The servo is only kept with a footing: never None here.)
                        let next = ctx.footing.and_then(|(geometry, _, _)| {
                            let r = FootingReading {
                                geometry,
                                load,
                                contacts,
                            };
                            (lock(servo))(&r, time)
                        });
                        next_vz.store(next.unwrap_or(f64::NAN).to_bits(), Ordering::Relaxed);
                        stopped = barrier.wait(next.is_none());
                    } else {
                        stopped = barrier.wait(false);
                    }
                    if !stopped && let Some((_, _, vz)) = ctx.footing.as_mut() {
                        *vz = f64::from_bits(next_vz.load(Ordering::Relaxed));
                    }
                }
                let built = flagged.is_some_and(|f| k > f);
                if built || stopped || contended || k == n {
                    flight.finish(&ctx, &mut c, k);
                    return Ran {
                        steps: k,
                        flagged,
                        stopped,
                        contended,
                        footing: ctx.footing.map(|(f, _, vz)| (f, vz)),
                        sweep_ns: vec![sweep_ns],
                    };
                }
            }
        };
        on_threads(&barrier.park, chunks, &run)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every thread gets the OR of the flags of each wait, wait after wait, whichever
    /// thread arrives last.
    #[test]
    fn the_barrier_combines_each_waits_flags() {
        let barrier = SpinBarrier::new(3);
        let seen: Vec<Vec<bool>> = std::thread::scope(|s| {
            let hs: Vec<_> = (0..3)
                .map(|t| {
                    let b = &barrier;
                    s.spawn(move || {
                        (0..200)
                            .map(|w: usize| {
                                if (w + t).is_multiple_of(7) {
                                    std::thread::yield_now();
                                }
                                // Wait w is flagged by thread w % 3 when w % 4 == 0.
                                b.wait(w.is_multiple_of(4) && w % 3 == t)
                            })
                            .collect()
                    })
                })
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let want: Vec<bool> = (0..200).map(|w: usize| w.is_multiple_of(4)).collect();
        for s in &seen {
            assert_eq!(s, &want);
        }
    }

    /// A wait for a thread later than `SPIN_FOR` sleeps, and is counted: what tells a
    /// region that other processes hold the cores.
    #[test]
    fn a_late_thread_is_counted_as_a_sleep() {
        let barrier = SpinBarrier::new(2);
        std::thread::scope(|s| {
            s.spawn(|| {
                std::thread::sleep(SPIN_FOR * 10);
                barrier.wait(false);
            });
            barrier.wait(false);
        });
        assert_eq!(barrier.park.slept.load(Ordering::Relaxed), 1);
    }

    /// A thread that panics inside the region does not leave the others waiting.
    #[test]
    fn a_panic_releases_the_other_threads() {
        let barrier = SpinBarrier::new(2);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            std::thread::scope(|s| {
                s.spawn(|| {
                    let _p = PoisonOnPanic(&barrier.park);
                    panic!("boom");
                });
                let _p = PoisonOnPanic(&barrier.park);
                barrier.wait(false);
            })
        }));
        assert!(r.is_err());
    }
}
