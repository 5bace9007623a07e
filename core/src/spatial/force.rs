//! Spatial force vectors (wrenches, momenta).

use core::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use nalgebra::{Vector3, Vector6};

use super::Motion;

/// A spatial force vector `(f, n)`: linear part (force) first, then angular (moment about the
/// frame origin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force {
    /// Linear part `f`, N.
    pub linear: Vector3<f64>,
    /// Angular part `n` (moment about the frame origin), N·m.
    pub angular: Vector3<f64>,
}

impl Force {
    /// The zero force.
    pub const ZERO: Force = Force {
        linear: Vector3::new(0.0, 0.0, 0.0),
        angular: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A force from its linear and angular parts.
    #[inline(always)]
    pub const fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Force { linear, angular }
    }

    /// The 6-vector `[f; n]`.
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

    /// The force of a 6-vector `[f; n]`.
    #[inline(always)]
    pub fn from_vector(x: &Vector6<f64>) -> Self {
        Force {
            linear: Vector3::new(x[0], x[1], x[2]),
            angular: Vector3::new(x[3], x[4], x[5]),
        }
    }

    /// The power pairing `⟨m, self⟩`.
    #[inline(always)]
    pub fn dot(&self, m: &Motion) -> f64 {
        m.dot(self)
    }
}

impl Add for Force {
    type Output = Force;
    #[inline(always)]
    fn add(self, o: Force) -> Force {
        Force::new(self.linear + o.linear, self.angular + o.angular)
    }
}

impl Sub for Force {
    type Output = Force;
    #[inline(always)]
    fn sub(self, o: Force) -> Force {
        Force::new(self.linear - o.linear, self.angular - o.angular)
    }
}

impl AddAssign for Force {
    #[inline(always)]
    fn add_assign(&mut self, o: Force) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}

impl SubAssign for Force {
    #[inline(always)]
    fn sub_assign(&mut self, o: Force) {
        self.linear -= o.linear;
        self.angular -= o.angular;
    }
}

impl Neg for Force {
    type Output = Force;
    #[inline(always)]
    fn neg(self) -> Force {
        Force::new(-self.linear, -self.angular)
    }
}

impl Mul<f64> for Force {
    type Output = Force;
    #[inline(always)]
    fn mul(self, s: f64) -> Force {
        Force::new(self.linear * s, self.angular * s)
    }
}
