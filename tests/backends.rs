//! The same scenes on both backends (rapier and the explicit DEM): what physics demands of
//! each. The DEM runs at E = 1e7 Pa here so that its explicit steps stay few; the rapier
//! presets are stability-capped far below that stiffness anyway.

mod common;

use common::{no_progress, small_scene};
use mesogeo::geo_core::{Boundary, Partner};
use mesogeo::geo_sim::scene::pour::pour;

const BACKENDS: [&str; 2] = ["rapier", "dem"];

fn with_backend(kind: &str, extra: &[&str]) -> Vec<String> {
    let mut v = vec![format!("backend.kind=\"{kind}\"")];
    if kind == "dem" {
        v.push("particles.youngs_modulus=1e7".into());
    }
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn scene(n: u32, width: f64, kind: &str, extra: &[&str]) -> mesogeo::SceneConfig {
    let o = with_backend(kind, extra);
    let refs: Vec<&str> = o.iter().map(String::as_str).collect();
    small_scene(n, width, &refs)
}

#[test]
fn single_disk_on_the_floor_on_both_backends() {
    for kind in BACKENDS {
        let cfg = scene(1, 0.05, kind, &[]);
        let s = pour(&cfg, 1, &mut no_progress()).expect("settles").snapshot;
        assert_eq!(s.meta.backend, kind);
        let floor: Vec<_> = s
            .contacts
            .iter()
            .filter(|c| c.j == Partner::Boundary(Boundary::Floor))
            .collect();
        assert_eq!(floor.len(), 1, "{kind}");
        let w = s.disks[0].mass * 9.81;
        assert!(
            (floor[0].fn_ / w - 1.0).abs() < 1e-3,
            "{kind}: fn {} vs {w}",
            floor[0].fn_
        );
    }
}

#[test]
fn column_of_ten_disks_carries_the_weight_above() {
    for kind in BACKENDS {
        // One disk wide, monodisperse: a vertical stack.
        let cfg = scene(10, 0.0105, kind, &["particles.dispersion=0.0"]);
        let s = pour(&cfg, 2, &mut no_progress()).expect("settles").snapshot;
        let mut by_height: Vec<_> = s.disks.iter().collect();
        by_height.sort_by(|a, b| a.z.total_cmp(&b.z));
        let w = s.disks[0].mass * 9.81;
        for (k, d) in by_height.iter().enumerate() {
            // The vertical force from below on disk k carries the 10 - k disks from k up.
            let up: f64 = s
                .contacts
                .iter()
                .filter_map(|c| {
                    let f = c.force_on_i();
                    if c.i == d.id && (c.pz < d.z) {
                        Some(f[1])
                    } else if c.j == Partner::Disk(d.id) && c.pz < d.z {
                        Some(-f[1])
                    } else {
                        None
                    }
                })
                .sum();
            let expected = (10 - k) as f64 * w;
            assert!(
                (up / expected - 1.0).abs() < 0.01,
                "{kind}: disk {k} from the bottom carries {up}, expected {expected}"
            );
        }
    }
}

#[test]
fn pour_of_a_few_hundred_disks_agrees_between_backends() {
    let mut porosity = Vec::new();
    for kind in BACKENDS {
        let cfg = scene(400, 0.2, kind, &[]);
        let e = mesogeo::run_experiment(&cfg, 0, 7, &mut no_progress()).expect("settles");
        let s = &e.outcome.snapshot;
        let ratio = s.floor_reaction() / s.weight();
        assert!((ratio - 1.0).abs() < 0.01, "{kind}: floor / weight {ratio}");
        assert!(e.outcome.balance.unbalanced_force_ratio < 0.01, "{kind}");
        // Mean vertical stress in the slabs around mid-depth against gamma z.
        let h = e.packing.height;
        let gamma = (1.0 - e.packing.porosity) * 2600.0 * 9.81;
        let mid: Vec<_> = e
            .profile
            .iter()
            .filter(|sl| (sl.depth - 0.5 * h).abs() < 0.15 * h)
            .collect();
        assert!(!mid.is_empty());
        let (num, den) = mid.iter().fold((0.0, 0.0), |(a, b), sl| {
            (a + sl.stress.szz, b + gamma * sl.depth)
        });
        assert!(
            (num / den - 1.0).abs() < 0.1,
            "{kind}: mid-depth sigma_zz / gamma z = {}",
            num / den
        );
        porosity.push(e.packing.porosity);
    }
    assert!(
        (porosity[0] - porosity[1]).abs() < 0.03,
        "porosity rapier {} vs dem {}",
        porosity[0],
        porosity[1]
    );
}
