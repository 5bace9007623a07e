//! Why a data collection or an experiment could not be completed.

use std::path::PathBuf;

use crate::closed_loop::RunError;
use crate::report::ReportError;
use crate::tasks::TaskError;

/// A failure of [`collect`](super::collect::collect) or an experiment, one line each.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A task could not be set up.
    #[error("{0}")]
    Task(#[from] TaskError),
    /// A closed-loop run could not be made.
    #[error("{0}")]
    Run(#[from] RunError),
    /// A report file could not be written.
    #[error("{0}")]
    Report(#[from] ReportError),
    /// A folder or file could not be created or written.
    #[error("{path}: {source}")]
    Io {
        /// The folder or file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A training run's plant diverged (training data must come from whole runs).
    #[error("{0}: the plant diverged")]
    Diverged(String),
    /// The build's mixtures do not hold a model an experiment needs.
    #[error("{0}")]
    Models(String),
    /// The settings of a collection or an experiment are out of range.
    #[error("{0}")]
    InvalidSettings(&'static str),
    /// An invariant of the experiment code itself was broken.
    #[error("internal error: {0}")]
    Internal(&'static str),
}
