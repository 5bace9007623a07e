//! `Data<NV>`: every intermediate of the dynamics algorithms, so that none allocates or needs
//! scratch space from the caller (Pinocchio's model/data split).
//!
//! The algorithms work in the **world frame** (spatial vectors at the world origin, in world
//! axes), as Pinocchio's derivative algorithms do: with 1-DoF joints this keeps every
//! propagation a plain sum and every composite inertia an entry-wise sum. Each algorithm's
//! documentation lists the fields it fills.

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};

use crate::spatial::{Force, InertiaAtOrigin, Motion, Se3};
use crate::zero::{matrix, vector};

/// The derivative of the body momentum force `Y a + v ×* (Y v)` with respect to a velocity
/// perturbation `δv` that is not a rigid motion of the body (the inertia-variation term of
/// Carpentier & Mansard, RSS 2018): the 6×6 matrix `B = [v×*] Y − Y [v×] + [·×* h]` with
/// `h = Y v`. For any body it has the block form `[[0, −2 [l]×], [0, Q]]` (`l` the linear
/// momentum), so it acts on the angular part of `δv` only and sums entry-wise over bodies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertiaVariation {
    /// Linear momentum `l` (sum over the bodies).
    pub momentum: Vector3<f64>,
    /// The angular-angular block `Q`.
    pub angular: Matrix3<f64>,
}

impl InertiaVariation {
    /// The zero variation.
    pub const ZERO: InertiaVariation = InertiaVariation {
        momentum: Vector3::new(0.0, 0.0, 0.0),
        angular: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// `B m = (−2 l × ω_m, Q ω_m)`.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        Force::new(
            self.momentum.cross(&m.angular) * -2.0,
            self.angular * m.angular,
        )
    }

    /// The angular part of `Bᵀ s` (its linear part is zero): `2 l × s_lin + Qᵀ s_ang`.
    #[inline(always)]
    pub fn transpose_apply_angular(&self, s: &Motion) -> Vector3<f64> {
        self.momentum.cross(&s.linear) * 2.0 + self.angular.tr_mul(&s.angular)
    }
}

impl core::ops::AddAssign for InertiaVariation {
    #[inline(always)]
    fn add_assign(&mut self, o: InertiaVariation) {
        self.momentum += o.momentum;
        self.angular += o.angular;
    }
}

