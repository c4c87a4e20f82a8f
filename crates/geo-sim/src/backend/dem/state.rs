//! The per-disk state of the DEM: kinematics, constants, wall contacts, the footing.

use geo_core::Footing;

/// Last wall contact of one disk with one boundary.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct WallState {
    pub(super) us: f64,
    pub(super) fn_: f64,
    pub(super) ft: f64,
    pub(super) overlap: f64,
}

/// What a pair evaluation reads of a disk, in one record (one cache line, not four arrays).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Kin {
    /// Centre, m; velocity, m/s (at the last half step); spin, rad/s; radius, m.
    pub(super) x: [f64; 2],
    pub(super) v: [f64; 2],
    pub(super) omega: f64,
    pub(super) r: f64,
}

/// A disk's constants for the update, and its centre at the last list build.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Body {
    /// Mass, kg/m; 1 / m and 1 / I (a multiply in the update, not a divide).
    pub(super) m: f64,
    pub(super) inv_m: f64,
    pub(super) inv_inertia: f64,
    pub(super) x_at_build: [f64; 2],
}

impl Body {
    /// What a disk's force sum starts from before its pair forces are added: gravity
    /// (x, z force, N/m) and no tangential force. One expression for both paths, whose
    /// bits must agree (`sweep`).
    #[inline(always)]
    pub(super) fn start_sum(&self, g: f64) -> [f64; 3] {
        [0.0, -self.m * g, 0.0]
    }
}

/// The kinematic footing and its contacts (one state per disk, like a wall).
pub(super) struct DemFooting {
    pub(super) geometry: Footing,
    pub(super) vz: f64,
    pub(super) mu: f64,
    /// From the last step: the soil's reaction (N/m) and the number of disks touching.
    pub(super) load: f64,
    pub(super) contacts: usize,
}
