//! Do no harm on a realistic robot: experiment 1 on the `realistic` plant profile, two seeds of
//! its draws, run as `docs/plant-profiles.md` documents it. In every run gmL-MPC's last third
//! stays within 1.1 × standardMPC's of the same seed, no gmL-MPC run diverges, and eq. (6)
//! selects the run's own task within 2 s of the start (the contact: the payload is held, the
//! cube and the handle touched from the first tick) and never changes it. And on the ideal
//! plant, a bank without the run's task does no harm either. Release
//! only (`cargo test --release -p gmlmpc-sim --test realistic_checks -- --ignored`, in
//! `.ci/run`).

#[path = "../../tests/src/doc_command.rs"]
#[allow(dead_code)]
mod doc_command;

use doc_command::{root, run_doc};
use serde_json::Value;

const COMMAND: &str = "cargo run --release -p gmlmpc-sim -- experiment exp1 --plant realistic --seeds 2 --out target/experiments-realistic";

#[test]
#[ignore = "release only: 24 closed-loop runs on the realistic plant"]
fn gml_mpc_does_no_harm_on_the_realistic_plant() {
    let out = run_doc(env!("CARGO_BIN_EXE_gmlmpc-sim"), COMMAND);
    // 4: some controller (acMPC, lgmmMPC) faulted on a tick; the files are written.
    assert!(
        matches!(out.status.code(), Some(0 | 4)),
        "{COMMAND}: {out:?}"
    );
    let path = root().join("target/experiments-realistic/summary.json");
    let runs: Vec<Value> = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let key = |r: &Value| (r["env_name"].to_string(), r["seed"].as_u64());
    let of = |controller: &'static str| runs.iter().filter(move |r| r["controller"] == controller);
    let mut checked = 0;
    for gml in of("gml") {
        let standard = of("standard").find(|s| key(s) == key(gml)).unwrap();
        let (g, s) = (
            gml["rmse_last_third"].as_f64().unwrap(),
            standard["rmse_last_third"].as_f64().unwrap(),
        );
        assert!(
            g <= 1.1 * s,
            "{:?}: gmL-MPC {g} against standardMPC {s}",
            key(gml)
        );
        assert!(gml["diverged"] == false || standard["diverged"] == true);
        let selected = (
            gml["selected_task"].as_str(),
            gml["selection_time_s"].as_f64(),
        );
        assert!(
            selected.0 == gml["task"].as_str() && selected.1.is_some_and(|t| t <= 2.0),
            "{:?}: selected {selected:?}",
            key(gml)
        );
        assert_eq!(gml["selection_changes"], 0, "{:?}", key(gml));
        checked += 1;
    }
    assert_eq!(checked, 3 * 2);
}

/// A bank without the run's task: experiment 1 once per task left out of gmL-MPC's banks
/// (`experiment exp1 --without T`); the run of the missing task stays within 1.1 ×
/// standardMPC's and does not diverge, whatever eq. (6) and the monitor make of it.
#[test]
#[ignore = "release only: 3 × 12 closed-loop runs"]
fn gml_mpc_does_no_harm_with_its_task_missing_from_the_bank() {
    use gmlmpc_sim::closed_loop::ControllerKind;
    use gmlmpc_sim::experiment::Experiment;
    use gmlmpc_sim::experiment::runs::{ExperimentSettings, execute, runs};
    use gmlmpc_sim::tasks::TaskKind;

    for without in [TaskKind::Carry, TaskKind::Push, TaskKind::Door] {
        let specs: Vec<_> = runs(Experiment::Exp1, 1)
            .into_iter()
            .filter(|s| s.env.task == without)
            .collect();
        let settings = ExperimentSettings {
            without: Some(without),
            ..ExperimentSettings::default()
        };
        let outcomes = execute(&specs, &settings, &indicatif::ProgressBar::hidden()).unwrap();
        let of = |c: ControllerKind| outcomes.iter().find(|o| o.spec.controller == c).unwrap();
        let (gml, standard) = (of(ControllerKind::Gml), of(ControllerKind::Standard));
        assert!(
            gml.bank
                .iter()
                .all(|m| !m.starts_with(&without.to_string()))
        );
        let (g, s) = (gml.summary(), standard.summary());
        eprintln!(
            "{without} without its models: gmL {:.3e}, standard {:.3e}; selected {:?}, \
             fallback {:?} for {} ticks",
            g.rmse_last_third,
            s.rmse_last_third,
            g.selected_task,
            g.fallback_reason,
            g.fallback_ticks
        );
        assert!(
            g.rmse_last_third <= 1.1 * s.rmse_last_third,
            "{without}: gmL-MPC {} against standardMPC {}",
            g.rmse_last_third,
            s.rmse_last_third
        );
        assert!(!g.diverged || s.diverged);
    }
}
