//! Homogenised stress fields: averages over rectangles, depth profiles, and the gravity
//! regression that gives the paper's gamma, H and n with their uncertainties (sec. 3.2).

use crate::cells::Tessellation;
use crate::extensive::ExtensiveStress;

/// Mean stress over a region, Pa (compression positive).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeanStress {
    pub sxx: f64,
    pub szz: f64,
    pub sxz: f64,
    pub szx: f64,
    /// Area of the region covered by cells, m^2 (less than the rectangle above the surface).
    pub area: f64,
}

/// Mean stress over the rectangle [x0, x1] x [z0, z1]: the sum of the cells' extensive
/// stresses weighted by the fraction of each cell inside, over the area covered by cells
/// (the rectangle area when it lies inside the packing).
pub fn mean_in_rect(
    tess: &Tessellation,
    stresses: &[ExtensiveStress],
    x0: f64,
    z0: f64,
    x1: f64,
    z1: f64,
) -> MeanStress {
    let mut m = MeanStress::default();
    for (cell, s) in tess.cells.iter().zip(stresses) {
        if cell.area <= 0.0 {
            continue;
        }
        let a = cell.area_in_rect(x0, z0, x1, z1);
        if a <= 0.0 {
            continue;
        }
        let f = a / cell.area;
        m.sxx += s.sxx * f;
        m.szz += s.szz * f;
        m.sxz += s.sxz * f;
        m.szx += s.szx * f;
        m.area += a;
    }
    if m.area > 0.0 {
        m.sxx /= m.area;
        m.szz /= m.area;
        m.sxz /= m.area;
        m.szx /= m.area;
    }
    m
}

/// One horizontal slab of a depth profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slab {
    /// Heights of the slab's bottom and top above the floor, m.
    pub z_lo: f64,
    pub z_hi: f64,
    /// Depth of the slab's middle below the mean surface H, m.
    pub depth: f64,
    pub stress: MeanStress,
    /// K0 = sigma_xx / sigma_zz.
    pub k0: f64,
}

/// Slabs `thickness` m thick from the floor up to `height`, across the box less `margin` m
/// at each wall.
pub fn depth_profile(
    tess: &Tessellation,
    stresses: &[ExtensiveStress],
    left: f64,
    right: f64,
    height: f64,
    thickness: f64,
    margin: f64,
) -> Vec<Slab> {
    let n = (height / thickness).floor() as usize;
    (0..n)
        .map(|k| {
            let (z_lo, z_hi) = (k as f64 * thickness, (k + 1) as f64 * thickness);
            let stress = mean_in_rect(tess, stresses, left + margin, z_lo, right - margin, z_hi);
            Slab {
                z_lo,
                z_hi,
                depth: height - 0.5 * (z_lo + z_hi),
                stress,
                k0: stress.sxx / stress.szz,
            }
        })
        .collect()
}

/// The regression sigma_zz = gamma (H - z) over slabs (eq. 3 with depth H - z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GravityFit {
    /// Unit weight gamma, N/m^3, and its standard error.
    pub gamma: f64,
    pub gamma_se: f64,
    /// Height H where the fitted sigma_zz vanishes, m, and its standard error.
    pub height: f64,
    pub height_se: f64,
    /// Porosity n = 1 - gamma / (rho_s g) and its standard error.
    pub porosity: f64,
    pub porosity_se: f64,
    /// Slabs used and the coefficient of determination.
    pub slabs: usize,
    pub r2: f64,
}

/// Ordinary least squares of sigma_zz on z over `slabs` (a + b z, gamma = -b, H = -a / b),
/// standard errors from the residual variance, H's by the delta method:
/// Var H = Var a / b^2 + a^2 Var b / b^4 - 2 a Cov(a, b) / b^3.
/// `density` (kg/m^3) and `g` (m/s^2) turn gamma into porosity. None with fewer than 3 slabs.
pub fn gravity_regression(slabs: &[Slab], density: f64, g: f64) -> Option<GravityFit> {
    let pts: Vec<(f64, f64)> = slabs
        .iter()
        .filter(|s| s.stress.area > 0.0 && s.stress.szz.is_finite())
        .map(|s| (0.5 * (s.z_lo + s.z_hi), s.stress.szz))
        .collect();
    let n = pts.len();
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let b = sxy / sxx;
    let a = my - b * mx;
    let rss: f64 = pts.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum();
    let s2 = rss / (nf - 2.0);
    let var_b = s2 / sxx;
    let var_a = s2 * (1.0 / nf + mx * mx / sxx);
    let cov_ab = -mx * s2 / sxx;
    let height = -a / b;
    let var_h = var_a / (b * b) + a * a * var_b / b.powi(4) - 2.0 * a * cov_ab / b.powi(3);
    let gamma = -b;
    let rho_g = density * g;
    Some(GravityFit {
        gamma,
        gamma_se: var_b.sqrt(),
        height,
        height_se: var_h.max(0.0).sqrt(),
        porosity: 1.0 - gamma / rho_g,
        porosity_se: var_b.sqrt() / rho_g,
        slabs: n,
        r2: if syy > 0.0 { 1.0 - rss / syy } else { 1.0 },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slab(z: f64, szz: f64) -> Slab {
        Slab {
            z_lo: z - 0.01,
            z_hi: z + 0.01,
            depth: 0.5 - z,
            stress: MeanStress {
                szz,
                area: 1.0,
                ..Default::default()
            },
            k0: 0.0,
        }
    }

    #[test]
    fn regression_recovers_an_exact_line() {
        // sigma_zz = 20 000 (0.49 - z).
        let s: Vec<Slab> = (1..20)
            .map(|k| slab(k as f64 * 0.02, 20_000.0 * (0.49 - k as f64 * 0.02)))
            .collect();
        let f = gravity_regression(&s, 2600.0, 9.81).unwrap();
        assert!((f.gamma - 20_000.0).abs() < 1e-6);
        assert!((f.height - 0.49).abs() < 1e-12);
        assert!(f.gamma_se < 1e-6 && f.height_se < 1e-9);
        assert!((f.porosity - (1.0 - 20_000.0 / (2600.0 * 9.81))).abs() < 1e-12);
    }

    #[test]
    fn regression_standard_errors_match_the_textbook_formula() {
        // Alternating residuals +-e on 4 points at z = 0, 1, 2, 3 with slope -1 and intercept 3.
        let e = 0.1;
        let s: Vec<Slab> = (0..4)
            .map(|k| {
                let z = k as f64;
                slab(z, 3.0 - z + if k % 2 == 0 { e } else { -e })
            })
            .collect();
        let f = gravity_regression(&s, 1.0, 1.0).unwrap();
        // By hand: mean z = 1.5, Sxx = 5, sum (z - 1.5) r = -2e, so b = -1 - 0.4 e and
        // a = mean y - b mean z = 3 + 0.6 e; the residual variance has n - 2 = 2 dof.
        let b = -1.0 - 0.4 * e;
        let a = 3.0 + 0.6 * e;
        let rss: f64 = (0..4)
            .map(|k| {
                let z = k as f64;
                let y = 3.0 - z + if k % 2 == 0 { e } else { -e };
                (y - a - b * z).powi(2)
            })
            .sum();
        assert!((f.gamma + b).abs() < 1e-12, "{} vs {}", f.gamma, -b);
        assert!((f.gamma_se - (rss / 2.0 / 5.0).sqrt()).abs() < 1e-12);
    }
}
