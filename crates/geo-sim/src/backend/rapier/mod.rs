//! The rapier2d backend (f64 flavour): the fast, approximate end of the speed/accuracy trade.
//!
//! Only what the pour needs is modelled: no sleeping (sleeping bodies keep frozen impulses,
//! docs/backends.md), no CCD, rotations locked when the grains are frictionless (nothing can spin
//! them), floor and walls as fixed boxes rising ten diameters above the initial cloud.
//!
//! **Contact forces** (read from rapier 0.36's solver, `contact_with_coulomb_friction.rs`):
//! the solver pushes body 1 along `dir1 = -n` (n = manifold normal, collider 1 -> 2) with the
//! accumulated normal impulse `lambda >= 0`, and along the tangent `t_s = perp(dir1) =
//! (n_z, -n_x)` with the tangent impulse `tau`; both are totals over the step's substeps,
//! so the force on body 1 is `(-lambda n + tau t_s) / dt` and body 2 feels the opposite.
//! Each contact is then re-expressed from its disk `i` with the geometric normal of the two
//! disks (or the wall), which is what a disk contact's normal is, and with the point and
//! overlap computed from the current positions, not the possibly recycled solver data.
//! The sign of `tau` is tested by a disk pushed sideways on a frictional floor.

pub mod tuning;

use geo_core::{Boundary, Contact, Disk, Domain, Footing, Partner, Snapshot};
use rapier2d_f64::prelude::*;

use self::tuning::RapierTuning;
use super::{Backend, FootingReading};
use crate::config::{Rotations, SimConfig};
use crate::error::SimError;
use crate::generate::DiskInit;

/// Codes stored in a collider's `user_data`: disk id, or a boundary code offset to be
/// non-negative.
const BOUNDARY_OFFSET: u128 = 1 << 64;

fn partner_of(user_data: u128) -> Partner {
    if user_data >= BOUNDARY_OFFSET {
        let code = -((user_data - BOUNDARY_OFFSET) as i64);
        Partner::from_code(code).unwrap_or(Partner::Boundary(Boundary::Floor))
    } else {
        Partner::Disk(user_data as u32)
    }
}

fn boundary_data(b: Boundary) -> u128 {
    BOUNDARY_OFFSET + (-b.code()) as u128
}

pub struct RapierBackend {
    world: PhysicsWorld,
    handles: Vec<RigidBodyHandle>,
    radii: Vec<f64>,
    domain: Domain,
    gravity: f64,
    tuning: RapierTuning,
    steps: u64,
    seed: u64,
    footing: Option<RapierFooting>,
}

/// The footing: a kinematic (velocity-driven) box and the rectangle it stands for.
struct RapierFooting {
    body: RigidBodyHandle,
    collider: ColliderHandle,
    half_width: f64,
    height: f64,
}

impl RapierBackend {
    pub fn new(cfg: &SimConfig, cloud: &[DiskInit], seed: u64) -> Result<Self, SimError> {
        let tuning = RapierTuning::from_scene(cfg);
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, -cfg.gravity.g);
        let ip = &mut world.integration_parameters;
        ip.dt = tuning.dt;
        ip.num_solver_iterations = tuning.iterations as usize;
        ip.contact_softness =
            SpringCoefficients::new(tuning.natural_frequency, tuning.damping_ratio);
        // Twice the effective mass against a fixed body: sqrt(2) lower for the same k_n.
        ip.static_contact_softness = SpringCoefficients::new(
            tuning.natural_frequency / std::f64::consts::SQRT_2,
            tuning.damping_ratio,
        );
        // The grain scale: keeps the prediction distance (and so the pair count) at grain
        // size (0.6-0.8 s per step with length_unit = 1).
        ip.length_unit = cfg.particles.diameter;
        // ...but length_unit also scales the velocity cap: allow any free-fall speed.
        ip.normalized_max_linear_velocity = Real::MAX;
        // The position correction is the Hookean spring itself: a velocity cap (3 length
        // units/s by default, 0.03 m/s here) would turn every overlap deeper than
        // cap / erp_inv_dt (~17 um at the fast preset) into a slow creep, and impacts leave
        // overlaps of 0.1-0.2 D behind (measured on a 300-disk pile).
        ip.normalized_max_corrective_velocity = Real::MAX;
        if let Some(r) = cfg.backend.contact_recycling {
            ip.contact_recycling = r;
        }
        if let Some(f) = cfg.backend.friction_in_bias_pass {
            ip.friction_in_bias_pass = f;
        }
        if let Some(n) = cfg.backend.pgs_iterations {
            ip.num_internal_pgs_iterations = n as usize;
        }
        if let Some(n) = cfg.backend.stabilization_iterations {
            ip.num_internal_stabilization_iterations = n as usize;
        }

