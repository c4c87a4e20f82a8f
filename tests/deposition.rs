//! A soft deposition (`pour.deposition_stiffness`): the DEM pours at a fraction of the
//! stiffness, is stiffened to the scene's E and settles again, so the packing handed on is
//! at rest at full stiffness. rapier has no springs to soften: the option is refused.

mod common;

use common::{no_progress, small_scene};
use mesogeo::geo_sim::scene::pour::pour;

#[test]
fn a_soft_deposition_ends_at_rest_at_full_stiffness() {
    let cfg = small_scene(
        300,
        0.2,
        &[
            "backend.kind=\"dem\"",
            "particles.youngs_modulus=1e7",
            "pour.deposition_stiffness=0.1",
            // The stiffening is a fixed number of steps (a fixed number of the packing's
            // elastic periods): at E = 1e6 Pa those are seconds of simulated time.
            "settle.max_sim_time=20.0",
        ],
    );
    let out = pour(&cfg, 3, &mut no_progress()).expect("settles");
    let s = &out.snapshot;
    let r = s.floor_reaction() / s.weight();
    assert!((r - 1.0).abs() < 0.01, "floor / weight {r}");
    assert!(out.balance.holds(&cfg), "{:?}", out.balance);
    // Handed on at the scene's stiffness (k_n = E t, t = 1 m) and its step.
    assert_eq!(out.settings.kn_used, 1e7);
    let dt = out.settings.dt;
    let mesogeo::geo_sim::backend::BackendSettings::Dem {
        dt_critical: crit, ..
    } = out.settings.detail
    else {
        panic!("a DEM pour reports DEM settings");
    };
    assert!(
        (dt / crit - 1.0).abs() < 1e-9,
        "dt {dt} against critical {crit}"
    );
}

#[test]
fn rapier_refuses_a_soft_deposition() {
    let text = common::scene_toml("t", 1, 10, 0.1);
    let e = mesogeo::SceneConfig::from_toml_str(
        &text,
        "t",
        &["pour.deposition_stiffness=0.01".to_string()],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("pour.deposition_stiffness") && e.contains("rapier"),
        "{e}"
    );
}
