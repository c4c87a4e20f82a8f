//! Packing height, porosity and force balance of a settled snapshot.
//!
//! **Free-surface height H** is the mean height of the surface envelope (`surface`): the
//! polyline through the highest disk top of each column one mean diameter wide. Porosity is
//! n = 1 - (solid area) / (L H). The paper's H, from the regression of sigma_zz on depth, is
//! `fields::gravity_regression`.

use geo_core::Snapshot;

use crate::surface::Envelope;

/// Bulk measures of one packing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackingMeasures {
    /// Free-surface height H, m.
    pub height: f64,
    /// Porosity n = 1 - solid area / (L H).
    pub porosity: f64,
    /// Vertical floor reaction over the vertical load it carries: the total weight plus the
    /// footing's load (Case 2).
    pub floor_reaction_over_weight: f64,
    /// Mean and largest overlap over the mean diameter, over force-carrying contacts.
    pub mean_overlap_over_d: f64,
    pub max_overlap_over_d: f64,
    /// Mean number of force-carrying contacts per disk (walls included).
    pub coordination: f64,
    /// Fraction of disks with fewer than two force-carrying contacts (walls included):
    /// rattlers, which carry no more than their own weight and sit in a cage of neighbours.
    pub rattler_fraction: f64,
}

/// Measures `s` under its surface `envelope` (`Envelope::of`, built once per snapshot and
/// shared with the cells); `diameter` is the mean diameter D, m, the unit of the overlaps.
pub fn measure_packing(s: &Snapshot, envelope: &Envelope, diameter: f64) -> PackingMeasures {
    let width = s.domain.width;
    let height = envelope.mean_height();
    let solid: f64 = s.disks.iter().map(|d| d.area()).sum();
    let porosity = if height > 0.0 {
        1.0 - solid / (width * height)
    } else {
        f64::NAN
    };
    let loaded: Vec<_> = s.contacts.iter().filter(|c| c.fn_ > 0.0).collect();
    let (mean_ov, max_ov) = if loaded.is_empty() {
        (0.0, 0.0)
    } else {
        let ov: Vec<f64> = loaded.iter().map(|c| c.overlap.max(0.0)).collect();
        (
            ov.iter().sum::<f64>() / ov.len() as f64,
            ov.iter().cloned().fold(0.0, f64::max),
        )
    };
    let ends: usize = loaded
        .iter()
        .map(|c| {
            if matches!(c.j, geo_core::Partner::Disk(_)) {
                2
            } else {
                1
            }
        })
        .sum();
    let mut per_disk = vec![0u32; s.disks.len()];
    for c in &loaded {
        if let Some(k) = per_disk.get_mut(c.i as usize) {
            *k += 1;
        }
        if let geo_core::Partner::Disk(j) = c.j
            && let Some(k) = per_disk.get_mut(j as usize)
        {
            *k += 1;
        }
    }
    let rattlers = per_disk.iter().filter(|&&k| k < 2).count();
    let weight = s.weight();
    PackingMeasures {
        height,
        porosity,
        floor_reaction_over_weight: if weight > 0.0 {
            s.floor_reaction() / (weight + s.footing_reaction())
        } else {
            f64::NAN
        },
        mean_overlap_over_d: mean_ov / diameter,
        max_overlap_over_d: max_ov / diameter,
        coordination: ends as f64 / s.disks.len().max(1) as f64,
        rattler_fraction: rattlers as f64 / s.disks.len().max(1) as f64,
    }
}
