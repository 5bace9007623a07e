//! The end-effector pose and the joint torques of both robots at one configuration.
//!
//! ```text
//! cargo run --release -p gmlmpc-core --example pose_and_torques
//! ```
//!
//! For each baked robot: forward kinematics and the world placement of frame `ee`, the
//! generalized gravity g(q) (the torques that hold the robot still), and RNEA
//! τ = M(q)·a + C(q, v)·v + g(q) for a velocity and acceleration.

use gmlmpc_core::algorithms::{forward_kinematics, frame_placement, generalized_gravity, rnea};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::robots::{MOBILE_IIWA14, MOBILE_PANDA};
use nalgebra::SVector;

const NV: usize = 10;

fn show(model: &Model<NV>, data: &mut Data<NV>) {
    // Base at (0.5, -0.2) m turned by 0.3 rad; arm with elbow and wrist bent.
    let q = SVector::<f64, NV>::from_column_slice(&[
        0.5, -0.2, 0.3, 0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0,
    ]);
    let v = SVector::<f64, NV>::repeat(0.2);
    let a = SVector::<f64, NV>::repeat(0.5);
    let Some(ee) = model.frame_index("ee") else {
        eprintln!("{}: no frame `ee`", model.name);
        return;
    };
    forward_kinematics(model, data, &q);
    let Ok(pose) = frame_placement(model, data, ee) else {
        eprintln!("{}: frame `ee` has no placement", model.name);
        return;
    };
    println!("{} at q = {:?}", model.name, q.as_slice());
    let t = pose.translation;
    println!(
        "  ee position (m):   [{:9.5}, {:9.5}, {:9.5}]",
        t[0], t[1], t[2]
    );
    for r in 0..3 {
        let label = if r == 0 { "  ee rotation:" } else { "" };
        let row = pose.rotation.row(r);
        println!(
            "{label:<19}[{:9.5}, {:9.5}, {:9.5}]",
            row[0], row[1], row[2]
        );
    }
    let g = *generalized_gravity(model, data, &q);
    let tau = *rnea(model, data, &q, &v, &a);
    println!(
        "  {:<14} {:>12} {:>16}",
        "joint", "gravity", "rnea(v=0.2,a=0.5)"
    );
    for (i, joint) in model.joints.iter().enumerate() {
        println!("  {:<14} {:>12.4} {:>16.4}", joint.name, g[i], tau[i]);
    }
}

fn main() {
    let mut data = Box::new(Data::<NV>::new());
    show(&MOBILE_IIWA14, &mut data);
    println!();
    show(&MOBILE_PANDA, &mut data);
}
