//! Scenes: what is simulated, independent of the backend that simulates it.

pub mod footing;
pub mod pour;
pub mod servo;
