//! Timed joint waypoints.

use nalgebra::SVector;

use super::{ReferenceError, check, segment};

/// Desired joint positions, velocities and accelerations at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSample<const N: usize> {
    /// `q_d`.
    pub q: SVector<f64, N>,
    /// `q̇_d`.
    pub v: SVector<f64, N>,
    /// `q̈_d`.
    pub a: SVector<f64, N>,
}

impl<const N: usize> JointSample<N> {
    /// Holding `q` at rest.
    pub fn at_rest(q: SVector<f64, N>) -> Self {
        JointSample {
            q,
            v: SVector::zeros(),
            a: SVector::zeros(),
        }
    }

    /// `q = from + (to − from) s`, `q̇ = (to − from) ṡ`, `q̈ = (to − from) s̈` at the progress
    /// `(s, ṡ, s̈)` of a segment (e.g. [`MinJerk::sample`](super::MinJerk::sample)).
    pub fn between(
        from: &SVector<f64, N>,
        to: &SVector<f64, N>,
        (s, ds, dds): (f64, f64, f64),
    ) -> Self {
        let d = to - from;
        JointSample {
            q: from + d * s,
            v: d * ds,
            a: d * dds,
        }
    }
}

/// Joint configurations at strictly increasing times (s), joined by minimum-jerk segments at
/// rest at every waypoint (see the [module](super)). The waypoints live in `P`: a borrowed
/// slice or a fixed-capacity vector on the target, a `Vec` on a host (capacity in the type,
/// length at run time).
///
/// ```
/// use gmlmpc_core::reference::JointWaypoints;
/// use nalgebra::SVector;
/// let points = [(0.0, SVector::from([0.0, 1.0])), (2.0, SVector::from([1.0, 1.0]))];
/// let path = JointWaypoints::new(&points)?;
/// assert_eq!(path.sample(1.0).q, SVector::from([0.5, 1.0])); // half way at half time
/// assert_eq!(path.sample(5.0).v, SVector::<f64, 2>::zeros()); // held at rest after the end
/// # Ok::<(), gmlmpc_core::reference::ReferenceError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointWaypoints<P, const N: usize> {
    points: P,
}

impl<P: AsRef<[(f64, SVector<f64, N>)]>, const N: usize> JointWaypoints<P, N> {
    /// The waypoints `(time, q)`; refused when empty, not finite or not strictly increasing in
    /// time.
    pub fn new(points: P) -> Result<Self, ReferenceError> {
        check(
            points.as_ref(),
            |p| p.0,
            |p| p.1.iter().all(|x| x.is_finite()),
        )?;
        Ok(JointWaypoints { points })
    }

    /// The waypoints.
    pub fn points(&self) -> &[(f64, SVector<f64, N>)] {
        self.points.as_ref()
    }

    /// The time of the last waypoint (s), from which the path is held.
    pub fn end(&self) -> f64 {
        self.points().last().map_or(0.0, |p| p.0)
    }

    /// The desired joint state at `t` (s).
    pub fn sample(&self, t: f64) -> JointSample<N> {
        let points = self.points();
        let times = |i: usize| points.get(i).map(|p| p.0);
        let (i, profile) = segment(times, points.len(), t);
        let here = points.get(i).map_or_else(SVector::zeros, |p| p.1);
        match (profile, points.get(i + 1)) {
            (Some(profile), Some(next)) => JointSample::between(&here, &next.1, profile.sample(t)),
            _ => JointSample::at_rest(here),
        }
    }
}