/// Workspace and results of the algorithms for a model with `NV` joints.
///
/// World-frame quantities are prefixed `o` as in Pinocchio. Large (19 kB for `NV = 10`):
/// build it once and reuse it; on a host keep it in a `Box` when stacks are small.
#[derive(Clone, Debug)]
pub struct Data<const NV: usize> {
    /// Joint placements in their parent joint frame, `liMi`.
    pub limi: [Se3; NV],
    /// Joint placements in the world, `oMi`.
    pub omi: [Se3; NV],
    /// Joint motion subspaces in the world frame: column `i` of the WORLD joint Jacobian.
    pub os: [Motion; NV],
    /// Body spatial velocities, world frame.
    pub ov: [Motion; NV],
    /// Body spatial accelerations, world frame, without gravity (`forward_kinematics_acc`).
    pub oa: [Motion; NV],
    /// Body spatial accelerations, world frame, with the gravity offset `−g` at the root.
    pub oa_gf: [Motion; NV],
    /// Body inertias in the world frame.
    pub oinertia: [InertiaAtOrigin; NV],
    /// Composite (subtree) inertias in the world frame.
    pub oycrb: [InertiaAtOrigin; NV],
    /// Body forces, then (after the backward pass) subtree forces, world frame.
    pub of: [Force; NV],
    /// Joint torques of `rnea` (and of `rnea_derivatives`).
    pub tau: SVector<f64, NV>,
    /// Nonlinear effects `C(q, v) v + g(q)`.
    pub nle: SVector<f64, NV>,
    /// Generalized gravity `g(q)`.
    pub g: SVector<f64, NV>,
    /// Joint accelerations of `aba`.
    pub ddq: SVector<f64, NV>,
    /// Joint-space inertia matrix `M(q)`, both triangles.
    pub m: SMatrix<f64, NV, NV>,
    /// `M(q)⁻¹`, both triangles.
    pub minv: SMatrix<f64, NV, NV>,
    /// The last frame Jacobian computed (`frame_jacobian`).
    pub jacobian: SMatrix<f64, 6, NV>,
    /// ABA: articulated-body inertias, world frame.
    pub ia: [Matrix6<f64>; NV],
    /// ABA: articulated bias forces, world frame.
    pub pa: [Vector6<f64>; NV],
    /// ABA: `U_i = IA_i S_i`.
    pub u: [Vector6<f64>; NV],
    /// ABA: `D_i = S_iᵀ U_i`.
    pub d: [f64; NV],
    /// ABA: `u_i = τ_i − S_iᵀ pA_i`.
    pub tau_bias: [f64; NV],
    /// ABA: velocity-product accelerations `c_i = v_λ(i) × S_i q̇_i`, world frame.
    pub c: [Motion; NV],
    /// `aba_derivatives`: accelerations due to the joint accelerations alone, `Σ_{l ⪯ i} S_l q̈_l`.
    pub oda: [Motion; NV],
    /// `aba_derivatives`: body, then subtree, forces due to the joint accelerations alone.
    pub odf: [Force; NV],
    /// Derivatives: `∂v_i/∂q_i` beyond the rigid motion, `v_λ(i) × S_i`.
    pub dvdq: [Motion; NV],
    /// Derivatives: `∂a_i/∂q_i` beyond the rigid motion, `a_λ(i) × S_i + v_λ(i) × (v_λ(i) × S_i)`.
    pub dadq: [Motion; NV],
    /// Derivatives: composite inertia variations.
    pub obcrb: [InertiaVariation; NV],
    /// `∂τ/∂q` of `rnea_derivatives`.
    pub dtau_dq: SMatrix<f64, NV, NV>,
    /// `∂τ/∂v` of `rnea_derivatives`.
    pub dtau_dv: SMatrix<f64, NV, NV>,
    /// `∂q̈/∂q` of `aba_derivatives`.
    pub ddq_dq: SMatrix<f64, NV, NV>,
    /// `∂q̈/∂v` of `aba_derivatives`.
    pub ddq_dv: SMatrix<f64, NV, NV>,
}

impl<const NV: usize> Data<NV> {
    /// A zeroed workspace; `const`, so it can live in a `static`.
    pub const fn new() -> Self {
        Data {
            limi: [Se3::IDENTITY; NV],
            omi: [Se3::IDENTITY; NV],
            os: [Motion::ZERO; NV],
            ov: [Motion::ZERO; NV],
            oa: [Motion::ZERO; NV],
            oa_gf: [Motion::ZERO; NV],
            oinertia: [InertiaAtOrigin::ZERO; NV],
            oycrb: [InertiaAtOrigin::ZERO; NV],
            of: [Force::ZERO; NV],
            tau: vector(),
            nle: vector(),
            g: vector(),
            ddq: vector(),
            m: matrix(),
            minv: matrix(),
            jacobian: matrix(),
            ia: [matrix(); NV],
            pa: [vector(); NV],
            u: [vector(); NV],
            d: [0.0; NV],
            tau_bias: [0.0; NV],
            c: [Motion::ZERO; NV],
            oda: [Motion::ZERO; NV],
            odf: [Force::ZERO; NV],
            dvdq: [Motion::ZERO; NV],
            dadq: [Motion::ZERO; NV],
            obcrb: [InertiaVariation::ZERO; NV],
            dtau_dq: matrix(),
            dtau_dv: matrix(),
            ddq_dq: matrix(),
            ddq_dv: matrix(),
        }
    }
}

impl<const NV: usize> Default for Data<NV> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Data::new` is `const`, so a workspace can be a `static` on a microcontroller.
    static DATA: Data<10> = Data::new();

    #[test]
    fn new_is_zeroed_and_const() {
        assert_eq!(DATA.m, SMatrix::<f64, 10, 10>::zeros());
        assert_eq!(DATA.omi[3], Se3::IDENTITY);
        assert_eq!(Data::<10>::default().tau, DATA.tau);
    }
}
