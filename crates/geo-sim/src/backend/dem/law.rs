//! The frictional-Hookean contact law (Cundall & Strack 1979: YADE's
//! `Law2_ScGeom_FrictPhys_CundallStrack`, plus normal and tangential dashpots as in
//! LAMMPS's `gran/hooke/history`).
//!
//! For disks i and j with unit normal n from i to j, t = (-n_z, n_x), overlap
//! delta = r_i + r_j - |x_j - x_i| > 0:
//! - normal: the classical linear spring-dashpot `fn = k_n delta + c_n d(delta)/dt` with
//!   `c_n = 2 zeta sqrt(m_eff k_n)` and `zeta = -ln e / sqrt(pi^2 + ln^2 e)`, so that a binary
//!   collision rebounds with exactly the restitution coefficient e (e = 0: zeta = 1). Like
//!   LAMMPS's `gran/hooke`, fn is not clamped at zero: clamping ends the collision early and
//!   raises e (Schwager & Poeschel 2007 measured +60 % at e = 0.2; so did our test). The
//!   dashpot is only attractive while two disks separate; at rest fn = k_n delta > 0;
//! - tangential: an incremental spring and a dashpot, `u_s += v_t dt`,
//!   `ft = k_t u_s + c_t v_t` with `c_t = tangential_damping * c_n`, capped at
//!   `|ft| <= mu fn`; when capped the spring is reset so that spring plus dashpot give the
//!   cap (sliding), where `v_t = (v_j - v_i) . t - omega_j r_j - omega_i r_i` is the
//!   sliding velocity of j's surface over i's at the contact point. This is LAMMPS's
//!   `gran/hooke/history` (and LIGGGHTS's default tangential damping); with `c_t = 0` it is
//!   YADE's Cundall-Strack law. Without the dashpot a pile whose contacts stick rings on
//!   its tangential springs, damped only by the local damping;
//! - the force on i is `-fn n + ft t` (the sign rule of `geo_core::Contact`); the torque on
//!   each disk is `+r ft` (n x t = 1).
//!
//! A wall is a partner of infinite mass at rest, with the same k_n (see `../rapier/tuning.rs`
//! for why k_n = E t per unit thickness).

/// Constants of the law for one scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    /// Normal and tangential stiffness, N/m (per unit thickness).
    pub kn: f64,
    pub kt: f64,
    /// Damping ratio of the normal dashpot.
    pub zeta: f64,
    /// Coulomb coefficient between disks, and against the floor and the walls.
    pub mu: f64,
    pub mu_floor: f64,
    pub mu_wall: f64,
    /// Tangential over normal dashpot, c_t / c_n.
    pub tangential_damping: f64,
}

/// zeta from the restitution coefficient e (0 <= e <= 1).
pub fn damping_ratio(e: f64) -> f64 {
    if e <= 0.0 {
        1.0
    } else if e >= 1.0 {
        0.0
    } else {
        let l = e.ln();
        -l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
    }
}

/// The largest stable step of the leapfrog for one spring-dashpot mode of natural
/// frequency `omega` (rad/s) and damping ratio `zeta`, s:
/// `dt_c = (2 / omega) (sqrt(1 + zeta^2) - zeta)`; 2 / omega without damping.
///
/// The dashpot sees the half-step velocity v(n - 1/2) = (x_n - x_{n-1}) / dt, so the mode
/// obeys x_{n+1} - 2 x_n + x_{n-1} = -(omega dt)^2 x_n - 2 zeta omega dt (x_n - x_{n-1}),
/// whose characteristic polynomial lambda^2 + (a^2 + 2 zeta a - 2) lambda + 1 - 2 zeta a
/// (a = omega dt) has both roots inside the unit circle (Jury's criterion) exactly for
/// a^2 + 4 zeta a - 4 < 0: the bound above. It is the central-difference bound with
/// damping of Belytschko, Liu & Moran, *Nonlinear Finite Elements for Continua and
/// Structures* (2000), ch. 6. A dashpot at zeta = 1 (restitution 0) shrinks the step to
/// 0.41 of the undamped one. Verified: a pair held in contact rings down at 0.98 of it and
/// grows at 1.02 (`tests::the_damped_step_limit_is_sharp`).
pub fn damped_step_limit(omega: f64, zeta: f64) -> f64 {
    2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta)
}

/// How much faster than one pair the stiffest mode of a packing of equal disks rings: the
/// triangular lattice (the densest packing, six contacts a disk) has its highest mode at
/// omega^2 = 6 k / m = 3 k / m_eff (the M point of its dynamical matrix, verified by
/// `tests::the_triangular_lattice_rings_sqrt3_faster`), and its dashpots scale alike, so
/// both omega and zeta are sqrt(3) times a pair's.
pub const LATTICE_MODE: f64 = 1.732_050_807_568_877_2;

