/// The fixed boundaries of a scene, with the codes the `contacts.parquet` column `j` uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Boundary {
    /// The floor, z = 0. Code -1.
    Floor,
    /// The left wall, x = -L/2. Code -2.
    LeftWall,
    /// The right wall, x = +L/2. Code -3.
    RightWall,
    /// The rigid strip footing. Code -4.
    Footing,
}

impl Boundary {
    /// The code of `docs/conventions.md` (`j < 0`).
    pub fn code(self) -> i64 {
        match self {
            Boundary::Floor => -1,
            Boundary::LeftWall => -2,
            Boundary::RightWall => -3,
            Boundary::Footing => -4,
        }
    }

    pub fn from_code(code: i64) -> Option<Self> {
        match code {
            -1 => Some(Boundary::Floor),
            -2 => Some(Boundary::LeftWall),
            -3 => Some(Boundary::RightWall),
            -4 => Some(Boundary::Footing),
            _ => None,
        }
    }
}

/// What disk `i` of a [`Contact`] touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Partner {
    Disk(u32),
    Boundary(Boundary),
}

impl Partner {
    /// The `j` column: the disk id, or the negative boundary code.
    pub fn code(self) -> i64 {
        match self {
            Partner::Disk(id) => i64::from(id),
            Partner::Boundary(b) => b.code(),
        }
    }

    pub fn from_code(code: i64) -> Option<Self> {
        if code >= 0 {
            u32::try_from(code).ok().map(Partner::Disk)
        } else {
            Boundary::from_code(code).map(Partner::Boundary)
        }
    }
}

/// One contact as seen from disk `i`.
///
/// Sign rule of `docs/conventions.md`: `n` is the unit normal from `i` towards its partner,
/// `t = (-nz, nx)`, and the force exerted on `i` by the partner is
/// `F_on_i = -fn n + ft t`, so `fn >= 0` when the contact is compressive.
/// A disk-disk contact is stored once, with `i < j`; the partner feels `-F_on_i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub i: u32,
    pub j: Partner,
    /// Contact point, m.
    pub px: f64,
    pub pz: f64,
    /// Unit normal from `i` towards `j`.
    pub nx: f64,
    pub nz: f64,
    /// Normal force, N/m (per unit thickness), compression positive.
    pub fn_: f64,
    /// Tangential force along `t = (-nz, nx)`, N/m.
    pub ft: f64,
    /// Geometric overlap (positive when the surfaces interpenetrate), m.
    pub overlap: f64,
}

impl Contact {
    /// The force exerted on disk `i` by its partner, N/m: `-fn n + ft t`.
    pub fn force_on_i(&self) -> [f64; 2] {
        let (tx, tz) = (-self.nz, self.nx);
        [
            -self.fn_ * self.nx + self.ft * tx,
            -self.fn_ * self.nz + self.ft * tz,
        ]
    }

    /// Magnitude of the contact force, N/m.
    pub fn force_magnitude(&self) -> f64 {
        self.fn_.hypot(self.ft)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip() {
        for p in [
            Partner::Disk(0),
            Partner::Disk(4999),
            Partner::Boundary(Boundary::Floor),
            Partner::Boundary(Boundary::LeftWall),
            Partner::Boundary(Boundary::RightWall),
            Partner::Boundary(Boundary::Footing),
        ] {
            assert_eq!(Partner::from_code(p.code()), Some(p));
        }
        assert_eq!(Partner::from_code(-5), None);
    }

    #[test]
    fn compressive_force_points_into_i() {
        // Disk resting on the floor: n points down, a compressive fn pushes i up.
        let c = Contact {
            i: 0,
            j: Partner::Boundary(Boundary::Floor),
            px: 0.0,
            pz: 0.0,
            nx: 0.0,
            nz: -1.0,
            fn_: 2.0,
            ft: 0.5,
            overlap: 0.0,
        };
        let f = c.force_on_i();
        assert_eq!(f[1], 2.0);
        // t = (-nz, nx) = (1, 0).
        assert_eq!(f[0], 0.5);
    }
}
