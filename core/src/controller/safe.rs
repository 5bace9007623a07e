//! The safe command: what the controller outputs when a tick cannot trust its inputs or its
//! solve — gravity compensation of the robot alone, clamped to the torque limits, or zero when
//! even that cannot be computed.

use nalgebra::SVector;

use crate::algorithms::generalized_gravity;
use crate::multibody::{Data, Model};
use crate::ocp::ControlBounds;

/// `clamp(g(q))` for a finite `q`, else (or if `g(q)` is not finite) zero torque.
pub fn safe_command<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: Option<&SVector<f64, NV>>,
    limits: &ControlBounds<NV>,
) -> SVector<f64, NV> {
    let Some(q) = q.filter(|q| q.iter().all(|x| x.is_finite())) else {
        return SVector::zeros();
    };
    let g = generalized_gravity(model, data, q);
    if g.iter().all(|x| x.is_finite()) {
        limits.clamp(g)
    } else {
        SVector::zeros()
    }
}
