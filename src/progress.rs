//! Progress on stderr: a bar on a terminal, a log line every few seconds otherwise. The
//! bar fills as the worst rest criterion falls to its limit (on a log scale, from the
//! largest it was) or, in a push, as the footing travels.

use std::collections::VecDeque;
use std::io::IsTerminal;
use std::time::{Duration, Instant};

use mesogeo::geo_sim::Progress;
use mesogeo::geo_sim::config::Settle;

/// Estimates the wall time left before the rest criterion holds.
///
/// Settling is roughly exponential, so the log of the worst criterion over its limit falls
/// about linearly in time: a least-squares line through the last checks, extrapolated to
/// zero, gives the time left; the simulated-time cap bounds it.
struct Eta {
    history: VecDeque<(f64, f64)>,
    /// (wall s, simulated s) at the last checks: a push's wall time per simulated second.
    clock: VecDeque<(f64, f64)>,
}

impl Eta {
    const WINDOW: usize = 10;

    fn new() -> Self {
        Self {
            history: VecDeque::with_capacity(Self::WINDOW),
            clock: VecDeque::with_capacity(Self::WINDOW),
        }
    }

    fn update(&mut self, p: &Progress, limits: &Settle) -> Option<f64> {
        if let Some(push) = p.footing.and_then(|f| f.push) {
            return self.push_left(p, push, limits);
        }
        let worst = (p.unbalanced_force_ratio / limits.unbalanced_force_ratio)
            .max(p.kinetic_energy_ratio / limits.kinetic_energy_ratio)
            .max(p.net_force_ratio / limits.net_force_ratio);
        let cap_left = if p.sim_time > 0.0 {
            (limits.max_sim_time - p.sim_time).max(0.0) * p.wall_time / p.sim_time
        } else {
            f64::INFINITY
        };
        if !worst.is_finite() || worst <= 0.0 {
            self.history.clear();
            return cap_left.is_finite().then_some(cap_left);
        }
        if self.history.len() == Self::WINDOW {
            self.history.pop_front();
        }
        self.history.push_back((p.wall_time, worst.ln()));
        let n = self.history.len() as f64;
        if n < 3.0 {
            return cap_left.is_finite().then_some(cap_left);
        }
        let (mt, my) = self
            .history
            .iter()
            .fold((0.0, 0.0), |a, (t, y)| (a.0 + t / n, a.1 + y / n));
        let (sxy, sxx) = self.history.iter().fold((0.0, 0.0), |a, (t, y)| {
            (a.0 + (t - mt) * (y - my), a.1 + (t - mt) * (t - mt))
        });
        let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        let est = if slope < 0.0 && worst > 1.0 {
            worst.ln() / -slope
        } else if worst <= 1.0 {
            0.0
        } else {
            f64::INFINITY
        };
        let left = est.min(cap_left);
        left.is_finite().then_some(left)
    }

    /// A push ends at its travel limit (or its trigger, earlier, which cannot be foreseen):
    /// the simulated time to the limit at the push speed, at the wall time per simulated
    /// second of the last checks (the pour before it runs at another pace), bounded by the
    /// simulated-time cap.
    fn push_left(
        &mut self,
        p: &Progress,
        push: mesogeo::geo_sim::settle::PushProgress,
        limits: &Settle,
    ) -> Option<f64> {
        if self.clock.len() == Self::WINDOW {
            self.clock.pop_front();
        }
        self.clock.push_back((p.wall_time, p.sim_time));
        let (&(w0, s0), &(w1, s1)) = (self.clock.front()?, self.clock.back()?);
        if s1 <= s0 || push.speed <= 0.0 {
            return None;
        }
        let sim_left = (push.travel_left / push.speed).min((limits.max_sim_time - s1).max(0.0));
        let left = sim_left * (w1 - w0) / (s1 - s0);
        left.is_finite().then_some(left)
    }
}

pub struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    last_log: Instant,
    eta: Eta,
    limits: Settle,
    fill: Fill,
    /// The estimate of the time left, smoothed so that it does not jump check to check.
    left: Option<f64>,
}

/// The bar's fill, 0 to 1: how far the run is from its end, not from its time cap (which
/// a run that settles rarely approaches: the bar ended 10 % full).
#[derive(Debug, Default)]
struct Fill {
    /// The largest log of (worst criterion / its limit) seen: the start of the descent.
    worst_log: f64,
    /// A push: the travel left at its first check.
    travel: Option<f64>,
}

impl Fill {
    const SCALE: f64 = 1000.0;

