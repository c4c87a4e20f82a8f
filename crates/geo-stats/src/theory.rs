//! Continuum solutions the samples are compared with.
//!
//! Frame of `docs/conventions.md`: x horizontal, stresses compression positive; `depth` is
//! measured downwards from the surface. The shear component is given in the project's
//! frame, z **upward**: a reflection z -> -z flips the sign of sigma_xz, so under a strip load
//! the shear right of the strip is negative here (it is positive in the depth-down frame of
//! the textbooks).

/// A plane stress state, Pa, compression positive, z upward.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Stress2 {
    pub sxx: f64,
    pub szz: f64,
    pub sxz: f64,
}

impl std::ops::Add for Stress2 {
    type Output = Stress2;
    fn add(self, o: Stress2) -> Stress2 {
        Stress2 {
            sxx: self.sxx + o.sxx,
            szz: self.szz + o.szz,
            sxz: self.sxz + o.sxz,
        }
    }
}

/// Principal stresses and the indicators of the study's section 3.1.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Principal {
    /// Major and minor principal stresses, Pa.
    pub s1: f64,
    pub s3: f64,
    /// Shear ratio s = (s1 - s3) / (s1 + s3).
    pub shear_ratio: f64,
    /// Angle of the major principal direction from the vertical, degrees, counter-clockwise
    /// positive in the (x, z-up) plane, in (-90, 90].
    pub rotation_deg: f64,
}

impl Stress2 {
    /// Principal stresses: s = (sxx + szz)/2 +- sqrt(((sxx - szz)/2)^2 + sxz^2); the major
    /// direction n = (-sin psi, cos psi) maximises n.sigma.n, which gives
    /// tan 2 psi = -2 sxz / (szz - sxx) (Mohr's circle; verified by direct maximisation in
    /// the tests).
    pub fn principal(&self) -> Principal {
        let c = 0.5 * (self.sxx + self.szz);
        let r = (0.5 * (self.sxx - self.szz)).hypot(self.sxz);
        let (s1, s3) = (c + r, c - r);
        let psi = 0.5 * (-2.0 * self.sxz).atan2(self.szz - self.sxx);
        Principal {
            s1,
            s3,
            shear_ratio: if s1 + s3 != 0.0 {
                (s1 - s3) / (s1 + s3)
            } else {
                0.0
            },
            rotation_deg: psi.to_degrees(),
        }
    }
}

/// Gravity, eqs. 3-5 of the study: sigma_zz = gamma depth, sigma_xx = K0 sigma_zz,
/// sigma_xz = 0, with gamma the unit weight (N/m^3) and K0 the at-rest coefficient.
pub fn gravity(gamma: f64, depth: f64, k0: f64) -> Stress2 {
    let szz = gamma * depth;
    Stress2 {
        sxx: k0 * szz,
        szz,
        sxz: 0.0,
    }
}

/// Unit weight of the packing, gamma = (1 - n) rho_s g (below eq. 3), N/m^3.
pub fn unit_weight(porosity: f64, density: f64, g: f64) -> f64 {
    (1.0 - porosity) * density * g
}

/// A uniform vertical pressure `p` (Pa) on the surface strip [x1, x2] (m), at (x, depth):
/// eqs. 6-8 of the study with theta_k = atan((x - X_k) / depth). Eq. 8 as printed has a typo
/// (a sum of squared cosines); integrating the line-load kernel gives
/// `sigma_xz = p / pi (cos^2 theta_2 - cos^2 theta_1)` in the depth-down frame, negated here
/// for z upward. Verified against numerical integration of [`line_load`] in the tests.
pub fn strip_load(p: f64, x1: f64, x2: f64, x: f64, depth: f64) -> Stress2 {
    // On the surface, the limit from below: p under the strip, nothing outside, and at an
    // edge the half-way values sigma_zz = sigma_xx = p / 2 (theta_k = +-pi/2 or 0).
    let depth = depth.max(f64::MIN_POSITIVE);
    let t1 = ((x - x1) / depth).atan();
    let t2 = ((x - x2) / depth).atan();
    let k = p / std::f64::consts::PI;
    let (s1c1, s2c2) = (t1.sin() * t1.cos(), t2.sin() * t2.cos());
    Stress2 {
        szz: k * ((t1 - t2) + s1c1 - s2c2),
        sxx: k * ((t1 - t2) - s1c1 + s2c2),
        sxz: -k * (t2.cos().powi(2) - t1.cos().powi(2)),
    }
}

