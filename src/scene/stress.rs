//! `[stress]`: how stresses are homogenised.

use serde::{Deserialize, Serialize};

use geo_core::CellKind;
use geo_sim::config::check;

use geo_sim::ConfigError;

/// How stresses are homogenised (an extension of `docs/conventions.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StressConfig {
    /// Cells: `voronoi` (the study's) or `radical` (power diagram, for polydisperse disks).
    #[serde(default)]
    pub cells: CellKind,
    /// Thickness of the slabs of the depth profile, in mean diameters.
    #[serde(default = "default_slab")]
    pub slab_diameters: f64,
    /// Slabs stop this many mean diameters short of each wall (at most L/4).
    #[serde(default = "default_margin")]
    pub wall_margin_diameters: f64,
    /// The gravity regression uses slabs at least this many mean diameters above the floor
    /// and below the surface (layering at the floor, roughness at the top).
    #[serde(default = "default_margin")]
    pub regression_margin_diameters: f64,
    /// Side of the square window, in mean diameters, over which the stress at a control
    /// point is homogenised for the comparison with the continuum (`control.parquet`).
    #[serde(default = "default_window")]
    pub window_diameters: f64,
}

fn default_window() -> f64 {
    3.0
}

fn default_slab() -> f64 {
    2.0
}
fn default_margin() -> f64 {
    2.0
}

impl Default for StressConfig {
    fn default() -> Self {
        Self {
            cells: CellKind::Voronoi,
            slab_diameters: default_slab(),
            wall_margin_diameters: default_margin(),
            regression_margin_diameters: default_margin(),
            window_diameters: default_window(),
        }
    }
}

impl StressConfig {
    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        let st = self;
        check(
            "stress.slab_diameters",
            st.slab_diameters,
            0.1,
            1e4,
            "0.1 to 1e4",
        )?;
        check(
            "stress.wall_margin_diameters",
            st.wall_margin_diameters,
            0.0,
            1e4,
            "0 to 1e4 (at most a quarter of the box width is used)",
        )?;
        check(
            "stress.regression_margin_diameters",
            st.regression_margin_diameters,
            0.0,
            1e4,
            "0 to 1e4",
        )?;
        check(
            "stress.window_diameters",
            st.window_diameters,
            0.1,
            1e4,
            "0.1 to 1e4",
        )?;
        Ok(())
    }
}
