//! Snapshot -> extensive stresses, cells, control-volume samples and homogenised fields.
//!
//! Works on `geo_core::Snapshot` only: it cannot tell which backend produced it.

pub mod cells;
pub mod control;
pub mod extensive;
pub mod fields;
pub mod packing;
pub mod polygon;
pub mod surface;

pub use cells::{Cell, CellKind, Tessellation};
pub use control::{ControlError, ControlPointSpec, DepthReference, Sample, sample};
pub use extensive::{ExtensiveStress, particle_stresses};
pub use fields::{GravityFit, MeanStress, Slab, depth_profile, gravity_regression, mean_in_rect};
pub use packing::{PackingMeasures, measure_packing};
pub use surface::Envelope;
