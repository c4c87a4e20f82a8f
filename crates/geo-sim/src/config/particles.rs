//! `[particles]`: the grains of Table 1.

use serde::{Deserialize, Serialize};

use super::{check, check_half_open, check_u};
use crate::error::ConfigError;

/// The grains (Table 1 of the study).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particles {
    /// Number of disks N.
    pub count: u32,
    /// Mean diameter D, m.
    pub diameter: f64,
    /// Relative dispersion dD/D: diameters uniform in [D (1 - d), D (1 + d)].
    #[serde(default)]
    pub dispersion: f64,
    /// Solid density rho_s, kg/m^3 (2D mass = area x density per unit thickness).
    pub density: f64,
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Interparticle friction angle phi, rad (Coulomb coefficient mu = tan phi).
    #[serde(default)]
    pub friction_angle: f64,
    /// Normal coefficient of restitution of a binary collision, 0..1.
    #[serde(default = "default_restitution")]
    pub restitution: f64,
}

fn default_restitution() -> f64 {
    0.5
}

impl Particles {
    /// Coulomb friction coefficient mu = tan(phi).
    pub fn friction_coefficient(&self) -> f64 {
        self.friction_angle.tan()
    }
    pub fn min_radius(&self) -> f64 {
        0.5 * self.diameter * (1.0 - self.dispersion)
    }
    pub fn max_radius(&self) -> f64 {
        0.5 * self.diameter * (1.0 + self.dispersion)
    }
    /// Mass per unit thickness of a disk of mean diameter, kg/m.
    pub fn mean_mass(&self) -> f64 {
        self.density * std::f64::consts::PI * 0.25 * self.diameter * self.diameter
    }
}

impl Particles {
    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        let p = self;
        check_u("particles.count", p.count as f64, 1.0, 1e6, "1 to 1000000")?;
        check("particles.diameter", p.diameter, 1e-6, 10.0, "1e-6 to 10 m")?;
        check_half_open(
            "particles.dispersion",
            p.dispersion,
            0.0,
            1.0,
            "0 <= dispersion < 1",
        )?;
        check(
            "particles.density",
            p.density,
            1e-3,
            1e6,
            "1e-3 to 1e6 kg/m^3",
        )?;
        check(
            "particles.youngs_modulus",
            p.youngs_modulus,
            1e3,
            1e13,
            "1e3 to 1e13 Pa",
        )?;
        check_half_open(
            "particles.friction_angle",
            p.friction_angle,
            0.0,
            std::f64::consts::FRAC_PI_2,
            "0 <= friction_angle < pi/2 rad",
        )?;
        check("particles.restitution", p.restitution, 0.0, 1.0, "0 to 1")?;
        Ok(())
    }
}
