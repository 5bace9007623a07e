//! What an experiment writes into its output folder:
//!
//! - `runs/<stem>.csv`: every run's per-tick time series (`RunRecord::write_csv`);
//! - Fig. 3 in manner, per environment: `<exp>_<task>_<env>_error.png`, the task's error
//!   metric over time, one line per controller;
//! - Fig. 4 top in manner: `<exp>_<task>_<env>_weights.png`, gmL-MPC's eq. (7) weight of each
//!   task model over time; and for experiment 2 `exp2_<task>_weights.png`, the mean weight of
//!   each model over the last third of each environment's run, as bars;
//! - Fig. 4 bottom in manner: `exp2_<task>_rmse.png`, the RMSE per environment and controller;
//! - `rmse.md`, the markdown RMSE table (the first seed's runs), with more than one seed
//!   `rmse_seeds.md`, the mean and worst over the seeds and the worst ratio of gmL-MPC to
//!   standardMPC; and `summary.json`, one object per run.

use std::path::Path;

use super::runs::Outcome;
use super::{Experiment, ExperimentError};
use crate::closed_loop::ControllerKind;
use crate::report::plot::{BarGroup, Figure, Line, bars, lines};
use crate::report::summary::{self, RunSummary};
use crate::report::table::{rmse_table, seeds_table};
use crate::report::{ReportError, paper_name};
use crate::tasks::TaskKind;

/// Writes every file of the module docs for `outcomes` into `dir` (created), and returns the
/// markdown table.
pub fn write(dir: &Path, outcomes: &[Outcome]) -> Result<String, ExperimentError> {
    let runs_dir = dir.join("runs");
    super::create_dir(&runs_dir)?;
    for o in outcomes {
        let path = runs_dir.join(format!("{}.csv", o.spec.stem()));
        let io = |source| ExperimentError::Io {
            path: path.clone(),
            source,
        };
        let file = std::fs::File::create(&path).map_err(io)?;
        o.record
            .write_csv(std::io::BufWriter::new(file))
            .map_err(io)?;
    }
    let mut envs: Vec<(Experiment, TaskKind, &str)> = Vec::new();
    for o in outcomes {
        let key = (o.spec.experiment, o.spec.env.task, o.spec.env.name);
        if !envs.contains(&key) {
            envs.push(key);
        }
    }
    for &(experiment, task, env) in &envs {
        // The plots show the first seed's runs.
        let of_env: Vec<&Outcome> = outcomes
            .iter()
            .filter(|o| {
                (o.spec.experiment, o.spec.env.task, o.spec.env.name) == (experiment, task, env)
                    && o.spec.seed == outcomes[0].spec.seed
            })
            .collect();
        let stem = format!("{}_{task}_{env}", experiment.name());
        let title = format!(
            "{} {task} {env}: {}",
            experiment.name(),
            of_env[0].spec.env.params
        );
        let error_lines: Vec<Line> = of_env
            .iter()
            .map(|o| {
                Line::new(
                    paper_name(o.spec.controller),
                    o.record.samples.iter().map(|s| (s.t, s.error)),
                )
            })
            .collect();
        let figure = Figure::new(title.clone(), "t (s)", task.metric());
        lines(
            &dir.join(format!("{stem}_error.png")),
            &figure,
            &error_lines,
        )?;
        if let Some(gml) = of_env
            .iter()
            .find(|o| o.spec.controller == ControllerKind::Gml)
        {
            let weights: Vec<Line> = gml
                .bank
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    Line::new(
                        name.as_str(),
                        gml.record
                            .samples
                            .iter()
                            .map(|s| (s.t, s.weights.get(i).copied().unwrap_or(f64::NAN))),
                    )
                })
                .collect();
            let figure = Figure::new(format!("{title}: gmL-MPC task weights"), "t (s)", "weight")
                .with_y_range(0.0, 1.05);
            plot_if_any(&dir.join(format!("{stem}_weights.png")), &figure, &weights)?;
        }
    }
    for task in TaskKind::ALL {
        let exp2: Vec<&Outcome> = outcomes
            .iter()
            .filter(|o| {
                o.spec.experiment == Experiment::Exp2
                    && o.spec.env.task == task
                    && o.spec.seed == outcomes[0].spec.seed
            })
            .collect();
        if exp2.is_empty() {
            continue;
        }
        exp2_bars(dir, task, &exp2)?;
    }
    let summaries: Vec<RunSummary> = outcomes.iter().map(Outcome::summary).collect();
    summary::write(&dir.join("summary.json"), &summaries)?;
    let mut table = rmse_table(&summaries);
    let path = dir.join("rmse.md");
    std::fs::write(&path, &table).map_err(|source| ExperimentError::Io { path, source })?;
    if summaries.iter().any(|s| s.seed != summaries[0].seed) {
        let seeds = seeds_table(&summaries);
        let path = dir.join("rmse_seeds.md");
        std::fs::write(&path, &seeds).map_err(|source| ExperimentError::Io { path, source })?;
        table = format!("{table}\nOver the seeds:\n\n{seeds}");
    }
    Ok(table)
}