    fn of(&mut self, p: &Progress, limits: &Settle) -> f64 {
        if let Some(push) = p.footing.and_then(|f| f.push) {
            let first = *self.travel.get_or_insert(push.travel_left);
            return if first > 0.0 {
                (1.0 - push.travel_left / first).clamp(0.0, 1.0)
            } else {
                1.0
            };
        }
        let worst = (p.unbalanced_force_ratio / limits.unbalanced_force_ratio)
            .max(p.kinetic_energy_ratio / limits.kinetic_energy_ratio)
            .max(p.net_force_ratio / limits.net_force_ratio);
        if !worst.is_finite() {
            return 0.0;
        }
        let l = worst.max(1.0).ln();
        self.worst_log = self.worst_log.max(l);
        if self.worst_log <= 0.0 {
            1.0
        } else {
            (1.0 - l / self.worst_log).clamp(0.0, 1.0)
        }
    }
}

impl Reporter {
    pub fn new(limits: &Settle) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(Fill::SCALE as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{bar:25}] to rest {elapsed_precise} {msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        Self {
            bar,
            last_log: Instant::now(),
            eta: Eta::new(),
            limits: limits.clone(),
            fill: Fill::default(),
            left: None,
        }
    }

    pub fn progress(&mut self, p: &Progress) {
        let fresh = self.eta.update(p, &self.limits);
        self.left = match (self.left, fresh) {
            (Some(old), Some(new)) => Some(0.7 * old + 0.3 * new),
            (_, new) => new,
        };
        let left = self.left.map_or("?".to_string(), |s| format!("~{s:.0}s"));
        let fill = self.fill.of(p, &self.limits);
        let load = p.footing.map_or(String::new(), |f| {
            format!(
                " footing load/target={:.3} settlement={:.2}mm",
                f.load_ratio,
                f.settlement * 1e3
            )
        });
        let msg = format!(
            "t={:.3}s unbalanced={:.2e} ke={:.2e} net={:.2e}{load} left {left}",
            p.sim_time, p.unbalanced_force_ratio, p.kinetic_energy_ratio, p.net_force_ratio
        );
        match &self.bar {
            Some(b) => {
                b.set_position((fill * Fill::SCALE) as u64);
                b.set_message(msg);
            }
            None => {
                if self.last_log.elapsed() >= Duration::from_secs(2) {
                    self.last_log = Instant::now();
                    eprintln!("mesogeo: step {} {msg} wall={:.1}s", p.steps, p.wall_time);
                }
            }
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settling(wall: f64, unbalanced: f64) -> Progress {
        Progress {
            steps: 0,
            sim_time: wall,
            max_sim_time: 10.0,
            unbalanced_force_ratio: unbalanced,
            kinetic_energy_ratio: 0.0,
            net_force_ratio: 0.0,
            wall_time: wall,
            footing: None,
        }
    }

    /// The fill follows the worst criterion to its limit: 0 at the largest it was, half way
    /// at the geometric mean, full when it holds (not the fraction of the time cap).
    #[test]
    fn the_fill_is_the_way_to_rest() {
        let limits = Settle::default(); // unbalanced limit 0.01
        let mut f = Fill::default();
        assert_eq!(f.of(&settling(0.1, 1.0), &limits), 0.0);
        let half = f.of(&settling(0.2, 0.1), &limits);
        assert!((half - 0.5).abs() < 1e-12, "{half}");
        assert_eq!(f.of(&settling(0.3, 0.005), &limits), 1.0);
    }
    use mesogeo::geo_sim::settle::{FootingProgress, PushProgress};

    fn push_at(wall: f64, sim: f64, travel_left: f64) -> Progress {
        Progress {
            steps: 0,
            sim_time: sim,
            max_sim_time: 10.0,
            // A push is far from rest: the criterion must not drive its estimate.
            unbalanced_force_ratio: 0.5,
            kinetic_energy_ratio: 1e-2,
            net_force_ratio: 0.5,
            wall_time: wall,
            footing: Some(FootingProgress {
                load_ratio: 0.2,
                settlement: 0.0,
                push: Some(PushProgress {
                    travel_left,
                    speed: 0.1,
                }),
            }),
        }
    }

    /// A push with 10 mm to go at 0.1 m/s has 0.1 s simulated left; at 20 s of wall per
    /// simulated second (the last checks', not the pour's) that is 2 s.
    #[test]
    fn a_push_has_its_travel_left_at_the_recent_pace() {
        let limits = Settle::default();
        let mut eta = Eta::new();
        // The pour took 30 s of wall before the push began.
        assert_eq!(eta.update(&push_at(30.0, 0.0, 0.012), &limits), None);
        eta.update(&push_at(30.2, 0.01, 0.011), &limits);
        let left = eta.update(&push_at(30.4, 0.02, 0.010), &limits).unwrap();
        assert!((left - 2.0).abs() < 1e-9, "{left}");
    }
}