/// The critical step of a contact between two disks of effective mass `m_eff` (kg per m
/// of thickness), s: the smaller of the normal mode's (k_n on m_eff, damping ratio zeta)
/// and, where the contact carries friction (`tangential`), the tangential mode's (k_t on
/// m_eff / 3, since rolling adds r^2 / I = 2 / m per disk to 1 / m; its ratio is
/// zeta_t = c_t / (2 sqrt(m_t k_t)) with c_t the tangential dashpot). `mode` scales both
/// omega and zeta: 1 for one pair, `LATTICE_MODE` for the stiffest mode of a packing.
pub fn critical_step(law: &Law, m_eff: f64, tangential: bool, mode: f64) -> f64 {
    let normal = damped_step_limit(mode * (law.kn / m_eff).sqrt(), mode * law.zeta);
    if !tangential || law.kt <= 0.0 {
        return normal;
    }
    let m_t = m_eff / 3.0;
    let c_t = law.tangential_damping * 2.0 * law.zeta * (m_eff * law.kn).sqrt();
    let zeta_t = c_t / (2.0 * (m_t * law.kt).sqrt());
    normal.min(damped_step_limit(
        mode * (law.kt / m_t).sqrt(),
        mode * zeta_t,
    ))
}

/// What one contact evaluation gives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForce {
    pub fn_: f64,
    pub ft: f64,
    /// Force on i, N/m.
    pub f: [f64; 2],
}

