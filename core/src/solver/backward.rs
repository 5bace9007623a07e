//! The backward pass with gaps (Mastalli et al., ICRA 2020, eqs. 9–11; Crocoddyl's
//! `SolverDDP::backwardPass`), shared by FDDP and BoxFDDP.

use nalgebra::{SMatrix, SVector};

use super::box_fddp::box_gains;
use super::fddp::{Solver, Variant};
use crate::ocp::{ActionModel, Problem, TerminalModel};

/// The backward pass failed at the current regularisation.
#[derive(Clone, Copy, Debug)]
pub(super) struct BackwardFailure;

fn is_finite<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> bool {
    m.iter().all(|v| v.is_finite())
}

impl<V: Variant, const NX: usize, const NU: usize, const H: usize> Solver<V, NX, NU, H> {
    /// Riccati recursion from the terminal node, with `preg` on the diagonals of `Quu` and
    /// `Vxx`:
    ///
    /// `Vxx_H = Lxx_H + preg·I`, `Vx_H = Lx_H (+ Vxx_H f_H if infeasible)`; for t = H−1 … 0:
    /// `Qx = Lx + Fxᵀ Vx'`, `Qxx = Lxx + Fxᵀ Vxx' Fx`, `Qu = Lu + Fuᵀ Vx'`,
    /// `Quu = Luu + Fuᵀ Vxx' Fu + preg·I`, `Qxu = Lxu + Fxᵀ Vxx' Fu`; gains;
    /// `Vx = Qx − Kᵀ Qu`, `Vxx = sym(Qxx − Qxu K) + preg·I`, and `Vx += Vxx f_t` while
    /// infeasible (the gradient at the end of the previous interval).
    pub(super) fn backward_pass<M, T>(
        &mut self,
        problem: &Problem<M, T, NX, NU, H>,
    ) -> Result<(), BackwardFailure>
    where
        M: ActionModel<NX, NU>,
        T: TerminalModel<NX>,
    {
        let preg = self.preg;
        let reg_x = SMatrix::<f64, NX, NX>::identity() * preg;
        let reg_u = SMatrix::<f64, NU, NU>::identity() * preg;
        self.vxx_terminal = self.deriv_terminal.lxx + reg_x;
        self.vx_terminal = self.deriv_terminal.lx;
        if !self.is_feasible {
            self.vx_terminal += self.vxx_terminal * self.f_terminal;
        }
        if !is_finite(&self.vx_terminal) || !is_finite(&self.vxx_terminal) {
            return Err(BackwardFailure);
        }
        for t in (0..H).rev() {
            let (vx_next, vxx_next) = if t + 1 < H {
                (&self.vx[t + 1], &self.vxx[t + 1])
            } else {
                (&self.vx_terminal, &self.vxx_terminal)
            };
            let d = &self.deriv[t];
            let fxt_vxx = d.fx.transpose() * vxx_next;
            let fut_vxx = d.fu.transpose() * vxx_next;
            let qx = d.lx + d.fx.tr_mul(vx_next);
            let qxx = d.lxx + fxt_vxx * d.fx;
            let mut qu = d.lu + d.fu.tr_mul(vx_next);
            let quu = d.luu + fut_vxx * d.fu + reg_u;
            let qxu = d.lxu + fxt_vxx * d.fu;
            let bounds = if V::BOXED && self.is_feasible {
                problem.running[t].control_bounds()
            } else {
                None
            };
            let (k, gain) = match bounds {
                Some(b) => box_gains(
                    &self.settings.qp,
                    &b,
                    &self.traj.us[t],
                    &quu,
                    &qxu,
                    &mut qu,
                    &self.k[t],
                )
                .map_err(|_| BackwardFailure)?,
                None => ddp_gains(&quu, &qxu, &qu).ok_or(BackwardFailure)?,
            };
            let mut vx = qx - gain.tr_mul(&qu);
            let vxx = qxx - qxu * gain;
            let vxx = (vxx + vxx.transpose()) * 0.5 + reg_x;
            if !self.is_feasible {
                // The gradient at the end of the previous interval, x̄_t + f_t.
                vx += vxx * self.fs[t];
            }
            if !is_finite(&vx) || !is_finite(&vxx) {
                return Err(BackwardFailure);
            }
            self.vx[t] = vx;
            self.vxx[t] = vxx;
            self.quuk[t] = quu * k;
            self.qu[t] = qu;
            self.k[t] = k;
            self.gain[t] = gain;
        }
        Ok(())
    }
}

/// Unconstrained gains `k = Quu⁻¹ Qu`, `K = Quu⁻¹ Qux` by Cholesky; `None` if `Quu` is not
/// positive definite.
fn ddp_gains<const NX: usize, const NU: usize>(
    quu: &SMatrix<f64, NU, NU>,
    qxu: &SMatrix<f64, NX, NU>,
    qu: &SVector<f64, NU>,
) -> Option<(SVector<f64, NU>, SMatrix<f64, NU, NX>)> {
    let llt = quu.cholesky()?;
    Some((llt.solve(qu), llt.solve(&qxu.transpose())))
}
