//! Control volumes: the extensive stress sampled at a point (items 4-5 of the study's sec. 2).
//!
//! The stress of a control volume V^c at x^c is taken equal to the mean stress of the cell
//! that contains x^c, so its extensive stress is `S^c = S^m V^c / V^m`. The point may lie
//! up to about D/2 from the centre of the particle sampled: that distance is reported.

use crate::cells::Tessellation;
use crate::extensive::ExtensiveStress;
use crate::surface::Envelope;

pub use geo_core::ControlPointSpec;

/// One sample of one control point.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub point: String,
    pub set: String,
    pub row: String,
    pub x: f64,
    pub depth: f64,
    /// Height of the point above the floor, m.
    pub z: f64,
    /// The particle whose cell contains the point, its cell area (m^2) and the distance from
    /// the point to its centre (m).
    pub id: u32,
    pub cell_area: f64,
    pub distance: f64,
    pub control_area: f64,
    /// Extensive stress of the control volume, J/m.
    pub stress: ExtensiveStress,
}

/// Why a control point cannot be sampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error(
        "control point {name}: depth {depth} m is below the floor (the surface is {surface:.4} m high there)"
    )]
    BelowFloor {
        name: String,
        depth: f64,
        surface: f64,
    },
    #[error("control point {name}: no particle cell contains it")]
    Outside { name: String },
}

/// What a control point's depth is measured from.
#[derive(Debug, Clone, Copy)]
pub enum DepthReference<'a> {
    /// The local free surface above the point (Case 1: the study's depth below the surface).
    Local(&'a Envelope),
    /// A level height, m: in Case 2 the deposited packing's mean surface before the footing,
    /// which the theory beside the samples is evaluated from too (a local surface there
    /// would be the sunk footing's base).
    Level(f64),
}

impl DepthReference<'_> {
    /// The height depths are measured from at horizontal position `x`, m.
    pub fn height_at(&self, x: f64) -> f64 {
        match self {
            DepthReference::Local(e) => e.height_at(x),
            DepthReference::Level(h) => *h,
        }
    }
}

/// Samples every control point, each `depth` below `reference`.
pub fn sample(
    points: &[ControlPointSpec],
    tess: &Tessellation,
    stresses: &[ExtensiveStress],
    reference: DepthReference,
    ids: &[u32],
) -> Result<Vec<Sample>, ControlError> {
    points
        .iter()
        .map(|cp| {
            let surface = reference.height_at(cp.x);
            let z = surface - cp.depth;
            if z < 0.0 {
                return Err(ControlError::BelowFloor {
                    name: cp.name.clone(),
                    depth: cp.depth,
                    surface,
                });
            }
            let (m, distance) = tess.locate([cp.x, z]).ok_or(ControlError::Outside {
                name: cp.name.clone(),
            })?;
            let cell_area = tess.cells[m].area;
            if cell_area <= 0.0 {
                return Err(ControlError::Outside {
                    name: cp.name.clone(),
                });
            }
            let f = cp.area / cell_area;
            let s = stresses[m];
            Ok(Sample {
                point: cp.name.clone(),
                set: cp.set.clone(),
                row: cp.row.clone(),
                x: cp.x,
                depth: cp.depth,
                z,
                id: ids[m],
                cell_area,
                distance,
                control_area: cp.area,
                stress: ExtensiveStress {
                    sxx: s.sxx * f,
                    szz: s.szz * f,
                    sxz: s.sxz * f,
                    szx: s.szx * f,
                },
            })
        })
        .collect()
}
