//! The `mesogeo` binary: bad input fails with the field named and no output; a good run
//! writes Parquet files that polars reads back with the documented columns.

mod common;

use std::path::Path;

use polars::prelude::*;

/// The test scene: 40 disks in a 0.08 m box, one control point.
fn scene_text() -> String {
    common::scene_toml("cli", 2, 40, 0.08) + &common::control_point(0.02)
}

use common::{json_of, mesogeo};

fn scene_file(dir: &Path, text: &str) -> String {
    common::scene_file(dir, "scene.toml", text)
}

#[test]
fn bad_input_names_the_field_and_leaves_no_output() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), &scene_text());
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
        (
            &[
                "--set",
                "footing.width=0.2",
                "--set",
                "footing.pressure=1000.0",
            ],
            "footing.width",
        ),
        (
            &[
                "--set",
                "footing.width=0.02",
                "--set",
                "footing.pressure=-1.0",
            ],
            "footing.pressure",
        ),
        (
            &["--set", "control_points.0.ratio=2.0"],
            "control_points[0].x",
        ),
        // Values that used to give nonsense with exit 0.
        (
            &["--set", "particles.youngs_modulus=1e4"],
            "largest overlap / D",
        ),
        (
            &["--set", "particles.youngs_modulus=1e3"],
            "largest overlap / D",
        ),
        (
            // rapier `fast`'s soft contacts, crushed (the default `balanced` is stiffer).
            &[
                "--preset",
                "fast",
                "--set",
                "gravity.g=1000",
                "--set",
                "particles.count=160",
            ],
            "largest overlap / D",
        ),
        (
            &["--set", "backend.dt=0.01", "--set", "particles.count=160"],
            "largest overlap / D",
        ),
        (
            &["--set", "settle.net_force_ratio=1"],
            "settle.net_force_ratio",
        ),
        (
            &["--set", "settle.unbalanced_force_ratio=1"],
            "settle.unbalanced_force_ratio",
        ),
        (
            &["--set", "settle.kinetic_energy_ratio=1"],
            "settle.kinetic_energy_ratio",
        ),
        (&["--set", "settle.max_overlap=0.9"], "settle.max_overlap"),
        (
            &["--set", "settle.floor_tolerance=0.5"],
            "settle.floor_tolerance",
        ),
        (&["--backend", "dem", "--set", "backend.dt=1e-4"], "damped"),
        // Days of stepping, refused before the first step; a wall-clock limit passed.
        (&["--set", "backend.dt=1e-9"], "settle.max_steps"),
        (
            &[
                "--backend",
                "dem",
                "--set",
                "particles.count=300",
                "--set",
                "domain.width=0.15",
                "--set",
                "settle.max_wall_time=0.05",
            ],
            "wall-clock limit: the settle ran",
        ),
        (&["--set", "settle.max_wall_time=0"], "settle.max_wall_time"),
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
        assert_eq!(common::error_lines(&err), 1, "one-line error: {err}");
        assert!(
            !out.join("summary.parquet").exists(),
            "{extra:?} left output"
        );
    }
    let o = mesogeo(&["run", "/no/such/scene.toml", "--out", &out_s]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/no/such/scene.toml"));
}

/// A setting of the other backend is run without, and named on stderr: a scene may carry
/// both backends' settings, but a user who sets one for this run learns it does nothing.
#[test]
fn the_other_backends_settings_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), &scene_text());
    let out = tmp.path().join("run").display().to_string();
    let note = "the dem backend does not read backend.friction_scale";
    // Stopped by a wall-clock limit at once: the note comes from loading the scene.
    let run = |extra: &[&str]| {
        let mut args = vec!["run", &scene, "--out", &out, "--backend", "dem"];
        args.extend_from_slice(&["--set", "settle.max_wall_time=0.01"]);
        args.extend_from_slice(extra);
        String::from_utf8_lossy(&mesogeo(&args).stderr).into_owned()
    };
    let err = run(&["--set", "backend.friction_scale=2.0"]);
    assert!(err.contains(note), "{err}");
    let err = run(&["--set", "backend.skin=0.2"]);
    assert!(!err.contains("does not read"), "{err}");
}

#[test]
fn run_writes_parquet_that_polars_reads_back() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), &scene_text());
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

fn shipped(name: &str) -> mesogeo::SceneConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    mesogeo::SceneConfig::load(&path, &[]).expect("shipped scene parses")
}

