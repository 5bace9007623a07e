//! Plant tests: energy drift, stiction, the door's free response, the force mapping, bad input.

use super::*;
use gmlmpc_core::algorithms::{aba, frame_jacobian};
use gmlmpc_core::robots::MOBILE_IIWA14;

type Iiwa = Plant<10>;

/// An arm pose away from equilibrium (it falls under gravity with zero torque).
fn pose() -> RobotState<10> {
    RobotState {
        q: SVector::from([0.0, 0.0, 0.0, 0.3, 0.8, -0.2, -1.0, 0.4, 0.9, 0.1]),
        v: SVector::zeros(),
    }
}

fn config(dt: f64) -> PlantConfig {
    PlantConfig {
        dt,
        ..PlantConfig::default()
    }
}

/// The robot in zero gravity: its energy is all kinetic, so any drift is the integrator's.
fn weightless() -> Model<10> {
    Model {
        gravity: [0.0; 3],
        ..MOBILE_IIWA14
    }
}

/// A moderate initial velocity: base 0.3 m/s and 0.2 rad/s, arm joints ±0.8 rad/s.
fn moving() -> RobotState<10> {
    let mut x = pose();
    x.v = SVector::from([0.3, -0.3, 0.2, 0.8, -0.8, 0.8, -0.8, 0.8, -0.8, 0.8]);
    x
}

/// Largest `|E(t) − E(0)|` over `seconds` of zero torque, relative to the largest kinetic
/// energy reached (the energy scale of the motion; potential energy has no natural zero).
fn relative_energy_drift(mut plant: Iiwa, seconds: f64) -> f64 {
    let e0 = plant.energy().unwrap().total();
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    let zero = SVector::zeros();
    let periods = (seconds / 0.01).round() as usize;
    for _ in 0..periods {
        plant.step(&zero, 0.01).unwrap();
        let e = plant.energy().unwrap();
        worst = worst.max((e.total() - e0).abs());
        scale = scale.max(e.robot_kinetic + e.environment);
    }
    assert!(scale > 1.0, "the robot must actually move: {scale} J");
    worst / scale
}

/// Semi-implicit Euler is first order: with zero torque and no damping or contact, the
/// relative energy error is `O(h ω)` (ω the fastest joint rate of the motion), so it must
/// halve with the step — the real check that it is truncation, not a modelling leak — and
/// stay below a bound per motion and payload, with a margin of about two over the error at
/// 1 kHz (the test prints the errors). Two motions:
/// 3 s of free flight in zero gravity from a moderate velocity (energy all kinetic, the
/// Coriolis terms at work), and 0.5 s of free fall under gravity from rest. Longer falls are
/// chaotic (the wrist whips at ~100 rad/s with no joint limits), where the error no longer
/// scales cleanly with the step.
#[test]
fn energy_drift_is_bounded_and_first_order() {
    let earth = MOBILE_IIWA14;
    let space = weightless();
    let none = Environment::None;
    let payload = Environment::Payload { mass: 12.0 };
    for (env, name, model, x0, seconds, bound) in [
        (none, "zero gravity", &space, moving(), 3.0, 4e-3),
        (none, "free fall", &earth, pose(), 0.5, 7e-2),
        (payload, "zero gravity", &space, moving(), 3.0, 5e-2),
        (payload, "free fall", &earth, pose(), 0.5, 1.5e-1),
    ] {
        let drift = |dt| {
            relative_energy_drift(
                Iiwa::with_config(model, env, &x0, config(dt)).unwrap(),
                seconds,
            )
        };
        let (coarse, fine) = (drift(1e-3), drift(5e-4));
        eprintln!("{env:?}, {name}: drift {coarse:.3e} at 1 ms, {fine:.3e} at 0.5 ms");
        assert!(coarse < bound, "{env:?}, {name}: {coarse}");
        assert!(fine < 0.6 * coarse, "{env:?}, {name}: {fine} vs {coarse}");
    }
}

