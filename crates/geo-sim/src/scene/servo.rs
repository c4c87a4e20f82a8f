//! The footing's load control: after its first contact the footing is a rigid body of mass
//! M under an applied load that ramps to 2 a p, moved by Newton's law through the kinematic
//! velocity both backends give it (a dead load on a plate, as a YADE script applies with
//! `O.forces.addF` on a body whose other degrees of freedom are blocked).
//!
//! Why not a stiffness servo (YADE's `TriaxialStressController`:
//! a fraction of the load error through the contacts' stiffness per step): at E = 1e10 Pa
//! a grain slipping by 1e-8 m changes a contact's force by 100 N/m, so the reaction under a
//! frictionless packing swings between 0 and the target from step to step, and a
//! displacement step of error / sum k_n (2e-4 m/s) can neither follow the packing's creep nor
//! tell a slip from a settlement (`docs/case2.md`).
//! A dead load needs no stiffness estimate: the footing follows the creep at zero load
//! error, and it is at rest exactly when the reaction equals the applied load.
//!
//! The equation (semi-implicit Euler, as the backends integrate the disks), up positive:
//! `v += dt / M * f`, `f = (F - P(t)) (1 - d sgn((F - P) v))` with F the soil's reaction,
//! P(t) = 2 a p min(1, t / T_ramp) and d YADE's non-viscous local damping (its NewtonIntegrator
//! rule), which takes nothing from a footing moving at zero net force. |v| is capped at
//! `footing.speed`. Verified against a mass on a linear spring (unit tests below): a ramp of
//! 20 periods passes the target by under 2 % (an undamped ramp of n periods by 1 / (n pi))
//! and ends on it; a step load swings past it and is damped back.

use crate::config::FootingConfig;

/// The footing's state under load control.
#[derive(Debug, Clone)]
pub struct Servo {
    /// Target load 2 a p, N/m.
    target: f64,
    /// Top speed, m/s.
    speed: f64,
    /// Time over which the applied load rises from 0 to the target, s.
    ramp_time: f64,
    /// Local damping on the footing's net force, 0..1.
    damping: f64,
    /// Footing mass per unit thickness, kg/m.
    mass: f64,
    /// Vertical velocity, m/s, up positive.
    velocity: f64,
    /// Time since the first contact, s (None while approaching).
    loaded_for: Option<f64>,
}

impl Servo {
    /// A footing of `mass` (kg/m) approaching at `ft.speed`.
    pub fn new(ft: &FootingConfig, mass: f64) -> Self {
        Self {
            target: ft.target_load(),
            speed: ft.speed,
            ramp_time: ft.ramp_time,
            damping: ft.damping,
            mass,
            velocity: -ft.speed,
            loaded_for: None,
        }
    }

    /// The load applied to the footing now, N/m (0 while approaching).
    pub fn applied(&self) -> f64 {
        self.loaded_for
            .map_or(0.0, |t| self.target * (t / self.ramp_time).min(1.0))
    }

    /// The footing's velocity, m/s, up positive.
    pub fn velocity(&self) -> f64 {
        self.velocity
    }

    /// Advances the footing by one step of `dt` (s) given the soil's reaction `load` (N/m, up
    /// positive) over `contacts` contacts, and returns the velocity for the next step, m/s.
    /// Before any contact the footing approaches at the top speed; the first contact stops it
    /// (a placement, not an impact: the approach momentum of M would pass the target by
    /// v sqrt(M k), 20 times over at E = 1e10 Pa) and starts the load's ramp.
    pub fn step(&mut self, load: f64, contacts: usize, dt: f64) -> f64 {
        let t = match self.loaded_for {
            None if contacts == 0 => return self.velocity,
            None => {
                self.velocity = 0.0;
                0.0
            }
            Some(t) => t + dt,
        };
        self.loaded_for = Some(t);
        let net = load - self.applied();
        let f = net * (1.0 - self.damping * sign(net * self.velocity));
        self.velocity = (self.velocity + f / self.mass * dt).clamp(-self.speed, self.speed);
        self.velocity
    }
}

