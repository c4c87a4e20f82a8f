//! Building the DEM: the backend from a scene and a cloud, the Verlet list and its per-pair
//! constants, the slots' sort along the cell grid, the stiffness scale.

use geo_core::Domain;
use std::sync::atomic::{AtomicBool, Ordering};

use super::*;

impl DemBackend {
    pub fn new(cfg: &SimConfig, cloud: &[DiskInit], seed: u64) -> Result<Self, SimError> {
        let p = &cfg.particles;
        let b = &cfg.backend;
        let kn = p.youngs_modulus * THICKNESS;
        let mu = p.friction_coefficient();
        let law = Law {
            kn,
            kt: b.tangential_ratio.unwrap_or(0.25) * kn,
            zeta: damping_ratio(p.restitution),
            mu,
            mu_floor: cfg.domain.floor_friction_angle.map_or(mu, f64::tan),
            mu_wall: cfg.domain.wall_friction_angle.tan(),
            tangential_damping: b.tangential_damping.unwrap_or(0.5),
        };
        let r: Vec<f64> = cloud.iter().map(|d| d.radius).collect();
        let m: Vec<f64> = r
            .iter()
            .map(|r| p.density * std::f64::consts::PI * r * r * THICKNESS)
            .collect();
        let m_min = m.iter().cloned().fold(f64::INFINITY, f64::min);
        let frictional = mu > 0.0 || law.mu_floor > 0.0 || law.mu_wall > 0.0;
        // The step is a fraction of the stiffest packing mode's limit (a triangular lattice's,
        // `law::LATTICE_MODE`); one pair's limit, longer, is what a configured dt may not pass.
        let dt_critical = critical_step(&law, 0.5 * m_min, frictional, LATTICE_MODE);
        let dt_pair = critical_step(&law, 0.5 * m_min, frictional, 1.0);
        let safety = b.safety_factor.unwrap_or(match b.preset() {
            Preset::Fast => 1.0,
            Preset::Balanced => 0.6,
            Preset::Accurate => 0.3,
        });
        let dt = match b.dt {
            Some(dt) if dt > dt_pair => {
                return Err(ConfigError::OutOfRange {
                    field: "backend.dt".into(),
                    value: dt.to_string(),
                    allowed: format!(
                        "at most one contact's damped critical step (2 / omega)(sqrt(1 + \
                         zeta^2) - zeta) = {dt_pair:.3e} s of the dem backend at this E, D and \
                         restitution (a packing's stiffest mode needs less: {dt_critical:.3e} s)"
                    ),
                }
                .into());
            }
            Some(dt) => dt,
            None => safety * dt_critical,
        };
        let kin: Vec<Kin> = cloud
            .iter()
            .map(|d| Kin {
                x: [d.x, d.z],
                r: d.radius,
                ..Kin::default()
            })
            .collect();
        let body = kin
            .iter()
            .zip(&m)
            .map(|(k, &m)| Body {
                m,
                inv_m: 1.0 / m,
                inv_inertia: 1.0 / (0.5 * m * k.r * k.r),
                x_at_build: k.x,
            })
            .collect();
        let skin = b.skin.unwrap_or(0.1) * p.diameter;
        let mut b = Self {
            walls: vec![[WallState::default(); 4]; kin.len()],
            touching: vec![0; kin.len()],
            rebuild_due: AtomicBool::new(false),
            build_limit: 0.0,
            build_pending: false,
            build_now: false,
            builds: 0,
            id: (0..kin.len() as u32).collect(),
            kin,
            body,
            pairs: Vec::new(),
            pair_cn: Vec::new(),
            pair_force: Vec::new(),
            adjacency: Adjacency::default(),
            layout: Layout::default(),
            balance: Balance::default(),
            ghost: Vec::new(),
            acc: Vec::new(),
            on_footing: Vec::new(),
            law,
            full: (law, dt),
            dt,
            time: 0.0,
            dt_critical,
            dt_critical_pair: dt_pair,
            safety,
            local_damping: b.local_damping.unwrap_or(0.05),
            skin,
            rotations: frictional || b.rotations == Rotations::Always,
            gravity: cfg.gravity.g,
            domain: Domain {
                width: cfg.domain.width,
            },
            steps: 0,
            seed,
            footing: None,
            region_threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            solo_until: None,
            contention_fallback: true,
            free_flight: true,
            wide: wide_sweep()?,
        };
        b.rebuild();
        Ok(b)
    }

