//! acMPC (section III): the SMD parameters of eq. (3) adapted online by a gradient law in the
//! style of Slotine & Li ("On the adaptive control of robot manipulators", IJRR 1987), as the
//! paper's reference [2] and Minniti et al. (ICRA 2021) use it, with one hand-tuned set of gains
//! for every task.
//!
//! The wrench of eq. (3) is linear in θ = `[m, I_xx, I_yy, I_zz, b, κ, f_sx, f_sy, f_sz]`
//! ([`Params::values`]): `λ = Y θ` with the 6 × 9 regressor
//!
//! ```text
//!        m     I_xx..I_zz        b     κ     f_s
//! lin_i  ẍ_i   0                 ν_i   e_i   δ_ij
//! ang_i  0     ẍ_{3+i} δ_ij      ν_3+i e_3+i 0
//! ```
//!
//! (ẍ the eq. 4 surrogate of [`EeMotion::acceleration`](super::EeMotion), ν the twist, e the pose
//! error; the moment of `f_s` about the end effector is left out of Y, it is small for a grasp
//! near the flange and would tie the law to the kinematics). With the sliding variable
//! `s = ė + Λ e` on the end-effector errors, the law is
//!
//! `θ̂ ← Π(θ̂ + dt Γ Yᵀ s)`
//!
//! with Π the projection onto [`Bounds`] (mass, inertia, damping, stiffness in `[0, max]`,
//! `|f_s|` per component ≤ max). The sign: Slotine–Li write `θ̂̇ = −Γ Yᵀ s` with
//! `s = ẋ − ẋ_r` (actual minus reference); our errors are desired minus actual
//! ([`crate::contact`]), so our s is the negative of theirs and the law reads `+Γ Yᵀ s`. When the
//! end effector lags the reference (a payload pulling it down makes `e_z > 0`), `f_sz` grows
//! until the MPC supplies the missing force.

use nalgebra::{Vector3, Vector6};

use super::{
    Bounds, Error, Estimate, Estimator, Observation, Params, Status, check_inputs, estimate_of,
};

/// The hand-tuned gains of the adaptation law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveGains {
    /// The diagonal of Γ, one adaptation rate per parameter (≥ 0; 0 freezes the parameter).
    pub gamma: Params,
    /// The diagonal of Λ in `s = ė + Λ e` (1/s, ≥ 0).
    pub lambda: Vector6<f64>,
}

/// The acMPC estimator: θ̂ adapted by the projected gradient law of the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveControl {
    gains: AdaptiveGains,
    bounds: Bounds,
    static_offset: Vector3<f64>,
    theta: Params,
    rejected: u32,
}

impl AdaptiveControl {
    /// An estimator starting from θ̂ = 0; [`Error::InvalidConfig`] for a negative or
    /// non-finite gain, invalid bounds or a non-finite offset.
    pub fn new(
        gains: AdaptiveGains,
        bounds: Bounds,
        static_offset: Vector3<f64>,
    ) -> Result<Self, Error> {
        bounds.validate()?;
        let gains_ok = gains
            .gamma
            .values()
            .iter()
            .chain(gains.lambda.iter())
            .all(|g| g.is_finite() && *g >= 0.0);
        if !gains_ok || !static_offset.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidConfig);
        }
        Ok(AdaptiveControl {
            gains,
            bounds,
            static_offset,
            theta: Params::ZERO,
            rejected: 0,
        })
    }

    /// `Yᵀ s` for the motion of `observation`, in the order of [`Params::values`].
    pub fn regressor_times_sliding<const EX: usize>(
        &self,
        observation: &Observation<EX>,
    ) -> [f64; 9] {
        let ee = &observation.ee;
        let s = ee.twist_error + self.gains.lambda.component_mul(&ee.pose_error);
        let lin = |v: &Vector6<f64>| v[0] * s[0] + v[1] * s[1] + v[2] * s[2];
        [
            lin(&ee.acceleration),
            ee.acceleration[3] * s[3],
            ee.acceleration[4] * s[4],
            ee.acceleration[5] * s[5],
            ee.twist.dot(&s),
            ee.pose_error.dot(&s),
            s[0],
            s[1],
            s[2],
        ]
    }

    /// The current estimate θ̂ (the same for every `EX`).
    pub fn estimate(&self) -> Estimate {
        let status = Status {
            rejected: self.rejected,
            ..Status::NONE
        };
        estimate_of(&self.theta, &self.static_offset, status)
    }
}

impl<const EX: usize> Estimator<EX> for AdaptiveControl {
    fn update(&mut self, observation: &Observation<EX>, dt: f64) -> Result<Estimate, Error> {
        check_inputs(observation, dt)?;
        let ys = self.regressor_times_sliding(observation);
        let gamma = self.gains.gamma.values();
        let theta = self.theta.values();
        let next = Params::from_values(core::array::from_fn(|i| theta[i] + dt * gamma[i] * ys[i]));
        if next.is_finite() {
            self.theta = self.bounds.project(&next);
        } else {
            // Finite but huge errors can overflow the product: keep the previous estimate.
            self.rejected = self.rejected.saturating_add(1);
        }
        Ok(self.estimate())
    }

