//! Scene files: TOML, unknown keys refused, every value range-checked with its field named.
//!
//! Groups follow `../shared/DESIGN.md`: `[scene]`, `[particles]`, `[domain]`, `[gravity]`,
//! `[pour]`, `[settle]`, `[[control_points]]`, `[backend]`. `--set dotted.key=value`
//! overrides are applied to the parsed document before it is typed, so an override is
//! checked exactly like a value written in the file.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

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
    #[serde(default)]
    pub stress: StressConfig,
    #[serde(default)]
    pub backend: BackendConfig,
    #[serde(default)]
    pub output: OutputConfig,
}

/// What each experiment writes (an extension of DESIGN.md). The summary is always written
/// (it marks a complete experiment); an ensemble that needs only its control-point samples
/// can skip the per-disk tables, which are 99 % of its bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    #[serde(default = "all_tables")]
    pub tables: Vec<Table>,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            tables: all_tables(),
        }
    }
}

impl OutputConfig {
    pub fn writes(&self, t: Table) -> bool {
        self.tables.contains(&t)
    }
}

/// A Parquet table of an experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Table {
    Particles,
    Contacts,
    Stress,
    Samples,
    Profile,
    Control,
    Footing,
}

fn all_tables() -> Vec<Table> {
    vec![
        Table::Particles,
        Table::Contacts,
        Table::Stress,
        Table::Samples,
        Table::Profile,
        Table::Control,
        Table::Footing,
    ]
}

/// How stresses are homogenised (an extension of `../shared/DESIGN.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StressConfig {
    /// Cells: `voronoi` (the study's) or `radical` (power diagram, for polydisperse disks).
    #[serde(default)]
    pub cells: CellsKind,
    /// Thickness of the slabs of the depth profile, in mean diameters.
    #[serde(default = "default_slab")]
    pub slab_diameters: f64,
    /// Slabs stop this many mean diameters short of each wall (at most L/4).
    #[serde(default = "default_margin")]
    pub wall_margin_diameters: f64,
    /// The gravity regression uses slabs at least this many mean diameters above the floor
    /// and below the surface (layering at the floor, roughness at the top).
    #[serde(default = "default_margin")]
    pub regression_margin_diameters: f64,
    /// Side of the square window, in mean diameters, over which the stress at a control
    /// point is homogenised for the comparison with the continuum (`control.parquet`).
    #[serde(default = "default_window")]
    pub window_diameters: f64,
}

fn default_window() -> f64 {
    3.0
}

fn default_slab() -> f64 {
    2.0
}
fn default_margin() -> f64 {
    2.0
}