    /// The critical step of a packing's stiffest mode at the scene's stiffness (what
    /// `backend.safety_factor` is a fraction of), s.
    pub fn dt_critical(&self) -> f64 {
        self.dt_critical
    }

    /// One contact's critical step, s: longer than `dt_critical` by the lattice's factor
    /// (about 2.0 at restitution 0.5); a configured `backend.dt` above it is refused.
    pub fn dt_pair_limit(&self) -> f64 {
        self.dt_critical_pair
    }

    /// Sets YADE's local damping coefficient d (0 <= d < 1).
    pub fn set_local_damping(&mut self, d: f64) {
        self.local_damping = d;
    }

    /// Runs with k_n, k_t = `scale` x the scene's, their dashpots at the same damping
    /// ratios (c ~ sqrt(k)) and the step at the same fraction of the critical step
    /// (dt ~ 1 / sqrt(k)). Tangential springs keep their force, not their displacement:
    /// in a packing at rest the forces are set by equilibrium, and a spring force scaled
    /// with k would pass the Coulomb cap and make the packing slip.
    pub(super) fn scale_stiffness(&mut self, scale: f64) {
        let (law, dt) = self.full;
        let keep = self.law.kt / (law.kt * scale);
        if keep.is_finite() && keep != 1.0 {
            self.pairs.iter_mut().for_each(|p| p.us *= keep);
            self.walls.iter_mut().flatten().for_each(|w| w.us *= keep);
        }
        self.law.kn = law.kn * scale;
        self.law.kt = law.kt * scale;
        self.dt = dt / scale.sqrt();
        self.pair_cn = pair_dashpots(&self.pairs, &self.body, &self.law);
        self.set_build_limit();
    }

    /// `BUILD_AT` skins less twice the fastest disk's step (|v_x| + |v_z| bounds |v|), at
    /// least 0 (then every move flags a build).
    fn set_build_limit(&mut self) {
        let fastest = self
            .kin
            .iter()
            .map(|k| k.v[0].abs() + k.v[1].abs())
            .fold(0.0, f64::max);
        self.build_limit = (BUILD_AT * self.skin - 2.0 * self.dt * fastest).max(0.0);
    }

    pub(super) fn maybe_rebuild(&mut self) {
        if self.build_now {
            self.rebuild();
        }
    }

    /// New Verlet list, its per-pair constants and the per-disk index of its pairs; any
    /// build flagged or pending is done by it.
    pub(super) fn rebuild(&mut self) {
        self.builds += 1;
        self.rebuild_due.store(false, Ordering::Relaxed);
        (self.build_pending, self.build_now) = (false, false);
        let was = self.sort_slots();
        let x: Vec<[f64; 2]> = self.kin.iter().map(|k| k.x).collect();
        let r: Vec<f64> = self.kin.iter().map(|k| k.r).collect();
        self.pairs = build_pairs(&x, &r, self.skin, &self.pairs, was.as_deref());
        for (b, x) in self.body.iter_mut().zip(x) {
            b.x_at_build = x;
        }
        self.pair_cn = pair_dashpots(&self.pairs, &self.body, &self.law);
        self.adjacency = Adjacency::of(&self.pairs, self.kin.len());
        if self.footing.is_none() && self.free_flight {
            let a = &mut self.adjacency;
            a.mark_free(&self.kin, &self.touching, &self.domain, self.skin);
        }
        self.layout = Layout::default();
        self.acc.clear();
        // Zeros: a pair apart leaves its slot untouched (see `sweep`).
        self.pair_force.clear();
        self.pair_force
            .resize(self.pairs.len(), PairForce::default());
        self.set_build_limit();
    }

