//! The two engines against each other where they model the same physics (free motion, gravity)
//! and MuJoCo's environments against hand-derived cases (a payload's static torque, a cube's
//! breakaway force μ m g, a door's spring torque and period), then one closed loop per
//! controller on MuJoCo.

use gmlmpc_core::algorithms::{crba, forward_kinematics, frame_placement};
use gmlmpc_core::multibody::{Data, JointKind};
use gmlmpc_core::robots::MOBILE_IIWA14;
use nalgebra::{SVector, Vector3};

use super::*;
use crate::closed_loop::ControllerKind;
use crate::experiment::Experiment;
use crate::experiment::runs::{ExperimentSettings, execute, runs};
use crate::plant::{DOOR_THICKNESS, DOOR_WIDTH, Engine, PAYLOAD_EDGE, Plant};
use crate::tasks::{CARRY_A, NV, Task, TaskKind, Timing};
use indicatif::ProgressBar;

/// A configuration inside every joint's range: `lower + (upper − lower) · u`, `u` from a
/// SplitMix-like hash of `(seed, joint)` in [0.1, 0.9].
fn configuration(seed: u64) -> SVector<f64, NV> {
    SVector::from_fn(|i, _| {
        let mut z = seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(i as u64 + 1);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        let u = 0.1 + 0.8 * ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64;
        let l = &MOBILE_IIWA14.joints[i].limits;
        l.lower + (l.upper - l.lower) * u
    })
}

fn at_rest(q: SVector<f64, NV>) -> RobotState<NV> {
    RobotState {
        q,
        v: SVector::zeros(),
    }
}

fn mujoco(environment: Environment, x0: &RobotState<NV>, config: PlantConfig) -> MujocoPlant<NV> {
    MujocoPlant::with_config(&MOBILE_IIWA14, environment, x0, config).unwrap()
}

/// `max |a − b| / max |b|`.
fn relative(a: &SVector<f64, NV>, b: &SVector<f64, NV>) -> f64 {
    (a - b).amax() / b.amax()
}

#[test]
fn gravity_torque_matches_the_builtin_plant_at_20_configurations() {
    let mut worst = 0.0f64;
    for seed in 0..20 {
        let x0 = at_rest(configuration(seed));
        let mut builtin = Plant::new(&MOBILE_IIWA14, Environment::None, &x0).unwrap();
        let mut mj = mujoco(Environment::None, &x0, PlantConfig::default());
        let (g0, g1) = (
            builtin.gravity_torque().unwrap(),
            mj.gravity_torque().unwrap(),
        );
        worst = worst.max(relative(&g1, &g0));
    }
    eprintln!("gravity torque, worst relative difference over 20 configurations: {worst:.3e}");
    assert!(worst < 1e-9, "{worst:e}");
}

/// 2 s of a recorded torque sequence held at 150 Hz: the built-in plant's gravity torque at
/// each tick plus `M(q₀) a(t)`, `aᵢ = Aᵢ cos(π (1 + i/4) t)` (`A` 0.5 m/s² or rad/s² on the
/// base, 1 rad/s² on the arm: a few tenths of a radian of motion), recorded on the built-in
/// plant of `recorded_on` and replayed open loop on MuJoCo's of `replayed_on` from carry's
/// posture A. The motion
/// stays inside the joint ranges, which MuJoCo enforces and the built-in plant does not.
/// Returns the largest joint displacement and the largest difference per joint.
fn replay_on_both(recorded_on: PlantConfig, replayed_on: PlantConfig) -> (f64, SVector<f64, NV>) {
    let x0 = at_rest(SVector::from_fn(
        |i, _| {
            if i < 3 { 0.0 } else { CARRY_A[i - 3] }
        },
    ));
    let mut builtin =
        Plant::with_config(&MOBILE_IIWA14, Environment::None, &x0, recorded_on).unwrap();
    let inertia = *crba(&MOBILE_IIWA14, &mut Box::new(Data::<NV>::new()), &x0.q);
    let period = 1.0 / 150.0;
    let ticks = 300;
    let mut recorded = Vec::with_capacity(ticks);
    let mut trajectory = Vec::with_capacity(ticks);
    for k in 0..ticks {
        let t = k as f64 * period;
        let a = SVector::<f64, NV>::from_fn(|i, _| {
            let amplitude = if i < 3 { 0.5 } else { 1.0 };
            amplitude * (core::f64::consts::PI * (1.0 + 0.25 * i as f64) * t).cos()
        });
        let push = inertia * a;
        let tau = builtin.gravity_torque().unwrap() + push;
        builtin.step(&tau, period).unwrap();
        recorded.push(tau);
        trajectory.push(builtin.state().q);
    }
    let mut mj = mujoco(Environment::None, &x0, replayed_on);
    let mut worst = SVector::<f64, NV>::zeros();
    for (tau, q) in recorded.iter().zip(&trajectory) {
        PlantEngine::step(&mut mj, tau, period).unwrap();
        worst = worst.zip_map(&(mj.state().q - q), |w, d| w.max(d.abs()));
    }
    let moved = (trajectory[ticks - 1] - x0.q).amax();
    let inside = trajectory.iter().all(|q| {
        (0..NV).all(|i| {
            let l = &MOBILE_IIWA14.joints[i].limits;
            (l.lower..=l.upper).contains(&q[i])
        })
    });
    let last = trajectory[ticks - 1];
    assert!(
        inside,
        "the sequence drives a joint out of its range: {last}"
    );
    (moved, worst)
}

