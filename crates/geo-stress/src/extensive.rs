//! Per-particle extensive stress, eq. 1 of the study.
//!
//! `S^m_ij = sum_c x_i F_j` over the contacts c of particle m, with x the point of
//! application of the force relative to the particle centre (the branch vector b) and F the
//! force on m. In the compression-positive convention of `docs/conventions.md`,
//! `S_ij = - sum_c b_i F_j` (J/m per unit thickness). `S_xz` (b_x F_z) and `S_zx` (b_z F_x)
//! are kept apart: for a particle in moment equilibrium they are equal, so their difference
//! measures the moment imbalance. Verified by the diametral-compression test below.

use geo_core::{Partner, Snapshot};

/// Extensive stress of one particle, J/m, compression positive.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExtensiveStress {
    pub sxx: f64,
    pub szz: f64,
    pub sxz: f64,
    pub szx: f64,
}

impl ExtensiveStress {
    fn add(&mut self, b: [f64; 2], f: [f64; 2]) {
        self.sxx -= b[0] * f[0];
        self.sxz -= b[0] * f[1];
        self.szx -= b[1] * f[0];
        self.szz -= b[1] * f[1];
    }
}

/// The extensive stress of every disk, indexed like `snapshot.disks`.
pub fn particle_stresses(snapshot: &Snapshot) -> Vec<ExtensiveStress> {
    let mut s = vec![ExtensiveStress::default(); snapshot.disks.len()];
    for c in &snapshot.contacts {
        let f = c.force_on_i();
        let i = c.i as usize;
        if let Some(d) = snapshot.disks.get(i) {
            s[i].add([c.px - d.x, c.pz - d.z], f);
        }
        if let Partner::Disk(j) = c.j
            && let Some(d) = snapshot.disks.get(j as usize)
        {
            s[j as usize].add([c.px - d.x, c.pz - d.z], [-f[0], -f[1]]);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use geo_core::{Boundary, Contact, Disk, Domain, SnapshotMeta};

    fn disk(id: u32, x: f64, z: f64, r: f64) -> Disk {
        Disk {
            id,
            x,
            z,
            radius: r,
            mass: 1.0,
            vx: 0.0,
            vz: 0.0,
            omega: 0.0,
        }
    }

    fn snap(disks: Vec<Disk>, contacts: Vec<Contact>) -> Snapshot {
        Snapshot {
            disks,
            contacts,
            domain: Domain { width: 1.0 },
            footing: None,
            gravity: 0.0,
            meta: SnapshotMeta {
                backend: "test".into(),
                seed: 0,
                steps: 0,
                sim_time: 0.0,
            },
        }
    }

    #[test]
    fn diametral_compression() {
        // A disk of radius r squeezed by P at its top and bottom: S_zz = 2 r P, the rest 0.
        let (r, p) = (0.5, 3.0);
        let top = Contact {
            i: 0,
            j: Partner::Boundary(Boundary::Footing),
            px: 0.0,
            pz: r,
            nx: 0.0,
            nz: 1.0,
            fn_: p,
            ft: 0.0,
            overlap: 0.0,
        };
        let bottom = Contact {
            pz: -r,
            nz: -1.0,
            j: Partner::Boundary(Boundary::Floor),
            ..top
        };
        let s = particle_stresses(&snap(vec![disk(0, 0.0, 0.0, r)], vec![top, bottom]));
        assert!((s[0].szz - 2.0 * r * p).abs() < 1e-12);
        assert_eq!((s[0].sxx, s[0].sxz, s[0].szx), (0.0, 0.0, 0.0));
    }

    #[test]
    fn disk_pair_contact_loads_both_disks_alike() {
        // Two disks side by side pressed together: each gets S_xx = r fn.
        let c = Contact {
            i: 0,
            j: Partner::Disk(1),
            px: 0.0,
            pz: 0.0,
            nx: 1.0,
            nz: 0.0,
            fn_: 2.0,
            ft: 0.0,
            overlap: 0.0,
        };
        let s = particle_stresses(&snap(
            vec![disk(0, -0.5, 0.0, 0.5), disk(1, 0.5, 0.0, 0.5)],
            vec![c],
        ));
        assert!((s[0].sxx - 1.0).abs() < 1e-12 && (s[1].sxx - 1.0).abs() < 1e-12);
    }
}
