//! Hookean contact tuning: from the physical parameters to rapier's numerical settings.
//!
//! rapier has no Young's modulus. Its contacts are constraints regularised as a spring-damper
//! ("soft step", Catto 2011): natural frequency f and damping ratio zeta give, for a contact
//! of effective mass m_eff, the spring constant `k = m_eff (2 pi f)^2` and the dashpot
//! `c = 2 zeta m_eff (2 pi f)` (measured the static stiffness of this rule: 2.9e6 N/m
//! at 600 Hz on a fixed body, 3.2e7 at 2000 Hz).
//!
//! **Target stiffness.** Everything is per unit thickness t = 1 m. The 2D analogue of
//! YADE's frictional-Hookean `k_n = E 2 r1 r2 / (r1 + r2)` for spheres is `k_n = E t`
//! (N/m per metre of thickness), the same for every pair and against the walls. It is the
//! mapping that keeps the study's dimensionless numbers: the overlap at the bottom of the
//! pile is then D / kappa ~ 5e-7 D (YADE's spheres of the same E: ~7e-7 D), and the contact
//! frequency sqrt(k_n / m_eff) ~ 3e5 rad/s (YADE: ~2.7e5). YADE's sphere formula applied to
//! 2D masses per unit thickness, E r = 5e7 N/m, would be 200 times softer for the same load.
//!
//! **Mapping.** Disk-disk: m_eff = m/2 for the mean disk mass m, so
//! `f = sqrt(2 k_n / m) / (2 pi)`; disk-wall: m_eff = m. rapier takes one frequency for
//! disk-disk and one for fixed bodies (`contact_softness`, `static_contact_softness`); the
//! wall frequency is sqrt(2) lower so that both realise the same k_n. With +-5 % diameters
//! the disk mass, hence the realised k_n, varies by about +-10 %.
//!
//! **Stability.** rapier solves `iterations` substeps of h = dt / iterations; measurements found
//! it stable only while `2 pi f h < 4`. The stiffest usable contact at a given dt is therefore
//! `omega_max = 4 / h`; a preset takes `omega = min(omega_phys, s omega_max)` with a safety
//! fraction s. When the physical stiffness is out of reach the contacts are softer than E
//! implies, and the report says by how much (`stiffness_ratio`).
//!
//! **What it implies.** The stiffness number `kappa = k_n / (sigma D)` compares the contact
//! stiffness with the load at the bottom of the pile, sigma = W / L (weight over width); the
//! typical bottom overlap is then about D / kappa. YADE at E = 1e10 Pa: kappa ~ 5e5,
//! overlap ~ 2e-8 m. Settings are verified by the tests (disk on the floor, pile heights) and
//! by `examples/bench_case1.rs`.

use crate::config::{Preset, SimConfig};

/// The out-of-plane thickness every 2D quantity is per, m.
pub const THICKNESS: f64 = 1.0;

/// Numerical settings of one preset before overrides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetSettings {
    /// Time step, s.
    pub dt: f64,
    /// Solver iterations (substeps) per step.
    pub iterations: u32,
    /// Fraction s of the stable contact frequency.
    pub stability_fraction: f64,
    /// Damping ratio of the contact regularisation.
    pub damping_ratio: f64,
    /// Factor on the Coulomb coefficient between disks handed to rapier (the floor and the
    /// walls take `backend.boundary_friction_scale`, 1 in every preset).
    pub friction_scale: f64,
}

impl PresetSettings {
    pub fn of(preset: Preset) -> Self {
        match preset {
            Preset::Fast => Self {
                dt: 1.0e-3,
                iterations: 4,
                stability_fraction: 0.4,
                damping_ratio: 10.0,
                friction_scale: 1.0,
            },
            // Tuned to the DEM's packing (porosity, coordination, K0) over 20-pour ensembles
            // of the Case 1 rows scene, confirmed over 80 (`docs/benchmarks/tuning.md`).
            Preset::Balanced => Self {
                dt: 4.25e-4,
                iterations: 4,
                stability_fraction: 0.4,
                damping_ratio: 10.0,
                friction_scale: 2.25,
            },
            Preset::Accurate => Self {
                dt: 1.25e-4,
                iterations: 4,
                stability_fraction: 0.4,
                damping_ratio: 10.0,
                friction_scale: 1.0,
            },
        }
    }
}

