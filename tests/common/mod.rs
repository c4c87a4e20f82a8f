//! Scenes shared by the workspace tests: small, so that the physics runs in seconds.
#![allow(dead_code)]

use mesogeo::geo_sim::SceneConfig;

/// Scene-file text of the Case 1 grains in a narrow box: `n` disks, `width` m wide.
/// Append `[[control_points]]` or other groups to it as needed.
pub fn scene_toml(name: &str, seed: u64, n: u32, width: f64) -> String {
    format!(
        r#"
        [scene]
        name = "{name}"
        seed = {seed}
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
    )
}

/// A `[[control_points]]` group: point "C" at mid-width, `depth` m down, V^c = 2.5e-5 m^2.
pub fn control_point(depth: f64) -> String {
    format!("\n[[control_points]]\nname = \"C\"\nx = 0.0\ndepth = {depth}\narea = 2.5e-5\n")
}

/// `scene_toml` parsed, with extra overrides.
pub fn small_scene(n: u32, width: f64, extra: &[&str]) -> SceneConfig {
    let text = scene_toml("test", 11, n, width);
    let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    SceneConfig::from_toml_str(&text, "test scene", &o).expect("valid test scene")
}

pub fn no_progress() -> impl FnMut(&mesogeo::geo_sim::Progress) {
    |_| {}
}
