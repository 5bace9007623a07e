//! The reaching task of the reference problem (`tests/fixtures/ocp/mobile_iiwa14_ocp.json`):
//! bring the end effector to a target while regularising state and torque, with torque limits
//! — the parameters in plain numbers, so a host can fill them from a file and a controller
//! from a table.

use nalgebra::{SVector, Vector3};

use super::action::ControlBounds;
use super::cost::{ControlRegularisation, FrameTranslation, StateRegularisation};
use super::free_fwd::{FreeFwdEuler, Integrator, TerminalCosts};
use crate::multibody::Model;

/// Running costs of the reaching task: state and control regularisation, EE translation.
pub type ReachingCosts<const NX: usize, const NU: usize> = (
    StateRegularisation<NX>,
    ControlRegularisation<NU>,
    FrameTranslation,
);

/// Terminal costs of the reaching task: state regularisation, EE translation.
pub type ReachingTerminalCosts<const NX: usize> = (StateRegularisation<NX>, FrameTranslation);

/// The numbers that define the reaching task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reaching<const NX: usize, const NU: usize> {
    /// Time step (s).
    pub dt: f64,
    /// Reference state of the state regularisation.
    pub x_ref: SVector<f64, NX>,
    /// Activation weights of the state regularisation (running and terminal).
    pub state_activation: SVector<f64, NX>,
    /// Weight of the running state regularisation.
    pub state_weight: f64,
    /// Reference control (e.g. the gravity torque at `x0`).
    pub u_ref: SVector<f64, NU>,
    /// Weight of the control regularisation.
    pub control_weight: f64,
    /// Target of the end-effector translation.
    pub target: Vector3<f64>,
    /// Weight of the running end-effector translation.
    pub ee_weight: f64,
    /// Weight of the terminal state regularisation.
    pub terminal_state_weight: f64,
    /// Weight of the terminal end-effector translation.
    pub terminal_ee_weight: f64,
    /// Torque bounds (BoxFDDP only).
    pub bounds: ControlBounds<NU>,
}

impl<const NX: usize, const NU: usize> Reaching<NX, NU> {
    /// A running node of the task (semi-implicit Euler, as in the reference).
    pub fn running<'m, const NV: usize>(
        &self,
        model: &'m Model<NV>,
        frame_id: usize,
    ) -> FreeFwdEuler<'m, ReachingCosts<NX, NU>, NV, NX, NU> {
        FreeFwdEuler {
            model,
            frame_id,
            dt: self.dt,
            integrator: Integrator::SemiImplicitEuler,
            costs: (
                StateRegularisation {
                    weight: self.state_weight,
                    reference: self.x_ref,
                    activation: self.state_activation,
                },
                ControlRegularisation {
                    weight: self.control_weight,
                    reference: self.u_ref,
                },
                FrameTranslation {
                    weight: self.ee_weight,
                    target: self.target,
                },
            ),
            bounds: Some(self.bounds),
            contact: None,
        }
    }

    /// The terminal node of the task.
    pub fn terminal<'m, const NV: usize>(
        &self,
        model: &'m Model<NV>,
        frame_id: usize,
    ) -> TerminalCosts<'m, ReachingTerminalCosts<NX>, NV, NX> {
        TerminalCosts {
            model,
            frame_id,
            costs: (
                StateRegularisation {
                    weight: self.terminal_state_weight,
                    reference: self.x_ref,
                    activation: self.state_activation,
                },
                FrameTranslation {
                    weight: self.terminal_ee_weight,
                    target: self.target,
                },
            ),
        }
    }
}
