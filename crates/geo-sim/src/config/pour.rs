//! `[pour]`: the loose cloud the disks fall from.

use serde::{Deserialize, Serialize};

use super::backend::BackendKind;
use super::{check, out_of_range};
use crate::error::ConfigError;

/// The loose random cloud the disks are poured from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pour {
    /// Solid area fraction of the initial cloud (LAMMPS peer: 0.42). Lower is looser and taller.
    #[serde(default = "default_area_fraction")]
    pub area_fraction: f64,
    /// DEM only: the disks are poured at this fraction of k_n and k_t (the step grows as
    /// 1 / sqrt of it) until at rest, then stiffened to the scene's E and settled again.
    /// 1 (default): poured at full stiffness, because a soft deposition is faster but makes
    /// a denser packing, not the same experiment (`docs/benchmarks/dem-settle.md`).
    #[serde(default = "default_deposition_stiffness")]
    pub deposition_stiffness: f64,
}

fn default_deposition_stiffness() -> f64 {
    1.0
}

fn default_area_fraction() -> f64 {
    0.42
}

impl Default for Pour {
    fn default() -> Self {
        Self {
            area_fraction: default_area_fraction(),
            deposition_stiffness: default_deposition_stiffness(),
        }
    }
}

impl Pour {
    /// `backend`: softened deposition needs the DEM's springs.
    pub(super) fn validate(&self, backend: BackendKind) -> Result<(), ConfigError> {
        check(
            "pour.area_fraction",
            self.area_fraction,
            1e-3,
            0.6,
            "1e-3 to 0.6",
        )?;
        let soft = self.deposition_stiffness;
        check("pour.deposition_stiffness", soft, 1e-4, 1.0, "1e-4 to 1")?;
        if soft < 1.0 && backend != BackendKind::Dem {
            return Err(out_of_range(
                "pour.deposition_stiffness",
                soft,
                "1 with the rapier backend (its contacts are not springs to soften)",
            ));
        }
        Ok(())
    }
}
