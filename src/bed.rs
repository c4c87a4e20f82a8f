//! `--from`: an experiment started from the deposited packing another run saved
//! (`bed.parquet`, `bed_springs.parquet`), so that one ensemble of beds serves several
//! loads and both footing protocols.

use std::path::Path;

use crate::SceneConfig;
use crate::experiment::Start;

/// Why a bed cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum BedError {
    #[error(transparent)]
    Io(#[from] geo_io::IoError),
    #[error(transparent)]
    Config(#[from] geo_sim::ConfigError),
    #[error(
        "{dir}: the bed was deposited with another [{group}] than this scene's; a bed serves \
         scenes that differ only in [scene], [footing], [settle], control points, [stress] and \
         [output]"
    )]
    Mismatch { dir: String, group: &'static str },
}

/// The groups a bed fixes: what deposited it.
fn first_difference(bed: &SceneConfig, cfg: &SceneConfig) -> Option<&'static str> {
    if bed.particles != cfg.particles {
        Some("particles")
    } else if bed.domain != cfg.domain {
        Some("domain")
    } else if bed.gravity != cfg.gravity {
        Some("gravity")
    } else if bed.pour != cfg.pour {
        Some("pour")
    } else if bed.backend != cfg.backend {
        Some("backend")
    } else {
        None
    }
}

/// The bed saved in run folder (or ensemble part) `dir`, checked against `cfg`.
pub fn bed_from(dir: &Path, cfg: &SceneConfig) -> Result<Start, BedError> {
    let stored = SceneConfig::load(&dir.join("scene.toml"), &[])?;
    if let Some(group) = first_difference(&stored, cfg) {
        return Err(BedError::Mismatch {
            dir: dir.display().to_string(),
            group,
        });
    }
    let checkpoint = geo_io::read_bed(dir)?;
    Ok(Start::Bed {
        checkpoint,
        from: dir.display().to_string(),
    })
}