    /// Puts the slots in the order of the cells of side 2 r_max + skin (rows of z, then x),
    /// carrying every per-slot array along, and returns the slot each disk came from (None
    /// when none moved). The pairs keep the old slots: the next list takes their springs
    /// (`build_pairs`).
    pub(super) fn sort_slots(&mut self) -> Option<Vec<u32>> {
        let n = self.kin.len();
        if n < 2 {
            return None;
        }
        let h = 2.0 * self.kin.iter().map(|k| k.r).fold(0.0, f64::max) + self.skin;
        let x0 = self
            .kin
            .iter()
            .map(|k| k.x[0])
            .fold(f64::INFINITY, f64::min);
        let z0 = self
            .kin
            .iter()
            .map(|k| k.x[1])
            .fold(f64::INFINITY, f64::min);
        let cell = |k: &Kin| {
            (
                ((k.x[1] - z0) / h).floor() as usize,
                ((k.x[0] - x0) / h).floor() as usize,
            )
        };
        // A counting sort by cell, stable in the slots: the order of sorting by (cell, slot),
        // in two passes instead of a comparison sort that recomputed both keys at every
        // comparison (half of a list build's time).
        let cells: Vec<(usize, usize)> = self.kin.iter().map(cell).collect();
        let cols = cells.iter().map(|c| c.1).max().unwrap_or(0) + 1;
        let rows = cells.iter().map(|c| c.0).max().unwrap_or(0) + 1;
        let mut start = vec![0u32; rows * cols + 1];
        for &(r, c) in &cells {
            start[r * cols + c + 1] += 1;
        }
        for k in 0..rows * cols {
            start[k + 1] += start[k];
        }
        let mut perm = vec![0u32; n];
        for (s, &(r, c)) in cells.iter().enumerate() {
            let at = &mut start[r * cols + c];
            perm[*at as usize] = s as u32;
            *at += 1;
        }
        if perm.iter().enumerate().all(|(q, &s)| q == s as usize) {
            return None;
        }
        fn gather<T: Copy>(v: &[T], perm: &[u32]) -> Vec<T> {
            perm.iter().map(|&s| v[s as usize]).collect()
        }
        self.kin = gather(&self.kin, &perm);
        self.body = gather(&self.body, &perm);
        self.id = gather(&self.id, &perm);
        self.walls = gather(&self.walls, &perm);
        self.touching = gather(&self.touching, &perm);
        Some(perm)
    }
}

/// Whether the sweep takes its AVX-512 build (`sweep::wide`): `MESOGEO_DEM_SWEEP` unset or
/// `auto` takes it where the processor has its features, `generic` never (for comparing
/// the two builds in one binary: they give the same bits).
fn wide_sweep() -> Result<bool, ConfigError> {
    wide_sweep_for(&std::env::var(SWEEP_VAR).unwrap_or_default())
}

/// The environment variable that `wide_sweep` reads.
pub(super) const SWEEP_VAR: &str = "MESOGEO_DEM_SWEEP";

/// `wide_sweep` for the variable's value (empty when unset).
pub(super) fn wide_sweep_for(choice: &str) -> Result<bool, ConfigError> {
    match choice {
        "" | "auto" => Ok(wide_available()),
        "generic" => Ok(false),
        other => Err(ConfigError::OutOfRange {
            field: SWEEP_VAR.into(),
            value: format!("{other:?}"),
            allowed: "\"auto\" (the default) or \"generic\"".into(),
        }),
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) fn wide_available() -> bool {
    super::sweep::wide::available()
}

#[cfg(not(target_arch = "x86_64"))]
pub(super) fn wide_available() -> bool {
    false
}
