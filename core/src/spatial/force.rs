//! Spatial force vectors (wrenches, momenta).

use super::{Force, Motion};

impl Force {
    /// The power pairing `⟨m, self⟩`.
    #[inline(always)]
    pub fn dot(&self, m: &Motion) -> f64 {
        m.dot(self)
    }
}