#[test]
fn free_motion_under_a_recorded_torque_sequence_matches_the_builtin_plant() {
    let (moved, worst) = replay_on_both(PlantConfig::default(), PlantConfig::default());
    eprintln!(
        "free motion over 2 s: moved up to {moved:.3}, largest difference per joint {worst:.3e}"
    );
    assert!(moved > 0.1, "the sequence hardly moves the robot");
    assert!(worst.amax() < 1e-3, "{worst}");
}

/// The realistic profile's imperfections of the plant, joint friction and inertial mismatch,
/// are MuJoCo's too: the recorded sequence replayed on both engines with them still agrees
/// (within MuJoCo's soft friction constraint), and differs by far more from its replay on
/// MuJoCo without them.
#[test]
fn the_plant_profiles_friction_and_mismatch_are_mujocos_too() {
    let realistic = crate::closed_loop::PlantProfile::Realistic
        .apply(crate::closed_loop::RunConfig::default(), 3);
    let config = PlantConfig {
        friction: realistic.friction,
        mismatch: realistic.mismatch,
        ..PlantConfig::default()
    };
    let (moved, worst) = replay_on_both(config, config);
    let (_, without) = replay_on_both(config, PlantConfig::default());
    let against_ideal = without.amax();
    eprintln!(
        "with friction and mismatch: moved up to {moved:.3}, largest difference per joint \
         {:.3e}; against the replay without them {:.3e}",
        worst.amax(),
        against_ideal
    );
    assert!(worst.amax() < 5e-3, "{worst}");
    assert!(
        against_ideal > 10.0 * worst.amax(),
        "{against_ideal} vs {}",
        worst.amax()
    );
}

/// The payload's weight at its centre `c` (the `ee` origin plus half an edge along the flange's
/// normal) seen at revolute joint `i` through the lever arm: the holding torque
/// `−aᵢ · ((c − oᵢ) × m g)`, `aᵢ` and `oᵢ` the joint's world axis and origin.
#[test]
fn payload_static_torque_is_its_weight_times_its_lever_arm() {
    let mass = 12.0;
    let q = configuration(7);
    let x0 = at_rest(q);
    let model = &MOBILE_IIWA14;
    let mut bare = mujoco(Environment::None, &x0, PlantConfig::default());
    let mut loaded = mujoco(Environment::Payload { mass }, &x0, PlantConfig::default());
    let extra = loaded.gravity_torque().unwrap() - bare.gravity_torque().unwrap();
    let mut data = Box::new(Data::<NV>::new());
    forward_kinematics(model, &mut data, &q);
    let ee = frame_placement(model, &data, model.frame_index("ee").unwrap()).unwrap();
    let centre = ee.act_point(&Vector3::new(0.0, 0.0, PAYLOAD_EDGE / 2.0));
    let weight = Vector3::from(model.gravity) * mass;
    let expected = SVector::<f64, NV>::from_fn(|i, _| match model.joints[i].kind {
        JointKind::Revolute { axis } => {
            let o = &data.omi[i];
            let a = o.rotation * Vector3::from(axis);
            -a.dot(&(centre - o.translation).cross(&weight))
        }
        // The base translates horizontally: the weight does no work along it.
        JointKind::Prismatic { .. } => 0.0,
    });
    let error = relative(&extra, &expected);
    eprintln!("payload static torque: {extra:.6}, relative error {error:.3e}");
    assert!(error < 1e-9, "{error:e}");
}

