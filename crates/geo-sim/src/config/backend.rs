//! `[backend]`: which backend, and its numerical settings.

use serde::{Deserialize, Serialize};

use super::{check, check_half_open, check_u};
use crate::error::ConfigError;

/// Which backend, and its numerical settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BackendConfig {
    #[serde(default)]
    pub kind: BackendKind,
    /// The numerical preset; unset, each backend's own default (`BackendKind::default_preset`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<Preset>,
    /// Time step, s (overrides the preset).
    #[serde(default)]
    pub dt: Option<f64>,
    /// Solver iterations (rapier substeps) per step (overrides the preset).
    #[serde(default)]
    pub iterations: Option<u32>,
    /// Fraction of rapier's stable contact frequency used when the physical stiffness is
    /// beyond it (overrides the preset); see `backend::rapier::tuning`.
    #[serde(default)]
    pub stability_fraction: Option<f64>,
    /// Damping ratio of rapier's contact regularisation (overrides the preset).
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    /// rapier: re-use a contact pair's manifold while the pair moved less than 0.05 D
    /// (rapier's `contact_recycling`; default true, rapier's: a recycled manifold keeps its
    /// normal and points, `docs/backends.md`).
    #[serde(default)]
    pub contact_recycling: Option<bool>,
    /// rapier: solve friction in the biased (position-correcting) pass too (rapier's
    /// `friction_in_bias_pass`, default false).
    #[serde(default)]
    pub friction_in_bias_pass: Option<bool>,
    /// rapier: biased (overlap-correcting) solver passes per substep (rapier's
    /// `num_internal_pgs_iterations`, default 1), in which only the normal impulses act.
    #[serde(default)]
    pub pgs_iterations: Option<u32>,
    /// rapier: unbiased (relax) solver passes per substep, after the positions move
    /// (rapier's `num_internal_stabilization_iterations`, default 1): the only passes that
    /// solve friction unless `friction_in_bias_pass`. 0 solves friction in the push pass,
    /// which, like `friction_in_bias_pass`, kept a Case 1 pour from coming to rest.
    #[serde(default)]
    pub stabilization_iterations: Option<u32>,
    /// rapier: factor on the Coulomb coefficient between disks, default the preset's
    /// (`balanced` 2.25, else 1): rapier's contacts hold less friction than their
    /// coefficient (it solves friction only outside the pass that pushes overlaps apart),
    /// and its piles come out denser (`docs/benchmarks/tuning.md`).
    #[serde(default)]
    pub friction_scale: Option<f64>,
    /// rapier: factor on the floor's and the walls' Coulomb coefficients, default 1 in
    /// every preset: a disk against a fixed body holds its nominal coefficient, and the
    /// floor at 2.25 kept a fifth fewer floor rollers than at 1
    /// (`docs/benchmarks/tuning.md`, "The floor's friction").
    #[serde(default)]
    pub boundary_friction_scale: Option<f64>,
    /// DEM: time step over the damped critical step (2 / omega)(sqrt(1 + zeta^2) - zeta)
    /// of a packing's stiffest mode (`backend::dem::law::LATTICE_MODE`; overrides the
    /// preset's 1 / 0.6 / 0.3).
    #[serde(default)]
    pub safety_factor: Option<f64>,
    /// DEM: YADE's non-viscous local damping d (`f *= 1 - d sgn(f v)`), default 0.05:
    /// YADE's 0.2 keeps the stiff Case 1 pile creeping for seconds, and none at all leaves
    /// narrow columns ringing (`docs/benchmarks/dem-settle.md`).
    #[serde(default)]
    pub local_damping: Option<f64>,
    /// DEM: tangential over normal stiffness k_t / k_n, default 0.25.
    #[serde(default)]
    pub tangential_ratio: Option<f64>,
    /// DEM: tangential over normal dashpot c_t / c_n, default 0.5 (LAMMPS's and LIGGGHTS's
    /// `gamma_t = gamma_n / 2`); 0 is YADE's Cundall-Strack law, without one.
    #[serde(default)]
    pub tangential_damping: Option<f64>,
    /// DEM: Verlet skin in mean diameters, default 0.1.
    #[serde(default)]
    pub skin: Option<f64>,
    /// `auto` (default): disk rotations are integrated only when some friction can spin
    /// the disks; `always`: integrated in every scene (what the bench measures the
    /// saving against).
    #[serde(default)]
    pub rotations: Rotations,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Rotations {
    #[default]
    Auto,
    Always,
}

impl Default for BackendConfig {
    fn default() -> Self {
        Self {
            kind: BackendKind::Rapier,
            preset: None,
            dt: None,
            iterations: None,
            stability_fraction: None,
            damping_ratio: None,
            contact_recycling: None,
            friction_in_bias_pass: None,
            pgs_iterations: None,
            stabilization_iterations: None,
            friction_scale: None,
            boundary_friction_scale: None,
            safety_factor: None,
            local_damping: None,
            tangential_ratio: None,
            tangential_damping: None,
            skin: None,
            rotations: Rotations::Auto,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    #[default]
    Rapier,
    /// The explicit soft-disk DEM (frictional Hookean, as in YADE).
    Dem,
}

impl BackendKind {
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Rapier => "rapier",
            BackendKind::Dem => "dem",
        }
    }

