//! A packing's full state, for a run to continue from it: pour once, load many (`--from`).

use crate::Disk;

/// A tangential contact spring between two disks, as the DEM carries it between steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spring {
    /// Storage slots of the two disks (indices into `Checkpoint::disks`), i < j.
    pub i: u32,
    pub j: u32,
    /// Tangential spring displacement, m.
    pub us: f64,
}

/// The contact state of one disk with one boundary (floor, left wall, right wall,
/// footing): what the DEM carries between steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WallSpring {
    /// Tangential spring displacement, m; last normal and tangential force, N/m; overlap, m.
    pub us: f64,
    pub fn_: f64,
    pub ft: f64,
    pub overlap: f64,
}

/// Everything a backend needs to continue a run: the disks in the backend's own storage
/// order (the DEM's slots: its force sums run in that order, so a continuation bit for bit
/// needs it) and, for the DEM, the contact springs. A backend without carried contact
/// state (rapier: its solver rebuilds its impulses) leaves `springs` and `walls` empty.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// `rapier` or `dem`: a checkpoint continues on the backend that wrote it only.
    pub backend: String,
    pub seed: u64,
    /// Steps taken, simulated time (s), time step (s) and Verlet list builds so far.
    pub steps: u64,
    pub sim_time: f64,
    pub dt: f64,
    pub list_builds: u64,
    pub disks: Vec<Disk>,
    /// Per disk (same order), its state with each of the four boundaries, and a bit mask of
    /// the live ones (bit k for boundary k); empty when the backend carries none.
    pub walls: Vec<[WallSpring; 4]>,
    pub touching: Vec<u8>,
    pub springs: Vec<Spring>,
}
