//! A task's reference: the desired joint trajectory and, from its forward kinematics, the
//! end-effector reference (placement, twist, classical acceleration; LOCAL_WORLD_ALIGNED) that
//! the MPC's tracking cost and the contact model's PD surrogate (eq. 4) use.

use std::sync::Mutex;

use gmlmpc_core::algorithms;
use gmlmpc_core::contact::FrameReference;
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::reference::ee_reference;

use super::{JointSample, JointTrajectory};

/// The desired joint state and end-effector motion at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSample<const NV: usize> {
    /// Desired joint state `x_d = (q_d, q̇_d)` and `q̈_d`.
    pub joints: JointSample<NV>,
    /// The end effector's reference, the forward kinematics of `joints`.
    pub ee: FrameReference,
}

/// A joint trajectory of a robot and the end-effector motion it implies.
#[derive(Debug)]
pub struct TaskReference<const NV: usize> {
    model: &'static Model<NV>,
    ee: usize,
    trajectory: JointTrajectory<NV>,
    /// Scratch of the forward kinematics (a lock so that a task can be shared between threads).
    data: Mutex<Box<Data<NV>>>,
}

impl<const NV: usize> Clone for TaskReference<NV> {
    fn clone(&self) -> Self {
        TaskReference {
            model: self.model,
            ee: self.ee,
            trajectory: self.trajectory.clone(),
            data: Mutex::new(Box::new(Data::new())),
        }
    }
}

impl<const NV: usize> TaskReference<NV> {
    /// The reference of `trajectory` for frame `ee` of `model`.
    pub fn new(model: &'static Model<NV>, ee: usize, trajectory: JointTrajectory<NV>) -> Self {
        TaskReference {
            model,
            ee,
            trajectory,
            data: Mutex::new(Box::new(Data::new())),
        }
    }

    /// The joint trajectory.
    pub fn trajectory(&self) -> &JointTrajectory<NV> {
        &self.trajectory
    }

    /// The desired joint state and end-effector motion at time `t` (s). `Err` only for an
    /// end-effector frame the model does not have.
    pub fn sample(&self, t: f64) -> Result<ReferenceSample<NV>, algorithms::Error> {
        let joints = self.trajectory.sample(t);
        // A panic elsewhere cannot leave the scratch inconsistent: every use rewrites it.
        let mut data = self
            .data
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let ee = ee_reference(self.model, &mut data, self.ee, &joints)?;
        Ok(ReferenceSample { joints, ee })
    }
}
