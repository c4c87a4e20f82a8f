use crate::{Boundary, Contact, Disk, Footing, Partner};

/// The box: floor at z = 0, walls at x = -width/2 and x = +width/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    /// Inner width L, m.
    pub width: f64,
}

impl Domain {
    pub fn left(&self) -> f64 {
        -0.5 * self.width
    }
    pub fn right(&self) -> f64 {
        0.5 * self.width
    }

    /// The unit normal from a disk centre `c` towards the box boundary `b`, and the distance
    /// from `c` to it (the overlap of a disk of radius r is r - distance; the contact point
    /// is c + distance n). None for the footing, which is not a wall of the box.
    pub fn towards(&self, b: Boundary, c: [f64; 2]) -> Option<([f64; 2], f64)> {
        match b {
            Boundary::Floor => Some(([0.0, -1.0], c[1])),
            Boundary::LeftWall => Some(([-1.0, 0.0], c[0] - self.left())),
            Boundary::RightWall => Some(([1.0, 0.0], self.right() - c[0])),
            Boundary::Footing => None,
        }
    }
}

/// Where a snapshot came from.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotMeta {
    /// `rapier` or `dem`: the `backend` column.
    pub backend: String,
    pub seed: u64,
    /// Steps taken and simulated time, s.
    pub steps: u64,
    pub sim_time: f64,
}

/// The state of a packing at one instant: what a backend hands to everything downstream.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub disks: Vec<Disk>,
    pub contacts: Vec<Contact>,
    pub domain: Domain,
    /// The strip footing, in the footing scene (its contacts have j = -4).
    pub footing: Option<Footing>,
    /// Gravitational acceleration, m/s^2, acting along -z.
    pub gravity: f64,
    pub meta: SnapshotMeta,
}

impl Snapshot {
    /// Total weight of the disks, N/m.
    pub fn weight(&self) -> f64 {
        self.disks.iter().map(|d| d.mass).sum::<f64>() * self.gravity
    }

    /// Vertical force the floor exerts on the packing, N/m (the sum over floor contacts of
    /// the z component of the force on the disk).
    pub fn floor_reaction(&self) -> f64 {
        self.contacts
            .iter()
            .filter(|c| c.j == Partner::Boundary(Boundary::Floor))
            .map(|c| c.force_on_i()[1])
            .sum()
    }

    /// Vertical force the packing exerts on the footing, N/m (upward positive: the soil's
    /// reaction, minus the sum of the z force on the disks at footing contacts).
    pub fn footing_reaction(&self) -> f64 {
        -self
            .contacts
            .iter()
            .filter(|c| c.j == Partner::Boundary(Boundary::Footing))
            .map(|c| c.force_on_i()[1])
            .sum::<f64>()
    }

    /// Resultant force on every disk (contacts plus weight), N/m, indexed by disk position in
    /// `disks` (ids are 0..N in order).
    pub fn resultant_forces(&self) -> Vec<[f64; 2]> {
        let mut f: Vec<[f64; 2]> = self
            .disks
            .iter()
            .map(|d| [0.0, -d.mass * self.gravity])
            .collect();
        for c in &self.contacts {
            let fi = c.force_on_i();
            let i = c.i as usize;
            f[i][0] += fi[0];
            f[i][1] += fi[1];
            if let Partner::Disk(j) = c.j {
                let j = j as usize;
                f[j][0] -= fi[0];
                f[j][1] -= fi[1];
            }
        }
        f
    }

    /// YADE's unbalanced force ratio: the mean magnitude of the resultant force on a disk over
    /// the mean contact force magnitude (`utils.unbalancedForce`). Infinite when no contact
    /// carries force (a packing in free fall is not balanced).
    pub fn unbalanced_force_ratio(&self) -> f64 {
        let mean_contact = if self.contacts.is_empty() {
            0.0
        } else {
            self.contacts
                .iter()
                .map(Contact::force_magnitude)
                .sum::<f64>()
                / self.contacts.len() as f64
        };
        if mean_contact <= 0.0 {
            return f64::INFINITY;
        }
        let res = self.resultant_forces();
        let mean_res = res.iter().map(|f| f[0].hypot(f[1])).sum::<f64>() / res.len().max(1) as f64;
        mean_res / mean_contact
    }

    /// Mean kinetic energy per disk, J/m.
    pub fn mean_kinetic_energy(&self) -> f64 {
        if self.disks.is_empty() {
            return 0.0;
        }
        self.disks.iter().map(Disk::kinetic_energy).sum::<f64>() / self.disks.len() as f64
    }

    /// Whether every number in the snapshot is finite: a NaN or an infinity anywhere means
    /// the integration blew up.
    pub fn is_finite(&self) -> bool {
        self.disks
            .iter()
            .all(|d| d.x.is_finite() && d.z.is_finite() && d.vx.is_finite() && d.vz.is_finite())
            && self
                .contacts
                .iter()
                .all(|c| c.fn_.is_finite() && c.ft.is_finite())
    }
}
