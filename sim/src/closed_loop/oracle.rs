//! The oracle estimator: the task's true environment, fixed
//! ([`TrueEnvironment::environment`](crate::tasks::TrueEnvironment::environment)).

use gmlmpc_core::adapt::{Error, Estimate, Estimator, Observation, Status};

use crate::tasks::TrueEnvironment;

/// Always the true environment. Unlike `adapt::Fixed`, which builds its wrench model from the
/// parameters (`B_env = b·I₆`, `K_env = κ·I₆`), it hands the MPC the linear-only damping and
/// stiffness of the true contact (see [`crate::tasks::truth`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Oracle(Estimate);

impl Oracle {
    /// The oracle of `truth`; `Err` for non-finite or negative parameters.
    pub fn new(truth: &TrueEnvironment) -> Result<Self, Error> {
        let environment = truth.environment();
        environment.validate().map_err(|_| Error::InvalidConfig)?;
        Ok(Oracle(Estimate {
            params: truth.params,
            environment,
            status: Status::NONE,
        }))
    }
}

impl<const EX: usize> Estimator<EX> for Oracle {
    fn update(&mut self, observation: &Observation<EX>, dt: f64) -> Result<Estimate, Error> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::InvalidTimeStep);
        }
        observation.validate()?;
        Ok(self.0)
    }

    fn estimate(&self) -> Estimate {
        self.0
    }

    fn reset(&mut self) {}
}