/// The settings handed to rapier, with the physical quantities they stand for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RapierTuning {
    pub dt: f64,
    pub iterations: u32,
    pub damping_ratio: f64,
    /// Factors on the Coulomb coefficients handed to rapier: between disks, and against
    /// the floor and the walls.
    pub friction_scale: f64,
    pub boundary_friction_scale: f64,
    /// Contact natural frequency, Hz, disk-disk; against the fixed walls it is this over
    /// sqrt(2) (same k_n, twice the effective mass).
    pub natural_frequency: f64,
    /// Physical k_n = E t (t = 1 m), N/m.
    pub kn_physical: f64,
    /// k_n rapier realises: m_eff (2 pi f)^2, N/m.
    pub kn_used: f64,
    /// kn_used / kn_physical (1 when the physical stiffness is reached).
    pub stiffness_ratio: f64,
    /// kappa = kn_used / (sigma D) with sigma = W / L.
    pub stiffness_number: f64,
    /// Expected overlap at the bottom of the pile over D: 1 / kappa.
    pub bottom_overlap_over_d: f64,
}

impl RapierTuning {
    pub fn from_scene(cfg: &SimConfig) -> Self {
        let base = PresetSettings::of(cfg.backend.preset());
        let dt = cfg.backend.dt.unwrap_or(base.dt);
        let iterations = cfg.backend.iterations.unwrap_or(base.iterations);
        let fraction = cfg
            .backend
            .stability_fraction
            .unwrap_or(base.stability_fraction);
        let damping_ratio = cfg.backend.damping_ratio.unwrap_or(base.damping_ratio);
        let friction_scale = cfg.backend.friction_scale.unwrap_or(base.friction_scale);
        let boundary_friction_scale = cfg
            .backend
            .boundary_friction_scale
            // A disk against a fixed body holds its nominal coefficient in every preset.
            .unwrap_or(1.0);
        let p = &cfg.particles;
        let m = p.mean_mass();
        let m_eff = 0.5 * m;
        let kn_physical = p.youngs_modulus * THICKNESS;
        let omega_phys = (kn_physical / m_eff).sqrt();
        let h = dt / iterations as f64;
        let omega_max = 4.0 / h;
        let omega = omega_phys.min(fraction * omega_max);
        let kn_used = m_eff * omega * omega;
        let weight = m * p.count as f64 * cfg.gravity.g;
        let sigma = weight / cfg.domain.width;
        let stiffness_number = kn_used / (sigma * p.diameter);
        Self {
            dt,
            iterations,
            damping_ratio,
            friction_scale,
            boundary_friction_scale,
            natural_frequency: omega / (2.0 * std::f64::consts::PI),
            kn_physical,
            kn_used,
            stiffness_ratio: kn_used / kn_physical,
            stiffness_number,
            bottom_overlap_over_d: 1.0 / stiffness_number,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case1(extra: &[&str]) -> SimConfig {
        let text = "[particles]\ncount = 5000\ndiameter = 0.01\ndispersion = 0.05\n\
                    density = 2600\nyoungs_modulus = 1e10\n[domain]\nwidth = 1.0\n";
        let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        SimConfig::from_toml_str(text, "t", &o).unwrap()
    }

    #[test]
    fn frequency_reproduces_the_target_stiffness() {
        // Soft E: the physical stiffness is in reach and is used as is.
        let t = RapierTuning::from_scene(&case1(&["particles.youngs_modulus=1e4"]));
        assert!((t.kn_used / t.kn_physical - 1.0).abs() < 1e-12);
        assert!((t.kn_physical - 1e4).abs() < 1e-9);
        let m_eff = 0.5 * 2600.0 * std::f64::consts::PI * 0.005 * 0.005;
        let w = 2.0 * std::f64::consts::PI * t.natural_frequency;
        assert!((m_eff * w * w / t.kn_physical - 1.0).abs() < 1e-12);
    }

    #[test]
    fn stiff_contacts_are_capped_by_stability() {
        let t = RapierTuning::from_scene(&case1(&[]));
        let h = t.dt / t.iterations as f64;
        assert!(2.0 * std::f64::consts::PI * t.natural_frequency * h <= 4.0 * 0.4 + 1e-12);
        assert!(t.stiffness_ratio < 1.0);
        // A smaller step reaches further.
        let a = RapierTuning::from_scene(&case1(&["backend.preset=accurate"]));
        assert!(a.kn_used > t.kn_used);
    }
}
