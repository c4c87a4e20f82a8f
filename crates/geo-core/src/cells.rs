//! Which cells the stresses are homogenised in: a scene option (`[stress] cells`) and the
//! tessellation's input, one type for both.

use serde::{Deserialize, Serialize};

/// Which tessellation of the disks' centres.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CellKind {
    /// Perpendicular bisectors of the centres (the study's cells).
    #[default]
    Voronoi,
    /// Radical axes (power diagram), weights r^2: for polydisperse disks.
    Radical,
}
