//! The Parquet schema is defined once (`geo_core::schema`): the files a run writes have
//! exactly its columns, and `docs/output-format.md` documents every one of them.

mod common;

use mesogeo::geo_core::schema::{
    Table, bed, bed_springs, contacts, control, footing, particles, profile, samples, stress,
    summary,
};

const TABLES: [Table; 10] = [
    particles::TABLE,
    contacts::TABLE,
    stress::TABLE,
    samples::TABLE,
    profile::TABLE,
    control::TABLE,
    footing::TABLE,
    summary::TABLE,
    bed::TABLE,
    bed_springs::TABLE,
];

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
