//! The pour scene on rapier: forces that balance, a floor that carries the weight,
//! and determinism.

mod common;

use common::{no_progress, small_scene};
use mesogeo::geo_core::{Boundary, Partner};
use mesogeo::geo_sim::scene::pour::pour;

#[test]
fn single_disk_rests_on_the_floor_with_fn_equal_to_its_weight() {
    let cfg = small_scene(1, 0.05, &[]);
    let out = pour(&cfg, 1, &mut no_progress()).expect("settles");
    let s = &out.snapshot;
    let floor: Vec<_> = s
        .contacts
        .iter()
        .filter(|c| c.j == Partner::Boundary(Boundary::Floor))
        .collect();
    assert_eq!(floor.len(), 1, "one floor contact: {:?}", s.contacts);
    let w = s.disks[0].mass * cfg.gravity.g;
    let err = (floor[0].fn_ / w - 1.0).abs();
    assert!(
        err < 1e-3,
        "fn = {} vs m g = {w}: error {err:.2e}",
        floor[0].fn_
    );
    assert!(
        floor[0].ft.abs() < 1e-6 * w,
        "no friction at rest: {}",
        floor[0].ft
    );
    // The contact point is on the floor, under the centre.
    assert!(floor[0].pz.abs() < 1e-9 && (floor[0].px - s.disks[0].x).abs() < 1e-12);
}

#[test]
fn settled_pile_carries_its_weight_on_the_floor() {
    let cfg = small_scene(300, 0.2, &[]);
    let out = pour(&cfg, 5, &mut no_progress()).expect("settles");
    let s = &out.snapshot;
    let ratio = s.floor_reaction() / s.weight();
    assert!(
        (ratio - 1.0).abs() < 0.01,
        "floor reaction / weight = {ratio}"
    );
    assert!(out.balance.unbalanced_force_ratio < 0.01);
    // Every disk: resultant (contacts + weight) small against the forces acting on it.
    let res = s.resultant_forces();
    let mut load = vec![0.0f64; s.disks.len()];
    for c in &s.contacts {
        let f = c.force_magnitude();
        load[c.i as usize] += f;
        if let Partner::Disk(j) = c.j {
            load[j as usize] += f;
        }
    }
    let mut worst = 0.0f64;
    for (k, d) in s.disks.iter().enumerate() {
        let scale = load[k] + d.mass * cfg.gravity.g;
        worst = worst.max(res[k][0].hypot(res[k][1]) / scale);
    }
    assert!(worst < 0.1, "worst per-disk imbalance {worst}");
    // Loose-packed height of a 2D random pile: porosity well inside 0.1..0.3.
    let env = mesogeo::geo_stress::Envelope::of(s, 0.01);
    let m = mesogeo::geo_stress::measure_packing(s, &env, 0.01);
    assert!(
        m.porosity > 0.1 && m.porosity < 0.3,
        "porosity {}",
        m.porosity
    );
}

#[test]
fn same_seed_same_packing_other_seed_other_packing() {
    let cfg = small_scene(60, 0.1, &[]);
    let a = pour(&cfg, 3, &mut no_progress()).unwrap().snapshot;
    let b = pour(&cfg, 3, &mut no_progress()).unwrap().snapshot;
    let c = pour(&cfg, 4, &mut no_progress()).unwrap().snapshot;
    assert_eq!(a.disks, b.disks);
    assert_eq!(a.contacts, b.contacts);
    assert_ne!(a.disks, c.disks);
}

#[test]
fn a_pour_that_cannot_settle_in_time_fails_clearly() {
    let cfg = small_scene(60, 0.1, &["settle.max_sim_time=0.05"]);
    let e = pour(&cfg, 3, &mut no_progress()).unwrap_err().to_string();
    assert!(e.contains("did not settle"), "{e}");
}
