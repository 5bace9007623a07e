//! Spatial algebra (Featherstone, "Rigid Body Dynamics Algorithms", 2008, ch. 2), in Pinocchio's
//! conventions: 6-vectors are stored **linear part first, then angular**; a placement `aMb` maps
//! coordinates of frame `b` to frame `a` (`p_a = R·p_b + t`); `act` moves a quantity from `b` to
//! `a`, `act_inv` from `a` to `b`.

/// The parts [`Motion`] and [`Force`] share: the type (a linear and an angular 3-vector), the
/// zero, construction from the linear and angular parts or from a 6-vector (linear part first),
/// and the vector-space operators, entry by entry.
/// `six_vector!(/// doc, Type, "noun", "[linear; angular]", linear = "doc", angular = "doc")`.
macro_rules! six_vector {
    (
        $(#[$doc:meta])* $t:ident, $noun:literal, $vector:literal,
        linear = $linear:literal, angular = $angular:literal;
    ) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $t {
            #[doc = $linear]
            pub linear: nalgebra::Vector3<f64>,
            #[doc = $angular]
            pub angular: nalgebra::Vector3<f64>,
        }

        impl $t {
            #[doc = concat!("The zero ", $noun, ".")]
            pub const ZERO: $t = $t {
                linear: nalgebra::Vector3::new(0.0, 0.0, 0.0),
                angular: nalgebra::Vector3::new(0.0, 0.0, 0.0),
            };

            #[doc = concat!("A ", $noun, " from its linear and angular parts.")]
            #[inline(always)]
            pub const fn new(
                linear: nalgebra::Vector3<f64>,
                angular: nalgebra::Vector3<f64>,
            ) -> Self {
                $t { linear, angular }
            }

            #[doc = concat!("The 6-vector `", $vector, "`.")]
            #[inline(always)]
            pub fn to_vector(&self) -> nalgebra::Vector6<f64> {
                nalgebra::Vector6::new(
                    self.linear.x,
                    self.linear.y,
                    self.linear.z,
                    self.angular.x,
                    self.angular.y,
                    self.angular.z,
                )
            }

            #[doc = concat!("The ", $noun, " of a 6-vector `", $vector, "`.")]
            #[inline(always)]
            pub fn from_vector(x: &nalgebra::Vector6<f64>) -> Self {
                $t {
                    linear: nalgebra::Vector3::new(x[0], x[1], x[2]),
                    angular: nalgebra::Vector3::new(x[3], x[4], x[5]),
                }
            }
        }

        impl core::ops::Add for $t {
            type Output = $t;
            #[inline(always)]
            fn add(self, o: $t) -> $t {
                $t::new(self.linear + o.linear, self.angular + o.angular)
            }
        }

        impl core::ops::Sub for $t {
            type Output = $t;
            #[inline(always)]
            fn sub(self, o: $t) -> $t {
                $t::new(self.linear - o.linear, self.angular - o.angular)
            }
        }

        impl core::ops::AddAssign for $t {
            #[inline(always)]
            fn add_assign(&mut self, o: $t) {
                self.linear += o.linear;
                self.angular += o.angular;
            }
        }

        impl core::ops::SubAssign for $t {
            #[inline(always)]
            fn sub_assign(&mut self, o: $t) {
                self.linear -= o.linear;
                self.angular -= o.angular;
            }
        }

        impl core::ops::Neg for $t {
            type Output = $t;
            #[inline(always)]
            fn neg(self) -> $t {
                $t::new(-self.linear, -self.angular)
            }
        }

        impl core::ops::Mul<f64> for $t {
            type Output = $t;
            #[inline(always)]
            fn mul(self, s: f64) -> $t {
                $t::new(self.linear * s, self.angular * s)
            }
        }
    };
}

six_vector!(
    /// A spatial motion vector `(v, ω)`: linear part first, then angular.
    Motion, "motion", "[v; ω]",
    linear = "Linear part `v` (velocity of the point at the frame origin), m/s.",
    angular = "Angular part `ω`, rad/s.";
);
six_vector!(
    /// A spatial force vector `(f, n)`: linear part (force) first, then angular (moment about the
    /// frame origin).
    Force, "force", "[f; n]",
    linear = "Linear part `f`, N.",
    angular = "Angular part `n` (moment about the frame origin), N·m.";
);

mod explog;
mod force;
mod inertia;
mod motion;
mod se3;

