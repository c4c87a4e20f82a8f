//! Numerical stability at the extremes (issue "speed/accuracy"): every case ends either in a
//! physically sound packing (floor carries the weight, finite numbers) or in a clear error
//! naming the cause, never in NaN or a silent garbage result. Small packings, so that it is
//! quick; the DEM runs at E = 1e7 Pa (explicit steps) except where E is the extreme itself.

mod common;

use common::{no_progress, small_scene};
use mesogeo::geo_sim::backend::dem::DemBackend;
use mesogeo::geo_sim::generate::pour_cloud;
use mesogeo::geo_sim::scene::pour::pour;

const CASES: &[(&str, &[&str])] = &[
    ("soft E = 1e6 Pa", &["particles.youngs_modulus=1e6"]),
    (
        "stiff E = 1e11 Pa (rapier only)",
        &["particles.youngs_modulus=1e11"],
    ),
    ("frictionless", &["particles.friction_angle=0.0"]),
    ("mu = 10", &["particles.friction_angle=1.4711276743037347"]),
    ("monodisperse", &["particles.dispersion=0.0"]),
    ("N = 1", &["particles.count=1"]),
    ("N = 2", &["particles.count=2"]),
    ("column three diameters wide", &["domain.width=0.03"]),
    ("very heavy grains", &["particles.density=1e5"]),
    ("very light grains", &["particles.density=1.0"]),
    (
        "box much wider than tall",
        &["domain.width=1.0", "particles.count=100"],
    ),
    (
        "box much taller than wide",
        &["domain.width=0.02", "particles.count=200"],
    ),
];

#[test]
fn every_extreme_ends_sound_or_with_a_clear_error() {
    for kind in ["rapier", "dem"] {
        for (name, sets) in CASES {
            let stiff = sets.iter().any(|s| s.contains("1e11"));
            if kind == "dem" && stiff {
                continue; // 5 s simulated at dt = 6e-7 s: the bench's job, not a test's.
            }
            let mut o: Vec<String> = vec![format!("backend.kind=\"{kind}\"")];
            if kind == "dem" && !sets.iter().any(|s| s.contains("youngs")) {
                o.push("particles.youngs_modulus=1e7".into());
            }
            if kind == "dem" && *name == "very light grains" {
                // Its critical step is 50 times shorter: cap the run, expect the clear error.
                o.push("settle.max_sim_time=0.5".into());
            }
            o.extend(sets.iter().map(|s| s.to_string()));
            let refs: Vec<&str> = o.iter().map(String::as_str).collect();
            let cfg = small_scene(60, 0.08, &refs);
            match pour(&cfg, 1, &mut no_progress()) {
                Ok(out) => {
                    let s = &out.snapshot;
                    assert!(s.is_finite(), "{kind} / {name}: non-finite numbers");
                    let r = s.floor_reaction() / s.weight();
                    assert!(
                        (r - 1.0).abs() < 0.01,
                        "{kind} / {name}: floor / weight {r}"
                    );
                    for d in &s.disks {
                        assert!(
                            d.z > 0.0 && d.x.abs() < 0.5 * s.domain.width,
                            "{kind} / {name}: disk {} left the box",
                            d.id
                        );
                    }
                }
                Err(e) => {
                    let msg = e.to_string();
                    // Only the DEM's very light grains are allowed to need more time.
                    assert!(
                        kind == "dem" && *name == "very light grains",
                        "{kind} / {name}: {msg}"
                    );
                    assert!(msg.contains("did not settle"), "{kind} / {name}: {msg}");
                }
            }
        }
    }
}

/// The DEM at 0.5x and 1x one contact's critical step (above it is refused when configured):
/// the step at that limit blows up and is reported with the step where it did; half of it
/// (the lattice's limit, about) either settles or says it did not, naming the time step.
#[test]
fn dem_near_the_critical_step_is_caught() {
    let sets = [
        "backend.kind=\"dem\"",
        "particles.youngs_modulus=1e7",
        "settle.max_sim_time=1.0",
    ];
    let probe = small_scene(60, 0.08, &sets);
    let cloud = pour_cloud(&probe, 1).unwrap();
    let pair = DemBackend::new(&probe, &cloud, 1).unwrap().dt_pair_limit();
    let at = |fraction: f64| {
        let dt = format!("backend.dt={}", fraction * pair);
        let mut all = sets.to_vec();
        all.push(&dt);
        pour(&small_scene(60, 0.08, &all), 1, &mut no_progress())
    };
    let e = at(1.0).unwrap_err().to_string();
    assert!(e.contains("blow-up") && e.contains("at step"), "{e}");
    match at(0.5) {
        Ok(out) => assert!(out.snapshot.is_finite()),
        Err(e) => {
            let m = e.to_string();
            assert!(
                m.contains("did not settle") && m.contains("time step"),
                "{m}"
            );
        }
    }
}

/// Every preset of both backends pours and settles over the whole restitution range: on
/// the DEM the dashpot shrinks the stable step (to 0.41 of the undamped one at e = 0), and
/// the step follows. Perfectly elastic grains come to rest slowly: rapier `balanced` at
/// e = 1 takes 9.7 s simulated on this seed, hence 20 s there.
#[test]
fn every_preset_is_stable_from_restitution_0_to_1() {
    for kind in ["rapier", "dem"] {
        for preset in ["fast", "balanced", "accurate"] {
            for e in [0.0, 0.1, 0.5, 1.0] {
                let mut sets = vec![
                    format!("backend.kind=\"{kind}\""),
                    format!("backend.preset=\"{preset}\""),
                    format!("particles.restitution={e}"),
                ];
                if e == 1.0 {
                    sets.push("settle.max_sim_time=20.0".into());
                }
                if kind == "dem" {
                    sets.push("particles.youngs_modulus=1e7".into());
                }
                let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
                let cfg = small_scene(60, 0.08, &refs);
                let out = pour(&cfg, 1, &mut no_progress())
                    .unwrap_or_else(|err| panic!("{kind} {preset}, e = {e}: {err}"));
                let s = &out.snapshot;
                assert!(s.is_finite(), "{kind} {preset}, e = {e}");
                let r = s.floor_reaction() / s.weight();
                assert!(
                    (r - 1.0).abs() < 0.01,
                    "{kind} {preset}, e = {e}: floor / weight {r}"
                );
            }
        }
    }
}
