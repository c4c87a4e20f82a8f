//! `[domain]` and `[gravity]`: the box and the body force.

use serde::{Deserialize, Serialize};

use super::particles::Particles;
use super::{check, check_half_open, out_of_range};
use crate::error::ConfigError;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainConfig {
    /// Inner width L of the box, m.
    pub width: f64,
    /// Friction angle of the side walls, rad. Default 0: smooth walls, so that no weight
    /// hangs on them (Janssen) and sigma_zz = gamma z holds across the box (eq. 3).
    #[serde(default)]
    pub wall_friction_angle: f64,
    /// Friction angle of the floor, rad. Default: the particles' friction angle.
    #[serde(default)]
    pub floor_friction_angle: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gravity {
    /// Gravitational acceleration g, m/s^2, acting downwards.
    #[serde(default = "default_g")]
    pub g: f64,
}

fn default_g() -> f64 {
    9.81
}

impl Default for Gravity {
    fn default() -> Self {
        Self { g: default_g() }
    }
}

impl DomainConfig {
    /// `p`: the grains, whose largest diameter the box must hold.
    pub(super) fn validate(&self, p: &Particles) -> Result<(), ConfigError> {
        check("domain.width", self.width, 1e-6, 1e4, "1e-6 to 1e4 m")?;
        if self.width < 2.0 * p.max_radius() {
            return Err(out_of_range(
                "domain.width",
                self.width,
                &format!(
                    "at least one largest diameter ({:.4} m)",
                    2.0 * p.max_radius()
                ),
            ));
        }
        check_half_open(
            "domain.wall_friction_angle",
            self.wall_friction_angle,
            0.0,
            std::f64::consts::FRAC_PI_2,
            "0 <= wall_friction_angle < pi/2 rad",
        )?;
        if let Some(f) = self.floor_friction_angle {
            check_half_open(
                "domain.floor_friction_angle",
                f,
                0.0,
                std::f64::consts::FRAC_PI_2,
                "0 <= floor_friction_angle < pi/2 rad",
            )?;
        }
        Ok(())
    }
}

impl Gravity {
    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        check("gravity.g", self.g, 1e-3, 1e3, "1e-3 to 1e3 m/s^2")?;
        Ok(())
    }
}