#[test]
fn shipped_example_scene_is_valid() {
    let cfg = shipped("case1_gravity.toml");
    assert_eq!(cfg.particles.count, 5000);
    assert_eq!(cfg.particles.youngs_modulus, 1e10);
    assert_eq!(cfg.control_points.len(), 1);
    assert_eq!(cfg.control_points[0].x, Some(0.0));
    let case2 = shipped("case2_footing.toml");
    let ft = case2.footing.as_ref().expect("a footing");
    assert_eq!((ft.width, ft.pressure), (0.045, 44_400.0));
    assert_eq!(case2.particles.friction_angle, 0.0);
    assert_eq!(case2.control_points.len(), 3);
    // The held-load scene: A on both sides of the footing, mirror images, B beyond A.
    let held = shipped("case2_held.toml");
    let pts = mesogeo::points::resolve_control_points(&held).expect("points resolve");
    let x = |name: &str| pts.iter().find(|p| p.name == name).expect(name).x;
    assert_eq!(x("O"), 0.0);
    assert!((x("A_left") + x("A_right")).abs() < 1e-12 && x("A_right") > 0.0);
    assert!(x("B") > x("A_right"));
    assert!(pts.len() > 4, "the field rows");
}

/// The footing scene writes its load history, the per-point comparison with theory and the
/// summary's footing columns; analyze compares its ensemble with gravity plus Flamant.
#[test]
fn footing_run_writes_its_history_and_the_point_comparison() {
    let tmp = tempfile::tempdir().unwrap();
    let text = common::scene_toml("cli-footing", 5, 300, 0.2)
        + "\n[footing]\nwidth = 0.04\npressure = 5000.0\n\
           [[control_points]]\nname = \"O\"\nx = 0.0\ndepth = 0.04\narea = 2.5e-5\n\
           [[control_points]]\nname = \"A\"\nratio = 1.0\nside = \"left\"\ndepth = 0.04\narea = 2.5e-5\n\
           [[control_rows]]\nname = \"F\"\ndepths = [0.03, 0.05]\nspacing_diameters = 4.0\n\
           wall_margin_diameters = 2.0\narea = 2.5e-5\n";
    let scene = scene_file(tmp.path(), &text);
    let ens = tmp.path().join("ens");
    let o = mesogeo(&[
        "ensemble",
        &scene,
        "--experiments",
        "2",
        "--out",
        &ens.display().to_string(),
        "--set",
        "particles.friction_angle=0.0",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = ens.join("parts/e000000");
    let read = |name: &str| {
        let f = std::fs::File::open(out.join(name)).unwrap();
        ParquetReader::new(f).finish().unwrap()
    };
    let h = read("footing.parquet");
    for c in [
        "experiment",
        "time",
        "bottom",
        "settlement",
        "load",
        "velocity",
        "contacts",
    ] {
        assert!(h.column(c).is_ok(), "footing lacks {c}");
    }
    assert!(h.height() > 10);
    let c = read("control.parquet");
    // O and A, then the rows' points: 5 each, 4 D apart within 2 D of the walls.
    assert_eq!(c.height(), 2 + 2 * 5);
    for col in [
        "point",
        "x",
        "depth",
        "window",
        "sxx",
        "szz",
        "sxz",
        "s",
        "rotation",
        "theory_sxx",
        "theory_szz",
        "theory_sxz",
        "theory_s",
        "theory_rotation",
    ] {
        assert!(c.column(col).is_ok(), "control lacks {col}");
    }
    let x = c.column("x").unwrap().f64().unwrap();
    assert!(x.get(1).unwrap() < 0.0, "A is left of the footing");
    let s = read("summary.parquet");
    let load = s
        .column("footing_load")
        .unwrap()
        .f64()
        .unwrap()
        .get(0)
        .unwrap();
    assert!((load / 200.0 - 1.0).abs() < 0.02, "load {load}");
    assert!(
        s.column("footing_settlement")
            .unwrap()
            .f64()
            .unwrap()
            .get(0)
            .unwrap()
            > 0.0
    );
    let j = read("contacts.parquet");
    let codes = j.column("j").unwrap().i64().unwrap();
    assert!(
        codes.iter().any(|j| j == Some(-4)),
        "footing contacts have j = -4"
    );
    // Under a footing the rows are one field figure per component, the single points keep
    // their own figures, and no row point gets figures of its own.
    let o = mesogeo(&["analyze", &ens.display().to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = ens.join("report");
    for f in ["F_szz.png", "F_sxx.svg", "O_szz_pdf.png", "A_k0.png"] {
        assert!(report.join(f).is_file(), "report lacks {f}");
    }
    let names: Vec<String> = std::fs::read_dir(&report)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        !names
            .iter()
            .any(|n| n.starts_with("F_0_") || n.starts_with("F_1_")),
        "{names:?}"
    );
    // s and the rotation of the mean tensor at each single point, beside the theory's.
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    let state = md
        .split("## Stress state at each point")
        .nth(1)
        .expect("a stress-state section");
    assert!(
        state.contains("\n| O | 2 | ") && state.contains("\n| A | 2 | "),
        "{state}"
    );
}

/// An exponential sample of 500 values (mean 0.2) as column `szz` of `x.parquet` in `dir`.
fn exponential_parquet(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("x.parquet");
    let vals: Vec<f64> = (0..500)
        .map(|i| -0.2 * (1.0 - (i as f64 + 0.5) / 500.0).ln())
        .collect();
    let mut df = DataFrame::new(500, vec![Column::from(Series::new("szz".into(), vals))]).unwrap();
    ParquetWriter::new(std::fs::File::create(&path).unwrap())
        .finish(&mut df)
        .unwrap();
    path
}

#[test]
fn theory_gives_the_strip_load_and_gravity() {
    let v = json_of(&[
        "theory",
        "--load-width",
        "0.045",
        "--pressure",
        "44400",
        "--gamma",
        "21700",
        "--k0",
        "0.95",
        "--x",
        "-0.03",
        "--depth",
        "0.1",
        "--json",
    ]);
    for k in [
        "sxx",
        "szz",
        "sxz",
        "s1",
        "s3",
        "shear_ratio",
        "rotation_deg",
    ] {
        assert!(v[k].is_f64(), "theory lacks {k}: {v}");
    }
    // Left of the strip the major direction leans towards it (away from the vertical).
    assert!(v["rotation_deg"].as_f64().unwrap().abs() > 1.0);
    let g = json_of(&[
        "theory", "--gamma", "20000", "--k0", "0.83", "--x", "0", "--depth", "0.29", "--json",
    ]);
    assert!((g["szz"].as_f64().unwrap() - 5800.0).abs() < 1e-9);
}

#[test]
fn reliability_probability_and_excess_invert_each_other() {
    let r = json_of(&[
        "reliability",
        "--particles",
        "100",
        "--exceed",
        "0.2",
        "--json",
    ]);
    let p = r["probability"].as_f64().unwrap();
    let q = json_of(&[
        "reliability",
        "--particles",
        "100",
        "--probability",
        &p.to_string(),
        "--json",
    ]);
    assert!((q["exceed"].as_f64().unwrap() - 0.2).abs() < 1e-9);
}

#[test]
fn fit_reports_the_law_and_its_tests() {
    let tmp = tempfile::tempdir().unwrap();
    let path = exponential_parquet(tmp.path());
    let p = path.display().to_string();
    let f = json_of(&[
        "fit",
        &p,
        "--column",
        "szz",
        "--dist",
        "exponential",
        "--json",
    ]);
    for k in [
        "n",
        "mean",
        "mean_ci",
        "params",
        "ks_statistic",
        "ks_pvalue",
        "ks_pvalue_bootstrap",
        "ad_statistic",
    ] {
        assert!(!f[k].is_null(), "fit lacks {k}: {f}");
    }
    assert_eq!(f["n"], 500);
}

#[test]
fn statistics_verbs_refuse_bad_input_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let path = exponential_parquet(tmp.path());
    let p = path.display().to_string();
    // Bad input: one line, non-zero, the argument named.
    for (args, needle) in [
        (
            vec!["fit", p.as_str(), "--column", "nope", "--dist", "normal"],
            "nope",
        ),
        (
            vec!["fit", p.as_str(), "--column", "szz", "--dist", "weibull"],
            "weibull",
        ),
        (
            vec![
                "fit",
                "/no/such.parquet",
                "--column",
                "szz",
                "--dist",
                "normal",
            ],
            "/no/such.parquet",
        ),
        (
            vec!["reliability", "--particles", "0", "--exceed", "0.1"],
            "particles",
        ),
        // A negative number after a flag is refused as that flag's value, the flag named.
        (
            vec!["reliability", "--particles", "-3", "--exceed", "0.1"],
            "'--particles <PARTICLES>'",
        ),
        (vec!["analyze", "x", "--bootstrap", "-1"], "'--bootstrap"),
        (
            vec![
                "theory", "--gamma", "-1", "--k0", "0.5", "--x", "0", "--depth", "0.1",
            ],
            "gamma",
        ),
        (
            vec![
                "theory",
                "--gamma",
                "1",
                "--k0",
                "0.5",
                "--x",
                "0",
                "--depth",
                "0.1",
                "--pressure",
                "5",
            ],
            "load-width",
        ),
    ] {
        let o = mesogeo(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    // A truncated Parquet file is refused, naming it.
    let bytes = std::fs::read(&path).unwrap();
    let torn = tmp.path().join("torn.parquet");
    std::fs::write(&torn, &bytes[..bytes.len() / 2]).unwrap();
    let t = torn.display().to_string();
    let o = mesogeo(&["fit", &t, "--column", "szz", "--dist", "normal"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("torn.parquet"));
}

#[test]
fn analyze_compares_a_small_ensemble_with_theory() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), &scene_text());
    let ens = tmp.path().join("ens");
    for seed in 1..=4 {
        let out = ens.join(format!("e{seed}")).display().to_string();
        // Deep enough for the gravity regression (K0 and n come from it).
        let o = mesogeo(&[
            "run",
            &scene,
            "--out",
            &out,
            "--seed",
            &seed.to_string(),
            "--set",
            "particles.count=150",
            "--set",
            "domain.width=0.1",
            "--set",
            "control_points.0.depth=0.05",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let v = json_of(&[
        "analyze",
        &ens.display().to_string(),
        "--bootstrap",
        "20",
        "--json",
    ]);
    assert_eq!(v["experiments"], 4);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3, "one point, three components");
    for r in rows {
        assert_eq!(r["n"], 4);
        assert!(r["expected_mean"].is_f64() && r["sample_mean"].is_f64());
    }
    assert!(ens.join("report/comparison.parquet").exists());
    // Every figure, as SVG and PNG, and nothing half-written.
    let figs = v["figures"].as_array().unwrap();
    assert_eq!(figs.len(), 18, "{figs:?}");
    for stem in [
        "C_szz_pdf",
        "C_szz_pdf_log",
        "C_szz_qq",
        "C_sxx_pdf",
        "C_sxx_pdf_log",
        "C_sxx_qq",
        "C_k0",
        "profile",
    ] {
        let svg = std::fs::read_to_string(ens.join(format!("report/{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{stem}");
        // Symbols with true subscripts: Σzz, σzz, K₀ (the K0 ratio on a log axis: 10⁰ is 1).
        assert!(
            svg.contains("<tspan baseline-shift=\"sub\"") && !svg.contains("S_zz"),
            "{stem}"
        );
        let png = std::fs::read(ens.join(format!("report/{stem}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{stem}");
        // 2000 x 1500 px: print resolution.
        let (w, h) = (
            u32::from_be_bytes([png[16], png[17], png[18], png[19]]),
            u32::from_be_bytes([png[20], png[21], png[22], png[23]]),
        );
        assert_eq!((w, h), (2000, 1500), "{stem}");
    }
    let k0 = std::fs::read_to_string(ens.join("report/C_k0.svg")).unwrap();
    assert!(
        k0.contains("K₀") && k0.contains("\n1\n</text>"),
        "the decade 1 on the K₀ axis"
    );
    // The report: packing statistics, reliability, the row correlation, every figure.
    let md = std::fs::read_to_string(ens.join("report/report.md")).unwrap();
    for section in [
        "## Packing",
        "## Reliability",
        "## Spatial correlation",
        "C_k0.png",
        "backend rapier (preset balanced)",
        "analysed by mesogeo",
        "## Which law the data prefer",
        "## Reliability of N neighbouring grains",
        "## K₀ at the control points",
        "ratio of means",
    ] {
        assert!(md.contains(section), "report.md lacks {section}");
    }
    for table in ["packing.parquet", "correlation.parquet"] {
        let f = std::fs::File::open(ens.join("report").join(table)).unwrap();
        assert!(
            ParquetReader::new(f).finish().unwrap().height() > 0,
            "{table}"
        );
    }
    // A folder holding another scene is refused.
    let other = ens.join("other").display().to_string();
    let o = mesogeo(&[
        "run",
        &scene,
        "--out",
        &other,
        "--set",
        "particles.count=41",
    ]);
    assert!(o.status.success());
    let o = mesogeo(&["analyze", &ens.display().to_string()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("different scenes"));
}

#[test]
fn bench_tradeoff_reports_every_backend_and_preset() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("t").display().to_string();
    let v = json_of(&[
        "bench",
        "tradeoff",
        "--quick",
        "--set",
        "particles.count=60",
        "--set",
        "domain.width=0.08",
        "--out",
        &out,
        "--json",
    ]);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    let names: Vec<(String, String)> = rows
        .iter()
        .map(|r| {
            (
                r["backend"].as_str().unwrap().to_string(),
                r["preset"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert!(names.contains(&("rapier".into(), "fast".into())));
    assert!(names.contains(&("dem".into(), "accurate".into())));
    for r in rows {
        assert_eq!(r["experiments"].as_u64(), Some(2), "{r}");
        for k in [
            "steps",
            "floor_err",
            "unbalanced_err",
            "overlap_err",
            "szz_ks",
        ] {
            assert!(r[k].is_number(), "{k} in {r}");
        }
        // Estimates carry their interval over the two packings.
        for k in ["wall_time", "porosity", "k0", "szz_cv", "porosity_diff"] {
            let e = &r[k];
            let (v, lo, hi) = (e["value"].as_f64(), e["lo"].as_f64(), e["hi"].as_f64());
            assert!(v.is_some() && lo.is_some() && hi.is_some(), "{k} in {r}");
            assert!(lo <= v && v <= hi, "{k} in {r}");
        }
        assert!(r["floor_err"].as_f64().unwrap() < 0.01, "{r}");
    }
    // The reference row is the last: zero distance to itself, and no difference.
    assert_eq!(rows[5]["szz_ks"].as_f64(), Some(0.0));
    assert_eq!(rows[5]["porosity_diff"]["value"].as_f64(), Some(0.0));
    assert!(std::path::Path::new(&out).join("tradeoff.parquet").exists());
    // The Pareto plots, as SVG and PNG.
    assert_eq!(v["figures"].as_array().map(Vec::len), Some(6), "{v}");
    for f in ["porosity", "cv", "sigma"] {
        for ext in ["svg", "png"] {
            let name = format!("pareto_{f}.{ext}");
            assert!(std::path::Path::new(&out).join(&name).exists(), "{name}");
        }
    }
}

/// A truncated Parquet part (a copy cut short, a full disk) fed to analyze: a one-line error
/// naming the file, a non-zero exit, and no report that looks complete.
#[test]
fn analyze_refuses_a_truncated_part() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), &scene_text());
    let ens = tmp.path().join("ens");
    let o = mesogeo(&[
        "ensemble",
        &scene,
        "--experiments",
        "2",
        "--out",
        &ens.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let part = ens.join("parts/e000001/samples.parquet");
    let bytes = std::fs::read(&part).unwrap();
    std::fs::write(&part, &bytes[..bytes.len() / 2]).unwrap();
    let o = mesogeo(&["analyze", &ens.display().to_string()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(
        err.contains("e000001") && err.contains("samples.parquet"),
        "{err}"
    );
    assert!(!ens.join("report/comparison.parquet").exists());
}

/// `[output] tables` keeps only what is asked for (the summary always); a table name that
/// does not exist is refused.
#[test]
fn output_tables_write_only_what_is_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), &scene_text());
    let out = tmp.path().join("run");
    let o = mesogeo(&[
        "run",
        &scene,
        "--out",
        &out.display().to_string(),
        "--set",
        "output.tables=[\"samples\"]",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files, ["samples.parquet", "scene.toml", "summary.parquet"]);
    let o = mesogeo(&[
        "run",
        &scene,
        "--out",
        &tmp.path().join("bad").display().to_string(),
        "--set",
        "output.tables=[\"forces\"]",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("forces") && err.contains("samples"),
        "{err}"
    );
}

/// Pour once, load many: a run starts from another run's bed (`--from`), records where
/// its bed came from, refuses a bed of other grains naming the group, and a loading that
/// fails keeps its last state with `--keep-failed`, marked as not settled and without a
/// summary.
#[test]
fn footing_runs_load_a_saved_bed_and_keep_a_failed_state() {
    let tmp = tempfile::tempdir().unwrap();
    let text = common::scene_toml("cli-bed", 5, 300, 0.2)
        + "\n[footing]\nwidth = 0.04\npressure = 5000.0\nprotocol = \"push\"\nspeed = 0.05\n\
           [[control_points]]\nname = \"O\"\nx = 0.0\ndepth = 0.04\narea = 2.5e-5\n";
    let scene = scene_file(tmp.path(), &text);
    let frictionless = "particles.friction_angle=0.0";
    let bed = tmp.path().join("bed");
    let bed_s = bed.display().to_string();
    let s = json_of(&[
        "run",
        &scene,
        "--out",
        &bed_s,
        "--set",
        frictionless,
        "--json",
    ]);
    assert_eq!(s["footing_outcome"], "triggered", "{s}");
    assert_eq!(s["footing_protocol"], "push");
    assert!(bed.join("bed.parquet").exists() && bed.join("bed_springs.parquet").exists());
    // The same bed under a dead load.
    let held = tmp.path().join("held").display().to_string();
    let s = json_of(&[
        "run",
        &scene,
        "--out",
        &held,
        "--from",
        &bed_s,
        "--set",
        frictionless,
        "--set",
        "footing.protocol=\"dead_load\"",
        "--set",
        "footing.pressure=4000",
        "--json",
    ]);
    assert_eq!(s["footing_outcome"], "held", "{s}");
    assert_eq!(s["bed"], bed_s.as_str());
    assert_eq!(s["seed"], 5);
    // Other grains: refused, naming the group.
    let o = mesogeo(&[
        "run",
        &scene,
        "--out",
        &held,
        "--force",
        "--from",
        &bed_s,
        "--set",
        frictionless,
        "--set",
        "particles.dispersion=0.1",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("[particles]"), "{err}");
    // A dead load the bed cannot carry, with --keep-failed.
    let fail = tmp.path().join("fail");
    let o = mesogeo(&[
        "run",
        &scene,
        "--out",
        &fail.display().to_string(),
        "--from",
        &bed_s,
        "--set",
        frictionless,
        "--set",
        "footing.protocol=\"dead_load\"",
        "--set",
        "footing.pressure=50000",
        "--keep-failed",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("punched through") || err.contains("reached the floor"),
        "{err}"
    );
    let kept = fail.join("unsettled");
    let note = std::fs::read_to_string(kept.join("NOT_SETTLED.txt")).expect("marked");
    assert!(
        note.starts_with("NOT SETTLED") && note.contains("footing"),
        "{note}"
    );
    for t in ["particles", "contacts", "footing"] {
        assert!(kept.join(format!("{t}.parquet")).exists(), "{t}");
    }
    assert!(!kept.join("summary.parquet").exists() && !fail.join("summary.parquet").exists());
    // A pour that does not settle keeps its last state the same way.
    let unpoured = tmp.path().join("unpoured");
    let o = mesogeo(&[
        "run",
        &scene,
        "--out",
        &unpoured.display().to_string(),
        "--set",
        "settle.max_sim_time=0.05",
        "--set",
        "settle.check_interval=0.01",
        "--keep-failed",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("did not settle"),
        "{err}"
    );
    let kept = unpoured.join("unsettled");
    let note = std::fs::read_to_string(kept.join("NOT_SETTLED.txt")).expect("marked");
    assert!(note.contains("did not settle"), "{note}");
    assert!(kept.join("particles.parquet").exists());
    assert!(!unpoured.join("summary.parquet").exists());
    // An ensemble's --from needs an ensemble of beds.
    let o = mesogeo(&[
        "ensemble",
        &scene,
        "--experiments",
        "1",
        "--out",
        &tmp.path().join("ens").display().to_string(),
        "--from",
        &bed_s,
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("parts/"), "{err}");
}

/// The resolved `scene.toml` a run writes holds every override, the seed included: run
/// again from it alone, it gives the same bytes (wall times aside, in the summary). A scene
/// without control points says what it will not produce.
#[test]
fn a_stored_scene_reproduces_its_run() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), &scene_text());
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let o = mesogeo(&[
        "run",
        &scene,
        "--out",
        a.to_str().unwrap(),
        "--seed",
        "9",
        "--preset",
        "accurate",
        "--set",
        "particles.count=50",
        "--set",
        "particles.restitution=0.3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stored = a.join("scene.toml").display().to_string();
    let o = mesogeo(&["run", &stored, "--out", b.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "particles.parquet",
        "contacts.parquet",
        "stress.parquet",
        "samples.parquet",
        "profile.parquet",
        "scene.toml",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs when rerun from the stored scene");
    }
    let text = common::scene_toml("bare", 2, 40, 0.08);
    let bare = common::scene_file(tmp.path(), "bare.toml", &text);
    let c = tmp.path().join("c");
    let o = mesogeo(&["run", &bare, "--out", c.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no [[control_points]] or [[control_rows]]"),
        "{err}"
    );
}

/// Each kind of failure has its own exit code (README: usage 2, bad input 3, a physics
/// outcome 4, output 5) and one line naming its cause once: an override's error names the
/// override, clap's suggestion is kept, an OS error is not repeated, no Rust type leaks.
#[test]
fn exit_codes_tell_failures_apart() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), &scene_text());
    let out = tmp.path().join("out");
    let o = out.to_str().unwrap();
    let blocker = tmp.path().join("a_file");
    std::fs::write(&blocker, "").unwrap();
    let under_file = blocker.join("out").display().to_string();
    let cases: &[(&[&str], i32, &str)] = &[
        (&["run", &scene, "--out", o, "--sed", "3"], 2, "'--seed'"),
        (&["run", &scene], 2, "--out"),
        (
            &[
                "run",
                &scene,
                "--out",
                o,
                "--set",
                "particles.count=\"many\"",
            ],
            3,
            "--set particles.count=\"many\": invalid type",
        ),
        (
            &["run", &scene, "--out", o, "--set", "particles=3"],
            3,
            "expected a table",
        ),
        (&["run", "/no/such.toml", "--out", o], 3, "/no/such.toml"),
        (&["analyze", "/no/such/folder"], 3, "/no/such/folder"),
        (
            &[
                "run",
                &scene,
                "--out",
                o,
                "--set",
                "settle.max_sim_time=0.05",
            ],
            4,
            "did not settle",
        ),
        (
            &[
                "run",
                &scene,
                "--out",
                o,
                "--set",
                "particles.youngs_modulus=1e3",
            ],
            4,
            "unphysical",
        ),
        (&["run", &scene, "--out", &under_file], 5, "writing"),
    ];
    for (args, code, needle) in cases {
        let r = mesogeo(args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(*code), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(common::error_lines(&err), 1, "{args:?}: {err}");
        assert!(!err.contains("struct "), "{args:?}: {err}");
        let os = "(os error";
        assert!(err.matches(os).count() <= 1, "{args:?}: {err}");
    }
}

/// `--help` lists the possible values of every closed set and has help for every flag; a
/// value outside a set is refused by name; `fit` prints a table unless `--json`; `theory`
/// needs `--x` only with a strip load.
#[test]
fn help_lists_values_and_every_flag_has_help() {
    for (verb, values) in [
        (
            "run",
            &["rapier", "dem", "fast", "balanced", "accurate"][..],
        ),
        ("ensemble", &["rapier", "dem"][..]),
        ("fit", &["exponential", "normal", "laplace", "k0ratio"][..]),
        ("bench", &["tradeoff"][..]),
    ] {
        let o = mesogeo(&[verb, "--help"]);
        let text = String::from_utf8_lossy(&o.stdout);
        for v in values {
            assert!(
                text.contains(&format!("- {v}")),
                "{verb} --help: {v}\n{text}"
            );
        }
    }
    for verb in [
        "run",
        "ensemble",
        "theory",
        "reliability",
        "bench",
        "export",
        "fit",
        "analyze",
        "compare",
    ] {
        let o = mesogeo(&[verb, "--help"]);
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        // A flag's help follows its name on the same line (clap's short layout) or on the
        // next, indented deeper (the long layout).
        let lines: Vec<&str> = text.lines().collect();
        for (k, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            if t.starts_with("--") && !t.starts_with("--help") && l.starts_with("      ") {
                let same_line = t.split("  ").filter(|w| !w.trim().is_empty()).count() > 1;
                let next = lines.get(k + 1).copied().unwrap_or("");
                let below = next.starts_with("          ") && !next.trim().is_empty();
                assert!(same_line || below, "{verb}: {t} has no help\n{text}");
            }
        }
    }
    let o = mesogeo(&["run", "x.toml", "--out", "o", "--preset", "turbo"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("possible values: fast, balanced, accurate"),
        "{err}"
    );
    let o = mesogeo(&["theory", "--gamma", "2e4", "--k0", "0.5", "--depth", "0.3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("szz = 6.000000e3") && !text.contains("-0.00"),
        "{text}"
    );
    let o = mesogeo(&[
        "theory",
        "--gamma",
        "2e4",
        "--k0",
        "0.5",
        "--depth",
        "0.3",
        "--pressure",
        "1e3",
        "--load-width",
        "0.045",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--pressure needs --x"));
    let tmp = tempfile::tempdir().unwrap();
    let file = exponential_parquet(tmp.path());
    let f = file.to_str().unwrap();
    let o = mesogeo(&[
        "fit",
        f,
        "--column",
        "szz",
        "--dist",
        "exponential",
        "--bootstrap",
        "20",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("Kolmogorov-Smirnov") && text.contains("exponential law: mean = "),
        "{text}"
    );
    assert!(
        serde_json::from_str::<serde_json::Value>(&text).is_err(),
        "{text}"
    );
}

/// The binary writes completion scripts from its own argument definitions.
#[test]
fn completions_are_generated_for_the_shells() {
    for (shell, mark) in [
        ("bash", "complete -F _mesogeo"),
        ("zsh", "#compdef mesogeo"),
        ("fish", "complete -c mesogeo"),
    ] {
        let o = mesogeo(&["completions", shell]);
        assert!(o.status.success(), "{shell}");
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.contains(mark),
            "{shell}: {}",
            &text[..text.len().min(300)]
        );
        assert!(
            text.contains("ensemble") && text.contains("experiments"),
            "{shell}"
        );
    }
}

/// A run refuses a folder with anything in it unless --force, which replaces the earlier
/// run's files (its VTK too) and keeps the user's; a run and an ensemble never share a
/// folder.
#[test]
fn output_folders_do_not_mix() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene_file(tmp.path(), &scene_text());
    let out = tmp.path().join("run");
    let o_s = out.display().to_string();
    let run = |extra: &[&str]| {
        let mut args = vec!["run", &scene, "--out", &o_s];
        args.extend_from_slice(extra);
        mesogeo(&args)
    };
    assert!(run(&["--vtk"]).status.success());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("is not empty") && err.contains("--force"),
        "{err}"
    );
    let o = run(&["--force", "--set", "particles.count=30"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !out.join("disks.vtp").exists(),
        "the earlier run's VTK stayed"
    );
    assert!(
        out.join("notes.txt").exists(),
        "a file of the user's was removed"
    );
    let particles = common::read_table(&out.join("particles.parquet"));
    assert_eq!(particles.height(), 30);
    // An ensemble into the run's folder, and a run into an ensemble's: refused.
    let o = mesogeo(&["ensemble", &scene, "--experiments", "1", "--out", &o_s]);
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("a run's folder"));
    let ens = tmp.path().join("ens");
    let e_s = ens.display().to_string();
    let o = mesogeo(&["ensemble", &scene, "--experiments", "1", "--out", &e_s]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = mesogeo(&["run", &scene, "--out", &e_s, "--force"]);
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("an ensemble folder"));
    // An ensemble into a folder of other files.
    let other = tmp.path().join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("data.csv"), "1").unwrap();
    let o = mesogeo(&[
        "ensemble",
        &scene,
        "--experiments",
        "1",
        "--out",
        &other.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds no ensemble"));
}

/// `fit --dist k0ratio` takes a ratio of two columns, never a stress column; a law on
/// [0, inf) says what it did with negative values.
#[test]
fn fit_takes_ratios_and_states_what_it_did_with_negatives() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("r.parquet");
    let n = 400;
    // sxx and szz independent exponentials (means 0.8 and 1): K = sxx / szz follows eq. 9
    // with median 0.8; three slightly negative sxx.
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut exp = |m: f64| -m * (1.0 - rng.random::<f64>()).ln();
    let szz: Vec<f64> = (0..n).map(|_| exp(1.0)).collect();
    let mut sxx: Vec<f64> = (0..n).map(|_| exp(0.8)).collect();
    sxx[0] = -0.01;
    sxx[1] = -0.02;
    sxx[2] = -0.001;
    let mut df = DataFrame::new(
        n,
        vec![
            Column::from(Series::new("sxx".into(), sxx)),
            Column::from(Series::new("szz".into(), szz)),
        ],
    )
    .unwrap();
    ParquetWriter::new(std::fs::File::create(&path).unwrap())
        .finish(&mut df)
        .unwrap();
    let f = path.to_str().unwrap();
    let o = mesogeo(&["fit", f, "--column", "szz", "--dist", "k0ratio"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--ratio sxx/szz"));
    let v = json_of(&[
        "fit",
        f,
        "--ratio",
        "sxx/szz",
        "--dist",
        "k0ratio",
        "--bootstrap",
        "0",
        "--json",
    ]);
    assert_eq!(v["n"], 397, "{v}");
    let c = v["params"]["c"].as_f64().unwrap();
    assert!((c - 0.8).abs() < 0.15, "median {c}");
    let o = mesogeo(&[
        "fit",
        f,
        "--column",
        "sxx",
        "--dist",
        "exponential",
        "--bootstrap",
        "0",
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("3 negative values of sxx left out"));
    let o = mesogeo(&[
        "fit",
        f,
        "--column",
        "sxx",
        "--dist",
        "exponential",
        "--negatives",
        "refuse",
    ]);
    assert_eq!(o.status.code(), Some(3));
}
