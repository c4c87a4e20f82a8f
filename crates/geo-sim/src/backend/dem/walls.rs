//! The box's walls and floor and the footing, as seen by one disk.

use geo_core::{Boundary, Domain, Footing};

use super::*;

/// True when a disk (centre `x`, radius `r`, m) cannot touch the floor, a wall or the
/// footing: a cheap box test before `boundary_forces`.
#[inline]
pub(super) fn clear(
    domain: &Domain,
    footing: Option<(Footing, f64, f64)>,
    x: [f64; 2],
    r: f64,
) -> bool {
    let box_clear = x[1] > r && x[0] - r > domain.left() && x[0] + r < domain.right();
    box_clear
        && footing.is_none_or(|(g, _, _)| {
            x[0] + r < g.x - g.half_width
                || x[0] - r > g.x + g.half_width
                || x[1] + r < g.bottom
                || x[1] - r > g.bottom + g.height
        })
}

/// The walls' and the footing's force (N/m) and torque on one disk, updating its contact
/// states; the third value is the z force of the footing on the disk (N/m).
#[inline]
pub(super) fn boundary_forces(
    law: &Law,
    domain: &Domain,
    footing: Option<(Footing, f64, f64)>,
    walls: &mut [WallState; 4],
    touching: &mut u8,
    (x, v, omega, r, m): ([f64; 2], [f64; 2], f64, f64, f64),
    dt: f64,
) -> ([f64; 2], f64, f64) {
    let mut fsum = [0.0; 2];
    let mut tsum = 0.0;
    let mut on_footing = 0.0;
    for (k, b) in BOUNDARIES.iter().enumerate() {
        let (towards, mu, vb) = match b {
            Boundary::Footing => match footing {
                Some((g, mu, vz)) => (g.towards(x, r), mu, vz),
                None => continue,
            },
            Boundary::Floor => (domain.towards(*b, x), law.mu_floor, 0.0),
            _ => (domain.towards(*b, x), law.mu_wall, 0.0),
        };
        let overlap = towards.map_or(f64::NEG_INFINITY, |(_, gap)| r - gap);
        let bit = 1u8 << k;
        let Some((nrm, _)) = towards.filter(|_| overlap > 0.0) else {
            // Apart: a contact no more. The state is touched only when it was one: most
            // disks never meet a wall, and reading or rewriting four states per disk per
            // step is memory traffic (the `touching` bits say which are live).
            if *touching & bit != 0 {
                walls[k] = WallState::default();
                *touching &= !bit;
            }
            continue;
        };
        *touching |= bit;
        let w = &mut walls[k];
        // The boundary is a partner of infinite mass moving at its own velocity.
        let vrel = [-v[0], vb - v[1]];
        w.overlap = overlap;
        let cn = 2.0 * law.zeta * (m * law.kn).sqrt();
        let c = evaluate(law, mu, nrm, overlap, vrel, omega * r, cn, &mut w.us, dt);
        w.fn_ = c.fn_;
        w.ft = c.ft;
        fsum[0] += c.f[0];
        fsum[1] += c.f[1];
        tsum += r * c.ft;
        if *b == Boundary::Footing {
            on_footing = c.f[1];
        }
    }
    (fsum, tsum, on_footing)
}
