//! Tests of the tasks: initial states on the reference, consistent end-effector references,
//! the door's arc, refused setups.

use super::*;
use gmlmpc_core::algorithms::{forward_kinematics, frame_placement};
use gmlmpc_core::multibody::Data;
use gmlmpc_core::robots::MOBILE_IIWA14;

fn door() -> Environment {
    Environment::Door {
        mass: 5.0,
        damping: 2.5,
        stiffness: 12.0,
        mu: 0.0,
    }
}

fn all_tasks() -> Vec<Task> {
    [
        (TaskKind::Carry, Environment::Payload { mass: 12.0 }),
        (
            TaskKind::Push,
            Environment::Cube {
                mass: 12.0,
                mu: 0.5,
            },
        ),
        (TaskKind::Door, door()),
    ]
    .into_iter()
    .map(|(k, e)| Task::new(k, e, Timing::FAST).unwrap())
    .collect()
}

#[test]
fn every_task_starts_at_rest_on_its_reference() {
    for task in all_tasks() {
        let plant = task.plant().unwrap();
        assert_eq!(task.error(&plant).unwrap(), 0.0, "{}", task.kind());
        let r = task.reference().sample(0.0).unwrap();
        assert_eq!(r.joints.q, task.initial_state().q);
        assert!(r.joints.v.amax() < 1e-12, "{}", task.kind());
        let mut data = Box::new(Data::<NV>::new());
        forward_kinematics(&MOBILE_IIWA14, &mut data, &task.initial_state().q);
        let ee = MOBILE_IIWA14.frame_index("ee").unwrap();
        let p = frame_placement(&MOBILE_IIWA14, &data, ee).unwrap();
        assert!((p.translation - r.ee.placement.translation).amax() < 1e-12);
    }
}

/// The end-effector reference's twist and acceleration are the time derivatives of its
/// placement and twist (central differences), for every task.
#[test]
fn end_effector_reference_is_differentially_consistent() {
    for task in all_tasks() {
        let r = task.reference();
        let h = 1e-4;
        for k in 1..12 {
            let t = task.duration() * k as f64 / 12.0;
            let (m, c, p) = (
                r.sample(t - h).unwrap(),
                r.sample(t).unwrap(),
                r.sample(t + h).unwrap(),
            );
            let dp = (p.ee.placement.translation - m.ee.placement.translation) / (2.0 * h);
            assert!(
                (dp - c.ee.twist.linear).amax() < 2e-3,
                "{} t = {t}: {dp} vs {}",
                task.kind(),
                c.ee.twist.linear
            );
            let dv = (p.ee.twist.linear - m.ee.twist.linear) / (2.0 * h);
            assert!(
                (dv - c.ee.acceleration.linear).amax() < 2e-2,
                "{} t = {t}: {dv} vs {}",
                task.kind(),
                c.ee.acceleration.linear
            );
        }
    }
}

/// The door's whole-body reference keeps the handle on the leaf's arc (within 1 mm) at the
/// reference angle, and ends at the goal.
#[test]
fn door_reference_follows_the_handle_arc() {
    let task = Task::new(TaskKind::Door, door(), Timing::FAST).unwrap();
    let g = task.plant_config().door;
    let r0 = task
        .reference()
        .sample(0.0)
        .unwrap()
        .ee
        .placement
        .translation;
    let leaf = |th: f64| {
        Vector3::new(
            (g.closed_direction + th).cos(),
            (g.closed_direction + th).sin(),
            0.0,
        )
    };
    let hinge = r0 - leaf(g.initial_angle) * g.handle_radius;
    for k in 0..=30 {
        let t = task.duration() * k as f64 / 30.0;
        let (s, _, _) = task.timing().profile().sample(t);
        let want = hinge + leaf(g.initial_angle + DOOR_GOAL * s) * g.handle_radius;
        let got = task.reference().sample(t).unwrap().ee.placement.translation;
        assert!((want - got).amax() < 1e-3, "t = {t}: {want} vs {got}");
    }
    // A plant held exactly on the reference would read no error; the closed door reads the
    // whole goal angle at the end.
    let mut plant = task.plant().unwrap();
    let tau = plant.gravity_torque().unwrap();
    plant.step(&tau, task.duration()).unwrap();
    let e = task.error(&plant).unwrap();
    assert!((e - (DOOR_GOAL - plant.door_angle().unwrap()).abs()).abs() < 1e-12);
}

#[test]
fn push_moves_the_base_by_its_distance_and_carry_the_arm_only() {
    let [carry, push, _] = <[Task; 3]>::try_from(all_tasks()).unwrap();
    let end = push.reference().sample(push.duration()).unwrap().joints.q;
    assert!((end[0] - PUSH_DISTANCE).abs() < 1e-12);
    assert_eq!(end.rows(1, NV - 1), push.initial_state().q.rows(1, NV - 1));
    let end = carry.reference().sample(carry.duration()).unwrap().joints.q;
    assert_eq!(end.rows(0, BASE_JOINTS), SVector::<f64, 3>::zeros());
    assert_eq!(end.as_slice()[BASE_JOINTS..], CARRY_B);
}

#[test]
fn wrong_environments_and_timings_are_refused() {
    assert_eq!(
        Task::new(TaskKind::Push, door(), Timing::FAST).err(),
        Some(TaskError::WrongEnvironment { task: "push" })
    );
    assert!(matches!(
        Task::new(
            TaskKind::Carry,
            Environment::Payload { mass: -1.0 },
            Timing::FAST
        ),
        Err(TaskError::Plant(_))
    ));
    let bad = Timing {
        motion: 0.0,
        ..Timing::FAST
    };
    assert!(Task::new(TaskKind::Carry, Environment::None, bad).is_err());
    assert!(Timing::FAST.with_duration(1.0).is_err());
    assert_eq!(Timing::FAST.with_duration(5.0).unwrap().duration(), 5.0);
    assert_eq!("door".parse::<TaskKind>(), Ok(TaskKind::Door));
    assert!("fly".parse::<TaskKind>().is_err());
}
