//! Exit codes: what kind of failure ended the command, for the scripts around it.
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success |
//! | 1 | an internal error (a bug: please report it) |
//! | 2 | usage: an unknown flag, a missing or malformed argument |
//! | 3 | bad input: a scene value out of range, a missing or corrupt input file |
//! | 4 | a physics outcome: did not settle, blow-up, unphysical rest, punched through, wall-clock limit; an ensemble with failed experiments |
//! | 5 | output: a file or folder that cannot be written |

use geo_sim::SimError;
use mesogeo::analysis::AnalysisError;
use mesogeo::analysis::samples::ReportError;
use mesogeo::bed::BedError;
use mesogeo::ensemble::EnsembleError;
use mesogeo::geo_io::IoError;
use mesogeo::{ExperimentError, geo_sim};

pub const USAGE: u8 = 2;
pub const INPUT: u8 = 3;
pub const PHYSICS: u8 = 4;
pub const OUTPUT: u8 = 5;
pub const INTERNAL: u8 = 1;

/// The context of a write: an error under it is an output failure whatever its cause.
#[derive(Debug)]
pub struct Writing(pub String);

impl std::fmt::Display for Writing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "writing {}", self.0)
    }
}

/// An ensemble some of whose experiments failed (their reasons are in `failed/`).
#[derive(Debug, thiserror::Error)]
#[error("{failed} experiments failed (reasons in {dir}); rerun to retry them")]
pub struct ExperimentsFailed {
    pub failed: usize,
    pub dir: String,
}

/// The exit code of `e`: the first link of its chain that says what kind it is.
pub fn code(e: &anyhow::Error) -> u8 {
    // anyhow finds a context value by downcasting the error it was attached to.
    if e.downcast_ref::<Writing>().is_some() {
        return OUTPUT;
    }
    e.chain().find_map(kind).unwrap_or(INTERNAL)
}

fn kind(c: &(dyn std::error::Error + 'static)) -> Option<u8> {
    if let Some(e) = c.downcast_ref::<SimError>() {
        return Some(sim(e));
    }
    if c.downcast_ref::<geo_sim::ConfigError>().is_some() {
        return Some(INPUT);
    }
    if let Some(e) = c.downcast_ref::<IoError>() {
        return Some(io(e));
    }
    if let Some(e) = c.downcast_ref::<ExperimentError>() {
        return Some(match e {
            ExperimentError::Sim(s) => sim(s),
            ExperimentError::Io(i) => io(i),
            ExperimentError::Control(_) => INPUT,
        });
    }
    if let Some(e) = c.downcast_ref::<BedError>() {
        return Some(match e {
            BedError::Io(i) => io(i),
            _ => INPUT,
        });
    }
    if let Some(e) = c.downcast_ref::<EnsembleError>() {
        return Some(match e {
            EnsembleError::SceneChanged { .. } => INPUT,
            EnsembleError::Io(_) => OUTPUT,
        });
    }
    if let Some(e) = c.downcast_ref::<AnalysisError>() {
        return Some(match e {
            AnalysisError::Io(i) => io(i),
            AnalysisError::Report(ReportError::Io(i)) => io(i),
            _ => INPUT,
        });
    }
    if c.downcast_ref::<ExperimentsFailed>().is_some() {
        return Some(PHYSICS);
    }
    if c.downcast_ref::<BadInput>().is_some() {
        return Some(INPUT);
    }
    if c.downcast_ref::<Usage>().is_some() {
        return Some(USAGE);
    }
    if let Some(e) = c.downcast_ref::<std::io::Error>() {
        return Some(io_kind(e.kind()));
    }
    None
}

fn sim(e: &SimError) -> u8 {
    match e {
        SimError::Config(_)
        | SimError::Generation(_)
        | SimError::TooManySteps { .. }
        | SimError::Checkpoint(_) => INPUT,
        _ => PHYSICS,
    }
}

fn io(e: &IoError) -> u8 {
    match e {
        IoError::File { source, .. } => io_kind(source.kind()),
        IoError::Parquet { .. } | IoError::Column { .. } => INPUT,
        IoError::Frame { .. } => INTERNAL,
    }
}

/// A file that is not there or not what it should be is bad input; any other I/O failure
/// (permissions, a full disk, a read-only file system) is the output's.
fn io_kind(k: std::io::ErrorKind) -> u8 {
    use std::io::ErrorKind::*;
    match k {
        NotFound | InvalidData | InvalidInput | IsADirectory | UnexpectedEof => INPUT,
        _ => OUTPUT,
    }
}

/// A value given on the command line that is out of range (exit 3).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

/// Arguments that do not go together, or one that another needs (exit 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Usage(pub String);

/// Returns a [`BadInput`] error from the enclosing function.
macro_rules! bad_input {
    ($($t:tt)*) => {
        return Err(anyhow::Error::new($crate::exit::BadInput(format!($($t)*))))
    };
}

/// Returns a [`Usage`] error from the enclosing function.
macro_rules! usage {
    ($($t:tt)*) => {
        return Err(anyhow::Error::new($crate::exit::Usage(format!($($t)*))))
    };
}

pub(crate) use {bad_input, usage};