    /// The preset a scene without one runs: rapier's `balanced`, tuned to the DEM's
    /// packings (the one for ensembles), and the DEM's `fast`, the reference at the stiffest
    /// packing mode's critical step (`docs/benchmarks/tuning.md`).
    pub fn default_preset(self) -> Preset {
        match self {
            BackendKind::Rapier => Preset::Balanced,
            BackendKind::Dem => Preset::Fast,
        }
    }
}

/// Named sets of numerical settings: the speed/accuracy trade.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    #[default]
    Fast,
    Balanced,
    Accurate,
}

impl Preset {
    pub fn name(self) -> &'static str {
        match self {
            Preset::Fast => "fast",
            Preset::Balanced => "balanced",
            Preset::Accurate => "accurate",
        }
    }
}

impl BackendConfig {
    /// The preset in force: the scene's, else the backend's default.
    pub fn preset(&self) -> Preset {
        self.preset.unwrap_or(self.kind.default_preset())
    }

    /// The keys set here that the chosen backend does not read: the other backend's
    /// settings. A scene may carry both backends' settings and switch with `--backend`, so
    /// they are not refused; the CLI names them, so that a setting meant for this run is
    /// not silently without effect.
    pub fn unread_keys(&self) -> Vec<&'static str> {
        // Every field named, none behind `..`: a new setting does not compile until it is
        // sorted here as shared, rapier's or the DEM's.
        let Self {
            kind,
            preset: _,
            dt: _,
            rotations: _,
            iterations,
            stability_fraction,
            damping_ratio,
            contact_recycling,
            friction_in_bias_pass,
            pgs_iterations,
            stabilization_iterations,
            friction_scale,
            boundary_friction_scale,
            safety_factor,
            local_damping,
            tangential_ratio,
            tangential_damping,
            skin,
        } = self;
        let rapier = [
            ("backend.iterations", iterations.is_some()),
            ("backend.stability_fraction", stability_fraction.is_some()),
            ("backend.damping_ratio", damping_ratio.is_some()),
            ("backend.contact_recycling", contact_recycling.is_some()),
            (
                "backend.friction_in_bias_pass",
                friction_in_bias_pass.is_some(),
            ),
            ("backend.pgs_iterations", pgs_iterations.is_some()),
            (
                "backend.stabilization_iterations",
                stabilization_iterations.is_some(),
            ),
            ("backend.friction_scale", friction_scale.is_some()),
            (
                "backend.boundary_friction_scale",
                boundary_friction_scale.is_some(),
            ),
        ];
        let dem = [
            ("backend.safety_factor", safety_factor.is_some()),
            ("backend.local_damping", local_damping.is_some()),
            ("backend.tangential_ratio", tangential_ratio.is_some()),
            ("backend.tangential_damping", tangential_damping.is_some()),
            ("backend.skin", skin.is_some()),
        ];
        let other: &[(&'static str, bool)] = match kind {
            BackendKind::Rapier => &dem,
            BackendKind::Dem => &rapier,
        };
        other
            .iter()
            .filter(|(_, set)| *set)
            .map(|(k, _)| *k)
            .collect()
    }

    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        let b = self;
        if let Some(dt) = b.dt {
            check("backend.dt", dt, 1e-9, 0.1, "1e-9 to 0.1 s")?;
        }
        if let Some(it) = b.iterations {
            check_u("backend.iterations", it as f64, 1.0, 100.0, "1 to 100")?;
        }
        if let Some(f) = b.stability_fraction {
            check("backend.stability_fraction", f, 1e-3, 1.0, "1e-3 to 1")?;
        }
        if let Some(z) = b.damping_ratio {
            check("backend.damping_ratio", z, 0.0, 100.0, "0 to 100")?;
        }
        if let Some(it) = b.pgs_iterations {
            check_u("backend.pgs_iterations", it as f64, 1.0, 100.0, "1 to 100")?;
        }
        if let Some(it) = b.stabilization_iterations {
            check_u(
                "backend.stabilization_iterations",
                it as f64,
                0.0,
                100.0,
                "0 to 100",
            )?;
        }
        if let Some(f) = b.friction_scale {
            check("backend.friction_scale", f, 0.0, 10.0, "0 to 10")?;
        }
        if let Some(f) = b.boundary_friction_scale {
            check("backend.boundary_friction_scale", f, 0.0, 10.0, "0 to 10")?;
        }
        if let Some(f) = b.safety_factor {
            check("backend.safety_factor", f, 1e-4, 1.0, "1e-4 to 1")?;
        }
        if let Some(d) = b.local_damping {
            check_half_open(
                "backend.local_damping",
                d,
                0.0,
                1.0,
                "0 <= local_damping < 1",
            )?;
        }
        if let Some(a) = b.tangential_ratio {
            check("backend.tangential_ratio", a, 0.0, 10.0, "0 to 10")?;
        }
        if let Some(c) = b.tangential_damping {
            check("backend.tangential_damping", c, 0.0, 10.0, "0 to 10")?;
        }
        if let Some(k) = b.skin {
            check("backend.skin", k, 1e-3, 10.0, "1e-3 to 10 diameters")?;
        }
        Ok(())
    }
}
