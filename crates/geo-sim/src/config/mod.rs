//! Scene files: TOML, unknown keys refused, every value range-checked with its field named.
//!
//! The groups the simulation reads, one module each: `[scene]` (here), `[particles]`,
//! `[domain]` and `[gravity]`, `[pour]`, `[settle]`, `[footing]`, `[backend]`, each with its
//! own `validate()`. The groups only the measurements read (`[[control_points]]`,
//! `[[control_rows]]`, `[stress]`, `[output]`) live with them in the `mesogeo` facade, whose
//! scene file holds both. `--set dotted.key=value`
//! overrides are applied to the parsed document before it is typed, so an override is
//! checked exactly like a value written in the file.

mod backend;
mod domain;
mod footing;
mod overrides;
mod particles;
mod pour;
mod settle;

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

pub use backend::{BackendConfig, BackendKind, Preset, Rotations};
pub use domain::{DomainConfig, Gravity};
pub use footing::{FootingConfig, Protocol, Trigger};
pub use overrides::apply_override;
pub use particles::Particles;
pub use pour::Pour;
pub use settle::Settle;

/// The validated groups of a scene that the simulation reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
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
    pub backend: BackendConfig,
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

/// A scene file's text, or the error naming the file.
pub fn read_scene_text(path: &std::path::Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Parses scene text into a TOML document and applies the `--set` overrides to it, so that
/// an override is typed and checked like a value in the file; `origin` names it in errors.
pub fn parse_document(
    text: &str,
    origin: &str,
    overrides: &[String],
) -> Result<toml::Table, ConfigError> {
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::Parse {
            path: origin.to_string(),
            message: one_line(&e.to_string()),
        })?;
    for arg in overrides {
        apply_override(&mut doc, arg)?;
    }
    Ok(doc)
}

impl SimConfig {
    /// Parses a scene from TOML text; `origin` names it in errors.
    pub fn from_toml_str(
        text: &str,
        origin: &str,
        overrides: &[String],
    ) -> Result<Self, ConfigError> {
        Self::from_table(parse_document(text, origin, overrides)?, origin)
            .map_err(|e| blame_override(e, overrides))
    }

    /// Types and validates a parsed (and overridden) document; `origin` names it in errors.
    pub fn from_table(doc: toml::Table, origin: &str) -> Result<Self, ConfigError> {
        let mut cfg: SimConfig =
            toml::Value::Table(doc)
                .try_into()
                .map_err(|e: toml::de::Error| ConfigError::Parse {
                    path: origin.to_string(),
                    message: one_line(&e.to_string()),
                })?;
        // A scene without a preset runs its backend's (after the overrides, which may set
        // the backend), and says so where it is stored.
        cfg.backend.preset = Some(cfg.backend.preset());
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
        if let Some(ft) = &self.footing {
            self.validate_footing(ft)?;
        }
        self.backend.validate()
    }
}

/// Folds a multi-line parser message into one line.
pub fn one_line(s: &str) -> String {
    let s = s.split_whitespace().collect::<Vec<_>>().join(" ");
    without_type_names(&s)
}

/// serde names the Rust type it expected (`expected struct Particles`): a scene's author
/// knows tables and values, not our types.
fn without_type_names(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(at) = ["struct ", "enum "]
        .iter()
        .filter_map(|w| rest.find(&format!("expected {w}")).map(|i| (i, w.len())))
        .min()
    {
        let (i, word) = at;
        out.push_str(&rest[..i]);
        let after = &rest[i + "expected ".len() + word..];
        let name_len = after
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(after.len());
        out.push_str(if word == "struct ".len() {
            "expected a table"
        } else {
            "expected one of the allowed names"
        });
        rest = &after[name_len..];
    }
    out.push_str(rest);
    out
}

