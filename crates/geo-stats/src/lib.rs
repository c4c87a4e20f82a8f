//! Statistics of extensive stresses: continuum theory, distribution fits, reliability.
//!
//! - [`theory`]: gravity (eqs. 3-5), the strip load (eqs. 6-8, checked against the
//!   integrated line load), superposition, principal stresses, shear ratio, rotation.
//! - [`fit`]: exponential (eq. 2), normal and Laplace (shear), the K0 ratio distribution
//!   (eq. 9); ML fits with KS (asymptotic and parametric bootstrap), Anderson-Darling,
//!   chi-square, log-likelihood and AIC.
//! - [`reliability`]: exact tails of the total load of N grains (Gamma sums).
//! - [`tables`]: polars tables for plots (PDF, log-binned histogram, Q-Q).
//! - [`cluster`]: samples clustered by experiment: cluster-robust means, experiment-level
//!   bootstrap and permutation tests, effective sample size.
//! - [`compare`]: the Results-section table: expected against sample means, fits, tests.
//!
//! Fits work on plain slices so that they can be fed from polars columns or anything else.

pub mod cluster;
pub mod compare;
pub mod correlation;
pub mod fit;
pub mod laws;
pub mod reliability;
pub mod tables;
pub mod theory;

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum StatsError {
    #[error("{what}: {message}")]
    Sample { what: &'static str, message: String },
}
