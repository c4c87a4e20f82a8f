//! What an ensemble folder holds: how many experiments it was asked for, how many complete
//! parts a reader found, how many failed, and which entries it skipped.

use std::path::Path;

use geo_io::Census;

use super::AnalysisError;

/// The experiments of an ensemble (or run) folder, as a reader sees them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Inventory {
    /// `experiments` of the folder's `ensemble.json` (absent for a run folder).
    pub asked: Option<u64>,
    pub census: Census,
    /// Experiments recorded in `failed/` (retried by a rerun).
    pub failed: usize,
}

/// The failure records `failed/eNNNNNN.txt` below `dir`.
pub fn failure_files(dir: &Path) -> Result<Vec<std::path::PathBuf>, geo_io::IoError> {
    geo_io::find_files(dir, |p| {
        p.parent()
            .and_then(Path::file_name)
            .is_some_and(|n| n == "failed")
            && p.extension().is_some_and(|e| e == "txt")
    })
}

pub fn inventory(dir: &Path) -> Result<Inventory, AnalysisError> {
    let meta = dir.join("ensemble.json");
    let asked = match std::fs::read_to_string(&meta) {
        Ok(text) => {
            let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
                AnalysisError::Table(format!("{}: not valid JSON: {e}", meta.display()))
            })?;
            Some(v["experiments"].as_u64().ok_or_else(|| {
                AnalysisError::Table(format!(
                    "{}: no integer \"experiments\" field",
                    meta.display()
                ))
            })?)
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(source) => {
            return Err(geo_io::IoError::File {
                path: meta.display().to_string(),
                source,
            }
            .into());
        }
    };
    Ok(Inventory {
        asked,
        census: geo_io::census(dir)?,
        failed: failure_files(dir)?.len(),
    })
}

impl Inventory {
    /// Experiments neither complete nor failed: not run yet, or running.
    pub fn missing(&self) -> u64 {
        self.asked.map_or(0, |a| {
            a.saturating_sub((self.census.complete + self.failed) as u64)
        })
    }

    /// One paragraph for the report.
    pub fn markdown(&self) -> String {
        let c = &self.census;
        let mut s = match self.asked {
            Some(a) => format!(
                "Asked for {a} experiments: {} complete, {} failed (reasons in `failed/`), {} \
                 not run yet or still running.",
                c.complete,
                self.failed,
                self.missing()
            ),
            None => format!("{} complete experiments.", c.complete),
        };
        if c.skipped() > 0 {
            s.push_str(&format!(
                " Skipped: {} temporary folders (parts being written) and {} folders without \
                 a summary.parquet.",
                c.temporary, c.incomplete
            ));
        }
        s.push('\n');
        s
    }
}

/// The provenance line of a report: which scene, backend, preset and grains, and which
/// mesogeo (version and the commit it was built from) made it.
pub fn provenance(cfg: &crate::SceneConfig, dir: &Path) -> String {
    format!(
        "Scene `{}` (`{}`), backend {} (preset {}), {} disks of D = {} m in a {} m box{}; \
         analysed by mesogeo {} (commit {}).\n",
        cfg.scene.name,
        dir.display(),
        cfg.backend.kind.name(),
        cfg.backend.preset().name(),
        cfg.particles.count,
        cfg.particles.diameter,
        cfg.domain.width,
        cfg.footing.as_ref().map_or(String::new(), |f| format!(
            ", footing 2a = {} m at p = {} Pa ({})",
            f.width,
            f.pressure,
            f.protocol.name()
        )),
        env!("CARGO_PKG_VERSION"),
        env!("MESOGEO_COMMIT"),
    )
}
