//! Snapshot -> extensive stresses and packing measures.
//!
//! Works on `geo_core::Snapshot` only: it cannot tell which backend produced it.

pub mod extensive;
pub mod packing;

pub use extensive::{ExtensiveStress, particle_stresses};
pub use packing::{PackingMeasures, measure_packing};
