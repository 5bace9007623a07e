//! A known environment: the estimator that always returns the same parameters — the "oracle"
//! of the closed-loop checks (the true parameters handed to the controller), or a hand-set
//! environment.

use nalgebra::Vector3;

use super::{Bounds, Error, Estimate, Estimator, Observation, Params, Status, check_inputs};

/// The estimator of a known environment: always the parameters it was built with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixed {
    estimate: Estimate,
}

impl Fixed {
    /// The environment `params` with the static force applied at `static_offset`
    /// (end-effector axes); [`Error::InvalidConfig`] unless `params` is within `bounds` and
    /// the offset finite.
    ///
    /// ```
    /// use gmlmpc_core::adapt::{Bounds, Estimator, Fixed, Observation, EeMotion, Params};
    /// use nalgebra::Vector3;
    /// // A 12 kg payload at the flange, held against gravity.
    /// let payload = Params { mass: 12.0, static_force: [0.0, 0.0, 12.0 * 9.81], ..Params::ZERO };
    /// let mut oracle = Fixed::new(payload, Vector3::zeros(), &Bounds::DEFAULT)?;
    /// let e = oracle.update(&Observation { e_x: [0.0; 3], ee: EeMotion::ZERO }, 0.01)?;
    /// assert_eq!(e.params, payload);
    /// # Ok::<(), gmlmpc_core::adapt::Error>(())
    /// ```
    pub fn new(
        params: Params,
        static_offset: Vector3<f64>,
        bounds: &Bounds,
    ) -> Result<Self, Error> {
        bounds.validate()?;
        if !bounds.contains(&params) {
            return Err(Error::InvalidConfig);
        }
        if !static_offset.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidConfig);
        }
        Ok(Fixed {
            estimate: Estimate {
                params,
                environment: params.environment(&static_offset)?,
                status: Status::NONE,
            },
        })
    }
}

impl<const EX: usize> Estimator<EX> for Fixed {
    fn update(&mut self, observation: &Observation<EX>, dt: f64) -> Result<Estimate, Error> {
        check_inputs(observation, dt)?;
        Ok(self.estimate)
    }

    fn estimate(&self) -> Estimate {
        self.estimate
    }

    /// The environment is known: nothing to forget.
    fn reset(&mut self) {}
}
