//! The `mesogeo` binary: bad input fails with the field named and no output; a good run
//! writes Parquet files that polars reads back with the documented columns.

use std::path::Path;
use std::process::Command;

use polars::prelude::*;

const SMALL: &str = r#"
[scene]
name = "cli"
seed = 2
[particles]
count = 40
diameter = 0.01
dispersion = 0.05
density = 2600.0
youngs_modulus = 1.0e10
friction_angle = 0.5235987755982988
[domain]
width = 0.08
[settle]
max_sim_time = 8.0
[[control_points]]
name = "C"
x = 0.0
depth = 0.02
area = 2.5e-5
"#;

fn mesogeo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mesogeo"))
        .args(args)
        .output()
        .expect("runs")
}

fn scene_file(dir: &Path, text: &str) -> String {
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn bad_input_names_the_field_and_leaves_no_output() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), SMALL);
    let out = tmp.path().join("out");
    let out_s = out.display().to_string();
    let cases: &[(&[&str], &str)] = &[
        (&["--set", "particles.count=0"], "particles.count"),
        (&["--set", "particles.diameter=-0.01"], "particles.diameter"),
        (
            &["--set", "particles.dispersion=1.0"],
            "particles.dispersion",
        ),
        (&["--set", "particles.count=\"many\""], "count"),
        (&["--set", "particles.colour=1"], "colour"),
        (&["--set", "domain.width=0.001"], "domain.width"),
        (&["--set", "settle.max_sim_time=0"], "settle.max_sim_time"),
        (&["--backend", "lammps"], "lammps"),
        (&["--preset", "turbo"], "turbo"),
        (&["--set", "particles"], "dotted.key=value"),
        (&["--set", "settle.max_sim_time=0.05"], "did not settle"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["run", &scene, "--out", &out_s];
        args.extend_from_slice(extra);
        let o = mesogeo(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} should fail");
        assert!(
            err.contains(needle),
            "{extra:?}: stderr does not name {needle}: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "one-line error: {err}");
        assert!(
            !out.join("summary.parquet").exists(),
            "{extra:?} left output"
        );
    }
    let o = mesogeo(&["run", "/no/such/scene.toml", "--out", &out_s]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/no/such/scene.toml"));
}

#[test]
fn run_writes_parquet_that_polars_reads_back() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), SMALL);
    let out = tmp.path().join("run");
    let o = mesogeo(&["run", &scene, "--out", &out.display().to_string(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["particles"], 40);
    let read = |name: &str| {
        let f = std::fs::File::open(out.join(name)).unwrap();
        ParquetReader::new(f).finish().unwrap()
    };
    let p = read("particles.parquet");
    assert_eq!(p.height(), 40);
    for c in [
        "experiment",
        "id",
        "x",
        "z",
        "radius",
        "mass",
        "vx",
        "vz",
        "omega",
    ] {
        assert!(p.column(c).is_ok(), "particles lacks {c}");
    }
    assert_eq!(p.column("id").unwrap().dtype(), &DataType::UInt32);
    assert_eq!(p.column("experiment").unwrap().dtype(), &DataType::UInt64);
    let c = read("contacts.parquet");
    for col in [
        "experiment",
        "i",
        "j",
        "px",
        "pz",
        "nx",
        "nz",
        "fn",
        "ft",
        "overlap",
    ] {
        assert!(c.column(col).is_ok(), "contacts lacks {col}");
    }
    // Floor contacts (j = -1) carry the weight.
    let j = c.column("j").unwrap().i64().unwrap();
    let fnc = c.column("fn").unwrap().f64().unwrap();
    let floor: f64 = j
        .iter()
        .zip(fnc.iter())
        .filter(|(j, _)| *j == Some(-1))
        .map(|(_, f)| f.unwrap())
        .sum();
    let mass: f64 = p.column("mass").unwrap().f64().unwrap().sum().unwrap();
    assert!((floor / (mass * 9.81) - 1.0).abs() < 0.01, "floor {floor}");
    let s = read("summary.parquet");
    assert_eq!(s.height(), 1);
    for col in [
        "experiment",
        "seed",
        "backend",
        "particles",
        "height",
        "porosity",
        "steps",
        "sim_time",
        "wall_time",
        "floor_reaction_over_weight",
        "unbalanced_force_ratio",
    ] {
        assert!(s.column(col).is_ok(), "summary lacks {col}");
    }
    let backend = s.column("backend").unwrap().str().unwrap().get(0);
    assert_eq!(backend, Some("rapier"));
    let h = s.column("height").unwrap().f64().unwrap().get(0).unwrap();
    assert!((h - v["height"].as_f64().unwrap()).abs() < 1e-15);
    let st = read("stress.parquet");
    assert_eq!(st.height(), 40);
    for col in [
        "id",
        "x",
        "z",
        "depth",
        "cell_area",
        "sxx",
        "szz",
        "sxz",
        "szx",
    ] {
        assert!(st.column(col).is_ok(), "stress lacks {col}");
    }
    let sm = read("samples.parquet");
    assert_eq!(sm.height(), 1, "the scene's one control point");
    for col in [
        "point",
        "x",
        "depth",
        "id",
        "cell_area",
        "control_area",
        "sxx",
        "szz",
        "sxz",
    ] {
        assert!(sm.column(col).is_ok(), "samples lacks {col}");
    }
    assert!(read("profile.parquet").column("k0").is_ok());
    // No temporary files left behind.
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "left {name}");
    }
}

#[test]
fn shipped_example_scene_is_valid() {
    let cfg = mesogeo::geo_sim::SceneConfig::load(
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/case1_gravity.toml"
        )),
        &[],
    )
    .expect("example parses");
    assert_eq!(cfg.particles.count, 5000);
    assert_eq!(cfg.particles.youngs_modulus, 1e10);
    assert_eq!(cfg.control_points.len(), 1);
    assert_eq!(cfg.control_points[0].x, 0.0);
}
