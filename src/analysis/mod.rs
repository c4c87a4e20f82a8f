//! Analyses of ensembles, a library the CLI only calls: read an ensemble and compare it
//! with theory (`analyze`), its tables and report (`report`), figures (`figures`), the row
//! correlation (`correlation`), the samples grouped by point or row (`samples`), how Case 2's
//! footings ended (`outcomes`), the stress state at each point under a footing (`state`),
//! several ensembles side by side (`compare`), what a folder holds (`inventory`).

pub mod analyze;
pub mod compare;
pub mod correlation;
pub mod figures;
pub mod inventory;
pub mod k0;
pub mod laws;
pub mod outcomes;
pub mod report;
pub mod samples;
pub mod state;

/// Why an analysis failed.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error("{0}")]
    Table(String),
    #[error(transparent)]
    Io(#[from] geo_io::IoError),
    #[error(transparent)]
    Config(#[from] geo_sim::ConfigError),
    #[error(transparent)]
    Stats(#[from] geo_stats::StatsError),
    #[error(transparent)]
    Plot(#[from] geo_plot::PlotError),
    #[error(transparent)]
    Report(#[from] samples::ReportError),
}
