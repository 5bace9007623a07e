//! Joint-space reference trajectories: a minimum-jerk move between two configurations, or a
//! table sampled at a fixed step (what the inverse kinematics of a Cartesian path gives).

use gmlmpc_core::reference::{JointSample, MinJerk};
use nalgebra::SVector;

/// A joint trajectory, held at its last sample after its end.
#[derive(Clone, Debug, PartialEq)]
pub enum JointTrajectory<const NV: usize> {
    /// `q_d(t) = from + (to − from) s(t)` with the minimum-jerk progress `s`.
    MinJerk {
        /// Start configuration.
        from: SVector<f64, NV>,
        /// End configuration.
        to: SVector<f64, NV>,
        /// Timing.
        profile: MinJerk,
    },
    /// Samples every `step` seconds from t = 0, linearly interpolated.
    Sampled {
        /// Sampling step (s), > 0.
        step: f64,
        /// The samples (at least one).
        samples: Vec<JointSample<NV>>,
    },
}

impl<const NV: usize> JointTrajectory<NV> {
    /// The desired joint state at `t` (s); before 0 the first sample.
    pub fn sample(&self, t: f64) -> JointSample<NV> {
        match self {
            JointTrajectory::MinJerk { from, to, profile } => {
                JointSample::between(from, to, profile.sample(t))
            }
            JointTrajectory::Sampled { step, samples } => {
                let last = samples.len().saturating_sub(1);
                let x = (t / step).max(0.0);
                let i = (x.floor() as usize).min(last);
                let (a, b) = match (samples.get(i), samples.get(i + 1)) {
                    (Some(a), Some(b)) => (a, b),
                    (Some(a), None) => return *a,
                    _ => return JointSample::at_rest(SVector::zeros()),
                };
                let w = x - i as f64;
                JointSample {
                    q: a.q.lerp(&b.q, w),
                    v: a.v.lerp(&b.v, w),
                    a: a.a.lerp(&b.a, w),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_interpolates_and_holds_its_ends() {
        let s = |x: f64| JointSample::<2> {
            q: SVector::from([x, -x]),
            v: SVector::from([1.0, -1.0]),
            a: SVector::zeros(),
        };
        let tr = JointTrajectory::Sampled {
            step: 0.5,
            samples: vec![s(0.0), s(0.5), s(1.0)],
        };
        assert_eq!(tr.sample(-1.0), s(0.0));
        assert!((tr.sample(0.7).q - SVector::from([0.7, -0.7])).amax() < 1e-15);
        assert_eq!(tr.sample(3.0), s(1.0));
        let mj = JointTrajectory::MinJerk {
            from: SVector::from([1.0, 2.0]),
            to: SVector::from([3.0, 2.0]),
            profile: MinJerk {
                start: 0.0,
                duration: 1.0,
            },
        };
        assert_eq!(mj.sample(0.5).q, SVector::from([2.0, 2.0]));
        assert_eq!(mj.sample(2.0).v, SVector::<f64, 2>::zeros());
    }
}
