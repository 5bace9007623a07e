//! Rigid placements SE(3) and their actions on points, motions, forces and inertias.

use core::ops::Mul;

use nalgebra::{Matrix3, Vector3};

use super::{Force, Inertia, Motion};
use crate::multibody::Placement;

/// A rigid placement `aMb = (R, t)`: `p_a = R·p_b + t` (R's columns are `b`'s axes in `a`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// Rotation `R` (orthonormal, det +1).
    pub rotation: Matrix3<f64>,
    /// Translation `t`: the origin of `b` in `a` (m).
    pub translation: Vector3<f64>,
}

impl Se3 {
    /// The identity placement.
    pub const IDENTITY: Se3 = Se3 {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A placement from rotation and translation.
    #[inline(always)]
    pub const fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Se3 {
            rotation,
            translation,
        }
    }

    /// The placement of a model table entry (row-major rotation).
    #[inline(always)]
    pub const fn from_placement(p: &Placement) -> Self {
        let r = &p.rotation;
        Se3 {
            rotation: Matrix3::new(
                r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
            ),
            translation: Vector3::new(p.translation[0], p.translation[1], p.translation[2]),
        }
    }

    /// The inverse `bMa = (Rᵀ, −Rᵀ t)`.
    #[inline(always)]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rotation.transpose();
        Se3::new(rt, -(rt * self.translation))
    }

    /// A point of `b` expressed in `a`: `R p + t`.
    #[inline(always)]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// A point of `a` expressed in `b`: `Rᵀ (p − t)`.
    #[inline(always)]
    pub fn act_inv_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.tr_mul(&(p - self.translation))
    }

    /// A motion given in `b`, expressed in `a`: `(R v + t × R ω, R ω)`.
    #[inline(always)]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = self.rotation * m.angular;
        Motion::new(self.rotation * m.linear + self.translation.cross(&w), w)
    }

    /// A motion given in `a`, expressed in `b`: `(Rᵀ (v − t × ω), Rᵀ ω)`.
    #[inline(always)]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        Motion::new(
            self.rotation
                .tr_mul(&(m.linear - self.translation.cross(&m.angular))),
            self.rotation.tr_mul(&m.angular),
        )
    }

    /// A force given in `b`, expressed in `a`: `(R f, R n + t × R f)`.
    #[inline(always)]
    pub fn act_force(&self, f: &Force) -> Force {
        let l = self.rotation * f.linear;
        Force::new(l, self.rotation * f.angular + self.translation.cross(&l))
    }

    /// A force given in `a`, expressed in `b`: `(Rᵀ f, Rᵀ (n − t × f))`.
    #[inline(always)]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        Force::new(
            self.rotation.tr_mul(&f.linear),
            self.rotation
                .tr_mul(&(f.angular - self.translation.cross(&f.linear))),
        )
    }

    /// An inertia given in `b`, expressed in `a`: `(m, R c + t, R Ī Rᵀ)`.
    #[inline(always)]
    pub fn act_inertia(&self, y: &Inertia) -> Inertia {
        Inertia::new(
            y.mass,
            self.act_point(&y.com),
            self.rotation * y.rotational * self.rotation.transpose(),
        )
    }

    /// An inertia given in `a`, expressed in `b`: `(m, Rᵀ (c − t), Rᵀ Ī R)`.
    #[inline(always)]
    pub fn act_inv_inertia(&self, y: &Inertia) -> Inertia {
        Inertia::new(
            y.mass,
            self.act_inv_point(&y.com),
            self.rotation.tr_mul(&y.rotational) * self.rotation,
        )
    }
}

impl Mul for Se3 {
    type Output = Se3;
    /// Composition `aMb · bMc = aMc`.
    #[inline(always)]
    fn mul(self, o: Se3) -> Se3 {
        Se3::new(
            self.rotation * o.rotation,
            self.rotation * o.translation + self.translation,
        )
    }
}
