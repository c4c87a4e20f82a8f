//! `[settle]`: the rest criterion's limits.

use serde::{Deserialize, Serialize};

use super::{check, check_u};
use crate::error::ConfigError;

/// The YADE-like rest criterion: both ratios below their limits at a check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settle {
    /// Limit of the unbalanced force ratio (mean resultant over mean contact force).
    #[serde(default = "default_unbalanced")]
    pub unbalanced_force_ratio: f64,
    /// Limit of the mean kinetic energy per disk over m g D (dimensionless; 1e-5 is an rms
    /// speed of about 1.4e-3 m/s for 1 cm grains).
    #[serde(default = "default_kinetic")]
    pub kinetic_energy_ratio: f64,
    /// Limit of the net force ratio: |sum over disks of (contact forces + weight)| / total
    /// weight. The unbalanced ratio is a mean of per-disk magnitudes and, in a pile 50 disks
    /// tall, lets the whole pile accelerate at 10 % of g while it breathes; this one does not.
    #[serde(default = "default_net_force")]
    pub net_force_ratio: f64,
    /// Number of successive checks at which all limits must hold, so that the turning point
    /// of an oscillation (momentarily at rest) is not taken for rest.
    #[serde(default = "default_consecutive")]
    pub consecutive_checks: u32,
    /// Simulated-time cap, s: past it the run fails with "did not settle".
    #[serde(default = "default_max_time")]
    pub max_sim_time: f64,
    /// Simulated time between two checks of the criterion, s.
    #[serde(default = "default_check_interval")]
    pub check_interval: f64,
    /// A state at rest is accepted only if the floor carries the weight (plus a footing's
    /// load) to within this fraction of it (`crate::settle::sanity`).
    #[serde(default = "default_floor_tolerance")]
    pub floor_tolerance: f64,
    /// A state at rest is accepted only if no contact overlaps by more than this fraction of
    /// the mean diameter D: deeper, the grains are not the scene's (too soft, or crushed).
    #[serde(default = "default_max_overlap")]
    pub max_overlap: f64,
    /// A run whose step cap `max_sim_time / dt` exceeds this many steps is refused before
    /// it starts (raise it to run one anyway): `backend.dt = 1e-9` s would step for days.
    #[serde(default = "default_max_steps")]
    pub max_steps: f64,
    /// Wall-clock limit of each stage of a run (the pour's settle, a re-settle, the footing's
    /// loading), s: past it the run ends with "wall-clock limit".
    #[serde(default = "default_max_wall_time")]
    pub max_wall_time: f64,
}

fn default_unbalanced() -> f64 {
    0.01
}
fn default_kinetic() -> f64 {
    1e-5
}
fn default_net_force() -> f64 {
    0.005
}
fn default_consecutive() -> u32 {
    3
}
fn default_max_time() -> f64 {
    10.0
}
fn default_check_interval() -> f64 {
    0.02
}
fn default_floor_tolerance() -> f64 {
    0.02
}
fn default_max_overlap() -> f64 {
    0.05
}
fn default_max_steps() -> f64 {
    2e8
}
fn default_max_wall_time() -> f64 {
    86_400.0
}

impl Default for Settle {
    fn default() -> Self {
        Self {
            unbalanced_force_ratio: default_unbalanced(),
            kinetic_energy_ratio: default_kinetic(),
            net_force_ratio: default_net_force(),
            consecutive_checks: default_consecutive(),
            max_sim_time: default_max_time(),
            check_interval: default_check_interval(),
            floor_tolerance: default_floor_tolerance(),
            max_overlap: default_max_overlap(),
            max_steps: default_max_steps(),
            max_wall_time: default_max_wall_time(),
        }
    }
}

impl Settle {
    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        let s = self;
        // Looser than these, "at rest" stops meaning a packing at rest: a net force ratio of
        // 1 let a pile "settle" in free fall with the floor carrying a tenth of its weight.
        check(
            "settle.unbalanced_force_ratio",
            s.unbalanced_force_ratio,
            1e-6,
            0.2,
            "1e-6 to 0.2",
        )?;
        check(
            "settle.kinetic_energy_ratio",
            s.kinetic_energy_ratio,
            1e-14,
            1e-3,
            "1e-14 to 1e-3 (an rms speed of 0.014 m/s for 1 cm grains)",
        )?;
        check(
            "settle.net_force_ratio",
            s.net_force_ratio,
            1e-9,
            0.05,
            "1e-9 to 0.05",
        )?;
        check(
            "settle.floor_tolerance",
            s.floor_tolerance,
            1e-4,
            0.2,
            "1e-4 to 0.2 (a fraction of the weight)",
        )?;
        check("settle.max_steps", s.max_steps, 1e3, 1e13, "1e3 to 1e13")?;
        check(
            "settle.max_wall_time",
            s.max_wall_time,
            0.01,
            1e7,
            "0.01 to 1e7 s",
        )?;
        check(
            "settle.max_overlap",
            s.max_overlap,
            1e-7,
            0.5,
            "1e-7 to 0.5 (a fraction of the mean diameter)",
        )?;
        check_u(
            "settle.consecutive_checks",
            s.consecutive_checks as f64,
            1.0,
            1000.0,
            "1 to 1000",
        )?;
        check(
            "settle.max_sim_time",
            s.max_sim_time,
            1e-3,
            1e4,
            "1e-3 to 1e4 s",
        )?;
        check(
            "settle.check_interval",
            s.check_interval,
            1e-5,
            s.max_sim_time,
            "1e-5 s to settle.max_sim_time",
        )?;
        Ok(())
    }
}
