//! The local quadratic model of a node in the backward pass (Mastalli et al., ICRA 2020,
//! eq. 9): `Qx = Lx + Fxᵀ Vx'`, `Qu = Lu + Fuᵀ Vx'`, `Qxx = Lxx + Fxᵀ Vxx' Fx`,
//! `Qxu = Lxu + Fxᵀ Vxx' Fu`, `Quu = Luu + Fuᵀ Vxx' Fu` — densely, or through the blocks of
//! a semi-implicit Euler step, which halves the work.

use nalgebra::{SMatrix, SVector};

use super::dense;
use crate::ocp::ActionDerivatives;

/// `Q`'s gradient and Hessian blocks, with the scratch of their products.
pub(super) struct QFunction<const NX: usize, const NU: usize> {
    pub(super) qx: SVector<f64, NX>,
    pub(super) qu: SVector<f64, NU>,
    pub(super) qxx: SMatrix<f64, NX, NX>,
    pub(super) qxu: SMatrix<f64, NX, NU>,
    pub(super) quu: SMatrix<f64, NU, NU>,
    /// `Fxᵀ` (columns `n..` only in the Euler form).
    fx_t: SMatrix<f64, NX, NX>,
    /// `Fuᵀ` (columns `n..` only in the Euler form).
    fu_t: SMatrix<f64, NU, NX>,
    /// `Vxx' Fx`.
    vxx_fx: SMatrix<f64, NX, NX>,
    /// `Vxx' Fu`.
    vxx_fu: SMatrix<f64, NX, NU>,
    /// Euler form: `Vxx' S` in the first `n` columns.
    vxx_s: SMatrix<f64, NX, NX>,
    /// Euler form: `Sᵀ Vxx' Fx` in the first `n` rows.
    st_vxx_fx: SMatrix<f64, NX, NX>,
    /// Euler form: `Sᵀ Vxx' Fu` in the first `n` rows.
    st_vxx_fu: SMatrix<f64, NX, NU>,
}

impl<const NX: usize, const NU: usize> QFunction<NX, NU> {
    pub(super) fn new() -> Self {
        QFunction {
            qx: SVector::zeros(),
            qu: SVector::zeros(),
            qxx: SMatrix::zeros(),
            qxu: SMatrix::zeros(),
            quu: SMatrix::zeros(),
            fx_t: SMatrix::zeros(),
            fu_t: SMatrix::zeros(),
            vxx_fx: SMatrix::zeros(),
            vxx_fu: SMatrix::zeros(),
            vxx_s: SMatrix::zeros(),
            st_vxx_fx: SMatrix::zeros(),
            st_vxx_fu: SMatrix::zeros(),
        }
    }

    /// Dense products, each in column-axpy form (`Fxᵀ`, `Fuᵀ` transposed once).
    pub(super) fn dense(
        &mut self,
        d: &ActionDerivatives<NX, NU>,
        vx: &SVector<f64, NX>,
        vxx: &SMatrix<f64, NX, NX>,
    ) {
        d.fx.transpose_to(&mut self.fx_t);
        d.fu.transpose_to(&mut self.fu_t);
        dense::mul_to(vxx, &d.fx, &mut self.vxx_fx);
        dense::mul_to(vxx, &d.fu, &mut self.vxx_fu);
        self.qx = d.lx;
        dense::mul_vec_add(&mut self.qx, 1.0, &self.fx_t, vx);
        self.qu = d.lu;
        dense::mul_vec_add(&mut self.qu, 1.0, &self.fu_t, vx);
        dense::mul_add_to(&d.lxx, &self.fx_t, &self.vxx_fx, &mut self.qxx);
        dense::mul_add_to(&d.luu, &self.fu_t, &self.vxx_fu, &mut self.quu);
        dense::mul_add_to(&d.lxu, &self.fx_t, &self.vxx_fu, &mut self.qxu);
    }

