//! The one error of the URDF reader: a single line naming the file, the element and the problem.

use core::fmt;

/// A malformed or unsupported robot description.
///
/// Displays as one line, `FILE:LINE: ELEMENT: PROBLEM`, for example
/// `arm.urdf:12: <link name="l1"> <inertial> <mass>: mass must be positive, got 0`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UrdfError {
    /// The file (or the name given for an in-memory text).
    pub file: String,
    /// 1-based line of the offending element (the `<robot>` line for whole-model problems);
    /// 0 when the problem is with the file itself (then the line is not printed).
    pub line: u32,
    /// The element, with its enclosing `<link>`/`<joint>` and its name.
    pub element: String,
    /// What is wrong, in plain words.
    pub problem: String,
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}: {}", self.file, self.element, self.problem)
        } else {
            write!(
                f,
                "{}:{}: {}: {}",
                self.file, self.line, self.element, self.problem
            )
        }
    }
}

impl std::error::Error for UrdfError {}
