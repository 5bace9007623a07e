//! Spatial algebra (Featherstone, "Rigid Body Dynamics Algorithms", 2008, ch. 2), in Pinocchio's
//! conventions: 6-vectors are stored **linear part first, then angular**; a placement `aMb` maps
//! coordinates of frame `b` to frame `a` (`p_a = R·p_b + t`); `act` moves a quantity from `b` to
//! `a`, `act_inv` from `a` to `b`.

mod explog;
mod force;
mod inertia;
mod motion;
mod se3;

pub use explog::{exp3, exp6, log3, log6};
pub use force::Force;
pub use inertia::{Inertia, InertiaAtOrigin};
pub use motion::Motion;
pub use se3::Se3;

use nalgebra::{Matrix3, Vector3};

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
#[inline(always)]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `[v]×²` = `v vᵀ − |v|² I`, computed without forming `[v]×`.
#[inline(always)]
pub(crate) fn skew_square(v: &Vector3<f64>) -> Matrix3<f64> {
    let (x, y, z) = (v.x, v.y, v.z);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    Matrix3::new(
        -yy - zz,
        x * y,
        x * z,
        x * y,
        -xx - zz,
        y * z,
        x * z,
        y * z,
        -xx - yy,
    )
}
