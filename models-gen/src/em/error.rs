//! The errors of the EM trainer: one clear line each, never a panic.

use thiserror::Error;

/// Everything that can go wrong while loading data and fitting a mixture.
#[derive(Debug, Error)]
pub enum TrainError {
    /// The data file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not well-formed CSV (ragged row, bad quoting, no header, ...).
    #[error("{path}: malformed CSV: {message}")]
    Csv {
        /// The file.
        path: String,
        /// What the CSV reader said.
        message: String,
    },
    /// A column named on the command line is not in the header.
    #[error("{path}: no column named '{name}' in the header")]
    MissingColumn {
        /// The file.
        path: String,
        /// The column asked for.
        name: String,
    },
    /// A glob pattern matched no column of the header.
    #[error("{path}: the pattern '{pattern}' matches no column")]
    NoMatch {
        /// The file.
        path: String,
        /// The pattern.
        pattern: String,
    },
    /// A column was selected twice (named twice, or in both inputs and outputs).
    #[error("column '{name}' is selected more than once")]
    DuplicateColumn {
        /// The column.
        name: String,
    },
    /// A cell of a selected column is not a number.
    #[error("{path}: line {line}, column '{column}': '{value}' is not a number")]
    NonNumeric {
        /// The file.
        path: String,
        /// The 1-based line number in the file (the header is line 1).
        line: u64,
        /// The column.
        column: String,
        /// The cell as written.
        value: String,
    },
    /// A cell of a selected column is NaN or infinite.
    #[error("{path}: line {line}, column '{column}': '{value}' is not finite")]
    NonFinite {
        /// The file.
        path: String,
        /// The 1-based line number in the file (the header is line 1).
        line: u64,
        /// The column.
        column: String,
        /// The cell as written.
        value: String,
    },
    /// An input column has the same value in every row, so it cannot be standardised.
    #[error("column '{column}' is constant ({value}) over the training rows; drop it")]
    ConstantColumn {
        /// The column.
        column: String,
        /// Its only value.
        value: f64,
    },
    /// An output column has the same value in every row, and constant outputs are refused
    /// ([`ConstantOutputs::Refuse`](super::scaling::ConstantOutputs::Refuse)).
    #[error(
        "output column '{column}' is constant ({value}) over the training rows; drop it or pass --constant-outputs keep"
    )]
    ConstantOutput {
        /// The column.
        column: String,
        /// Its only value.
        value: f64,
    },
    /// Not enough rows: fewer than the parameters of one full-covariance Gaussian
    /// (`d(d+3)/2`), or fewer than `d + 1` per component.
    #[error(
        "{rows} rows are too few for K = {k} over {d} columns: need at least {needed} (the d(d+3)/2 parameters of one full-covariance Gaussian, and d + 1 rows per component)"
    )]
    TooFewRows {
        /// Rows available.
        rows: usize,
        /// Rows needed.
        needed: usize,
        /// Number of components.
        k: usize,
        /// Dimension.
        d: usize,
    },
    /// A row filter names a value that no row has, or the file has no data rows.
    #[error("{path}: no data rows{filter}")]
    NoRows {
        /// The file.
        path: String,
        /// The filter, as ` where COL = VALUE`, or empty.
        filter: String,
    },
    /// A setting is out of range.
    #[error("invalid setting: {0}")]
    Setting(String),
    /// A column's spread overflows (values near the f64 range).
    #[error("column '{column}': the values are too large to standardise")]
    Overflow {
        /// The column.
        column: String,
    },
    /// EM produced a non-finite parameter or likelihood (never written to a file).
    #[error("K = {k}: EM produced a non-finite model; check the data's scale and --reg-covar")]
    NonFiniteModel {
        /// Number of components.
        k: usize,
    },
    /// A covariance lost positive definiteness in every restart (reg_covar too small?).
    #[error(
        "K = {k}: a component covariance is not positive definite in every restart; increase --reg-covar"
    )]
    NotPositiveDefinite {
        /// Number of components.
        k: usize,
    },
}