        let p = &cfg.particles;
        let mu = p.friction_coefficient() * tuning.friction_scale;
        let half = 0.5 * cfg.domain.width;
        let boundary = tuning.boundary_friction_scale;
        let mu_floor = cfg
            .domain
            .floor_friction_angle
            .map_or(p.friction_coefficient(), f64::tan)
            * boundary;
        let mu_wall = cfg.domain.wall_friction_angle.tan() * boundary;
        // Floor and walls are thick fixed boxes, not half-spaces: a half-space has an infinite
        // bounding box, so every disk would be a broad-phase pair of all three boundaries
        // (15 000 extra narrow-phase pairs per step for 5000 disks). The walls rise above the
        // top of the initial cloud by ten diameters: the box is always tall enough.
        let d = p.diameter;
        let top = cloud.iter().map(|c| c.z + c.radius).fold(0.0, f64::max) + 10.0 * d;
        let thick = 5.0 * d;
        let walls = [
            (
                Boundary::Floor,
                Vector::new(half + thick, thick),
                Vector::new(0.0, -thick),
                mu_floor,
            ),
            (
                Boundary::LeftWall,
                Vector::new(thick, 0.5 * top + thick),
                Vector::new(-half - thick, 0.5 * top - thick),
                mu_wall,
            ),
            (
                Boundary::RightWall,
                Vector::new(thick, 0.5 * top + thick),
                Vector::new(half + thick, 0.5 * top - thick),
                mu_wall,
            ),
        ];
        for (b, half_extents, at, mu_b) in walls {
            let body = RigidBodyBuilder::fixed().translation(at);
            // rapier averages friction coefficients by default; the boundary's own coefficient
            // must win, so its rule picks it: Min when smoother than the disks, else Max.
            let rule = if mu_b <= mu {
                CoefficientCombineRule::Min
            } else {
                CoefficientCombineRule::Max
            };
            let col = ColliderBuilder::cuboid(half_extents.x, half_extents.y)
                .friction(mu_b)
                .friction_combine_rule(rule)
                .restitution(p.restitution)
                .user_data(boundary_data(b));
            world.insert(body, col);
        }
        // Nothing can spin a frictionless disk: its rotation is not modelled.
        let frictionless = mu == 0.0
            && mu_floor == 0.0
            && mu_wall == 0.0
            && cfg.backend.rotations == Rotations::Auto;
        let mut handles = Vec::with_capacity(cloud.len());
        let mut radii = Vec::with_capacity(cloud.len());
        for (id, d) in cloud.iter().enumerate() {
            let mut body = RigidBodyBuilder::dynamic()
                .translation(Vector::new(d.x, d.z))
                .can_sleep(false);
            if frictionless {
                body = body.lock_rotations();
            }
            let col = ColliderBuilder::ball(d.radius)
                .density(p.density)
                .friction(mu)
                .restitution(p.restitution)
                .user_data(id as u128);
            let (h, _) = world.insert(body, col);
            handles.push(h);
            radii.push(d.radius);
        }
        Ok(Self {
            world,
            handles,
            radii,
            domain: Domain {
                width: cfg.domain.width,
            },
            gravity: cfg.gravity.g,
            tuning,
            steps: 0,
            seed,
            footing: None,
        })
    }

    /// A backend of `cfg` with the disks of `c` (in id order), at their velocities. rapier
    /// carries no contact state a run could restore (its solver warm-starts from the
    /// impulses of the step before, which it rebuilds within a few steps): a restored run
    /// is another realisation of the same packing's continuation, not the same bits.
    pub fn restore(cfg: &SimConfig, c: &geo_core::Checkpoint) -> Result<Self, SimError> {
        let mut disks = c.disks.clone();
        disks.sort_by_key(|d| d.id);
        if disks.iter().enumerate().any(|(k, d)| d.id as usize != k) {
            return Err(SimError::Checkpoint(
                "disk ids are not 0..N, each once".into(),
            ));
        }
        let cloud: Vec<DiskInit> = disks.iter().map(DiskInit::from).collect();
        let mut b = Self::new(cfg, &cloud, c.seed)?;
        for (h, d) in b.handles.iter().zip(&disks) {
            let rb = &mut b.world.bodies[*h];
            rb.set_linvel(Vector::new(d.vx, d.vz), true);
            rb.set_angvel(d.omega, true);
        }
        b.steps = c.steps;
        Ok(b)
    }

    pub fn tuning(&self) -> &RapierTuning {
        &self.tuning
    }

    fn footing_geometry(&self) -> Option<Footing> {
        let f = self.footing.as_ref()?;
        let t = self.world.bodies[f.body].translation();
        Some(Footing {
            x: t.x,
            half_width: f.half_width,
            bottom: t.y - 0.5 * f.height,
            height: f.height,
        })
    }

    fn disk(&self, id: usize) -> Disk {
        let rb = &self.world.bodies[self.handles[id]];
        let t = rb.translation();
        let v = rb.linvel();
        Disk {
            id: id as u32,
            x: t.x,
            z: t.y,
            radius: self.radii[id],
            mass: rb.mass(),
            vx: v.x,
            vz: v.y,
            omega: rb.angvel(),
        }
    }

    /// Every force-carrying or touching contact, one per pair.
    fn contacts(&self, disks: &[Disk]) -> Vec<Contact> {
        let inv_dt = 1.0 / self.tuning.dt;
        let footing = self.footing_geometry();
        let mut out = Vec::new();
        for pair in self.world.contact_pairs() {
            let (Some(c1), Some(c2)) = (
                self.world.colliders.get(pair.collider1),
                self.world.colliders.get(pair.collider2),
            ) else {
                continue;
            };
            let (p1, p2) = (partner_of(c1.user_data), partner_of(c2.user_data));
            let (f1, active) = force_on_collider1(pair, inv_dt);
            // Orient from the disk i (the lower id of two disks).
            let neg = [-f1[0], -f1[1]];
            let (i, j, f_on_i) = match (p1, p2) {
                (Partner::Disk(a), Partner::Disk(b)) if a < b => (a, p2, f1),
                (Partner::Disk(_), Partner::Disk(b)) => (b, p1, neg),
                (Partner::Disk(a), Partner::Boundary(_)) => (a, p2, f1),
                (Partner::Boundary(_), Partner::Disk(b)) => (b, p1, neg),
                (Partner::Boundary(_), Partner::Boundary(_)) => continue,
            };
            let Some(c) = geometric_contact(&self.domain, footing, disks, i, j, f_on_i) else {
                continue;
            };
            if active || c.overlap > 0.0 {
                out.push(c);
            }
        }
        out.sort_by_key(|c| (c.i, c.j.code()));
        out
    }
}

