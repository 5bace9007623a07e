//! The minimum-jerk profile (Flash & Hogan 1985): the normalised progress
//! `s(τ) = 10 τ³ − 15 τ⁴ + 6 τ⁵`, `τ = (t − t₀) / T` clamped to `[0, 1]`, which starts and ends
//! at rest with zero acceleration and minimises `∫ (d³s/dt³)² dt`.

/// A minimum-jerk progress from 0 at `start` to 1 at `start + duration`, held before and after.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinJerk {
    /// Start time t₀ (s).
    pub start: f64,
    /// Duration T (s), > 0.
    pub duration: f64,
}

impl MinJerk {
    /// `(s, ṡ, s̈)` at time `t` (s, 1/s, 1/s²); `(0, 0, 0)` at a NaN `t`.
    ///
    /// ```
    /// use gmlmpc_core::reference::MinJerk;
    /// let p = MinJerk { start: 1.0, duration: 2.0 };
    /// assert_eq!(p.sample(0.0), (0.0, 0.0, 0.0));
    /// let (s, ds, _) = p.sample(2.0); // half way: s = 1/2 at the peak speed 15/8 / T
    /// assert!((s - 0.5).abs() < 1e-15 && (ds - 15.0 / 16.0).abs() < 1e-15);
    /// assert_eq!(p.sample(9.0), (1.0, 0.0, 0.0));
    /// ```
    pub fn sample(&self, t: f64) -> (f64, f64, f64) {
        let tau = (t - self.start) / self.duration;
        if tau.is_nan() || tau <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if tau >= 1.0 {
            return (1.0, 0.0, 0.0);
        }
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
        let ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2) / self.duration;
        let dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / (self.duration * self.duration);
        (s, ds, dds)
    }

    /// When the motion ends (s).
    pub fn end(&self) -> f64 {
        self.start + self.duration
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The derivatives are those of `s` (central differences) and the ends are at rest.
    #[test]
    fn derivatives_match_finite_differences() {
        let p = MinJerk {
            start: 0.3,
            duration: 1.7,
        };
        let h = 1e-6;
        for k in 1..40 {
            let t = 0.3 + 1.7 * k as f64 / 40.0;
            let (_, ds, dds) = p.sample(t);
            let fd1 = (p.sample(t + h).0 - p.sample(t - h).0) / (2.0 * h);
            let fd2 = (p.sample(t + h).1 - p.sample(t - h).1) / (2.0 * h);
            assert!((ds - fd1).abs() < 1e-7, "{t}");
            assert!((dds - fd2).abs() < 1e-6, "{t}");
        }
        let (s, ds, dds) = p.sample(p.end() - 1e-9);
        assert!((1.0 - s).abs() < 1e-12 && ds.abs() < 1e-9 && dds.abs() < 1e-6);
    }
}
