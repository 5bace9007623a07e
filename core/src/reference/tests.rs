//! Properties of the timed references: the waypoints are met at rest, the motion is continuous
//! and stays between neighbouring waypoints, the ends are held, and bad waypoints are refused.

use nalgebra::{SVector, Vector3};
use proptest::prelude::*;
use std::vec::Vec;

use super::*;
use crate::spatial::{Se3, exp3, log3};

const N: usize = 3;

/// Up to six waypoints with strictly increasing times (gaps of 0.05 to 2 s) and values in ±3.
fn waypoints() -> impl Strategy<Value = Vec<(f64, SVector<f64, N>)>> {
    let point = (0.05..2.0_f64, prop::array::uniform3(-3.0..3.0_f64));
    (-1.0..1.0_f64, prop::collection::vec(point, 1..6)).prop_map(|(t0, gaps)| {
        let mut t = t0;
        gaps.into_iter()
            .map(|(gap, q)| {
                t += gap;
                (t, SVector::from(q))
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: prop::test_runner::RngSeed::Fixed(18), ..ProptestConfig::default() })]

    /// Every waypoint is reached exactly, at rest, at its time.
    #[test]
    fn waypoints_are_met_at_rest(points in waypoints()) {
        let path = JointWaypoints::new(&points).unwrap();
        for (t, q) in &points {
            let s = path.sample(*t);
            prop_assert_eq!(s.q, *q);
            prop_assert_eq!(s.v, SVector::<f64, N>::zeros());
        }
    }

    /// Across every waypoint position and velocity are continuous (a step of 1e-9 s moves
    /// them by at most what the largest speed and acceleration allow), and the first and last
    /// waypoints are held before and after.
    #[test]
    fn motion_is_continuous_and_the_ends_are_held(points in waypoints()) {
        let path = JointWaypoints::new(&points).unwrap();
        let h = 1e-9;
        for (t, _) in &points {
            let (before, after) = (path.sample(t - h), path.sample(t + h));
            prop_assert!((after.q - before.q).amax() < 1e-6);
            prop_assert!((after.v - before.v).amax() < 1e-5);
        }
        let (first, last) = (points[0], points[points.len() - 1]);
        prop_assert_eq!(path.sample(first.0 - 5.0), JointSample::at_rest(first.1));
        prop_assert_eq!(path.sample(last.0 + 5.0), JointSample::at_rest(last.1));
        prop_assert_eq!(path.sample(f64::NAN), JointSample::at_rest(first.1));
    }

    /// Between two waypoints each joint moves monotonically, so it stays between their
    /// values, and its velocity is the derivative of its position.
    #[test]
    fn segments_stay_between_their_waypoints(points in waypoints(), frac in 0.01..0.99_f64) {
        let path = JointWaypoints::new(&points).unwrap();
        for pair in points.windows(2) {
            let ((ta, qa), (tb, qb)) = (pair[0], pair[1]);
            let t = ta + frac * (tb - ta);
            let s = path.sample(t);
            for j in 0..N {
                let (lo, hi) = (qa[j].min(qb[j]), qa[j].max(qb[j]));
                prop_assert!(s.q[j] >= lo - 1e-12 && s.q[j] <= hi + 1e-12);
            }
            let h = 1e-6;
            let fd = (path.sample(t + h).q - path.sample(t - h).q) / (2.0 * h);
            prop_assert!((fd - s.v).amax() < 1e-5 * (1.0 + s.v.amax()));
        }
    }

    /// A pose path meets its waypoints at rest and its twist is the derivative of its
    /// placement (position, and the rotation's world-axes rate).
    #[test]
    fn pose_twist_is_the_derivative_of_the_placement(
        wa in prop::array::uniform3(-1.5..1.5_f64),
        wb in prop::array::uniform3(-1.5..1.5_f64),
        pb in prop::array::uniform3(-1.0..1.0_f64),
        frac in 0.05..0.95_f64,
    ) {
        let a = Se3::new(exp3(&Vector3::from(wa)), Vector3::zeros());
        let b = Se3::new(exp3(&Vector3::from(wb)), Vector3::from(pb));
        let points = [(0.0, a), (1.5, b)];
        let path = PoseWaypoints::new(&points).unwrap();
        for (t, m) in points {
            let r = path.sample(t);
            prop_assert!((r.placement.rotation - m.rotation).amax() < 1e-12);
            prop_assert!((r.placement.translation - m.translation).amax() < 1e-12);
            prop_assert_eq!(r.twist.linear, Vector3::zeros());
            prop_assert_eq!(r.twist.angular, Vector3::zeros());
        }
        let (t, h) = (1.5 * frac, 1e-6);
        let (r, plus, minus) = (path.sample(t), path.sample(t + h), path.sample(t - h));
        let dp = (plus.placement.translation - minus.placement.translation) / (2.0 * h);
        let w = log3(&(plus.placement.rotation * minus.placement.rotation.transpose())) / (2.0 * h);
        prop_assert!((dp - r.twist.linear).amax() < 1e-6);
        prop_assert!((w - r.twist.angular).amax() < 1e-6);
        let dv = (plus.twist.angular - minus.twist.angular) / (2.0 * h);
        prop_assert!((dv - r.acceleration.angular).amax() < 1e-5);
    }
}

#[test]
fn bad_waypoints_are_refused_with_their_index() {
    let q = |x: f64| SVector::<f64, 2>::from([x, 0.0]);
    let none: [(f64, SVector<f64, 2>); 0] = [];
    assert_eq!(JointWaypoints::new(&none), Err(ReferenceError::Empty));
    let same = [(0.0, q(0.0)), (1.0, q(1.0)), (1.0, q(2.0))];
    assert_eq!(
        JointWaypoints::new(&same),
        Err(ReferenceError::NonIncreasing { index: 2 })
    );
    let back = [(1.0, q(0.0)), (0.5, q(1.0))];
    assert_eq!(
        JointWaypoints::new(&back),
        Err(ReferenceError::NonIncreasing { index: 1 })
    );
    let nan_time = [(0.0, q(0.0)), (f64::NAN, q(1.0))];
    assert_eq!(
        JointWaypoints::new(&nan_time),
        Err(ReferenceError::NonFinite { index: 1 })
    );
    let nan_value = [(0.0, q(f64::NAN))];
    assert_eq!(
        JointWaypoints::new(&nan_value),
        Err(ReferenceError::NonFinite { index: 0 })
    );
    let mut bad = Se3::IDENTITY;
    bad.translation.x = f64::INFINITY;
    let poses = [(0.0, Se3::IDENTITY), (1.0, bad)];
    assert_eq!(
        PoseWaypoints::new(&poses),
        Err(ReferenceError::NonFinite { index: 1 })
    );
    assert_eq!(
        std::format!("{}", ReferenceError::NonIncreasing { index: 2 }),
        "waypoint 2: its time is not after the previous one's"
    );
}

/// A single waypoint is held at every time.
#[test]
fn one_waypoint_is_held() {
    let points = [(2.0, SVector::<f64, 1>::from([0.7]))];
    let path = JointWaypoints::new(&points).unwrap();
    for t in [-1.0, 2.0, 9.0] {
        assert_eq!(path.sample(t), JointSample::at_rest(points[0].1));
    }
}

/// A joint path as the controller's reference: the path's joint state, and an end effector
/// that moves as finite differences of its placement say; a frame the model lacks is refused.
#[test]
fn a_joint_path_reference_gives_the_path_and_its_end_effector_motion() {
    use crate::controller::Reference;
    use crate::robots::MOBILE_PANDA as M;
    let q0 = SVector::<f64, 10>::from_fn(|i, _| 0.1 * i as f64);
    let q1 = SVector::<f64, 10>::from_fn(|i, _| 0.3 - 0.05 * i as f64);
    let points = [(0.0, q0), (2.0, q1)];
    let ee = M.frame_index("ee").unwrap();
    assert!(JointPathReference::new(&M, 999, JointWaypoints::new(&points).unwrap()).is_err());
    let r = JointPathReference::new(&M, ee, JointWaypoints::new(&points).unwrap()).unwrap();
    let (t, h) = (0.7, 1e-6);
    let node = r.at(t);
    assert_eq!(node.q, r.path().sample(t).q);
    assert!(node.is_finite());
    let fd =
        (r.at(t + h).ee.placement.translation - r.at(t - h).ee.placement.translation) / (2.0 * h);
    assert!((fd - node.ee.twist.linear).amax() < 1e-6);
}

#[test]
fn tracking_metrics_are_rms_over_the_arm_positions_or_the_base_velocities() {
    let desired = JointSample::<5> {
        q: SVector::from([9.0, 9.0, 9.0, 1.0, 2.0]),
        v: SVector::from([1.0, 0.0, 0.0, 9.0, 9.0]),
        a: SVector::zeros(),
    };
    let q = SVector::from([0.0, 0.0, 0.0, 0.0, 0.0]);
    let v = SVector::from([0.0, 0.0, 0.0, 0.0, 0.0]);
    let arm = TrackingMetric::ArmPosition.error(&desired, &q, &v);
    assert!((arm - (5.0_f64 / 2.0).sqrt()).abs() < 1e-15);
    let base = TrackingMetric::BaseVelocity.error(&desired, &q, &v);
    assert!((base - (1.0_f64 / 3.0).sqrt()).abs() < 1e-15);
    assert_eq!("base_velocity".parse(), Ok(TrackingMetric::BaseVelocity));
    assert!("speed".parse::<TrackingMetric>().is_err());
}
