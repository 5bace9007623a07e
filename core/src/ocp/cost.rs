//! Cost terms (Crocoddyl's `CostModelResidual` with a quadratic activation): each term is a
//! weighted, activated residual of the state, the control or the end-effector kinematics,
//! with its exact gradient and Gauss–Newton Hessian; terms compose as tuples.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::action::ActionDerivatives;
use crate::zero::matrix;

/// End-effector kinematics at the node's configuration, computed once per node and shared by
/// every term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameKinematics<const NV: usize> {
    /// World position of the frame origin.
    pub translation: Vector3<f64>,
    /// World orientation of the frame.
    pub rotation: Matrix3<f64>,
    /// LOCAL_WORLD_ALIGNED frame Jacobian (rows: linear, angular); valid in `add_derivatives`.
    pub jacobian: SMatrix<f64, 6, NV>,
}

impl<const NV: usize> FrameKinematics<NV> {
    /// Identity placement, zero Jacobian; `const`, so a workspace can be a `static`.
    pub const fn zeros() -> Self {
        FrameKinematics {
            translation: Vector3::new(0.0, 0.0, 0.0),
            rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
            jacobian: matrix(),
        }
    }
}

/// What a cost term sees at a node: the state `x = (q, v)`, the control and the frame.
pub struct CostInput<'a, const NV: usize, const NX: usize, const NU: usize> {
    /// State `(q, v)`.
    pub x: &'a SVector<f64, NX>,
    /// Control (empty on a terminal node).
    pub u: &'a SVector<f64, NU>,
    /// End-effector kinematics at `q`.
    pub frame: &'a FrameKinematics<NV>,
}

/// A cost term `ℓ(x, u)` with exact gradient and Gauss–Newton Hessian; `NX = 2·NV`.
/// Terminal terms are terms with `NU = 0`.
pub trait Cost<const NV: usize, const NX: usize, const NU: usize> {
    /// The value at the node.
    fn value(&self, input: &CostInput<'_, NV, NX, NU>) -> f64;

    /// Adds the gradient and Hessian into `out.lx, lu, lxx, lxu, luu` (not `fx`, `fu`).
    fn add_derivatives(
        &self,
        input: &CostInput<'_, NV, NX, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    );
}

macro_rules! tuple_cost {
    ($($name:ident . $idx:tt),+) => {
        /// The sum of the terms.
        impl<const NV: usize, const NX: usize, const NU: usize, $($name: Cost<NV, NX, NU>),+>
            Cost<NV, NX, NU> for ($($name,)+)
        {
            fn value(&self, input: &CostInput<'_, NV, NX, NU>) -> f64 {
                0.0 $(+ self.$idx.value(input))+
            }

            fn add_derivatives(
                &self,
                input: &CostInput<'_, NV, NX, NU>,
                out: &mut ActionDerivatives<NX, NU>,
            ) {
                $(self.$idx.add_derivatives(input, out);)+
            }
        }
    };
}

tuple_cost!(A.0);
tuple_cost!(A.0, B.1);
tuple_cost!(A.0, B.1, C.2);
tuple_cost!(A.0, B.1, C.2, D.3);
tuple_cost!(A.0, B.1, C.2, D.3, E.4);
tuple_cost!(A.0, B.1, C.2, D.3, E.4, F.5);

/// `weight · ½ Σ_j w_j (x − x_ref)_j²` (Crocoddyl's `ResidualModelState` with a weighted
/// quadratic activation; the state is Euclidean, so the residual is `x − x_ref`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateRegularisation<const NX: usize> {
    /// Term weight.
    pub weight: f64,
    /// Reference state.
    pub reference: SVector<f64, NX>,
    /// Per-entry activation weights `w_j`.
    pub activation: SVector<f64, NX>,
}

impl<const NV: usize, const NX: usize, const NU: usize> Cost<NV, NX, NU>
    for StateRegularisation<NX>
{
    fn value(&self, input: &CostInput<'_, NV, NX, NU>) -> f64 {
        let r = input.x - self.reference;
        0.5 * self.weight * r.component_mul(&r).dot(&self.activation)
    }

    fn add_derivatives(
        &self,
        input: &CostInput<'_, NV, NX, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    ) {
        let r = input.x - self.reference;
        out.lx += r.component_mul(&self.activation) * self.weight;
        for j in 0..NX {
            out.lxx[(j, j)] += self.weight * self.activation[j];
        }
    }
}

/// `weight · ½ ‖u − u_ref‖²` (Crocoddyl's `ResidualModelControl` with a reference, e.g.
/// the gravity torque of the initial configuration).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlRegularisation<const NU: usize> {
    /// Term weight.
    pub weight: f64,
    /// Reference control.
    pub reference: SVector<f64, NU>,
}

