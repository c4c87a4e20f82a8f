//! Control points as the scene gives them, resolved to positions.
//!
//! A point is given by `x`, or (footing scene) by a load ratio sigma_zz,p / sigma_zz,g and a
//! side: its offset from the footing centre is then solved from the Flamant strip load
//! (`geo_stats::theory::offset_for_ratio`, eq. 8 corrected, checked against integration of
//! the line load) with the unit weight gamma = (1 - n_ref) rho_s g of the scene's
//! `footing.reference_porosity`. The positions are fixed by the scene, so every experiment
//! of an ensemble samples the same points (as the study did); the theory each sample is
//! compared with uses that experiment's measured gamma, H, K0 and footing position.

use crate::SceneConfig;
use crate::scene::Side;
use geo_io::IoError;
use geo_sim::ConfigError;
use geo_stats::theory::{Stress2, gravity, offset_for_ratio, strip_load, unit_weight};
use geo_stress::{ControlPointSpec, ExtensiveStress, Tessellation, mean_in_rect};
use polars::prelude::{Column, DataFrame, NamedFrom, Series};

/// Every point of the scene: its single points, then each row set's points row by row.
pub fn resolve_control_points(cfg: &SceneConfig) -> Result<Vec<ControlPointSpec>, ConfigError> {
    let half = 0.5 * cfg.domain.width;
    cfg.control_points
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let x = match (c.x, c.ratio, c.side, &cfg.footing) {
                (Some(x), _, _, _) => x,
                (None, Some(ratio), Some(side), Some(ft)) => {
                    let gamma =
                        unit_weight(ft.reference_porosity, cfg.particles.density, cfg.gravity.g);
                    let reach = half + ft.x.abs();
                    let off = offset_for_ratio(ratio, gamma, ft.pressure, ft.width, c.depth, reach)
                        .ok_or_else(|| {
                            let centre = strip_load(
                                ft.pressure,
                                -0.5 * ft.width,
                                0.5 * ft.width,
                                0.0,
                                c.depth,
                            )
                            .szz / (gamma * c.depth);
                            ConfigError::OutOfRange {
                                field: format!("control_points[{k}].ratio"),
                                value: ratio.to_string(),
                                allowed: format!(
                                    "below the centre-line ratio {centre:.4} at depth {} m and \
                                     reached inside the box",
                                    c.depth
                                ),
                            }
                        })?;
                    let x = match side {
                        Side::Left => ft.x - off,
                        Side::Right => ft.x + off,
                    };
                    if x.abs() > half {
                        return Err(ConfigError::OutOfRange {
                            field: format!("control_points[{k}].ratio"),
                            value: ratio.to_string(),
                            allowed: format!("a ratio whose point (x = {x:.4} m) is in the box"),
                        });
                    }
                    x
                }
                _ => {
                    return Err(ConfigError::OutOfRange {
                        field: format!("control_points[{k}].x"),
                        value: "missing".into(),
                        allowed: "x in m, or ratio and side with a [footing] group".into(),
                    });
                }
            };
            Ok(ControlPointSpec::single(&c.name, x, c.depth, c.area))
        })
        .chain(cfg.control_rows.iter().flat_map(|r| {
            r.points(cfg.domain.width, cfg.particles.diameter)
                .into_iter()
                .map(Ok)
        }))
        .collect()
}

/// What the continuum solution at a point is evaluated with, from one experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TheoryInputs {
    /// Unit weight gamma, N/m^3, and at-rest coefficient K0 (gravity regression).
    pub gamma: f64,
    pub k0: f64,
    /// Free-surface height H, m: depth = H - z.
    pub height: f64,
    pub footing: Option<FootingInputs>,
}

/// The footing as it ended: centre (m), width 2a (m), applied pressure load / 2a (Pa),
/// base height above the floor (m; the strip load acts there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootingInputs {
    pub x: f64,
    pub width: f64,
    pub pressure: f64,
    pub bottom: f64,
}

/// The packing and the continuum side by side at one control point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointComparison {
    pub name: String,
    pub x: f64,
    pub depth: f64,
    /// Height of the window's centre above the floor, m: `depth` below the theory's
    /// surface, the same point the sample of that name was taken at.
    pub z: f64,
    /// Side of the square window, m.
    pub window: f64,
    /// Homogenised stress over the window (sigma_xz symmetrised), Pa.
    pub measured: Stress2,
    /// The continuum stress averaged over the same window, Pa.
    pub theory: Stress2,
}

