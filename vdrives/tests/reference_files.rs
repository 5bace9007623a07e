//! The reference files of `configs/references/` are the mobile Panda's tasks of `gmlmpc-sim`:
//! read with `gmlmpc run`'s reader and followed through `core::reference`, they give the
//! simulation's desired joint state and end-effector motion at every instant. With
//! `GMLMPC_WRITE_REFERENCES=1` the test writes the files first (how they are made).

use std::path::PathBuf;

use gmlmpc_adapter_linux::reference::{load, write};
use gmlmpc_core::controller::Reference;
use gmlmpc_core::reference::{JointPathReference, JointWaypoints};
use gmlmpc_core::robots::MOBILE_PANDA;
use gmlmpc_sim::plant::Environment;
use gmlmpc_sim::tasks::TaskKind;
use gmlmpc_vdrives::{panda_task, panda_task_waypoints};

fn file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/references")
        .join(name)
}

fn check(kind: TaskKind, name: &str) {
    let path = file(name);
    let waypoints = panda_task_waypoints(kind).unwrap();
    if std::env::var_os("GMLMPC_WRITE_REFERENCES").is_some() {
        std::fs::write(&path, write(&waypoints, &MOBILE_PANDA)).unwrap();
    }
    let read = load(&path, &MOBILE_PANDA).unwrap();
    assert_eq!(
        read, waypoints,
        "{name} is not the task's reference: rewrite it"
    );
    let ee = MOBILE_PANDA.frame_index("ee").unwrap();
    let ours =
        JointPathReference::new(&MOBILE_PANDA, ee, JointWaypoints::new(read).unwrap()).unwrap();
    let task = panda_task(kind, Environment::None).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..=400 {
        let t = -0.5 + i as f64 * 0.0125;
        let sim = task.reference().sample(t).unwrap();
        let node = ours.at(t);
        worst = worst
            .max((node.q - sim.joints.q).amax())
            .max((node.v - sim.joints.v).amax())
            .max((node.ee.placement.translation - sim.ee.placement.translation).amax())
            .max((node.ee.twist.to_vector() - sim.ee.twist.to_vector()).amax())
            .max((node.ee.acceleration.to_vector() - sim.ee.acceleration.to_vector()).amax());
    }
    assert!(
        worst < 1e-9,
        "{name}: off the simulation's reference by {worst:e}"
    );
}

#[test]
fn the_carry_reference_file_is_the_simulated_task() {
    check(TaskKind::Carry, "mobile_panda_carry.csv");
}

#[test]
fn the_pull_reference_file_is_the_simulated_task() {
    check(TaskKind::Push, "mobile_panda_pull.csv");
}
