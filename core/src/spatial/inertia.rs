//! Spatial inertia of a rigid body, in the centre-of-mass form and in the origin form.

use core::ops::{Add, AddAssign};

use nalgebra::{Matrix3, Matrix6, Vector3};

use super::{Force, Motion, skew, skew_square};
use crate::multibody::BodyInertia;

/// Spatial inertia `(m, c, Ī)`: mass, centre of mass `c` in the frame, rotational inertia `Ī`
/// about the centre of mass in frame axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m).
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass (kg·m²), symmetric.
    pub rotational: Matrix3<f64>,
}

impl Inertia {
    /// An inertia from mass, centre of mass and rotational inertia about it.
    #[inline(always)]
    pub const fn new(mass: f64, com: Vector3<f64>, rotational: Matrix3<f64>) -> Self {
        Inertia {
            mass,
            com,
            rotational,
        }
    }

    /// The inertia of a model table entry.
    #[inline(always)]
    pub const fn from_body(b: &BodyInertia) -> Self {
        let i = &b.inertia;
        Inertia {
            mass: b.mass,
            com: Vector3::new(b.com[0], b.com[1], b.com[2]),
            rotational: Matrix3::new(
                i[0][0], i[0][1], i[0][2], i[1][0], i[1][1], i[1][2], i[2][0], i[2][1], i[2][2],
            ),
        }
    }

    /// The model table entry of this inertia (the inverse of [`from_body`](Self::from_body)).
    pub fn to_body(&self) -> BodyInertia {
        let r = &self.rotational;
        BodyInertia {
            mass: self.mass,
            com: [self.com.x, self.com.y, self.com.z],
            inertia: [
                [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
            ],
        }
    }

    /// Momentum of the body moving with `m`: `f = m (v − c × ω)`, `n = Ī ω + c × f`.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        let l = (m.linear - self.com.cross(&m.angular)) * self.mass;
        Force::new(l, self.rotational * m.angular + self.com.cross(&l))
    }

    /// The same inertia in origin form `(m, h = m c, I_O = Ī − m [c]×²)`.
    #[inline(always)]
    pub fn to_origin(&self) -> InertiaAtOrigin {
        InertiaAtOrigin {
            mass: self.mass,
            first_moment: self.com * self.mass,
            rotational: self.rotational - skew_square(&self.com) * self.mass,
        }
    }

    /// The 6×6 matrix `[[m I, −m [c]×], [m [c]×, Ī − m [c]×²]]` mapping motion to momentum.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        self.to_origin().to_matrix()
    }
}

/// Spatial inertia in origin form `(m, h, I_O)`: mass, first moment `h = m c` and rotational
/// inertia about the frame origin. Inertias of several bodies in one frame add entry-wise,
/// which is why composite inertias are kept in this form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertiaAtOrigin {
    /// Mass (kg).
    pub mass: f64,
    /// First moment of mass `h = m c` (kg·m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin (kg·m²), symmetric.
    pub rotational: Matrix3<f64>,
}

impl InertiaAtOrigin {
    /// The zero inertia.
    pub const ZERO: InertiaAtOrigin = InertiaAtOrigin {
        mass: 0.0,
        first_moment: Vector3::new(0.0, 0.0, 0.0),
        rotational: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// Momentum of the body moving with `m`: `f = m v − h × ω`, `n = I_O ω + h × v`.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        Force::new(
            m.linear * self.mass - self.first_moment.cross(&m.angular),
            self.rotational * m.angular + self.first_moment.cross(&m.linear),
        )
    }

    /// Back to the centre-of-mass form; `None` for a zero mass.
    pub fn to_com(&self) -> Option<Inertia> {
        if self.mass <= 0.0 {
            return None;
        }
        let c = self.first_moment / self.mass;
        Some(Inertia::new(
            self.mass,
            c,
            self.rotational + skew_square(&c) * self.mass,
        ))
    }

    /// The 6×6 matrix `[[m I, −[h]×], [[h]×, I_O]]` mapping motion to momentum.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let h = skew(&self.first_moment);
        let mut y = Matrix6::zeros();
        y.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        y.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h));
        y.fixed_view_mut::<3, 3>(3, 0).copy_from(&h);
        y.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotational);
        y
    }
}

impl Add for InertiaAtOrigin {
    type Output = InertiaAtOrigin;
    #[inline(always)]
    fn add(mut self, o: InertiaAtOrigin) -> InertiaAtOrigin {
        self += o;
        self
    }
}

impl AddAssign for InertiaAtOrigin {
    #[inline(always)]
    fn add_assign(&mut self, o: InertiaAtOrigin) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}
