/// One disk of the packing, per unit thickness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    /// Index of the disk in the packing, 0..N.
    pub id: u32,
    /// Centre, m (x from the box centre, z above the floor).
    pub x: f64,
    pub z: f64,
    /// Radius, m.
    pub radius: f64,
    /// Mass per unit thickness, kg/m (area times the solid density).
    pub mass: f64,
    /// Velocity, m/s.
    pub vx: f64,
    pub vz: f64,
    /// Angular velocity, rad/s, counter-clockwise in the x-z plane seen with y out of it.
    pub omega: f64,
}

impl Disk {
    /// Solid area, m^2 (per unit thickness).
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius
    }

    /// Translational plus rotational kinetic energy, J/m (a uniform disk: I = m r^2 / 2).
    pub fn kinetic_energy(&self) -> f64 {
        let inertia = 0.5 * self.mass * self.radius * self.radius;
        0.5 * self.mass * (self.vx * self.vx + self.vz * self.vz)
            + 0.5 * inertia * self.omega * self.omega
    }
}
