//! Case 1: pour N disks into the box and let them settle under gravity.

use geo_core::Snapshot;

use crate::backend::{self, Backend};
use crate::config::SimConfig;
use crate::error::SimError;
use crate::generate::pour_cloud;
use crate::scene::footing::{LastState, keeping_last};
use crate::settle::{Balance, Progress, settle, settle_to_rest};

/// Steps over which a soft deposition is stiffened to the scene's E, and how often the
/// stiffness is raised meanwhile: slow enough that the packing rings once and settles.
const STIFFEN_STEPS: u64 = 30_000;
const RESCALE: u64 = 100;

/// A settled packing and how it was reached.
#[derive(Debug, Clone)]
pub struct PourOutcome {
    pub snapshot: Snapshot,
    pub balance: Balance,
    /// Wall time of the pour and settle, s.
    pub wall_time: f64,
    /// The backend's numerical settings.
    pub settings: crate::backend::Settings,
}

/// Pours and settles one experiment with `seed`.
pub fn pour(
    cfg: &SimConfig,
    seed: u64,
    observer: &mut dyn FnMut(&Progress),
) -> Result<PourOutcome, SimError> {
    deposit(cfg, seed, observer, &mut None).map(|(_, o)| o)
}

/// Pours and settles, and hands back the backend for a scene that goes on (the footing).
/// A pour that does not settle leaves the state it ended in in `last`.
pub(crate) fn deposit(
    cfg: &SimConfig,
    seed: u64,
    observer: &mut dyn FnMut(&Progress),
    last: &mut Option<LastState>,
) -> Result<(Box<dyn Backend>, PourOutcome), SimError> {
    let start = std::time::Instant::now();
    let cloud = pour_cloud(cfg, seed)?;
    let mut b = backend::build(cfg, &cloud, seed)?;
    let settled = settle_pour(b.as_mut(), cfg, observer);
    let (snapshot, balance) = keeping_last(settled, b.as_ref(), last)?;
    let outcome = PourOutcome {
        snapshot,
        balance,
        wall_time: start.elapsed().as_secs_f64(),
        settings: b.settings(),
    };
    Ok((b, outcome))
}

/// Settles a fresh pour: directly, or (a soft deposition) soft to rest, stiffened, and at
/// rest again at full E.
fn settle_pour(
    b: &mut dyn Backend,
    cfg: &SimConfig,
    observer: &mut dyn FnMut(&Progress),
) -> Result<(Snapshot, Balance), SimError> {
    let soft = cfg.pour.deposition_stiffness;
    if soft < 1.0 {
        b.set_stiffness_scale(soft);
        settle_to_rest(b, cfg, observer)?;
        stiffen(b, soft, STIFFEN_STEPS, RESCALE);
    }
    settle(b, cfg, observer)
}

/// Raises the stiffness scale geometrically from `from` to 1 over `steps` steps, a little
/// every `every` steps, so that no jump of the springs throws a packing at rest.
pub fn stiffen(b: &mut dyn Backend, from: f64, steps: u64, every: u64) {
    let every = every.max(1);
    let rescales = (steps / every).max(1);
    let k = (1.0 / from).powf(1.0 / rescales as f64);
    let mut scale = from;
    for _ in 0..rescales {
        scale = (scale * k).min(1.0);
        b.set_stiffness_scale(scale);
        b.step(every);
    }
    b.set_stiffness_scale(1.0);
}
