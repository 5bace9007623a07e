//! The robot the plant simulates is not exactly the model the controller holds: each body's
//! mass, centre of mass and rotational inertia are perturbed, seeded.

use gmlmpc_core::multibody::Model;

use super::rng::SplitMix64;

/// Per-body perturbation of the inertial parameters, each drawn uniformly and independently:
/// `m ← m (1 + mass δ)`, `c ← c + com δ₃`, `I_c ← I_c (1 + inertia δ)` with `δ ∈ [−1, 1]` and
/// `δ₃ ∈ [−1, 1]³`. Scaling the rotational inertia by one positive factor keeps it positive
/// definite and its principal moments within the triangle inequality, so every perturbed body
/// is physical.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertialMismatch {
    /// Largest relative change of a body's mass (must be < 1).
    pub mass: f64,
    /// Largest shift of a body's centre of mass along each axis (m).
    pub com: f64,
    /// Largest relative change of a body's rotational inertia (must be < 1).
    pub inertia: f64,
    /// Seed of the draw: the same seed gives the same robot.
    pub seed: u64,
}

impl InertialMismatch {
    pub(crate) fn is_valid(&self) -> bool {
        let fraction = |x: f64| x.is_finite() && (0.0..1.0).contains(&x);
        fraction(self.mass) && fraction(self.inertia) && self.com.is_finite() && self.com >= 0.0
    }

    /// `model` with every body perturbed.
    pub(crate) fn apply<const NV: usize>(&self, model: &Model<NV>) -> Model<NV> {
        let mut rng = SplitMix64::new(self.seed);
        let mut out = *model;
        for joint in out.joints.iter_mut() {
            let body = &mut joint.inertia;
            body.mass *= 1.0 + self.mass * rng.symmetric();
            for c in body.com.iter_mut() {
                *c += self.com * rng.symmetric();
            }
            let scale = 1.0 + self.inertia * rng.symmetric();
            body.inertia = body.inertia.map(|row| row.map(|x| x * scale));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_core::robots::MOBILE_IIWA14;

    #[test]
    fn every_body_moves_within_its_bounds_and_the_draw_is_seeded() {
        let m = InertialMismatch {
            mass: 0.05,
            com: 0.01,
            inertia: 0.1,
            seed: 3,
        };
        let nominal = &MOBILE_IIWA14;
        let perturbed = m.apply(nominal);
        assert_eq!(perturbed.validate(), Ok(()));
        let mut changed = 0;
        for (a, b) in nominal.joints.iter().zip(perturbed.joints.iter()) {
            let (a, b) = (&a.inertia, &b.inertia);
            assert!((b.mass / a.mass - 1.0).abs() <= 0.05 + 1e-12);
            for k in 0..3 {
                assert!((b.com[k] - a.com[k]).abs() <= 0.01 + 1e-12);
            }
            let s = b.inertia[0][0] / a.inertia[0][0];
            assert!((s - 1.0).abs() <= 0.1 + 1e-12);
            changed += usize::from(b.mass != a.mass);
        }
        assert_eq!(changed, nominal.joints.len());
        assert_eq!(m.apply(nominal), perturbed);
        assert_ne!(InertialMismatch { seed: 4, ..m }.apply(nominal), perturbed);
    }
}
