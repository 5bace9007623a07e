//! BoxFDDP (Mastalli et al., "A Feasibility-Driven Approach to Control-Limited DDP",
//! Autonomous Robots 2022, arXiv:2010.00411): FDDP whose gains come from a box QP on the
//! control increment once the iterate is feasible, and whose rollouts clamp the controls.

use nalgebra::{SMatrix, SVector};

use super::box_qp::{NotPositiveDefinite, box_qp};
use super::fddp::{Solver, Variant};
use super::{BoxQpSettings, Settings};
use crate::ocp::ControlBounds;

/// BoxFDDP: control bounds enforced.
#[derive(Clone, Copy, Debug)]
pub struct BoxFddpVariant;

impl Variant for BoxFddpVariant {
    const BOXED: bool = true;

    fn default_settings() -> Settings {
        Settings::box_fddp()
    }
}

/// The BoxFDDP solver.
pub type BoxFddp<const NX: usize, const NU: usize, const H: usize> =
    Solver<BoxFddpVariant, NX, NU, H>;

/// Gains of a bounded node: `min ½ duᵀ Quu du + Quᵀ du` on `lb − ū ≤ du ≤ ub − ū`, then
/// `k = −du*`, `K = Q̃uu⁻¹ Qux` (`Q̃uu⁻¹`: inverse of the free block, zero elsewhere, so the
/// rows of clamped controls vanish) and `Qu` zeroed on the clamped entries, so the stopping
/// test ignores directions the bounds block.
///
/// The QP starts from `−k` of the previous backward pass, i.e. from its own previous solution
/// `du*` (clamped into the box). Crocoddyl's source passes `k` itself, but on the reference
/// problem it is the start from `−k` that reproduces Crocoddyl 3.2.1's BoxFDDP iterates to the
/// last digit (17 iterations, identical cost); the start from `k` follows them for 14
/// iterations and then crawls with tiny steps when a tight `th_stop` is asked for.
pub(super) fn box_gains<const NX: usize, const NU: usize>(
    settings: &BoxQpSettings,
    bounds: &ControlBounds<NU>,
    u: &SVector<f64, NU>,
    quu: &SMatrix<f64, NU, NU>,
    qxu: &SMatrix<f64, NX, NU>,
    qu: &mut SVector<f64, NU>,
    k_previous: &SVector<f64, NU>,
) -> Result<(SVector<f64, NU>, SMatrix<f64, NU, NX>), NotPositiveDefinite> {
    let lb = bounds.lower - u;
    let ub = bounds.upper - u;
    let sol = box_qp(settings, quu, qu, &lb, &ub, &(-k_previous))?;
    let gain = sol.solve_free(&qxu.transpose());
    for j in 0..NU {
        if !sol.free[j] {
            qu[j] = 0.0;
        }
    }
    Ok((-sol.x, gain))
}
