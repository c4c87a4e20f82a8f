//! Case 1: pour N disks into the box and let them settle under gravity.

use geo_core::Snapshot;

use crate::backend::{self, Backend};
use crate::config::SceneConfig;
use crate::error::SimError;
use crate::generate::pour_cloud;
use crate::settle::{Balance, Progress, settle};

/// A settled packing and how it was reached.
#[derive(Debug, Clone)]
pub struct PourOutcome {
    pub snapshot: Snapshot,
    pub balance: Balance,
    /// Wall time of the pour and settle, s.
    pub wall_time: f64,
    /// The backend's numerical settings (name, value).
    pub settings: Vec<(&'static str, f64)>,
}

/// Pours and settles one experiment with `seed`.
pub fn pour(
    cfg: &SceneConfig,
    seed: u64,
    observer: &mut dyn FnMut(&Progress),
) -> Result<PourOutcome, SimError> {
    deposit(cfg, seed, observer).map(|(_, o)| o)
}

/// Pours and settles, and hands back the backend for a scene that goes on (the footing).
pub(crate) fn deposit(
    cfg: &SceneConfig,
    seed: u64,
    observer: &mut dyn FnMut(&Progress),
) -> Result<(Box<dyn Backend>, PourOutcome), SimError> {
    let start = std::time::Instant::now();
    let cloud = pour_cloud(cfg, seed)?;
    let mut b = backend::build(cfg, &cloud, seed)?;
    let (snapshot, balance) = settle(b.as_mut(), cfg, observer)?;
    let outcome = PourOutcome {
        snapshot,
        balance,
        wall_time: start.elapsed().as_secs_f64(),
        settings: b.settings(),
    };
    Ok((b, outcome))
}
