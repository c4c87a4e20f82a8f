//! geo-stress on a settled rapier pile: the virial identity, the cell tiling, samples.

mod common;

use common::{no_progress, small_scene};
use mesogeo::geo_core::Partner;

#[test]
fn virial_identity_holds_on_a_settled_pile() {
    let cfg = small_scene(300, 0.2, &[]);
    let e = mesogeo::run_experiment(&cfg, 0, 5, &mut no_progress()).expect("settles");
    let s = &e.outcome.snapshot;
    // Sum over particles of S^m ...
    let mut total = [0.0f64; 4];
    for t in &e.stresses {
        total[0] += t.sxx;
        total[1] += t.szz;
        total[2] += t.sxz;
        total[3] += t.szx;
    }
    // ... equals the boundary term -sum_b p (x) F plus the body-force term x_m (x) (0, m g),
    // for a packing in equilibrium (internal contacts cancel pairwise).
    let mut rhs = [0.0f64; 4];
    for c in s
        .contacts
        .iter()
        .filter(|c| !matches!(c.j, Partner::Disk(_)))
    {
        let f = c.force_on_i();
        rhs[0] -= c.px * f[0];
        rhs[1] -= c.pz * f[1];
        rhs[2] -= c.px * f[1];
        rhs[3] -= c.pz * f[0];
    }
    for d in &s.disks {
        let w = d.mass * s.gravity;
        rhs[1] += d.z * w;
        rhs[2] += d.x * w;
    }
    let scale = total[0].abs() + total[1].abs();
    for k in 0..4 {
        let err = (total[k] - rhs[k]).abs() / scale;
        assert!(
            err < 0.01,
            "component {k}: {} vs {} ({err:.2e})",
            total[k],
            rhs[k]
        );
    }
    // Cells tile the packed area L H.
    assert!((e.summary.cell_area_ratio - 1.0).abs() < 1e-9);
    // The regression of sigma_zz on depth gives a unit weight near (1 - n) rho_s g. One
    // 300-disk pile has only five slabs and strong force chains: over seeds 1-6 the ratio
    // spread from 0.84 to 1.06, hence the 20 % band.
    let fit = e.gravity_fit.expect("enough slabs");
    let gamma_bulk = (1.0 - e.packing.porosity) * 2600.0 * 9.81;
    assert!(
        (fit.gamma / gamma_bulk - 1.0).abs() < 0.2,
        "gamma {} vs {gamma_bulk}",
        fit.gamma
    );
    assert!(
        (fit.height - e.packing.height).abs() < 0.02,
        "H {}",
        fit.height
    );
}

#[test]
fn control_points_are_sampled_at_their_depth() {
    let cfg = small_scene(
        300,
        0.2,
        &[
            "control_points=[{name=\"A\", x=0.0, depth=0.05, area=2.5e-5}, \
             {name=\"B\", x=-0.05, depth=0.08, area=2.5e-5}]",
        ],
    );
    let e = mesogeo::run_experiment(&cfg, 0, 5, &mut no_progress()).expect("settles");
    assert_eq!(e.samples.len(), 2);
    for sm in &e.samples {
        assert!(
            sm.distance < 0.01,
            "{} is {} m from its particle",
            sm.point,
            sm.distance
        );
        let m = sm.id as usize;
        let f = sm.control_area / e.cell_area[m];
        assert!((sm.stress.szz - e.stresses[m].szz * f).abs() < 1e-15);
        assert!(sm.stress.szz > 0.0, "compressive");
    }
    // A control point below the floor is an error that names it.
    let cfg = small_scene(
        300,
        0.2,
        &["control_points=[{name=\"deep\", x=0.0, depth=5.0, area=2.5e-5}]"],
    );
    let err = mesogeo::run_experiment(&cfg, 0, 5, &mut no_progress())
        .unwrap_err()
        .to_string();
    assert!(err.contains("deep"), "{err}");
}
