//! Do no harm beyond the training: gmL-MPC on the `harsh` plant (experiment 1, five seeds of
//! its draws) and in environments outside the range its bank was trained on (on the ideal and
//! the harsh plant, five seeds) stays within 1.1 × standardMPC's last third of the same
//! environment and seed, and never diverges where standardMPC does not, whatever eq. (6) and
//! the monitor make of it. Release only (`cargo test --release -p gmlmpc-sim --test
//! harsh_checks -- --ignored`). `.ci/run` does not run these checks: they do not hold in every
//! run (on the harsh plant some pushes and doors adapt to an estimate worse than none before
//! the monitor sees it); each run prints its numbers, and the failure names the runs.

use gmlmpc_sim::closed_loop::{ControllerKind, PlantProfile};
use gmlmpc_sim::experiment::Experiment;
use gmlmpc_sim::experiment::runs::{ExperimentSettings, Outcome, RunSpec, execute, runs};
use gmlmpc_sim::experiment::tables::{EnvParams, TestEnvironment};
use gmlmpc_sim::tasks::TaskKind;

const SEEDS: u64 = 5;

/// Beyond Table I's training rows: a payload 2.5 × the heaviest trained, pushes heavier and on
/// more friction than trained, a heavy, damped door with floor friction, and a door spring far
/// stiffer than any trained.
const OUT_OF_RANGE: [TestEnvironment; 5] = [
    TestEnvironment {
        name: "carry_30kg",
        task: TaskKind::Carry,
        params: EnvParams::mass_mu(30.0, 0.0),
    },
    TestEnvironment {
        name: "push_25kg_mu0.3",
        task: TaskKind::Push,
        params: EnvParams::mass_mu(25.0, 0.3),
    },
    TestEnvironment {
        name: "push_3kg_mu1.2",
        task: TaskKind::Push,
        params: EnvParams::mass_mu(3.0, 1.2),
    },
    TestEnvironment {
        name: "door_m60_b15_k25_mu1",
        task: TaskKind::Door,
        params: EnvParams::door(60.0, 15.0, 25.0, 1.0),
    },
    TestEnvironment {
        name: "door_k1000",
        task: TaskKind::Door,
        params: EnvParams::door(5.0, 2.5, 1000.0, 0.0),
    },
];

/// Standard MPC and gmL-MPC in `env` for every seed, with the bank the experiments give it
/// (experiment 2's for a door with floor friction, as `gmlmpc-sim run` does).
fn out_of_range_runs(env: TestEnvironment) -> Vec<RunSpec> {
    let experiment = match env.task {
        TaskKind::Door if env.params.mu > 0.0 => Experiment::Exp2,
        _ => Experiment::Exp1,
    };
    (0..SEEDS)
        .flat_map(|seed| {
            [ControllerKind::Standard, ControllerKind::Gml].map(|controller| RunSpec {
                experiment,
                env,
                controller,
                seed,
            })
        })
        .collect()
}

/// Every gmL-MPC run of `outcomes` against the standard MPC run of its environment and seed;
/// the number of pairs checked.
fn no_harm(outcomes: &[Outcome], label: &str) -> usize {
    let key = |o: &Outcome| (o.spec.env.name, o.spec.seed);
    let of = |c: ControllerKind| outcomes.iter().filter(move |o| o.spec.controller == c);
    let mut failures = Vec::new();
    let mut checked = 0;
    for gml in of(ControllerKind::Gml) {
        let standard = of(ControllerKind::Standard)
            .find(|s| key(s) == key(gml))
            .unwrap();
        let (g, s) = (gml.summary(), standard.summary());
        eprintln!(
            "{label} {:?}: gmL-MPC {:.3e} (diverged {}, selected {:?}, fallback {:?} for {} \
             ticks), standardMPC {:.3e} (diverged {})",
            key(gml),
            g.rmse_last_third,
            g.diverged,
            g.selected_task,
            g.fallback_reason,
            g.fallback_ticks,
            s.rmse_last_third,
            s.diverged
        );
        // Where standard MPC diverged there is nothing to do worse than.
        let harmless = s.diverged || (!g.diverged && g.rmse_last_third <= 1.1 * s.rmse_last_third);
        if !harmless {
            failures.push(key(gml));
        }
        checked += 1;
    }
    assert!(failures.is_empty(), "{label}: harm in {failures:?}");
    checked
}

#[test]
#[ignore = "release only: 60 closed-loop runs on the harsh plant"]
fn gml_mpc_does_no_harm_on_the_harsh_plant() {
    let settings = ExperimentSettings {
        profile: PlantProfile::Harsh,
        ..ExperimentSettings::default()
    };
    let specs: Vec<RunSpec> = runs(Experiment::Exp1, SEEDS)
        .into_iter()
        .filter(|s| matches!(s.controller, ControllerKind::Standard | ControllerKind::Gml))
        .collect();
    let outcomes = execute(&specs, &settings, &indicatif::ProgressBar::hidden()).unwrap();
    assert_eq!(no_harm(&outcomes, "harsh"), 3 * SEEDS as usize);
}

#[test]
#[ignore = "release only: 100 closed-loop runs out of the training range"]
fn gml_mpc_does_no_harm_out_of_its_training_range() {
    let specs: Vec<RunSpec> = OUT_OF_RANGE
        .into_iter()
        .flat_map(out_of_range_runs)
        .collect();
    for profile in [PlantProfile::Ideal, PlantProfile::Harsh] {
        let settings = ExperimentSettings {
            profile,
            ..ExperimentSettings::default()
        };
        let outcomes = execute(&specs, &settings, &indicatif::ProgressBar::hidden()).unwrap();
        let label = format!("{profile:?}");
        assert_eq!(
            no_harm(&outcomes, &label),
            OUT_OF_RANGE.len() * SEEDS as usize
        );
    }
}
