//! One simulated second of the plant at 1 kHz (150 holds of 1/150 s), robot holding a door.

use criterion::{Criterion, criterion_group, criterion_main};
use gmlmpc_core::robots::MOBILE_IIWA14;
use gmlmpc_sim::plant::{Environment, Plant, RobotState};
use nalgebra::SVector;
use std::hint::black_box;

fn plant_second(c: &mut Criterion) {
    let x0 = RobotState {
        q: SVector::from([0.0, 0.0, 0.0, 0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0]),
        v: SVector::zeros(),
    };
    let env = Environment::Door {
        mass: 5.0,
        damping: 2.5,
        stiffness: 12.0,
        mu: 0.0,
    };
    let start = Plant::new(&MOBILE_IIWA14, env, &x0).expect("valid plant");
    c.bench_function("plant_one_second_1khz_door", |b| {
        b.iter(|| {
            let mut plant = start.clone();
            let tau = plant.gravity_torque().expect("finite state");
            for _ in 0..150 {
                plant.hold(black_box(&tau)).expect("stable");
            }
            black_box(plant.door_angle())
        })
    });
}

criterion_group!(benches, plant_second);
criterion_main!(benches);
