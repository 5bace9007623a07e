//! Spatial force vectors (wrenches, momenta).

use nalgebra::Vector3;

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
    /// The power pairing `⟨m, self⟩`.
    #[inline(always)]
    pub fn dot(&self, m: &Motion) -> f64 {
        m.dot(self)
    }
}

six_vector!(Force, "force", "[f; n]");
