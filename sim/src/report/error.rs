//! What can go wrong while writing or reading a report.

use std::path::PathBuf;

/// A report file that could not be written or read, or input that cannot be reported.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be created, written or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A CSV file could not be written or parsed.
    #[error("{path}: {message}")]
    Csv {
        /// The file (`<stream>` for an in-memory reader or writer).
        path: PathBuf,
        /// What is wrong, and where.
        message: String,
    },
    /// A plot could not be drawn or encoded.
    #[error("{path}: plotting failed: {message}")]
    Plot {
        /// The image file.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
    /// The data handed to a writer does not fit its shape.
    #[error("{0}")]
    Shape(String),
}