    fn estimate(&self) -> Estimate {
        AdaptiveControl::estimate(self)
    }

    fn reset(&mut self) {
        self.theta = Params::ZERO;
        self.rejected = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapt::EeMotion;

    fn gains() -> AdaptiveGains {
        AdaptiveGains {
            gamma: Params::from_values([2.0, 0.5, 0.5, 0.5, 1.0, 3.0, 10.0, 10.0, 10.0]),
            lambda: Vector6::repeat(4.0),
        }
    }

    fn observation(ee: EeMotion) -> Observation<1> {
        Observation { e_x: [0.0], ee }
    }

    #[test]
    fn a_sagging_end_effector_raises_the_static_force_and_the_stiffness() {
        let mut ac = AdaptiveControl::new(gains(), Bounds::DEFAULT, Vector3::zeros()).unwrap();
        // The end effector hangs 1 cm below its reference, at rest.
        let ee = EeMotion {
            pose_error: Vector6::new(0.0, 0.0, 0.01, 0.0, 0.0, 0.0),
            ..EeMotion::ZERO
        };
        let dt = 0.01;
        let e = ac.update(&observation(ee), dt).unwrap();
        // s = Λ e = 0.04 on z: f_sz += dt·10·0.04, κ += dt·3·(0.01·0.04).
        assert!((e.params.static_force[2] - dt * 10.0 * 0.04).abs() < 1e-15);
        assert!((e.params.stiffness - dt * 3.0 * 0.01 * 0.04).abs() < 1e-15);
        assert_eq!(e.params.mass, 0.0);
        let mut last = e.params.static_force[2];
        for _ in 0..100 {
            let f = ac.update(&observation(ee), dt).unwrap().params.static_force[2];
            assert!(f > last);
            last = f;
        }
        assert!((e.environment.static_force.z - e.params.static_force[2]).abs() < 1e-15);
    }

    #[test]
    fn projection_keeps_mass_damping_and_stiffness_non_negative_and_bounded() {
        let mut ac = AdaptiveControl::new(gains(), Bounds::DEFAULT, Vector3::zeros()).unwrap();
        // Behind the reference but moving past it: s = ė + Λ e = −2 + 0.4 < 0 and e > 0, so
        // Yᵀ s < 0 for m, I, b and κ.
        let ee = EeMotion {
            pose_error: Vector6::repeat(0.1),
            twist_error: Vector6::repeat(-2.0),
            twist: Vector6::repeat(1.0),
            acceleration: Vector6::repeat(2.0),
        };
        for _ in 0..1000 {
            let p = ac.update(&observation(ee), 0.01).unwrap().params;
            assert!(p.mass >= 0.0 && p.damping >= 0.0 && p.stiffness >= 0.0);
            assert!(p.inertia.iter().all(|i| *i >= 0.0));
        }
        let p = ac.estimate().params;
        assert_eq!((p.mass, p.damping, p.stiffness), (0.0, 0.0, 0.0));
        // f_s is not sign-constrained: 1000 steps of dt·Γ·s = 0.01·10·(−1.6).
        assert!(p.static_force.iter().all(|f| (f + 160.0).abs() < 1e-9));
        // The opposite motion saturates at the upper bounds.
        let flip = EeMotion {
            pose_error: -ee.pose_error,
            twist_error: -ee.twist_error,
            ..ee
        };
        for _ in 0..100_000 {
            ac.update(&observation(flip), 0.01).unwrap();
        }
        let p = ac.estimate().params;
        assert_eq!(p.mass, Bounds::DEFAULT.mass_max);
        assert_eq!(p.damping, Bounds::DEFAULT.damping_max);
    }

    #[test]
    fn overflowing_updates_are_rejected_and_counted() {
        let mut ac = AdaptiveControl::new(gains(), Bounds::DEFAULT, Vector3::zeros()).unwrap();
        let ee = EeMotion {
            pose_error: Vector6::repeat(1.0e200),
            twist_error: Vector6::repeat(1.0e200),
            twist: Vector6::repeat(-1.0e200),
            acceleration: Vector6::repeat(1.0e200),
        };
        let e = ac.update(&observation(ee), 0.01).unwrap();
        assert_eq!(e.status.rejected, 1);
        assert_eq!(e.params, Params::ZERO);
        Estimator::<1>::reset(&mut ac);
        assert_eq!(ac.estimate().status.rejected, 0);
    }

    #[test]
    fn negative_gains_are_refused() {
        let mut g = gains();
        g.lambda[2] = -1.0;
        assert_eq!(
            AdaptiveControl::new(g, Bounds::DEFAULT, Vector3::zeros()).err(),
            Some(Error::InvalidConfig)
        );
    }
}