/// With a frictionless cube, or an undamped held door on its hinge spring, and an undamped
/// coupling spring, the robot, the object and the springs exchange energy without loss (in
/// zero gravity from a moderate velocity): action and reaction are consistent.
#[test]
fn energy_is_conserved_through_the_coupling_spring() {
    let cfg = PlantConfig {
        coupling: Coupling {
            stiffness: 2.0e4,
            damping: 0.0,
        },
        ..config(1e-3)
    };
    for env in [
        Environment::Cube {
            mass: 12.0,
            mu: 0.0,
        },
        Environment::Door {
            mass: 5.0,
            damping: 0.0,
            stiffness: 12.0,
            mu: 0.0,
        },
    ] {
        let mut plant = Iiwa::with_config(&weightless(), env, &moving(), cfg).unwrap();
        let drift = relative_energy_drift(plant.clone(), 2.0);
        plant.step(&SVector::zeros(), 2.0).unwrap();
        let pulled = plant
            .cube_state()
            .map(|(_, v)| v[0].hypot(v[1]))
            .or(plant.door_rate().map(f64::abs));
        eprintln!("{env:?}: coupled drift {drift:.3e}, object speed {pulled:?}");
        assert!(pulled.unwrap() > 1e-3, "the object must be moved");
        assert!(drift < 8e-3, "{env:?}: {drift}");
    }
}

/// `oMj⁻¹ (f, p × f)` on joint `j` acts on the joints as `J_lwaᵀ (f, 0)` of the frame at `p`.
#[test]
fn end_effector_force_maps_to_jacobian_transpose() {
    let model = &MOBILE_IIWA14;
    let ee = model.frame_index("ee").unwrap();
    let x = pose();
    let v = SVector::from_fn(|i, _| 0.1 * i as f64);
    let tau = SVector::from_fn(|i, _| (i as f64).cos());
    let f = Vector3::new(30.0, -12.0, 5.0);
    let mut data = Box::new(Data::<10>::new());
    let j = *frame_jacobian(
        model,
        &mut data,
        &x.q,
        ee,
        ReferenceFrame::LocalWorldAligned,
    )
    .unwrap();
    let p = frame_placement(model, &data, ee).unwrap().translation;
    let mut fext = [Force::ZERO; 10];
    let joint = model.frames[ee].joint;
    fext[joint] = point_force_in_joint(&data, joint, &p, &f);
    let with_fext = *aba_fext(model, &mut data, &x.q, &v, &tau, &fext);
    let wrench = nalgebra::Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
    let with_jt = *aba(model, &mut data, &x.q, &v, &(tau + j.transpose() * wrench));
    assert!((with_fext - with_jt).amax() < 1e-9 * with_jt.amax());
}

/// The robot pushes the cube along +x with `τ = g(q) + J_lwaᵀ (F, 0)`, `F` ramped up over
/// 0.5 s and held: below `μ m g` the cube does not move; above it slides, and every substep
/// its velocity changes by `h (F_c − μ m g v̂) / m` with `F_c` the logged contact force and `v̂`
/// the direction of motion.
#[test]
fn static_friction_holds_below_mu_m_g_and_sliding_follows_the_contact_force() {
    let (m, mu) = (12.0, 0.5);
    let limit = mu * m * 9.81;
    for ratio in [0.8, 2.0] {
        let env = Environment::Cube { mass: m, mu };
        let mut plant = Iiwa::new(&MOBILE_IIWA14, env, &pose()).unwrap();
        let ee = plant.model().frame_index("ee").unwrap();
        let mut data = Box::new(Data::<10>::new());
        let h = plant.config().dt;
        let (mut worst, mut speed) = (0.0f64, 0.0f64);
        for k in 0..1500 {
            let t = k as f64 * h;
            let push = ratio * limit * (t / 0.5).min(1.0);
            let q = plant.state().q;
            let jac = frame_jacobian(
                plant.model(),
                &mut data,
                &q,
                ee,
                ReferenceFrame::LocalWorldAligned,
            )
            .unwrap();
            let wrench = nalgebra::Vector6::new(push, 0.0, 0.0, 0.0, 0.0, 0.0);
            let tau = plant.gravity_torque().unwrap() + jac.transpose() * wrench;
            let before = plant.cube_state().unwrap().1;
            plant.step(&tau, h).unwrap();
            let after = plant.cube_state().unwrap().1;
            let fc = -plant.contact_wrench().linear;
            if after != [0.0, 0.0] {
                // Sliding: `m Δv = h (F_c − μ m g v̂)` with `v̂` the new direction of motion.
                let dv = Vector2::from(after) - Vector2::from(before);
                let dir = Vector2::from(after).normalize();
                let expected = (Vector2::new(fc.x, fc.y) - dir * limit) * (h / m);
                worst = worst.max((dv - expected).amax());
            }
            speed = speed.max(after[0].abs().max(after[1].abs()));
        }
        let (x, _) = plant.cube_state().unwrap();
        let x0 = pose_cube_start(&MOBILE_IIWA14);
        let moved = ((x[0] - x0[0]).powi(2) + (x[1] - x0[1]).powi(2)).sqrt();
        eprintln!(
            "F = {ratio} μmg: cube moved {moved:.3e} m, max speed {speed:.3e}, law error {worst:.3e}"
        );
        if ratio < 1.0 {
            assert_eq!(moved, 0.0);
        } else {
            assert!(moved > 0.01, "{moved}");
            assert!(worst < 1e-6, "{worst}");
        }
    }
}

