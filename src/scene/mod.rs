//! A scene file: the groups the simulation reads (`geo_sim::SimConfig`) and the groups only
//! the measurements read, kept here beside their users: `[[control_points]]`,
//! `[[control_rows]]` (`points`), `[stress]` (`stress`) and `[output]` (`output`).
//!
//! Both halves refuse unknown keys: the document is split by group name, and each half is
//! typed with `deny_unknown_fields`; `--set` overrides apply to the whole document first, so
//! an override is checked exactly like a value in the file.

mod output;
mod points;
mod stress;

use serde::{Deserialize, Serialize};

use geo_sim::config::{blame_override, one_line, parse_document, read_scene_text};
use geo_sim::{ConfigError, SimConfig};

pub use output::{OutputConfig, Table};
pub use points::{ControlPoint, ControlRow, Side};
pub use stress::StressConfig;

/// The groups of the measurements, typed apart from the simulation's.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Sections {
    #[serde(default)]
    control_points: Vec<ControlPoint>,
    #[serde(default)]
    control_rows: Vec<ControlRow>,
    #[serde(default)]
    stress: StressConfig,
    #[serde(default)]
    output: OutputConfig,
}

/// The group names that belong to the measurements.
const SECTIONS: [&str; 4] = ["control_points", "control_rows", "stress", "output"];

/// A validated scene: the simulation's groups (through `Deref`, `cfg.particles` reads as
/// before) and the measurements'.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneConfig {
    pub sim: SimConfig,
    /// Single named points where the extensive stress is sampled.
    pub control_points: Vec<ControlPoint>,
    /// Rows (or grids) of points, expanded into named points once per scene.
    pub control_rows: Vec<ControlRow>,
    pub stress: StressConfig,
    pub output: OutputConfig,
}

impl std::ops::Deref for SceneConfig {
    type Target = SimConfig;
    fn deref(&self) -> &SimConfig {
        &self.sim
    }
}

impl std::ops::DerefMut for SceneConfig {
    fn deref_mut(&mut self) -> &mut SimConfig {
        &mut self.sim
    }
}

impl SceneConfig {
    /// Reads, overrides and validates a scene file.
    pub fn load(path: &std::path::Path, overrides: &[String]) -> Result<Self, ConfigError> {
        let text = read_scene_text(path)?;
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
        let mut doc = parse_document(text, origin, overrides)?;
        let mut ours = toml::Table::new();
        for k in SECTIONS {
            if let Some(v) = doc.remove(k) {
                ours.insert(k.to_string(), v);
            }
        }
        let sim = SimConfig::from_table(doc, origin).map_err(|e| blame_override(e, overrides))?;
        let s: Sections = toml::Value::Table(ours)
            .try_into()
            .map_err(|e: toml::de::Error| blame_override(parse_err(&e), overrides))?;
        let cfg = Self {
            sim,
            control_points: s.control_points,
            control_rows: s.control_rows,
            stress: s.stress,
            output: s.output,
        };
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every value against its allowed range (the simulation's groups were checked
    /// when typed).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.sim.validate()?;
        points::validate_points(
            &self.control_points,
            self.domain.width,
            self.footing.is_some(),
        )?;
        points::validate_rows(&self.control_rows, &self.control_points, &self.sim)?;
        self.stress.validate()
    }

    /// The scene as TOML text, every group (the resolved scene a run stores beside its data).
    pub fn to_toml(&self) -> Result<String, ConfigError> {
        let err = |e: &dyn std::fmt::Display| ConfigError::Parse {
            path: "scene".into(),
            message: one_line(&e.to_string()),
        };
        let mut doc = toml::Table::try_from(&self.sim).map_err(|e| err(&e))?;
        let ours = toml::Table::try_from(Sections {
            control_points: self.control_points.clone(),
            control_rows: self.control_rows.clone(),
            stress: self.stress.clone(),
            output: self.output.clone(),
        })
        .map_err(|e| err(&e))?;
        // The measurement groups after the simulation's.
        doc.extend(ours);
        toml::to_string(&doc).map_err(|e| err(&e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = "[particles]\ncount = 10\ndiameter = 0.01\ndensity = 2600\n\
                       youngs_modulus = 1e10\n[domain]\nwidth = 0.1\n";

    #[test]
    fn both_halves_refuse_unknown_keys_and_take_overrides() {
        let text = format!(
            "{MIN}[[control_points]]\nname = \"C\"\nx = 0.0\ndepth = 0.02\narea = 2.5e-5\n"
        );
        let c = SceneConfig::from_toml_str(&text, "t", &["control_points.0.depth=0.03".into()])
            .unwrap();
        assert_eq!(c.control_points[0].depth, 0.03);
        assert_eq!(c.particles.count, 10);
        for bad in ["stress.colour=1", "particles.colour=1", "nonsense.key=1"] {
            let e = SceneConfig::from_toml_str(&text, "t", &[bad.into()]).unwrap_err();
            assert!(
                e.to_string().contains("colour") || e.to_string().contains("nonsense"),
                "{e}"
            );
        }
    }

    #[test]
    fn the_stored_scene_reads_back_the_same() {
        let text = format!(
            "{MIN}[[control_rows]]\nname = \"R\"\ndepths = [0.02]\nspacing_diameters = 3.0\n\
             area = 2.5e-5\n[output]\ntables = [\"samples\"]\n"
        );
        let c = SceneConfig::from_toml_str(&text, "t", &[]).unwrap();
        let back = SceneConfig::from_toml_str(&c.to_toml().unwrap(), "stored", &[]).unwrap();
        assert_eq!(c, back);
    }
}
