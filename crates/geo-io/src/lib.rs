//! The Parquet files of mesogeo, with the columns of `geo_core::schema` (documented in
//! `docs/output-format.md`).
//!
//! Plain Parquet (no extension types, no pandas metadata needed): pandas, pyarrow and polars
//! read it as is. Every file carries an `experiment` column so parts concatenate. Files are
//! written to a hidden temporary name and renamed when complete, so a reader never sees a
//! torn file under a final name; in a run folder `summary.parquet` is renamed last and its
//! presence marks a complete experiment.

mod bed;
mod frames;
mod parts;
mod read;
mod vtk;
mod write;

pub use bed::{bed_frames, read_bed};
pub use frames::{
    Summary, contacts_frame, footing_frame, frame, particles_frame, profile_frame, samples_frame,
    stress_frame, summary_frame,
};
pub use parts::{Census, census, find_files, find_parts, read_parts};
pub use read::{column_f64, column_str, column_u64, read_run};
pub use vtk::{write_box_vtp, write_contacts_vtp, write_disks_vtp, write_footing_vtp, write_pvd};
pub use write::{
    ExperimentFiles, file_metadata, read_parquet, write_experiment, write_parquet_atomic,
    write_text_atomic,
};

use thiserror::Error;

#[derive(Debug, Error)]
pub enum IoError {
    #[error("{path}: {source}")]
    File {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a readable Parquet file: {message}")]
    Parquet { path: String, message: String },
    #[error("{path}: {message}")]
    Column { path: String, message: String },
    #[error("building table {table}: {message}")]
    Frame {
        table: &'static str,
        message: String,
    },
}
