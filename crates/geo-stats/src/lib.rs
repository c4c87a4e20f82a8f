//! Statistics of extensive stresses: continuum theory and distribution fits.
//!
//! Starts with what Case 1 needs first: the gravity solution (eqs. 3-5 of paper.md) and
//! the exponential fit of a normal extensive stress (eq. 2) with its exact confidence
//! interval and the Kolmogorov-Smirnov test. Fits work on plain slices so that they can be
//! fed from polars columns (`ChunkedArray::into_no_null_iter`) or from anything else.

pub mod fit;
pub mod theory;

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum StatsError {
    #[error("{what}: {message}")]
    Sample { what: &'static str, message: String },
}
