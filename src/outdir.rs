//! What an output folder may already hold: a run refuses a folder with anything in it
//! unless `--force`, and then replaces only the files a run writes; neither a run nor an
//! ensemble writes into the other's folder.

use std::path::{Path, PathBuf};

use anyhow::Result;

use crate::exit::bad_input;

/// The entries a run writes into its folder: its tables, its scene, its VTK files and the
/// last state of a failed run.
fn run_owned(name: &str) -> bool {
    let table = name
        .strip_suffix(".parquet")
        .is_some_and(|t| mesogeo::geo_core::schema::table_named(t).is_some());
    table
        || matches!(
            name,
            "scene.toml" | "disks.vtp" | "contacts.vtp" | "unsettled"
        )
}

/// Whether `dir` is an ensemble folder (or is becoming one: another process may be
/// preparing it).
fn is_ensemble(dir: &Path) -> bool {
    dir.join("ensemble.json").exists() || dir.join("parts").is_dir()
}

fn entries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// Checks `run --out DIR` before any work: a missing or empty folder, or with `force` one
/// that holds only a run's files (and files of the user's own, which stay).
pub fn check_run_dir(dir: &Path, force: bool) -> Result<()> {
    if is_ensemble(dir) {
        bad_input!(
            "--out {}: an ensemble folder (parts/, ensemble.json): give a run its own folder",
            dir.display()
        );
    }
    let held = entries(dir);
    if !held.is_empty() && !force {
        let mut shown = held.clone();
        shown.sort();
        shown.truncate(4);
        bad_input!(
            "--out {} is not empty ({}{}): use a new folder, or --force to replace the \
             files of the run there",
            dir.display(),
            shown.join(", "),
            if held.len() > 4 { ", ..." } else { "" }
        );
    }
    Ok(())
}

/// With `--force`, just before a run writes: removes every file an earlier run wrote that
/// this one does not replace, `summary.parquet` first, so that no moment shows an earlier
/// summary beside newer tables (a folder with a summary holds a complete experiment).
pub fn clear_run_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut names: Vec<String> = entries(dir).into_iter().filter(|n| run_owned(n)).collect();
    names.sort_by_key(|n| n != "summary.parquet");
    let mut removed = Vec::new();
    for n in names {
        let p = dir.join(&n);
        let res = if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else {
            std::fs::remove_file(&p)
        };
        res.map_err(|e| {
            anyhow::Error::new(e).context(crate::exit::Writing(format!(
                "{} (removing the earlier run's file)",
                p.display()
            )))
        })?;
        removed.push(p);
    }
    Ok(removed)
}

/// Checks `ensemble --out DIR` before any work: missing, empty, or an ensemble folder (the
/// stored scene is compared later); never a run's folder or one holding other files.
pub fn check_ensemble_dir(dir: &Path) -> Result<()> {
    if dir.join("summary.parquet").exists() || dir.join("particles.parquet").exists() {
        bad_input!(
            "--out {}: a run's folder (summary.parquet): give the ensemble its own folder",
            dir.display()
        );
    }
    let held = entries(dir);
    if !held.is_empty() && !is_ensemble(dir) && !dir.join("scene.toml").exists() {
        bad_input!(
            "--out {} is not empty and holds no ensemble (no ensemble.json or parts/): use a \
             new folder",
            dir.display()
        );
    }
    Ok(())
}
