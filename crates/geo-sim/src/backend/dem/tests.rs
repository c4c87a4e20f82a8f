//! The DEM's own tests: the law against a head-on collision, the step limit, the
//! stiffness scale, bit-identical results on any number of threads.

use super::*;
use crate::generate::pour_cloud;

fn scene(extra: &[&str]) -> SimConfig {
    let text = "[particles]\ncount = 2\ndiameter = 0.01\ndensity = 2600\n\
                youngs_modulus = 1e7\nfriction_angle = 0.5235987755982988\n\
                [domain]\nwidth = 0.2\n[backend]\nkind = \"dem\"\n";
    let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    SimConfig::from_toml_str(text, "t", &o).unwrap()
}

/// A pool of `threads` threads, for the tests that compare thread counts.
fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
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
    let b = DemBackend::new(&cfg, &cloud, 1).unwrap();
    let (lattice, pair) = (b.dt_critical(), b.dt_pair_limit());
    // At restitution 0.5 a frictional packing's limit is 0.45 of a pair's (the tangential
    // modes', `law::LATTICE_MODE`).
    assert!((lattice / pair - 0.4527).abs() < 1e-3, "{lattice} / {pair}");
    assert!(
        (b.dt / lattice - 1.0).abs() < 1e-12,
        "fast: at the lattice limit"
    );
    // Between the two limits a configured step is the user's call; above the pair's, refused.
    let between = scene(&[&format!("backend.dt={}", 0.99 * pair)]);
    assert!(DemBackend::new(&between, &cloud, 1).is_ok());
    let bad = scene(&[&format!("backend.dt={}", 1.01 * pair)]);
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
        pool(threads).install(|| {
            let mut b = DemBackend::new(&cfg, &cloud, 3).unwrap();
            b.region_threads = if region { usize::MAX } else { 1 };
            // Three threads on two cores may find them held (more so beside the other
            // tests): a region then ends, but the next one still cuts per thread.
            b.contention_fallback = false;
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

/// A frictionless disk resting on the floor (a contact of m_eff = m, so its limit is
/// sqrt(2) times the pair's critical step), started 1.05 x its equilibrium overlap deep (a
/// ring small enough never to lose the contact),
/// without local damping: its ring grows past the initial amplitude just above the damped
/// limit and rings down just below it, at every damping ratio but zero (neutral there).
#[test]
fn the_damped_step_limit_is_sharp() {
    let ring = |e: f64, fraction: f64| {
        let probe = scene(&[
            "particles.friction_angle=0.0",
            &format!("particles.restitution={e}"),
            "backend.local_damping=0.0",
        ]);
        let r = 0.005;
        let m = probe.particles.density * std::f64::consts::PI * r * r * THICKNESS;
        let eq = m * probe.gravity.g / (probe.particles.youngs_modulus * THICKNESS);
        let cloud = [DiskInit {
            x: 0.0,
            z: r - 1.05 * eq,
            radius: r,
        }];
        let mut b = DemBackend::new(&probe, &cloud, 0).unwrap();
        // Past the configurable limit (the pair's), so set directly.
        b.dt = fraction * std::f64::consts::SQRT_2 * b.dt_pair_limit();
        b.step(3000);
        let mut late: f64 = 0.0;
        for _ in 0..200 {
            b.step(1);
            late = late.max((r - b.kin[0].x[1] - eq).abs());
        }
        late / (0.05 * eq)
    };
    for e in [0.0, 0.1, 0.5, 0.9] {
        let (below, above) = (ring(e, 0.98), ring(e, 1.02));
        assert!(below < 1.0, "e = {e}: grew at 0.98 of the limit ({below})");
        assert!(
            above > 1.0,
            "e = {e}: decayed at 1.02 of the limit ({above})"
        );
    }
}

/// A backend that gives up its threads between list builds (`region::SOLO_FOR`, when
/// other processes hold the cores) and takes them back gives the same bits as one thread.
#[test]
fn stepping_solo_for_a_while_keeps_the_bits() {
    let cfg = scene(&["particles.count=600", "domain.width=0.6"]);
    let cloud = pour_cloud(&cfg, 4).unwrap();
    let one = pool(1).install(|| {
        let mut b = DemBackend::new(&cfg, &cloud, 4).unwrap();
        b.step(4500);
        b.snapshot()
    });
    let (switched, chunks) = pool(2).install(|| {
        let mut b = DemBackend::new(&cfg, &cloud, 4).unwrap();
        b.region_threads = usize::MAX;
        b.step(1500);
        let before = b.chunks_now();
        b.solo_until = Some(std::time::Instant::now() + std::time::Duration::from_secs(3600));
        b.step(1500);
        let solo = b.chunks_now();
        b.solo_until = None;
        b.step(1500);
        (b.snapshot(), (before, solo, b.chunks_now()))
    });
    assert_eq!(chunks, (2, 1, 2), "two chunks, one while solo, two again");
    assert_eq!(one.disks, switched.disks);
    assert_eq!(one.contacts, switched.contacts);
}

/// A disk in free flight (`kernel::fly`) steps to the same bits as `advance` with gravity
/// alone, through the cases that +0.0 additions and the damping's sign could tell apart:
/// signed zeros, a disk thrown upwards (the sign turns), spin, no and heavy damping.
#[test]
fn free_flight_is_the_plain_update_to_the_bit() {
    let mut b = DemBackend::new(&scene(&[]), &pour_cloud(&scene(&[]), 1).unwrap(), 1).unwrap();
    let body = b.body[0];
    for d in [0.0, 0.05, 0.7] {
        b.local_damping = d;
        for rotations in [false, true] {
            b.rotations = rotations;
            let ctx = step_ctx!(b);
            for (v, omega) in [
                ([0.0, 0.0], 0.0),
                ([-0.0, -0.0], -0.0),
                ([0.3, -2.0], 5.0),
                ([-0.0, 1.5], -3.0),
            ] {
                let start = Kin {
                    x: [0.01, 0.1],
                    v,
                    omega,
                    r: b.kin[0].r,
                };
                let (mut plain, mut flying) = (start, start);
                let (mut fz_plain, mut fz_flying) = (1.0, 1.0);
                for step in 0..400 {
                    let (mut wall, mut live) = ([WallState::default(); 4], 0);
                    let f = body.start_sum(ctx.g);
                    advance(
                        &ctx,
                        &mut plain,
                        &body,
                        &mut wall,
                        &mut live,
                        &mut fz_plain,
                        f,
                    );
                    fly(&ctx, &mut flying, &body, &mut fz_flying);
                    let bits = |k: &Kin| [k.x, k.v, [k.omega, 0.0]].map(|p| p.map(f64::to_bits));
                    assert_eq!(bits(&plain), bits(&flying), "d {d}, {v:?}, step {step}");
                    assert_eq!(fz_plain.to_bits(), fz_flying.to_bits());
                }
            }
        }
    }
}

/// A pour whose falling cloud flies free (most of its disks at the first list build)
/// gives the bits of the same pour without free flight, on one thread and on two.
#[test]
fn a_pour_with_free_flight_keeps_the_bits() {
    let cfg = scene(&["particles.count=600", "domain.width=0.6"]);
    let cloud = pour_cloud(&cfg, 2).unwrap();
    let run = |threads: usize, free_flight: bool| {
        pool(threads).install(|| {
            let mut b = DemBackend::new(&cfg, &cloud, 2).unwrap();
            b.region_threads = usize::MAX;
            b.free_flight = free_flight;
            b.rebuild();
            let flying = b.adjacency.free.iter().filter(|&&f| f).count();
            b.step(3000);
            (b.snapshot(), b.builds, flying)
        })
    };
    let (plain, builds, none) = run(1, false);
    assert_eq!(none, 0);
    assert!(builds > 3, "the list was rebuilt: {builds}");
    assert!(!plain.contacts.is_empty(), "the cloud has landed");
    for threads in [1, 2] {
        let (flown, _, flying) = run(threads, true);
        assert!(flying > 300, "{flying} of 600 disks fly at the start");
        assert_eq!(plain.disks, flown.disks, "{threads} threads");
        assert_eq!(plain.contacts, flown.contacts, "{threads} threads");
    }
}

/// The list's build limit (`BUILD_AT`): 0.45 skins for a pile at rest, less twice the
/// fastest disk's step (|v_x| + |v_z|) dt, and 0 when that step is longer.
#[test]
fn the_build_limit_leaves_room_for_the_fastest_disk() {
    let cfg = scene(&["particles.count=20"]);
    let cloud = pour_cloud(&cfg, 1).unwrap();
    let mut b = DemBackend::new(&cfg, &cloud, 1).unwrap();
    let (skin, dt) = (b.skin, b.dt);
    assert!((b.build_limit - 0.45 * skin).abs() < 1e-15 * skin);
    let v = 0.05 * skin / dt;
    b.kin[3].v = [v, -v];
    b.rebuild();
    assert!((b.build_limit - 0.25 * skin).abs() < 1e-12 * skin);
    let ctx = step_ctx!(b);
    let at = |d: f64| past_build_limit(&ctx, [0.1 + d, 0.2], [0.1, 0.2]);
    assert!(!at(0.249 * skin) && at(0.251 * skin));
    b.kin[3].v = [0.3 * skin / dt, 0.0];
    b.rebuild();
    assert_eq!(b.build_limit, 0.0);
}

/// The sweep's AVX-512 build (`sweep::wide`) gives the bits of the generic one, in a pour
/// from the falling cloud (free flight, the blocks of steps) to its landing, on one thread
/// and on two. Where the processor lacks the features there is nothing to compare: the
/// backend must then not have chosen it.
#[test]
fn the_wide_sweep_keeps_the_bits() {
    let cfg = scene(&["particles.count=600", "domain.width=0.6"]);
    let cloud = pour_cloud(&cfg, 3).unwrap();
    let available = super::build::wide_available();
    let chosen = DemBackend::new(&cfg, &cloud, 3).unwrap().wide;
    let asked = std::env::var(super::build::SWEEP_VAR).unwrap_or_default();
    if asked != "generic" {
        assert_eq!(
            chosen, available,
            "the default takes the wide build where it runs"
        );
    }
    if !available {
        eprintln!("no AVX-512 on this processor: the wide sweep is not compared");
        return;
    }
    let run = |threads: usize, wide: bool| {
        pool(threads).install(|| {
            let mut b = DemBackend::new(&cfg, &cloud, 3).unwrap();
            b.region_threads = usize::MAX;
            b.wide = wide;
            b.step(3000);
            b.snapshot()
        })
    };
    let generic = run(1, false);
    assert!(!generic.contacts.is_empty(), "the cloud has landed");
    for threads in [1, 2] {
        let wide = run(threads, true);
        assert_eq!(generic.disks, wide.disks, "{threads} threads");
        assert_eq!(generic.contacts, wide.contacts, "{threads} threads");
    }
}

/// `MESOGEO_DEM_SWEEP` takes `auto` (or nothing) and `generic`; anything else is refused,
/// naming the variable and what it allows.
#[test]
fn the_sweep_variable_names_what_it_allows() {
    use super::build::wide_sweep_for;
    assert_eq!(wide_sweep_for("generic"), Ok(false));
    assert_eq!(wide_sweep_for(""), wide_sweep_for("auto"));
    let e = wide_sweep_for("avx2").unwrap_err().to_string();
    assert!(
        e.contains("MESOGEO_DEM_SWEEP") && e.contains("\"avx2\"") && e.contains("\"generic\""),
        "{e}"
    );
}