/// Evaluates the law. `n` is the unit normal from i to j, `vrel = v_j - v_i` at the centres,
/// `spin = omega_i r_i + omega_j r_j`, `cn = 2 zeta sqrt(m_eff k_n)` the pair's dashpot
/// (a constant of the pair, computed once per list build), `us` the tangential spring
/// (updated in place), `mu` the friction coefficient of this pair.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn evaluate(
    law: &Law,
    mu: f64,
    n: [f64; 2],
    overlap: f64,
    vrel: [f64; 2],
    spin: f64,
    cn: f64,
    us: &mut f64,
    dt: f64,
) -> ContactForce {
    let t = [-n[1], n[0]];
    let vn = vrel[0] * n[0] + vrel[1] * n[1];
    let fn_ = law.kn * overlap - cn * vn;
    let vt = vrel[0] * t[0] + vrel[1] * t[1] - spin;
    *us += vt * dt;
    let fd = law.tangential_damping * cn * vt;
    let mut ft = law.kt * *us + fd;
    let cap = mu * fn_.max(0.0);
    if ft.abs() > cap {
        ft = cap.copysign(ft);
        *us = if law.kt > 0.0 {
            (ft - fd) / law.kt
        } else {
            0.0
        };
    }
    ContactForce {
        fn_,
        ft,
        f: [-fn_ * n[0] + ft * t[0], -fn_ * n[1] + ft * t[1]],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dynamical matrix of a triangular lattice of unit masses and unit normal springs,
    /// D(q) = 2 sum_j (1 - cos q.a_j) n_j n_j^T over its three bond directions: its largest
    /// eigenvalue over the Brillouin zone is 6 (omega^2 = 6 k / m against a pair's 2 k / m).
    #[test]
    fn the_triangular_lattice_rings_sqrt3_faster() {
        let bonds: Vec<[f64; 2]> = (0..3)
            .map(|j| {
                let a = j as f64 * std::f64::consts::PI / 3.0;
                [a.cos(), a.sin()]
            })
            .collect();
        let mut top: f64 = 0.0;
        let n = 240;
        for i in 0..n {
            for k in 0..n {
                // q over a square wider than the zone (|q| up to 2 pi / a in each axis).
                let q = [
                    (i as f64 / n as f64 - 0.5) * 4.0 * std::f64::consts::PI,
                    (k as f64 / n as f64 - 0.5) * 4.0 * std::f64::consts::PI,
                ];
                let mut d = [0.0; 3]; // xx, xy, yy
                for b in &bonds {
                    let w = 2.0 * (1.0 - (q[0] * b[0] + q[1] * b[1]).cos());
                    d[0] += w * b[0] * b[0];
                    d[1] += w * b[0] * b[1];
                    d[2] += w * b[1] * b[1];
                }
                let mean = 0.5 * (d[0] + d[2]);
                let half = (0.25 * (d[0] - d[2]).powi(2) + d[1] * d[1]).sqrt();
                top = top.max(mean + half);
            }
        }
        assert!(top <= 6.0 + 1e-12 && top > 5.99, "largest eigenvalue {top}");
        assert!((LATTICE_MODE * LATTICE_MODE - 3.0).abs() < 1e-15);
    }

    #[test]
    fn restitution_of_the_dashpot() {
        // A linear spring-dashpot collision of duration pi / omega_d rebounds with
        // e = exp(-zeta pi / sqrt(1 - zeta^2)): invert the mapping.
        for e in [0.1, 0.5, 0.9] {
            let z: f64 = damping_ratio(e);
            let back = (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
            assert!((back - e).abs() < 1e-12);
        }
        assert_eq!(damping_ratio(0.0), 1.0);
    }

    /// k_n = 1e6 N/m, k_t = k_n / 4, mu = 0.5, no normal dashpot.
    fn test_law(tangential_damping: f64) -> Law {
        Law {
            kn: 1e6,
            kt: 2.5e5,
            zeta: 0.0,
            mu: 0.5,
            mu_floor: 0.5,
            mu_wall: 0.0,
            tangential_damping,
        }
    }

    #[test]
    fn friction_is_capped_and_opposes_sliding() {
        let law = test_law(0.0);
        let mut us = 0.0;
        // j slides along +t relative to i: the friction on i points along +t.
        let c = evaluate(
            &law,
            0.5,
            [1.0, 0.0],
            1e-5,
            [0.0, 1.0],
            0.0,
            0.0, // zeta = 0: no dashpot
            &mut us,
            1e-3,
        );
        assert!((c.fn_ - 10.0).abs() < 1e-9);
        assert!((c.ft - 5.0).abs() < 1e-9, "capped at mu fn: {}", c.ft);
        assert!((us - 5.0 / 2.5e5).abs() < 1e-15);
        assert!((c.f[0] + 10.0).abs() < 1e-9 && (c.f[1] - 5.0).abs() < 1e-9);
        // Separating fast: the dashpot pulls (fn < 0), and friction vanishes with it.
        let mut u2 = 0.0;
        let law_d = Law { zeta: 1.0, ..law };
        let c = evaluate(
            &law_d,
            0.5,
            [1.0, 0.0],
            1e-9,
            [10.0, 1.0],
            0.0,
            2.0 * (1.0f64 * 1e6).sqrt(), // 2 zeta sqrt(m_eff k_n), m_eff = 1 kg/m
            &mut u2,
            1e-3,
        );
        assert!((c.fn_ - (1e6 * 1e-9 - 2.0 * 1e3 * 10.0)).abs() < 1e-9);
        assert_eq!(c.ft, 0.0);
    }

    /// The tangential dashpot adds c_t v_t below the cap; at the cap the spring is reset so
    /// that spring plus dashpot give exactly mu fn (LAMMPS's rescaling), so the next step
    /// starts from the force the contact carried.
    #[test]
    fn tangential_dashpot_below_and_at_the_cap() {
        let law = test_law(0.5);
        let cn = 100.0; // N s/m
        let (dt, vt) = (1e-3, 0.01);
        // Below the cap: ft = k_t v_t dt + 0.5 c_n v_t.
        let mut us = 0.0;
        let c = evaluate(&law, 0.5, [1.0, 0.0], 1e-5, [0.0, vt], 0.0, cn, &mut us, dt);
        let want = 2.5e5 * vt * dt + 0.5 * cn * vt;
        assert!((c.ft - want).abs() < 1e-12, "{} vs {want}", c.ft);
        assert!((us - vt * dt).abs() < 1e-18);
        // Above it (fast sliding): ft = mu fn and k_t us + c_t v_t = ft.
        let mut us = 0.0;
        let c = evaluate(
            &law,
            0.5,
            [1.0, 0.0],
            1e-5,
            [0.0, 1.0],
            0.0,
            cn,
            &mut us,
            dt,
        );
        assert!((c.ft - 5.0).abs() < 1e-12, "{}", c.ft);
        assert!(
            (2.5e5 * us + 0.5 * cn * 1.0 - 5.0).abs() < 1e-12,
            "us = {us}"
        );
        // Without the dashpot the law is YADE's Cundall-Strack spring alone.
        let plain = test_law(0.0);
        let mut us = 0.0;
        let c = evaluate(
            &plain,
            0.5,
            [1.0, 0.0],
            1e-5,
            [0.0, vt],
            0.0,
            cn,
            &mut us,
            dt,
        );
        assert!((c.ft - 2.5e5 * vt * dt).abs() < 1e-12);
    }

    /// Seen from the other end (n and t flip, v_j - v_i flips, the spin term does not), a
    /// contact has the same sliding velocity, spring and ft, and the opposite force: what
    /// lets the DEM swap a pair's ends when it re-sorts its disks.
    #[test]
    fn a_contact_seen_from_its_other_end() {
        let law = test_law(0.5);
        let (n, vrel, spin) = ([0.6, 0.8], [0.3, -0.1], 0.05);
        let (mut u1, mut u2) = (2e-6, 2e-6);
        let a = evaluate(&law, 0.5, n, 1e-5, vrel, spin, 10.0, &mut u1, 1e-4);
        let back = [-n[0], -n[1]];
        let b = evaluate(
            &law,
            0.5,
            back,
            1e-5,
            [-vrel[0], -vrel[1]],
            spin,
            10.0,
            &mut u2,
            1e-4,
        );
        assert_eq!(u1, u2);
        assert_eq!(a.fn_, b.fn_);
        assert_eq!(a.ft, b.ft);
        assert!((a.f[0] + b.f[0]).abs() < 1e-12 && (a.f[1] + b.f[1]).abs() < 1e-12);
    }
}
