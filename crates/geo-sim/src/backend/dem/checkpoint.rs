//! The DEM's checkpoint: its state at a list build, from which a restored backend continues
//! bit for bit.
//!
//! A list build resets everything the steps derive (the pair constants, the chunks' layout
//! and buffers, the force sums), so what is left after one is the disks in their slots,
//! their boundary springs and the pairs' springs. `checkpoint` builds the list first and
//! hands that out; `restore` builds a backend from the same slots (the build's sort of a
//! sorted cloud is the identity), finds the same pairs and puts the springs back. Tested in
//! `tests.rs`: a run continued from a checkpoint equals the run that wrote it, bit for bit.

use geo_core::{Checkpoint, Spring, WallSpring};

use super::*;
use crate::config::out_of_range;

impl From<&WallState> for WallSpring {
    fn from(w: &WallState) -> Self {
        Self {
            us: w.us,
            fn_: w.fn_,
            ft: w.ft,
            overlap: w.overlap,
        }
    }
}

impl From<WallSpring> for WallState {
    fn from(w: WallSpring) -> Self {
        Self {
            us: w.us,
            fn_: w.fn_,
            ft: w.ft,
            overlap: w.overlap,
        }
    }
}

impl DemBackend {
    /// The state to continue from (the footing, if any, is not part of it).
    pub fn checkpoint(&mut self) -> Checkpoint {
        self.rebuild();
        let disks = self.disks_in_slots();
        Checkpoint {
            backend: self.name().into(),
            seed: self.seed,
            steps: self.steps,
            sim_time: self.time,
            dt: self.dt,
            list_builds: self.builds,
            disks,
            walls: self
                .walls
                .iter()
                .map(|w| w.each_ref().map(WallSpring::from))
                .collect(),
            touching: self.touching.clone(),
            springs: self
                .pairs
                .iter()
                .filter(|p| p.us != 0.0)
                .map(|p| Spring {
                    i: p.i,
                    j: p.j,
                    us: p.us,
                })
                .collect(),
        }
    }

    /// A backend of `cfg` in the state of `c`, which must come from a DEM (`backend::restore`
    /// checks the kind) of the same grains, box and numerical settings (refused otherwise,
    /// naming what differs).
    pub fn restore(cfg: &SimConfig, c: &Checkpoint) -> Result<Self, SimError> {
        let n = c.disks.len();
        if c.walls.len() != n || c.touching.len() != n {
            return Err(SimError::Checkpoint(format!(
                "{n} disks but {} wall states and {} contact masks",
                c.walls.len(),
                c.touching.len()
            )));
        }
        let cloud: Vec<DiskInit> = c.disks.iter().map(DiskInit::from).collect();
        let mut b = Self::new(cfg, &cloud, c.seed)?;
        if b.dt.to_bits() != c.dt.to_bits() {
            return Err(out_of_range(
                "backend.dt",
                b.dt,
                &format!(
                    "the checkpoint's step {} s (same E, grains and backend settings)",
                    c.dt
                ),
            )
            .into());
        }
        for (k, d) in c.disks.iter().enumerate() {
            // The build sorted the slots again: a sorted cloud stays as it was.
            if b.kin[k].x != [d.x, d.z] {
                return Err(SimError::Checkpoint(format!(
                    "slot {k} (disk {}) is not in the order of a list build",
                    d.id
                )));
            }
            if b.body[k].m.to_bits() != d.mass.to_bits() {
                return Err(out_of_range(
                    "particles.density",
                    cfg.particles.density,
                    &format!("the density of the checkpoint's disks (disk {})", d.id),
                )
                .into());
            }
            b.id[k] = d.id;
            b.kin[k].v = [d.vx, d.vz];
            b.kin[k].omega = d.omega;
            b.walls[k] = c.walls[k].map(WallState::from);
            b.touching[k] = c.touching[k];
        }
        for s in &c.springs {
            // The run of slot i (touching pairs first, `build_pairs`), searched for j.
            let run = if (s.i as usize) < n {
                b.adjacency.own(s.i as usize)
            } else {
                0..0
            };
            let q = run
                .into_iter()
                .find(|&q| b.pairs[q].j == s.j)
                .ok_or_else(|| {
                    SimError::Checkpoint(format!(
                        "the spring of slots {} and {} is not a pair of the list (another skin?)",
                        s.i, s.j
                    ))
                })?;
            b.pairs[q].us = s.us;
        }
        b.steps = c.steps;
        b.time = c.sim_time;
        b.builds = c.list_builds;
        Ok(b)
    }
}
