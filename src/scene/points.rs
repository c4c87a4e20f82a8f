//! `[[control_points]]` and `[[control_rows]]`: where the extensive stress is sampled.

use serde::{Deserialize, Serialize};

use geo_core::ControlPointSpec;

use geo_sim::ConfigError;

use geo_sim::config::{check, out_of_range};

/// A named point where the extensive stress is sampled. Either `x` is given, or (footing
/// scene only) `ratio` and `side`: the point then sits where the Flamant strip load raises
/// sigma_zz to `ratio` times the gravity stress at that depth (Table 1 lost the
/// coordinates of A and B; the study gives the ratios 2.15 and 0.65).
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

/// Checks every control point: unique names, a position (x, or ratio and side with a
/// footing) inside the box `width` m wide, depth and area in range.
pub(super) fn validate_points(
    points: &[ControlPoint],
    width: f64,
    with_footing: bool,
) -> Result<(), ConfigError> {
    let mut names = std::collections::HashSet::new();
    for (k, cp) in points.iter().enumerate() {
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
        let half = 0.5 * width;
        match (cp.x, cp.ratio, cp.side) {
            (Some(x), None, None) => check(
                &f("x"),
                x,
                -half,
                half,
                &format!("inside the box, -{half} to {half} m"),
            )?,
            (None, Some(r), Some(_)) => {
                if !with_footing {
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
    Ok(())
}

/// A row of points, or a grid of rows: at each of `depths`, points every
/// `spacing_diameters` D along x, centred on the box and no closer than
/// `wall_margin_diameters` D to either wall. Each becomes a named point
/// `{name}_{depth index}_{column index}` (e.g. `R_2_09`) of the row `{name}@{depth}`, so that
/// one packing yields many samples per depth (the study's one point C per packing is the
/// special case of one column).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlRow {
    pub name: String,
    /// Depths below the measured free surface H, m.
    pub depths: Vec<f64>,
    /// Distance between neighbouring points, in mean diameters D.
    pub spacing_diameters: f64,
    /// Least distance from a point to a side wall, in mean diameters D.
    #[serde(default = "default_row_margin")]
    pub wall_margin_diameters: f64,
    /// Control volume V^c of every point, m^2.
    pub area: f64,
}

fn default_row_margin() -> f64 {
    5.0
}

impl ControlRow {
    /// The x positions of one row in a box `width` m wide with mean diameter `d` m: the
    /// largest odd or even count that fits between the margins, symmetric about x = 0.
    pub fn columns(&self, width: f64, d: f64) -> Vec<f64> {
        let s = self.spacing_diameters * d;
        let span = width - 2.0 * self.wall_margin_diameters * d;
        if span < 0.0 || s <= 0.0 {
            return Vec::new();
        }
        // Round-off must not drop the last column of an exact fit (0.9 / 0.05).
        let n = (span / s * (1.0 + 1e-12)).floor() as usize + 1;
        (0..n)
            .map(|k| (k as f64 - 0.5 * (n as f64 - 1.0)) * s)
            .collect()
    }

    /// Every point of the set, row by row, left to right.
    pub fn points(&self, width: f64, d: f64) -> Vec<ControlPointSpec> {
        let xs = self.columns(width, d);
        let mut out = Vec::with_capacity(xs.len() * self.depths.len());
        for (i, &depth) in self.depths.iter().enumerate() {
            let row = format!("{}@{depth}", self.name);
            for (k, &x) in xs.iter().enumerate() {
                out.push(ControlPointSpec {
                    name: format!("{}_{i}_{k:02}", self.name),
                    set: self.name.clone(),
                    row: row.clone(),
                    x,
                    depth,
                    area: self.area,
                });
            }
        }
        out
    }
}

/// Checks every row set: a name unused by any point or other set, at least one depth and
/// one column, depths and area in range, and no expanded name clashing with a point's.
pub(super) fn validate_rows(
    rows: &[ControlRow],
    points: &[ControlPoint],
    cfg: &geo_sim::SimConfig,
) -> Result<(), ConfigError> {
    let width = cfg.domain.width;
    let d = cfg.particles.diameter;
    let mut names: std::collections::HashSet<String> =
        points.iter().map(|c| c.name.clone()).collect();
    for (k, r) in rows.iter().enumerate() {
        let f = |name: &str| format!("control_rows[{k}].{name}");
        if r.name.trim().is_empty() || r.name.contains('@') {
            return Err(out_of_range(
                &f("name"),
                format!("{:?}", r.name),
                "a non-empty name without '@'",
            ));
        }
        if r.depths.is_empty() {
            return Err(out_of_range(&f("depths"), "[]", "at least one depth in m"));
        }
        for (i, &z) in r.depths.iter().enumerate() {
            check(
                &format!("control_rows[{k}].depths[{i}]"),
                z,
                0.0,
                1e4,
                "0 to 1e4 m below the surface",
            )?;
        }
        check(
            &f("spacing_diameters"),
            r.spacing_diameters,
            0.1,
            1e6,
            "0.1 to 1e6 diameters",
        )?;
        let most = 0.5 * width / d;
        check(
            &f("wall_margin_diameters"),
            r.wall_margin_diameters,
            0.0,
            most,
            &format!("0 to half the box width ({most} diameters)"),
        )?;
        check(&f("area"), r.area, 1e-12, 1e4, "1e-12 to 1e4 m^2")?;
        let pts = r.points(width, d);
        if pts.len() > 100_000 {
            return Err(out_of_range(
                &f("spacing_diameters"),
                r.spacing_diameters,
                &format!(
                    "a spacing that gives at most 100000 points (gives {})",
                    pts.len()
                ),
            ));
        }
        for p in pts {
            if !names.insert(p.name.clone()) {
                return Err(out_of_range(
                    &f("name"),
                    format!("{:?}", r.name),
                    &format!(
                        "a name whose points do not clash with another point ({})",
                        p.name
                    ),
                ));
            }
        }
    }
    Ok(())
}
