//! The checks of issue 6 on experiment 1, as the issue states them, on a fresh run of its 12
//! closed-loop runs with the baked models:
//!
//! - gmL-MPC's RMSE over the last third of each task is ≤ 30 % of standardMPC's on all three
//!   tasks, and lower than acMPC's and lgmmMPC's on the door task;
//! - the correct task is selected within 2 s of contact in every experiment-1 run and never
//!   flips after selection.
//!
//! The run takes about a minute in release and several in the test profile, past the
//! workspace's test budget, so the test is ignored by default; run it with
//!
//! ```sh
//! cargo test --release -p gmlmpc-sim --test exp1_checks -- --ignored
//! ```

use gmlmpc_sim::closed_loop::ControllerKind;
use gmlmpc_sim::experiment::Experiment;
use gmlmpc_sim::experiment::runs::{ExperimentSettings, execute, runs};
use gmlmpc_sim::report::summary::RunSummary;
use gmlmpc_sim::tasks::TaskKind;
use indicatif::ProgressBar;

#[test]
#[ignore = "runs experiment 1 (about a minute in release): \
            cargo test --release -p gmlmpc-sim --test exp1_checks -- --ignored"]
fn experiment_1_meets_the_checks_of_issue_6() {
    let specs = runs(Experiment::Exp1, 1);
    let outcomes = execute(
        &specs,
        &ExperimentSettings::default(),
        &ProgressBar::hidden(),
    )
    .unwrap();
    let summaries: Vec<RunSummary> = outcomes.iter().map(|o| o.summary()).collect();
    let of = |task: TaskKind, controller: ControllerKind| {
        summaries
            .iter()
            .find(|s| s.task == task && s.controller == controller)
            .unwrap()
    };
    let mut missed = Vec::new();
    for task in [TaskKind::Carry, TaskKind::Push, TaskKind::Door] {
        let gml = of(task, ControllerKind::Gml);
        let standard = of(task, ControllerKind::Standard);
        eprintln!(
            "{task}: gmL {:.3e}, standard {:.3e} (ratio {:.2}); selected {:?} ({:?}) at {:?} s, \
             {} changes",
            gml.rmse_last_third,
            standard.rmse_last_third,
            gml.rmse_last_third / standard.rmse_last_third,
            gml.selected_task,
            gml.selected_model,
            gml.selection_time_s,
            gml.selection_changes
        );
        let within = gml.rmse_last_third <= 0.3 * standard.rmse_last_third;
        if !within {
            missed.push(format!(
                "{task}: gmL-MPC {:.3e} > 30 % of standardMPC {:.3e}",
                gml.rmse_last_third, standard.rmse_last_third
            ));
        }
        let selected_in_time = gml.selected_task.as_deref() == Some(&task.to_string())
            && gml.selection_time_s.is_some_and(|t| t <= 2.0)
            && gml.selection_changes == 0;
        if !selected_in_time {
            missed.push(format!(
                "{task}: selected {:?} at {:?} s with {} changes (want {task} within 2 s, none)",
                gml.selected_task, gml.selection_time_s, gml.selection_changes
            ));
        }
    }
    let door = of(TaskKind::Door, ControllerKind::Gml).rmse_last_third;
    for other in [ControllerKind::Acmpc, ControllerKind::Lgmm] {
        let theirs = of(TaskKind::Door, other).rmse_last_third;
        let below = door < theirs;
        if !below {
            missed.push(format!("door: gmL-MPC {door:.3e} ≥ {other} {theirs:.3e}"));
        }
    }
    assert!(missed.is_empty(), "missed: {missed:#?}");
}
