//! Point sets: a row of control points expands into named points with their row in
//! `samples.parquet`, and `mesogeo compare` reads two ensembles of such rows and reports
//! experiment-level statistics, differences and permutation tests.

mod common;

use std::path::Path;

use common::{mesogeo, strings};
use mesogeo::geo_io::{column_f64, read_parquet, read_parts};

/// 300 disks in a 0.15 m box (about 0.16 m deep) with a row set at two depths, a point
/// every 3 D and 2 D from the walls: 13 points a row.
fn row_scene(dir: &Path) -> String {
    let text = common::scene_toml("rows", 5, 300, 0.15)
        + "\n[[control_rows]]\nname = \"R\"\ndepths = [0.03, 0.06]\nspacing_diameters = 3.0\n\
           wall_margin_diameters = 1.5\narea = 2.5e-5\n[output]\ntables = [\"samples\", \"profile\"]\n";
    common::scene_file(dir, "rows.toml", &text)
}

#[test]
fn a_row_set_writes_one_sample_per_point_with_its_row() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = row_scene(tmp.path());
    let out = tmp.path().join("run");
    let o = mesogeo(&["run", &scene, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let df = read_parquet(&out.join("samples.parquet")).unwrap();
    // 0.15 m less 2 x 1.5 D = 0.12 m at 0.03 m spacing: 5 columns, symmetric about 0.
    assert_eq!(df.height(), 10);
    let rows = strings(&df, "row");
    let names = strings(&df, "point");
    let x = column_f64(&df, "x", &out).unwrap();
    let depth = column_f64(&df, "depth", &out).unwrap();
    for k in 0..10 {
        let want = if k < 5 { 0.03 } else { 0.06 };
        assert_eq!(depth[k], want);
        assert_eq!(rows[k], format!("R@{want}"));
        assert_eq!(names[k], format!("R_{}_{:02}", k / 5, k % 5));
        assert!(
            (x[k] - 0.03 * ((k % 5) as f64 - 2.0)).abs() < 1e-12,
            "{x:?}"
        );
    }
    assert!(strings(&df, "set").iter().all(|s| s == "R"));
}

#[test]
fn bad_rows_are_refused_naming_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = row_scene(tmp.path());
    for (set, field) in [
        ("control_rows.0.depths=[]", "control_rows[0].depths"),
        (
            "control_rows.0.depths=[0.1, -1.0]",
            "control_rows[0].depths[1]",
        ),
        (
            "control_rows.0.spacing_diameters=0",
            "control_rows[0].spacing_diameters",
        ),
        (
            "control_rows.0.wall_margin_diameters=100",
            "control_rows[0].wall_margin_diameters",
        ),
        ("control_rows.0.name=\"a@b\"", "control_rows[0].name"),
    ] {
        let out = tmp.path().join("bad");
        let o = mesogeo(&["run", &scene, "--out", out.to_str().unwrap(), "--set", set]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(field), "{set}: {err}");
        assert!(!out.exists(), "{set}: wrote output");
    }
}

#[test]
fn compare_reports_two_ensembles_with_experiment_level_statistics() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = row_scene(tmp.path());
    let (a, b) = (tmp.path().join("fast"), tmp.path().join("accurate"));
    for (dir, preset) in [(&a, "fast"), (&b, "accurate")] {
        let o = mesogeo(&[
            "ensemble",
            &scene,
            "--experiments",
            "4",
            "--out",
            dir.to_str().unwrap(),
            "--preset",
            preset,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let out = tmp.path().join("cmp");
    let o = mesogeo(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--reps",
        "199",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["reference"], "rapier fast");
    let stats = read_parquet(&out.join("compare.parquet")).unwrap();
    let ens = strings(&stats, "ensemble");
    let stat = strings(&stats, "statistic");
    let row = strings(&stats, "row");
    let value = column_f64(&stats, "value", &out).unwrap();
    let (lo, hi) = (
        column_f64(&stats, "lo", &out).unwrap(),
        column_f64(&stats, "hi", &out).unwrap(),
    );
    let diff = column_f64(&stats, "difference", &out).unwrap();
    let g = column_f64(&stats, "experiments", &out).unwrap();
    let n = column_f64(&stats, "samples", &out).unwrap();
    // The mean of S_zz in the deeper row, from the samples themselves.
    let samples = read_parts(&b, "samples.parquet").unwrap();
    let r = strings(&samples, "row");
    let szz = column_f64(&samples, "szz", &b).unwrap();
    let deep: Vec<f64> = (0..r.len())
        .filter(|&k| r[k] == "R@0.06")
        .map(|k| szz[k])
        .collect();
    let want = deep.iter().sum::<f64>() / deep.len() as f64;
    let k = (0..ens.len())
        .find(|&k| ens[k] == "rapier accurate" && row[k] == "R@0.06" && stat[k] == "szz_mean")
        .expect("a szz_mean row");
    assert!((value[k] / want - 1.0).abs() < 1e-12);
    assert_eq!((g[k], n[k]), (4.0, 20.0));
    assert!(lo[k] < value[k] && value[k] < hi[k] && diff[k].is_finite());
    // Every statistic of every row, for both ensembles; the reference has no difference.
    for s in [
        "szz_q90",
        "sxx_p_gt_2mean",
        "szz_over_gamma_z",
        "k0_slab",
        "porosity",
    ] {
        assert_eq!(
            stat.iter().filter(|x| *x == s).count(),
            if s == "porosity" { 2 } else { 4 }
        );
    }
    assert!((0..ens.len()).all(|k| ens[k] != "rapier fast" || diff[k].is_nan()));
    let tests = read_parquet(&out.join("compare_tests.parquet")).unwrap();
    assert_eq!(tests.height(), 4);
    let p = column_f64(&tests, "p_value", &out).unwrap();
    assert!(p.iter().all(|p| *p > 0.0 && *p <= 1.0));
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    assert!(md.contains("Permutation tests") && md.contains("R_0.06_szz_pdf.png"));
    assert!(out.join("R_0.06_szz_tail.svg").exists());
    // Another pour is not another backend: refused, naming both folders.
    let other = tmp.path().join("other");
    let o = mesogeo(&[
        "ensemble",
        &scene,
        "--experiments",
        "2",
        "--out",
        other.to_str().unwrap(),
        "--set",
        "particles.count=250",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = mesogeo(&[
        "compare",
        a.to_str().unwrap(),
        other.to_str().unwrap(),
        "--out",
        tmp.path().join("bad").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("different physical scenes"),
        "{err}"
    );
}