/// sgn with sgn(0) = 0 (f64::signum gives 1 for +0): an undisturbed footing is not damped.
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(ramp_time: f64) -> FootingConfig {
        FootingConfig {
            width: 0.045,
            pressure: 1000.0 / 0.045,
            protocol: Default::default(),
            trigger: Default::default(),
            speed: 0.01,
            x: 0.0,
            friction_angle: 0.0,
            load_tolerance: 0.02,
            approach_gap: 0.2,
            max_settlement: None,
            ramp_time,
            damping: 0.2,
            reference_porosity: 0.15,
        }
    }

    /// A footing of 1 kg/m with the top speed out of the way (at 0.01 m/s it alone makes
    /// these loads quasi-static) on a spring of k = 1e6 N/m per m, stepped at 1e-5 s: the
    /// largest and the last reaction, N/m, and the servo.
    fn fast_on_spring(ramp_time: f64, steps: usize) -> (f64, f64, Servo) {
        let ft = FootingConfig {
            speed: 10.0,
            ..cfg(ramp_time)
        };
        let mut s = Servo::new(&ft, 1.0);
        let loads = on_spring(&mut s, 1e6, 1e-5, steps);
        let peak = loads.iter().copied().fold(0.0, f64::max);
        (peak, loads[loads.len() - 1], s)
    }

    /// The footing on a spring of stiffness k (N/m per m) whose top starts at z = 0; returns
    /// the reaction at every step.
    fn on_spring(s: &mut Servo, k: f64, dt: f64, steps: usize) -> Vec<f64> {
        let mut z = 1e-6;
        let mut loads = Vec::with_capacity(steps);
        let mut v = s.velocity();
        for _ in 0..steps {
            z += v * dt;
            let load = (-z * k).max(0.0);
            loads.push(load);
            v = s.step(load, usize::from(load > 0.0), dt);
        }
        loads
    }

    #[test]
    fn the_footing_approaches_at_top_speed_and_stops_at_the_first_contact() {
        let mut s = Servo::new(&cfg(0.1), 1.0);
        assert_eq!(s.step(0.0, 0, 1e-4), -0.01);
        assert_eq!(s.applied(), 0.0);
        // First contact: stopped, the ramp starts from zero load; the reaction pushes it up.
        assert!(s.step(5.0, 1, 1e-4) > 0.0);
        assert_eq!(s.applied(), 0.0);
        s.step(0.0, 0, 1e-4);
        assert!((s.applied() - 1000.0 * 1e-4 / 0.1).abs() < 1e-9);
    }

    #[test]
    fn a_ramp_of_twenty_periods_reaches_the_target_without_passing_it() {
        // k = 1e6 N/m, M = 1 kg/m: period 2 pi sqrt(M / k) = 6.3 ms; ramp 126 ms. An
        // undamped ramp of n periods swings by 1 / (n pi) of the load (10 periods: 2.9 %).
        let (peak, end, s) = fast_on_spring(0.126, 30_000);
        assert!(peak < 1000.0 * 1.02, "peak {peak}");
        assert!((end / 1000.0 - 1.0).abs() < 1e-3, "end {end}");
        assert!(s.velocity().abs() < 1e-4, "{}", s.velocity());
    }

    #[test]
    fn without_a_ramp_the_dead_load_overshoots_and_damping_brings_it_back() {
        // A step load on an undamped spring peaks at twice its static value; local damping
        // takes a share of every swing and the reaction ends on the target.
        let (peak, end, _) = fast_on_spring(1e-5, 100_000);
        assert!(peak > 1000.0 * 1.3, "peak {peak}");
        assert!((end / 1000.0 - 1.0).abs() < 1e-3, "end {end}");
    }

    #[test]
    fn a_footing_without_support_falls_no_faster_than_the_top_speed() {
        let mut s = Servo::new(&cfg(0.01), 1.0);
        s.step(1.0, 1, 1e-3);
        let v = (0..1000).map(|_| s.step(0.0, 0, 1e-3)).last();
        assert_eq!(v, Some(-0.01));
    }

    #[test]
    fn a_footing_at_zero_net_force_keeps_its_speed() {
        // Creep: the packing gives way at the speed the footing follows, with the reaction
        // equal to the load; damping must not stop it (it would read as a load error).
        let mut s = Servo::new(&cfg(1e-9), 1e6);
        s.step(1000.0, 1, 1e-3);
        s.step(0.0, 1, 1e-3);
        let v0 = s.velocity();
        assert!(v0 < 0.0 && v0 > -0.01, "{v0}");
        for _ in 0..100 {
            s.step(1000.0, 3, 1e-3);
        }
        assert_eq!(s.velocity(), v0);
    }
}