/// Where the cube's centre starts: the end effector's (x, y) plus the default offset.
fn pose_cube_start(model: &Model<10>) -> [f64; 2] {
    let mut data = Box::new(Data::<10>::new());
    forward_kinematics(model, &mut data, &pose().q);
    let p = frame_placement(model, &data, model.frame_index("ee").unwrap())
        .unwrap()
        .translation;
    let o = PlantConfig::default().cube_offset;
    [p.x + o[0], p.y + o[1]]
}

/// The free door (not held) released from θ₀ follows `I θ̈ + b θ̇ + κ θ = 0`. Semi-implicit
/// Euler's global error on an oscillator is first order, of size `ωₙ h θ₀` (the half-step
/// stagger of position and velocity), so the tolerance is `2 ωₙ h θ₀`, and it halves with `h`.
#[test]
fn door_free_response_matches_the_damped_oscillator() {
    let (m, b, kappa, theta0) = (5.0, 2.5, 12.0, 0.3);
    let inertia = m * (DOOR_WIDTH * DOOR_WIDTH / 3.0 + DOOR_THICKNESS * DOOR_THICKNESS / 12.0);
    let wn = (kappa / inertia).sqrt();
    let zeta = b / (2.0 * (kappa * inertia).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let exact = |t: f64| {
        theta0 * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
    };
    let run = |dt: f64| {
        let cfg = PlantConfig {
            door: DoorGeometry {
                initial_angle: theta0,
                held: false,
                ..DoorGeometry::default()
            },
            ..config(dt)
        };
        let env = Environment::Door {
            mass: m,
            damping: b,
            stiffness: kappa,
            mu: 0.0,
        };
        let mut plant = Iiwa::with_config(&MOBILE_IIWA14, env, &pose(), cfg).unwrap();
        let tau = plant.gravity_torque().unwrap();
        let mut worst = 0.0f64;
        for _ in 0..400 {
            plant.step(&tau, 0.01).unwrap();
            let err = (plant.door_angle().unwrap() - exact(plant.time())).abs();
            worst = worst.max(err);
            assert_eq!(plant.contact_wrench().linear, Vector3::zeros());
        }
        worst
    };
    let (coarse, fine) = (run(1e-3), run(5e-4));
    let bound = 2.0 * wn * 1e-3 * theta0;
    eprintln!("door error {coarse:.3e} at 1 ms, {fine:.3e} at 0.5 ms (bound {bound:.3e})");
    assert!(coarse < bound, "{coarse}");
    assert!(fine < 0.6 * coarse, "{fine} vs {coarse}");
}

/// Door floor friction holds the leaf when the spring torque `κ θ₀` is below `μ m g W / 2`.
#[test]
fn door_floor_friction_holds_a_weak_spring() {
    let cfg = PlantConfig {
        door: DoorGeometry {
            initial_angle: 0.5,
            held: false,
            ..DoorGeometry::default()
        },
        ..PlantConfig::default()
    };
    // κ θ₀ = 5 N·m < μ m g W / 2 = 0.2 · 10 · 9.81 · 0.5 = 9.81 N·m.
    let env = Environment::Door {
        mass: 10.0,
        damping: 0.0,
        stiffness: 10.0,
        mu: 0.2,
    };
    let mut plant = Iiwa::with_config(&MOBILE_IIWA14, env, &pose(), cfg).unwrap();
    let tau = plant.gravity_torque().unwrap();
    for _ in 0..30 {
        plant.hold(&tau).unwrap();
    }
    assert_eq!(plant.door_angle(), Some(0.5));
}

#[test]
fn bad_input_is_an_error_and_leaves_the_state() {
    let mut plant = Iiwa::new(&MOBILE_IIWA14, Environment::None, &pose()).unwrap();
    let before = *plant.state();
    let mut tau = SVector::zeros();
    tau[4] = f64::NAN;
    assert_eq!(
        plant.hold(&tau),
        Err(PlantError::NonFiniteCommand { joint: 4 })
    );
    assert_eq!(
        plant.step(&SVector::zeros(), f64::INFINITY),
        Err(PlantError::InvalidDuration)
    );
    assert_eq!(
        plant.step(&SVector::zeros(), 1e300),
        Err(PlantError::InvalidDuration)
    );
    assert_eq!(*plant.state(), before);
    assert_eq!(plant.time(), 0.0);
    let bad = |env, cfg| Iiwa::with_config(&MOBILE_IIWA14, env, &pose(), cfg).err();
    assert!(matches!(
        bad(
            Environment::Cube {
                mass: -1.0,
                mu: 0.5
            },
            PlantConfig::default()
        ),
        Some(PlantError::InvalidParameter(_))
    ));
    assert!(matches!(
        bad(Environment::None, config(0.0)),
        Some(PlantError::InvalidParameter(_))
    ));
    let mut x = pose();
    x.v[0] = f64::NAN;
    assert_eq!(
        Iiwa::new(&MOBILE_IIWA14, Environment::None, &x).err(),
        Some(PlantError::NonFiniteState)
    );
}

/// An unstable configuration (a coupling far too stiff for the step) diverges: the step
/// returns `Diverged` and the plant keeps its last finite state.
#[test]
fn divergence_is_an_error_with_the_state_rolled_back() {
    let cfg = PlantConfig {
        coupling: Coupling {
            stiffness: 1.0e9,
            damping: 0.0,
        },
        ..PlantConfig::default()
    };
    let env = Environment::Cube {
        mass: 12.0,
        mu: 0.0,
    };
    let mut plant = Iiwa::with_config(&MOBILE_IIWA14, env, &pose(), cfg).unwrap();
    let zero = SVector::zeros();
    let mut result = Ok(());
    for _ in 0..100 {
        result = plant.hold(&zero);
        if result.is_err() {
            break;
        }
    }
    assert!(
        matches!(result, Err(PlantError::Diverged { .. })),
        "{result:?}"
    );
    let s = plant.state();
    assert!(s.q.iter().chain(s.v.iter()).all(|x| x.is_finite()));
}

#[test]
fn torque_is_clamped_to_the_effort_limits_and_time_is_exact() {
    let mut plant = Iiwa::new(&MOBILE_IIWA14, Environment::None, &pose()).unwrap();
    let tau = SVector::from_fn(|i, _| if i % 2 == 0 { 1e6 } else { -1e6 });
    plant.hold(&tau).unwrap();
    for (i, j) in MOBILE_IIWA14.joints.iter().enumerate() {
        assert_eq!(plant.applied_torque()[i], tau[i].signum() * j.limits.effort);
    }
    for _ in 0..149 {
        plant.hold(&SVector::zeros()).unwrap();
    }
    assert!((plant.time() - 1.0).abs() < 1e-12);
}

#[test]
fn measurements_are_noisy_and_reproducible_with_noise_exact_without() {
    let noise = SensorNoise {
        q_std: 1e-3,
        v_std: 1e-2,
        q_resolution: 0.0,
        v_resolution: 0.0,
        seed: 42,
    };
    let cfg = PlantConfig {
        noise: Some(noise),
        ..PlantConfig::default()
    };
    let mut a = Iiwa::with_config(&MOBILE_IIWA14, Environment::None, &pose(), cfg).unwrap();
    let mut b = Iiwa::with_config(&MOBILE_IIWA14, Environment::None, &pose(), cfg).unwrap();
    let (ya, yb) = (a.measure(), b.measure());
    assert_eq!(ya, yb);
    assert!(ya.q != a.state().q && (ya.q - a.state().q).amax() < 1e-2);
    let mut exact = Iiwa::new(&MOBILE_IIWA14, Environment::None, &pose()).unwrap();
    assert_eq!(exact.measure().q, pose().q);
}
