//! Scene configs, scenes and physics backends of mesogeo.
//!
//! Data flow: scene TOML -> [`SimConfig`] (validated) -> initial cloud ([`generate`]) ->
//! a [`Backend`] steps until the rest criterion ([`settle`]) holds -> `geo_core::Snapshot`.

pub mod backend;
pub mod config;
pub mod error;
pub mod generate;
pub mod scene;
pub mod settle;

pub use backend::Backend;
pub use config::SimConfig;
pub use error::{ConfigError, SimError};
pub use settle::Progress;