/// Flamant's vertical line load `q` (N/m) at the surface point `xi`, at (x, depth): the radial
/// stress field sigma_r = 2 q cos(theta) / (pi r) (Timoshenko & Goodier, sec. 36), i.e. in
/// the depth-down frame sigma_zz = 2q z^3 / (pi r^4), sigma_xx = 2q x'^2 z / (pi r^4),
/// sigma_xz = 2q x' z^2 / (pi r^4) with x' = x - xi; sigma_xz negated for z upward.
pub fn line_load(q: f64, xi: f64, x: f64, depth: f64) -> Stress2 {
    let dx = x - xi;
    let r2 = dx * dx + depth * depth;
    let k = 2.0 * q / (std::f64::consts::PI * r2 * r2);
    Stress2 {
        szz: k * depth.powi(3),
        sxx: k * dx * dx * depth,
        sxz: -k * dx * depth * depth,
    }
}

/// Gravity plus a centred strip load of width `b` (m) and pressure `p` (Pa): the superposition
/// of section 3.1 (elastic, so the two add).
pub fn gravity_and_strip(gamma: f64, k0: f64, p: f64, b: f64, x: f64, depth: f64) -> Stress2 {
    gravity(gamma, depth, k0) + strip_load(p, -0.5 * b, 0.5 * b, x, depth)
}

