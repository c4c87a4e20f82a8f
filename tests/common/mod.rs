//! Scenes shared by the workspace tests: small, so that the physics runs in seconds.
#![allow(dead_code)]

use mesogeo::SceneConfig;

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

/// Runs the `mesogeo` binary with `args`.
pub fn mesogeo(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_mesogeo"))
        .args(args)
        .output()
        .expect("mesogeo runs")
}

/// Runs `mesogeo` with `args`, which must succeed, and parses its one JSON object.
pub fn json_of(args: &[&str]) -> serde_json::Value {
    let o = mesogeo(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

/// Writes a scene file `name` into `dir`; returns its path as text.
pub fn scene_file(dir: &std::path::Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("scene file written");
    p.display().to_string()
}

/// A Parquet table read back with polars.
pub fn read_table(path: &std::path::Path) -> polars::prelude::DataFrame {
    mesogeo::geo_io::read_parquet(path).expect("a readable Parquet file")
}

/// A text column of a table.
pub fn strings(df: &polars::prelude::DataFrame, name: &str) -> Vec<String> {
    df.column(name)
        .expect("the column exists")
        .str()
        .expect("a text column")
        .iter()
        .map(|v| v.unwrap_or("").to_string())
        .collect()
}

/// Every entry of an ensemble folder's `parts/`, hidden ones included, sorted.
pub fn part_entries(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir.join("parts"))
        .expect("a parts/ folder")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    v.sort();
    v
}

/// The lines of stderr that are not progress: a run logs a line every 2 s of wall time
/// when stderr is not a terminal (`mesogeo: step ...`), which a slow machine reaches before
/// a failure; the failure itself must be one line.
pub fn error_lines(stderr: &str) -> usize {
    stderr
        .trim()
        .lines()
        .filter(|l| !l.starts_with("mesogeo: step "))
        .count()
}
