//! Closed-loop checks of issue 5 on the fast settings (short horizon and run): standard MPC
//! tracks every task with no environment; the oracle (the true SMD parameters) carries a 12 kg
//! payload as well as nothing, and far better than standard MPC; the record is deterministic
//! and its summary counts what it says.

use super::*;
use crate::plant::Environment;
use crate::tasks::{Task, TaskKind, Timing};

fn run_fast(kind: TaskKind, environment: Environment, controller: ControllerKind) -> RunRecord {
    let task = Task::new(kind, environment, Timing::FAST).unwrap();
    let record = run(&task, controller, &RunConfig::for_task(kind).fast(), None).unwrap();
    let s = &record.summary;
    eprintln!(
        "{kind} {controller} {environment:?}: rmse {:.3e}, last third {:.3e}, final {:.3e}, \
         faults {}, limit hits {}",
        s.rmse, s.rmse_last_third, s.final_error, s.faults, s.torque_limit_hits
    );
    assert!(!s.diverged && s.faults == 0, "{kind} {controller}: {s:?}");
    record
}

/// A light, free door: 1 kg, no damping, spring or friction.
const FREE_DOOR: Environment = Environment::Door {
    mass: 1.0,
    damping: 0.0,
    stiffness: 0.0,
    mu: 0.0,
};

/// On the fast settings (last third). The push's bound is the loosest: its base is still
/// settling from its 1.5 s move.
#[test]
fn standard_mpc_tracks_every_task_with_no_environment() {
    let carry = run_fast(
        TaskKind::Carry,
        Environment::Payload { mass: 0.0 },
        ControllerKind::Standard,
    );
    assert!(carry.summary.rmse_last_third < 1e-4, "{:?}", carry.summary);
    let push = run_fast(TaskKind::Push, Environment::None, ControllerKind::Standard);
    assert!(push.summary.rmse_last_third < 1e-2, "{:?}", push.summary);
    let door = run_fast(TaskKind::Door, FREE_DOOR, ControllerKind::Standard);
    assert!(door.summary.rmse_last_third < 1e-3, "{:?}", door.summary);
}

/// Mean `|error|` over the final `window` seconds of a run: its steady-state error once the
/// reference has come to rest and the transient has decayed.
fn steady_state_error(record: &RunRecord, window: f64) -> f64 {
    let from = record.duration - window;
    let tail: Vec<f64> = record
        .samples
        .iter()
        .filter(|s| s.t > from)
        .map(|s| s.error.abs())
        .collect();
    assert!(!tail.is_empty(), "no sample in the final {window} s");
    tail.iter().sum::<f64>() / tail.len() as f64
}

/// Below this steady-state joint error (rad) two carry runs are equally at rest. Standard
/// MPC's steady error is linear in the unmodelled payload, so the floor stands for a payload
/// of a fraction of a gram: a wrench error of millinewtons against the 12 kg payload's 118 N.
/// A mis-entered wrench (the static moment `(R r_s) × f_s` left out, or its sign flipped)
/// stays orders of magnitude above it.
const AT_REST_FLOOR: f64 = 1e-6;

/// Issue 5's check: with the true SMD parameters (the oracle) the steady-state error with a
/// 12 kg payload is as small as with none. The reference rests for 3.3 s after its 1.5 s move;
/// the steady-state error is the mean `|error|` over the final second.
///
/// Both controllers end at rest on the reference; the oracle's transient is the larger and
/// decays the later. During the move eq. (3) with eq. (4)'s PD surrogate for the end-effector
/// acceleration stands for the payload's inertia exactly only on the reference: off it, the
/// model's payload follows the PD law instead of resisting the torque, so the move's residual
/// is eq. (4)'s, not a mis-entered wrench (the plant's own model with the payload, handed to
/// the controller, tracks as well as the unloaded run). The ratio of two decayed tails is not
/// a model error: even that exact model ends above the unloaded one, hence the floor
/// ([`AT_REST_FLOOR`]).
#[test]
fn oracle_carries_a_heavy_payload_as_well_as_none() {
    let timing = Timing::FAST.with_duration(5.0).unwrap();
    let carry = |mass: f64, controller| {
        let task = Task::new(TaskKind::Carry, Environment::Payload { mass }, timing).unwrap();
        let record = run(
            &task,
            controller,
            &RunConfig::for_task(TaskKind::Carry).fast(),
            None,
        );
        let record = record.unwrap();
        let s = &record.summary;
        assert!(
            !s.diverged && s.faults == 0,
            "{mass} kg, {controller}: {s:?}"
        );
        let largest = record.samples.iter().map(|s| s.error).fold(0.0, f64::max);
        let steady = steady_state_error(&record, 1.0);
        eprintln!("{mass} kg, {controller}: largest {largest:.2e}, steady {steady:.2e} rad");
        steady
    };
    let none = carry(0.0, ControllerKind::Oracle);
    let oracle = carry(12.0, ControllerKind::Oracle);
    let standard = carry(12.0, ControllerKind::Standard);
    assert!(none < AT_REST_FLOOR, "none {none}");
    assert!(
        oracle <= (2.0 * none).max(AT_REST_FLOOR),
        "oracle {oracle} vs none {none}"
    );
    assert!(standard > 1e3 * AT_REST_FLOOR, "standard {standard}");
}