/// Total force on collider 1 over a pair's solver contacts (N/m), and whether any impulse
/// is non-zero.
fn force_on_collider1(pair: &ContactPair, inv_dt: f64) -> ([f64; 2], bool) {
    let mut f1 = [0.0f64; 2];
    let mut active = false;
    for m in pair.solver_manifolds() {
        let n = m.data.normal;
        for sc in &m.data.solver_contacts {
            let k = (sc.contact_id[0] & !NEW_CONTACT_BIT) as usize;
            let Some(pt) = m.points.get(k) else { continue };
            let lambda = pt.data.impulse;
            let tau = pt.data.tangent_impulse.x;
            if lambda != 0.0 || tau != 0.0 {
                active = true;
            }
            // dir1 = -n, t_s = perp(dir1) = (n.y, -n.x).
            f1[0] += (-lambda * n.x + tau * n.y) * inv_dt;
            f1[1] += (-lambda * n.y - tau * n.x) * inv_dt;
        }
    }
    (f1, active)
}

/// The contact of disk `i` with `j` from the current positions, carrying the force `f_on_i`.
fn geometric_contact(
    domain: &Domain,
    footing: Option<Footing>,
    disks: &[Disk],
    i: u32,
    j: Partner,
    f_on_i: [f64; 2],
) -> Option<Contact> {
    let a = disks.get(i as usize)?;
    let (nx, nz, overlap, px, pz) = match j {
        Partner::Disk(jd) => {
            let b = disks.get(jd as usize)?;
            let (dx, dz) = (b.x - a.x, b.z - a.z);
            let dist = dx.hypot(dz);
            if dist <= 0.0 {
                return None;
            }
            let (nx, nz) = (dx / dist, dz / dist);
            let overlap = a.radius + b.radius - dist;
            // Midway through the overlap, on the line of centres.
            let s = a.radius - 0.5 * overlap;
            (nx, nz, overlap, a.x + s * nx, a.z + s * nz)
        }
        Partner::Boundary(Boundary::Footing) => {
            let ([nx, nz], gap) = footing?.towards([a.x, a.z], f64::INFINITY)?;
            let overlap = a.radius - gap;
            (nx, nz, overlap, a.x + gap * nx, a.z + gap * nz)
        }
        Partner::Boundary(b) => {
            let ([nx, nz], gap) = domain.towards(b, [a.x, a.z])?;
            let overlap = a.radius - gap;
            // On the wall surface.
            (nx, nz, overlap, a.x + gap * nx, a.z + gap * nz)
        }
    };
    let (tx, tz) = (-nz, nx);
    Some(Contact {
        i,
        j,
        px,
        pz,
        nx,
        nz,
        fn_: -(f_on_i[0] * nx + f_on_i[1] * nz),
        ft: f_on_i[0] * tx + f_on_i[1] * tz,
        overlap,
    })
}

