//! The CLI's closed sets of values, so that `--help` lists them and a typo is refused by
//! clap with the allowed names (and its closest suggestion).

use clap::ValueEnum;

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// rapier2d's impulse solver with Hookean contact tuning: fast, soft contacts.
    Rapier,
    /// The explicit Hookean DEM (YADE's leapfrog): the physical stiffness, slower.
    Dem,
}

/// `--preset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// The cheapest settings: on rapier, means only (docs/backends.md says what they cost).
    Fast,
    /// On rapier, tuned to the DEM's packing and stresses: the preset for ensembles.
    Balanced,
    /// The smallest steps (on rapier the stiffest contacts, at the nominal friction).
    Accurate,
}

/// `fit --dist`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DistArg {
    /// f(s) = exp(-s / m) / m: the study's law of a normal extensive stress.
    Exponential,
    Normal,
    Laplace,
    /// f(k) = c / (c + k)^2 (eq. 9): the ratio of two independent exponentials.
    K0ratio,
}

/// `fit --negatives`: what a law on [0, inf) does with values below zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NegativesArg {
    /// Leave them out of the fit and its tests (the count is printed).
    Drop,
    /// Set them to zero (an atom at zero: it inflates Anderson-Darling).
    Clip,
    /// Refuse to fit.
    Refuse,
}

/// `bench`'s target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BenchTarget {
    /// Speed against accuracy of every backend and preset, with intervals over packings.
    Tradeoff,
}

/// The name clap shows and parses (the scene file's spelling).
pub fn name(v: &impl ValueEnum) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}
