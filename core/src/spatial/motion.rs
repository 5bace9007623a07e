//! Spatial motion vectors (twists, accelerations, motion subspaces).

use core::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use nalgebra::{Vector3, Vector6};

use super::Force;

/// A spatial motion vector `(v, ω)`: linear part first, then angular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Linear part `v` (velocity of the point at the frame origin), m/s.
    pub linear: Vector3<f64>,
    /// Angular part `ω`, rad/s.
    pub angular: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Motion = Motion {
        linear: Vector3::new(0.0, 0.0, 0.0),
        angular: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A motion from its linear and angular parts.
    #[inline(always)]
    pub const fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Motion { linear, angular }
    }

    /// The 6-vector `[v; ω]`.
    #[inline(always)]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }

    /// The motion of a 6-vector `[v; ω]`.
    #[inline(always)]
    pub fn from_vector(x: &Vector6<f64>) -> Self {
        Motion {
            linear: Vector3::new(x[0], x[1], x[2]),
            angular: Vector3::new(x[3], x[4], x[5]),
        }
    }

    /// Motion cross product `self × m` = `(ω × v_m + v × ω_m, ω × ω_m)` (Featherstone's `crm`).
    #[inline(always)]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }

    /// Dual cross product `self ×* f` = `(ω × f, ω × n + v × f)` (Featherstone's `crf`).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        }
    }

    /// The power pairing `⟨self, f⟩ = v·f + ω·n`.
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }
}

impl Add for Motion {
    type Output = Motion;
    #[inline(always)]
    fn add(self, o: Motion) -> Motion {
        Motion::new(self.linear + o.linear, self.angular + o.angular)
    }
}

impl Sub for Motion {
    type Output = Motion;
    #[inline(always)]
    fn sub(self, o: Motion) -> Motion {
        Motion::new(self.linear - o.linear, self.angular - o.angular)
    }
}

impl AddAssign for Motion {
    #[inline(always)]
    fn add_assign(&mut self, o: Motion) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}

impl SubAssign for Motion {
    #[inline(always)]
    fn sub_assign(&mut self, o: Motion) {
        self.linear -= o.linear;
        self.angular -= o.angular;
    }
}

impl Neg for Motion {
    type Output = Motion;
    #[inline(always)]
    fn neg(self) -> Motion {
        Motion::new(-self.linear, -self.angular)
    }
}

impl Mul<f64> for Motion {
    type Output = Motion;
    #[inline(always)]
    fn mul(self, s: f64) -> Motion {
        Motion::new(self.linear * s, self.angular * s)
    }
}
