//! Timed references: joint waypoints and end-effector poses at given times, interpolated by
//! minimum-jerk segments (Flash & Hogan 1985) that start and end at rest at every waypoint.
//!
//! - [`MinJerk`]: the normalised progress `s(τ) = 10 τ³ − 15 τ⁴ + 6 τ⁵` of one segment.
//! - [`JointWaypoints`]: timed joint configurations; between waypoints `i` and `i + 1`,
//!   `q(t) = q_i + (q_{i+1} − q_i) s(t)`.
//! - [`PoseWaypoints`]: timed end-effector placements; between two of them the position moves
//!   along the straight line and the orientation about the fixed axis of `log3(R_iᵀ R_{i+1})`
//!   by the same progress, with twist and acceleration in world axes (LOCAL_WORLD_ALIGNED, as
//!   [`FrameReference`](crate::contact::FrameReference) holds them).
//! - [`JointPathReference`]: joint waypoints as the controller's
//!   [`Reference`](crate::controller::Reference), the end-effector motion from forward
//!   kinematics ([`ee_reference`]); [`TrackingMetric`] scores a run against it.
//!
//! Nothing allocates: [`JointWaypoints`] holds its waypoints in storage of the caller's choice
//! (a slice, a fixed-capacity vector), [`PoseWaypoints`] borrows them. Both check them once, at
//! construction: at least one waypoint, every entry finite, times strictly increasing
//! ([`ReferenceError`]). Sampling cannot fail: before the first time the first waypoint is held,
//! after the last time the last one, both at rest; a NaN time holds the first waypoint.

mod joints;
mod kinematic;
mod min_jerk;
mod pose;
#[cfg(test)]
mod tests;

pub use joints::{JointSample, JointWaypoints};
pub use kinematic::{BASE_JOINTS, JointPathReference, TrackingMetric, ee_reference};
pub use min_jerk::MinJerk;
pub use pose::PoseWaypoints;

/// Why waypoints are refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceError {
    /// No waypoint.
    Empty,
    /// Waypoint `index` has a NaN or infinite time or value.
    NonFinite {
        /// The waypoint's index.
        index: usize,
    },
    /// Waypoint `index`'s time is not after the previous waypoint's.
    NonIncreasing {
        /// The waypoint's index.
        index: usize,
    },
}

impl core::fmt::Display for ReferenceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ReferenceError::Empty => write!(f, "no waypoint"),
            ReferenceError::NonFinite { index } => {
                write!(f, "waypoint {index}: a time or value is not finite")
            }
            ReferenceError::NonIncreasing { index } => {
                write!(
                    f,
                    "waypoint {index}: its time is not after the previous one's"
                )
            }
        }
    }
}

/// Checks timed waypoints (`time` of each, `finite` whether its values are finite) and returns
/// their count.
fn check<W>(
    waypoints: &[W],
    time: impl Fn(&W) -> f64,
    finite: impl Fn(&W) -> bool,
) -> Result<usize, ReferenceError> {
    if waypoints.is_empty() {
        return Err(ReferenceError::Empty);
    }
    let mut previous = f64::NEG_INFINITY;
    for (index, w) in waypoints.iter().enumerate() {
        let t = time(w);
        if !t.is_finite() || !finite(w) {
            return Err(ReferenceError::NonFinite { index });
        }
        if t <= previous {
            return Err(ReferenceError::NonIncreasing { index });
        }
        previous = t;
    }
    Ok(waypoints.len())
}

/// The segment of `times` (strictly increasing, non-empty) that `t` falls in: `(i, profile)`
/// between waypoints `i` and `i + 1`, or `(i, None)` holding waypoint `i` before the first
/// time (or at a NaN `t`, i = 0) and from the last time on.
fn segment(times: impl Fn(usize) -> Option<f64>, len: usize, t: f64) -> (usize, Option<MinJerk>) {
    // The number of waypoints at or before t: the segment starts at the last of them.
    let (mut lo, mut hi) = (0, len);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if times(mid).is_some_and(|tm| tm <= t) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    let Some(i) = lo.checked_sub(1) else {
        return (0, None);
    };
    match (times(i), times(i + 1)) {
        (Some(start), Some(end)) => (
            i,
            Some(MinJerk {
                start,
                duration: end - start,
            }),
        ),
        _ => (i, None),
    }
}
