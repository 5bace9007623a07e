//! Box-constrained quadratic programme by projected Newton (Tassa, Mansard, Todorov,
//! "Control-limited differential dynamic programming", ICRA 2014; Crocoddyl's `BoxQP`):
//! `min ½ xᵀHx + qᵀx` subject to `lb ≤ x ≤ ub`.

use nalgebra::{Cholesky, Const, SMatrix, SVector};

/// Tolerances and bounds of the projected-Newton iterations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxQpSettings {
    /// Maximum number of Newton iterations (at least 1).
    pub max_iter: usize,
    /// Armijo fraction of the projected line search.
    pub th_acceptstep: f64,
    /// Convergence threshold on the ∞-norm of the free gradient.
    pub th_grad: f64,
    /// Regularisation added to the diagonal of the free Hessian block.
    pub reg: f64,
}

impl Default for BoxQpSettings {
    /// Crocoddyl's BoxFDDP choice: 100 iterations, 0.1, 1e-5, no regularisation.
    fn default() -> Self {
        BoxQpSettings {
            max_iter: 100,
            th_acceptstep: 0.1,
            th_grad: 1e-5,
            reg: 0.0,
        }
    }
}

/// The free Hessian block is not positive definite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotPositiveDefinite;

/// Minimiser and the factorised free block of the box QP.
#[derive(Clone, Debug)]
pub struct BoxQpSolution<const N: usize> {
    /// The minimiser (within the tolerance).
    pub x: SVector<f64, N>,
    /// `free[j]` is false when `x_j` sits on a bound with the gradient pushing outwards.
    pub free: [bool; N],
    /// Cholesky factor of `H` with the clamped rows and columns replaced by those of the
    /// identity: a permuted `blkdiag(H_ff, I)`.
    factor: Cholesky<f64, Const<N>>,
}

impl<const N: usize> BoxQpSolution<N> {
    /// `H_ff⁻¹ b_f` on the free rows and zero on the clamped ones (the rows of `b` that are
    /// clamped are ignored); the free block is solved through its Cholesky factor.
    pub fn solve_free<const C: usize>(&self, b: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let mut rhs = *b;
        for j in 0..N {
            if !self.free[j] {
                rhs.row_mut(j).fill(0.0);
            }
        }
        self.factor.solve_mut(&mut rhs);
        rhs
    }
}

/// The line-search step lengths 1, ½, …, 2⁻⁹.
const ALPHAS: usize = 10;

fn objective<const N: usize>(
    h: &SMatrix<f64, N, N>,
    q: &SVector<f64, N>,
    x: &SVector<f64, N>,
) -> f64 {
    0.5 * x.dot(&(h * x)) + q.dot(x)
}

fn clamp<const N: usize>(
    x: &SVector<f64, N>,
    lb: &SVector<f64, N>,
    ub: &SVector<f64, N>,
) -> SVector<f64, N> {
    SVector::from_fn(|i, _| x[i].min(ub[i]).max(lb[i]))
}

/// Solves `min ½ xᵀHx + qᵀx` on `lb ≤ x ≤ ub` from `x_init` (clamped into the box first).
///
/// Each iteration classifies the indices (clamped: on a bound with the gradient pointing out
/// of the box), takes the Newton step of the free block with the clamped entries fixed, and
/// line-searches its projection onto the box with an Armijo rule; it stops when the free
/// gradient `q_f + H_ff x_f + H_fc x_c` is below `th_grad` in ∞-norm, or after `max_iter`
/// iterations (at least one is performed).
pub fn box_qp<const N: usize>(
    settings: &BoxQpSettings,
    h: &SMatrix<f64, N, N>,
    q: &SVector<f64, N>,
    lb: &SVector<f64, N>,
    ub: &SVector<f64, N>,
    x_init: &SVector<f64, N>,
) -> Result<BoxQpSolution<N>, NotPositiveDefinite> {
    let mut x = clamp(x_init, lb, ub);
    let mut iteration = 0;
    loop {
        let g = q + h * x;
        let free: [bool; N] = core::array::from_fn(|j| {
            !((x[j] == lb[j] && g[j] > 0.0) || (x[j] == ub[j] && g[j] < 0.0))
        });
        let masked = SMatrix::<f64, N, N>::from_fn(|i, j| match (free[i], free[j]) {
            (true, true) if i == j => h[(i, j)] + settings.reg,
            (true, true) => h[(i, j)],
            _ if i == j => 1.0,
            _ => 0.0,
        });
        let factor = masked.cholesky().ok_or(NotPositiveDefinite)?;
        let free_gradient = SVector::<f64, N>::from_fn(|j, _| if free[j] { g[j] } else { 0.0 });
        if free_gradient.amax() <= settings.th_grad {
            return Ok(BoxQpSolution { x, free, factor });
        }
        let dx = -factor.solve(&free_gradient);
        x = line_search(settings, h, q, lb, ub, &x, &g, &dx);
        iteration += 1;
        if iteration >= settings.max_iter {
            return Ok(BoxQpSolution { x, free, factor });
        }
    }
}

