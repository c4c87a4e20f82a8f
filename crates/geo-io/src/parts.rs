//! Finding the complete parts of a run or an ensemble folder, and reading them together.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::IoError;
use crate::write::{file_err, read_parquet};

/// The file whose presence marks a complete experiment (renamed into place last).
const SUMMARY: &str = "summary.parquet";

/// What is below an ensemble folder's `parts/` (or a run folder).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Census {
    /// Parts with a `summary.parquet`: the experiments a reader reads.
    pub complete: usize,
    /// Hidden temporary folders: parts being written, or left by a killed process.
    pub temporary: usize,
    /// Folders under a final name without a `summary.parquet` (not written by mesogeo,
    /// or cut short by hand): skipped.
    pub incomplete: usize,
}

impl Census {
    /// Entries a reader skipped.
    pub fn skipped(&self) -> usize {
        self.temporary + self.incomplete
    }
}

/// Counts the parts below `dir`: an ensemble folder (its `parts/`), or a run folder (one
/// part if complete).
pub fn census(dir: &Path) -> Result<Census, IoError> {
    let parts = dir.join("parts");
    if !parts.is_dir() {
        let complete = dir.join(SUMMARY).is_file();
        return Ok(Census {
            complete: usize::from(complete),
            incomplete: usize::from(!complete),
            temporary: 0,
        });
    }
    let mut c = Census::default();
    for e in std::fs::read_dir(&parts).map_err(file_err(&parts))? {
        let e = e.map_err(file_err(&parts))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if !e.path().is_dir() {
            continue;
        }
        if name.starts_with('.') {
            c.temporary += 1;
        } else if e.path().join(SUMMARY).is_file() {
            c.complete += 1;
        } else {
            c.incomplete += 1;
        }
    }
    Ok(c)
}

/// Every file named `name` in a complete part below `dir` (recursively), sorted by path.
/// Hidden entries (a name starting with `.`: the temporary folders and lock files of
/// parts being written) are skipped, and so is every folder without a `summary.parquet`
/// (written last: its presence marks a complete experiment), which a reader must never
/// count; [`census`] says how many of each there were.
pub fn find_parts(dir: &Path, name: &str) -> Result<Vec<PathBuf>, IoError> {
    find_files(dir, |p| {
        p.file_name().is_some_and(|n| n == name)
            && p.parent().is_some_and(|d| d.join(SUMMARY).is_file())
    })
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
