//! Atomic Parquet writing and checked reading.

use std::fs::File;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::IoError;

fn file_err(path: &Path) -> impl FnOnce(std::io::Error) -> IoError + '_ {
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

/// Writes `df` to a temporary file beside `path`; returns that temporary path.
fn write_tmp(df: &mut DataFrame, path: &Path) -> Result<PathBuf, IoError> {
    let tmp = tmp_name(path);
    let file = File::create(&tmp).map_err(file_err(&tmp))?;
    let res = ParquetWriter::new(file)
        .with_statistics(StatisticsOptions::default())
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

/// Every file named `name` under `dir` (recursively), sorted by path. Hidden entries (a
/// name starting with `.`) are skipped: they are the temporary folders and files of parts
/// still being written, which a reader must never count.
pub fn find_parts(dir: &Path, name: &str) -> Result<Vec<PathBuf>, IoError> {
    find_files(dir, |p| p.file_name().is_some_and(|n| n == name))
}

/// Every file under `dir` (recursively) whose path `keep` accepts, sorted by path; hidden
/// entries are skipped as in [`find_parts`].
pub fn find_files(dir: &Path, keep: impl Fn(&Path) -> bool) -> Result<Vec<PathBuf>, IoError> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).map_err(file_err(&d))? {
            let e = e.map_err(file_err(&d))?;
            let p = e.path();
            if e.file_name().to_string_lossy().starts_with('.') {
                continue;
            }
            if p.is_dir() {
                stack.push(p);
            } else if keep(&p) {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Reads and concatenates every `name` Parquet file under `dir`; a corrupt part is an error
/// that names it.
pub fn read_parts(dir: &Path, name: &str) -> Result<DataFrame, IoError> {
    let parts = find_parts(dir, name)?;
    let mut acc: Option<DataFrame> = None;
    for p in &parts {
        let df = read_parquet(p)?;
        acc = Some(match acc {
            None => df,
            Some(mut a) => {
                a.vstack_mut(&df).map_err(|e| IoError::Parquet {
                    path: p.display().to_string(),
                    message: format!("does not match the other parts: {e}"),
                })?;
                a
            }
        });
    }
    acc.ok_or_else(|| IoError::File {
        path: dir.display().to_string(),
        source: std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("no {name} below this folder"),
        ),
    })
}

/// Writes `text` to `path` through a temporary name and a rename.
pub fn write_text_atomic(path: &Path, text: &str) -> Result<(), IoError> {
    let tmp = tmp_name(path);
    std::fs::write(&tmp, text).map_err(file_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(file_err(path))
}
