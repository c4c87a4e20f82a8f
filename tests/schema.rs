//! The Parquet schema is defined once (`geo_core::schema`): the files a run writes have
//! exactly its columns, and `docs/output-format.md` documents every one of them.

mod common;

use mesogeo::geo_core::schema::TABLES;

#[test]
fn the_output_format_documents_every_column() {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/output-format.md"
    ))
    .unwrap();
    for t in TABLES {
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| `{}.parquet`", t.name)))
            .unwrap_or_else(|| panic!("no row for {}.parquet", t.name));
        for c in t.columns {
            assert!(
                row.contains(&format!("`{}`", c.name)),
                "{}.{} is not documented",
                t.name,
                c.name
            );
        }
    }
}

#[test]
fn a_run_writes_exactly_the_schema_columns() {
    let tmp = tempfile::tempdir().unwrap();
    let text = common::scene_toml("schema", 4, 40, 0.08) + &common::control_point(0.02);
    let scene = common::scene_file(tmp.path(), "s.toml", &text);
    let out = tmp.path().join("run");
    let o = common::mesogeo(&["run", &scene, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for t in TABLES.iter().filter(|t| t.name != "footing") {
        let df = common::read_table(&out.join(format!("{}.parquet", t.name)));
        let names: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|s| s.to_string())
            .collect();
        let want: Vec<&str> = t.columns.iter().map(|c| c.name).collect();
        assert_eq!(names, want, "{}", t.name);
    }
}

/// Every Parquet file carries its schema version, and a run's tables the unit of each
/// column, in the file's key-value metadata (what pyarrow's `read_metadata(f).metadata` and
/// polars' `read_parquet_metadata` return).
#[test]
fn parquet_files_carry_units_and_the_schema_version() {
    let tmp = tempfile::tempdir().unwrap();
    let text = common::scene_toml("meta", 2, 40, 0.08) + &common::control_point(0.02);
    let scene = common::scene_file(tmp.path(), "s.toml", &text);
    let out = tmp.path().join("out");
    let o = common::mesogeo(&["run", &scene, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for t in mesogeo::geo_core::schema::TABLES {
        let path = out.join(format!("{}.parquet", t.name));
        if !path.exists() {
            continue; // control and footing: Case 2 only
        }
        use polars::prelude::SerReader;
        let mut r = polars::prelude::ParquetReader::new(std::fs::File::open(&path).unwrap());
        let meta = r.get_metadata().unwrap().clone();
        let kv: std::collections::HashMap<String, String> = meta
            .key_value_metadata
            .iter()
            .flatten()
            .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
            .collect();
        assert_eq!(
            kv.get("mesogeo:schema_version").map(String::as_str),
            Some(mesogeo::geo_core::schema::SCHEMA_VERSION),
            "{}",
            t.name
        );
        assert_eq!(kv.get("mesogeo:table").map(String::as_str), Some(t.name));
        let units: serde_json::Value =
            serde_json::from_str(&kv["mesogeo:units"]).expect("units are JSON");
        for c in t.columns {
            assert_eq!(units[c.name], c.unit, "{}.{}", t.name, c.name);
        }
    }
}