/// Projected backtracking: the first `α ∈ {1, ½, …}` with
/// `f(x) − f(P(x + α dx)) > th_acceptstep · gᵀ(x − P(x + α dx))`, or `x` unchanged.
fn line_search<const N: usize>(
    settings: &BoxQpSettings,
    h: &SMatrix<f64, N, N>,
    q: &SVector<f64, N>,
    lb: &SVector<f64, N>,
    ub: &SVector<f64, N>,
    x: &SVector<f64, N>,
    g: &SVector<f64, N>,
    dx: &SVector<f64, N>,
) -> SVector<f64, N> {
    let f_old = objective(h, q, x);
    let mut alpha = 1.0;
    for _ in 0..ALPHAS {
        let x_new = clamp(&(x + dx * alpha), lb, ub);
        let f_new = objective(h, q, &x_new);
        if f_old - f_new > settings.th_acceptstep * g.dot(&(x - x_new)) {
            return x_new;
        }
        alpha *= 0.5;
    }
    *x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unique KKT point, by enumerating every assignment of free/lower/upper.
    fn enumerate<const N: usize>(
        h: &SMatrix<f64, N, N>,
        q: &SVector<f64, N>,
        lb: &SVector<f64, N>,
        ub: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let mut combos = 1;
        for _ in 0..N {
            combos *= 3;
        }
        for c in 0..combos {
            let mut code = c;
            let state: [u8; N] = core::array::from_fn(|_| {
                let s = (code % 3) as u8;
                code /= 3;
                s
            });
            // Fix the bounded entries, solve the free block exactly.
            let mut x = SVector::<f64, N>::from_fn(|j, _| match state[j] {
                1 => lb[j],
                2 => ub[j],
                _ => 0.0,
            });
            let m = SMatrix::<f64, N, N>::from_fn(|i, j| match (state[i], state[j]) {
                (0, 0) => h[(i, j)],
                _ if i == j => 1.0,
                _ => 0.0,
            });
            let g_fixed = q + h * x;
            let r =
                SVector::<f64, N>::from_fn(|j, _| if state[j] == 0 { -g_fixed[j] } else { 0.0 });
            x += m.cholesky().unwrap().solve(&r);
            let g = q + h * x;
            let ok = (0..N).all(|j| match state[j] {
                0 => x[j] >= lb[j] - 1e-12 && x[j] <= ub[j] + 1e-12,
                1 => g[j] >= -1e-12,
                _ => g[j] <= 1e-12,
            });
            if ok {
                return x;
            }
        }
        panic!("no KKT point");
    }

    #[test]
    fn projected_newton_finds_the_kkt_point() {
        let mut seed = 1u64;
        let mut uniform = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let settings = BoxQpSettings {
            th_grad: 1e-12,
            ..BoxQpSettings::default()
        };
        let mut clamped_seen = 0;
        for _ in 0..200 {
            let l = SMatrix::<f64, 4, 4>::from_fn(|_, _| uniform());
            let h = l.transpose() * l + SMatrix::identity() * 0.05;
            let q = SVector::<f64, 4>::from_fn(|_, _| 3.0 * uniform());
            let lb = SVector::<f64, 4>::from_fn(|_, _| -0.2 - uniform().abs());
            let ub = SVector::<f64, 4>::from_fn(|_, _| 0.2 + uniform().abs());
            let init = SVector::<f64, 4>::from_fn(|_, _| 5.0 * uniform());
            let sol = box_qp(&settings, &h, &q, &lb, &ub, &init).unwrap();
            let expected = enumerate(&h, &q, &lb, &ub);
            assert!(
                (sol.x - expected).amax() < 1e-9,
                "{} vs {}",
                sol.x,
                expected
            );
            clamped_seen += sol.free.iter().filter(|f| !**f).count();
            // The free-block solve: H_ff⁻¹ on the free rows, zero on the clamped ones.
            let b = SMatrix::<f64, 4, 3>::from_fn(|_, _| uniform());
            let y = sol.solve_free(&b);
            for i in 0..4 {
                if sol.free[i] {
                    let row: f64 = (0..4)
                        .filter(|&j| sol.free[j])
                        .map(|j| h[(i, j)] * y[(j, 0)])
                        .sum();
                    assert!((row - b[(i, 0)]).abs() < 1e-9);
                } else {
                    assert!(y.row(i).iter().all(|v| *v == 0.0));
                }
            }
        }
        assert!(clamped_seen > 100, "the cases should exercise the bounds");
    }

    #[test]
    fn indefinite_free_block_is_an_error() {
        let h = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, -1.0);
        let q = SVector::<f64, 2>::zeros();
        let b = SVector::<f64, 2>::repeat(1.0);
        assert!(box_qp(&BoxQpSettings::default(), &h, &q, &(-b), &b, &q).is_err());
    }
}