pub use explog::{exp3, exp6, jlog3, jlog6, log3, log6};
pub use inertia::{Inertia, InertiaAtOrigin};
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

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix6;
    use proptest::prelude::*;

    fn vec3(b: f64) -> impl Strategy<Value = Vector3<f64>> {
        proptest::array::uniform3(-b..b).prop_map(Vector3::from)
    }

    fn motion() -> impl Strategy<Value = Motion> {
        (vec3(3.0), vec3(3.0)).prop_map(|(l, a)| Motion::new(l, a))
    }

    fn force() -> impl Strategy<Value = Force> {
        (vec3(3.0), vec3(3.0)).prop_map(|(l, a)| Force::new(l, a))
    }

    /// Rotation angles up to π (exclusive) so that `log3` is unique.
    fn placement() -> impl Strategy<Value = Se3> {
        (vec3(1.8), vec3(2.0)).prop_map(|(w, t)| Se3::new(exp3(&w), t))
    }

    fn inertia() -> impl Strategy<Value = Inertia> {
        (
            0.1..5.0f64,
            vec3(0.5),
            vec3(1.0),
            proptest::array::uniform3(0.01..0.2f64),
        )
            .prop_map(|(m, c, w, d)| {
                let r = exp3(&w);
                let diag = Matrix3::from_diagonal(&Vector3::from(d));
                Inertia::new(m, c, r * diag * r.transpose())
            })
    }

    /// The 6×6 matrix of `act_motion` (`X`) for checking the actions against Featherstone's.
    fn motion_matrix(m: &Se3) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&m.rotation);
        x.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(skew(&m.translation) * m.rotation));
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&m.rotation);
        x
    }

    proptest! {
        #[test]
        fn actions_invert_and_compose(a in placement(), b in placement(), m in motion(), f in force()) {
            let tol = 1e-12;
            prop_assert!((a.act_inv_motion(&a.act_motion(&m)).to_vector() - m.to_vector()).amax() < tol);
            prop_assert!((a.act_inv_force(&a.act_force(&f)).to_vector() - f.to_vector()).amax() < tol);
            let ab = a * b;
            prop_assert!((ab.act_motion(&m).to_vector() - a.act_motion(&b.act_motion(&m)).to_vector()).amax() < tol);
            prop_assert!((a.inverse().act_motion(&m).to_vector() - a.act_inv_motion(&m).to_vector()).amax() < tol);
            // Power is frame invariant.
            prop_assert!((a.act_motion(&m).dot(&a.act_force(&f)) - m.dot(&f)).abs() < 1e-11);
            // act_motion is Featherstone's X; act_force is X⁻ᵀ.
            let x = motion_matrix(&a);
            prop_assert!((a.act_motion(&m).to_vector() - x * m.to_vector()).amax() < tol);
            let xf = x.try_inverse().unwrap().transpose();
            prop_assert!((a.act_force(&f).to_vector() - xf * f.to_vector()).amax() < 1e-11);
        }

        #[test]
        fn cross_products_are_derivations(m in motion(), n in motion(), f in force()) {
            // (m × n)·f = −n·(m ×* f), m × m = 0, and the matrix forms agree.
            prop_assert!((m.cross(&n).dot(&f) + n.dot(&m.cross_force(&f))).abs() < 1e-11);
            prop_assert!(m.cross(&m).to_vector().amax() < 1e-15);
            prop_assert!((m.cross(&n).to_vector() + n.cross(&m).to_vector()).amax() < 1e-13);
        }

        #[test]
        fn inertia_forms_agree(y in inertia(), a in placement(), m in motion()) {
            let tol = 1e-11;
            let o = y.to_origin();
            prop_assert!((y.apply(&m).to_vector() - o.apply(&m).to_vector()).amax() < tol);
            prop_assert!((y.to_matrix() * m.to_vector() - y.apply(&m).to_vector()).amax() < tol);
            prop_assert!((y.to_matrix() - y.to_matrix().transpose()).amax() < 1e-15);
            let back = o.to_com().unwrap();
            prop_assert!((back.com - y.com).amax() < tol && (back.rotational - y.rotational).amax() < tol);
            // Moving the inertia moves its momentum: (aY)(a m) = a (Y m).
            let moved = a.act_inertia(&y);
            let lhs = moved.apply(&a.act_motion(&m));
            prop_assert!((lhs.to_vector() - a.act_force(&y.apply(&m)).to_vector()).amax() < 1e-10);
            let back = a.act_inv_inertia(&moved);
            prop_assert!((back.rotational - y.rotational).amax() < tol && (back.com - y.com).amax() < tol);
            // Origin forms add: the momentum of two bodies is the sum of their momenta.
            let z = a.act_inertia(&y).to_origin();
            let sum = o + z;
            prop_assert!(((sum.apply(&m) - o.apply(&m) - z.apply(&m)).to_vector()).amax() < 1e-12);
            prop_assert!(InertiaAtOrigin::ZERO.to_com().is_none());
        }

        #[test]
        fn exp_and_log_invert(w in vec3(3.1), t in vec3(2.0)) {
            let w = if w.norm() >= core::f64::consts::PI { w * (3.1 / w.norm()) } else { w };
            let r = exp3(&w);
            prop_assert!((r.transpose() * r - Matrix3::identity()).amax() < 1e-14);
            prop_assert!((log3(&r) - w).amax() < 1e-9);
            let nu = Motion::new(t, w);
            let m = exp6(&nu);
            prop_assert!((m.rotation - r).amax() < 1e-14);
            prop_assert!((log6(&m).to_vector() - nu.to_vector()).amax() < 1e-9);
        }
    }

    proptest! {
        /// Jlog3 and Jlog6 are the derivatives of log3(R exp3(δ)) and log6(M exp6(δ)).
        #[test]
        fn jlog_matches_finite_differences(w in vec3(2.5), t in vec3(2.0), tiny in 0usize..3) {
            // Angles up to 2.5 rad (the logarithm and its Jacobian are singular at π, where a
            // central difference straddles the branch cut), and tiny and zero rotations.
            let w = if w.norm() > 2.5 { w * (2.5 / w.norm()) } else { w };
            let w = w * [1.0, 1e-4, 0.0][tiny];
            let m = exp6(&Motion::new(t, w));
            let j3 = jlog3(&m.rotation);
            let j6 = jlog6(&m);
            let h = 1e-6;
            for k in 0..6 {
                let mut d = nalgebra::Vector6::zeros();
                d[k] = h;
                let plus = log6(&(m * exp6(&Motion::from_vector(&d))));
                let minus = log6(&(m * exp6(&Motion::from_vector(&-d))));
                let fd = (plus.to_vector() - minus.to_vector()) / (2.0 * h);
                prop_assert!((j6.column(k) - fd).amax() < 1e-7, "column {k}");
                if k >= 3 {
                    let e = Vector3::from_fn(|i, _| if i == k - 3 { h } else { 0.0 });
                    let p3 = log3(&(m.rotation * exp3(&e)));
                    let m3 = log3(&(m.rotation * exp3(&-e)));
                    prop_assert!((j3.column(k - 3) - (p3 - m3) / (2.0 * h)).amax() < 1e-7);
                }
            }
        }
    }

    #[test]
    fn exp_log_edge_cases() {
        // Identity, tiny angles (series branch) and angles at and near π.
        assert_eq!(log3(&Matrix3::identity()), Vector3::zeros());
        for w in [
            Vector3::new(1e-9, -2e-9, 3e-9),
            Vector3::new(5e-5, 0.0, -5e-5),
            Vector3::new(0.0, 0.0, core::f64::consts::PI),
            Vector3::new(1.0, 2.0, -2.0) * (core::f64::consts::PI / 3.0),
            Vector3::new(-1.0, 2.0, 2.0).normalize() * (core::f64::consts::PI - 1e-6),
            Vector3::new(0.3, -0.2, 0.9).normalize() * (core::f64::consts::PI - 5e-4),
        ] {
            let r = exp3(&w);
            let back = log3(&r);
            assert!((exp3(&back) - r).amax() < 1e-12, "{w}");
            if w.norm() < core::f64::consts::PI - 1e-7 {
                assert!((back - w).amax() < 1e-8, "{w} → {back}");
            }
            let m = exp6(&Motion::new(Vector3::new(0.5, -1.0, 2.0), w));
            let l = log6(&m);
            let again = exp6(&l);
            assert!((again.rotation - m.rotation).amax() < 1e-12);
            assert!((again.translation - m.translation).amax() < 1e-9, "{w}");
        }
        // exp6 of a pure translation.
        let m = exp6(&Motion::new(Vector3::new(1.0, 2.0, 3.0), Vector3::zeros()));
        assert_eq!(m.translation, Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(m.rotation, Matrix3::identity());
    }
}
