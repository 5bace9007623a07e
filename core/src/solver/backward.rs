//! The backward pass with gaps (Mastalli et al., ICRA 2020, eqs. 9–11; Crocoddyl's
//! `SolverDDP::backwardPass`), shared by FDDP and BoxFDDP.

use nalgebra::{SMatrix, SVector};

use super::box_fddp::box_gains;
use super::dense;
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
        self.vxx_terminal = self.deriv_terminal.lxx + SMatrix::<f64, NX, NX>::identity() * preg;
        self.vx_terminal = self.deriv_terminal.lx;
        if !self.is_feasible {
            self.vx_terminal += self.vxx_terminal * self.f_terminal;
        }
        if !is_finite(&self.vx_terminal) || !is_finite(&self.vxx_terminal) {
            return Err(BackwardFailure);
        }
        // Workspace of one node, overwritten at every node.
        let mut fx_t = SMatrix::<f64, NX, NX>::zeros();
        let mut fu_t = SMatrix::<f64, NU, NX>::zeros();
        let mut vxx_fx = SMatrix::<f64, NX, NX>::zeros();
        let mut vxx_fu = SMatrix::<f64, NX, NU>::zeros();
        let mut qxx = SMatrix::<f64, NX, NX>::zeros();
        let mut qxu = SMatrix::<f64, NX, NU>::zeros();
        let mut quu = SMatrix::<f64, NU, NU>::zeros();
        let mut qx;
        let mut qu;
        let mut vxx = SMatrix::<f64, NX, NX>::zeros();
        for t in (0..H).rev() {
            let (vx_next, vxx_next) = if t + 1 < H {
                (&self.vx[t + 1], &self.vxx[t + 1])
            } else {
                (&self.vx_terminal, &self.vxx_terminal)
            };
            let d = &self.deriv[t];
            // Qxx = Lxx + Fxᵀ (Vxx' Fx) etc., every product in column-axpy form.
            d.fx.transpose_to(&mut fx_t);
            d.fu.transpose_to(&mut fu_t);
            dense::mul_to(vxx_next, &d.fx, &mut vxx_fx);
            dense::mul_to(vxx_next, &d.fu, &mut vxx_fu);
            qx = d.lx;
            dense::mul_vec_add(&mut qx, 1.0, &fx_t, vx_next);
            qu = d.lu;
            dense::mul_vec_add(&mut qu, 1.0, &fu_t, vx_next);
            dense::mul_add_to(&d.lxx, &fx_t, &vxx_fx, &mut qxx);
            dense::mul_add_to(&d.luu, &fu_t, &vxx_fu, &mut quu);
            for i in 0..NU {
                quu[(i, i)] += preg;
            }
            dense::mul_add_to(&d.lxu, &fx_t, &vxx_fu, &mut qxu);
            let bounds = if V::BOXED && self.is_feasible {
                problem.running[t].control_bounds()
            } else {
                None
            };
            let (k, gain) = (&mut self.k[t], &mut self.gain[t]);
            match bounds {
                Some(b) => {
                    (*k, *gain) = box_gains(
                        &self.settings.qp,
                        &b,
                        &self.traj.us[t],
                        &quu,
                        &qxu,
                        &mut qu,
                        k,
                    )
                    .map_err(|_| BackwardFailure)?;
                }
                None => ddp_gains(&quu, &qxu, &qu, k, gain).ok_or(BackwardFailure)?,
            }
            // Vx = Qx − Kᵀ Qu, Vxx = sym(Qxx − Qxu K) + preg·I.
            let vx = &mut self.vx[t];
            *vx = qx;
            for (i, gi) in gain.column_iter().enumerate() {
                vx[i] -= gi.dot(&qu);
            }
            dense::mul_to(&qxu, gain, &mut vxx);
            for j in 0..NX {
                for i in 0..j {
                    let v = 0.5 * ((qxx[(i, j)] - vxx[(i, j)]) + (qxx[(j, i)] - vxx[(j, i)]));
                    vxx[(i, j)] = v;
                    vxx[(j, i)] = v;
                }
                vxx[(j, j)] = qxx[(j, j)] - vxx[(j, j)] + preg;
            }
            if !self.is_feasible {
                // The gradient at the end of the previous interval, x̄_t + f_t.
                dense::mul_vec_add(vx, 1.0, &vxx, &self.fs[t]);
            }
            if !is_finite(vx) || !is_finite(&vxx) {
                return Err(BackwardFailure);
            }
            self.vxx[t] = vxx;
            self.quuk[t] = quu * *k;
            self.qu[t] = qu;
        }
        Ok(())
    }
}

/// Unconstrained gains `k = Quu⁻¹ Qu`, `K = Quu⁻¹ Qux` by Cholesky into `k`, `gain`;
/// `None` if `Quu` is not positive definite.
fn ddp_gains<const NX: usize, const NU: usize>(
    quu: &SMatrix<f64, NU, NU>,
    qxu: &SMatrix<f64, NX, NU>,
    qu: &SVector<f64, NU>,
    k: &mut SVector<f64, NU>,
    gain: &mut SMatrix<f64, NU, NX>,
) -> Option<()> {
    let mut llt = *quu;
    if !dense::cholesky_in_place(&mut llt) {
        return None;
    }
    *k = *qu;
    dense::cholesky_solve_vec(&llt, k);
    // Kᵀ = Qxu Quu⁻¹, solved on whole columns, then transposed into K.
    let mut kt = *qxu;
    dense::cholesky_solve_right(&llt, &mut kt);
    kt.transpose_to(gain);
    Some(())
}
