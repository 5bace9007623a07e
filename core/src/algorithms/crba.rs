//! Composite rigid body algorithm (Featherstone 2008, §6.2) in the world frame.

use nalgebra::{SMatrix, SVector};

use crate::multibody::{Data, Model};

use super::kinematics::{kinematic_step, world_inertia};

/// Joint-space inertia matrix (Pinocchio `crba`): `M(q)`, **both triangles** filled
/// (Pinocchio fills the upper one only).
///
/// `M_ij = S_iᵀ Y^c_j S_j` for `i` an ancestor of (or equal to) `j`, with the composite
/// inertias `Y^c_j` summed entry-wise in the world frame. Fills `limi`, `omi`, `os`, `oycrb`
/// and `m`.
pub fn crba<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    q: &SVector<f64, NV>,
) -> &'d SMatrix<f64, NV, NV> {
    for i in 0..NV {
        kinematic_step(model, data, i, q[i]);
        data.oycrb[i] = world_inertia(&model.joints[i], &data.omi[i]);
    }
    // Entries of joints on different branches stay structurally zero.
    data.m.fill(0.0);
    for j in (0..NV).rev() {
        let yc = data.oycrb[j];
        let f = yc.apply(&data.os[j]);
        let mut next = Some(j);
        while let Some(i) = next {
            let mij = data.os[i].dot(&f);
            data.m[(i, j)] = mij;
            data.m[(j, i)] = mij;
            next = model.joints[i].parent;
        }
        if let Some(p) = model.joints[j].parent {
            data.oycrb[p] += yc;
        }
    }
    &data.m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TREE, state};
    use proptest::prelude::*;
    use std::boxed::Box;

    proptest! {
        #[test]
        fn mass_matrix_is_symmetric_positive_definite(q in state(2.0)) {
            let mut data = Box::new(Data::<N>::new());
            let m = *crba(&TREE, &mut data, &q);
            prop_assert!((m - m.transpose()).amax() == 0.0);
            prop_assert!(m.cholesky().is_some());
            // Joints 2 and 3 are on different branches, as are 2 and 4.
            prop_assert!(m[(2, 3)] == 0.0 && m[(2, 4)] == 0.0);
        }
    }
}
