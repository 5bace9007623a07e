//! Spatial motion vectors (twists, accelerations, motion subspaces).

use super::{Force, Motion};

impl Motion {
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
