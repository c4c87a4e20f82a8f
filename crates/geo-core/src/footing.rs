//! The rigid strip footing of Case 2: a rectangle of width 2a resting on the packing.

/// Geometry of the footing, m. A rectangle `[x - a, x + a] x [bottom, bottom + height]`;
/// its bottom face carries the load, its corners and sides touch what they meet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footing {
    /// Centre of the bottom face, m.
    pub x: f64,
    /// Half width a, m.
    pub half_width: f64,
    /// Height of the bottom face above the floor, m.
    pub bottom: f64,
    /// Height of the rectangle, m (only its sides' reach matters).
    pub height: f64,
}

impl Footing {
    /// The unit normal from a disk centre `c` towards the footing and the signed distance
    /// from `c` to its surface along it (negative inside), as `Domain::towards` gives for a
    /// wall: a disk of radius r overlaps it by r - distance, at the point c + distance n.
    /// None when `c` is farther than `reach` from the rectangle (the cheap common case).
    ///
    /// Outside, the closest point of the rectangle is the clamp of `c` onto it (a corner
    /// gives a radial normal, as for a disk of zero radius); inside, the nearest face wins.
    pub fn towards(&self, c: [f64; 2], reach: f64) -> Option<([f64; 2], f64)> {
        let (x0, x1) = (self.x - self.half_width, self.x + self.half_width);
        let (z0, z1) = (self.bottom, self.bottom + self.height);
        let q = [c[0].clamp(x0, x1), c[1].clamp(z0, z1)];
        let d = [q[0] - c[0], q[1] - c[1]];
        let d2 = d[0] * d[0] + d[1] * d[1];
        if d2 > 0.0 {
            if d2 > reach * reach {
                return None;
            }
            let dist = d2.sqrt();
            return Some(([d[0] / dist, d[1] / dist], dist));
        }
        // Inside (a disk driven past the surface): the force on the disk, -fn n, must push
        // it out through the nearest face, so n points inwards and the distance is negative.
        let faces = [
            (c[1] - z0, [0.0, 1.0]),  // out through the bottom face
            (z1 - c[1], [0.0, -1.0]), // ... the top face
            (c[0] - x0, [1.0, 0.0]),  // ... the left face
            (x1 - c[0], [-1.0, 0.0]), // ... the right face
        ];
        let (depth, n) = faces
            .iter()
            .copied()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap_or((0.0, [0.0, 1.0]));
        Some((n, -depth))
    }
}

/// One line of the load history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadRecord {
    /// Time since the footing was placed, s.
    pub time: f64,
    /// Height of the footing base above the floor, m.
    pub bottom: f64,
    /// Descent below the first-contact height, m (negative while approaching).
    pub settlement: f64,
    /// Vertical reaction of the soil on the footing, N/m, averaged over the steps since the
    /// previous record.
    pub load: f64,
    /// Footing velocity set by the servo, m/s (negative: down).
    pub velocity: f64,
    /// Disks touching the footing.
    pub contacts: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    const F: Footing = Footing {
        x: 0.0,
        half_width: 0.02,
        bottom: 0.1,
        height: 0.02,
    };

    #[test]
    fn a_disk_below_the_face_sees_it_straight_up() {
        let (n, gap) = F.towards([0.005, 0.096], 0.01).unwrap();
        assert_eq!(n, [0.0, 1.0]);
        assert!((gap - 0.004).abs() < 1e-15);
        assert!(F.towards([0.005, 0.05], 0.01).is_none(), "out of reach");
    }

    #[test]
    fn a_corner_gives_a_radial_normal() {
        let (n, gap) = F.towards([0.023, 0.096], 0.01).unwrap();
        assert!((gap - 0.005).abs() < 1e-12);
        assert!(
            (n[0] + 0.6).abs() < 1e-12 && (n[1] - 0.8).abs() < 1e-12,
            "{n:?}"
        );
    }

    #[test]
    fn a_centre_inside_is_pushed_out_through_the_nearest_face() {
        // 1 mm above the bottom face: -n points down, the contact point c + gap n is on it.
        let (n, gap) = F.towards([0.0, 0.101], 0.01).unwrap();
        assert_eq!(n, [0.0, 1.0]);
        assert!((gap + 0.001).abs() < 1e-12);
        assert!((0.101 + gap * n[1] - F.bottom).abs() < 1e-15);
    }
}
