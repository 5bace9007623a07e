//! Joint friction: viscous and Coulomb, integrated implicitly inside the plant's substep.
//!
//! Each joint `i` feels `τ_f,i = −b_i v_i' − F_c,i sgn(v_i')` at the velocity `v_i'` that ends
//! the substep, with stiction: `sgn(0)` is any value in [−1, 1]. With `v_free` the velocity the
//! substep reaches without friction and `d_i = h (M⁻¹)_ii` the velocity one newton-metre held
//! for the substep gives joint `i` alone, the law is solved joint by joint:
//!
//! - `|v_free,i| ≤ d_i F_c,i`: the joint sticks, `τ_f,i = −v_free,i / d_i`;
//! - otherwise `v_i' = (v_free,i − d_i F_c,i sgn v_free,i) / (1 + d_i b_i)` and
//!   `τ_f,i = (v_i' − v_free,i) / d_i`;
//!
//! and the friction torques enter the step through the full dynamics, `q̈ = q̈_free + M⁻¹ τ_f`
//! (ABA is affine in τ). The joint-wise solve uses the diagonal of M⁻¹ only, so a sticking joint
//! still moves by what its neighbours' friction couples into it, but every friction torque is
//! bounded by `b_i |v_free,i| + F_c,i` and opposes the joint's free velocity: no step size makes
//! it inject energy, where an explicit `−F_c sgn(v)` chatters at any step.

use nalgebra::SVector;

/// Viscous and Coulomb friction of every joint, as fractions of its effort limit so that one
/// setting fits robots of any size (a joint without an effort limit has none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointFriction {
    /// Coulomb friction `F_c,i = coulomb · effort_i` (N·m or N).
    pub coulomb: f64,
    /// Viscous friction `b_i = viscous · effort_i` (N·m·s/rad or N·s/m per unit effort).
    pub viscous: f64,
}

impl JointFriction {
    pub(crate) fn is_valid(&self) -> bool {
        [self.coulomb, self.viscous]
            .iter()
            .all(|x| x.is_finite() && *x >= 0.0)
    }
}

/// The friction torques of one substep for joints with free velocity `v_free` and
/// `d_i = h (M⁻¹)_ii` in `d`, with Coulomb levels `fc` and viscous coefficients `b`.
pub(crate) fn implicit_torques<const NV: usize>(
    v_free: &SVector<f64, NV>,
    d: &SVector<f64, NV>,
    fc: &SVector<f64, NV>,
    b: &SVector<f64, NV>,
) -> SVector<f64, NV> {
    SVector::from_fn(|i, _| {
        let (v, d, fc, b) = (v_free[i], d[i], fc[i], b[i]);
        if d.is_nan() || d <= 0.0 {
            return 0.0;
        }
        if v.abs() <= d * fc {
            return -v / d;
        }
        let v_end = (v - d * fc * v.signum()) / (1.0 + d * b);
        (v_end - v) / d
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(v: f64, d: f64, fc: f64, b: f64) -> f64 {
        implicit_torques::<1>(
            &SVector::from([v]),
            &SVector::from([d]),
            &SVector::from([fc]),
            &SVector::from([b]),
        )[0]
    }

    /// A unit inertia (d = h) at 1 kHz with F_c = 2: below the breakaway impulse the joint
    /// stops within the step, above it slides on with the Coulomb level subtracted.
    #[test]
    fn a_joint_sticks_below_the_breakaway_impulse_and_slips_above_it() {
        let h = 1e-3;
        // Stick: v = 1.5e-3 ≤ h · 2: the friction torque cancels the velocity exactly.
        let tau = one(1.5e-3, h, 2.0, 0.0);
        assert!((tau + 1.5).abs() < 1e-12, "{tau}");
        assert!((1.5e-3 + h * tau).abs() < 1e-15);
        // Slip: v = 0.1 loses h · F_c = 2e-3 in the step, the torque is −F_c exactly.
        let tau = one(0.1, h, 2.0, 0.0);
        assert!((tau + 2.0).abs() < 1e-12, "{tau}");
        // Negative velocity, the mirror image.
        assert!((one(-0.1, h, 2.0, 0.0) - 2.0).abs() < 1e-12);
    }

    /// Viscous only: the implicit step `v' = v / (1 + d b)`, never past zero whatever d b.
    #[test]
    fn viscous_friction_is_implicit_and_never_reverses_the_velocity() {
        for db in [1e-3, 1.0, 1e3] {
            let (v, d) = (0.4, 1e-3);
            let tau = one(v, d, 0.0, db / d);
            let v_end = v + d * tau;
            assert!((v_end - v / (1.0 + db)).abs() < 1e-12);
            assert!(v_end >= 0.0);
        }
    }
}
