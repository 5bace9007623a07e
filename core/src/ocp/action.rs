//! The action-model abstraction of a shooting problem (Crocoddyl's `ActionModelAbstract`,
//! Mastalli et al., ICRA 2020, arXiv:1909.04947): a running node maps `(x, u)` to the next
//! state and a stage cost, a terminal node gives a cost of the final state, and both fill in
//! their first and second derivatives in fixed-size data.

use nalgebra::{SMatrix, SVector};

use crate::zero::{matrix, vector};

/// Why an action model could not be evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelError {
    /// An input or a result is NaN or infinite.
    NonFinite,
    /// A matrix the model factorises (e.g. a mass matrix) is not positive definite.
    NotPositiveDefinite,
    /// The model refers to a frame its robot does not have.
    UnknownFrame,
    /// A contact parameter is out of range (negative mass, damping or stiffness).
    InvalidContact,
}

impl core::fmt::Display for ModelError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ModelError::NonFinite => f.write_str("non-finite value in an action model"),
            ModelError::NotPositiveDefinite => {
                f.write_str("a matrix of an action model is not positive definite")
            }
            ModelError::UnknownFrame => f.write_str("an action model refers to an unknown frame"),
            ModelError::InvalidContact => f.write_str("a contact parameter is out of range"),
        }
    }
}

/// Box bounds `lower ≤ u ≤ upper` on the control of a running node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlBounds<const NU: usize> {
    /// Lower bound of each control entry.
    pub lower: SVector<f64, NU>,
    /// Upper bound of each control entry.
    pub upper: SVector<f64, NU>,
}

impl<const NU: usize> ControlBounds<NU> {
    /// Whether no bound is NaN and `lower ≤ upper` holds entry-wise (infinite bounds are fine).
    pub fn is_valid(&self) -> bool {
        self.lower
            .iter()
            .zip(self.upper.iter())
            .all(|(l, u)| !l.is_nan() && !u.is_nan() && l <= u)
    }

    /// `u` clamped entry-wise into the box.
    pub fn clamp(&self, u: &SVector<f64, NU>) -> SVector<f64, NU> {
        SVector::from_fn(|i, _| u[i].max(self.lower[i]).min(self.upper[i]))
    }

    /// Whether `lower ≤ u ≤ upper` holds entry-wise.
    pub fn contains(&self, u: &SVector<f64, NU>) -> bool {
        (0..NU).all(|i| self.lower[i] <= u[i] && u[i] <= self.upper[i])
    }
}

/// First and second derivatives of a running node at `(x, u)`: the dynamics Jacobians
/// `Fx = ∂x⁺/∂x`, `Fu = ∂x⁺/∂u` and the cost gradient and (Gauss–Newton) Hessian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionDerivatives<const NX: usize, const NU: usize> {
    /// `∂x⁺/∂x`.
    pub fx: SMatrix<f64, NX, NX>,
    /// `∂x⁺/∂u`.
    pub fu: SMatrix<f64, NX, NU>,
    /// `∂ℓ/∂x`.
    pub lx: SVector<f64, NX>,
    /// `∂ℓ/∂u`.
    pub lu: SVector<f64, NU>,
    /// `∂²ℓ/∂x²`.
    pub lxx: SMatrix<f64, NX, NX>,
    /// `∂²ℓ/∂x∂u`.
    pub lxu: SMatrix<f64, NX, NU>,
    /// `∂²ℓ/∂u²`.
    pub luu: SMatrix<f64, NU, NU>,
}

impl<const NX: usize, const NU: usize> ActionDerivatives<NX, NU> {
    /// All derivatives zero (`const`).
    pub const fn zeros() -> Self {
        ActionDerivatives {
            fx: matrix(),
            fu: matrix(),
            lx: vector(),
            lu: vector(),
            lxx: matrix(),
            lxu: matrix(),
            luu: matrix(),
        }
    }
}