impl Default for StressConfig {
    fn default() -> Self {
        Self {
            cells: CellsKind::Voronoi,
            slab_diameters: default_slab(),
            wall_margin_diameters: default_margin(),
            regression_margin_diameters: default_margin(),
            window_diameters: default_window(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CellsKind {
    #[default]
    Voronoi,
    Radical,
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

/// The grains (Table 1 of paper.md).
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

/// The loose random cloud the disks are poured from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pour {
    /// Solid area fraction of the initial cloud (LAMMPS peer: 0.42). Lower is looser and taller.
    #[serde(default = "default_area_fraction")]
    pub area_fraction: f64,
    /// DEM only: the disks are poured at this fraction of k_n and k_t (the step grows as
    /// 1 / sqrt of it) until at rest, then stiffened to the scene's E and settled again.
    /// 1 (default): poured at full stiffness. `docs/dem_settle.md`: at 0.01 the Case 1 pour
    /// at E = 1e10 is 2.7x faster, but the packing is denser (n -0.0065) with K0 +0.06: not
    /// the same experiment, hence off by default.
    #[serde(default = "default_deposition_stiffness")]
    pub deposition_stiffness: f64,
}

fn default_deposition_stiffness() -> f64 {
    1.0
}

fn default_area_fraction() -> f64 {
    0.42
}

impl Default for Pour {
    fn default() -> Self {
        Self {
            area_fraction: default_area_fraction(),
            deposition_stiffness: default_deposition_stiffness(),
        }
    }
}

/// The YADE-like rest criterion: both ratios below their limits at a check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settle {
    /// Limit of the unbalanced force ratio (mean resultant over mean contact force).
    #[serde(default = "default_unbalanced")]
    pub unbalanced_force_ratio: f64,
    /// Limit of the mean kinetic energy per disk over m g D (dimensionless; 1e-5 is an rms
    /// speed of about 1.4e-3 m/s for 1 cm grains).
    #[serde(default = "default_kinetic")]
    pub kinetic_energy_ratio: f64,
    /// Limit of the net force ratio: |sum over disks of (contact forces + weight)| / total
    /// weight. The unbalanced ratio is a mean of per-disk magnitudes and, in a pile 50 disks
    /// tall, lets the whole pile accelerate at 10 % of g while it breathes; this one does not.
    #[serde(default = "default_net_force")]
    pub net_force_ratio: f64,
    /// Number of successive checks at which all limits must hold, so that the turning point
    /// of an oscillation (momentarily at rest) is not taken for rest.
    #[serde(default = "default_consecutive")]
    pub consecutive_checks: u32,
    /// Simulated-time cap, s: past it the run fails with "did not settle".
    #[serde(default = "default_max_time")]
    pub max_sim_time: f64,
    /// Simulated time between two checks of the criterion, s.
    #[serde(default = "default_check_interval")]
    pub check_interval: f64,
}

fn default_unbalanced() -> f64 {
    0.01
}
fn default_kinetic() -> f64 {
    1e-5
}
fn default_net_force() -> f64 {
    0.005
}
fn default_consecutive() -> u32 {
    3
}
fn default_max_time() -> f64 {
    10.0
}
fn default_check_interval() -> f64 {
    0.02
}

impl Default for Settle {
    fn default() -> Self {
        Self {
            unbalanced_force_ratio: default_unbalanced(),
            kinetic_energy_ratio: default_kinetic(),
            net_force_ratio: default_net_force(),
            consecutive_checks: default_consecutive(),
            max_sim_time: default_max_time(),
            check_interval: default_check_interval(),
        }
    }
}

/// A named point where the extensive stress is sampled. Either `x` is given, or (footing
/// scene only) `ratio` and `side`: the point then sits where the Flamant strip load raises
/// sigma_zz to `ratio` times the gravity stress at that depth (Table 1 lost the
/// coordinates of A and B; paper.md gives the ratios 2.15 and 0.65).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlPoint {
    pub name: String,
    /// Horizontal position, m, from the box centre.
    #[serde(default)]
    pub x: Option<f64>,
    /// sigma_zz,p / sigma_zz,g that fixes x when `x` is absent.
    #[serde(default)]
    pub ratio: Option<f64>,
    /// Which side of the footing a ratio point lies on.
    #[serde(default)]
    pub side: Option<Side>,
    /// Depth below the measured free surface H, m.
    pub depth: f64,
    /// Control volume V^c, m^2 (paper: 2.5e-5 ~ D^2/4).
    pub area: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Left,
    Right,
}

/// Case 2's rigid strip footing and its load servo (DESIGN.md's `[footing]` group: width,
/// pressure, speed; the servo's numbers are an extension).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootingConfig {
    /// Loaded width 2a, m.
    pub width: f64,
    /// Target surface load p, Pa: the servo holds the soil's reaction at 2 a p (N/m).
    pub pressure: f64,
    /// Top speed of the footing, m/s: its approach speed, never exceeded by the servo.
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
    /// A settlement beyond this (m) means the footing punched through: an error.
    /// Default: the footing width.
    #[serde(default)]
    pub max_settlement: Option<f64>,
    /// Time over which the load on the footing rises from 0 to 2 a p after its first
    /// contact, s (scene/servo.rs): many of the footing's periods on the packing, so the
    /// load is applied quasi-statically and the reaction does not swing past it.
    #[serde(default = "default_ramp_time")]
    pub ramp_time: f64,
    /// YADE's non-viscous local damping on the footing's net force, 0..0.9. Default 0.4,
    /// twice YADE's NewtonIntegrator default: a grain giving way under the footing sets it
    /// bouncing, and the record-mean load of tests/footing.rs's DEM packing passed the
    /// target by 2.7 % at 0.2, 1.3 % at 0.4, 1.0 % at 0.6.
    #[serde(default = "default_footing_damping")]
    pub damping: f64,
    /// Porosity that places ratio control points (the theory's unit weight before any
    /// packing exists). Default 0.15: paper.md's frictionless packing.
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

/// Which backend, and its numerical settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BackendConfig {
    #[serde(default)]
    pub kind: BackendKind,
    #[serde(default)]
    pub preset: Preset,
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
    /// DEM: time step over the critical step 2 sqrt(m_eff,min / k_n) (overrides the preset).
    #[serde(default)]
    pub safety_factor: Option<f64>,
    /// DEM: YADE's non-viscous local damping d (`f *= 1 - d sgn(f v)`), default 0.05.
    /// YADE's default is 0.2: measured on the 5000-disk Case 1 pour at E = 1e10 Pa, it slows
    /// the fall and keeps the pile creeping for seconds (not at rest after 2 s simulated),
    /// while 0.05 settles it at 0.64 s and 0 at 0.72 s; without any, a column two disks
    /// wide does not come to rest in 8 s (`docs/dem_settle.md`).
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
            preset: Preset::Fast,
            dt: None,
            iterations: None,
            stability_fraction: None,
            damping_ratio: None,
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
        let p = &self.particles;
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
        check(
            "domain.width",
            self.domain.width,
            1e-6,
            1e4,
            "1e-6 to 1e4 m",
        )?;
        if self.domain.width < 2.0 * p.max_radius() {
            return Err(out_of_range(
                "domain.width",
                self.domain.width,
                &format!(
                    "at least one largest diameter ({:.4} m)",
                    2.0 * p.max_radius()
                ),
            ));
        }
        check_half_open(
            "domain.wall_friction_angle",
            self.domain.wall_friction_angle,
            0.0,
            std::f64::consts::FRAC_PI_2,
            "0 <= wall_friction_angle < pi/2 rad",
        )?;
        if let Some(f) = self.domain.floor_friction_angle {
            check_half_open(
                "domain.floor_friction_angle",
                f,
                0.0,
                std::f64::consts::FRAC_PI_2,
                "0 <= floor_friction_angle < pi/2 rad",
            )?;
        }
        check("gravity.g", self.gravity.g, 1e-3, 1e3, "1e-3 to 1e3 m/s^2")?;
        check(
            "pour.area_fraction",
            self.pour.area_fraction,
            1e-3,
            0.6,
            "1e-3 to 0.6",
        )?;
        let soft = self.pour.deposition_stiffness;
        check("pour.deposition_stiffness", soft, 1e-4, 1.0, "1e-4 to 1")?;
        if soft < 1.0 && self.backend.kind != BackendKind::Dem {
            return Err(out_of_range(
                "pour.deposition_stiffness",
                soft,
                "1 with the rapier backend (its contacts are not springs to soften)",
            ));
        }
        let s = &self.settle;
        check(
            "settle.unbalanced_force_ratio",
            s.unbalanced_force_ratio,
            1e-6,
            1.0,
            "1e-6 to 1",
        )?;
        check(
            "settle.kinetic_energy_ratio",
            s.kinetic_energy_ratio,
            1e-14,
            1.0,
            "1e-14 to 1",
        )?;
        check(
            "settle.net_force_ratio",
            s.net_force_ratio,
            1e-9,
            1.0,
            "1e-9 to 1",
        )?;
        check_u(
            "settle.consecutive_checks",
            s.consecutive_checks as f64,
            1.0,
            1000.0,
            "1 to 1000",
        )?;
        check(
            "settle.max_sim_time",
            s.max_sim_time,
            1e-3,
            1e4,
            "1e-3 to 1e4 s",
        )?;
        check(
            "settle.check_interval",
            s.check_interval,
            1e-5,
            s.max_sim_time,
            "1e-5 s to settle.max_sim_time",
        )?;
        let mut names = std::collections::HashSet::new();
        for (k, cp) in self.control_points.iter().enumerate() {
            let f = |name: &str| format!("control_points[{k}].{name}");
            if cp.name.trim().is_empty() {
                return Err(out_of_range(&f("name"), "\"\"", "a non-empty name"));
            }
            if !names.insert(cp.name.clone()) {
                return Err(out_of_range(
                    &f("name"),
                    format!("{:?}", cp.name),
                    "a name not used by another control point",
                ));
            }
            let half = 0.5 * self.domain.width;
            match (cp.x, cp.ratio, cp.side) {
                (Some(x), None, None) => check(
                    &f("x"),
                    x,
                    -half,
                    half,
                    &format!("inside the box, -{half} to {half} m"),
                )?,
                (None, Some(r), Some(_)) => {
                    if self.footing.is_none() {
                        return Err(out_of_range(
                            &f("ratio"),
                            r,
                            "a ratio only with a [footing] group (else give x)",
                        ));
                    }
                    check(&f("ratio"), r, 1e-6, 1e6, "1e-6 to 1e6")?;
                }
                (None, Some(r), None) => {
                    return Err(out_of_range(
                        &f("side"),
                        format!("missing (ratio = {r})"),
                        "\"left\" or \"right\" with a ratio",
                    ));
                }
                (None, None, _) => {
                    return Err(out_of_range(
                        &f("x"),
                        "missing",
                        "x in m, or ratio and side (footing scene)",
                    ));
                }
                (Some(x), _, _) => {
                    return Err(out_of_range(
                        &f("x"),
                        x,
                        "either x, or ratio and side, not both",
                    ));
                }
            }
            check(
                &f("depth"),
                cp.depth,
                0.0,
                1e4,
                "0 to 1e4 m below the surface",
            )?;
            check(&f("area"), cp.area, 1e-12, 1e4, "1e-12 to 1e4 m^2")?;
        }
        if let Some(ft) = &self.footing {
            self.validate_footing(ft)?;
        }
        let st = &self.stress;
        check(
            "stress.slab_diameters",
            st.slab_diameters,
            0.1,
            1e4,
            "0.1 to 1e4",
        )?;
        check(
            "stress.wall_margin_diameters",
            st.wall_margin_diameters,
            0.0,
            1e4,
            "0 to 1e4 (at most a quarter of the box width is used)",
        )?;
        check(
            "stress.regression_margin_diameters",
            st.regression_margin_diameters,
            0.0,
            1e4,
            "0 to 1e4",
        )?;
        check(
            "stress.window_diameters",
            st.window_diameters,
            0.1,
            1e4,
            "0.1 to 1e4",
        )?;
        let b = &self.backend;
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

impl SceneConfig {
    fn validate_footing(&self, ft: &FootingConfig) -> Result<(), ConfigError> {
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

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn out_of_range(field: &str, value: impl std::fmt::Display, allowed: &str) -> ConfigError {
    ConfigError::OutOfRange {
        field: field.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

fn check(field: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(out_of_range(field, v, allowed))
    }
}

fn check_half_open(
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    allowed: &str,
) -> Result<(), ConfigError> {
    if v.is_finite() && v >= lo && v < hi {
        Ok(())
    } else {
        Err(out_of_range(field, v, allowed))
    }
}

fn check_u(field: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<(), ConfigError> {
    if v >= lo && v <= hi {
        Ok(())
    } else {
        Err(out_of_range(field, v, allowed))
    }
}

/// Applies `dotted.key=value` to the document. The value is read as a TOML value
/// (`500`, `1e-3`, `"rapier"`, `true`); a bare word that is not TOML is taken as a string.
/// An array element is addressed by its index: `control_points.0.depth=0.1`.
pub fn apply_override(doc: &mut toml::Table, arg: &str) -> Result<(), ConfigError> {
    let err = |message: String| ConfigError::Override {
        arg: arg.to_string(),
        message,
    };
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| err("expected dotted.key=value".into()))?;
    let key = key.trim();
    let raw = raw.trim();
    if key.is_empty() {
        return Err(err("empty key".into()));
    }
    let value = match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(raw.into())),
        Err(_) => toml::Value::String(raw.to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur: &mut toml::Value = {
        // Work on a Value so that tables and arrays are navigated alike.
        let first = parts[0];
        if parts.len() == 1 {
            doc.insert(first.to_string(), value);
            return Ok(());
        }
        doc.entry(first.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
    };
    for (depth, part) in parts.iter().enumerate().skip(1) {
        let last = depth == parts.len() - 1;
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let idx: usize = part.parse().map_err(|_| {
                    err(format!(
                        "{} is an array: expected an index, got {part}",
                        parts[..depth].join(".")
                    ))
                })?;
                let len = a.len();
                let slot = a.get_mut(idx).ok_or_else(|| {
                    err(format!(
                        "index {idx} out of range: {} has {len} entries",
                        parts[..depth].join(".")
                    ))
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => {
                return Err(err(format!(
                    "{} is a value, not a table",
                    parts[..depth].join(".")
                )));
            }
        };
    }
    Ok(())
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