/// The oracle runs every environment of experiment 1 without a fault (with `K_env` on the
/// rotations the door's loop blew up in 0.06 s; see `tasks::truth`).
#[test]
fn oracle_runs_the_push_and_door_of_experiment_1() {
    let cube = Environment::Cube {
        mass: 12.0,
        mu: 0.5,
    };
    let push = run_fast(TaskKind::Push, cube, ControllerKind::Oracle);
    assert!(push.summary.rmse_last_third < 1e-2, "{:?}", push.summary);
    let door = Environment::Door {
        mass: 5.0,
        damping: 2.5,
        stiffness: 12.0,
        mu: 0.0,
    };
    let door = run_fast(TaskKind::Door, door, ControllerKind::Oracle);
    assert!(door.summary.rmse_last_third < 1e-2, "{:?}", door.summary);
}

#[test]
fn records_are_deterministic_and_complete() {
    let env = Environment::Cube {
        mass: 12.0,
        mu: 0.5,
    };
    let a = run_fast(TaskKind::Push, env, ControllerKind::Acmpc);
    let b = run_fast(TaskKind::Push, env, ControllerKind::Acmpc);
    assert_eq!(a, b);
    // With sensor noise: the same seed, the same record; another seed, another.
    let task = Task::new(
        TaskKind::Carry,
        Environment::Payload { mass: 3.0 },
        Timing::FAST,
    )
    .unwrap();
    let noisy = |seed| {
        let config = RunConfig {
            noise: Some(crate::plant::SensorNoise {
                q_std: 1e-4,
                v_std: 1e-3,
                q_resolution: 0.0,
                v_resolution: 0.0,
                seed,
            }),
            ..RunConfig::default().fast()
        };
        run(&task, ControllerKind::Standard, &config, None).unwrap()
    };
    let (n1, n2) = (noisy(7), noisy(7));
    assert_eq!(n1, n2);
    assert_eq!(n1.summary.faults, 0);
    assert_ne!(n1.samples, noisy(8).samples);
    let ticks = (Timing::FAST.duration() * 150.0).round() as usize;
    assert_eq!(a.samples.len(), ticks);
    assert!(
        a.samples
            .iter()
            .all(|s| s.error.is_finite() && s.solver.is_some())
    );
    let mut csv = Vec::new();
    a.write_csv(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let widths: Vec<usize> = text.lines().map(|l| l.split(',').count()).collect();
    assert_eq!(widths.len(), ticks + 1);
    assert!(widths.iter().all(|w| *w == widths[0]), "ragged CSV");
    assert!(text.starts_with("t,error,ee_px,"));
}

#[test]
fn mixture_controllers_without_mixtures_and_bad_settings_are_refused() {
    let task = Task::new(TaskKind::Carry, Environment::None, Timing::FAST).unwrap();
    for kind in [ControllerKind::Gml, ControllerKind::Lgmm] {
        assert!(matches!(
            run(&task, kind, &RunConfig::default().fast(), None),
            Err(RunError::NoMixtures(_))
        ));
    }
    for horizon in [0, HORIZON_CAPACITY + 1] {
        let bad = RunConfig {
            horizon,
            ..RunConfig::default().fast()
        };
        assert!(matches!(
            run(&task, ControllerKind::Standard, &bad, None),
            Err(RunError::Horizon(h)) if h == horizon
        ));
    }
    let bad = RunConfig {
        plant_dt: 0.1,
        ..RunConfig::default().fast()
    };
    assert!(run(&task, ControllerKind::Standard, &bad, None).is_err());
}

/// A horizon the closed loop never compiled before (any from 1 to the capacity runs): 7 nodes
/// carry the payload-free task without a fault and settle as the 10 of the fast settings do.
#[test]
fn any_horizon_up_to_the_capacity_runs() {
    let task = Task::new(
        TaskKind::Carry,
        Environment::Payload { mass: 0.0 },
        Timing::FAST,
    )
    .unwrap();
    let config = RunConfig {
        horizon: 7,
        ..RunConfig::for_task(TaskKind::Carry).fast()
    };
    let s = run(&task, ControllerKind::Standard, &config, None)
        .unwrap()
        .summary;
    assert!(!s.diverged && s.faults == 0, "{s:?}");
    assert!(s.rmse_last_third < 1e-4, "{s:?}");
}

/// The selection summary: time of the final streak's start, and changes after the first
/// selection.
#[test]
fn summary_counts_selection_changes() {
    let sample = |t: f64, task: Option<usize>, error: f64| Sample {
        t,
        error,
        e_x: [0.0; gmlmpc_core::controller::E_X_LEN],
        selected_task: task,
        selected_model: task,
        weights: vec![],
        estimates: Estimates::from(&gmlmpc_core::adapt::Params::ZERO),
        solver: None,
        fault: None,
        torque_limited: t > 2.5,
        tau: [0.0; crate::tasks::NV],
        fallback: (t > 4.5).then_some("ood"),
        evidence: None,
    };
    let tasks = [None, None, Some(1), Some(1), Some(0), Some(0)];
    let samples: Vec<Sample> = tasks
        .iter()
        .enumerate()
        .map(|(i, &j)| sample(i as f64, j, i as f64))
        .collect();
    let s = Summary::of(&samples, 6.0, 0, 0, 0, false);
    assert_eq!(s.selected_task, Some(0));
    assert_eq!((s.fallback_ticks, s.fallback_reason), (1, Some("ood")));
    assert_eq!(s.selection_time_s, Some(4.0));
    assert_eq!(s.selection_changes, 1);
    assert_eq!(s.torque_limit_hits, 3);
    // Last third: t ≥ 4, errors 4 and 5.
    assert!((s.rmse_last_third - (41.0f64 / 2.0).sqrt()).abs() < 1e-12);
    assert!((s.rmse - (55.0f64 / 6.0).sqrt()).abs() < 1e-12);
}

/// A one-component mixture over `D` raw dimensions: independent normals of mean `mean` and
/// standard deviation `std` (unit Cholesky factor in the scaled space).
fn normal_parts<const D: usize>(mean: [f64; D], std: f64) -> gmlmpc_core::gmm::GmmParts<D, 1> {
    let mut chol = [[[0.0; D]; D]; 1];
    for (j, column) in chol[0].iter_mut().enumerate() {
        column[j] = 1.0;
    }
    let d = D as f64;
    gmlmpc_core::gmm::GmmParts {
        log_weights: [0.0],
        log_norms: [-0.5 * d * core::f64::consts::TAU.ln() - d * std.ln()],
        means: [[0.0; D]],
        chol_columns: chol,
        inv_diag: [[1.0; D]],
        offset: mean,
        inv_scale: [1.0 / std; D],
    }
}

/// A regression over `normal_parts` that predicts the constant `a` (no input–output
/// covariance).
fn constant_gmr<const D: usize>(
    input: gmlmpc_core::gmm::GmmParts<D, 1>,
    a: [f64; 7],
) -> gmlmpc_core::gmm::Gmr<D, 7, 1> {
    let mut cond_cov = [[[0.0; 7]; 7]; 1];
    for (i, row) in cond_cov[0].iter_mut().enumerate() {
        row[i] = 1.0;
    }
    gmlmpc_core::gmm::Gmr::new(gmlmpc_core::gmm::GmrParts {
        input,
        out_means: [[0.0; 7]],
        cross: [[[0.0; 7]; D]; 1],
        cond_cov,
        out_offset: a,
        out_scale: [1.0; 7],
    })
    .unwrap()
}

/// gmL-MPC and lgmmMPC end to end on hand-made mixtures over the end-effector position error:
/// a broad "carry" model around zero error whose GMM_A predicts the true payload, and a
/// narrow model 0.3 m away predicting nothing. gmL-MPC selects the carry model early, never
/// flips, weights it ~1, and its estimate brings the error down to the oracle's level; lgmmMPC
/// with the carry GMM_A as its single mixture does too.
#[test]
fn gml_and_lgmm_run_on_a_bank_of_mixtures() {
    use gmlmpc_core::adapt::Task as Model;
    use gmlmpc_core::gmm::Gmm;
    use gmlmpc_core::gmm::baked::KnownEnvironment;

    let env = Environment::Payload { mass: 12.0 };
    let task = Task::new(TaskKind::Carry, env, Timing::FAST).unwrap();
    let a = task.truth().params;
    let truth = [
        a.mass,
        a.inertia[0],
        a.inertia[1],
        a.inertia[2],
        a.static_force[0],
        a.static_force[1],
        a.static_force[2],
    ];
    let near = normal_parts([0.0; 3], 0.05);
    let far = normal_parts([0.3, 0.0, 0.0], 0.02);
    let (carry_b, other_b) = (
        Gmm::new(near.clone()).unwrap(),
        Gmm::new(far.clone()).unwrap(),
    );
    let (carry_a, other_a) = (constant_gmr(near, truth), constant_gmr(far, [0.0; 7]));
    let known = KnownEnvironment {
        damping: 0.0,
        stiffness: 0.0,
    };
    let models = [
        Model {
            gmm_a: &carry_a,
            gmm_b: &carry_b,
            known,
            task: "carry",
        },
        Model {
            gmm_a: &other_a,
            gmm_b: &other_b,
            known,
            task: "other",
        },
    ];
    let columns = gmlmpc_core::controller::ErrorColumns::new([0, 1, 2]).unwrap();
    // f_s at STATIC_OFFSET, the payload's centre (at the flange instead, the missing 5 cm lever
    // of its weight would leave an error of its own in the last third).
    let bank = MixtureBank::new(
        &models,
        Some(&carry_a),
        columns,
        &gmlmpc_core::gmm::baked::mobile_panda::PROFILE,
    );
    let config = RunConfig::default().fast();
    let gml = run_with_mixtures(&task, ControllerKind::Gml, &config, Some(&bank)).unwrap();
    let s = &gml.summary;
    eprintln!("gml: {s:?}");
    assert_eq!(
        (s.selected_task, s.selection_changes, s.faults),
        (Some(0), 0, 0)
    );
    assert!(s.selection_time_s.unwrap() < 0.5, "{s:?}");
    let last = gml.samples.last().unwrap();
    assert!(
        last.weights.len() == 2 && last.weights[0] > 0.99,
        "{:?}",
        last.weights
    );
    assert!(
        (last.estimates.mass - 12.0).abs() < 0.12,
        "{:?}",
        last.estimates
    );
    assert!(s.rmse_last_third < 1e-3, "{s:?}");
    let lgmm = run_with_mixtures(&task, ControllerKind::Lgmm, &config, Some(&bank)).unwrap();
    eprintln!("lgmm: {:?}", lgmm.summary);
    assert!(lgmm.summary.rmse_last_third < 1e-3, "{:?}", lgmm.summary);
    assert_eq!(lgmm.summary.selected_task, None);
}

/// Latency compensation with a heavy known payload: two periods of delay (one each way), the
/// oracle's estimate predicted over them, track as well as no delay at all. (With eq. (4)'s
/// surrogate in the prediction instead of the payload's rigid inertia, this loop ran into the
/// torque limits and faulted.)
#[test]
fn latency_compensation_carries_a_heavy_payload_as_well_as_no_delay() {
    let task = Task::new(
        TaskKind::Carry,
        Environment::Payload { mass: 12.0 },
        Timing::FAST,
    )
    .unwrap();
    let carry = |delay: f64| {
        let mut config = RunConfig::for_task(TaskKind::Carry).fast();
        config.link.latency = Latency {
            measurement: delay / 2.0,
            command: delay / 2.0,
        };
        config.compensate_latency = delay > 0.0;
        let s = run(&task, ControllerKind::Oracle, &config, None)
            .unwrap()
            .summary;
        eprintln!("delay {delay} periods: {s:?}");
        assert!(
            !s.diverged && s.faults == 0 && s.torque_limit_hits == 0,
            "{s:?}"
        );
        s.rmse_last_third
    };
    let (none, two) = (carry(0.0), carry(2.0));
    assert!(two <= 1.25 * none, "two periods {two:.3e}, none {none:.3e}");
}
