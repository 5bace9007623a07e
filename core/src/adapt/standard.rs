//! standardMPC (section III): classic MPC without adaptation, λ_c = 0.

use super::{Error, Estimate, Estimator, Observation, Params, Status, check_inputs};
use crate::contact::SmdEnvironment;

/// The estimator of standardMPC: always [`SmdEnvironment::NONE`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Standard;

impl Standard {
    /// The estimate of standard MPC: no parameters, no environment, no task.
    pub const ESTIMATE: Estimate = Estimate {
        params: Params::ZERO,
        environment: SmdEnvironment::NONE,
        status: Status::NONE,
    };
}

impl<const EX: usize> Estimator<EX> for Standard {
    fn update(&mut self, observation: &Observation<EX>, dt: f64) -> Result<Estimate, Error> {
        check_inputs(observation, dt)?;
        Ok(Self::ESTIMATE)
    }

    fn estimate(&self) -> Estimate {
        Self::ESTIMATE
    }

    fn reset(&mut self) {}
}
