//! `[footing]`: Case 2's strip footing and its load servo.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

use super::{SimConfig, check, check_half_open};

/// How the footing is loaded: mesogeo's dead load brought to rest, or the study's push.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// A dead load ramped to 2 a p on a footing free to sink, held until the packing is at
    /// rest (scene/servo.rs): an equilibrium, or a failure.
    #[default]
    DeadLoad,
    /// The study's: the footing pushed down at `footing.speed` and stopped at the first
    /// reading of the reaction that reaches 2 a p; measured in that (moving) state.
    Push,
}

impl Protocol {
    /// The `footing_protocol` column.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::DeadLoad => "dead_load",
            Protocol::Push => "push",
        }
    }
}

/// Which reading of the reaction stops a push.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    /// The reaction of a single step: the study's words, taken literally (a grain's impact
    /// can trigger it).
    #[default]
    Step,
    /// The mean over a record interval (a fifth of `settle.check_interval`): what a load
    /// cell filtered at that rate reads.
    Record,
}

impl Trigger {
    pub fn name(self) -> &'static str {
        match self {
            Trigger::Step => "step",
            Trigger::Record => "record",
        }
    }
}

/// Case 2's rigid strip footing and its load servo (the `[footing]` group of docs/scene-reference.md: width,
/// pressure, speed; the protocol and the servo's numbers are an extension).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootingConfig {
    /// Loaded width 2a, m.
    pub width: f64,
    /// Target surface load p, Pa: the servo holds the soil's reaction at 2 a p (N/m).
    pub pressure: f64,
    /// `dead_load` (default) or `push` (the study's protocol).
    #[serde(default)]
    pub protocol: Protocol,
    /// With `push`: which reading of the reaction stops the footing, `step` or `record`.
    #[serde(default)]
    pub trigger: Trigger,
    /// Footing speed, m/s: with `dead_load` its approach speed, never exceeded by the
    /// servo; with `push` the constant speed it is pushed at.
    #[serde(default = "default_footing_speed")]
    pub speed: f64,
    /// Centre of the footing, m.
    #[serde(default)]
    pub x: f64,
    /// Friction angle between footing and disks, rad. Default 0: a smooth base, the
    /// Flamant problem's purely normal load.
    #[serde(default)]
    pub friction_angle: f64,
    /// The load must settle within this relative error of 2 a p and never pass it by more.
    #[serde(default = "default_load_tolerance")]
    pub load_tolerance: f64,
    /// Start gap between the footing and the highest disk under it, in mean diameters.
    #[serde(default = "default_approach_gap")]
    pub approach_gap: f64,
    /// With `dead_load`, a settlement beyond this (m) means the footing punched through: an
    /// error. With `push`, a travel beyond it since the first contact ends the push with
    /// the outcome `travel_limit` (the largest load reached is recorded). Default: the
    /// footing width.
    #[serde(default)]
    pub max_settlement: Option<f64>,
    /// Time over which the load on the footing rises from 0 to 2 a p after its first
    /// contact, s (scene/servo.rs): many of the footing's periods on the packing, so the
    /// load is applied quasi-statically and the reaction does not swing past it.
    #[serde(default = "default_ramp_time")]
    pub ramp_time: f64,
    /// YADE's non-viscous local damping on the footing's net force, 0..0.9. Default 0.4,
    /// twice YADE's NewtonIntegrator default, because a grain giving way under the footing
    /// sets it bouncing past the target (`docs/case2.md`).
    #[serde(default = "default_footing_damping")]
    pub damping: f64,
    /// Porosity that places ratio control points (the theory's unit weight before any
    /// packing exists). Default 0.15: the study's frictionless packing.
    #[serde(default = "default_reference_porosity")]
    pub reference_porosity: f64,
}

fn default_footing_speed() -> f64 {
    0.01
}
fn default_load_tolerance() -> f64 {
    0.02
}
fn default_approach_gap() -> f64 {
    0.2
}
fn default_ramp_time() -> f64 {
    0.1
}
fn default_footing_damping() -> f64 {
    0.4
}
fn default_reference_porosity() -> f64 {
    0.15
}

impl FootingConfig {
    /// Target load 2 a p, N/m.
    pub fn target_load(&self) -> f64 {
        self.width * self.pressure
    }
    /// Settlement past which the footing has punched through, m.
    pub fn max_settlement(&self) -> f64 {
        self.max_settlement.unwrap_or(self.width)
    }
}

impl SimConfig {
    pub(super) fn validate_footing(&self, ft: &FootingConfig) -> Result<(), ConfigError> {
        let w = self.domain.width;
        check(
            "footing.width",
            ft.width,
            1e-6,
            w,
            &format!("1e-6 m to the box width ({w} m)"),
        )?;
        let room = 0.5 * (w - ft.width);
        check(
            "footing.x",
            ft.x,
            -room,
            room,
            &format!("-{room} to {room} m (the footing inside the box)"),
        )?;
        check(
            "footing.pressure",
            ft.pressure,
            1e-3,
            1e12,
            "1e-3 to 1e12 Pa",
        )?;
        check("footing.speed", ft.speed, 1e-9, 10.0, "1e-9 to 10 m/s")?;
        check_half_open(
            "footing.friction_angle",
            ft.friction_angle,
            0.0,
            std::f64::consts::FRAC_PI_2,
            "0 <= friction_angle < pi/2 rad",
        )?;
        check(
            "footing.load_tolerance",
            ft.load_tolerance,
            1e-6,
            0.5,
            "1e-6 to 0.5",
        )?;
        check(
            "footing.approach_gap",
            ft.approach_gap,
            0.0,
            100.0,
            "0 to 100 diameters",
        )?;
        if let Some(m) = ft.max_settlement {
            check("footing.max_settlement", m, 1e-9, 1e4, "1e-9 to 1e4 m")?;
        }
        check(
            "footing.ramp_time",
            ft.ramp_time,
            1e-6,
            1e3,
            "1e-6 to 1e3 s",
        )?;
        check("footing.damping", ft.damping, 0.0, 0.9, "0 to 0.9")?;
        check_half_open(
            "footing.reference_porosity",
            ft.reference_porosity,
            0.0,
            1.0,
            "0 <= reference_porosity < 1",
        )
    }
}
