//! A joint path as the controller's [`Reference`]: the desired joint state of the path and, by
//! forward kinematics, the end-effector motion it implies; and the tracking metrics of the
//! tasks on such a path.

use core::cell::RefCell;

use nalgebra::SVector;

use super::{JointSample, JointWaypoints};
use crate::algorithms::{
    self, ReferenceFrame, forward_kinematics_acc, frame_classical_acceleration, frame_placement,
    frame_velocity,
};
use crate::contact::FrameReference;
use crate::controller::{NodeReference, Reference};
use crate::multibody::{Data, Model};
use crate::spatial::Se3;

/// The end-effector reference of frame `ee` that joint motion `joints` implies: its placement,
/// twist and classical acceleration in LOCAL_WORLD_ALIGNED axes, by a forward-kinematics pass
/// on `data`. `Err` only for a frame the model does not have.
pub fn ee_reference<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    ee: usize,
    joints: &JointSample<NV>,
) -> Result<FrameReference, algorithms::Error> {
    forward_kinematics_acc(model, data, &joints.q, &joints.v, &joints.a);
    let lwa = ReferenceFrame::LocalWorldAligned;
    Ok(FrameReference {
        placement: frame_placement(model, data, ee)?,
        twist: frame_velocity(model, data, ee, lwa)?,
        acceleration: frame_classical_acceleration(model, data, ee, lwa)?,
    })
}

/// Timed joint waypoints of `model` ([`JointWaypoints`]) followed by the controller: at each
/// node the path's joint state, and the end-effector motion of frame `ee` it implies
/// ([`ee_reference`]). It owns its forward-kinematics scratch, so sampling needs no `&mut`;
/// a sample that cannot be computed (a frame the model lacks, a re-entrant call) is not
/// finite, which makes the controller's tick give the safe command.
pub struct JointPathReference<'m, P, const NV: usize> {
    model: &'m Model<NV>,
    ee: usize,
    path: JointWaypoints<P, NV>,
    data: RefCell<Data<NV>>,
}

impl<'m, P: AsRef<[(f64, SVector<f64, NV>)]>, const NV: usize> JointPathReference<'m, P, NV> {
    /// `path` for frame `ee` of `model`; `Err` when the model has no frame `ee`.
    pub fn new(
        model: &'m Model<NV>,
        ee: usize,
        path: JointWaypoints<P, NV>,
    ) -> Result<Self, algorithms::Error> {
        let reference = JointPathReference {
            model,
            ee,
            path,
            data: RefCell::new(Data::new()),
        };
        let first = reference.path.sample(f64::NEG_INFINITY);
        ee_reference(model, &mut reference.data.borrow_mut(), ee, &first)?;
        Ok(reference)
    }

    /// The joint path.
    pub fn path(&self) -> &JointWaypoints<P, NV> {
        &self.path
    }
}

impl<P: AsRef<[(f64, SVector<f64, NV>)]>, const NV: usize> Reference<NV>
    for JointPathReference<'_, P, NV>
{
    fn at(&self, t: f64) -> NodeReference<NV> {
        let joints = self.path.sample(t);
        let ee = self
            .data
            .try_borrow_mut()
            .ok()
            .and_then(|mut data| ee_reference(self.model, &mut data, self.ee, &joints).ok());
        match ee {
            Some(ee) => NodeReference {
                q: joints.q,
                v: joints.v,
                ee,
            },
            None => NodeReference {
                q: SVector::repeat(f64::NAN),
                v: SVector::zeros(),
                ee: FrameReference::at_rest(Se3::IDENTITY),
            },
        }
    }
}

/// Number of base joints leading the configuration (x, y, yaw).
pub const BASE_JOINTS: usize = 3;

/// How a task's tracking is scored against the desired joint state: the root mean square over
/// the arm's positions (carrying) or the base's velocities (pushing, pulling: reaching a
/// desired base velocity).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrackingMetric {
    /// RMS of `q_d − q` over the arm joints (rad).
    ArmPosition,
    /// RMS of `v_d − v` over the base joints (m/s, rad/s).
    BaseVelocity,
}

impl TrackingMetric {
    /// The metric of a robot at `(q, v)` against `desired`.
    pub fn error<const NV: usize>(
        self,
        desired: &JointSample<NV>,
        q: &SVector<f64, NV>,
        v: &SVector<f64, NV>,
    ) -> f64 {
        let base = BASE_JOINTS.min(NV);
        let (d, a) = match self {
            TrackingMetric::ArmPosition => (&desired.q.as_slice()[base..], &q.as_slice()[base..]),
            TrackingMetric::BaseVelocity => (&desired.v.as_slice()[..base], &v.as_slice()[..base]),
        };
        let sum: f64 = d.iter().zip(a).map(|(x, y)| (x - y) * (x - y)).sum();
        libm::sqrt(sum / d.len().max(1) as f64)
    }

    /// The metric's name (`arm_position`, `base_velocity`).
    pub const fn name(self) -> &'static str {
        match self {
            TrackingMetric::ArmPosition => "arm_position",
            TrackingMetric::BaseVelocity => "base_velocity",
        }
    }
}

impl core::str::FromStr for TrackingMetric {
    type Err = &'static str;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "arm_position" => Ok(TrackingMetric::ArmPosition),
            "base_velocity" => Ok(TrackingMetric::BaseVelocity),
            _ => Err("expected arm_position or base_velocity"),
        }
    }
}