impl Backend for RapierBackend {
    fn name(&self) -> &'static str {
        "rapier"
    }

    fn dt(&self) -> f64 {
        self.tuning.dt
    }

    fn step(&mut self, n: u64) {
        for _ in 0..n {
            self.world.step();
            self.steps += 1;
        }
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn sim_time(&self) -> f64 {
        self.steps as f64 * self.tuning.dt
    }

    fn disks(&self) -> Vec<Disk> {
        (0..self.handles.len()).map(|i| self.disk(i)).collect()
    }

    fn snapshot(&self) -> Snapshot {
        let disks = self.disks();
        let contacts = self.contacts(&disks);
        super::snapshot_of(self, disks, contacts, self.domain, self.gravity, self.seed)
    }

    fn settings(&self) -> super::Settings {
        let t = &self.tuning;
        super::Settings {
            dt: t.dt,
            kn_physical: t.kn_physical,
            kn_used: t.kn_used,
            damping_ratio: t.damping_ratio,
            detail: super::BackendSettings::Rapier {
                iterations: t.iterations,
                natural_frequency: t.natural_frequency,
                stiffness_ratio: t.stiffness_ratio,
                stiffness_number: t.stiffness_number,
                friction_scale: t.friction_scale,
                boundary_friction_scale: t.boundary_friction_scale,
            },
        }
    }

    fn add_footing(&mut self, footing: Footing, mu: f64) {
        let body = RigidBodyBuilder::kinematic_velocity_based().translation(Vector::new(
            footing.x,
            footing.bottom + 0.5 * footing.height,
        ));
        let col = ColliderBuilder::cuboid(footing.half_width, 0.5 * footing.height)
            .friction(mu)
            // The footing's own coefficient wins over the disks' (as for the walls).
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .user_data(boundary_data(Boundary::Footing));
        let col = if mu > 0.0 {
            col.friction_combine_rule(CoefficientCombineRule::Max)
        } else {
            col
        };
        let (body, collider) = self.world.insert(body, col);
        if mu > 0.0 {
            // Friction at the base can spin the disks under it.
            for h in &self.handles {
                self.world.bodies[*h].lock_rotations(false, true);
            }
        }
        self.footing = Some(RapierFooting {
            body,
            collider,
            half_width: footing.half_width,
            height: footing.height,
        });
    }

    fn set_footing_velocity(&mut self, vz: f64) {
        if let Some(f) = &self.footing {
            self.world.bodies[f.body].set_linvel(Vector::new(0.0, vz), true);
        }
    }

    fn checkpoint(&mut self) -> geo_core::Checkpoint {
        geo_core::Checkpoint {
            backend: self.name().into(),
            seed: self.seed,
            steps: self.steps,
            sim_time: self.sim_time(),
            dt: self.tuning.dt,
            list_builds: 0,
            disks: self.disks(),
            walls: Vec::new(),
            touching: Vec::new(),
            springs: Vec::new(),
        }
    }

    fn footing(&self) -> Option<FootingReading> {
        let f = self.footing.as_ref()?;
        let inv_dt = 1.0 / self.tuning.dt;
        let (mut load, mut contacts) = (0.0, 0);
        for pair in self.world.contact_pairs_with(f.collider) {
            let (f1, active) = force_on_collider1(pair, inv_dt);
            if !active {
                continue;
            }
            contacts += 1;
            // The soil's push on the footing, whichever side of the pair it is.
            load += if pair.collider1 == f.collider {
                f1[1]
            } else {
                -f1[1]
            };
        }
        Some(FootingReading {
            geometry: self.footing_geometry()?,
            load,
            contacts,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::DiskInit;

    /// One disk in a small box, on `fast` (nominal friction, 1 ms steps), which these
    /// tests' numbers are worked out for.
    fn one_disk_scene(extra: &[&str]) -> SimConfig {
        let text = "[particles]\ncount = 1\ndiameter = 0.01\ndensity = 2600\n\
                    youngs_modulus = 1e10\nfriction_angle = 0.5235987755982988\n\
                    [domain]\nwidth = 0.05\n[backend]\npreset = \"fast\"\n";
        let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        SimConfig::from_toml_str(text, "t", &o).unwrap()
    }

    /// Pushes a disk resting on the floor sideways at its centre with F = 0.3 m g for 0.2 s
    /// and returns (friction force on the disk along x, fn / m g, final vx, omega).
    /// The box is wide enough (1 m) for the rolling disk (4 cm travelled) not to reach a wall.
    fn push_on_floor(locked: bool) -> (f64, f64, f64, f64) {
        push_on_floor_by(locked, 0.3, &[])
    }

    fn push_on_floor_by(locked: bool, fraction: f64, extra: &[&str]) -> (f64, f64, f64, f64) {
        let mut sets = vec!["domain.width=1.0"];
        sets.extend_from_slice(extra);
        let cfg = one_disk_scene(&sets);
        let cloud = [DiskInit {
            x: 0.0,
            z: 0.005,
            radius: 0.005,
        }];
        let mut b = RapierBackend::new(&cfg, &cloud, 0).unwrap();
        let h = b.handles[0];
        b.world.bodies[h].lock_rotations(locked, true);
        let w = b.world.bodies[h].mass() * 9.81;
        let push = fraction * w;
        for _ in 0..200 {
            b.world.bodies[h].reset_forces(false);
            b.world.bodies[h].add_force(Vector::new(push, 0.0), true);
            b.step(1);
        }
        let s = b.snapshot();
        let c = s
            .contacts
            .iter()
            .find(|c| c.j == Partner::Boundary(Boundary::Floor))
            .expect("floor contact");
        // t = (-nz, nx) = (1, 0) for the floor normal (0, -1).
        assert_eq!((c.nx, c.nz), (0.0, -1.0));
        (
            c.force_on_i()[0] / push,
            c.fn_ / w,
            s.disks[0].vx,
            s.disks[0].omega,
        )
    }

    /// The pass counts reach rapier's solver; unset, rapier's own (1 and 1) stay.
    #[test]
    fn the_solver_passes_reach_rapier() {
        let cloud = [DiskInit {
            x: 0.0,
            z: 0.005,
            radius: 0.005,
        }];
        let passes = |sets: &[&str]| {
            let ip = RapierBackend::new(&one_disk_scene(sets), &cloud, 0)
                .unwrap()
                .world
                .integration_parameters;
            (
                ip.num_internal_pgs_iterations,
                ip.num_internal_stabilization_iterations,
            )
        };
        let set = [
            "backend.pgs_iterations=3",
            "backend.stabilization_iterations=2",
        ];
        assert_eq!(passes(&set), (3, 2));
        assert_eq!(passes(&[]), (1, 1));
    }

    /// Static friction must hold a disk that cannot roll (f = -F), and a free disk must roll
    /// without slipping (f = -F/3 for a uniform disk: F - f = m a, f r = (m r^2 / 2) a / r).
    /// Together they fix the sign and the scale of rapier's tangent impulse.
    #[test]
    fn friction_opposes_a_sideways_push() {
        let (f, n, vx, _) = push_on_floor(true);
        assert!((f + 1.0).abs() < 0.01, "held: friction / push = {f}");
        assert!((n - 1.0).abs() < 1e-3, "fn / m g = {n}");
        assert!(vx.abs() < 1e-4, "the held disk slides: {vx}");
        let (f, n, vx, omega) = push_on_floor(false);
        assert!(
            (f + 1.0 / 3.0).abs() < 0.01,
            "rolling: friction / push = {f}"
        );
        assert!((n - 1.0).abs() < 1e-3, "fn / m g = {n}");
        // Rolls to the right: omega = -vx / r (counter-clockwise positive).
        assert!(
            vx > 0.0 && (omega * 0.005 + vx).abs() < 0.01 * vx,
            "vx {vx} omega {omega}"
        );
    }

    /// `backend.boundary_friction_scale` multiplies the floor's Coulomb coefficient and
    /// `backend.friction_scale` does not: a push of 0.8 m g slides a disk that cannot roll
    /// at mu = tan(pi / 6) = 0.577 (friction -mu m g), whatever the disks' factor, and is
    /// held at twice the floor's coefficient. `balanced` hands the floor its nominal one.
    #[test]
    fn the_floor_takes_the_boundary_friction_scale() {
        let mu = (std::f64::consts::PI / 6.0).tan();
        for sets in [
            &[][..],
            &["backend.friction_scale=2.0"],
            &["backend.preset=\"balanced\""],
        ] {
            let (f, _, vx, _) = push_on_floor_by(true, 0.8, sets);
            assert!(
                (f + mu / 0.8).abs() < 0.01,
                "{sets:?}, sliding: friction / push = {f}"
            );
            assert!(vx > 0.0, "{sets:?}, slides: {vx}");
        }
        let (f, _, vx, _) = push_on_floor_by(true, 0.8, &["backend.boundary_friction_scale=2.0"]);
        assert!((f + 1.0).abs() < 0.01, "held: friction / push = {f}");
        assert!(vx.abs() < 1e-4, "the held disk slides: {vx}");
    }

    /// Two disks side by side on the floor, the left one pushed right: the pair contact
    /// transmits the push with fn > 0, and the partner codes come out as expected.
    #[test]
    fn pair_contact_is_oriented_from_the_lower_id() {
        let cfg = one_disk_scene(&["particles.count=2", "particles.friction_angle=0.0"]);
        let cloud = [
            DiskInit {
                x: 0.0051,
                z: 0.005,
                radius: 0.005,
            },
            DiskInit {
                x: -0.0051,
                z: 0.005,
                radius: 0.005,
            },
        ];
        let mut b = RapierBackend::new(&cfg, &cloud, 0).unwrap();
        let h = b.handles[1];
        for _ in 0..300 {
            b.world.bodies[h].reset_forces(false);
            b.world.bodies[h].add_force(Vector::new(1.0, 0.0), true);
            b.step(1);
        }
        let s = b.snapshot();
        let pair = s
            .contacts
            .iter()
            .find(|c| c.j == Partner::Disk(1))
            .expect("pair contact");
        assert_eq!(pair.i, 0);
        // n from disk 0 (right) towards disk 1 (left).
        assert!(pair.nx < -0.999);
        assert!((pair.fn_ - 1.0).abs() < 0.01, "fn {}", pair.fn_);
        let right = s
            .contacts
            .iter()
            .find(|c| c.j == Partner::Boundary(Boundary::RightWall))
            .expect("right wall contact");
        assert!((right.fn_ - 1.0).abs() < 0.01, "wall fn {}", right.fn_);
    }
}