    /// The products for `Fx = P + S G`, `Fu = S W` with `n = NX/2`, `P = [[I, 0], [0, 0]]`,
    /// `S = [dt·I; I]`, `G = Fx[n.., :]`, `W = Fu[n.., :]` (a semi-implicit Euler step of
    /// `x = (q, v)`; see [`ActionModel::semi_implicit_euler_step`]):
    /// `Vxx' Fx = Vxx' P + (Vxx' S) G`, `Vxx' Fu = (Vxx' S) W`,
    /// `Fxᵀ Y = Pᵀ Y + Gᵀ (Sᵀ Y)`, `Fuᵀ Y = Wᵀ (Sᵀ Y)` — inner dimension `n` instead of `NX`.
    ///
    /// [`ActionModel::semi_implicit_euler_step`]: crate::ocp::ActionModel::semi_implicit_euler_step
    pub(super) fn semi_implicit_euler(
        &mut self,
        d: &ActionDerivatives<NX, NU>,
        vx: &SVector<f64, NX>,
        vxx: &SMatrix<f64, NX, NX>,
        dt: f64,
    ) {
        let n = NX / 2;
        let (fx, fu) = (&d.fx.data.0, &d.fu.data.0);
        // Columns c < n of Gᵀ and Wᵀ: rows n + c of Fx and Fu.
        let (gt, wt) = (&mut self.fx_t.data.0, &mut self.fu_t.data.0);
        for c in 0..n {
            for (i, col) in fx.iter().enumerate() {
                gt[c][i] = col[n + c];
            }
            for (i, col) in fu.iter().enumerate() {
                wt[c][i] = col[n + c];
            }
        }
        let v = &vxx.data.0;
        let vs = &mut self.vxx_s.data.0;
        for c in 0..n {
            for i in 0..NX {
                vs[c][i] = dt * v[c][i] + v[n + c][i];
            }
        }
        let vs = &self.vxx_s.data.0;
        // Y = Vxx' Fx, Z = Vxx' Fu.
        for (j, (y, fxj)) in self.vxx_fx.data.0.iter_mut().zip(fx.iter()).enumerate() {
            let mut acc = if j < n { v[j] } else { [0.0; NX] };
            for c in 0..n {
                dense::axpy(&mut acc, fxj[n + c], &vs[c]);
            }
            *y = acc;
        }
        for (z, fuj) in self.vxx_fu.data.0.iter_mut().zip(fu.iter()) {
            let mut acc = [0.0; NX];
            for c in 0..n {
                dense::axpy(&mut acc, fuj[n + c], &vs[c]);
            }
            *z = acc;
        }
        // Sᵀ Y, Sᵀ Z.
        let (y, z) = (&self.vxx_fx.data.0, &self.vxx_fu.data.0);
        for (sy, yj) in self.st_vxx_fx.data.0.iter_mut().zip(y.iter()) {
            for c in 0..n {
                sy[c] = dt * yj[c] + yj[n + c];
            }
        }
        for (sz, zj) in self.st_vxx_fu.data.0.iter_mut().zip(z.iter()) {
            for c in 0..n {
                sz[c] = dt * zj[c] + zj[n + c];
            }
        }
        let (sy, sz) = (&self.st_vxx_fx.data.0, &self.st_vxx_fu.data.0);
        let (gt, wt) = (&self.fx_t.data.0, &self.fu_t.data.0);
        // Qxx = Lxx + Pᵀ Y + Gᵀ (Sᵀ Y).
        for (j, q) in self.qxx.data.0.iter_mut().enumerate() {
            let mut acc = d.lxx.data.0[j];
            for c in 0..n {
                acc[c] += y[j][c];
            }
            for c in 0..n {
                dense::axpy(&mut acc, sy[j][c], &gt[c]);
            }
            *q = acc;
        }
        // Qxu = Lxu + Pᵀ Z + Gᵀ (Sᵀ Z), Quu = Luu + Wᵀ (Sᵀ Z).
        for j in 0..NU {
            let mut acc = d.lxu.data.0[j];
            for c in 0..n {
                acc[c] += z[j][c];
            }
            for c in 0..n {
                dense::axpy(&mut acc, sz[j][c], &gt[c]);
            }
            self.qxu.data.0[j] = acc;
            let mut acc = d.luu.data.0[j];
            for c in 0..n {
                dense::axpy(&mut acc, sz[j][c], &wt[c]);
            }
            self.quu.data.0[j] = acc;
        }
        // Qx = Lx + Pᵀ Vx' + Gᵀ (Sᵀ Vx'), Qu = Lu + Wᵀ (Sᵀ Vx').
        let vx = &vx.data.0[0];
        let mut qx = d.lx.data.0[0];
        let mut qu = d.lu.data.0[0];
        for c in 0..n {
            qx[c] += vx[c];
        }
        for c in 0..n {
            let s = dt * vx[c] + vx[n + c];
            dense::axpy(&mut qx, s, &gt[c]);
            dense::axpy(&mut qu, s, &wt[c]);
        }
        self.qx.data.0[0] = qx;
        self.qu.data.0[0] = qu;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::boxed::Box;

    /// On Jacobians of the Euler structure both forms give the same model to round-off.
    #[test]
    fn euler_form_matches_dense_form() {
        const NX: usize = 8;
        const NU: usize = 3;
        let n = NX / 2;
        let dt = 0.05;
        let f =
            |seed: f64, i: usize, j: usize| libm::sin(seed + 1.7 * i as f64 + 0.3 * (j * j) as f64);
        let g = SMatrix::<f64, 4, NX>::from_fn(|i, j| f(0.2, i, j));
        let w = SMatrix::<f64, 4, NU>::from_fn(|i, j| f(1.2, i, j));
        let mut d = ActionDerivatives::<NX, NU>::zeros();
        for j in 0..NX {
            for c in 0..n {
                d.fx[(n + c, j)] = g[(c, j)];
                d.fx[(c, j)] = f64::from(u8::from(c == j)) + dt * g[(c, j)];
            }
        }
        for j in 0..NU {
            for c in 0..n {
                d.fu[(n + c, j)] = w[(c, j)];
                d.fu[(c, j)] = dt * w[(c, j)];
            }
        }
        let a = SMatrix::<f64, NX, NX>::from_fn(|i, j| f(2.1, i, j));
        d.lxx = a.tr_mul(&a);
        d.luu = SMatrix::identity();
        d.lxu = SMatrix::from_fn(|i, j| f(0.7, i, j));
        d.lx = SVector::from_fn(|i, _| f(0.9, i, 0));
        d.lu = SVector::from_fn(|i, _| f(1.9, i, 0));
        let b = SMatrix::<f64, NX, NX>::from_fn(|i, j| f(3.3, i, j));
        let vxx = b.tr_mul(&b);
        let vx = SVector::<f64, NX>::from_fn(|i, _| f(4.4, i, 0));
        let (mut dense, mut euler) = (Box::new(QFunction::new()), Box::new(QFunction::new()));
        dense.dense(&d, &vx, &vxx);
        euler.semi_implicit_euler(&d, &vx, &vxx, dt);
        assert!((dense.qx - euler.qx).amax() < 1e-12);
        assert!((dense.qu - euler.qu).amax() < 1e-12);
        assert!((dense.qxx - euler.qxx).amax() < 1e-12);
        assert!((dense.qxu - euler.qxu).amax() < 1e-12);
        assert!((dense.quu - euler.quu).amax() < 1e-12);
        let expect = d.lxx + d.fx.transpose() * vxx * d.fx;
        assert!((dense.qxx - expect).amax() < 1e-12);
        let expect = d.lxu + d.fx.transpose() * vxx * d.fu;
        assert!((dense.qxu - expect).amax() < 1e-12);
        let expect = d.luu + d.fu.transpose() * vxx * d.fu;
        assert!((dense.quu - expect).amax() < 1e-12);
    }
}