/// The horizontal offset x >= 0 at `depth` where the strip load's sigma_zz equals `ratio`
/// times the gravity stress gamma depth (how the study placed A and B), by bisection on
/// [0, `x_max`]; None when the ratio is not reached there.
pub fn offset_for_ratio(
    ratio: f64,
    gamma: f64,
    p: f64,
    b: f64,
    depth: f64,
    x_max: f64,
) -> Option<f64> {
    let target = ratio * gamma * depth;
    let f = |x: f64| strip_load(p, -0.5 * b, 0.5 * b, x, depth).szz - target;
    // sigma_zz of a centred strip falls monotonically with |x|.
    let (mut lo, mut hi) = (0.0, x_max);
    if f(lo) < 0.0 || f(hi) > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_at_the_study_point() {
        // n = 0.22, rho_s = 2600, g = 9.81: gamma = 19 894.7 N/m^3.
        let g = unit_weight(0.22, 2600.0, 9.81);
        assert!((g - 0.78 * 2600.0 * 9.81).abs() < 1e-9 && (g - 19_894.68).abs() < 0.01);
        let s = gravity(g, 0.29, 0.83);
        assert!((s.szz - g * 0.29).abs() < 1e-9);
        assert!((s.sxx - 0.83 * s.szz).abs() < 1e-9);
        assert_eq!(s.sxz, 0.0);
    }

    /// Simpson's rule over the strip of the line-load kernel.
    fn integrate_strip(p: f64, x1: f64, x2: f64, x: f64, depth: f64) -> Stress2 {
        let n = 20_000;
        let h = (x2 - x1) / n as f64;
        let mut acc = Stress2::default();
        for k in 0..=n {
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let s = line_load(p, x1 + k as f64 * h, x, depth);
            acc.sxx += w * s.sxx;
            acc.szz += w * s.szz;
            acc.sxz += w * s.sxz;
        }
        Stress2 {
            sxx: acc.sxx * h / 3.0,
            szz: acc.szz * h / 3.0,
            sxz: acc.sxz * h / 3.0,
        }
    }

    #[test]
    fn strip_formula_matches_the_integrated_line_load() {
        let (p, x1, x2) = (44_400.0, -0.0225, 0.0225);
        for &x in &[-0.2, -0.05, -0.0225, -0.01, 0.0, 0.013, 0.0225, 0.04, 0.3] {
            for &z in &[0.005, 0.02, 0.1, 0.29, 0.6] {
                let a = strip_load(p, x1, x2, x, z);
                let b = integrate_strip(p, x1, x2, x, z);
                let tol = 1e-6 * p;
                assert!(
                    (a.szz - b.szz).abs() < tol,
                    "szz at ({x}, {z}): {a:?} vs {b:?}"
                );
                assert!(
                    (a.sxx - b.sxx).abs() < tol,
                    "sxx at ({x}, {z}): {a:?} vs {b:?}"
                );
                assert!(
                    (a.sxz - b.sxz).abs() < tol,
                    "sxz at ({x}, {z}): {a:?} vs {b:?}"
                );
            }
        }
        // Right of the strip the soil is pushed outwards and down: negative shear, z up.
        assert!(strip_load(p, x1, x2, 0.05, 0.05).sxz < 0.0);
        // Symmetric: no shear on the axis.
        assert!(strip_load(p, x1, x2, 0.0, 0.1).sxz.abs() < 1e-9);
    }

    #[test]
    fn principal_direction_maximises_the_normal_stress() {
        let s = Stress2 {
            sxx: 3.0,
            szz: 7.0,
            sxz: -2.0,
        };
        let pr = s.principal();
        let normal = |psi: f64| {
            let (nx, nz) = (-psi.sin(), psi.cos());
            s.sxx * nx * nx + 2.0 * s.sxz * nx * nz + s.szz * nz * nz
        };
        // Directions n and -n are one: search psi in [-90, 90).
        let best = (0..18_000)
            .map(|k| (k as f64 / 100.0 - 90.0).to_radians())
            .max_by(|a, b| normal(*a).total_cmp(&normal(*b)))
            .unwrap();
        assert!((best.to_degrees() - pr.rotation_deg).abs() < 0.02, "{pr:?}");
        assert!((normal(best) - pr.s1).abs() < 1e-6);
        assert!((pr.s1 + pr.s3 - 10.0).abs() < 1e-12);
        // Isotropic gravity state with K0 < 1: vertical major direction, s = (1-K0)/(1+K0).
        let g = gravity(20_000.0, 0.3, 0.95).principal();
        assert!(g.rotation_deg.abs() < 1e-12);
        assert!((g.shear_ratio - 0.05 / 1.95).abs() < 1e-12);
    }

    #[test]
    fn offsets_reproduce_the_requested_ratio() {
        let (gamma, p, b, z) = (0.85 * 2600.0 * 9.81, 44_400.0, 0.045, 0.1);
        for ratio in [2.15, 0.65] {
            let x = offset_for_ratio(ratio, gamma, p, b, z, 0.5).unwrap();
            let s = strip_load(p, -0.5 * b, 0.5 * b, x, z);
            assert!((s.szz / (gamma * z) - ratio).abs() < 1e-9);
        }
        assert!(offset_for_ratio(100.0, gamma, p, b, z, 0.5).is_none());
    }
}

#[cfg(test)]
mod surface_tests {
    use super::*;

    /// At depth 0 the strip's stress is its limit from below: p inside, 0 outside, p / 2 at
    /// an edge (where 1 um down already gives it to 1e-4).
    #[test]
    fn the_surface_is_the_limit_from_below() {
        let p = 1000.0;
        let at = |x: f64, z: f64| strip_load(p, -0.02, 0.02, x, z);
        assert_eq!(at(0.0, 0.0).szz, p);
        assert_eq!(at(0.0, 0.0).sxx, p);
        assert_eq!(at(0.05, 0.0).szz, 0.0);
        let edge = at(0.02, 0.0);
        assert!((edge.szz - 0.5 * p).abs() < 1e-9, "{edge:?}");
        assert!((edge.sxx - 0.5 * p).abs() < 1e-9, "{edge:?}");
        let below = at(0.02, 1e-6);
        assert!((below.szz - edge.szz).abs() < 0.1, "{below:?}");
    }
}
