//! Atomic Parquet writing and checked reading.

use std::fs::File;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::IoError;

pub(crate) fn file_err(path: &Path) -> impl FnOnce(std::io::Error) -> IoError + '_ {
    move |source| IoError::File {
        path: path.display().to_string(),
        source,
    }
}

fn tmp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// The file-level key-value metadata of `NAME.parquet` (pyarrow:
/// `pq.read_metadata(f).metadata`; polars: `pl.read_parquet_metadata(f)`; checked with
/// pyarrow): `mesogeo:schema_version`, `mesogeo:version`, and for a
/// table of `geo_core::schema` its name and `mesogeo:units`, a JSON object of each
/// column's SI unit (`-` for a pure number).
pub fn file_metadata(path: &Path) -> Vec<(String, String)> {
    let mut kv = vec![
        (
            "mesogeo:schema_version".to_string(),
            geo_core::schema::SCHEMA_VERSION.to_string(),
        ),
        (
            "mesogeo:version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
    ];
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    if let Some(t) = stem.as_deref().and_then(geo_core::schema::table_named) {
        let units: serde_json::Map<String, serde_json::Value> = t
            .columns
            .iter()
            .map(|c| (c.name.to_string(), c.unit.into()))
            .collect();
        kv.push(("mesogeo:table".to_string(), t.name.to_string()));
        kv.push((
            "mesogeo:units".to_string(),
            serde_json::Value::Object(units).to_string(),
        ));
    }
    kv
}

/// Writes `df` to a temporary file beside `path`; returns that temporary path.
fn write_tmp(df: &mut DataFrame, path: &Path) -> Result<PathBuf, IoError> {
    let tmp = tmp_name(path);
    let file = File::create(&tmp).map_err(file_err(&tmp))?;
    let res = ParquetWriter::new(file)
        .with_statistics(StatisticsOptions::default())
        .with_key_value_metadata(Some(KeyValueMetadata::from_static(file_metadata(path))))
        .finish(df);
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(IoError::Parquet {
            path: tmp.display().to_string(),
            message: e.to_string(),
        });
    }
    let f = File::open(&tmp).map_err(file_err(&tmp))?;
    f.sync_all().map_err(file_err(&tmp))?;
    Ok(tmp)
}

/// Writes `df` to `path` through a temporary name and a rename.
pub fn write_parquet_atomic(df: &mut DataFrame, path: &Path) -> Result<(), IoError> {
    let tmp = write_tmp(df, path)?;
    std::fs::rename(&tmp, path).map_err(file_err(path))
}

/// The files of one experiment in a run folder.
#[derive(Debug, Clone)]
pub struct ExperimentFiles {
    pub files: Vec<PathBuf>,
}

/// Writes the tables of one experiment into `dir` (created if needed) as `NAME.parquet`.
/// All are written to temporary names first; `summary` (the last table given) is renamed
/// last, so a folder with a summary holds a complete experiment.
pub fn write_experiment(
    dir: &Path,
    tables: &mut [(&str, DataFrame)],
) -> Result<ExperimentFiles, IoError> {
    std::fs::create_dir_all(dir).map_err(file_err(dir))?;
    let mut staged = Vec::new();
    for (name, df) in tables.iter_mut() {
        let path = dir.join(format!("{name}.parquet"));
        match write_tmp(df, &path) {
            Ok(tmp) => staged.push((tmp, path)),
            Err(e) => {
                for (tmp, _) in &staged {
                    let _ = std::fs::remove_file(tmp);
                }
                return Err(e);
            }
        }
    }
    let mut files = Vec::new();
    for (tmp, path) in staged {
        std::fs::rename(&tmp, &path).map_err(file_err(&path))?;
        files.push(path);
    }
    Ok(ExperimentFiles { files })
}

/// Reads a Parquet file, naming it in the error when it is missing or corrupt.
pub fn read_parquet(path: &Path) -> Result<DataFrame, IoError> {
    let file = File::open(path).map_err(file_err(path))?;
    ParquetReader::new(file)
        .finish()
        .map_err(|e| IoError::Parquet {
            path: path.display().to_string(),
            message: e.to_string(),
        })
}

/// Writes `text` to `path` through a temporary name and a rename.
pub fn write_text_atomic(path: &Path, text: &str) -> Result<(), IoError> {
    write_bytes_atomic(path, text.as_bytes())
}

/// Writes `bytes` to `path` through a temporary name and a rename.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let tmp = tmp_name(path);
    std::fs::write(&tmp, bytes).map_err(file_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(file_err(path))
}
