//! Timed end-effector placements.

use nalgebra::Vector3;

use super::{ReferenceError, check, segment};
use crate::contact::FrameReference;
use crate::spatial::{Motion, Se3, exp3, log3};

/// End-effector placements (in the world frame) at strictly increasing times (s), borrowed,
/// joined by minimum-jerk segments at rest at every waypoint: between placements `a` and `b`
/// with progress `s`, `p(t) = p_a + (p_b − p_a) s` and `R(t) = R_a exp3(s ω)` with
/// `ω = log3(R_aᵀ R_b)`, so the twist is `(Δp ṡ, R_a ω ṡ)` and the acceleration
/// `(Δp s̈, R_a ω s̈)` in world axes. Rotations of π between two waypoints have no unique
/// axis: `log3` picks one.
///
/// ```
/// use gmlmpc_core::reference::PoseWaypoints;
/// use gmlmpc_core::spatial::{Se3, exp3};
/// use nalgebra::Vector3;
/// let turned = Se3::new(exp3(&Vector3::new(0.0, 0.0, 1.0)), Vector3::new(1.0, 0.0, 0.0));
/// let points = [(0.0, Se3::IDENTITY), (1.0, turned)];
/// let path = PoseWaypoints::new(&points)?;
/// let half = path.sample(0.5);
/// assert!((half.placement.translation - Vector3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
/// assert!((half.placement.rotation - exp3(&Vector3::new(0.0, 0.0, 0.5))).norm() < 1e-15);
/// # Ok::<(), gmlmpc_core::reference::ReferenceError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseWaypoints<'a> {
    points: &'a [(f64, Se3)],
}

impl<'a> PoseWaypoints<'a> {
    /// The waypoints `(time, placement)`; refused when empty, not finite or not strictly
    /// increasing in time. The rotations are taken as given (orthonormal, det +1).
    pub fn new(points: &'a [(f64, Se3)]) -> Result<Self, ReferenceError> {
        let finite = |p: &(f64, Se3)| {
            let m = &p.1;
            m.rotation
                .iter()
                .chain(m.translation.iter())
                .all(|x| x.is_finite())
        };
        check(points, |p| p.0, finite)?;
        Ok(PoseWaypoints { points })
    }

    /// The waypoints.
    pub fn points(&self) -> &'a [(f64, Se3)] {
        self.points
    }

    /// The desired placement, twist and acceleration at `t` (s).
    pub fn sample(&self, t: f64) -> FrameReference {
        let times = |i: usize| self.points.get(i).map(|p| p.0);
        let (i, profile) = segment(times, self.points.len(), t);
        let here = self.points.get(i).map_or(Se3::IDENTITY, |p| p.1);
        let (Some(profile), Some((_, next))) = (profile, self.points.get(i + 1)) else {
            return FrameReference::at_rest(here);
        };
        let (s, ds, dds) = profile.sample(t);
        let dp = next.translation - here.translation;
        let w = log3(&(here.rotation.transpose() * next.rotation));
        let w_world: Vector3<f64> = here.rotation * w;
        FrameReference {
            placement: Se3::new(here.rotation * exp3(&(w * s)), here.translation + dp * s),
            twist: Motion::new(dp * ds, w_world * ds),
            acceleration: Motion::new(dp * dds, w_world * dds),
        }
    }
}