/// Continuum stress at (x, z): gravity (eqs. 3-5) plus, with a footing, the strip load
/// (eqs. 6-8 corrected) acting at the footing base.
pub fn theory_at(t: &TheoryInputs, x: f64, z: f64) -> Stress2 {
    let depth = (t.height - z).max(0.0);
    let g = gravity(t.gamma, depth, t.k0);
    match t.footing {
        None => g,
        Some(f) => {
            // A point level with the base or above it: the load's own depth, kept positive.
            let below = (f.bottom - z).max(1e-9);
            let half = 0.5 * f.width;
            g + strip_load(f.pressure, f.x - half, f.x + half, x, below)
        }
    }
}

/// Midpoint-rule mean of `theory_at` over a square window (8 x 8 points): the theory
/// homogenised like the packing, which matters where the strip load's gradient is steep.
fn theory_in_window(t: &TheoryInputs, x: f64, z: f64, w: f64) -> Stress2 {
    const N: usize = 8;
    let mut acc = Stress2::default();
    for i in 0..N {
        for j in 0..N {
            let xi = x + w * ((i as f64 + 0.5) / N as f64 - 0.5);
            let zj = z + w * ((j as f64 + 0.5) / N as f64 - 0.5);
            acc = acc + theory_at(t, xi, zj);
        }
    }
    let k = (N * N) as f64;
    Stress2 {
        sxx: acc.sxx / k,
        szz: acc.szz / k,
        sxz: acc.sxz / k,
    }
}

/// Homogenised stress in a `window` m wide square at every control point, beside the
/// theory averaged over the same square.
pub fn compare_points(
    specs: &[ControlPointSpec],
    tess: &Tessellation,
    stresses: &[ExtensiveStress],
    t: &TheoryInputs,
    window: f64,
) -> Vec<PointComparison> {
    specs
        .iter()
        .map(|c| {
            let z = t.height - c.depth;
            let h = 0.5 * window;
            let m = mean_in_rect(tess, stresses, c.x - h, z - h, c.x + h, z + h);
            PointComparison {
                name: c.name.clone(),
                x: c.x,
                depth: c.depth,
                z,
                window,
                measured: Stress2 {
                    sxx: m.sxx,
                    szz: m.szz,
                    sxz: 0.5 * (m.sxz + m.szx),
                },
                theory: theory_in_window(t, c.x, z, window),
            }
        })
        .collect()
}

/// `control.parquet` (an extension of the output contract, docs/output-format.md): per control point, the homogenised
/// stress (Pa), shear ratio s and principal rotation (degrees from the vertical,
/// counter-clockwise positive) measured and from theory.
pub fn control_frame(experiment: u64, rows: &[PointComparison]) -> Result<DataFrame, IoError> {
    use geo_core::schema::control as c;
    let f = |g: &dyn Fn(&PointComparison) -> f64| rows.iter().map(g).collect::<Vec<f64>>();
    let col = |name: &str, v: Vec<f64>| Column::from(Series::new(name.into(), v));
    let cols = vec![
        Column::from(Series::new(
            c::EXPERIMENT.into(),
            vec![experiment; rows.len()],
        )),
        Column::from(Series::new(
            c::POINT.into(),
            rows.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(),
        )),
        col(c::X, f(&|r| r.x)),
        col(c::DEPTH, f(&|r| r.depth)),
        col(c::Z, f(&|r| r.z)),
        col(c::WINDOW, f(&|r| r.window)),
        col(c::SXX, f(&|r| r.measured.sxx)),
        col(c::SZZ, f(&|r| r.measured.szz)),
        col(c::SXZ, f(&|r| r.measured.sxz)),
        col(c::S, f(&|r| r.measured.principal().shear_ratio)),
        col(c::ROTATION, f(&|r| r.measured.principal().rotation_deg)),
        col(c::THEORY_SXX, f(&|r| r.theory.sxx)),
        col(c::THEORY_SZZ, f(&|r| r.theory.szz)),
        col(c::THEORY_SXZ, f(&|r| r.theory.sxz)),
        col(c::THEORY_S, f(&|r| r.theory.principal().shear_ratio)),
        col(
            c::THEORY_ROTATION,
            f(&|r| r.theory.principal().rotation_deg),
        ),
    ];
    geo_io::frame(&c::TABLE, rows.len(), cols)
}
