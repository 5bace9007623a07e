//! The carried payload: a rigid 0.1 m cube fixed to the flange, added exactly to the inertia of
//! the end effector's body in a plant-side copy of the model.

use gmlmpc_core::multibody::Model;
use gmlmpc_core::spatial::Inertia;
use nalgebra::{Matrix3, Vector3};

/// Edge of the payload cube (m).
pub const PAYLOAD_EDGE: f64 = 0.1;

/// A copy of `model` whose end-effector body (the body of frame `ee`) also carries a uniform
/// cube of mass `mass` and edge [`PAYLOAD_EDGE`], aligned with the `ee` frame, one face on the
/// flange: its centre is at `(0, 0, PAYLOAD_EDGE / 2)` in `ee` axes and its rotational inertia
/// about the centre is `mass · edge² / 6 · I₃`.
///
/// Exact ([`Model::with_rigid_body`]). `mass` must be positive.
pub(crate) fn with_payload<const NV: usize>(model: &Model<NV>, ee: usize, mass: f64) -> Model<NV> {
    let half = PAYLOAD_EDGE / 2.0;
    let cube = Inertia::new(
        mass,
        Vector3::new(0.0, 0.0, half),
        Matrix3::identity() * (mass * PAYLOAD_EDGE * PAYLOAD_EDGE / 6.0),
    );
    // `mass > 0`, so the total is positive; keep the model as it was otherwise.
    model.with_rigid_body(ee, &cube).unwrap_or(*model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_core::algorithms::{frame_placement, generalized_gravity};
    use gmlmpc_core::multibody::Data;
    use gmlmpc_core::robots::MOBILE_IIWA14;
    use nalgebra::SVector;

    /// The payload's weight seen at the joints equals `Jᵀ` of the force `m g` at the cube's
    /// centre: the difference of the generalized gravities of the two models.
    #[test]
    fn payload_adds_its_weight_at_its_centre() {
        let model = &MOBILE_IIWA14;
        let ee = model.frame_index("ee").unwrap();
        let m = 12.0;
        let loaded = with_payload(model, ee, m);
        let mass = |md: &Model<10>| md.joints.iter().map(|j| j.inertia.mass).sum::<f64>();
        assert!((mass(&loaded) - mass(model) - m).abs() < 1e-12);
        let q = SVector::<f64, 10>::from_fn(|i, _| 0.3 * (i as f64 + 1.0).sin());
        let mut data = Box::new(Data::<10>::new());
        let g0 = *generalized_gravity(model, &mut data, &q);
        let g1 = *generalized_gravity(&loaded, &mut data, &q);
        // Finite differences of the payload's potential energy m |g| z_c(q).
        let centre_height = |q: &SVector<f64, 10>, data: &mut Data<10>| {
            gmlmpc_core::algorithms::forward_kinematics(model, data, q);
            let omf = frame_placement(model, data, ee).unwrap();
            omf.act_point(&Vector3::new(0.0, 0.0, PAYLOAD_EDGE / 2.0)).z
        };
        for i in 0..10 {
            let h = 1e-6;
            let mut qp = q;
            qp[i] += h;
            let mut qm = q;
            qm[i] -= h;
            let dz = (centre_height(&qp, &mut data) - centre_height(&qm, &mut data)) / (2.0 * h);
            let expected = m * 9.81 * dz;
            assert!(((g1[i] - g0[i]) - expected).abs() < 1e-6, "joint {i}");
        }
    }
}
