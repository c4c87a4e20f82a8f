//! The loose random cloud a pour starts from.
//!
//! Disks are dealt into the cells of a lattice whose spacing gives the requested solid area
//! fraction, each placed at a random point of its own cell (kept one radius from the cell's
//! edges), so no two disks overlap and none crosses a wall or the floor, whatever the seed.
//! Radii are uniform in [D (1 - d), D (1 + d)] / 2 (Table 1). The cloud is seeded: the same
//! seed gives the same cloud, bit for bit.

use rand::{RngExt, SeedableRng, rngs::Xoshiro256PlusPlus};

use crate::config::SimConfig;
use crate::error::SimError;

/// A disk before the pour: centre (m) and radius (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskInit {
    pub x: f64,
    pub z: f64,
    pub radius: f64,
}

impl From<&geo_core::Disk> for DiskInit {
    /// A disk's place and size, for a backend restored from a checkpoint.
    fn from(d: &geo_core::Disk) -> Self {
        Self {
            x: d.x,
            z: d.z,
            radius: d.radius,
        }
    }
}

/// Generates the initial cloud of `cfg.particles.count` disks for `seed`.
pub fn pour_cloud(cfg: &SimConfig, seed: u64) -> Result<Vec<DiskInit>, SimError> {
    let p = &cfg.particles;
    let n = p.count as usize;
    let width = cfg.domain.width;
    let r_max = p.max_radius();
    let r_mean = 0.5 * p.diameter;
    // One disk per square cell of side s: fraction = pi r^2 / s^2.
    let s_target = r_mean * (std::f64::consts::PI / cfg.pour.area_fraction).sqrt();
    // A 2 % gap at the largest radius keeps the first contacts from being initial overlaps.
    let s_min = 2.0 * r_max * 1.02;
    let s = s_target.max(s_min);
    let cols = ((width / s).floor() as usize).max(1);
    let sx = width / cols as f64;
    if sx < 2.0 * r_max {
        return Err(SimError::Generation(format!(
            "domain.width = {width} m holds no disk of diameter {:.4} m",
            2.0 * r_max
        )));
    }
    let rows = n.div_ceil(cols);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    // The last row is partly filled: choose its columns at random.
    let last = n - (rows - 1) * cols;
    let mut last_cols: Vec<usize> = (0..cols).collect();
    for k in (1..cols).rev() {
        let m = rng.random_range(0..=k);
        last_cols.swap(k, m);
    }
    last_cols.truncate(last);
    last_cols.sort_unstable();
    let mut out = Vec::with_capacity(n);
    for row in 0..rows {
        let cells: Vec<usize> = if row + 1 == rows {
            last_cols.clone()
        } else {
            (0..cols).collect()
        };
        for col in cells {
            let radius = if p.dispersion > 0.0 {
                rng.random_range(p.min_radius()..=p.max_radius())
            } else {
                r_mean
            };
            let x0 = -0.5 * width + col as f64 * sx;
            let z0 = row as f64 * s;
            let x = x0 + radius + rng.random::<f64>() * (sx - 2.0 * radius);
            let z = z0 + radius + rng.random::<f64>() * (s - 2.0 * radius);
            out.push(DiskInit { x, z, radius });
        }
    }
    Ok(out)
}

/// `n` disks of diameter `d` on a triangular lattice filling rows of the box `width` wide
/// from the floor up, neighbours `gap` (relative to d) apart: a dense crystal in which every
/// disk meets its six neighbours as soon as gravity closes the gaps (benchmarks use it as a
/// contact-dense stand-in for a settled pile).
pub fn triangular_lattice(n: usize, width: f64, d: f64, gap: f64) -> Vec<DiskInit> {
    let r = 0.5 * d;
    let s = d * (1.0 + gap);
    let cols = (((width - s) / s).floor() as usize).max(1);
    let mut out = Vec::with_capacity(n);
    let mut row = 0;
    while out.len() < n {
        for c in 0..cols {
            if out.len() == n {
                break;
            }
            let shift = if row % 2 == 1 { 0.5 * s } else { 0.0 };
            out.push(DiskInit {
                x: -0.5 * width + r + shift + c as f64 * s,
                z: r + row as f64 * s * 0.866_025_403_8 + gap * s,
                radius: r,
            });
        }
        row += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(n: u32, width: f64) -> SimConfig {
        SimConfig::from_toml_str(
            &format!(
                "[particles]\ncount = {n}\ndiameter = 0.01\ndispersion = 0.05\ndensity = 2600\n\
                 youngs_modulus = 1e10\n[domain]\nwidth = {width}\n"
            ),
            "t",
            &[],
        )
        .unwrap()
    }

    #[test]
    fn cloud_has_no_overlap_and_stays_in_the_box() {
        let cfg = scene(700, 0.3);
        let c = pour_cloud(&cfg, 7).unwrap();
        assert_eq!(c.len(), 700);
        for (a, d) in c.iter().enumerate() {
            assert!(d.x - d.radius >= -0.15 - 1e-12 && d.x + d.radius <= 0.15 + 1e-12);
            assert!(d.z - d.radius >= 0.0);
            assert!(d.radius >= 0.00475 - 1e-12 && d.radius <= 0.00525 + 1e-12);
            for e in &c[a + 1..] {
                let dist = (d.x - e.x).hypot(d.z - e.z);
                assert!(dist > d.radius + e.radius, "overlap");
            }
        }
    }

    #[test]
    fn same_seed_same_cloud_other_seed_other_cloud() {
        let cfg = scene(100, 0.2);
        assert_eq!(pour_cloud(&cfg, 3).unwrap(), pour_cloud(&cfg, 3).unwrap());
        assert_ne!(pour_cloud(&cfg, 3).unwrap(), pour_cloud(&cfg, 4).unwrap());
    }

    #[test]
    fn single_column_box() {
        let cfg = scene(5, 0.0106);
        let c = pour_cloud(&cfg, 1).unwrap();
        assert_eq!(c.len(), 5);
    }
}
