//! lgmmMPC (section III): one mixture trained on the data of every task predicts the
//! environment parameters by GMR, `E[a | e_x]`, integrated by the update law of eq. (8) ([`Update`]).
//! With no task selection it cannot tell tasks with similar errors apart — the weakness the
//! paper shows.

use nalgebra::Vector3;

use super::{
    Bounds, Error, Estimate, Estimator, Observation, ParamMap, Params, Status, Update,
    check_inputs, estimate_of,
};
use crate::gmm::Regression;

/// The lgmmMPC estimator over a `DO`-output regression (e.g. `baked::SINGLE` with
/// [`ParamMap::A`], or a mixture predicting b and κ too with [`ParamMap::ALL`]); parameters the
/// map leaves out stay 0.
#[derive(Clone, Copy)]
pub struct SingleGmm<'a, const EX: usize, const DO: usize> {
    regression: &'a dyn Regression<EX, DO>,
    map: ParamMap<DO>,
    bounds: Bounds,
    update: Update,
    static_offset: Vector3<f64>,
    params: Params,
    rejected: u32,
}

impl<'a, const EX: usize, const DO: usize> SingleGmm<'a, EX, DO> {
    /// An estimator starting from no environment; [`Error::InvalidConfig`] for an invalid map,
    /// bounds, τ or a non-finite offset.
    pub fn new(
        regression: &'a dyn Regression<EX, DO>,
        map: ParamMap<DO>,
        bounds: Bounds,
        update: Update,
        static_offset: Vector3<f64>,
    ) -> Result<Self, Error> {
        map.validate()?;
        bounds.validate()?;
        update.validate()?;
        if !static_offset.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidConfig);
        }
        Ok(SingleGmm {
            regression,
            map,
            bounds,
            update,
            static_offset,
            params: Params::ZERO,
            rejected: 0,
        })
    }
}

/// One eq. (8) step of `update` from `current` with the GMR expectation of `regression` at
/// `e_x` read through `map`; `None` — a rejected prediction — when the expectation is
/// non-finite or out of `bounds`, or when the regression cannot predict there (typically
/// [`GmmError::Overflow`](crate::gmm::GmmError::Overflow), a point too far from its data; the
/// observation itself was checked finite before).
fn gmr_step<const EX: usize, const DO: usize>(
    regression: &dyn Regression<EX, DO>,
    map: &ParamMap<DO>,
    bounds: &Bounds,
    update: &Update,
    e_x: &[f64; EX],
    current: &Params,
    dt: f64,
) -> Option<Params> {
    let mean = regression.predict_mean(e_x).ok()?;
    update.step(current, &mean, map, bounds, dt)
}

impl<const EX: usize, const DO: usize> Estimator<EX> for SingleGmm<'_, EX, DO> {
    fn update(&mut self, observation: &Observation<EX>, dt: f64) -> Result<Estimate, Error> {
        check_inputs(observation, dt)?;
        match gmr_step(
            self.regression,
            &self.map,
            &self.bounds,
            &self.update,
            &observation.e_x,
            &self.params,
            dt,
        ) {
            Some(next) => self.params = next,
            None => self.rejected = self.rejected.saturating_add(1),
        }
        Ok(self.estimate())
    }

    fn estimate(&self) -> Estimate {
        let status = Status {
            rejected: self.rejected,
            ..Status::NONE
        };
        estimate_of(&self.params, &self.static_offset, status)
    }

    fn reset(&mut self) {
        self.params = Params::ZERO;
        self.rejected = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapt::EeMotion;
    use crate::adapt::test_mixtures::{Bank, regression};

    fn at(e_x: [f64; 2]) -> Observation<2> {
        Observation {
            e_x,
            ee: EeMotion::ZERO,
        }
    }

    #[test]
    fn converges_to_the_gmr_mean_and_rejects_absurd_predictions() {
        let bank = Bank::new();
        let update = Update::Filter { tau: 0.1 };
        let mut est = SingleGmm::new(
            &bank.a[0],
            ParamMap::A,
            Bounds::DEFAULT,
            update,
            Vector3::zeros(),
        )
        .unwrap();
        // Task 0's regression: E[m | e_x] = 3 + 2 (e_0 − 1), f_sz = 9.81 E[m].
        let o = at([1.5, 0.0]);
        let first = est.update(&o, 0.01).unwrap().params.mass;
        assert!((first - 0.1 * 4.0).abs() < 1e-12, "{first}");
        for _ in 0..500 {
            est.update(&o, 0.01).unwrap();
        }
        let p = Estimator::<2>::estimate(&est).params;
        assert!((p.mass - 4.0).abs() < 1e-9);
        assert!((p.static_force[2] - 9.81 * 4.0).abs() < 1e-8);
        // e_0 = 200 predicts m = 401 kg > 200 kg: rejected, counted, previous estimate kept.
        let e = est.update(&at([200.0, 0.0]), 0.01).unwrap();
        assert_eq!(e.status.rejected, 1);
        assert_eq!(e.params, p);
        // A point so far out that the Mahalanobis distance overflows: rejected too.
        let e = est.update(&at([1.0e200, 0.0]), 0.01).unwrap();
        assert_eq!(e.status.rejected, 2);
        assert_eq!(e.params, p);
        assert_eq!(e.status.task, None);
    }

    #[test]
    fn the_baked_single_mixture_plugs_in() {
        if let Some(single) = crate::gmm::baked::mobile_iiwa14::SINGLE {
            let map = ParamMap::<{ crate::gmm::baked::A_DIM }>::NONE;
            let est = SingleGmm::new(
                single,
                map,
                Bounds::DEFAULT,
                Update::Filter { tau: 0.1 },
                Vector3::zeros(),
            );
            assert!(est.is_ok());
        }
    }

    #[test]
    fn a_mixture_predicting_damping_and_stiffness_sets_them() {
        let r = regression::<9>([2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 19.62, 4.0, 7.0]);
        let mut est = SingleGmm::new(
            &r,
            ParamMap::ALL,
            Bounds::DEFAULT,
            Update::Filter { tau: 1.0e-3 },
            Vector3::zeros(),
        )
        .unwrap();
        let e = est.update(&at([0.0, 0.0]), 0.01).unwrap();
        assert_eq!((e.params.damping, e.params.stiffness), (4.0, 7.0));
        assert_eq!(
            e.environment.damping,
            nalgebra::Vector6::new(4.0, 4.0, 4.0, 0.0, 0.0, 0.0)
        );
    }
}
