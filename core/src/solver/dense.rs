//! Small dense kernels of the backward pass, written over the column-major storage of
//! nalgebra's fixed-size matrices so that they vectorise and need no temporaries: products
//! in column-`axpy` form (`out[:, j] = Σ_k a[:, k] b[k, j]`, contiguous columns; a transposed
//! factor is transposed once rather than multiplied by dot products, which do not vectorise
//! without reassociation), and a Cholesky factorisation with forward/back substitution on
//! many right-hand sides at once.

use nalgebra::{SMatrix, SVector};

/// `y += s · x`.
#[inline(always)]
pub(super) fn axpy<const N: usize>(y: &mut [f64; N], s: f64, x: &[f64; N]) {
    for i in 0..N {
        y[i] += s * x[i];
    }
}

/// `out = a b`, column by column (`out[:, j] = Σ_k a[:, k] b[k, j]`).
pub(super) fn mul_to<const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<f64, R, K>,
    b: &SMatrix<f64, K, C>,
    out: &mut SMatrix<f64, R, C>,
) {
    let (a, b) = (&a.data.0, &b.data.0);
    for (o, bj) in out.data.0.iter_mut().zip(b.iter()) {
        // A local accumulator, so the column stays in registers.
        let mut acc = [0.0; R];
        for (ak, &s) in a.iter().zip(bj.iter()) {
            axpy(&mut acc, s, ak);
        }
        *o = acc;
    }
}

/// `out = c + a b`, column by column.
pub(super) fn mul_add_to<const R: usize, const K: usize, const C: usize>(
    c: &SMatrix<f64, R, C>,
    a: &SMatrix<f64, R, K>,
    b: &SMatrix<f64, K, C>,
    out: &mut SMatrix<f64, R, C>,
) {
    let (a, b) = (&a.data.0, &b.data.0);
    for ((o, bj), cj) in out.data.0.iter_mut().zip(b.iter()).zip(c.data.0.iter()) {
        let mut acc = *cj;
        for (ak, &s) in a.iter().zip(bj.iter()) {
            axpy(&mut acc, s, ak);
        }
        *o = acc;
    }
}

/// `y += s · a x`.
pub(super) fn mul_vec_add<const R: usize, const C: usize>(
    y: &mut SVector<f64, R>,
    s: f64,
    a: &SMatrix<f64, R, C>,
    x: &SVector<f64, C>,
) {
    let y = &mut y.data.0[0];
    for (ak, &xk) in a.data.0.iter().zip(x.iter()) {
        axpy(y, s * xk, ak);
    }
}

/// In-place Cholesky factorisation `A = L Lᵀ` of a symmetric matrix (lower triangle read,
/// `L` written there; the strict upper triangle is left as it was). `false` if `A` is not
/// (numerically) positive definite.
pub(super) fn cholesky_in_place<const N: usize>(a: &mut SMatrix<f64, N, N>) -> bool {
    let l = &mut a.data.0;
    for j in 0..N {
        // Column j: l[j][i] for i ≥ j.
        for k in 0..j {
            let ljk = l[k][j];
            for i in j..N {
                l[j][i] -= ljk * l[k][i];
            }
        }
        let d = l[j][j];
        if !(d.is_finite() && d > 0.0) {
            return false;
        }
        let d = libm::sqrt(d);
        l[j][j] = d;
        let inv = 1.0 / d;
        for i in j + 1..N {
            l[j][i] *= inv;
        }
    }
    true
}

/// `x ← A⁻¹ x` with `A = L Lᵀ` from [`cholesky_in_place`].
pub(super) fn cholesky_solve_vec<const N: usize>(l: &SMatrix<f64, N, N>, x: &mut SVector<f64, N>) {
    let l = &l.data.0;
    for i in 0..N {
        let mut s = x[i];
        for k in 0..i {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    for i in (0..N).rev() {
        let mut s = x[i];
        for k in i + 1..N {
            s -= l[i][k] * x[k];
        }
        x[i] = s / l[i][i];
    }
}

/// `B ← B A⁻¹` with `A = L Lᵀ` from [`cholesky_in_place`] (i.e. `Bᵀ ← A⁻¹ Bᵀ`, one solve
/// per row of `B`), substituting whole columns of `B` at a time.
pub(super) fn cholesky_solve_right<const R: usize, const N: usize>(
    l: &SMatrix<f64, N, N>,
    b: &mut SMatrix<f64, R, N>,
) {
    let l = &l.data.0;
    let b = &mut b.data.0;
    // Y Lᵀ = B: column i of Y is (b_i − Σ_{k<i} L[i,k] y_k) / L[i,i].
    for i in 0..N {
        let (done, rest) = b.split_at_mut(i);
        let bi = &mut rest[0];
        for (k, yk) in done.iter().enumerate() {
            axpy(bi, -l[k][i], yk);
        }
        let inv = 1.0 / l[i][i];
        bi.iter_mut().for_each(|v| *v *= inv);
    }
    // X L = Y: column i of X is (y_i − Σ_{k>i} L[k,i] x_k) / L[i,i].
    for i in (0..N).rev() {
        let (head, done) = b.split_at_mut(i + 1);
        let bi = &mut head[i];
        for (off, xk) in done.iter().enumerate() {
            axpy(bi, -l[i][i + 1 + off], xk);
        }
        let inv = 1.0 / l[i][i];
        bi.iter_mut().for_each(|v| *v *= inv);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m<const R: usize, const C: usize>(seed: f64) -> SMatrix<f64, R, C> {
        SMatrix::from_fn(|i, j| libm::sin(seed + 1.3 * i as f64 + 0.7 * j as f64 * seed))
    }

    #[test]
    fn products_match_nalgebra() {
        let (a, b) = (m::<7, 5>(0.3), m::<5, 6>(1.1));
        let mut out = SMatrix::<f64, 7, 6>::zeros();
        mul_to(&a, &b, &mut out);
        assert!((out - a * b).amax() < 1e-14);
        let c = m::<7, 6>(2.0);
        mul_add_to(&c, &a, &b, &mut out);
        assert!((out - (c + a * b)).amax() < 1e-14);
        let (x, y) = (m::<5, 1>(0.6), m::<7, 1>(0.2));
        let mut z = y;
        mul_vec_add(&mut z, -2.0, &a, &x);
        assert!((z - (y - a * x * 2.0)).amax() < 1e-14);
    }

    #[test]
    fn cholesky_solves_match_nalgebra_and_reject_indefinite() {
        let g = m::<6, 6>(0.8);
        let a = g.tr_mul(&g) + SMatrix::<f64, 6, 6>::identity();
        let mut l = a;
        assert!(cholesky_in_place(&mut l));
        let llt = a.cholesky().unwrap();
        let mut x = m::<6, 1>(0.1);
        let expect = llt.solve(&x);
        cholesky_solve_vec(&l, &mut x);
        assert!((x - expect).amax() < 1e-12);
        let mut b = m::<4, 6>(1.7);
        let expect = llt.solve(&b.transpose()).transpose();
        cholesky_solve_right(&l, &mut b);
        assert!((b - expect).amax() < 1e-12);
        let mut bad = a - SMatrix::<f64, 6, 6>::identity() * 100.0;
        assert!(!cholesky_in_place(&mut bad));
        let mut nan = a;
        nan[(3, 3)] = f64::NAN;
        assert!(!cholesky_in_place(&mut nan));
    }
}
