//! The error of every mixture evaluation.

use core::fmt;

/// Why a mixture evaluation or construction failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GmmError {
    /// An input value is NaN or infinite.
    NonFinite,
    /// The input is finite but so far out that a Mahalanobis distance overflows.
    Overflow,
    /// Slice lengths do not match the mixture's dimensions (slice API of [`super::kernel`]).
    Shape,
    /// Construction data are invalid: a non-finite entry, a non-positive Cholesky diagonal,
    /// reciprocal or inverse scale, or a positive log-weight.
    InvalidModel,
}

impl fmt::Display for GmmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "non-finite input to a mixture",
            Self::Overflow => "mixture evaluation overflowed",
            Self::Shape => "slice lengths do not match the mixture",
            Self::InvalidModel => "invalid mixture data",
        })
    }
}
