//! The task's reference, sampled at the time of each node of the horizon: the desired joint
//! state (for the state regularisation) and the desired end-effector motion (for the
//! end-effector cost and the PD surrogate of eq. 4 in the contact model).

use nalgebra::SVector;

use crate::algorithms::{Error, forward_kinematics, frame_placement};
use crate::contact::FrameReference;
use crate::multibody::{Data, Model};

/// The reference at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeReference<const NV: usize> {
    /// Desired joint positions `q_d` (base first: x, y, yaw).
    pub q: SVector<f64, NV>,
    /// Desired joint velocities `v_d`.
    pub v: SVector<f64, NV>,
    /// Desired end-effector placement, twist and acceleration (LOCAL_WORLD_ALIGNED).
    pub ee: FrameReference,
}

impl<const NV: usize> NodeReference<NV> {
    /// Holding configuration `q` at rest: `v_d = 0` and the end effector where forward
    /// kinematics puts it (a kinematic pass on `data`).
    pub fn hold(
        model: &Model<NV>,
        data: &mut Data<NV>,
        frame_id: usize,
        q: &SVector<f64, NV>,
    ) -> Result<Self, Error> {
        forward_kinematics(model, data, q);
        Ok(NodeReference {
            q: *q,
            v: SVector::zeros(),
            ee: FrameReference::at_rest(frame_placement(model, data, frame_id)?),
        })
    }

    /// The desired state `x_d = (q_d, v_d)`.
    pub fn state<const NX: usize>(&self) -> SVector<f64, NX> {
        const { assert!(NX == 2 * NV, "x = (q, v)") };
        SVector::from_fn(|i, _| if i < NV { self.q[i] } else { self.v[i - NV] })
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        let ee = &self.ee;
        self.q
            .iter()
            .chain(self.v.iter())
            .chain(ee.placement.rotation.iter())
            .chain(ee.placement.translation.iter())
            .chain(ee.twist.to_vector().iter())
            .chain(ee.acceleration.to_vector().iter())
            .all(|x| x.is_finite())
    }
}

/// A task's reference as a function of time. The controller samples it at `t + k·dt` for the
/// nodes `k = 0 … H` of the horizon (`t` the measurement's time, `dt` the nodes' step).
pub trait Reference<const NV: usize> {
    /// The reference at time `t` (s). A non-finite entry makes the tick give the safe command.
    fn at(&self, t: f64) -> NodeReference<NV>;
}

/// A constant reference: the same at every instant.
impl<const NV: usize> Reference<NV> for NodeReference<NV> {
    fn at(&self, _t: f64) -> NodeReference<NV> {
        *self
    }
}
