//! Scenes shared by the workspace tests: small, so that the physics runs in seconds.
#![allow(dead_code)]

use mesogeo::geo_sim::SceneConfig;

/// The Case 1 grains in a narrow box: `n` disks, `width` m wide, with extra overrides.
pub fn small_scene(n: u32, width: f64, extra: &[&str]) -> SceneConfig {
    let text = format!(
        r#"
        [scene]
        name = "test"
        seed = 11
        [particles]
        count = {n}
        diameter = 0.01
        dispersion = 0.05
        density = 2600.0
        youngs_modulus = 1.0e10
        friction_angle = 0.5235987755982988
        [domain]
        width = {width}
        [settle]
        max_sim_time = 8.0
        "#
    );
    let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    SceneConfig::from_toml_str(&text, "test scene", &o).expect("valid test scene")
}

pub fn no_progress() -> impl FnMut(&mesogeo::geo_sim::Progress) {
    |_| {}
}
