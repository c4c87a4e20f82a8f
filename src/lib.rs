//! mesogeo: mesoscale geotechnics with DEM ensembles.
//!
//! A thin facade over the workspace crates, in the order data flows:
//! [`geo_sim`] (scene config -> backend -> settled `Snapshot`) -> [`geo_stress`]
//! (extensive stresses, packing measures) -> [`geo_io`] (Parquet) -> [`geo_stats`].

pub use geo_core;
pub use geo_io;
pub use geo_plot;
pub use geo_sim;
pub use geo_stats;
pub use geo_stress;

pub mod analysis;
pub mod bed;
pub mod ensemble;
mod experiment;
pub mod points;
pub mod scene;
pub mod tradeoff;

pub use scene::SceneConfig;

pub use experiment::{
    Experiment, ExperimentError, FootingMeasures, Start, run_experiment, run_experiment_from,
    write_experiment, write_last_state,
};