/// A weights plot needs a weight that is finite somewhere; a bank-less run has none.
fn plot_if_any(path: &Path, figure: &Figure, weights: &[Line]) -> Result<(), ReportError> {
    let any = weights
        .iter()
        .any(|l| l.points.iter().any(|p| p.1.is_finite()));
    if any {
        lines(path, figure, weights)
    } else {
        Ok(())
    }
}

/// Fig. 4 in manner for one task of experiment 2: the RMSE bars per environment and
/// controller, and gmL-MPC's mean task weights over the last third per environment.
fn exp2_bars(dir: &Path, task: TaskKind, outcomes: &[&Outcome]) -> Result<(), ExperimentError> {
    let mut env_names: Vec<&str> = Vec::new();
    let mut controllers: Vec<ControllerKind> = Vec::new();
    for o in outcomes {
        if !env_names.contains(&o.spec.env.name) {
            env_names.push(o.spec.env.name);
        }
        if !controllers.contains(&o.spec.controller) {
            controllers.push(o.spec.controller);
        }
    }
    let find = |env: &str, c: ControllerKind| {
        outcomes
            .iter()
            .find(|o| o.spec.env.name == env && o.spec.controller == c)
    };
    let groups: Vec<BarGroup> = env_names
        .iter()
        .map(|&env| BarGroup {
            label: env.to_string(),
            values: controllers
                .iter()
                .map(|&c| find(env, c).map_or(f64::NAN, |o| o.record.summary.rmse))
                .collect(),
        })
        .collect();
    let series: Vec<String> = controllers.iter().map(|&c| paper_name(c).into()).collect();
    let figure = Figure::new(
        format!("exp2 {task}: RMSE per environment"),
        "",
        task.metric(),
    );
    bars(
        &dir.join(format!("exp2_{task}_rmse.png")),
        &figure,
        &series,
        &groups,
    )?;
    let gml: Vec<&Outcome> = env_names
        .iter()
        .filter_map(|&env| find(env, ControllerKind::Gml).copied())
        .collect();
    if let Some(first) = gml.first() {
        let groups: Vec<BarGroup> = gml
            .iter()
            .map(|o| BarGroup {
                label: o.spec.env.name.to_string(),
                values: mean_last_third_weights(o, first.bank.len()),
            })
            .collect();
        let figure = Figure::new(
            format!("exp2 {task}: gmL-MPC mean task weights, last third"),
            "",
            "weight",
        )
        .with_y_range(0.0, 1.4);
        bars(
            &dir.join(format!("exp2_{task}_weights.png")),
            &figure,
            &first.bank,
            &groups,
        )?;
    }
    Ok(())
}

