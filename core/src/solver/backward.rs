//! The backward pass with gaps (Mastalli et al., ICRA 2020, eqs. 9–11; Crocoddyl's
//! `SolverDDP::backwardPass`), shared by FDDP and BoxFDDP.

use nalgebra::{SMatrix, SVector};

use super::box_fddp::box_gains;
use super::dense;
use super::fddp::{Solver, Variant};
use super::q_function::QFunction;
use crate::ocp::{ActionModel, Problem, TerminalModel};

/// The backward pass failed at the current regularisation.
#[derive(Clone, Copy, Debug)]
pub(super) struct BackwardFailure;

fn is_finite<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> bool {
    m.as_slice().iter().all(|v| v.is_finite())
}

impl<V: Variant, const NX: usize, const NU: usize, const H: usize> Solver<V, NX, NU, H> {
    /// Riccati recursion from the terminal node, with `preg` on the diagonals of `Quu` and
    /// `Vxx`:
    ///
    /// `Vxx_T = Lxx_T + preg·I`, `Vx_T = Lx_T (+ Vxx_T f_T if infeasible)`; for t = T−1 … 0
    /// (`T` the problem's horizon):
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
        let mut q = QFunction::<NX, NU>::new();
        let mut vxx = SMatrix::<f64, NX, NX>::zeros();
        let h = problem.horizon();
        for t in (0..h).rev() {
            let (vx_next, vxx_next) = if t + 1 < h {
                (&self.vx[t + 1], &self.vxx[t + 1])
            } else {
                (&self.vx_terminal, &self.vxx_terminal)
            };
            let d = &self.deriv[t];
            match problem.running[t].semi_implicit_euler_step() {
                Some(dt) => q.semi_implicit_euler(d, vx_next, vxx_next, dt),
                None => q.dense(d, vx_next, vxx_next),
            }
            for i in 0..NU {
                q.quu[(i, i)] += preg;
            }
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
                        &q.quu,
                        &q.qxu,
                        &mut q.qu,
                        k,
                    )
                    .map_err(|_| BackwardFailure)?;
                }
                None => ddp_gains(&q.quu, &q.qxu, &q.qu, k, gain).ok_or(BackwardFailure)?,
            }
            // Vx = Qx − Kᵀ Qu, Vxx = sym(Qxx − Qxu K) + preg·I.
            let vx = &mut self.vx[t];
            *vx = q.qx;
            for (i, gi) in gain.column_iter().enumerate() {
                vx[i] -= gi.dot(&q.qu);
            }
            dense::mul_to(&q.qxu, gain, &mut vxx);
            for j in 0..NX {
                for i in 0..j {
                    let v = 0.5 * ((q.qxx[(i, j)] - vxx[(i, j)]) + (q.qxx[(j, i)] - vxx[(j, i)]));
                    vxx[(i, j)] = v;
                    vxx[(j, i)] = v;
                }
                vxx[(j, j)] = q.qxx[(j, j)] - vxx[(j, j)] + preg;
            }
            if !self.is_feasible {
                // The gradient at the end of the previous interval, x̄_t + f_t.
                dense::mul_vec_add(vx, 1.0, &vxx, &self.fs[t]);
            }
            if !is_finite(vx) || !is_finite(&vxx) {
                return Err(BackwardFailure);
            }
            self.vxx[t] = vxx;
            self.quuk[t] = q.quu * *k;
            self.qu[t] = q.qu;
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
