//! Scene files: TOML, unknown keys refused, every value range-checked with its field named.
//!
//! One module per group: `[scene]` (here), `[particles]`, `[domain]` and `[gravity]`,
//! `[pour]`, `[settle]`, `[footing]`, `[[control_points]]` and `[[control_rows]]`,
//! `[stress]`, `[backend]`, `[output]`, each with its own `validate()`. `--set dotted.key=value`
//! overrides are applied to the parsed document before it is typed, so an override is
//! checked exactly like a value written in the file.

mod backend;
mod domain;
mod footing;
mod output;
mod overrides;
mod particles;
mod points;
mod pour;
mod settle;
mod stress;

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

pub use backend::{BackendConfig, BackendKind, Preset, Rotations};
pub use domain::{DomainConfig, Gravity};
pub use footing::FootingConfig;
pub use output::{OutputConfig, Table};
pub use overrides::apply_override;
pub use particles::Particles;
pub use points::{ControlPoint, ControlRow, Side};
pub use pour::Pour;
pub use settle::Settle;
pub use stress::StressConfig;

/// A validated scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    #[serde(default)]
    pub scene: SceneMeta,
    pub particles: Particles,
    pub domain: DomainConfig,
    #[serde(default)]
    pub gravity: Gravity,
    #[serde(default)]
    pub pour: Pour,
    #[serde(default)]
    pub settle: Settle,
    /// The strip footing of Case 2; absent in Case 1.
    #[serde(default)]
    pub footing: Option<FootingConfig>,
    #[serde(default)]
    pub control_points: Vec<ControlPoint>,
    /// Rows (or grids) of points, expanded into named points once per scene.
    #[serde(default)]
    pub control_rows: Vec<ControlRow>,
    #[serde(default)]
    pub stress: StressConfig,
    #[serde(default)]
    pub backend: BackendConfig,
    #[serde(default)]
    pub output: OutputConfig,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneMeta {
    /// A label carried into the outputs.
    #[serde(default = "default_name")]
    pub name: String,
    /// Base seed of the random pour; `mesogeo run --seed` overrides it.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_name() -> String {
    "scene".into()
}
fn default_seed() -> u64 {
    1
}

impl Default for SceneMeta {
    fn default() -> Self {
        Self {
            name: default_name(),
            seed: default_seed(),
        }
    }
}

impl SceneConfig {
    /// Reads, overrides and validates a scene file.
    pub fn load(path: &std::path::Path, overrides: &[String]) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &path.display().to_string(), overrides)
    }

    /// Parses a scene from TOML text; `origin` names it in errors.
    pub fn from_toml_str(
        text: &str,
        origin: &str,
        overrides: &[String],
    ) -> Result<Self, ConfigError> {
        let parse_err = |e: &dyn std::fmt::Display| ConfigError::Parse {
            path: origin.to_string(),
            message: one_line(&e.to_string()),
        };
        let mut doc: toml::Table = text.parse().map_err(|e| parse_err(&e))?;
        for arg in overrides {
            apply_override(&mut doc, arg)?;
        }
        let cfg: SceneConfig = toml::Value::Table(doc)
            .try_into()
            .map_err(|e: toml::de::Error| parse_err(&e))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every value against its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.particles.validate()?;
        self.domain.validate(&self.particles)?;
        self.gravity.validate()?;
        self.pour.validate(self.backend.kind)?;
        self.settle.validate()?;
        points::validate_points(
            &self.control_points,
            self.domain.width,
            self.footing.is_some(),
        )?;
        points::validate_rows(&self.control_rows, self)?;
        if let Some(ft) = &self.footing {
            self.validate_footing(ft)?;
        }
        self.stress.validate()?;
        self.backend.validate()
    }
}

pub(super) fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

pub(super) fn out_of_range(
    field: &str,
    value: impl std::fmt::Display,
    allowed: &str,
) -> ConfigError {
    ConfigError::OutOfRange {
        field: field.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// `Ok` when `ok`, else the out-of-range error naming `field`, `v` and `allowed`.
fn require(ok: bool, field: &str, v: f64, allowed: &str) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(out_of_range(field, v, allowed))
    }
}

/// `lo <= v <= hi`, finite.
pub(super) fn check(
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    allowed: &str,
) -> Result<(), ConfigError> {
    require(v.is_finite() && v >= lo && v <= hi, field, v, allowed)
}

/// `lo <= v < hi`, finite.
pub(super) fn check_half_open(
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    allowed: &str,
) -> Result<(), ConfigError> {
    require(v.is_finite() && v >= lo && v < hi, field, v, allowed)
}

/// `lo <= v <= hi` for a count given as f64.
pub(super) fn check_u(
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    allowed: &str,
) -> Result<(), ConfigError> {
    require(v >= lo && v <= hi, field, v, allowed)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = r#"
        [particles]
        count = 10
        diameter = 0.01
        density = 2600
        youngs_modulus = 1e10
        [domain]
        width = 0.1
    "#;

    #[test]
    fn minimal_scene_gets_defaults() {
        let c = SceneConfig::from_toml_str(MIN, "t", &[]).unwrap();
        assert_eq!(c.gravity.g, 9.81);
        assert_eq!(c.settle.unbalanced_force_ratio, 0.01);
        assert_eq!(c.backend.kind, BackendKind::Rapier);
    }

    #[test]
    fn override_sets_nested_and_indexed_values() {
        let text = format!(
            "{MIN}\n[[control_points]]\nname = \"C\"\nx = 0.0\ndepth = 0.02\narea = 2.5e-5\n"
        );
        let c = SceneConfig::from_toml_str(
            &text,
            "t",
            &[
                "particles.count=20".into(),
                "control_points.0.depth=0.03".into(),
                "backend.preset=accurate".into(),
            ],
        )
        .unwrap();
        assert_eq!(c.particles.count, 20);
        assert_eq!(c.control_points[0].depth, 0.03);
        assert_eq!(c.backend.preset, Preset::Accurate);
    }

    #[test]
    fn errors_name_the_field() {
        let e = SceneConfig::from_toml_str(MIN, "t", &["particles.dispersion=1.0".into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("particles.dispersion") && e.contains("< 1"),
            "{e}"
        );
        let e = SceneConfig::from_toml_str(MIN, "t", &["particles.colour=3".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("colour"), "{e}");
        let e = SceneConfig::from_toml_str(MIN, "t", &["backend.kind=lammps".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("lammps") && e.contains("rapier"), "{e}");
        let e = SceneConfig::from_toml_str(MIN, "t", &["nokey".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("dotted.key=value"), "{e}");
    }
}