/// The mean of each of the `n` task weights over the last third of a run.
fn mean_last_third_weights(o: &Outcome, n: usize) -> Vec<f64> {
    let cut = o.record.duration * 2.0 / 3.0;
    let late: Vec<&Vec<f64>> = o
        .record
        .samples
        .iter()
        .filter(|s| s.t >= cut)
        .map(|s| &s.weights)
        .collect();
    (0..n)
        .map(|i| {
            let values: Vec<f64> = late.iter().filter_map(|w| w.get(i).copied()).collect();
            if values.is_empty() {
                f64::NAN
            } else {
                values.iter().sum::<f64>() / values.len() as f64
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::{
        EnvironmentParams, Estimates, PlantProfile, RunRecord, Sample, Summary,
    };
    use crate::experiment::runs::RunSpec;
    use crate::experiment::tables::{EXP1, TABLE_II_PUSH, TestEnvironment};

    /// A made-up run of 1 s whose error decays at `rate`, with two task weights.
    fn outcome(
        experiment: Experiment,
        env: TestEnvironment,
        controller: ControllerKind,
        rate: f64,
    ) -> Outcome {
        let bank: Vec<String> = if controller == ControllerKind::Gml {
            vec!["push_mu0.2".into(), "push_mu0.4".into()]
        } else {
            Vec::new()
        };
        let samples: Vec<Sample> = (0..150)
            .map(|k| {
                let t = k as f64 / 150.0;
                let w = (t * 2.0).min(1.0);
                Sample {
                    t,
                    error: (-rate * t).exp(),
                    e_x: [0.0; gmlmpc_core::controller::E_X_LEN],
                    selected_task: (t > 0.5 && !bank.is_empty()).then_some(0),
                    selected_model: (t > 0.5 && !bank.is_empty()).then_some(1),
                    weights: if bank.is_empty() {
                        Vec::new()
                    } else {
                        vec![1.0 - w, w]
                    },
                    estimates: Estimates {
                        mass: 0.0,
                        inertia: [0.0; 3],
                        damping: 0.0,
                        stiffness: 0.0,
                        static_force: [0.0; 3],
                    },
                    solver: None,
                    fault: None,
                    torque_limited: false,
                    tau: [0.0; crate::tasks::NV],
                    fallback: None,
                    evidence: None,
                }
            })
            .collect();
        let summary = Summary {
            rmse: 1.0 / rate,
            rmse_last_third: 0.1 / rate,
            final_error: 0.0,
            selected_task: (!bank.is_empty()).then_some(0),
            selected_model: (!bank.is_empty()).then_some(1),
            selection_time_s: (!bank.is_empty()).then_some(0.5),
            selection_changes: 0,
            solver_failures: 0,
            faults: 0,
            torque_limit_hits: 0,
            rejected_estimates: 0,
            diverged: false,
            fallback_ticks: 0,
            fallback_reason: None,
        };
        Outcome {
            spec: RunSpec {
                experiment,
                env,
                controller,
                seed: 0,
            },
            engine: crate::plant::Engine::Builtin,
            bank,
            plant: PlantProfile::Ideal,
            record: RunRecord {
                task: env.task,
                controller,
                env: EnvironmentParams::from(&env.params.environment(env.task)),
                duration: 1.0,
                samples,
                summary,
            },
        }
    }

    #[test]
    fn writes_series_plots_table_and_summary() {
        let controllers = [ControllerKind::Standard, ControllerKind::Gml];
        let mut outcomes = Vec::new();
        for (n, &c) in controllers.iter().enumerate() {
            outcomes.push(outcome(Experiment::Exp1, EXP1[1], c, 1.0 + n as f64));
            for env in &TABLE_II_PUSH[..2] {
                outcomes.push(outcome(Experiment::Exp2, *env, c, 1.0 + n as f64));
            }
        }
        let dir = std::env::temp_dir().join(format!("gmlmpc-output-{}", std::process::id()));
        let table = write(&dir, &outcomes).unwrap();
        let exists = |name: &str| dir.join(name).is_file();
        for name in [
            "runs/exp1_push_push_standard.csv",
            "runs/exp2_push_E2_gml.csv",
            "exp1_push_push_error.png",
            "exp1_push_push_weights.png",
            "exp2_push_E1_error.png",
            "exp2_push_rmse.png",
            "exp2_push_weights.png",
            "rmse.md",
            "summary.json",
        ] {
            assert!(exists(name), "{name} missing");
        }
        assert!(!exists("exp2_door_rmse.png"));
        assert_eq!(table.lines().count(), 2 + 3);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(json.as_array().unwrap().len(), outcomes.len());
        let gml = json
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["controller"] == "gml")
            .unwrap();
        assert_eq!(gml["selected_task"], "push");
        assert_eq!(gml["selected_model"], "push_mu0.4");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