impl<const NV: usize, const NX: usize, const NU: usize> Cost<NV, NX, NU>
    for ControlRegularisation<NU>
{
    fn value(&self, input: &CostInput<'_, NV, NX, NU>) -> f64 {
        0.5 * self.weight * (input.u - self.reference).norm_squared()
    }

    fn add_derivatives(
        &self,
        input: &CostInput<'_, NV, NX, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    ) {
        out.lu += (input.u - self.reference) * self.weight;
        for j in 0..NU {
            out.luu[(j, j)] += self.weight;
        }
    }
}

/// `weight · ½ ‖p_ee(q) − p*‖²` (Crocoddyl's `ResidualModelFrameTranslation`): residual
/// Jacobian `[J_lin, 0]` with `J_lin` the linear rows of the LOCAL_WORLD_ALIGNED Jacobian;
/// the Hessian is Gauss–Newton, `weight · J_linᵀ J_lin`. The target may differ per node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTranslation {
    /// Term weight.
    pub weight: f64,
    /// Target position of the frame origin, in world axes.
    pub target: Vector3<f64>,
}

impl<const NV: usize, const NX: usize, const NU: usize> Cost<NV, NX, NU> for FrameTranslation {
    fn value(&self, input: &CostInput<'_, NV, NX, NU>) -> f64 {
        0.5 * self.weight * (input.frame.translation - self.target).norm_squared()
    }

    fn add_derivatives(
        &self,
        input: &CostInput<'_, NV, NX, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    ) {
        let r = input.frame.translation - self.target;
        let j = input.frame.jacobian.fixed_rows::<3>(0);
        let g = j.tr_mul(&r) * self.weight;
        let h = j.tr_mul(&j) * self.weight;
        for a in 0..NV {
            out.lx[a] += g[a];
            for b in 0..NV {
                out.lxx[(a, b)] += h[(a, b)];
            }
        }
    }
}

/// State bounds as a quadratic barrier (Crocoddyl's `ActivationModelQuadraticBarrier` on
/// `ResidualModelState` with a zero reference):
/// `weight · ½ Σ_j w_j (max(x_j − ub_j, 0)² + max(lb_j − x_j, 0)²)`, zero inside the box;
/// `β ∈ (0, 1]` shrinks the box about its centre, as Crocoddyl's `ActivationBounds` does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateBounds<const NX: usize> {
    /// Term weight.
    pub weight: f64,
    /// Lower bounds.
    pub lower: SVector<f64, NX>,
    /// Upper bounds.
    pub upper: SVector<f64, NX>,
    /// Per-entry activation weights `w_j`.
    pub activation: SVector<f64, NX>,
    /// Fraction `β` of the box that is penalty-free.
    pub beta: f64,
}

impl<const NX: usize> StateBounds<NX> {
    /// Signed violation of each entry (positive above, negative below, zero inside).
    fn violation(&self, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        SVector::from_fn(|j, _| {
            let (mid, half) = (
                0.5 * (self.lower[j] + self.upper[j]),
                0.5 * self.beta * (self.upper[j] - self.lower[j]),
            );
            let (lb, ub) = (mid - half, mid + half);
            if x[j] > ub {
                x[j] - ub
            } else if x[j] < lb {
                x[j] - lb
            } else {
                0.0
            }
        })
    }
}

impl<const NV: usize, const NX: usize, const NU: usize> Cost<NV, NX, NU> for StateBounds<NX> {
    fn value(&self, input: &CostInput<'_, NV, NX, NU>) -> f64 {
        let r = self.violation(input.x);
        0.5 * self.weight * r.component_mul(&r).dot(&self.activation)
    }

    fn add_derivatives(
        &self,
        input: &CostInput<'_, NV, NX, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    ) {
        let r = self.violation(input.x);
        for j in 0..NX {
            if r[j] != 0.0 {
                out.lx[j] += self.weight * self.activation[j] * r[j];
                out.lxx[(j, j)] += self.weight * self.activation[j];
            }
        }
    }
}