/// Gradient and (Gauss–Newton) Hessian of a terminal cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerminalDerivatives<const NX: usize> {
    /// `∂ℓ_T/∂x`.
    pub lx: SVector<f64, NX>,
    /// `∂²ℓ_T/∂x²`.
    pub lxx: SMatrix<f64, NX, NX>,
}

impl<const NX: usize> TerminalDerivatives<NX> {
    /// All derivatives zero (`const`).
    pub const fn zeros() -> Self {
        TerminalDerivatives {
            lx: vector(),
            lxx: matrix(),
        }
    }
}

/// A running node of a shooting problem: discrete dynamics `x⁺ = f(x, u)` and stage cost
/// `ℓ(x, u)`.
///
/// The state lives on a manifold with `diff(a, b) = b ⊖ a` and `integrate(x, dx) = x ⊕ dx`;
/// the provided methods are the Euclidean ones, which the joint-space state `(q, v)` of
/// 1-DoF joints uses. Scratch needed by the evaluation (e.g. a multibody `Data`) lives in
/// [`ActionModel::Data`], one per node, so nothing is allocated while solving.
pub trait ActionModel<const NX: usize, const NU: usize> {
    /// Per-node scratch of the evaluation.
    type Data;

    /// A fresh scratch for this model.
    fn create_data(&self) -> Self::Data;

    /// The next state `f(x, u)` and the stage cost `ℓ(x, u)`.
    fn calc(
        &self,
        data: &mut Self::Data,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> Result<(SVector<f64, NX>, f64), ModelError>;

    /// The derivatives at `(x, u)`. The solver calls it right after [`ActionModel::calc`] at
    /// the same point with the same data, so a model may reuse what `calc` left there.
    fn calc_diff(
        &self,
        data: &mut Self::Data,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    ) -> Result<(), ModelError>;

    /// `Some(dt)` if the Jacobians of [`ActionModel::calc_diff`] always have the structure of
    /// a semi-implicit Euler step of `x = (q, v)` with step `dt` (`NX` even, `n = NX/2`):
    /// `Fx = [[I, 0], [0, 0]] + [dt·I; I] Fx[n.., :]` and `Fu = [dt·I; I] Fu[n.., :]`, i.e.
    /// the position rows are the identity on `q` plus `dt` times the velocity rows. The
    /// backward pass then forms `Fxᵀ Vxx Fx` etc. through the velocity rows (half the work).
    /// The default, `None`, makes it use the dense Jacobians.
    fn semi_implicit_euler_step(&self) -> Option<f64> {
        None
    }

    /// Control bounds of this node, if any (used by BoxFDDP only).
    fn control_bounds(&self) -> Option<ControlBounds<NU>> {
        None
    }

    /// `b ⊖ a`: the tangent vector that takes `a` to `b`.
    fn diff(&self, a: &SVector<f64, NX>, b: &SVector<f64, NX>) -> SVector<f64, NX> {
        b - a
    }

    /// `x ⊕ dx`.
    fn integrate(&self, x: &SVector<f64, NX>, dx: &SVector<f64, NX>) -> SVector<f64, NX> {
        x + dx
    }
}

/// The terminal node of a shooting problem: a cost `ℓ_T(x)` of the final state.
pub trait TerminalModel<const NX: usize> {
    /// Scratch of the evaluation.
    type Data;

    /// A fresh scratch for this model.
    fn create_data(&self) -> Self::Data;

    /// The terminal cost `ℓ_T(x)`.
    fn calc(&self, data: &mut Self::Data, x: &SVector<f64, NX>) -> Result<f64, ModelError>;

    /// Gradient and Hessian at `x`, called right after [`TerminalModel::calc`] at `x`.
    fn calc_diff(
        &self,
        data: &mut Self::Data,
        x: &SVector<f64, NX>,
        out: &mut TerminalDerivatives<NX>,
    ) -> Result<(), ModelError>;
}
