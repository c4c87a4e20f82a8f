use thiserror::Error;

/// A scene file or an override that cannot be used, naming the field and what is allowed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ConfigError {
    #[error("cannot read scene file {path}: {message}")]
    Io { path: String, message: String },
    #[error("scene file {path}: {message}")]
    Parse { path: String, message: String },
    #[error("--set {arg}: {message}")]
    Override { arg: String, message: String },
    #[error("{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        field: String,
        value: String,
        allowed: String,
    },
}

/// Why a simulation stopped without a usable packing.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(
        "did not settle: after {sim_time:.3} s simulated ({steps} steps) the unbalanced force \
         ratio is {unbalanced:.3e} (limit {unbalanced_limit:.3e}), the kinetic energy ratio \
         {kinetic:.3e} (limit {kinetic_limit:.3e}) and the net force ratio {net:.3e} (limit \
         {net_limit:.3e}); raise settle.max_sim_time, loosen the criteria, or lower the time step \
         (a step near the stability limit keeps contacts jittering)"
    )]
    DidNotSettle {
        sim_time: f64,
        steps: u64,
        unbalanced: f64,
        unbalanced_limit: f64,
        kinetic: f64,
        kinetic_limit: f64,
        net: f64,
        net_limit: f64,
    },
    #[error("numerical blow-up: {what} at step {step} (t = {sim_time:.4} s); lower the time step")]
    Unstable {
        what: String,
        step: u64,
        sim_time: f64,
    },
    #[error("unphysical state at rest: {quantity} = {value:.4e}, allowed {allowed}; {hint}")]
    Unphysical {
        quantity: String,
        value: f64,
        allowed: String,
        hint: String,
    },
    #[error(
        "too many steps: settle.max_sim_time / dt = {max_sim_time} s / {dt:.3e} s = {steps:.3e} \
         steps, over settle.max_steps = {limit:.3e}; raise settle.max_steps to run it anyway, \
         or lower settle.max_sim_time or raise the time step"
    )]
    TooManySteps {
        max_sim_time: f64,
        dt: f64,
        steps: f64,
        limit: f64,
    },
    #[error(
        "wall-clock limit: {stage} ran {wall:.1} s, over settle.max_wall_time = {limit} s, at \
         {sim_time:.4} s simulated ({steps} steps); raise settle.max_wall_time, or lower the \
         particle count or the stiffness"
    )]
    WallTime {
        stage: &'static str,
        wall: f64,
        limit: f64,
        sim_time: f64,
        steps: u64,
    },
    #[error("disk generation: {0}")]
    Generation(String),
    #[error(
        "footing punched through: settlement {settlement:.4e} m passed footing.max_settlement \
         = {limit:.4e} m with the load at {load:.4e} of the target {target:.4e} N/m; the packing \
         cannot carry footing.pressure (lower it, or widen the footing)"
    )]
    FootingPunched {
        settlement: f64,
        limit: f64,
        load: f64,
        target: f64,
    },
    #[error(
        "footing reached the floor (its base {bottom:.4e} m above it) with the load at {load:.4e} \
         of the target {target:.4e} N/m: the packing is too thin for footing.pressure"
    )]
    FootingOnFloor { bottom: f64, load: f64, target: f64 },
    #[error(
        "footing load not held: after {sim_time:.3} s simulated under the footing, at the last \
         check {failing} (the record-mean load {load:.4e} N/m against the target {target:.4e}); \
         raise settle.max_sim_time, or lower footing.pressure or footing.speed"
    )]
    FootingNotHeld {
        sim_time: f64,
        failing: String,
        load: f64,
        target: f64,
    },
    #[error("footing: {0}")]
    Footing(String),
    #[error("checkpoint: {0}")]
    Checkpoint(String),
}

/// The footing's failures: how each message begins and the outcome name an ensemble's
/// analysis counts it under (beside `FootingEnd`'s names of the loadings that ended).
const FOOTING_FAILURES: [(&str, &str); 3] = [
    ("footing punched through", "punched_through"),
    ("footing reached the floor", "floor"),
    ("footing load not held", "not_held"),
];

impl SimError {
    /// The outcome name of a footing failure; `None` for any other error.
    pub fn footing_failure(&self) -> Option<&'static str> {
        match self {
            SimError::FootingPunched { .. } => Some(FOOTING_FAILURES[0].1),
            SimError::FootingOnFloor { .. } => Some(FOOTING_FAILURES[1].1),
            SimError::FootingNotHeld { .. } => Some(FOOTING_FAILURES[2].1),
            _ => None,
        }
    }
}

/// The outcome name of the footing failure a recorded message states (`failed/eNNNNNN.txt`
/// holds the error's text, prefixed with the experiment); `None` for any other message.
pub fn footing_failure_in(message: &str) -> Option<&'static str> {
    FOOTING_FAILURES
        .iter()
        .find_map(|&(text, name)| message.contains(text).then_some(name))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each footing failure's text names the outcome its variant does.
    #[test]
    fn a_recorded_footing_failure_reads_back_as_its_outcome() {
        for e in [
            SimError::FootingPunched {
                settlement: 0.05,
                limit: 0.045,
                load: 0.2,
                target: 1.0,
            },
            SimError::FootingOnFloor {
                bottom: 0.01,
                load: 0.2,
                target: 1.0,
            },
            SimError::FootingNotHeld {
                sim_time: 10.0,
                failing: "x".into(),
                load: 0.2,
                target: 1.0,
            },
        ] {
            let text = format!("experiment 3 (seed 9): {e}");
            assert_eq!(footing_failure_in(&text), e.footing_failure(), "{text}");
            assert!(e.footing_failure().is_some());
        }
        assert_eq!(footing_failure_in("did not settle: after 10 s"), None);
    }
}