/// A parse error in a key an override set is that override's, not the scene file's: serde
/// ends its message with "in `KEY`", and `--set KEY=...` (or a key below it) gave it.
pub fn blame_override(e: ConfigError, overrides: &[String]) -> ConfigError {
    let ConfigError::Parse { message, .. } = &e else {
        return e;
    };
    let Some(start) = message.rfind(" in `") else {
        return e;
    };
    let key = message[start + 5..].trim_end_matches('`');
    let hit = overrides.iter().find(|o| {
        let k = o.split_once('=').map_or(o.as_str(), |(k, _)| k).trim();
        k == key || key.starts_with(&format!("{k}.")) || k.starts_with(&format!("{key}."))
    });
    match hit {
        Some(arg) => ConfigError::Override {
            arg: arg.clone(),
            message: message[..start].to_string(),
        },
        None => e,
    }
}

/// The error of a value out of its range, naming the field and what is allowed.
pub fn out_of_range(field: &str, value: impl std::fmt::Display, allowed: &str) -> ConfigError {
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
pub fn check(field: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<(), ConfigError> {
    require(v.is_finite() && v >= lo && v <= hi, field, v, allowed)
}

/// `lo <= v < hi`, finite.
pub fn check_half_open(
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    allowed: &str,
) -> Result<(), ConfigError> {
    require(v.is_finite() && v >= lo && v < hi, field, v, allowed)
}

/// `lo <= v <= hi` for a count given as f64.
pub fn check_u(field: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<(), ConfigError> {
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
        let c = SimConfig::from_toml_str(MIN, "t", &[]).unwrap();
        assert_eq!(c.gravity.g, 9.81);
        assert_eq!(c.settle.unbalanced_force_ratio, 0.01);
        assert_eq!(c.backend.kind, BackendKind::Rapier);
    }

    /// `[backend]` of the minimal scene with these overrides.
    fn backend_of(sets: &[&str]) -> BackendConfig {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        SimConfig::from_toml_str(MIN, "t", &sets).unwrap().backend
    }

    /// A scene without a preset runs its backend's own, chosen after the overrides (which
    /// may change the backend); a named preset is kept on either backend.
    #[test]
    fn an_unset_preset_is_the_backends_default() {
        assert_eq!(backend_of(&[]).preset, Some(Preset::Balanced));
        assert_eq!(
            backend_of(&["backend.kind=\"dem\""]).preset,
            Some(Preset::Fast)
        );
        let named = backend_of(&["backend.kind=\"dem\"", "backend.preset=\"balanced\""]);
        assert_eq!(named.preset(), Preset::Balanced);
        assert_eq!(
            backend_of(&["backend.preset=\"fast\""]).preset(),
            Preset::Fast
        );
        // Built in code, unset: resolved on use.
        assert_eq!(BackendConfig::default().preset(), Preset::Balanced);
    }

    /// rapier's two friction factors are range-checked apart, each error naming its key.
    #[test]
    fn the_friction_factors_are_range_checked() {
        for key in ["backend.friction_scale", "backend.boundary_friction_scale"] {
            for bad in ["-0.1", "10.5", "nan"] {
                let e = SimConfig::from_toml_str(MIN, "t", &[format!("{key}={bad}")])
                    .unwrap_err()
                    .to_string();
                assert!(e.contains(key) && e.contains("0 to 10"), "{e}");
            }
        }
        let b = backend_of(&["backend.boundary_friction_scale=0"]);
        assert_eq!(
            (b.friction_scale, b.boundary_friction_scale),
            (None, Some(0.0))
        );
    }

    /// rapier's pass counts are range-checked, the error naming the key and its range: at
    /// least one push pass (none would leave overlaps uncorrected), and any number of relax
    /// passes from none.
    #[test]
    fn the_solver_passes_are_range_checked() {
        let err = |set: &str| {
            SimConfig::from_toml_str(MIN, "t", &[set.to_string()])
                .unwrap_err()
                .to_string()
        };
        let e = err("backend.pgs_iterations=0");
        assert!(
            e.contains("backend.pgs_iterations") && e.contains("1 to 100"),
            "{e}"
        );
        let e = err("backend.stabilization_iterations=101");
        assert!(
            e.contains("backend.stabilization_iterations") && e.contains("0 to 100"),
            "{e}"
        );
        assert_eq!(
            backend_of(&["backend.stabilization_iterations=0"]).stabilization_iterations,
            Some(0)
        );
    }

    #[test]
    fn the_other_backends_keys_are_named_as_unread() {
        let both = ["backend.friction_scale=2.0", "backend.skin=0.2"];
        let rapier = backend_of(&both);
        assert_eq!(rapier.unread_keys(), vec!["backend.skin"]);
        let dem = backend_of(&[&both[..], &["backend.kind=\"dem\""]].concat());
        assert_eq!(dem.unread_keys(), vec!["backend.friction_scale"]);
        // Keys both read (the step, the preset) are never named.
        let shared = backend_of(&["backend.dt=1e-6", "backend.kind=\"dem\""]);
        assert!(shared.unread_keys().is_empty());
    }

    /// Every backend-specific key the scene file accepts is named as one backend's or the
    /// other's, spelled as the file spells it: set all of them, and the two backends'
    /// unread lists together are the `[backend]` table less the shared keys.
    #[test]
    fn the_unread_lists_cover_every_backend_specific_key() {
        let every = [
            "backend.iterations=4",
            "backend.stability_fraction=0.5",
            "backend.damping_ratio=1.0",
            "backend.contact_recycling=false",
            "backend.friction_in_bias_pass=true",
            "backend.pgs_iterations=2",
            "backend.stabilization_iterations=2",
            "backend.friction_scale=2.0",
            "backend.boundary_friction_scale=1.5",
            "backend.safety_factor=0.5",
            "backend.local_damping=0.1",
            "backend.tangential_ratio=0.3",
            "backend.tangential_damping=0.4",
            "backend.skin=0.2",
            "backend.dt=1e-6",
            "backend.preset=\"fast\"",
            "backend.rotations=\"always\"",
        ];
        let rapier = backend_of(&every);
        let table = toml::Value::try_from(&rapier).unwrap();
        let shared = ["kind", "preset", "dt", "rotations"];
        let mut specific: Vec<String> = table
            .as_table()
            .unwrap()
            .keys()
            .filter(|k| !shared.contains(&k.as_str()))
            .map(|k| format!("backend.{k}"))
            .collect();
        specific.sort();
        let dem = BackendConfig {
            kind: BackendKind::Dem,
            ..rapier.clone()
        };
        let mut named: Vec<String> = [rapier.unread_keys(), dem.unread_keys()]
            .concat()
            .into_iter()
            .map(String::from)
            .collect();
        named.sort();
        assert_eq!(named, specific);
    }

    #[test]
    fn override_sets_nested_and_indexed_values() {
        let c = SimConfig::from_toml_str(
            MIN,
            "t",
            &[
                "particles.count=20".into(),
                "backend.preset=accurate".into(),
            ],
        )
        .unwrap();
        assert_eq!(c.particles.count, 20);
        assert_eq!(c.backend.preset(), Preset::Accurate);
        // An array element by its index, on the raw document (the facade's point sets).
        let mut doc: toml::Table = "[[p]]\nd = 0.02\n".parse().unwrap();
        apply_override(&mut doc, "p.0.d=0.03").unwrap();
        assert_eq!(doc["p"][0]["d"].as_float(), Some(0.03));
    }

    #[test]
    fn errors_name_the_field() {
        let e = SimConfig::from_toml_str(MIN, "t", &["particles.dispersion=1.0".into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("particles.dispersion") && e.contains("< 1"),
            "{e}"
        );
        let e = SimConfig::from_toml_str(MIN, "t", &["particles.colour=3".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("colour"), "{e}");
        let e = SimConfig::from_toml_str(MIN, "t", &["backend.kind=lammps".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("lammps") && e.contains("rapier"), "{e}");
        let e = SimConfig::from_toml_str(MIN, "t", &["nokey".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("dotted.key=value"), "{e}");
    }
}