/// The cube, uncoupled from the robot, under a horizontal force `fraction · μ m g` at its
/// centre of mass for 1 s: its centre's displacement and final speed.
fn pushed_cube(fraction: f64) -> (f64, f64) {
    let (mass, mu) = (12.0, 0.5);
    let x0 = at_rest(configuration(1));
    let mut plant = mujoco(Environment::Cube { mass, mu }, &x0, PlantConfig::default());
    let (_, body) = plant.ids.anchor.take().unwrap();
    let force = fraction * mu * mass * 9.81;
    // The robot held still against gravity; the box settles on the floor first, then slides.
    let hold = plant.gravity_torque().unwrap();
    plant.data.xfrc_applied_mut()[body][0] = 0.0;
    PlantEngine::step(&mut plant, &hold, 0.5).unwrap();
    let settled = plant.cube_state().unwrap().0;
    plant.data.xfrc_applied_mut()[body][0] = force;
    PlantEngine::step(&mut plant, &hold, 1.0).unwrap();
    let (end, v) = plant.cube_state().unwrap();
    (
        (end[0] - settled[0]).hypot(end[1] - settled[1]),
        v[0].hypot(v[1]),
    )
}

#[test]
fn cube_breaks_away_at_mu_m_g() {
    let (creep, _) = pushed_cube(0.9);
    let (slid, speed) = pushed_cube(1.1);
    // Sliding, the cube accelerates at (F − μ m g) / m = 0.1 μ g.
    let expected = 0.1 * 0.5 * 9.81;
    eprintln!(
        "cube: at 0.9 μmg it moved {creep:.3e} m in 1 s; at 1.1 μmg {slid:.4} m, speed {speed:.4} m/s (expected {expected:.4})"
    );
    // MuJoCo's friction is a soft constraint: below the breakaway force the box creeps.
    assert!(creep < 5e-3, "{creep}");
    assert!((speed / expected - 1.0).abs() < 0.02, "{speed}");
}

/// A released door (not held, no damping or friction) at θ₀: the hinge spring's torque is
/// `−κ θ₀`, and it swings back through θ = 0 after a quarter period `π/2 · √(I/κ)`,
/// `I = m (W²/3 + T²/12)`.
#[test]
fn door_spring_torque_and_period_are_the_hand_derived_ones() {
    let (mass, stiffness, theta0) = (5.0, 12.0, 0.4);
    let mut config = PlantConfig::default();
    config.door.held = false;
    config.door.initial_angle = theta0;
    let env = Environment::Door {
        mass,
        damping: 0.0,
        stiffness,
        mu: 0.0,
    };
    let task = Task::with_plant(TaskKind::Door, env, Timing::FAST, config).unwrap();
    let mut plant = mujoco(env, task.initial_state(), config);
    let (q, _) = plant.ids.object.unwrap();
    plant.data.forward();
    let spring = plant.data.qfrc_spring()[q];
    assert!((spring + stiffness * theta0).abs() < 1e-12, "{spring}");
    let inertia = mass * (DOOR_WIDTH * DOOR_WIDTH / 3.0 + DOOR_THICKNESS * DOOR_THICKNESS / 12.0);
    let quarter = core::f64::consts::FRAC_PI_2 * (inertia / stiffness).sqrt();
    let mut crossed = None;
    let hold = plant.gravity_torque().unwrap();
    for k in 1..=3000 {
        PlantEngine::step(&mut plant, &hold, 1e-3).unwrap();
        if plant.door_angle().unwrap() <= 0.0 {
            crossed = Some(k as f64 * 1e-3);
            break;
        }
    }
    let crossed = crossed.expect("the door never swung back");
    eprintln!(
        "door: spring torque {spring} N·m at {theta0} rad, quarter period {crossed:.3} s (expected {quarter:.4})"
    );
    assert!((crossed - quarter).abs() < 2e-3, "{crossed} vs {quarter}");
}

/// One closed loop per controller on MuJoCo: experiment 1's carry (its settings, the baked
/// bank, trained on the built-in plant). Each run ends without diverging, and gmL-MPC's last
/// third is below standardMPC's, as on the built-in plant.
#[test]
fn every_controller_closes_the_loop_on_mujoco() {
    let specs: Vec<_> = runs(Experiment::Exp1, 1)
        .into_iter()
        .filter(|s| s.env.task == TaskKind::Carry)
        .collect();
    let settings = ExperimentSettings {
        engine: Engine::Mujoco,
        ..ExperimentSettings::default()
    };
    let outcomes = execute(&specs, &settings, &ProgressBar::hidden()).unwrap();
    let last_third = |c: ControllerKind| {
        let o = outcomes.iter().find(|o| o.spec.controller == c).unwrap();
        let s = &o.record.summary;
        eprintln!(
            "carry on MuJoCo, {c}: rmse {:.3e}, last third {:.3e}, {s:?}",
            s.rmse, s.rmse_last_third
        );
        assert!(!s.diverged && s.solver_failures == 0, "{c}: {s:?}");
        s.rmse_last_third
    };
    let standard = last_third(ControllerKind::Standard);
    last_third(ControllerKind::Acmpc);
    last_third(ControllerKind::Lgmm);
    assert!(last_third(ControllerKind::Gml) < standard);
}
