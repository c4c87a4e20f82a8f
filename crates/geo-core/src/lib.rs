//! Backend-neutral data of mesogeo.
//!
//! Everything here is a plain struct of SI values, per unit thickness (1 m out of plane), in
//! the frame of `docs/conventions.md`: x horizontal with 0 at the box centre, z vertical
//! upward (height above the floor). Forces are compression positive. Backends produce a
//! [`Snapshot`]; stresses and statistics consume it and never see a physics engine's types.

mod cells;
mod checkpoint;
mod contact;
mod control;
mod disk;
mod footing;
pub mod schema;
mod snapshot;

pub use cells::CellKind;
pub use checkpoint::{Checkpoint, Spring, WallSpring};
pub use contact::{Boundary, Contact, Partner};
pub use control::ControlPointSpec;
pub use disk::Disk;
pub use footing::{Footing, LoadRecord};
pub use snapshot::{Domain, Snapshot, SnapshotMeta};
