//! Linear-quadratic action models (Crocoddyl's `ActionModelLQR`): the test bed of the solvers,
//! on which one Newton step of DDP is exact.

use nalgebra::{SMatrix, SVector};

use super::action::{
    ActionDerivatives, ActionModel, ControlBounds, ModelError, TerminalDerivatives, TerminalModel,
};

/// `x⁺ = A x + B u + c`, `ℓ = ½ xᵀQx + ½ uᵀRu + xᵀN u + qᵀx + rᵀu`, optional control box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionModelLq<const NX: usize, const NU: usize> {
    /// State transition matrix.
    pub a: SMatrix<f64, NX, NX>,
    /// Control matrix.
    pub b: SMatrix<f64, NX, NU>,
    /// Drift.
    pub c: SVector<f64, NX>,
    /// State weight (symmetric).
    pub q: SMatrix<f64, NX, NX>,
    /// Control weight (symmetric).
    pub r: SMatrix<f64, NU, NU>,
    /// Cross weight.
    pub n: SMatrix<f64, NX, NU>,
    /// Linear state term.
    pub q_lin: SVector<f64, NX>,
    /// Linear control term.
    pub r_lin: SVector<f64, NU>,
    /// Control bounds, if any.
    pub bounds: Option<ControlBounds<NU>>,
}

impl<const NX: usize, const NU: usize> ActionModel<NX, NU> for ActionModelLq<NX, NU> {
    type Data = ();

    fn create_data(&self) -> Self::Data {}

    fn calc(
        &self,
        _data: &mut (),
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> Result<(SVector<f64, NX>, f64), ModelError> {
        let x_next = self.a * x + self.b * u + self.c;
        let cost = 0.5 * x.dot(&(self.q * x))
            + 0.5 * u.dot(&(self.r * u))
            + x.dot(&(self.n * u))
            + self.q_lin.dot(x)
            + self.r_lin.dot(u);
        Ok((x_next, cost))
    }

    fn calc_diff(
        &self,
        _data: &mut (),
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        out: &mut ActionDerivatives<NX, NU>,
    ) -> Result<(), ModelError> {
        out.fx = self.a;
        out.fu = self.b;
        out.lx = self.q * x + self.n * u + self.q_lin;
        out.lu = self.r * u + self.n.transpose() * x + self.r_lin;
        out.lxx = self.q;
        out.lxu = self.n;
        out.luu = self.r;
        Ok(())
    }

    fn control_bounds(&self) -> Option<ControlBounds<NU>> {
        self.bounds
    }
}

/// `ℓ_T = ½ xᵀQx + qᵀx`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerminalCostLq<const NX: usize> {
    /// State weight (symmetric).
    pub q: SMatrix<f64, NX, NX>,
    /// Linear state term.
    pub q_lin: SVector<f64, NX>,
}

impl<const NX: usize> TerminalModel<NX> for TerminalCostLq<NX> {
    type Data = ();

    fn create_data(&self) -> Self::Data {}

    fn calc(&self, _data: &mut (), x: &SVector<f64, NX>) -> Result<f64, ModelError> {
        Ok(0.5 * x.dot(&(self.q * x)) + self.q_lin.dot(x))
    }

    fn calc_diff(
        &self,
        _data: &mut (),
        x: &SVector<f64, NX>,
        out: &mut TerminalDerivatives<NX>,
    ) -> Result<(), ModelError> {
        out.lx = self.q * x + self.q_lin;
        out.lxx = self.q;
        Ok(())
    }
}
