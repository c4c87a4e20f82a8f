//! Continuum solutions the samples are compared with.

/// Gravity, eqs. 3-5 of paper.md: sigma_zz = gamma z, sigma_xx = K0 sigma_zz, sigma_xz = 0,
/// with z the depth below the free surface (m), gamma the unit weight (N/m^3) and K0 the
/// at-rest coefficient. Returns (sigma_xx, sigma_zz, sigma_xz) in Pa, compression positive.
pub fn gravity(gamma: f64, depth: f64, k0: f64) -> (f64, f64, f64) {
    let szz = gamma * depth;
    (k0 * szz, szz, 0.0)
}

/// Unit weight of the packing, gamma = (1 - n) rho_s g (below eq. 3), N/m^3.
pub fn unit_weight(porosity: f64, density: f64, g: f64) -> f64 {
    (1.0 - porosity) * density * g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_at_the_study_point() {
        // n = 0.22, rho_s = 2600, g = 9.81: gamma = 19 894.7 N/m^3; at 0.29 m depth
        // sigma_zz = 5.77 kPa, and sigma_zz V^c with V^c = 2.5e-5 m^2 is 0.144 J/m.
        let g = unit_weight(0.22, 2600.0, 9.81);
        assert!((g - 0.78 * 2600.0 * 9.81).abs() < 1e-9 && (g - 19_894.68).abs() < 0.01);
        let (sxx, szz, sxz) = gravity(g, 0.29, 0.83);
        assert!((szz - g * 0.29).abs() < 1e-9);
        assert!((sxx - 0.83 * szz).abs() < 1e-9);
        assert_eq!(sxz, 0.0);
    }
}
